//! Fresh starts under stress: many seeds of a scene in a small box, each run a
//! few cycles from the scene's fresh layer with every collision checked.
//!
//! A fresh start is the engine's hardest moment: the lattice the layer starts
//! from ([`EdmdScene::initial_particles`]) falls onto the moving plate and
//! collapses into a dense packing in its first cycle, with many grains in
//! contact with the plate and each other at once. For each scene, variant (as
//! given and, on request, the same grains without friction) and seed, the scene
//! is cut to an `L × L` box with its depth kept (the particle count scaled by
//! the area) and its observers dropped, and run cycle by cycle:
//!
//! - after every collision the deepest reach of each particle in it into its
//!   neighbours and the boundaries is measured ([`super::Engine::deepest_overlap`]),
//!   and at the end of every cycle that of every particle (which also covers
//!   a pair no event involved), with a check that time and positions are finite;
//! - a run **aborts** when the engine panics or refuses its state (the message
//!   is kept), and **stalls** when a cycle takes more than
//!   [`FreshOptions::max_rate`] collisions per particle (the run stops there).
//!
//! The verdict ([`FreshStarts::pass`]): no abort, no stall, and the deepest
//! overlap of every run below [`FreshOptions::overlap_limit`].
//!
//! Runs are independent and spread over the cores (rayon); each is a function
//! of its scene, variant and seed only, so the table does not depend on the
//! number of threads.

use super::rules::{Omega, Spin};
use super::scene::EdmdScene;
use super::{Contact, EventKind};
use crate::output::plot::{Figure, PALETTE, Series};
use crate::output::{Csv, Progress};
use crate::scene::{BoxError, SceneFile};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Collisions per particle per cycle above which a cycle counts as stalled,
/// by default: fifty times the fastest full-size Figure-1 layer (case a,
/// 187 per grain per cycle). A layer the contact-time rule holds at rest makes
/// about `12/t_c` per unit time, `6 · 10⁵` per 5.3-unit cycle at `t_c = 10⁻⁴`:
/// far above, so a layer that stops flying is caught long before it is reached.
pub const DEFAULT_MAX_RATE: f64 = 1e4;

/// Deepest overlap allowed at any event, in σ, by default.
pub const DEFAULT_OVERLAP_LIMIT: f64 = 1e-10;

/// Which grains a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The scene's own effects.
    Scene,
    /// The scene without friction (smooth spheres, no rotation).
    Smooth,
}

impl Variant {
    /// Lower-case name, for tables.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Scene => "scene",
            Variant::Smooth => "smooth",
        }
    }
}

/// What the stress test runs and what it allows.
#[derive(Clone, Debug)]
pub struct FreshOptions {
    /// Seeds `first_seed .. first_seed + seeds`.
    pub seeds: u64,
    /// The first seed.
    pub first_seed: u64,
    /// Side of the square box, σ.
    pub side: f64,
    /// Cycles per run.
    pub cycles: u64,
    /// Also run each scene without friction.
    pub smooth: bool,
    /// Collisions per particle in one cycle above which the run stalls.
    pub max_rate: f64,
    /// Deepest overlap allowed, σ.
    pub overlap_limit: f64,
}

