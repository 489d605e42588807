//! Work-precision of the EDMD layer: the systematic error that each accuracy
//! knob leaves in the layer's mean flight time, against the CPU time of a run,
//! with the statistical error of that estimate beside it.
//!
//! Scene: Γ = 3, f* = 0.4, h = 5σ, periodic, frictional, Bizon's law (the
//! reference box of `shaken validate ball`), recording the layer's flights (see
//! [`crate::edmd::scene`]). The observable of a run is its mean flight time `m`
//! (cycles) over the flights that take off from cycle [`TRANSIENT`] on.
//!
//! A [`Plan`] starts from a base [`Setting`] and varies one [`Knob`] at a time:
//! the TC model's contact time `t_c`, the plate root finder's tolerance, the box
//! side, and the cycles averaged. Each knob has a reference value, its tightest
//! (the smallest `t_c` and tolerance, the largest box, the most cycles), and
//! every value is run with the same seeds as the reference. For seed `r`,
//! `d_r = m(value, r) − m(reference, r)`; over the `R` seeds the systematic
//! error is `|d̄|` and its statistical error the standard error
//! `SE = sd(d_r)/√R`. That standard error comes from the scatter between
//! independent runs, so it holds however the flights within one run are
//! correlated (the layer's flights are, from cycle to cycle), which the
//! standard error `sd/√n` of one run's flights does not. Pairing by seed is
//! exact for the cycles knob, whose values are prefixes of the base runs (the
//! flights taking off before cycle `N`), so the noise the prefix shares with
//! the whole run cancels; for the other knobs runs of one seed share their
//! start and little else, since the layer is chaotic, and `SE` is then
//! `√(SE_value² + SE_ref²)` in effect.
//!
//! A point is resolved when `|d̄| > 2 SE` ([`super::Point::resolved`]); an
//! unresolved one says only that the knob's effect is below `|d̄| + 2 SE`,
//! and the figure draws it as that upper limit. With `R` = 8 seeds a knob with
//! no effect at all passes the 2 SE test by chance about one time in eleven
//! (Student's t with 7 degrees of freedom).
//!
//! Time: the CPU time of the thread that ran the run (the runs go in parallel,
//! and the machine may be shared), averaged over the seeds; a prefix of `N` of
//! a run's `C` cycles is charged `N/C` of its run's time.

use super::Point;
use crate::analysis::stats::mean_sd;
use crate::edmd::bench::thread_cpu_seconds;
use crate::edmd::scene::EdmdScene;
use crate::output::{Progress, Table};
use crate::scene::{Override, SceneFile};
use crate::validate::ball::small_box_scene;
use rayon::prelude::*;
use std::path::Path;

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Cycles dropped at the start of every run (settling from the initial lattice).
pub const TRANSIENT: u64 = 5;

/// The accuracy knobs of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setting {
    /// Box side (σ), square.
    pub side: f64,
    /// Cycles run.
    pub cycles: u64,
    /// Contact time `t_c` of the TC model (√(σ/g)).
    pub tc: f64,
    /// Relative time tolerance of the plate root finder.
    pub plate_tol: f64,
}

/// The base setting of `shaken cost edmd`: 7σ box, 40 cycles, `t_c` = 1e-4
/// √(σ/g) (the value of the project's EDMD scenes) and the default plate
/// tolerance 1e-12.
pub const BASE: Setting = Setting {
    side: 7.0,
    cycles: 40,
    tc: 1e-4,
    plate_tol: 1e-12,
};

/// What a knob changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KnobKind {
    /// [`Setting::tc`].
    ContactTime,
    /// [`Setting::plate_tol`].
    PlateTol,
    /// [`Setting::side`].
    BoxSide,
    /// The cycles averaged: a prefix of the base runs.
    Cycles,
}

/// One knob of a plan: its values and the reference they are compared with.
#[derive(Debug, Clone, PartialEq)]
pub struct Knob {
    /// What it changes.
    pub kind: KnobKind,
    /// The values swept.
    pub values: Vec<f64>,
    /// The reference value (the tightest).
    pub reference: f64,
}

impl Knob {
    /// The curve's name.
    pub fn curve(&self) -> String {
        match self.kind {
            KnobKind::ContactTime => format!("t_c (√(σ/g); reference {:e})", self.reference),
            KnobKind::PlateTol => format!("plate_tol (reference {:e})", self.reference),
            KnobKind::BoxSide => format!("box side (σ; reference {})", self.reference),
            KnobKind::Cycles => format!("cycles (reference {})", self.reference),
        }
    }

