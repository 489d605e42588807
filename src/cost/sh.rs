//! Work-precision of the Swift–Hohenberg solver.
//!
//! Two families of curves on one deterministic nonlinear run (ε = 0.3,
//! g2 = 0.5, g3 = 1, 4 × 4 wavelengths, t = 8 from a smooth start):
//!
//! * time step: each scheme over dt = 8/16 … 8/512 on a 64² grid, error = max-norm
//!   of the field against ETDRK4 at dt = 8/4096;
//! * resolution: ETDRK4 at dt = 8/512 over N = 12 … 48 points per side, with and
//!   without the 2/3 rule, error = the largest difference of the continuum Fourier
//!   coefficients `ψ̂(k)/V` over the modes inside the coarse grid's 2/3-rule band,
//!   against N = 96 without dealiasing. On this smooth, resolved run the
//!   undealiased solver converges spectrally; the 2/3 rule drops real
//!   interactions between N/3 and N/2 and converges more slowly — it pays off on
//!   noisy, under-resolved fields, not here.

use std::f64::consts::PI;
use std::time::Instant;

use super::Point;
use crate::output::Progress;
use crate::swift_hohenberg::{Grid, Numerics, Scheme, ShParams, Solver, SolverError};

const TIME: f64 = 8.0;
/// Steps per run of the time-step curves.
pub const STEPS: [u32; 6] = [16, 32, 64, 128, 256, 512];
/// Grid sizes of the resolution curve.
pub const SIZES: [usize; 5] = [12, 16, 24, 32, 48];

/// Number of runs [`sweep`] makes (for a progress bar).
pub fn runs() -> u64 {
    (STEPS.len() * Scheme::ALL.len() + 2 * SIZES.len() + 2) as u64
}

fn params() -> ShParams {
    let mut p = ShParams::standard(0.3);
    p.g2 = 0.5;
    p
}

fn grid(n: usize) -> Result<Grid, SolverError> {
    let l = 4.0 * 2.0 * PI;
    Ok(Grid::new(n, n, l, l)?)
}

/// Runs to `TIME`; returns the solver and the wall time of the stepping.
fn solve(
    n: usize,
    scheme: Scheme,
    steps: u32,
    dealias: bool,
) -> Result<(Solver, f64), SolverError> {
    let g = grid(n)?;
    let dt = TIME / f64::from(steps);
    let mut s = Solver::new(
        g,
        &params(),
        Numerics {
            dt,
            scheme,
            dealias,
        },
        0,
    )?;
    let k = 2.0 * PI / g.lx;
    let f: Vec<f64> = (0..g.n_points())
        .map(|i| {
            let (x, y) = ((i % g.nx) as f64 * g.dx(), (i / g.nx) as f64 * g.dy());
            0.3 * ((4.0 * k * x).cos() + (3.0 * k * x + 2.0 * k * y).sin() + 0.5 * (k * y).cos())
        })
        .collect();
    s.set_field(&f)?;
    let start = Instant::now();
    s.run(u64::from(steps));
    Ok((s, start.elapsed().as_secs_f64()))
}

/// `ψ̂(k)/V = Y_k/(nx·ny)` at integer mode `(mx, my)`.
fn coefficient(s: &Solver, mx: usize, my: i64) -> rustfft::num_complex::Complex64 {
    let g = s.grid();
    let iy = my.rem_euclid(g.ny as i64) as usize;
    s.spectrum()[g.index(mx, iy)] / g.n_points() as f64
}

/// Runs every setting; one progress unit per run.
pub fn sweep(progress: &Progress) -> Result<Vec<Point>, SolverError> {
    let mut points = Vec::new();
    let (mut reference, _) = solve(64, Scheme::Etdrk4, 4096, false)?;
    let ref_field = reference.field();
    progress.inc(1);
    for scheme in Scheme::ALL {
        for &steps in &STEPS {
            let (mut s, seconds) = solve(64, scheme, steps, false)?;
            let error = s
                .field()
                .iter()
                .zip(&ref_field)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            points.push(Point {
                curve: format!("{} (dt)", scheme.name()),
                setting: TIME / f64::from(steps),
                error,
                stat: None,
                seconds,
            });
            progress.inc(1);
        }
    }
    let (fine, _) = solve(96, Scheme::Etdrk4, 512, false)?;
    progress.inc(1);
    for dealias in [false, true] {
        for &n in &SIZES {
            let (s, seconds) = solve(n, Scheme::Etdrk4, 512, dealias)?;
            // Modes inside the coarse grid's 2/3-rule band.
            let band = (n / 3) as i64;
            let mut error = 0.0f64;
            for mx in 0..=n / 3 {
                for my in -band..=band {
                    error =
                        error.max((coefficient(&s, mx, my) - coefficient(&fine, mx, my)).norm());
                }
            }
            let curve = if dealias {
                "etdrk4 dealiased (grid N)"
            } else {
                "etdrk4 (grid N)"
            };
            points.push(Point {
                curve: curve.into(),
                setting: n as f64,
                error,
                stat: None,
                seconds,
            });
            progress.inc(1);
        }
    }
    Ok(points)
}
