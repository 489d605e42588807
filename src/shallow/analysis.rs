//! What the model predicts: the selected wavelength, the onset, the neutral
//! curve and the dispersion relation λ(f*) against Umbanhowar & Swinney.

use super::linear;
use super::{Cycle, ShallowError, ShallowParams};
use serde::Serialize;
use std::f64::consts::TAU;

/// Largest wavenumber searched (units 1/h₀): λ down to 2π/20 ≈ 0.3 h₀.
pub const K_MAX: f64 = 20.0;

/// Most wavenumbers on a neutral curve.
pub const MAX_POINTS: usize = 10_000;

/// Γ resolution of the coarse scan before bisection in neutral-curve searches.
pub const D_GAMMA: f64 = 0.02;

/// The empirical wavelength law λ/h = 1 + 1.1 f*^−1.32 (Umbanhowar & Swinney,
/// Physica A 288, 344, 2000).
pub fn law_lambda_over_h(f_star: f64) -> f64 {
    1.0 + 1.1 * f_star.powf(-1.32)
}

/// The model's wavelength prediction at one drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wavelength {
    /// f*.
    pub f_star: f64,
    /// Γ at which the fastest mode is taken.
    pub gamma: f64,
    /// Depth h/σ, used only to express λ in grain diameters.
    pub depth: f64,
    /// Most unstable wavelength at Γ, in units of h (NaN if every mode decays).
    pub lambda_over_h: f64,
    /// The same in grain diameters.
    pub lambda_sigma: f64,
    /// Its growth rate per drive cycle, ln|μ| / period.
    pub growth_per_cycle: f64,
    /// Real part of its Floquet multiplier over one orbit period.
    pub multiplier_re: f64,
    /// Imaginary part.
    pub multiplier_im: f64,
    /// Period of the standing wave in drive cycles (2 = f/2), if it is one.
    pub pattern_period: Option<u64>,
    /// Onset Γc: the minimum of the neutral curve (NaN if none below Γ = 3.7).
    pub gamma_c: f64,
    /// Critical wavelength at onset, units of h.
    pub lambda_c_over_h: f64,
    /// Umbanhowar–Swinney λ/h at this f*.
    pub law_lambda_over_h: f64,
}

/// Wavelength and onset at `p` (Γ = `p.gamma` for the fastest mode).
pub fn wavelength(p: &ShallowParams, depth: f64) -> Result<Wavelength, ShallowError> {
    crate::error::require(
        "depth",
        depth,
        "0 < depth <= 1000 (grain diameters)",
        depth > 0.0 && depth <= 1000.0,
    )?;
    let cycle = Cycle::new(p)?;
    let (k, mu) = linear::most_unstable(&cycle, K_MAX);
    let unstable = mu.modulus() > 1.0;
    let lambda = if unstable { TAU / k } else { f64::NAN };
    let onset = linear::onset(p, K_MAX, D_GAMMA)?;
    Ok(Wavelength {
        f_star: p.f_star,
        gamma: p.gamma,
        depth,
        lambda_over_h: lambda,
        lambda_sigma: lambda * depth,
        growth_per_cycle: mu.growth_rate(),
        multiplier_re: mu.re,
        multiplier_im: mu.im,
        pattern_period: mu.pattern_period(),
        gamma_c: onset.map_or(f64::NAN, |o| o.gamma_c),
        lambda_c_over_h: onset.map_or(f64::NAN, |o| TAU / o.k_c),
        law_lambda_over_h: law_lambda_over_h(p.f_star),
    })
}

/// [`wavelength`], refusing a Γ below onset, where every mode decays and no
/// wavelength is selected ([`ShallowError::BelowOnset`] gives Γc).
pub fn selected_wavelength(p: &ShallowParams, depth: f64) -> Result<Wavelength, ShallowError> {
    let w = wavelength(p, depth)?;
    if w.lambda_over_h.is_finite() {
        return Ok(w);
    }
    let onset = if w.gamma_c.is_finite() {
        format!("gamma_c = {:.4}", w.gamma_c)
    } else {
        format!("(no onset found up to gamma = {})", linear::GAMMA_MAX)
    };
    Err(ShallowError::BelowOnset {
        gamma: p.gamma,
        f_star: p.f_star,
        onset,
        modulus: w.multiplier_re.hypot(w.multiplier_im),
    })
}