impl Default for FreshOptions {
    fn default() -> Self {
        FreshOptions {
            seeds: 50,
            first_seed: 1,
            side: 20.0,
            cycles: 4,
            smooth: true,
            max_rate: DEFAULT_MAX_RATE,
            overlap_limit: DEFAULT_OVERLAP_LIMIT,
        }
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Outcome {
    /// All cycles ran.
    Done,
    /// A cycle took more than the allowed collisions per particle.
    Stall {
        /// The cycle that stalled.
        cycle: u64,
    },
    /// The engine panicked or refused the state.
    Abort {
        /// What it said.
        message: String,
    },
}

/// One fresh start.
#[derive(Clone, Debug, Serialize)]
pub struct FreshRun {
    /// The scene's name (its file stem).
    pub case: String,
    /// The grains used.
    pub variant: Variant,
    /// The seed.
    pub seed: u64,
    /// Particles in the box.
    pub particles: usize,
    /// Cycles completed.
    pub cycles: u64,
    /// Collisions made.
    pub collisions: u64,
    /// Collisions per particle in the busiest cycle.
    pub max_rate: f64,
    /// Deepest overlap seen, σ (negative: none; the least clearance of a
    /// particle after its collisions).
    pub deepest_overlap: f64,
    /// What the deepest overlap was against.
    pub deepest_against: &'static str,
    /// The cycle it was seen in.
    pub deepest_cycle: u64,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// How the run ended.
    pub outcome: Outcome,
}

/// The whole stress test.
#[derive(Clone, Debug, Serialize)]
pub struct FreshStarts {
    /// The runs, in scene, variant, seed order.
    pub runs: Vec<FreshRun>,
    /// The criteria.
    pub max_rate: f64,
    /// Deepest overlap allowed, σ.
    pub overlap_limit: f64,
    /// Side of the boxes, σ.
    pub side: f64,
    /// Cycles per run.
    pub cycles: u64,
}

/// Per scene and variant: the counts the verdict rests on.
#[derive(Clone, Debug, Serialize)]
pub struct FreshGroup {
    /// The scene's name.
    pub case: String,
    /// The grains used.
    pub variant: Variant,
    /// Particles per run.
    pub particles: usize,
    /// Runs.
    pub runs: usize,
    /// Runs that aborted.
    pub aborts: usize,
    /// Runs that stalled.
    pub stalls: usize,
    /// Median over runs of the busiest cycle's collisions per particle.
    pub median_rate: f64,
    /// The largest over runs.
    pub max_rate: f64,
    /// Deepest overlap over the runs, σ.
    pub deepest_overlap: f64,
}

impl FreshStarts {
    /// Whether every run finished without abort or stall and stayed below
    /// the overlap limit.
    pub fn pass(&self) -> bool {
        self.runs.iter().all(|r| self.run_passes(r))
    }

    /// The verdict on one run.
    pub fn run_passes(&self, r: &FreshRun) -> bool {
        r.outcome == Outcome::Done && r.deepest_overlap < self.overlap_limit
    }

    /// The runs grouped by scene and variant, in their order.
    pub fn groups(&self) -> Vec<FreshGroup> {
        let mut out: Vec<FreshGroup> = Vec::new();
        let mut rates: Vec<Vec<f64>> = Vec::new();
        for r in &self.runs {
            let k = match out
                .iter()
                .position(|g| g.case == r.case && g.variant == r.variant)
            {
                Some(k) => k,
                None => {
                    out.push(FreshGroup {
                        case: r.case.clone(),
                        variant: r.variant,
                        particles: r.particles,
                        runs: 0,
                        aborts: 0,
                        stalls: 0,
                        median_rate: 0.0,
                        max_rate: 0.0,
                        deepest_overlap: f64::NEG_INFINITY,
                    });
                    rates.push(Vec::new());
                    out.len() - 1
                }
            };
            let g = &mut out[k];
            g.runs += 1;
            match r.outcome {
                Outcome::Done => {}
                Outcome::Stall { .. } => g.stalls += 1,
                Outcome::Abort { .. } => g.aborts += 1,
            }
            g.max_rate = g.max_rate.max(r.max_rate);
            g.deepest_overlap = g.deepest_overlap.max(r.deepest_overlap);
            rates[k].push(r.max_rate);
        }
        for (g, mut r) in out.iter_mut().zip(rates) {
            r.sort_by(f64::total_cmp);
            g.median_rate = r[r.len() / 2];
        }
        out
    }
}

/// The scene cut to the stress test's box, seed and variant, without observers.
fn cut(
    file: &SceneFile,
    full: &EdmdScene,
    opts: &FreshOptions,
    variant: Variant,
    seed: u64,
) -> Result<EdmdScene, BoxError> {
    let mut t = file.table.clone();
    let side = toml::Value::Array(vec![opts.side.into(), opts.side.into()]);
    let layer = table_in(&mut t, "layer");
    layer.insert("box".into(), side);
    if layer.contains_key("particles") {
        let [lx, ly] = full.config.size;
        let n = (full.particles as f64 * opts.side * opts.side / (lx * ly)).round();
        layer.insert("particles".into(), toml::Value::Integer(n.max(1.0) as i64));
    }
    table_in(&mut t, "run").insert("seed".into(), toml::Value::Integer(seed as i64));
    t.remove("observe");
    if variant == Variant::Smooth {
        table_in(&mut t, "effects").remove("friction");
    }
    let text = toml::to_string(&t)?;
    let name = format!(
        "{} ({} box {}σ, seed {seed})",
        file.path.display(),
        variant.name(),
        opts.side
    );
    let cut = SceneFile::from_text(Path::new(&name), text)?;
    Ok(EdmdScene::from_file(&cut)?)
}

fn table_in<'a>(t: &'a mut toml::Table, key: &str) -> &'a mut toml::Table {
    let v = t
        .entry(key.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if !v.is_table() {
        *v = toml::Value::Table(toml::Table::new());
    }
    v.as_table_mut().expect("made a table above")
}

/// The deepest overlap so far and where it was seen.
#[derive(Clone, Copy)]
struct Deepest {
    depth: f64,
    against: Contact,
    cycle: u64,
}

impl Deepest {
    fn see(&mut self, (depth, against): (f64, Contact), cycle: u64) {
        if depth > self.depth {
            *self = Deepest {
                depth,
                against,
                cycle,
            };
        }
    }
}

/// Runs one cut scene; `Err` is an abort.
fn run_one<S: Spin>(
    scene: &EdmdScene,
    opts: &FreshOptions,
    row: &mut FreshRun,
) -> Result<(), String> {
    let mut eng = scene.engine::<S>().map_err(|e| e.to_string())?;
    let n = eng.len();
    let cap = (opts.max_rate * n as f64).ceil() as u64;
    let mut deepest = Deepest {
        depth: f64::NEG_INFINITY,
        against: Contact::Pair,
        cycle: 0,
    };
    for c in 0..opts.cycles {
        let t_end = (c + 1) as f64 * scene.period;
        let start = eng.stats().collisions();
        while eng.next_time() <= t_end {
            let Some(ev) = eng.step() else { continue };
            if ev.outcome.is_some() {
                deepest.see(eng.deepest_overlap(ev.i), c);
                if ev.kind == EventKind::Pair {
                    deepest.see(eng.deepest_overlap(ev.j), c);
                }
            }
            if eng.stats().collisions() - start > cap {
                row.outcome = Outcome::Stall { cycle: c };
                break;
            }
        }
        let made = eng.stats().collisions() - start;
        row.collisions += made;
        row.max_rate = row.max_rate.max(made as f64 / n as f64);
        if row.outcome != Outcome::Done {
            break;
        }
        eng.run_until(t_end, |_, _| {});
        if !eng.time().is_finite() || eng.next_time().is_nan() {
            return Err(format!("time is not finite in cycle {c}"));
        }
        for i in 0..n {
            let (r, v, _) = eng.state_at(i, t_end);
            if r.iter().chain(&v).any(|x| !x.is_finite()) {
                return Err(format!("particle {} is not finite in cycle {c}", eng.id(i)));
            }
            deepest.see(eng.deepest_overlap(i), c);
        }
        row.cycles = c + 1;
    }
    row.deepest_overlap = deepest.depth;
    row.deepest_against = deepest.against.name();
    row.deepest_cycle = deepest.cycle;
    Ok(())
}

/// Runs the stress test on `scenes` (EDMD scene files). Errors are the
/// scenes' own (a scene that does not load, or one the cut refuses); the
/// runs' aborts and stalls are results, in the table.
pub fn run(
    scenes: &[SceneFile],
    opts: &FreshOptions,
    quiet: bool,
) -> Result<FreshStarts, BoxError> {
    if !(3.0..=1e4).contains(&opts.side) {
        return Err(format!("--box {}: allowed 3 ≤ L ≤ 10000 (σ)", opts.side).into());
    }
    if opts.seeds == 0 || opts.cycles == 0 {
        return Err("--seeds and --cycles must be at least 1".into());
    }
    if !(opts.max_rate > 0.0 && opts.max_rate.is_finite()) {
        return Err(format!("--max-rate {}: allowed > 0, finite", opts.max_rate).into());
    }
    let variants: &[Variant] = if opts.smooth {
        &[Variant::Scene, Variant::Smooth]
    } else {
        &[Variant::Scene]
    };
    let mut jobs = Vec::new();
    for file in scenes {
        let full = EdmdScene::from_file(file)?;
        let case = file.path.file_stem().map_or_else(
            || file.path.display().to_string(),
            |s| s.to_string_lossy().into_owned(),
        );
        for &variant in variants {
            for seed in opts.first_seed..opts.first_seed + opts.seeds {
                jobs.push((
                    case.clone(),
                    variant,
                    seed,
                    cut(file, &full, opts, variant, seed)?,
                ));
            }
        }
    }
    let progress = Progress::new(jobs.len() as u64, "fresh starts", quiet);
    let runs: Vec<FreshRun> = jobs
        .into_par_iter()
        .map(|(case, variant, seed, scene)| {
            let clock = Instant::now();
            let mut row = FreshRun {
                case,
                variant,
                seed,
                particles: scene.particles,
                cycles: 0,
                collisions: 0,
                max_rate: 0.0,
                deepest_overlap: f64::NEG_INFINITY,
                deepest_against: Contact::Pair.name(),
                deepest_cycle: 0,
                wall_seconds: 0.0,
                outcome: Outcome::Done,
            };
            let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                if scene.config.friction.is_some() {
                    run_one::<Omega>(&scene, opts, &mut row)
                } else {
                    run_one::<()>(&scene, opts, &mut row)
                }
            }));
            let failed = match ran {
                Ok(Ok(())) => None,
                Ok(Err(m)) => Some(m),
                Err(p) => Some(
                    p.downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_else(|| "the engine panicked".into()),
                ),
            };
            if let Some(message) = failed {
                row.outcome = Outcome::Abort { message };
            }
            row.wall_seconds = clock.elapsed().as_secs_f64();
            progress.inc(1);
            row
        })
        .collect();
    progress.finish();
    Ok(FreshStarts {
        runs,
        max_rate: opts.max_rate,
        overlap_limit: opts.overlap_limit,
        side: opts.side,
        cycles: opts.cycles,
    })
}

