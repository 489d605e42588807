//! Linear theory is exact: single Fourier modes grow at `ε − (k² − k0²)²`, and
//! below onset the time-averaged structure factor is `F/(−ε + (k² − k0²)²)`.

use std::f64::consts::PI;

use rustfft::num_complex::Complex64;
use shaken::analysis::peak::find_peak;
use shaken::swift_hohenberg::observe::SpectrumAverage;
use shaken::swift_hohenberg::{Form, Grid, Numerics, Scheme, ShParams, Solver};

/// Amplitude of `cos(kx x + ky y)` in a real field, by projection.
fn project(field: &[f64], grid: &Grid, kx: f64, ky: f64) -> f64 {
    let mut sum = 0.0;
    for iy in 0..grid.ny {
        for ix in 0..grid.nx {
            let ph = kx * ix as f64 * grid.dx() + ky * iy as f64 * grid.dy();
            sum += field[iy * grid.nx + ix] * ph.cos();
        }
    }
    2.0 * sum / grid.n_points() as f64
}

fn growth_rates_match(params: ShParams, amplitude: f64, tol: f64) {
    let grid2 = Grid::new(32, 16, 4.0 * 2.0 * PI, 2.0 * 2.0 * PI).unwrap();
    let grid1 = Grid::new(64, 1, 8.0 * 2.0 * PI, 1.0).unwrap();
    let coeff = params.coefficients().unwrap();
    for grid in [grid2, grid1] {
        for scheme in Scheme::ALL {
            let num = Numerics {
                dt: 0.37,
                scheme,
                dealias: false,
            };
            // Modes (mx, my) on the box, from inside to outside the unstable band.
            for &(mx, my) in &[(4usize, 0usize), (3, 1), (1, 0), (6, 2), (0, 3), (8, 0)] {
                if grid.is_1d() && my != 0 {
                    continue;
                }
                let (kx, ky) = (grid.kx(mx), if grid.is_1d() { 0.0 } else { grid.ky(my) });
                let mut s = Solver::new(grid, &params, num, 0).unwrap();
                let f0: Vec<f64> = (0..grid.n_points())
                    .map(|i| {
                        let (ix, iy) = (i % grid.nx, i / grid.nx);
                        amplitude * (kx * ix as f64 * grid.dx() + ky * iy as f64 * grid.dy()).cos()
                    })
                    .collect();
                s.set_field(&f0).unwrap();
                let idx = grid.index(mx, my);
                let y0 = s.spectrum()[idx];
                assert!((project(&s.field(), &grid, kx, ky) - amplitude).abs() < 1e-12 * amplitude);
                s.run(10);
                // The mode's own coefficient: a projection of the field would pick up
                // round-off from the slower-decaying harmonics the nonlinear terms make.
                let ratio = s.spectrum()[idx] / y0;
                assert!(ratio.im.abs() < 1e-12 * ratio.re.abs());
                let rate = ratio.re.ln() / s.time();
                let want = coeff.growth_rate(kx * kx + ky * ky);
                assert!(
                    (rate - want).abs() < tol,
                    "{scheme:?} {}D mode ({mx},{my}): rate {rate}, theory {want}",
                    if grid.is_1d() { 1 } else { 2 }
                );
            }
        }
    }
}

#[test]
fn single_modes_grow_at_the_linear_rate() {
    let mut p = ShParams::standard(0.2);
    p.g3 = 0.0;
    growth_rates_match(p, 1.0, 1e-10);
}

#[test]
fn small_modes_grow_at_the_linear_rate_with_nonlinear_terms_on() {
    // At amplitude 1e-6 the cubic shifts the rate by ~(3/4)g3·A² ≈ 1e-12 and the
    // quadratic only feeds other modes at O(1e-12).
    let mut p = ShParams::standard(0.2);
    p.g2 = 0.5;
    p.gs = 0.3;
    growth_rates_match(p, 1e-6, 1e-10);
}

#[test]
fn goldman_form_growth_rate() {
    let mut p = ShParams::standard(-0.1);
    p.g3 = 0.0;
    p.k0 = 1.3;
    p.form = Form::Goldman {
        xi0: 2.1,
        tau0: 0.7,
    };
    let c = p.coefficients().unwrap();
    for &k in &[0.0, 0.5, 1.3, 2.0] {
        let q: f64 = k * k - 1.3 * 1.3;
        let want = (-0.1 - 2.1 * 2.1 * q * q / (4.0 * 1.3 * 1.3)) / 0.7;
        assert!((c.growth_rate(k * k) - want).abs() < 1e-14);
    }
    growth_rates_match(p, 1.0, 1e-10);
}

