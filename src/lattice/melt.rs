//! Melting: defects, the spatial spectrum, and the sweep of friction μ through the
//! Lindemann threshold γ = 0.1 (Bedanov et al. 1985; Zheng & Earnshaw 1998).

use rayon::prelude::*;
use serde::Serialize;

use super::dispersion::lindemann_analytic;
use super::run::{Record, RunSpec, run};
use super::{FrictionMap, LatticeError, LatticeParams};
use crate::error::{ParamError, require};

/// Lindemann ratio at which a two-dimensional solid melts.
pub const LINDEMANN_MELT: f64 = 0.1;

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

/// One point of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeltPoint {
    /// Friction.
    pub mu: f64,
    /// Damping it maps to.
    pub gamma: f64,
    /// Fluctuation level it maps to.
    pub temperature: f64,
    /// Time-averaged Lindemann ratio.
    pub lindemann: f64,
    /// The harmonic lattice's Lindemann ratio at that temperature (mode sum).
    pub lindemann_harmonic: Option<f64>,
    /// Mean defect fraction.
    pub defect_fraction: f64,
    /// Mean Bragg intensity `S(G)`.
    pub bragg: f64,
    /// Mean ring intensity `S(q)`, `|q| = 2π/a`, away from the Bragg directions.
    pub ring: f64,
}

/// Result of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeltResult {
    /// One point per μ, in increasing μ.
    pub points: Vec<MeltPoint>,
    /// μ where the Lindemann ratio crosses 0.1 (linear interpolation between the
    /// bracketing points), if it does.
    pub mu_melt: Option<f64>,
}

impl MeltSweep {
    /// The shipped sweep (also `models/lattice-melt.toml`): 24 × 24, `K1 = 1`,
    /// `K2 = 0.5`, `β = 1`, `γ(μ) = 0.05 + μ`, noise chosen so that the harmonic
    /// lattice reaches γ = 0.1 at μ = 0.1; μ from 0 to 0.5.
    pub fn seed_defaults() -> Self {
        let harmonic = LatticeParams {
            n: 24,
            a: 1.0,
            m: 1.0,
            k1: 1.0,
            k2: 0.5,
            beta: None,
            modulation: None,
        };
        // Lindemann ratio per unit T of the harmonic lattice (finite for K2 > 0).
        let per_t = lindemann_analytic(&harmonic, 1.0).unwrap_or(f64::INFINITY);
        let lattice = LatticeParams {
            beta: Some(1.0),
            ..harmonic
        };
        Self {
            lattice,
            friction: FrictionMap {
                gamma_floor: 0.05,
                gamma_per_mu: 1.0,
                noise: 2.0 * lattice.m * 0.15 * LINDEMANN_MELT / per_t,
            },
            mu: (0..=20).map(|i| 0.025 * i as f64).collect(),
            run: RunSpec {
                dt: 0.1,
                equilibrate: 150.0,
                duration: 600.0,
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
                let mean = |f: &dyn Fn(&super::run::Frame) -> Option<f64>| {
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

/// Linear interpolation of the first crossing of [`LINDEMANN_MELT`] in μ order.
pub fn crossing(points: &[MeltPoint]) -> Option<f64> {
    points.windows(2).find_map(|w| {
        let (p, q) = (w[0], w[1]);
        let (a, b) = (p.lindemann - LINDEMANN_MELT, q.lindemann - LINDEMANN_MELT);
        if a == 0.0 {
            Some(p.mu)
        } else if a * b < 0.0 {
            Some(p.mu + (q.mu - p.mu) * a / (a - b))
        } else {
            None
        }
    })
}
