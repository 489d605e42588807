//! Each deterministic ETD scheme converges at its formal order on a nonlinear
//! run, and stays stable (and accurate on the slow dynamics) at time steps
//! hundreds of times the explicit stability limit of the finest grid.

use std::f64::consts::PI;

use shaken::swift_hohenberg::{Grid, Numerics, Scheme, ShParams, Solver};

fn nonlinear_params() -> ShParams {
    let mut p = ShParams::standard(0.3);
    p.g2 = 0.5;
    p
}

/// Smooth start: a few modes of amplitude 0.3 on a 4 × 4 wavelength box.
fn start(grid: &Grid) -> Vec<f64> {
    (0..grid.n_points())
        .map(|i| {
            let (x, y) = (
                (i % grid.nx) as f64 * grid.dx(),
                (i / grid.nx) as f64 * grid.dy(),
            );
            let k = 2.0 * PI / grid.lx;
            0.3 * ((4.0 * k * x).cos() + (3.0 * k * x + 2.0 * k * y).sin() + 0.5 * (k * y).cos())
        })
        .collect()
}

fn solve(grid: Grid, scheme: Scheme, dt: f64, time: f64) -> Vec<f64> {
    let num = Numerics {
        dt,
        scheme,
        dealias: true,
    };
    let mut s = Solver::new(grid, &nonlinear_params(), num, 0).unwrap();
    s.set_field(&start(&grid)).unwrap();
    s.run((time / dt).round() as u64);
    s.field()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Max-norm errors at `time` against an ETDRK4 run with `time/4096` steps.
fn errors(grid: Grid, scheme: Scheme, steps: &[f64], time: f64) -> (Vec<f64>, Vec<f64>) {
    let reference = solve(grid, Scheme::Etdrk4, time / 4096.0, time);
    let errs: Vec<f64> = steps
        .iter()
        .map(|&n| max_diff(&solve(grid, scheme, time / n, time), &reference))
        .collect();
    let orders = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    (errs, orders)
}

#[test]
fn schemes_converge_at_their_order() {
    // 4 × 4 wavelengths on 16² points, dealiased: max|L|·dt ≤ 3 over the steps
    // used, so every scheme is in its asymptotic regime.
    let l = 4.0 * 2.0 * PI;
    let grid = Grid::new(16, 16, l, l).unwrap();
    for scheme in Scheme::ALL {
        let (errs, orders) = errors(grid, scheme, &[16.0, 32.0, 64.0, 128.0], 4.0);
        eprintln!(
            "{}: errors {errs:?}, observed orders {orders:?}",
            scheme.name()
        );
        let want = f64::from(scheme.order());
        for o in &orders {
            assert!(
                (o - want).abs() < 0.2,
                "{scheme:?}: orders {orders:?}, errors {errs:?}"
            );
        }
    }
}

#[test]
fn etdrk4_order_reduction_on_a_stiff_grid_recovers() {
    // 64² points (max|L| ≈ 1.6e4): while max|L|·dt ≫ 1 Cox–Matthews ETDRK4
    // shows the stiff order reduction described by Hochbruck & Ostermann
    // (SIAM J. Numer. Anal. 43, 1069, 2005); the observed order rises towards 4
    // as dt falls. Measured: 2.5, 2.8, 3.3, 3.6 for 16..256 steps.
    let l = 4.0 * 2.0 * PI;
    let grid = Grid::new(64, 64, l, l).unwrap();
    let (errs, orders) = errors(grid, Scheme::Etdrk4, &[16.0, 32.0, 64.0, 128.0, 256.0], 4.0);
    eprintln!("etdrk4 on 64²: errors {errs:?}, observed orders {orders:?}");
    assert!(orders.windows(2).all(|w| w[1] > w[0]), "{orders:?}");
    assert!(
        orders[0] > 2.0 && orders[orders.len() - 1] > 3.4,
        "{orders:?}"
    );
    // Still far more accurate than ETDRK2 at the same step.
    let (e2, _) = errors(grid, Scheme::Etdrk2, &[64.0], 4.0);
    assert!(
        errs[2] < 0.05 * e2[0],
        "etdrk4 {} vs etdrk2 {}",
        errs[2],
        e2[0]
    );
}

#[test]
fn stable_far_beyond_the_explicit_limit() {
    // 16 wavelengths on 128² (dx = λ/8): forward Euler would need dt < ~2e-3.
    let l = 16.0 * 2.0 * PI;
    let grid = Grid::new(128, 128, l, l).unwrap();
    let params = ShParams::standard(0.3);
    let run = |scheme: Scheme, dt: f64| {
        let mut s = Solver::new(
            grid,
            &params,
            Numerics {
                dt,
                scheme,
                dealias: false,
            },
            0,
        )
        .unwrap();
        s.set_random_field(0.05, 3);
        let limit = s.explicit_dt_limit();
        s.run((200.0 / dt).round() as u64);
        let f = s.field();
        assert!(
            f.iter().all(|v| v.is_finite()),
            "{scheme:?} dt = {dt}: not finite"
        );
        (s.rms(), limit)
    };
    let (fine, limit) = run(Scheme::Etdrk4, 0.05);
    // Saturated stripes/labyrinth: rms ≈ sqrt(4ε/3)/√2 ≈ 0.45.
    assert!((fine - 0.45).abs() < 0.05, "fine rms {fine}");
    for scheme in Scheme::ALL {
        let dt = 1.0;
        let (rms, _) = run(scheme, dt);
        eprintln!(
            "{}: dt = {dt} = {:.0}× the explicit limit {limit:.2e}: rms {rms:.4} (fine dt: {fine:.4})",
            scheme.name(),
            dt / limit
        );
        assert!(dt / limit > 300.0);
        assert!(
            (rms / fine - 1.0).abs() < 0.05,
            "{scheme:?}: rms {rms} vs {fine}"
        );
    }
}