    /// The run that value `v` of the knob takes on top of `base`.
    fn setting(&self, base: Setting, v: f64) -> Setting {
        match self.kind {
            KnobKind::ContactTime => Setting { tc: v, ..base },
            KnobKind::PlateTol => Setting {
                plate_tol: v,
                ..base
            },
            KnobKind::BoxSide => Setting { side: v, ..base },
            KnobKind::Cycles => base,
        }
    }

    /// The cycles of that run whose flights count for value `v`.
    fn prefix(&self, base: Setting, v: f64) -> u64 {
        match self.kind {
            KnobKind::Cycles => v as u64,
            _ => base.cycles,
        }
    }
}

/// A work-precision sweep: a base setting, the knobs varied from it one at a
/// time, and the seeds every value is run with.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The setting each knob is varied from.
    pub base: Setting,
    /// The knobs.
    pub knobs: Vec<Knob>,
    /// The seeds, the same for every value.
    pub seeds: Vec<u64>,
}

impl Default for Plan {
    /// The plan of `shaken cost edmd`: [`BASE`], eight seeds, and
    /// - `t_c` = 1e-1, 1e-2, 1e-3, 1e-4 against 1e-5 √(σ/g),
    /// - plate tolerance 1e-5, 1e-8, 1e-11, 1e-12 against 1e-15,
    /// - box side 5σ, 7σ, 10σ against 14σ,
    /// - 10, 20 and 30 cycles against the base runs' 40.
    fn default() -> Self {
        let knob = |kind, values: &[f64], reference| Knob {
            kind,
            values: values.to_vec(),
            reference,
        };
        Self {
            base: BASE,
            knobs: vec![
                knob(KnobKind::ContactTime, &[1e-1, 1e-2, 1e-3, 1e-4], 1e-5),
                knob(KnobKind::PlateTol, &[1e-5, 1e-8, 1e-11, 1e-12], 1e-15),
                knob(KnobKind::BoxSide, &[5.0, 7.0, 10.0], 14.0),
                knob(KnobKind::Cycles, &[10.0, 20.0, 30.0], 40.0),
            ],
            seeds: (1..=8).collect(),
        }
    }
}

/// What one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Flights {
    /// `(take-off cycle, flight time in cycles)` of every flight.
    pub flights: Vec<(u64, f64)>,
    /// Cycles run.
    pub cycles: u64,
    /// CPU time of the run (s).
    pub seconds: f64,
}

impl Flights {
    /// Mean flight time of the flights that take off in cycles
    /// `TRANSIENT..prefix` (NaN if there are none).
    pub fn mean(&self, prefix: u64) -> f64 {
        let x: Vec<f64> = self
            .flights
            .iter()
            .filter(|f| (TRANSIENT..prefix).contains(&f.0))
            .map(|f| f.1)
            .collect();
        mean_sd(&x).0
    }
}

impl Plan {
    /// The distinct settings the plan runs (each with every seed).
    pub fn settings(&self) -> Vec<Setting> {
        let mut out: Vec<Setting> = Vec::new();
        for k in &self.knobs {
            for &v in k.values.iter().chain([&k.reference]) {
                let s = k.setting(self.base, v);
                if !out.contains(&s) {
                    out.push(s);
                }
            }
        }
        out
    }

    /// Number of runs the plan makes (for a progress bar).
    pub fn runs(&self) -> u64 {
        (self.settings().len() * self.seeds.len()) as u64
    }

