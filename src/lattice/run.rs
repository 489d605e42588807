//! A measurement run: equilibrate, then advance frame by frame, handing the
//! lattice to its observers at the end of each frame.
//!
//! [`LatticeRun`] is one run — the lattice, its bath (none: velocity Verlet from
//! Maxwell velocities; a bath: BAOAB), the steps and what to record — checked by
//! one function, [`LatticeRun::validate`], whether a scene or a program built
//! it. [`LatticeRun::drive`] is the loop; [`run`] drives the observers a
//! [`Record`] asks for and returns their records; [`RunJob`] is the scene's
//! job, which writes the observers' files and reports the run.

use std::path::PathBuf;

use super::dispersion::lindemann_analytic;
pub use super::observe::{Frame, RunResult};
use super::observe::{LatticeObservers, RunFiles, State};
use super::params::non_negative;
pub use super::params::{Record, RunSpec};
use super::spectrum::fit_dispersion;
use super::{Langevin, Lattice, LatticeError, LatticeParams};
use crate::error::ParamError;
use crate::observe::{At, Observer, Sink};
use crate::output::{Progress, Provenance};
use crate::scene::{BoxError, Job, RunContext, RunReport};
use crate::seed::rng;

/// One lattice run: what [`LatticeRun::drive`] advances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeRun {
    /// The lattice.
    pub params: LatticeParams,
    /// The Langevin bath; `None` runs conservative velocity Verlet.
    pub bath: Option<Langevin>,
    /// Temperature of the Maxwell velocities a run without a bath starts from
    /// (a bath starts from its own).
    pub initial_temperature: f64,
    /// The steps.
    pub spec: RunSpec,
    /// What to record.
    pub record: Record,
}

impl LatticeRun {
    /// Checks every value and the memory the records will take; the error
    /// names the key, the value and what is allowed.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.params.validate()?;
        self.spec.validate(&self.params)?;
        if let Some(b) = &self.bath {
            b.validate()?;
        }
        non_negative("run.initial_temperature", self.initial_temperature)?;
        self.spec.check_memory(&self.params, self.record)
    }

    /// The exact Lindemann ratio when the run is a harmonic lattice in a bath.
    pub fn harmonic_lindemann(&self) -> Option<f64> {
        let p = &self.params;
        match (self.bath, p.beta, p.modulation) {
            (Some(b), None, None) => lindemann_analytic(p, b.temperature),
            _ => None,
        }
    }

    /// Runs the validated run: equilibrates, then advances frame by frame
    /// (`run.sample_every` steps, one interval of the observer trait) and
    /// hands the state at the end of each frame (moment 1.0) to every
    /// observer that lists a moment in it. Calls `progress(fraction)` now
    /// and then.
    pub fn drive(
        &self,
        observers: &mut [&mut dyn Observer<State>],
        mut progress: impl FnMut(f64),
    ) -> Result<(), LatticeError> {
        let spec = &self.spec;
        let mut rng = rng(spec.seed, 0);
        let mut state = State {
            lattice: Lattice::new(self.params),
            t: 0.0,
        };
        let start_t = self
            .bath
            .map_or(self.initial_temperature, |b| b.temperature);
        state.lattice.randomize_velocities(start_t, &mut rng);

        let eq_steps = (spec.equilibrate / spec.dt).round() as usize;
        let steps = ((spec.duration / spec.dt).round() as usize).max(1);
        let total = eq_steps + steps;
        let tick = (total / 100).max(1);
        let bath = self.bath;
        // Advances one step; `i` counts every step of the run, equilibration first.
        let mut step = |lattice: &mut Lattice, i: usize| {
            match &bath {
                Some(b) => lattice.baoab_step(spec.dt, b, &mut rng),
                None => lattice.verlet_step(spec.dt),
            }
            if i.is_multiple_of(tick) {
                progress(i as f64 / total as f64);
            }
        };
        for i in 0..eq_steps {
            step(&mut state.lattice, i);
        }
        let every = spec.sample_every;
        for i in 0..steps {
            step(&mut state.lattice, eq_steps + i);
            if (i + 1) % every == 0 {
                let interval = (i / every) as u64;
                // Step count times dt: exact frame times for the fit's uniform-grid check.
                state.t = (eq_steps + i + 1) as f64 * spec.dt;
                for o in observers.iter_mut() {
                    if !o.moments(interval).is_empty() {
                        o.sample(
                            &state,
                            At {
                                interval,
                                moment: 0,
                                fraction: 1.0,
                            },
                        )
                        .map_err(LatticeError::Observe)?;
                    }
                }
            }
        }
        progress(1.0);
        Ok(())
    }
}

