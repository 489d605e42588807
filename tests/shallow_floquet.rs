//! Floquet analysis: closed forms, an independent integrator, and direct
//! simulation of small perturbations.
use shaken::shallow::{Cycle, Numerics, ShallowParams, linear, scheme::Field, sim};
use std::f64::consts::TAU;

fn params(gamma: f64, f_star: f64) -> ShallowParams {
    ShallowParams {
        gamma,
        f_star,
        ..ShallowParams::default()
    }
}

#[test]
fn pressureless_multiplier_matches_closed_form() {
    // r = 0, c² = 0, smooth grains (μ = 0: no basal friction, K = 1):
    // μ = 1 − K w k tanh k [D_c + e^{−λ_c T_c} D_f], λ_c = λ_f = ν k².
    let p = ShallowParams {
        temperature: 0.0,
        mu: 0.0,
        ..params(2.7, 0.5)
    };
    let c = Cycle::new(&p).unwrap();
    for &k in &[0.3, 1.0, 2.5, 6.0] {
        let (lc, lf) = (c.viscosity * k * k, c.viscosity * k * k);
        assert_eq!((c.segments.len(), c.period_cycles), (1, 1));
        let (tc, tf) = (c.segments[0].contact, c.segments[0].flight);
        let d_c = (1.0 - (-lc * tc).exp()) / lc;
        let d_f = (1.0 - (-lf * tf).exp()) / lf;
        let mu = 1.0
            - c.lateral
                * c.segments[0].impact_speed
                * k
                * k.tanh()
                * (d_c + (-lc * tc).exp() * d_f);
        let m = c.multiplier(k);
        assert!(
            m.im == 0.0 && (m.re - mu).abs() < 1e-12 * mu.abs().max(1.0),
            "k {k}: {m:?} vs {mu}"
        );
    }
}

#[test]
fn exact_stretch_map_matches_rk4() {
    // The matrix exponential against a fine RK4 integration of a' = −k b, b' = c²k a − λ b,
    // in the oscillatory, critical and overdamped regimes.
    for &(k, c2, rate) in &[
        (1.3, 0.4, 0.5),
        (2.0, 0.25, 2.0),
        (0.7, 0.1, 5.0),
        (3.0, 0.0, 0.0),
    ] {
        let t = 0.8;
        let m = Cycle::drift_map(k, c2, rate, t);
        let n = 20000;
        let dt = t / n as f64;
        let f = |y: [f64; 2]| [-k * y[1], c2 * k * y[0] - rate * y[1]];
        for col in 0..2 {
            let mut y = if col == 0 { [1.0, 0.0] } else { [0.0, 1.0] };
            for _ in 0..n {
                let k1 = f(y);
                let k2 = f([y[0] + 0.5 * dt * k1[0], y[1] + 0.5 * dt * k1[1]]);
                let k3 = f([y[0] + 0.5 * dt * k2[0], y[1] + 0.5 * dt * k2[1]]);
                let k4 = f([y[0] + dt * k3[0], y[1] + dt * k3[1]]);
                for i in 0..2 {
                    y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            for row in 0..2 {
                assert!(
                    (m[row][col] - y[row]).abs() < 1e-10,
                    "k {k} c2 {c2} rate {rate}: {m:?}"
                );
            }
        }
    }
}

#[test]
fn onset_is_subharmonic_and_marginal() {
    let on = linear::onset(&params(2.0, 0.44), 12.0, 0.02)
        .unwrap()
        .unwrap();
    let c = Cycle::new(&params(on.gamma_c, 0.44)).unwrap();
    let m = c.multiplier(on.k_c);
    println!(
        "onset at f* = 0.44: Γc = {:.5}, k_c = {:.4}, μ = {:?}",
        on.gamma_c, on.k_c, m
    );
    assert!(on.subharmonic);
    assert!((m.re + 1.0).abs() < 1e-8);
    // Neighbouring wavenumbers are still stable there.
    for dk in [-0.2, 0.2] {
        assert!(c.multiplier(on.k_c + dk).modulus() < 1.0);
    }
}

fn direct_ratio(cycle: Cycle, nx: usize, ny: usize, lx: f64, ly: f64, mode: (f64, f64)) -> f64 {
    let mut f = Field::flat(nx, ny, lx, ly);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = ((i as f64 + 0.5) * f.dx, (j as f64 + 0.5) * f.dy);
            f.h[j * nx + i] += 1e-7 * (mode.0 * x + mode.1 * y).cos();
        }
    }
    let mut layer = sim::Layer::new(cycle.clone(), f, Numerics::default());
    let amp = |l: &sim::Layer| {
        let f = &l.field;
        let mut s = 0.0;
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = ((i as f64 + 0.5) * f.dx, (j as f64 + 0.5) * f.dy);
                s += (f.h[j * nx + i] - 1.0) * (mode.0 * x + mode.1 * y).cos();
            }
        }
        s
    };
    for _ in 0..4 {
        layer.advance_period();
    }
    let a0 = amp(&layer);
    layer.advance_period();
    amp(&layer) / a0
}

#[test]
fn floquet_growth_matches_direct_simulation() {
    for &(g, fs, r) in &[
        (3.0, 0.44, 0.0),
        (2.5, 0.3, 0.3),
        (3.0, 0.7, 0.0),
        (1.5, 0.44, 0.0),
        (3.5, 0.5, 0.0),
        (3.9, 0.5, 0.0),
    ] {
        let p = ShallowParams {
            impact_memory: r,
            ..params(g, fs)
        };
        let cycle = Cycle::new(&p).unwrap();
        let (mut k, mut mu) = linear::most_unstable(&cycle, 20.0);
        if mu.modulus() <= 1.0 {
            // Below onset every mode decays; test a well-damped one.
            k = 2.0;
            mu = cycle.multiplier(k);
        }
        let ratio = direct_ratio(cycle.clone(), 64, 1, TAU / k, 1.0, (k, 0.0));
        let (sim_rate, floq_rate) = (
            ratio.abs().ln() / cycle.period_cycles as f64,
            mu.growth_rate(),
        );
        println!(
            "1D Γ = {g}, f* = {fs}, r = {r}: orbit period {}, k = {k:.4}, μ = {:.5}, direct ratio {ratio:.5}; growth {floq_rate:.5} vs {sim_rate:.5} ({:+.3}%)",
            cycle.period_cycles,
            mu.re,
            100.0 * (sim_rate / floq_rate - 1.0)
        );
        assert!(ratio.signum() == mu.re.signum());
        assert!(((sim_rate - floq_rate) / floq_rate).abs() < 0.02);
    }
    // 2D: an oblique (1, 1) wave in a square box, |k| = 2π √2 / L.
    let cycle = Cycle::new(&params(3.0, 0.44)).unwrap();
    let l = 6.0;
    let kk = TAU / l;
    let ratio = direct_ratio(cycle.clone(), 48, 48, l, l, (kk, kk));
    let mu = cycle.multiplier(kk * 2f64.sqrt());
    let (sim_rate, floq_rate) = (ratio.abs().ln(), mu.growth_rate());
    println!(
        "2D oblique: μ = {:.5}, direct {ratio:.5} ({:+.3}%)",
        mu.re,
        100.0 * (sim_rate / floq_rate - 1.0)
    );
    assert!(((sim_rate - floq_rate) / floq_rate).abs() < 0.02);
}