/// Time-averaged radial S(k) of a run, with a batch-means standard error per shell.
struct Measured {
    k: Vec<f64>,
    s: Vec<f64>,
    err: Vec<f64>,
    theory: Vec<f64>,
}

/// Runs `batches × batch_time` after a transient of `10/|ε|`, sampling every step.
fn measure(
    params: ShParams,
    grid: Grid,
    scheme: Scheme,
    dt: f64,
    batches: usize,
    batch_time: f64,
    seed: u64,
) -> Measured {
    let num = Numerics {
        dt,
        scheme,
        dealias: false,
    };
    let mut s = Solver::new(grid, &params, num, seed).unwrap();
    s.run((10.0 / params.epsilon.abs() / dt).ceil() as u64);
    let per = (batch_time / dt).round() as u64;
    let mut means: Vec<Vec<f64>> = Vec::new();
    let mut total = SpectrumAverage::new(grid);
    for _ in 0..batches {
        let mut avg = SpectrumAverage::new(grid);
        for _ in 0..per {
            s.step();
            avg.sample(&s);
            total.sample(&s);
        }
        means.push(avg.radial().value);
    }
    let radial = total.radial();
    let theory = total.radial_of(|k| params.linear_structure_factor(k)).value;
    let nb = batches as f64;
    let err = (0..radial.k.len())
        .map(|i| {
            let m = radial.value[i];
            let var = means.iter().map(|b| (b[i] - m).powi(2)).sum::<f64>() / (nb - 1.0);
            (var / nb).sqrt()
        })
        .collect();
    Measured {
        k: radial.k,
        s: radial.value,
        err,
        theory,
    }
}

/// Largest relative deviation from theory over the shells above half the peak,
/// and the largest relative standard error there.
fn worst_over_peak(m: &Measured) -> (f64, f64) {
    let top = m.theory.iter().cloned().fold(0.0, f64::max);
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..m.k.len() {
        if m.theory[i] > 0.5 * top {
            worst.0 = worst.0.max((m.s[i] / m.theory[i] - 1.0).abs());
            worst.1 = worst.1.max(m.err[i] / m.theory[i]);
        }
    }
    worst
}

fn linear(epsilon: f64) -> ShParams {
    let mut p = ShParams::standard(epsilon);
    p.g3 = 0.0;
    p.noise = 1.0;
    p
}

/// 32 wavelengths on 128² points (dx = λ/4): ~200 modes in the shell at k0.
fn box32() -> Grid {
    let l = 32.0 * 2.0 * PI;
    Grid::new(128, 128, l, l).unwrap()
}

#[test]
fn structure_factor_matches_linear_theory_and_scales() {
    // Averaging time 400/|ε| (10 batches) after a 10/|ε| transient, dt = 1: the
    // OU step is exact, so dt only sets the sampling interval.
    let mut heights = Vec::new();
    let mut widths = Vec::new();
    let eps = [-0.2, -0.1, -0.05, -0.02];
    for (i, &e) in eps.iter().enumerate() {
        let m = measure(
            linear(e),
            box32(),
            Scheme::Etdrk2,
            1.0,
            10,
            40.0 / e.abs(),
            100 + i as u64,
        );
        let (dev, err) = worst_over_peak(&m);
        eprintln!(
            "ε = {e}: worst |S/S_lin − 1| over the peak {dev:.4}, largest standard error {err:.4}"
        );
        assert!(
            dev < 0.03,
            "ε = {e}: deviation {dev} (standard error {err})"
        );
        let pk = find_peak(&m.k[1..], &m.s[1..]).unwrap();
        let pt = find_peak(&m.k[1..], &m.theory[1..]).unwrap();
        assert!((pk.x - 1.0).abs() < 0.02, "peak at {}", pk.x);
        heights.push(pk.height);
        widths.push(pk.fwhm.unwrap());
        // Width of the binned theory: the measured width must agree with it.
        assert!((pk.fwhm.unwrap() / pt.fwhm.unwrap() - 1.0).abs() < 0.05);
    }
    let slope = |y: &[f64]| {
        let x: Vec<f64> = eps.iter().map(|e| e.abs().ln()).collect();
        let y: Vec<f64> = y.iter().map(|v| v.ln()).collect();
        let n = x.len() as f64;
        let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
        sxy / sxx
    };
    let (sh, sw) = (slope(&heights), slope(&widths));
    eprintln!("peak height ∝ |ε|^{sh:.3}, width ∝ |ε|^{sw:.3}");
    assert!((sh + 1.0).abs() < 0.05, "height exponent {sh}");
    assert!((sw - 0.5).abs() < 0.05, "width exponent {sw}");
}

