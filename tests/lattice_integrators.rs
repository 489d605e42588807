//! Integrators of the oscillon lattice: Verlet is second order and keeps energy, BAOAB
//! samples positions exactly and velocities with the predicted `ω² dt²/4` bias, and
//! spring modulation drives the parametric resonance at twice a mode frequency.

use rand_distr::{Distribution, StandardNormal};
use shaken::lattice::dispersion::modes;
use shaken::lattice::model::Vec2;
use shaken::lattice::{Langevin, Lattice, LatticeParams, Modulation};
use shaken::seed::rng;
use std::f64::consts::PI;

fn params(beta: Option<f64>) -> LatticeParams {
    LatticeParams {
        n: 8,
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.4,
        beta,
        modulation: None,
    }
}

fn random_state(n: usize, amp: f64, seed: u64) -> (Vec<Vec2>, Vec<Vec2>) {
    let mut r = rng(seed, 0);
    let mut draw = || -> Vec2 {
        let x: f64 = StandardNormal.sample(&mut r);
        let y: f64 = StandardNormal.sample(&mut r);
        [amp * x, amp * y]
    };
    let u = (0..n * n).map(|_| draw()).collect();
    let v = (0..n * n).map(|_| draw()).collect();
    (u, v)
}

fn verlet_to(p: LatticeParams, state: &(Vec<Vec2>, Vec<Vec2>), t_end: f64, dt: f64) -> Vec<Vec2> {
    let mut l = Lattice::new(p);
    l.set_state(&state.0, &state.1);
    let steps = (t_end / dt).round() as usize;
    for _ in 0..steps {
        l.verlet_step(dt);
    }
    l.displacements().to_vec()
}

fn distance(a: &[Vec2], b: &[Vec2]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Global error of velocity Verlet on the anharmonic lattice falls four-fold when dt
/// halves; energy error is bounded and also second order.
#[test]
fn verlet_is_second_order() {
    let p = params(Some(2.0));
    let state = random_state(8, 0.15, 1);
    let t_end = 10.0;
    let reference = verlet_to(p, &state, t_end, 0.1 / 256.0);
    let errors: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&dt| distance(&verlet_to(p, &state, t_end, dt), &reference))
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.6..4.4).contains(&ratio),
            "error ratio {ratio} ({errors:?})"
        );
    }
    let drift = |dt: f64| {
        let mut l = Lattice::new(p);
        l.set_state(&state.0, &state.1);
        let e0 = l.energy();
        let mut worst: f64 = 0.0;
        for _ in 0..(100.0 / dt) as usize {
            l.verlet_step(dt);
            worst = worst.max((l.energy() - e0).abs() / e0);
        }
        worst
    };
    let (d1, d2) = (drift(0.1), drift(0.05));
    assert!(d1 < 0.01, "energy error {d1}");
    assert!(
        (3.0..5.0).contains(&(d1 / d2)),
        "energy error ratio {}",
        d1 / d2
    );
}

/// BAOAB with γ = 0 is velocity Verlet, step for step.
#[test]
fn baoab_without_damping_is_verlet() {
    let p = params(Some(1.0));
    let state = random_state(8, 0.1, 2);
    let mut a = Lattice::new(p);
    let mut b = Lattice::new(p);
    a.set_state(&state.0, &state.1);
    b.set_state(&state.0, &state.1);
    let bath = Langevin {
        gamma: 0.0,
        temperature: 1.0,
    };
    let mut r = rng(0, 0);
    for _ in 0..500 {
        a.verlet_step(0.07);
        b.baoab_step(0.07, &bath, &mut r);
    }
    assert!(distance(a.displacements(), b.displacements()) < 1e-12);
}

/// At a large step (ω_max dt ≈ 0.72) BAOAB still samples the spring energy exactly,
/// while its kinetic temperature is low by the mode average of `ω² dt²/4`; the bias
/// measured at dt and dt/2 differs by four (weak order two).
#[test]
fn baoab_bias_is_second_order_and_as_predicted() {
    let p = params(None);
    let n = p.n;
    let bath = Langevin {
        gamma: 1.0,
        temperature: 0.5,
    };
    let dofs = 2.0 * (n * n) as f64;
    let measure = |dt: f64, seed: u64| -> (f64, f64, f64) {
        let mut mean_w2 = 0.0;
        for jy in 0..n {
            for jx in 0..n {
                let k = [
                    2.0 * PI * jx as f64 / n as f64,
                    2.0 * PI * jy as f64 / n as f64,
                ];
                for (w2, _) in modes(&p, k) {
                    mean_w2 += w2 / dofs;
                }
            }
        }
        let predicted = mean_w2 * dt * dt / 4.0;
        let mut l = Lattice::new(p);
        let mut r = rng(seed, 1);
        l.randomize_velocities(bath.temperature, &mut r);
        let steps_per_sample = (1.0 / dt).round() as usize;
        for _ in 0..20 * steps_per_sample {
            l.baoab_step(dt, &bath, &mut r);
        }
        let (mut k, mut u) = (0.0, 0.0);
        let samples = 200_000;
        for _ in 0..samples {
            for _ in 0..steps_per_sample {
                l.baoab_step(dt, &bath, &mut r);
            }
            k += l.kinetic_temperature();
            u += l.potential_energy();
        }
        let bias = 1.0 - k / samples as f64 / bath.temperature;
        let config = u / samples as f64 / ((dofs - 2.0) * bath.temperature / 2.0);
        (bias, predicted, config)
    };
    let (b1, p1, c1) = measure(0.25, 1);
    let (b2, p2, c2) = measure(0.125, 2);
    println!(
        "bias {b1:.5} (predicted {p1:.5}), {b2:.5} (predicted {p2:.5}); config {c1:.4} {c2:.4}"
    );
    assert!(
        (b1 - p1).abs() < 0.05 * p1,
        "dt 0.25: bias {b1}, predicted {p1}"
    );
    assert!(
        (b2 - p2).abs() < 0.15 * p2,
        "dt 0.125: bias {b2}, predicted {p2}"
    );
    assert!((3.0..5.0).contains(&(b1 / b2)), "bias ratio {}", b1 / b2);
    assert!(
        (c1 - 1.0).abs() < 0.005 && (c2 - 1.0).abs() < 0.005,
        "config {c1} {c2}"
    );
}

