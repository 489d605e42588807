//! Melting: the sweep of friction μ through the Lindemann threshold γ = 0.1
//! (Bedanov et al. 1985; Zheng & Earnshaw 1998), one run per μ with the
//! structure recorded, and the job that reports and writes it.

use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

use super::dispersion::lindemann_analytic;
use super::figures::melt_figure;
use super::run::{Frame, Record, RunSpec, run};
pub use super::structure::{LINDEMANN_MELT, MeltPoint, MeltResult, crossing};
use super::{FrictionMap, LatticeError, LatticeParams};
use crate::error::{ParamError, require};
use crate::output::{Csv, Provenance};
use crate::scene::{BoxError, Job, RunContext, RunReport};

/// A sweep of friction μ through melting.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeltSweep {
    /// The lattice.
    pub lattice: LatticeParams,
    /// The μ → (damping, noise) map.
    pub friction: FrictionMap,
    /// Friction values to run (each `0 ≤ μ ≤ 2`).
    pub mu: Vec<f64>,
    /// How each point runs (the seed gives one stream per point).
    pub run: RunSpec,
}

impl MeltSweep {
    /// The shipped sweep (also `models/lattice-melt.toml`): the friction map
    /// measured on the bundled EDMD crystals (`shaken validate lattice`,
    /// [`crate::validate::lattice`]) in units of their lattice constant
    /// (21.01σ), the drive cycle and the peak mass. The springs are the μ = 0.5
    /// crystal's, whose variances they fit: `K1 = Ω² = 0.29013` from its
    /// `Ω = √(K1/m)`, `K2/K1 = 0.986`; the bath at μ = 0.35 and 0.5 is each
    /// crystal's damping (6.290 and 2.307 per cycle) and the temperature that
    /// gives its `K1/T` on these springs, `T = K1/((K1/T) a²)`
    /// (1.6353e-3 and 1.0633e-3). Harmonic (nothing measured a quartic
    /// term), 24 × 24, μ from 0 to 0.5; outside 0.35–0.5 the map is
    /// extrapolated.
    pub fn seed_defaults() -> Self {
        let k1 = 0.29013;
        Self {
            lattice: LatticeParams {
                n: 24,
                a: 1.0,
                m: 1.0,
                k1,
                k2: 0.28607,
                beta: None,
                modulation: None,
            },
            friction: FrictionMap::Measured {
                mu: vec![0.35, 0.5],
                gamma: vec![6.2901, 2.3073],
                temperature: vec![1.6353e-3, 1.0633e-3],
            },
            mu: (0..=20).map(|i| 0.025 * i as f64).collect(),
            run: RunSpec {
                dt: 0.1,
                equilibrate: 1000.0,
                duration: 2000.0,
                sample_every: 20,
                seed: 2003,
            },
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.lattice.validate()?;
        self.friction.validate()?;
        self.run.validate(&self.lattice)?;
        if !(2..=1000).contains(&self.mu.len()) {
            return Err(ParamError::Inconsistent(format!(
                "`sweep.mu` needs 2 to 1000 friction values (each is a whole run), has {}",
                self.mu.len()
            )));
        }
        for &mu in &self.mu {
            require("sweep.mu", mu, "0 <= mu <= 2", (0.0..=2.0).contains(&mu))?;
        }
        Ok(())
    }

    /// Run every point (in parallel, stream `i` for point `i`) and locate the crossing.
    pub fn run(&self) -> Result<MeltResult, LatticeError> {
        self.validate()?;
        let mut mus = self.mu.clone();
        mus.sort_by(f64::total_cmp);
        let points: Result<Vec<MeltPoint>, LatticeError> = mus
            .par_iter()
            .enumerate()
            .map(|(i, &mu)| {
                let bath = self.friction.bath(mu, self.lattice.m);
                let spec = RunSpec {
                    seed: self.run.seed.wrapping_add(i as u64),
                    ..self.run
                };
                let r = run(
                    &self.lattice,
                    Some(&bath),
                    bath.temperature,
                    &spec,
                    Record {
                        dispersion: false,
                        structure: true,
                        tracks: false,
                    },
                    |_| {},
                )?;
                let mean = |f: &dyn Fn(&Frame) -> Option<f64>| {
                    r.frames.iter().filter_map(f).sum::<f64>() / r.frames.len().max(1) as f64
                };
                Ok(MeltPoint {
                    mu,
                    gamma: bath.gamma,
                    temperature: bath.temperature,
                    lindemann: r.lindemann,
                    lindemann_harmonic: lindemann_analytic(&self.lattice, bath.temperature),
                    defect_fraction: mean(&|f| f.defect_fraction),
                    bragg: mean(&|f| f.bragg),
                    ring: mean(&|f| f.ring),
                })
            })
            .collect();
        let points = points?;
        let mu_melt = crossing(&points);
        Ok(MeltResult { points, mu_melt })
    }
}

/// A friction sweep through melting.
#[derive(Debug, Clone)]
pub struct MeltJob {
    sweep: MeltSweep,
    csv: Option<PathBuf>,
    png: Option<PathBuf>,
    source: String,
}

impl MeltJob {
    /// The job of `sweep` (validated by [`MeltSweep::validate`]) writing its
    /// table to `csv` and its figure to `png`, their provenance naming `source`.
    pub fn new(sweep: MeltSweep, csv: Option<PathBuf>, png: Option<PathBuf>, source: &str) -> Self {
        Self {
            sweep,
            csv,
            png,
            source: source.to_string(),
        }
    }