impl FreshStarts {
    /// One row per run: `case,variant,seed,particles,cycles,collisions,
    /// max_rate,deepest_overlap,against,deepest_cycle,wall_seconds,status,message`.
    pub fn csv(&self) -> Csv {
        let mut t = Csv::new(&[
            "case",
            "variant",
            "seed",
            "particles",
            "cycles",
            "collisions",
            "max_rate",
            "deepest_overlap",
            "against",
            "deepest_cycle",
            "wall_seconds",
            "status",
            "message",
        ]);
        for r in &self.runs {
            let (status, message) = match &r.outcome {
                Outcome::Done => ("done", String::new()),
                Outcome::Stall { cycle } => ("stall", format!("cycle {cycle}")),
                Outcome::Abort { message } => ("abort", message.clone()),
            };
            t.push_fields(&[
                r.case.clone(),
                r.variant.name().into(),
                r.seed.to_string(),
                r.particles.to_string(),
                r.cycles.to_string(),
                r.collisions.to_string(),
                r.max_rate.to_string(),
                r.deepest_overlap.to_string(),
                r.deepest_against.into(),
                r.deepest_cycle.to_string(),
                format!("{:.3}", r.wall_seconds),
                status.into(),
                message,
            ]);
        }
        t
    }

    /// The table per scene and variant, the criterion and the verdict.
    pub fn report(&self) -> Vec<String> {
        let mut lines = vec![format!(
            "{:<18} {:<7} {:>6} {:>5} {:>6} {:>6} {:>12} {:>12} {:>13}  verdict",
            "scene",
            "grains",
            "N",
            "runs",
            "aborts",
            "stalls",
            "median rate",
            "max rate",
            "deepest (σ)"
        )];
        for g in self.groups() {
            let ok = g.aborts == 0 && g.stalls == 0 && g.deepest_overlap < self.overlap_limit;
            lines.push(format!(
                "{:<18} {:<7} {:>6} {:>5} {:>6} {:>6} {:>12.1} {:>12.1} {:>13.2e}  {}",
                g.case,
                g.variant.name(),
                g.particles,
                g.runs,
                g.aborts,
                g.stalls,
                g.median_rate,
                g.max_rate,
                g.deepest_overlap,
                if ok { "PASS" } else { "FAIL" }
            ));
        }
        let deepest = self
            .runs
            .iter()
            .map(|r| r.deepest_overlap)
            .fold(f64::NEG_INFINITY, f64::max);
        let bad = self.runs.iter().filter(|r| !self.run_passes(r)).count();
        lines.push(format!(
            "{} runs of {} cycles in {}σ boxes; deepest overlap at any collision or cycle end {deepest:.2e} σ; {bad} runs failed",
            self.runs.len(),
            self.cycles,
            self.side
        ));
        lines.push(format!(
            "criterion: no abort, no cycle above {} collisions per particle (stall), deepest overlap below {:.0e} σ; rates are the busiest cycle's collisions per particle",
            self.max_rate, self.overlap_limit
        ));
        for r in self.runs.iter().filter(|r| !self.run_passes(r)).take(10) {
            lines.push(format!(
                "  FAIL {} {} seed {}: {:?}, deepest overlap {:.2e} σ against the {} in cycle {}",
                r.case,
                r.variant.name(),
                r.seed,
                r.outcome,
                r.deepest_overlap,
                r.deepest_against,
                r.deepest_cycle
            ));
        }
        lines.push(format!(
            "verdict: {}",
            if self.pass() { "PASS" } else { "FAIL" }
        ));
        lines
    }

