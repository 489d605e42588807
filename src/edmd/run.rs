//! Running an EDMD scene: a fresh start, a continuation from another run's
//! particles or a resume from `state.bin`; the cycle loop that hands the
//! engine to the observers; checkpoints every few minutes and on Ctrl-C; and
//! the report.

use super::observe::{EdmdObservers, FlightObs, PhasedEvent};
use super::rules::{Omega, Spin};
use super::run_dir::SCENE_FILE;
use super::scene::EdmdScene;
use super::state::{STATE_FILE, Track, read_state, write_state};
use super::{EdmdError, Engine, ParticleInit, Restitution, Sides, Vertical};
use crate::drive::phase_of_angle;
use crate::observe::Sink;
use crate::output::{Progress, Provenance, interrupt, write_atomic};
use crate::scene::{BoxError, Job, RunContext, RunReport};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How a run checkpoints and reports.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Hide the progress bar.
    pub quiet: bool,
    /// Wall time between checkpoints. A checkpoint is taken at the end of the
    /// first cycle after the interval has passed, and at the end of the run:
    /// `state.bin` and every output recorded so far, each written atomically.
    pub checkpoint_every: Duration,
    /// The state to start a fresh run from instead of the scene's initial
    /// layer (the end of another run, for sweeps that continue in Γ).
    pub initial: Option<Initial>,
}

/// A fresh run's initial state taken from another run, and where it came
/// from (recorded in `run.json` as `initial`, and in a bundle's provenance).
#[derive(Debug, Clone)]
pub struct Initial {
    /// The particles.
    pub particles: Vec<ParticleInit>,
    /// The run directory they come from.
    pub run: String,
    /// The cycle of that run whose start they are.
    pub cycle: u64,
}

/// Wall time between checkpoints unless told otherwise.
pub const DEFAULT_CHECKPOINT: Duration = Duration::from_secs(300);

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            quiet: false,
            checkpoint_every: DEFAULT_CHECKPOINT,
            initial: None,
        }
    }
}

/// The particles of a saved run state.
#[derive(Debug, Clone)]
pub struct SavedState {
    /// The cycle the state resumes at.
    pub next_cycle: u64,
    /// Engine time of the state.
    pub time: f64,
    /// Plate height then.
    pub plate_z: f64,
    /// Collisions made since the run's start.
    pub collisions: u64,
    /// Centres, in the particles' original order.
    pub positions: Vec<[f64; 3]>,
    /// Velocities, in the same order.
    pub velocities: Vec<[f64; 3]>,
    /// Angular velocities (zero for smooth spheres), in the same order.
    pub spins: Vec<[f64; 3]>,
    /// Diameters, in the same order.
    pub diameters: Vec<f64>,
}

impl SavedState {
    /// The particles as an initial condition for another run.
    pub fn particles(&self) -> Vec<ParticleInit> {
        (0..self.diameters.len())
            .map(|k| ParticleInit {
                r: self.positions[k],
                v: self.velocities[k],
                w: self.spins[k],
                diameter: self.diameters[k],
            })
            .collect()
    }
}

impl EdmdScene {
    /// Run `cycles` cycles into `out`, fresh or resumed from a `state.bin` in
    /// `resume`, with the default checkpoint interval. Returns the report lines
    /// and files.
    pub fn run_cycles(
        &self,
        cycles: u64,
        out: &Path,
        resume: Option<&Path>,
        quiet: bool,
    ) -> Result<RunReport, BoxError> {
        let opts = RunOptions {
            quiet,
            ..RunOptions::default()
        };
        self.run_with(cycles, out, resume, &opts)
    }

    /// Run `cycles` cycles into `out` as [`EdmdScene::run_cycles`] does, with
    /// the checkpoint interval of `opts`.
    pub fn run_with(
        &self,
        cycles: u64,
        out: &Path,
        resume: Option<&Path>,
        opts: &RunOptions,
    ) -> Result<RunReport, BoxError> {
        if self.config.friction.is_some() {
            self.run_typed::<Omega>(cycles, out, resume, opts)
        } else {
            self.run_typed::<()>(cycles, out, resume, opts)
        }
    }

    /// The particles of the run state in `dir` (a `state.bin` written under
    /// this scene), in their original order.
    pub fn saved_state(&self, dir: &Path) -> Result<SavedState, BoxError> {
        if self.config.friction.is_some() {
            self.saved_typed::<Omega>(dir)
        } else {
            self.saved_typed::<()>(dir)
        }
    }

    /// The engine, next cycle and flight detector of the `state.bin` in `dir`;
    /// errors name the file.
    fn load_state<S: Spin>(&self, dir: &Path) -> Result<(Engine<S>, u64, Track), BoxError> {
        let path = dir.join(STATE_FILE);
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(read_state::<S>(self.config, &bytes).map_err(|e| format!("{}: {e}", path.display()))?)
    }