#[test]
fn goldman_form_structure_factor() {
    // τ0 ∂t ψ = [ε − ξ0²(∇² + k0²)²/(4k0²)]ψ + η, <ηη> = 2Fτ0 δδ:
    // S = F/(−ε + ξ0²(k² − k0²)²/(4k0²)), independent of τ0.
    let mut p = linear(-0.1);
    p.noise = 0.3;
    p.form = Form::Goldman {
        xi0: 3.0,
        tau0: 2.5,
    };
    // Relaxation at k0 is |ε|/τ0 = 0.04: average 10 × 1000 time units.
    let m = measure(p, box32(), Scheme::Etdrk4, 2.0, 10, 1000.0, 21);
    let (dev, err) = worst_over_peak(&m);
    eprintln!("Goldman form: worst deviation {dev:.4}, standard error {err:.4}");
    assert!(dev < 0.03, "deviation {dev} (standard error {err})");
}

#[test]
fn nonlinear_solver_at_weak_noise_follows_linear_theory() {
    // Full pseudo-spectral pipeline (g3 = 1, ETDRK2, dealiased) at F = 1e-5:
    // the Hartree shift 3g3<ψ²> ≈ 3g3·F/(4√|ε|) ≈ 2e-5 is 0.02% of |ε|.
    let mut p = ShParams::standard(-0.1);
    p.noise = 1e-5;
    let m = measure(p, box32(), Scheme::Etdrk2, 1.0, 10, 400.0, 7);
    let (dev, err) = worst_over_peak(&m);
    eprintln!("nonlinear, ε = −0.1: worst deviation {dev:.4}, standard error {err:.4}");
    assert!(dev < 0.03, "deviation {dev} (standard error {err})");
}

#[test]
fn structure_factor_does_not_depend_on_grid_spacing() {
    let l = 16.0 * 2.0 * PI;
    let p = linear(-0.1);
    let coarse = measure(
        p,
        Grid::new(64, 64, l, l).unwrap(),
        Scheme::Etd1,
        1.0,
        10,
        800.0,
        3,
    );
    let fine = measure(
        p,
        Grid::new(128, 128, l, l).unwrap(),
        Scheme::Etd1,
        1.0,
        10,
        800.0,
        4,
    );
    let top = coarse.theory.iter().cloned().fold(0.0, f64::max);
    for i in 0..coarse.k.len() {
        if coarse.theory[i] > 0.5 * top {
            assert!((coarse.k[i] - fine.k[i]).abs() < 1e-12);
            let r = coarse.s[i] / fine.s[i];
            assert!(
                (r - 1.0).abs() < 0.05,
                "k = {}: coarse/fine = {r}",
                coarse.k[i]
            );
        }
    }
}

#[test]
fn one_dimensional_noise_normalisation() {
    // 1D: S(k) = <|ψ̂|²>/L with ψ̂ = ∫ψ e^{-ikx} dx; pool the modes over the peak.
    let grid = Grid::new(512, 1, 128.0 * 2.0 * PI, 1.0).unwrap();
    let p = linear(-0.1);
    let m = measure(p, grid, Scheme::Etdrk4, 1.0, 10, 400.0, 5);
    let top = m.theory.iter().cloned().fold(0.0, f64::max);
    let (mut s, mut t) = (0.0, 0.0);
    for i in 0..m.k.len() {
        if m.theory[i] > 0.5 * top {
            s += m.s[i];
            t += m.theory[i];
        }
    }
    assert!((s / t - 1.0).abs() < 0.03, "pooled S/S_lin = {}", s / t);
}

#[test]
fn noise_is_reproducible_and_keeps_the_field_real() {
    let grid = Grid::new(16, 8, 10.0, 6.0).unwrap();
    let num = Numerics {
        dt: 0.1,
        scheme: Scheme::Etdrk2,
        dealias: true,
    };
    let mut p = ShParams::standard(-0.1);
    p.noise = 0.5;
    p.g2 = 0.3;
    let run = |seed: u64| {
        let mut s = Solver::new(grid, &p, num, seed).unwrap();
        s.run(50);
        s.spectrum().to_vec()
    };
    let (a, b, c) = (run(9), run(9), run(10));
    assert_eq!(a, b);
    assert_ne!(a, c);
    // Self-conjugate column kx = 0: Y(0, -ky) = Y(0, ky)*.
    let col: &[Complex64] = &a[..grid.ny];
    for iy in 1..grid.ny {
        assert_eq!(col[iy], col[grid.ny - iy].conj());
    }
}