    /// The shipped sweep ([`MeltSweep::seed_defaults`]) writing to `csv` and `png`.
    pub fn seed_defaults(csv: Option<PathBuf>, png: Option<PathBuf>, source: &str) -> Self {
        Self::new(MeltSweep::seed_defaults(), csv, png, source)
    }

    /// Run the sweep and write its outputs, returning the result too.
    pub fn execute(&self, ctx: &RunContext) -> Result<(MeltResult, RunReport), BoxError> {
        let r = self.sweep.run()?;
        let mut report = RunReport::default();
        report.lines.push(format!(
            "{:>6} {:>8} {:>11} {:>11} {:>11} {:>8} {:>9} {:>7}",
            "mu", "gamma", "T", "lindemann", "harmonic", "defects", "S(G)", "S(ring)"
        ));
        // One row per point, in the CSV's column order.
        let rows: Vec<[f64; 8]> = r
            .points
            .iter()
            .map(|p| {
                [
                    p.mu,
                    p.gamma,
                    p.temperature,
                    p.lindemann,
                    p.lindemann_harmonic.unwrap_or(f64::NAN),
                    p.defect_fraction,
                    p.bragg,
                    p.ring,
                ]
            })
            .collect();
        for &[mu, gamma, t, lindemann, harmonic, defects, bragg, ring] in &rows {
            report.lines.push(format!(
                "{mu:>6.3} {gamma:>8.3} {t:>11.4e} {lindemann:>11.4e} {harmonic:>11.4e} {defects:>8.3} {bragg:>9.3} {ring:>7.3}"
            ));
        }
        report.lines.push(match r.mu_melt {
            Some(mu) => format!("Lindemann ratio crosses {LINDEMANN_MELT} at mu = {mu:.4}"),
            None => format!("Lindemann ratio does not cross {LINDEMANN_MELT} in the sweep"),
        });
        let prov = Provenance::new(
            "oscillon lattice friction sweep through melting",
            &self.source,
        )
        .seed(self.sweep.run.seed)
        .with("n", self.sweep.lattice.n)
        .with("k1", self.sweep.lattice.k1)
        .with("k2", self.sweep.lattice.k2)
        .with("beta", self.sweep.lattice.beta.unwrap_or(0.0))
        .with("friction", self.sweep.friction.describe());
        if let Some(path) = &self.csv {
            let path = ctx.path(path);
            let mut csv = Csv::new(&[
                "mu",
                "gamma",
                "temperature",
                "lindemann",
                "lindemann_harmonic",
                "defect_fraction",
                "bragg",
                "ring",
            ]);
            for row in &rows {
                csv.push(row);
            }
            csv.write(&path, &prov)?;
            report.files.push(path);
        }
        if let Some(path) = &self.png {
            let path = ctx.path(path);
            melt_figure(&r).save(&path)?;
            report.files.push(path);
        }
        Ok((r, report))
    }
}

impl Job for MeltJob {
    fn summary(&self) -> String {
        format!(
            "lattice {n}×{n} friction sweep, {k} values of μ in [{lo}, {hi}], {map}",
            n = self.sweep.lattice.n,
            k = self.sweep.mu.len(),
            lo = self.sweep.mu.iter().copied().fold(f64::INFINITY, f64::min),
            hi = self
                .sweep
                .mu
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
            map = self.sweep.friction.describe()
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        Ok(self.execute(ctx)?.1)
    }
}