    fn saved_typed<S: Spin>(&self, dir: &Path) -> Result<SavedState, BoxError> {
        let (eng, next_cycle, _) = self.load_state::<S>(dir)?;
        let n = eng.len();
        let t = eng.time();
        let mut positions = vec![[0.0; 3]; n];
        let mut velocities = vec![[0.0; 3]; n];
        let mut spins = vec![[0.0; 3]; n];
        let mut diameters = vec![0.0; n];
        for i in 0..n {
            let k = eng.id(i);
            (positions[k], velocities[k], spins[k]) = eng.state_at(i, t);
            diameters[k] = eng.diameter(i);
        }
        Ok(SavedState {
            next_cycle,
            time: t,
            plate_z: eng.plate_at(t).0,
            collisions: eng.stats().collisions(),
            positions,
            velocities,
            spins,
            diameters,
        })
    }

    /// Build a fresh engine for the scene.
    pub fn engine<S: Spin>(&self) -> Result<Engine<S>, EdmdError> {
        Engine::<S>::new(self.config, &self.initial_particles(), 0.0)
    }

    fn run_typed<S: Spin>(
        &self,
        cycles: u64,
        out: &Path,
        resume: Option<&Path>,
        opts: &RunOptions,
    ) -> Result<RunReport, BoxError> {
        let (mut eng, start, track) = match resume {
            None => {
                let eng = match opts.initial.as_ref().map(|i| &i.particles) {
                    Some(p) if p.len() != self.particles => {
                        return Err(format!(
                            "the initial state has {} particles, the scene {}",
                            p.len(),
                            self.particles
                        )
                        .into());
                    }
                    Some(p) => Engine::<S>::new(self.config, p, 0.0)?,
                    None => self.engine::<S>()?,
                };
                (eng, 0u64, Track::START)
            }
            Some(dir) => self.load_state::<S>(dir)?,
        };
        std::fs::create_dir_all(out)?;
        let mut files = Vec::new();
        if resume.is_none() {
            let f = out.join(SCENE_FILE);
            write_atomic(&f, self.text.as_bytes())?;
            files.push(f);
        }
        let mut obs = self.observers::<S>(track, out, start);
        let progress = Progress::new(cycles, "edmd cycles", opts.quiet);
        let clock = Instant::now();
        let c0 = eng.stats().collisions();
        let end = start + cycles;
        let suffix = if start == 0 {
            String::new()
        } else {
            format!("-from-{start:06}")
        };
        // Everything this segment has recorded, and the state to go on from, as
        // of the end of `cycle - 1`.
        let save = |obs: &EdmdObservers<S>,
                    eng: &Engine<S>,
                    cycle: u64,
                    files: &mut Vec<PathBuf>|
         -> Result<(), BoxError> {
            let wall = clock.elapsed().as_secs_f64();
            let prov = Provenance::new("EDMD run", self.source.clone())
                .seed(self.seed())
                .with("particles", self.particles)
                .with("cycles", format!("{start}..{cycle}"))
                .with("wall_seconds", format!("{wall:.3}"));
            files.extend(obs.write(&Sink {
                dir: out,
                suffix: &suffix,
                provenance: &prov,
            })?);
            let log = out.join(format!("run{suffix}.json"));
            let mut record = serde_json::json!({
                "version": env!("CARGO_PKG_VERSION"),
                "scene": self.source,
                "particles": self.particles,
                "start_cycle": start,
                "next_cycle": cycle,
                "end_cycle": end,
                "wall_seconds": wall,
                "collisions": eng.stats().collisions() - c0,
                "collisions_total": eng.stats().collisions(),
            });
            if let Some(i) = opts.initial.as_ref().filter(|_| start == 0) {
                record["initial"] = serde_json::json!({"run": i.run, "cycle": i.cycle});
            }
            write_atomic(&log, format!("{record:#}\n").as_bytes())?;
            files.push(log);
            let state = out.join(STATE_FILE);
            let track = obs.find::<FlightObs>().map_or(Track::START, |f| f.track);
            write_atomic(&state, &write_state(eng, cycle, track))?;
            files.push(state);
            Ok(())
        };
        let mut saved = Instant::now();
        for c in start..end {
            self.cycle(&mut obs, &mut eng, c)?;
            progress.inc(1);
            let rate = (eng.stats().collisions() - c0) as f64 / clock.elapsed().as_secs_f64();
            progress.set_message(format!("{rate:.2e} coll/s"));
            let stop = interrupt::requested();
            if c + 1 < end && (stop || saved.elapsed() >= opts.checkpoint_every) {
                save(&obs, &eng, c + 1, &mut files)?;
                saved = Instant::now();
                if stop {
                    progress.finish();
                    return Err(format!(
                        "interrupted: state and outputs written after cycle {} of {end}; \
                         resume with `shaken edmd run --resume {}`",
                        c + 1,
                        out.display()
                    )
                    .into());
                }
            }
        }
        progress.finish();
        let wall = clock.elapsed().as_secs_f64();
        save(&obs, &eng, end, &mut files)?;
        let mut seen = std::collections::HashSet::new();
        files.retain(|f| seen.insert(f.clone()));
        let coll = eng.stats().collisions() - c0;
        let mut lines = vec![
            format!(
                "{} particles, cycles {start}..{end}, {coll} collisions in {wall:.2} s ({:.3e} collisions/s)",
                self.particles,
                coll as f64 / wall
            ),
            format!(
                "{:.1} collisions per particle per cycle; so far {} cell crossings, {} stale events",
                coll as f64 / (self.particles as f64 * cycles as f64),
                eng.stats().cell,
                eng.stats().stale
            ),
        ];
        lines.extend(obs.report());
        let mut report = RunReport {
            lines,
            files,
            ..RunReport::default()
        };
        report.number("particles", self.particles as f64);
        report.number("cycles", cycles as f64);
        report.number("collisions", coll as f64);
        report.number("wall_seconds", wall);
        report.number("collisions_per_second", coll as f64 / wall);
        Ok(report)
    }