/// Run `params` with `bath` (`None`: conservative Verlet from Maxwell velocities at
/// `initial_temperature`) and return what `record` asks for. Calls
/// `progress(fraction)` now and then.
///
/// ```
/// use shaken::lattice::run::{Record, RunSpec, run};
/// use shaken::lattice::{Langevin, LatticeParams};
///
/// let p = LatticeParams { n: 8, a: 1.0, m: 1.0, k1: 1.0, k2: 0.5, beta: None, modulation: None };
/// let bath = Langevin { gamma: 0.5, temperature: 1e-3 };
/// let spec = RunSpec { dt: 0.05, equilibrate: 20.0, duration: 200.0, sample_every: 20, seed: 1 };
/// let r = run(&p, Some(&bath), bath.temperature, &spec, Record::default(), |_| {})?;
/// assert_eq!(r.frames.len(), 200);
/// // BAOAB samples the temperature of the bath, low by about ω² dt²/4.
/// assert!((r.kinetic_temperature / 1e-3 - 1.0).abs() < 0.1);
/// # Ok::<(), shaken::lattice::LatticeError>(())
/// ```
pub fn run(
    params: &LatticeParams,
    bath: Option<&Langevin>,
    initial_temperature: f64,
    spec: &RunSpec,
    record: Record,
    progress: impl FnMut(f64),
) -> Result<RunResult, LatticeError> {
    let setup = LatticeRun {
        params: *params,
        bath: bath.copied(),
        initial_temperature,
        spec: *spec,
        record,
    };
    setup.validate()?;
    let mut observers = LatticeObservers::new(params, spec, record, &RunFiles::default(), None);
    setup.drive(&mut observers.list(), progress)?;
    Ok(observers.into_result())
}

/// A single lattice run with its observers' files, as a scene describes it.
#[derive(Debug, Clone)]
pub struct RunJob {
    run: LatticeRun,
    files: RunFiles,
    source: String,
}

impl RunJob {
    /// The job of `run` (validated by [`LatticeRun::validate`]) writing
    /// `files`, its provenance naming `source`.
    pub fn new(run: LatticeRun, files: RunFiles, source: String) -> Self {
        Self { run, files, source }
    }

    fn provenance(&self) -> Provenance {
        let p = &self.run.params;
        let mut prov = Provenance::new("", &self.source)
            .seed(self.run.spec.seed)
            .with("n", p.n)
            .with("a", p.a)
            .with("m", p.m)
            .with("k1", p.k1)
            .with("k2", p.k2)
            .with("dt", self.run.spec.dt);
        if let Some(u) = self.files.time_unit {
            prov = prov.with("time_unit", u.describe());
        }
        if let Some(b) = p.beta {
            prov = prov.with("beta", b);
        }
        if let Some(m) = p.modulation {
            prov = prov.with("modulation", format!("{} at {}", m.amplitude, m.frequency));
        }
        if let Some(b) = self.run.bath {
            prov = prov
                .with("gamma", b.gamma)
                .with("temperature", b.temperature);
        }
        prov
    }