    /// The deepest overlap of each run (log axis; a run with none, at the
    /// floor), grouped by scene and grains (one colour per scene, the smooth
    /// grains in smaller dots), with the limit drawn across.
    pub fn figure(&self) -> Figure {
        let mut fig = self.per_run(
            "deepest overlap at any collision",
            "deepest overlap (σ)",
            |r| r.deepest_overlap.max(0.0),
            format!("limit {:.0e} σ", self.overlap_limit),
            self.overlap_limit,
        );
        let floor = self
            .runs
            .iter()
            .map(|r| r.deepest_overlap)
            .filter(|&d| d > 0.0)
            .fold(self.overlap_limit, f64::min);
        fig.y_range = Some((floor / 3.0, 10.0 * self.overlap_limit));
        fig
    }

    /// The busiest cycle's collisions per particle of each run (log axis),
    /// grouped as [`FreshStarts::figure`], with the stall limit drawn across.
    pub fn rate_figure(&self) -> Figure {
        let mut fig = self.per_run(
            "collisions per particle in the busiest cycle",
            "collisions per particle per cycle",
            |r| r.max_rate,
            format!("stall above {}", self.max_rate),
            self.max_rate,
        );
        let low = self
            .runs
            .iter()
            .map(|r| r.max_rate)
            .fold(self.max_rate, f64::min);
        fig.y_range = Some((low / 2.0, 2.0 * self.max_rate));
        fig
    }

