//! Work–precision of the oscillon-lattice integrators against the time step.
//!
//! - `verlet`: anharmonic 32 × 32 lattice (`β = 1`) from a fixed random state to
//!   `t = 20`; error = rms distance of the displacements from a run at `dt/8` of the
//!   finest step, relative to the rms displacement. Second order: error ∝ dt².
//! - `baoab`: harmonic 32 × 32 lattice in a bath (`γ = 1`, `T = 0.05`), 200 time units
//!   of sampling after equilibration; error = `|T_kin/T − 1|`, which BAOAB biases by
//!   the mode average of `ω² dt²/4`, down to a sampling floor of about 2·10⁻³.

use rand_distr::{Distribution, StandardNormal};
use std::time::Instant;

use super::Point;
use crate::lattice::{Langevin, Lattice, LatticeParams};
use crate::seed::rng;

fn params(beta: Option<f64>) -> LatticeParams {
    LatticeParams {
        n: 32,
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta,
        modulation: None,
    }
}

/// Time steps swept (largest first); all satisfy `ω_max dt < 2` for the test lattice.
pub const STEPS: [f64; 5] = [0.4, 0.2, 0.1, 0.05, 0.025];

/// Run both curves over [`STEPS`].
pub fn work_precision() -> Vec<Point> {
    let mut out = verlet_curve();
    out.extend(baoab_curve());
    out
}

fn verlet_curve() -> Vec<Point> {
    let p = params(Some(1.0));
    let sites = p.n * p.n;
    let mut r = rng(31, 0);
    let mut draw = || -> [f64; 2] {
        let x: f64 = StandardNormal.sample(&mut r);
        let y: f64 = StandardNormal.sample(&mut r);
        [0.1 * x, 0.1 * y]
    };
    let u0: Vec<[f64; 2]> = (0..sites).map(|_| draw()).collect();
    let v0: Vec<[f64; 2]> = (0..sites).map(|_| draw()).collect();
    let t_end = 20.0;
    let integrate = |dt: f64| -> (Vec<[f64; 2]>, f64) {
        let mut l = Lattice::new(p);
        l.set_state(&u0, &v0);
        let steps = (t_end / dt).round() as usize;
        let start = Instant::now();
        for _ in 0..steps {
            l.verlet_step(dt);
        }
        (l.displacements().to_vec(), start.elapsed().as_secs_f64())
    };
    let finest = STEPS[STEPS.len() - 1];
    let (reference, _) = integrate(finest / 8.0);
    let scale = (reference
        .iter()
        .map(|u| u[0] * u[0] + u[1] * u[1])
        .sum::<f64>()
        / sites as f64)
        .sqrt();
    STEPS
        .iter()
        .map(|&dt| {
            let (u, seconds) = integrate(dt);
            let d2 = u
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
                .sum::<f64>()
                / sites as f64;
            Point {
                curve: "verlet: trajectory, anharmonic".into(),
                setting: dt,
                error: d2.sqrt() / scale,
                stat: None,
                seconds,
            }
        })
        .collect()
}

fn baoab_curve() -> Vec<Point> {
    let p = params(None);
    let bath = Langevin {
        gamma: 1.0,
        temperature: 0.05,
    };
    STEPS
        .iter()
        .enumerate()
        .map(|(i, &dt)| {
            let mut l = Lattice::new(p);
            let mut r = rng(32, i as u64);
            let start = Instant::now();
            l.randomize_velocities(bath.temperature, &mut r);
            let every = (1.0 / dt).round() as usize;
            let eq = (10.0 / dt).round() as usize;
            for _ in 0..eq {
                l.baoab_step(dt, &bath, &mut r);
            }
            let samples = 200;
            let mut sum = 0.0;
            for _ in 0..samples {
                for _ in 0..every {
                    l.baoab_step(dt, &bath, &mut r);
                }
                sum += l.kinetic_temperature() / bath.temperature;
            }
            let seconds = start.elapsed().as_secs_f64();
            let mean = sum / samples as f64;
            Point {
                curve: "baoab: kinetic temperature".into(),
                setting: dt,
                error: (mean - 1.0).abs(),
                stat: None,
                seconds,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Verlet curve falls as dt² and the BAOAB bias shrinks with dt.
    #[test]
    fn curves_show_the_orders() {
        let points = work_precision();
        let verlet: Vec<&Point> = points
            .iter()
            .filter(|p| p.curve.starts_with("verlet"))
            .collect();
        assert_eq!(verlet.len(), STEPS.len());
        for w in verlet.windows(2) {
            let ratio = w[0].error / w[1].error;
            assert!((3.0..5.0).contains(&ratio), "verlet ratio {ratio}: {w:?}");
        }
        let baoab: Vec<&Point> = points
            .iter()
            .filter(|p| p.curve.starts_with("baoab"))
            .collect();
        // Predicted bias at dt = 0.4: <ω²> dt²/4 = 3 · 0.16 / 4 = 0.12.
        assert!((baoab[0].error - 0.12).abs() < 0.02, "{:?}", baoab[0]);
        assert!(baoab[0].error > 3.0 * baoab[2].error, "{baoab:?}");
    }
}
