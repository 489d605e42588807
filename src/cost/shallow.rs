//! Work-precision of the shallow-layer model: how well direct simulation
//! recovers the linear theory's selected wavelength λ and onset Γc, against the
//! wall time it costs, over the grid size and the time step.
//!
//! Reference: the Floquet analysis (exact 2 × 2 maps per mode) at the default
//! parameters, f* = 0.44: the fastest wavelength at Γ = 3 and the onset Γc with
//! its critical wavenumber k_c.
//! - λ: the growth per cycle of single modes at k₀ and k₀(1 ± 0.1) (each in a
//!   1D box of one wavelength), k₀ the Floquet fastest mode at Γ = 3; the vertex
//!   of the parabola through them.
//! - Γc: the growth of the critical mode at Γc ± 0.01, interpolated linearly
//!   to zero.
//!
//! The reference applies the same estimators to the Floquet growth rates, so
//! the error is the discretisation error alone (not the estimators' own).
//!
//! Knobs: cells per wavelength (at 400 steps per cycle) and the smallest number
//! of steps per cycle (at 64 cells per wavelength).

use super::Point;
use crate::shallow::Numerics;
use crate::shallow::scheme::Field;
use crate::shallow::sim::{self, Layer};
use crate::shallow::{Cycle, ShallowError, ShallowParams, analysis, linear};
use std::f64::consts::TAU;
use std::time::Instant;

/// Cells per wavelength swept.
pub const CELLS: [usize; 5] = [8, 16, 32, 64, 128];
/// Smallest steps per cycle swept.
pub const STEPS: [usize; 5] = [12, 25, 50, 100, 200];
const F_STAR: f64 = 0.44;
const GAMMA: f64 = 3.0;

/// The reference values: (λ/h at Γ = 3, Γc, k_c).
pub fn reference() -> Result<(f64, f64, f64), ShallowError> {
    let p = ShallowParams {
        gamma: GAMMA,
        f_star: F_STAR,
        ..ShallowParams::default()
    };
    let (k, _) = linear::most_unstable(&Cycle::new(&p)?, analysis::K_MAX);
    let on = linear::onset(&p, analysis::K_MAX, analysis::D_GAMMA)?
        .ok_or(ShallowError::UnstableAtStart { k, gamma: GAMMA })?;
    Ok((TAU / k, on.gamma_c, on.k_c))
}

/// Vertex of the parabola through growth rates `g` at k₀(1 − δ), k₀, k₀(1 + δ).
fn parabola_peak(k0: f64, g: [f64; 3]) -> f64 {
    let shift = 0.5 * (g[0] - g[2]) / (g[0] + g[2] - 2.0 * g[1]);
    k0 * (1.0 + DELTA * shift)
}

const DELTA: f64 = 0.1;

/// λ from three single-mode growth rates (`rate(Γ, k)`) around `k0`.
fn lambda_estimate(
    k0: f64,
    mut rate: impl FnMut(f64) -> Result<f64, ShallowError>,
) -> Result<f64, ShallowError> {
    let g = [
        rate(k0 * (1.0 - DELTA))?,
        rate(k0)?,
        rate(k0 * (1.0 + DELTA))?,
    ];
    Ok(TAU / parabola_peak(k0, g))
}

/// Γc by linear interpolation to zero growth between Γc₀ ± 0.01.
fn gamma_c_estimate(
    gc0: f64,
    mut rate: impl FnMut(f64) -> Result<f64, ShallowError>,
) -> Result<f64, ShallowError> {
    let d = 0.01;
    let (s0, s1) = (rate(gc0 - d)?, rate(gc0 + d)?);
    Ok(gc0 - d + 2.0 * d * (-s0) / (s1 - s0))
}

fn floquet_rate(gamma: f64, k: f64) -> Result<f64, ShallowError> {
    let p = ShallowParams {
        gamma,
        f_star: F_STAR,
        ..ShallowParams::default()
    };
    Ok(Cycle::new(&p)?.multiplier(k).growth_rate())
}

fn growth_direct(
    gamma: f64,
    k: f64,
    cells: usize,
    numerics: Numerics,
) -> Result<f64, ShallowError> {
    let p = ShallowParams {
        gamma,
        f_star: F_STAR,
        ..ShallowParams::default()
    };
    let cycle = Cycle::new(&p)?;
    let period = cycle.period_cycles as f64;
    let mut f = Field::flat(cells, 1, TAU / k, 1.0);
    for i in 0..cells {
        f.h[i] += 1e-7 * (k * (i as f64 + 0.5) * f.dx).cos();
    }
    let mut layer = Layer::new(cycle, f, numerics);
    layer.advance_period();
    let a0 = sim::mode_x(&layer.field, 1).0;
    layer.advance_period();
    let a1 = sim::mode_x(&layer.field, 1).0;
    Ok((a1 / a0).abs().ln() / period)
}

/// Runs the sweep; `tick` is called after each point. The error is that of
/// the direct-simulation estimate against the same estimator applied to the
/// Floquet growth rates, so that only the discretisation error remains.
pub fn sweep(mut tick: impl FnMut()) -> Result<Vec<Point>, ShallowError> {
    let (lam0, gc0, kc) = reference()?;
    let k0 = TAU / lam0;
    let lam = lambda_estimate(k0, |k| floquet_rate(GAMMA, k))?;
    let gc = gamma_c_estimate(gc0, |g| floquet_rate(g, kc))?;
    let base = Numerics::default();
    let mut points = Vec::new();
    let mut push = |curve: &str, setting: f64, error: f64, seconds: f64| {
        points.push(Point {
            curve: curve.into(),
            setting,
            error,
            stat: None,
            seconds,
        });
    };
    for &c in &CELLS {
        let num = Numerics {
            min_steps: 400,
            ..base
        };
        let t = Instant::now();
        let l = lambda_estimate(k0, |k| growth_direct(GAMMA, k, c, num))?;
        push(
            "lambda (relative) vs cells",
            c as f64,
            (l / lam - 1.0).abs(),
            t.elapsed().as_secs_f64(),
        );
        let t = Instant::now();
        let g = gamma_c_estimate(gc0, |g| growth_direct(g, kc, c, num))?;
        push(
            "gamma_c vs cells",
            c as f64,
            (g - gc).abs(),
            t.elapsed().as_secs_f64(),
        );
        tick();
    }
    for &s in &STEPS {
        let num = Numerics {
            min_steps: s,
            ..base
        };
        let t = Instant::now();
        let l = lambda_estimate(k0, |k| growth_direct(GAMMA, k, 64, num))?;
        push(
            "lambda (relative) vs steps",
            s as f64,
            (l / lam - 1.0).abs(),
            t.elapsed().as_secs_f64(),
        );
        let t = Instant::now();
        let g = gamma_c_estimate(gc0, |g| growth_direct(g, kc, 64, num))?;
        push(
            "gamma_c vs steps",
            s as f64,
            (g - gc).abs(),
            t.elapsed().as_secs_f64(),
        );
        tick();
    }
    Ok(points)
}