    /// The report lines of result `r`.
    fn summarise(&self, r: &RunResult) -> Vec<String> {
        let p = &self.run.params;
        let mut lines = vec![format!(
            "kinetic temperature {:.6e}, Lindemann ratio {:.6e}",
            r.kinetic_temperature, r.lindemann
        )];
        if let Some(h) = self.run.harmonic_lindemann() {
            lines.push(format!("harmonic mode sum at T: Lindemann {h:.6e}"));
        }
        if !r.dispersion.is_empty() {
            match fit_dispersion(&r.dispersion, p.a) {
                Ok(fit) => {
                    lines.push(format!(
                        "f_BZ fitted {:.6} ± {:.6} (sqrt(K1/m)/π = {:.6})",
                        fit.f_bz.value,
                        fit.f_bz.err,
                        p.f_bz()
                    ));
                    if let Some((ratio, err)) = fit.k2_over_k1 {
                        lines.push(format!(
                            "K2/K1 fitted {ratio:.4} ± {err:.4} (set {:.4})",
                            p.k2 / p.k1
                        ));
                    }
                }
                Err(e) => lines.push(format!("dispersion fit: {e}")),
            }
        }
        if self.run.record.structure && !r.frames.is_empty() {
            let c = r.frames.len() as f64;
            let mean =
                |f: fn(&Frame) -> Option<f64>| r.frames.iter().filter_map(f).sum::<f64>() / c;
            lines.push(format!(
                "defect fraction {:.4}, Bragg S(G) {:.3}, ring S(q) {:.3}",
                mean(|f| f.defect_fraction),
                mean(|f| f.bragg),
                mean(|f| f.ring)
            ));
        }
        lines
    }
}

impl Job for RunJob {
    fn summary(&self) -> String {
        let p = &self.run.params;
        let bath = match self.run.bath {
            Some(b) => format!("Langevin γ = {}, T = {}", b.gamma, b.temperature),
            None => format!("Verlet from T = {}", self.run.initial_temperature),
        };
        let anharmonic = p.beta.map_or("anharmonic off".to_string(), |b| {
            format!("anharmonic β = {b}")
        });
        let modulation = p.modulation.map_or("modulation off".to_string(), |m| {
            format!(
                "modulation amplitude {}, frequency {}",
                m.amplitude, m.frequency
            )
        });
        format!(
            "lattice {n}×{n}, K1 = {k1:.6}, K2 = {k2} (f_BZ = {f:.4}), {bath}, {anharmonic}, {modulation}, {t} time units at dt = {dt}",
            n = p.n,
            k1 = p.k1,
            k2 = p.k2,
            f = p.f_bz(),
            t = self.run.spec.duration,
            dt = self.run.spec.dt
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        let (f, record) = (&self.files, self.run.record);
        let dispersion = [&f.dispersion, &f.png].map(|p| p.as_ref().filter(|_| record.dispersion));
        let peaks = f.peaks.as_ref().filter(|_| record.tracks);
        [f.frames.as_ref(), f.lindemann_png.as_ref(), peaks]
            .into_iter()
            .chain(dispersion)
            .flatten()
            .cloned()
            .collect()
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let bar = Progress::new(1000, "lattice", ctx.quiet);
        let mut done = 0u64;
        let (p, spec, record) = (&self.run.params, &self.run.spec, self.run.record);
        let mut observers =
            LatticeObservers::new(p, spec, record, &self.files, self.run.harmonic_lindemann());
        self.run.drive(&mut observers.list(), |x| {
            let now = (x * 1000.0) as u64;
            if now > done {
                bar.inc(now - done);
                done = now;
            }
        })?;
        bar.finish();
        let provenance = self.provenance();
        let sink = Sink {
            dir: &ctx.out_dir,
            suffix: "",
            provenance: &provenance,
        };
        let files = observers.write(&sink)?;
        let result = observers.into_result();
        let mut report = RunReport {
            lines: self.summarise(&result),
            files,
            ..RunReport::default()
        };
        report.number("kinetic_temperature", result.kinetic_temperature);
        report.number("lindemann", result.lindemann);
        Ok(report)
    }
}
