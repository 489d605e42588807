//! The one-loop (Hartree) shift of the distance from onset by the cubic term.
//!
//! # Derivation
//!
//! With `g2 = gs = 0` the solver integrates (its [`Coefficients`])
//! `∂t ψ = rψ − c(∇² + k0²)²ψ − g3ψ³ + η`, `<ηη> = 2d δδ`; in the standard form
//! `r = ε`, `c = 1`, `d = F`, in Goldman's form `r = ε/τ0`, `c = ξ0²/(4k0²τ0)`,
//! `d = F/τ0` and the cubic coefficient is `g3/τ0`.
//!
//! The Hartree closure keeps, of `ψ³`, the part that moves each Fourier mode
//! on its own: for a homogeneous Gaussian field Wick's theorem gives
//! `<ψ̂(k)* FT[ψ³](k)> = 3<ψ²><|ψ̂(k)|²>`, with `<ψ²>` the one-point variance,
//! so `ψ³ → 3<ψ²>ψ`. Each mode is then the linear Ornstein–Uhlenbeck process of
//! the module docs with the growth rate lowered by `3g3<ψ²>`, and its
//! structure factor is the linear one at a renormalised ε:
//!
//! ```text
//! S(k) = F/(−ε_R + ξ0²(k² − k0²)²/(4k0²)),   ε_R = ε − 3 g3 <ψ²>
//! ```
//!
//! (`ξ0 = 2k0` in the standard form; `τ0` cancels, so `ε`, `ε_R`, `F` and `g3`
//! are the user's in both forms). The cubic term is evaluated on the grid, so
//! `<ψ²>` is the grid's: by Parseval `<ψ²> = (1/V) Σ_k S(k)` over every
//! mode of the box, `k = 0` included. Since `S` depends on `ε_R`, the shift is
//! the root of
//!
//! ```text
//! ε_R = ε − (3 g3/V) Σ_k F/(−ε_R + ξ0²(k² − k0²)²/(4k0²)),
//! ```
//!
//! whose right side falls as `ε_R` rises towards the first mode's pole, so
//! there is exactly one root below every mode's `ξ0²(k² − k0²)²/(4k0²)`
//! ([`hartree`] finds it by bisection). The sum is the grid's version of
//! `<ψ²> = ∫ d²k/(2π)² S(k)`; in an infinite 2D box, with `a = √(−ε_R)`,
//! `b = ξ0/(2k0)` and `u = k²`,
//!
//! ```text
//! <ψ²> = (1/4π) ∫0^∞ du F/(a² + b²(u − k0²)²) = F/(4ab) · [1/2 + arctan(b k0²/a)/π]
//! ```
//!
//! ([`mean_square_2d`]), about `F/(4ab)` for `a ≪ b k0²`. At onset (ε = 0) this
//! gives `ε_R ≈ −(3g3F/(4b))^(2/3)`: the fluctuations push the instability to
//! `ε > 0` by an amount growing as `F^(2/3)`. On the grid of the README's run
//! (ε = −0.1, F = 10⁻³, 16 wavelengths on 64 points) the sum is 3% below the
//! integral, nearly all of it the integral's tail beyond the grid's
//! wavenumbers (`π/dx = 2k0` there); a larger box changes nothing, and half
//! the spacing brings the sum within 0.6% of the integral.
//!
//! # The stepper
//!
//! The exponential schemes evaluate the cubic term on states that do not yet
//! hold the step's noise, and the noise increment is the one of the bare rate
//! `L(k)`. With the closure above on each such state `x` (`N(x) = −3g3<x²>x`,
//! each with its own variance), a step is `Y → m_k Y + ξ` per mode, with `m_k`
//! the scheme's linear map and `ξ` the exact increment of the bare rate, so
//! the stationary `S_k = <|ξ|²>/(1 − m_k²)` ([`hartree_stepper`]). As
//! `dt → 0` this is the continuous-time result; at `dt = 1` the predictor
//! state of ETDRK2 (the deterministic step alone, in which the modes away
//! from the ring decay) has 40% less variance than ψ, and a fit of the
//! standard form sees only about 0.7 of the shift `3g3<ψ²>` (0.94 at
//! `dt = 0.1`; the README's table). ETD1, which evaluates the cubic term on
//! ψ alone, keeps 0.92 of it at `dt = 1`, ETDRK4 0.63 (the tests' runs).
//! Against runs the prediction holds to 2% while the shift is below a tenth
//! of |ε| and to 3% at half of it, the terms beyond one loop.
//!
//! Only the cubic term is covered: `g2` and `gs` must be zero.

use super::fit::{FitForm, MeasuredSpectrum, SpectrumFit, SpectrumFitError, fit_spectrum};
use super::observe::shell_width;
use super::{Coefficients, Grid, Numerics, ShParams, Solver, SolverError};
use crate::analysis::spectrum::{RadialProfile, radial_average};
use crate::error::ParamError;