    /// Runs the plan, the runs in parallel, and returns one point per value of
    /// each knob, in the plan's order.
    pub fn sweep(&self, progress: &Progress) -> Result<Vec<Point>, BoxError> {
        if self.seeds.len() < 2 {
            return Err(format!(
                "{} seed(s): a standard error needs at least two",
                self.seeds.len()
            )
            .into());
        }
        for k in self.knobs.iter().filter(|k| k.kind == KnobKind::Cycles) {
            for &n in k.values.iter().chain([&k.reference]) {
                if !(n > TRANSIENT as f64 && n <= self.base.cycles as f64 && n.fract() == 0.0) {
                    return Err(format!(
                        "a prefix of {n} cycles: it must be a whole number of cycles above the \
                         {TRANSIENT} transient ones and at most the base runs' {}",
                        self.base.cycles
                    )
                    .into());
                }
            }
        }
        let settings = self.settings();
        let jobs: Vec<(Setting, u64)> = settings
            .iter()
            .flat_map(|&s| self.seeds.iter().map(move |&r| (s, r)))
            .collect();
        let done: Vec<Flights> = jobs
            .par_iter()
            .map(|&(s, seed)| {
                let f = run(s, seed);
                progress.inc(1);
                f
            })
            .collect::<Result<_, _>>()?;
        let of = |s: Setting| -> &[Flights] {
            let i = settings
                .iter()
                .position(|&x| x == s)
                .expect("every setting of a knob is among the plan's settings");
            let n = self.seeds.len();
            &done[i * n..(i + 1) * n]
        };
        let mut points = Vec::new();
        for k in &self.knobs {
            let reference = of(k.setting(self.base, k.reference));
            let ref_prefix = k.prefix(self.base, k.reference);
            for &v in &k.values {
                let runs = of(k.setting(self.base, v));
                let prefix = k.prefix(self.base, v);
                let d: Vec<f64> = runs
                    .iter()
                    .zip(reference)
                    .map(|(a, b)| a.mean(prefix) - b.mean(ref_prefix))
                    .collect();
                let (dm, sd) = mean_sd(&d);
                let seconds: Vec<f64> = runs
                    .iter()
                    .map(|f| f.seconds * prefix as f64 / f.cycles as f64)
                    .collect();
                points.push(Point {
                    curve: k.curve(),
                    setting: v,
                    error: dm.abs(),
                    stat: Some(sd / (d.len() as f64).sqrt()),
                    seconds: mean_sd(&seconds).0,
                });
            }
        }
        Ok(points)
    }
}

/// The scene of one run: the reference box's scene at `s`, with `seed`.
pub fn scene(s: Setting, seed: u64) -> Result<SceneFile, BoxError> {
    let text = small_box_scene(
        "# shaken cost edmd",
        3.0,
        s.side,
        s.cycles,
        seed,
        Some(s.plate_tol),
    );
    let tc = Override {
        path: ["effects", "contact_time", "tc"].map(String::from).to_vec(),
        value: toml::Value::Float(s.tc),
    };
    Ok(SceneFile::from_text(Path::new("cost-edmd"), text)?.with_overrides(&[tc])?)
}

/// Runs setting `s` with `seed` and returns its flights and CPU time.
pub fn run(s: Setting, seed: u64) -> Result<Flights, BoxError> {
    let sc = EdmdScene::from_file(&scene(s, seed)?)?;
    let dir = std::env::temp_dir().join(format!(
        "shaken-cost-edmd-{}-{}-{}-{:e}-{:e}-{seed}",
        std::process::id(),
        s.side,
        s.cycles,
        s.tc,
        s.plate_tol
    ));
    let cpu = thread_cpu_seconds();
    let ran = sc.run_cycles(s.cycles, &dir, None, true);
    let seconds = thread_cpu_seconds()
        .zip(cpu)
        .map_or(f64::NAN, |(b, a)| b - a);
    let read = ran.and_then(|_| Ok(Table::read(&dir.join("flight.csv"))?));
    let _ = std::fs::remove_dir_all(&dir);
    let t = read?;
    let c = t.column("flight_cycles").ok_or("no flight_cycles column")?;
    let tc = t.column("takeoff_cycle").ok_or("no takeoff_cycle column")?;
    let flights = t
        .rows
        .iter()
        .filter(|r| r[c].is_finite())
        .map(|r| (r[tc] as u64, r[c]))
        .collect();
    Ok(Flights {
        flights,
        cycles: s.cycles,
        seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_scene_is_a_valid_edmd_scene_with_the_setting() {
        let s = Setting { tc: 3e-3, ..BASE };
        let sc = EdmdScene::from_file(&scene(s, 9).unwrap()).unwrap();
        assert_eq!(sc.cycles(), 40);
        assert!(sc.config.friction.is_some());
        assert_eq!(sc.config.contact_time, 3e-3);
        assert_eq!(sc.config.plate_tol, 1e-12);
    }

    #[test]
    fn the_default_plan_shares_the_base_runs() {
        // t_c = 1e-4, plate_tol = 1e-12, the 7σ box and every prefix are the
        // base runs: 1 + 4 + 4 + 3 distinct settings.
        let p = Plan::default();
        assert_eq!(p.settings().len(), 12);
        assert_eq!(p.runs(), 96);
    }

    #[test]
    fn a_prefix_counts_the_flights_after_the_transient_and_before_it_ends() {
        let f = Flights {
            flights: vec![(4, 9.0), (5, 1.0), (6, 2.0), (7, 4.0)],
            cycles: 8,
            seconds: 1.0,
        };
        assert_eq!(f.mean(7), 1.5);
        assert_eq!(f.mean(8), 7.0 / 3.0);
        assert!(f.mean(5).is_nan());
    }
}