    fn per_run(
        &self,
        what: &str,
        y_label: &str,
        y: impl Fn(&FreshRun) -> f64,
        limit_label: String,
        limit: f64,
    ) -> Figure {
        let mut fig = Figure::new(
            format!(
                "Fresh starts: {what}, {} runs of {} cycles in {}σ boxes",
                self.runs.len(),
                self.cycles,
                self.side
            ),
            "run (grouped by scene and grains)",
            y_label,
        );
        fig.y_log = true;
        let mut x0 = 0.0;
        let mut cases: Vec<&str> = Vec::new();
        let groups = self.groups();
        for g in &groups {
            if !cases.contains(&g.case.as_str()) {
                cases.push(&g.case);
            }
        }
        for g in &groups {
            let pts: Vec<(f64, f64)> = self
                .runs
                .iter()
                .filter(|r| r.case == g.case && r.variant == g.variant)
                .enumerate()
                .map(|(i, r)| (x0 + i as f64, y(r)))
                .collect();
            x0 += pts.len() as f64 + 2.0;
            // One colour per scene; the smooth variant in smaller dots.
            let color = cases.iter().position(|&c| c == g.case).unwrap_or(0) % (PALETTE.len() - 1);
            let radius = if g.variant == Variant::Smooth { 2 } else { 4 };
            let label = format!("{} {}", g.case, g.variant.name());
            fig.push(Series::dots(label, pts, color, radius));
        }
        fig.push(Series::line(
            limit_label,
            vec![(0.0, limit), (x0.max(1.0), limit)],
            PALETTE.len() - 1,
        ));
        fig
    }
}
