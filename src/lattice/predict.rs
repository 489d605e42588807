//! The lattice model run with a measured crystal's springs and bath, and
//! measured as the crystal was: the prediction a measured crystal is held to.
//!
//! A [`CrystalReport`] with dynamics gives everything the model needs, in the
//! units of the record (length as the tracks', time as their frames'):
//! - the springs: `K1 = m Ω²` from the oscillator law's `Ω = √(K1/m)` (with
//!   `m = 1`, the mass sets only the unit of temperature), and `K2 = (K2/K1) K1`
//!   with the ratio of the statics, which fix the variances;
//! - the bath: the law's damping rate `γ`, and the temperature from the mode
//!   energy by equipartition, `T = K1/(K1/T)`, `K1/T` being the statics' fit
//!   of the mode variances;
//! - the detection: white noise of the fitted variance per component, added
//!   to every recorded position.
//!
//! The model is the `n × n` square lattice with `n²` nearest the measured
//! sites (the measured crystal may sit in its box at an angle, `m² + n'² = N`;
//! the Lindemann ratio and the law's frequencies do not depend on which
//! wavevectors the box allows, beyond the finite-size terms). It runs in the
//! BAOAB bath with frames at the measured spacing, and its tracks go through
//! the same [`crystal_modes`]: the prediction is the model's crystal report.

use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

use super::crystal::{CrystalReport, crystal_modes};
use super::fit::TrackRow;
use super::run::{Record, RunSpec, run};
use super::{Langevin, LatticeError, LatticeParams};
use crate::seed::rng;

/// Steps per frame of the model run.
const STEPS_PER_FRAME: usize = 20;
/// Equilibration, in relaxation times of the slowest mode.
const EQUILIBRATE_RELAXATIONS: f64 = 20.0;

/// The model a measured crystal predicts, and what it measures.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The lattice: springs from the measurement.
    pub params: LatticeParams,
    /// The bath: damping and temperature from the measurement.
    pub bath: Langevin,
    /// Detection-noise variance per component added to the positions.
    pub noise_variance: f64,
    /// The model's tracks analysed as the measured ones were.
    pub report: CrystalReport,
}

/// Runs the model of `measured` (which must have dynamics) for `frames`
/// frames at its frame spacing, random stream `seed`, and analyses its tracks.
pub fn predict(
    measured: &CrystalReport,
    frames: usize,
    seed: u64,
) -> Result<Prediction, LatticeError> {
    let law = measured.dynamics.ok_or_else(|| {
        LatticeError::Fit("the crystal's dynamics were not fitted: nothing to predict from".into())
    })?;
    let n = (measured.sites as f64).sqrt().round().max(4.0) as usize;
    let a = measured.lattice_constant;
    let k1 = law.omega * law.omega;
    let params = LatticeParams {
        n,
        a,
        m: 1.0,
        k1,
        k2: measured.k2_over_k1 * k1,
        beta: None,
        modulation: None,
    };
    let bath = Langevin {
        gamma: law.damping,
        temperature: k1 / measured.k1_over_t,
    };
    // The slowest mode, the longest wave along [10]: ω² ≥ 4 K1 sin²(π/n)/m.
    let w2_min = 4.0 * k1 * (PI / n as f64).sin().powi(2);
    let relaxation = (bath.gamma / w2_min).max(2.0 / bath.gamma);
    let dt = measured.dt / STEPS_PER_FRAME as f64;
    let spec = RunSpec {
        dt,
        equilibrate: (EQUILIBRATE_RELAXATIONS * relaxation / dt).ceil() * dt,
        duration: frames as f64 * measured.dt,
        sample_every: STEPS_PER_FRAME,
        seed,
    };
    let record = Record {
        tracks: true,
        ..Record::default()
    };
    let result = run(
        &params,
        Some(&bath),
        bath.temperature,
        &spec,
        record,
        |_| {},
    )?;
    let mut noise_rng = rng(seed, 1);
    let noise = Normal::new(0.0, measured.noise_variance.max(0.0).sqrt())
        .map_err(|e| LatticeError::Fit(format!("detection noise: {e}")))?;
    let mut rows = Vec::with_capacity(result.tracks.len() * n * n);
    for (f, sites) in result.tracks.iter().enumerate() {
        let time = f as f64 * measured.dt;
        for (id, [x, y]) in sites.iter().enumerate() {
            rows.push(TrackRow {
                time,
                id: id as u64,
                x: x + noise.sample(&mut noise_rng),
                y: y + noise.sample(&mut noise_rng),
            });
        }
    }
    let report = crystal_modes(&rows, n as f64 * a)?;
    Ok(Prediction {
        params,
        bath,
        noise_variance: measured.noise_variance,
        report,
    })
}