    /// Runs cycle `cycle`, stopping at each moment an observer asked for and
    /// showing it the engine there; every event goes to the observers of
    /// events, if the run has any.
    fn cycle<S: Spin>(
        &self,
        obs: &mut EdmdObservers<S>,
        eng: &mut Engine<S>,
        cycle: u64,
    ) -> Result<(), BoxError> {
        let period = self.period;
        let t0 = cycle as f64 * period;
        let omega = match self.config.vertical {
            Vertical::Plate { omega, .. } => omega,
            Vertical::Periodic { .. } => 0.0,
        };
        let phase_of = |t: f64| {
            if omega > 0.0 {
                phase_of_angle(omega * t)
            } else {
                ((t - t0) / period).clamp(0.0, 1.0 - f64::EPSILON)
            }
        };
        let events = obs.want_events();
        let advance = |obs: &mut EdmdObservers<S>, eng: &mut Engine<S>, t: f64| {
            if events {
                eng.run_until(t, |_, ev| {
                    obs.event(&PhasedEvent {
                        event: *ev,
                        phase: phase_of(ev.t),
                    })
                });
            } else {
                eng.run_until(t, |_, _| {});
            }
        };
        for (x, o, k) in obs.schedule(cycle) {
            advance(obs, eng, t0 + x * period);
            obs.sample(o, eng, cycle, k, x)?;
        }
        advance(obs, eng, t0 + period);
        Ok(())
    }
}

impl Job for EdmdScene {
    fn summary(&self) -> String {
        let c = &self.config;
        let (gamma, f_star) = self.drive();
        let sides = match c.sides {
            Sides::Periodic => "periodic sides",
            Sides::Walls => "walls",
        };
        let top = match c.vertical {
            Vertical::Plate { lid: Some(h), .. } => format!("lid at {h} σ"),
            Vertical::Plate { lid: None, .. } => "open top".to_string(),
            Vertical::Periodic { height } => format!("periodic in z over {height} σ"),
        };
        let law = |r: &Restitution| match *r {
            Restitution::Constant(e) => format!("constant e = {e}"),
            Restitution::Bizon { e0, v0 } => format!("Bizon law e0 = {e0}, v0 = {v0} √(gσ)"),
        };
        let mut effects = vec![match c.friction {
            Some(f) => format!("friction μ = {}, β0 = {}", f.mu, f.beta0),
            None => "friction off (smooth spheres, no rotation)".to_string(),
        }];
        effects.push(if c.pair_restitution == Restitution::Constant(1.0) {
            "restitution off (elastic grains)".to_string()
        } else {
            format!("restitution {}", law(&c.pair_restitution))
        });
        if c.wall_restitution != c.pair_restitution {
            effects.push(format!("plate and walls {}", law(&c.wall_restitution)));
        }
        effects.push(match self.polydispersity() {
            w if w > 0.0 => format!("polydispersity ±{}%", 100.0 * w),
            _ => "polydispersity off (equal diameters)".to_string(),
        });
        effects.push(match c.contact_time {
            t if t > 0.0 => format!("contact_time t_c = {t} √(σ/g)"),
            _ => "contact_time off".to_string(),
        });
        effects.push(match c.elastic_below {
            v if v > 0.0 => format!("rest: impacts slower than {v} √(gσ) elastic"),
            _ => "rest off".to_string(),
        });
        format!(
            "edmd: {} particles in {} × {} σ, {sides}, {top} (h = {:.3} σ); Γ = {gamma}, f* = {f_star} (period {:.4} √(σ/g)); {} cycles, seed {}; {}",
            self.particles,
            c.size[0],
            c.size[1],
            self.depth,
            self.period,
            self.cycles(),
            self.seed(),
            effects.join("; ")
        )
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        self.run_cycles(self.cycles(), &ctx.out_dir, None, ctx.quiet)
    }
}