/// Modulating the springs at twice the frequency of a mode makes that mode grow as
/// `exp(ε ω t / 4)` (Mathieu equation, first resonance tongue); away from the tongue
/// it stays bounded.
#[test]
fn modulation_drives_parametric_resonance() {
    let base = params(None);
    let n = base.n;
    // The [11] transverse mode at j = (1, 1).
    let k = [2.0 * PI / n as f64, 2.0 * PI / n as f64];
    let w = (modes(&base, k)[0].0).sqrt();
    let eps = 0.1;
    let grow = |f_mod: f64| -> f64 {
        let p = LatticeParams {
            modulation: Some(Modulation {
                amplitude: eps,
                frequency: f_mod,
            }),
            ..base
        };
        let amp = 1e-4;
        let u: Vec<Vec2> = (0..n * n)
            .map(|i| {
                let (x, y) = ((i % n) as f64, (i / n) as f64);
                let c = amp * (k[0] * x + k[1] * y).cos() / 2f64.sqrt();
                [c, -c]
            })
            .collect();
        let v = vec![[0.0; 2]; n * n];
        let mut l = Lattice::new(p);
        l.set_state(&u, &v);
        let e0 = l.energy();
        let t_end = 40.0 * 2.0 * PI / w;
        let dt = 0.01;
        for _ in 0..(t_end / dt) as usize {
            l.verlet_step(dt);
        }
        // Energy ∝ amplitude²: rate of amplitude growth.
        (l.energy() / e0).ln() / (2.0 * l.time())
    };
    let on = grow(2.0 * w / (2.0 * PI));
    let off = grow(3.3 * w / (2.0 * PI));
    let expect = eps * w / 4.0;
    println!("growth {on:.5} (Mathieu {expect:.5}), off resonance {off:.5}");
    assert!((on / expect - 1.0).abs() < 0.1, "growth {on} vs {expect}");
    assert!(off.abs() < 0.1 * expect, "off-resonance growth {off}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]
    /// Springs are internal forces: they sum to zero and Verlet keeps the total
    /// momentum, whatever the springs, the quartic term and the modulation.
    #[test]
    fn springs_keep_momentum(
        n in 2usize..7,
        k1 in 0.1f64..5.0,
        k2 in 0.0f64..3.0,
        beta in proptest::option::of(0.0f64..50.0),
        eps in 0.0f64..0.9,
        seed in 0u64..1000,
    ) {
        let p = LatticeParams {
            n,
            a: 1.0,
            m: 1.0,
            k1,
            k2,
            beta,
            modulation: Some(Modulation { amplitude: eps, frequency: 0.3 }),
        };
        let state = random_state(n, 0.05, seed);
        let mut l = Lattice::new(p);
        l.set_state(&state.0, &state.1);
        let momentum = |l: &Lattice| {
            l.velocities().iter().fold([0.0, 0.0], |s, v| [s[0] + v[0], s[1] + v[1]])
        };
        let p0 = momentum(&l);
        // Step well inside stability, counting the quartic stiffening at the initial
        // stretches.
        let stiff = 2.0 * ((k1 + k2 + 3.0 * beta.unwrap_or(0.0) * 0.1) * (1.0 + eps)).sqrt();
        let dt = 0.2 / stiff;
        for _ in 0..200 {
            l.verlet_step(dt);
            let f = l.forces().iter().fold([0.0, 0.0], |s, v| [s[0] + v[0], s[1] + v[1]]);
            let scale: f64 = l.forces().iter().map(|v| v[0].abs() + v[1].abs()).sum::<f64>() + 1e-300;
            proptest::prop_assert!(f[0].abs() < 1e-12 * scale && f[1].abs() < 1e-12 * scale, "net force {:?}", f);
        }
        let p1 = momentum(&l);
        proptest::prop_assert!((p1[0] - p0[0]).abs() < 1e-10 && (p1[1] - p0[1]).abs() < 1e-10);
        proptest::prop_assert!(l.energy().is_finite());
    }
}