/// The dispersion relation: [`wavelength`] at each f* (in parallel).
pub fn dispersion(
    base: &ShallowParams,
    f_stars: &[f64],
    depth: f64,
) -> Result<Vec<Wavelength>, ShallowError> {
    use rayon::prelude::*;
    f_stars
        .par_iter()
        .map(|&f_star| wavelength(&ShallowParams { f_star, ..*base }, depth))
        .collect()
}

/// The f* values of the standard comparison, 0.2, 0.25, …, 0.8.
pub fn standard_f_stars() -> Vec<f64> {
    (0..=12).map(|i| 0.2 + 0.05 * i as f64).collect()
}

/// Root-mean-square of ln(λ_model/λ_law) over the rows with an unstable mode.
pub fn rms_log_error(rows: &[Wavelength]) -> f64 {
    let logs: Vec<f64> = rows
        .iter()
        .filter(|r| r.lambda_over_h.is_finite())
        .map(|r| (r.lambda_over_h / r.law_lambda_over_h).ln())
        .collect();
    (logs.iter().map(|x| x * x).sum::<f64>() / logs.len().max(1) as f64).sqrt()
}

/// The neutral curve Γc(k) on `n` wavenumbers in (0, `k_max`], Γ ≤ 3.7.
pub fn neutral(
    base: &ShallowParams,
    k_max: f64,
    n: usize,
) -> Result<Vec<linear::NeutralPoint>, ShallowError> {
    crate::error::require_count("points", n as u64, 2, MAX_POINTS as u64, "")?;
    crate::error::require(
        "k_max",
        k_max,
        "0 < k_max <= 100",
        k_max > 0.0 && k_max <= 100.0,
    )?;
    let ks: Vec<f64> = (1..=n).map(|i| k_max * i as f64 / n as f64).collect();
    linear::neutral_curve(base, &ks, D_GAMMA)
}

/// Box of the saturated-pattern measurement, in fastest linear wavelengths:
/// not an integer, so that the fastest mode itself is not one of the box's.
pub const SATURATED_BOX: f64 = 30.5;

/// Drive cycles of the saturated-pattern measurement.
pub const SATURATED_CYCLES: u64 = 200;

/// The wavelength the nonlinear model settles on, from the direct simulation
/// of a 1D layer [`SATURATED_BOX`] fastest linear wavelengths long (4 cells
/// per h₀), started from noise of amplitude 10⁻³ (PCG-64 stream `seed`) and
/// run for [`SATURATED_CYCLES`] cycles: the power-weighted mean wavenumber of
/// the contiguous shells around the strongest one holding at least half its
/// power. Returns λ/h (NaN below onset, where the layer stays flat).
pub fn saturated_wavelength(p: &ShallowParams, seed: u64) -> Result<f64, ShallowError> {
    use super::scheme::Field;
    use super::sim::{Layer, add_noise, shell_power};
    let cycle = Cycle::new(p)?;
    let (k, mu) = linear::most_unstable(&cycle, K_MAX);
    if mu.modulus() <= 1.0 {
        return Ok(f64::NAN);
    }
    let lx = SATURATED_BOX * TAU / k;
    let cells = (4.0 * lx).ceil() as usize;
    let mut field = Field::flat(cells, 1, lx, 1.0);
    add_noise(&mut field, 1e-3, seed);
    let mut layer = Layer::new(cycle, field, super::Numerics::default());
    while layer.cycles_done < SATURATED_CYCLES {
        layer.advance_period();
    }
    let power = shell_power(&layer.field);
    let top = (1..power.len())
        .max_by(|&a, &b| power[a].total_cmp(&power[b]))
        .unwrap_or(1);
    let half = 0.5 * power[top];
    let lo = (1..=top)
        .rev()
        .take_while(|&m| power[m] >= half)
        .last()
        .unwrap_or(top);
    let hi = (top..power.len())
        .take_while(|&m| power[m] >= half)
        .last()
        .unwrap_or(top);
    let (sum_mp, sum_p) = (lo..=hi).fold((0.0, 0.0), |(a, b), m| {
        (a + m as f64 * power[m], b + power[m])
    });
    Ok(lx / (sum_mp / sum_p))
}