/// The self-consistent one-loop spectrum of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Hartree {
    /// The grid.
    pub grid: Grid,
    /// The cubic coefficient `g3` (in ε units).
    pub g3: f64,
    /// The bare distance from onset ε.
    pub epsilon: f64,
    /// `<ψ²> = (1/V) Σ_k S(k)` over the grid.
    pub mean_square: f64,
    /// `ε_R = ε − 3 g3 <ψ²>`.
    pub epsilon_renormalised: f64,
    /// `S` of each stored mode (half-plane order of [`Grid::modes`]).
    pub s: Vec<f64>,
}

impl Hartree {
    /// The shift `3 g3 <ψ²> = ε − ε_R`.
    pub fn shift(&self) -> f64 {
        self.epsilon - self.epsilon_renormalised
    }

    /// `S` averaged over the shells a run's radial spectrum uses
    /// ([`super::observe::SpectrumAverage::radial`]), the `k = 0` shell left out.
    pub fn radial(&self) -> RadialProfile {
        let modes = self
            .grid
            .modes()
            .zip(&self.s)
            .map(|((kx, ky, w), &s)| (kx.hypot(ky), s, w));
        let mut r = radial_average(modes, shell_width(&self.grid));
        if r.k.first() == Some(&0.0) {
            r.k.remove(0);
            r.value.remove(0);
            r.weight.remove(0);
        }
        r
    }

    /// The standard-form fit of this spectrum binned as a run's
    /// ([`Hartree::radial`]) and weighted like `data`, a run on the same grid:
    /// each shell's error is the prediction times the data's relative error
    /// `S_err/S` there (equal relative errors without `S_err`). Its ε is the
    /// prediction for the ε fitted to `data`, shell-averaging bias included.
    pub fn fit_like(&self, data: &MeasuredSpectrum) -> Result<SpectrumFit, SpectrumFitError> {
        let r = self.radial();
        if r.k.len() != data.k.len() {
            return Err(SpectrumFitError::Shells {
                got: data.k.len(),
                want: r.k.len(),
            });
        }
        let s_err = data.s_err.as_ref().map(|e| {
            r.value
                .iter()
                .zip(e.iter().zip(&data.s))
                .map(|(p, (e, s))| p * e / s)
                .collect()
        });
        let binned = MeasuredSpectrum {
            k: r.k,
            s: r.value,
            s_err,
            mode_density: None,
        };
        fit_spectrum(&binned, FitForm::Standard)
    }
}

/// `<ψ²> = (1/V) Σ w S` over the stored modes (`w` their multiplicity).
fn grid_mean_square(grid: &Grid, s: &[f64]) -> f64 {
    let sum: f64 = grid.modes().zip(s).map(|((_, _, w), s)| w * s).sum();
    sum / grid.volume()
}

/// The coefficients of `params`, refused unless the cubic term is the only
/// nonlinearity and the noise is on.
fn cubic_only(params: &ShParams) -> Result<Coefficients, SolverError> {
    let c = params.coefficients()?;
    if c.g2 != 0.0 || c.gs != 0.0 {
        return Err(ParamError::Inconsistent(format!(
            "g2 = {}, gs = {}: the Hartree shift here covers the cubic term alone; set g2 = gs = 0",
            params.g2, params.gs
        ))
        .into());
    }
    if c.d == 0.0 {
        return Err(ParamError::Inconsistent(
            "noise = 0: without noise there are no fluctuations and no spectrum".into(),
        )
        .into());
    }
    Ok(c)
}

/// The self-consistent Hartree spectrum of the continuous-time equation on
/// `grid`: `ε_R = ε − 3g3<ψ²>` with `<ψ²>` summed over the grid's modes.
/// With `g3 = 0` it is the linear spectrum (and needs ε below every mode's
/// growth, a stationary state).
///
/// ```
/// use shaken::swift_hohenberg::hartree::{hartree, mean_square_2d};
/// use shaken::swift_hohenberg::{Grid, ShParams};
///
/// let p = ShParams { noise: 1e-3, ..ShParams::standard(-0.1) };
/// let l = 64.0 * std::f64::consts::TAU;
/// let h = hartree(&p, Grid::new(256, 256, l, l).unwrap()).unwrap();
/// assert!((h.shift() - 3.0 * h.mean_square).abs() < 1e-15);
/// // A large box holds the integral's value.
/// let m = mean_square_2d(&p, h.epsilon_renormalised);
/// assert!((h.mean_square / m - 1.0).abs() < 0.03);
/// ```
pub fn hartree(params: &ShParams, grid: Grid) -> Result<Hartree, SolverError> {
    let c = cubic_only(params)?;
    let rates: Vec<f64> = grid
        .modes()
        .map(|(kx, ky, _)| c.growth_rate(kx * kx + ky * ky))
        .collect();
    // Rate shift δ = −3 g3 <ψ²> (solver units); S_k = d/(−L_k − δ) needs δ below
    // every −L_k. h(δ) = δ + 3 g3 <ψ²>(δ) rises from −∞ to +∞ there: one root.
    let top = rates.iter().fold(f64::INFINITY, |m, &l| m.min(-l));
    let spectrum = |delta: f64| -> Vec<f64> { rates.iter().map(|l| c.d / (-l - delta)).collect() };
    let residual = |delta: f64| delta + 3.0 * c.g3 * grid_mean_square(&grid, &spectrum(delta));
    let delta = if c.g3 == 0.0 {
        if top <= 0.0 {
            return Err(ParamError::Inconsistent(format!(
                "epsilon = {} with g3 = 0: a mode grows, so there is no stationary spectrum",
                params.epsilon
            ))
            .into());
        }
        0.0
    } else {
        let mut lo = top.min(0.0) - 1.0;
        while residual(lo) >= 0.0 {
            lo = top - 2.0 * (top - lo);
        }
        let mut hi = top;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if residual(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    };
    let s = spectrum(delta);
    Ok(finish(params, grid, s))
}

/// The [`Hartree`] of spectrum `s` on `grid`: `<ψ²>` and `ε_R` from it.
fn finish(params: &ShParams, grid: Grid, s: Vec<f64>) -> Hartree {
    let mean_square = grid_mean_square(&grid, &s);
    Hartree {
        grid,
        g3: params.g3,
        epsilon: params.epsilon,
        mean_square,
        epsilon_renormalised: params.epsilon - 3.0 * params.g3 * mean_square,
        s,
    }
}

/// Most sweeps of the stepper's self-consistency.
const SWEEPS: usize = 1000;

/// The stationary spectrum the solver itself reaches with `numerics` under
/// the Hartree closure, each state the scheme evaluates the cubic term on
/// closed with its own variance (module docs); `mean_square` and
/// `epsilon_renormalised` are those of ψ. Starts from [`hartree`] and
/// iterates (damped) to self-consistency.
pub fn hartree_stepper(
    params: &ShParams,
    grid: Grid,
    numerics: Numerics,
) -> Result<Hartree, SolverError> {
    let start = hartree(params, grid)?;
    let c = cubic_only(params)?;
    let solver = Solver::new(grid, params, numerics, 0)?;
    let noise = solver.noise_variances();
    let n_stage = solver.stage_count();
    let v = grid.volume();
    let weights: Vec<f64> = grid.modes().map(|(_, _, w)| w / v).collect();
    let mut gains = vec![-3.0 * c.g3 * start.mean_square; n_stage];
    let mut stages = vec![0.0; n_stage];
    let mut s = start.s;
    for _ in 0..SWEEPS {
        let mut var = vec![0.0; n_stage];
        for (i, (&q, &w)) in noise.iter().zip(&weights).enumerate() {
            let m = solver.linearised_step(i, &gains, &mut stages);
            if m.abs() >= 1.0 {
                return Err(ParamError::Inconsistent(format!(
                    "the linearised step grows mode {i} (multiplier {m}): no stationary spectrum at dt = {}",
                    numerics.dt
                ))
                .into());
            }
            s[i] = q / (1.0 - m * m);
            for (acc, x) in var.iter_mut().zip(&stages) {
                *acc += w * x * x * s[i];
            }
        }
        let mut change = 0.0f64;
        for (g, x) in gains.iter_mut().zip(&var) {
            let next = 0.5 * (*g - 3.0 * c.g3 * x);
            change = change.max((next - *g).abs());
            *g = next;
        }
        if change <= 1e-14 * gains[0].abs() {
            return Ok(finish(params, grid, s));
        }
    }
    Err(ParamError::Inconsistent(format!(
        "the stepper's Hartree closure did not settle in {SWEEPS} sweeps (noise too strong for one loop?)"
    ))
    .into())
}

/// `<ψ²> = ∫ d²k/(2π)² S(k)` of the linear spectrum at `epsilon_r` (< 0) in
/// an infinite 2D box: `F/(4ab)·[1/2 + arctan(b k0²/a)/π]`, `a = √(−ε_R)`,
/// `b = ξ0/(2k0)` (1 in the standard form).
pub fn mean_square_2d(params: &ShParams, epsilon_r: f64) -> f64 {
    let b = match params.form {
        super::Form::Standard => 1.0,
        super::Form::Goldman { xi0, .. } => xi0 / (2.0 * params.k0),
    };
    let a = (-epsilon_r).sqrt();
    let k02 = params.k0 * params.k0;
    params.noise / (4.0 * a * b) * (0.5 + (b * k02 / a).atan() / std::f64::consts::PI)
}
