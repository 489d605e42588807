//! Validation of the EDMD engine against closed forms, conservation laws and an
//! independent solver. Each test states its tolerance.

use shaken::edmd::impacts::ImpactSpeeds;
use shaken::edmd::init::{cubic_gas, layer};
use shaken::edmd::rules::{Body, K_SPHERE, collide, cross};
use shaken::edmd::{
    EdmdConfig, Engine, EventKind, Friction, Omega, ParticleInit, Restitution, Sides, Vertical,
};
use std::f64::consts::PI;

fn gas_config(l: f64, e: f64) -> EdmdConfig {
    EdmdConfig {
        size: [l, l],
        sides: Sides::Periodic,
        vertical: Vertical::Periodic { height: l },
        gravity: 0.0,
        pair_restitution: Restitution::Constant(e),
        wall_restitution: Restitution::Constant(1.0),
        friction: None,
        plate_tol: 1e-14,
        contact_time: 0.0,
        elastic_below: 0.0,
    }
}

fn box_side(n: usize, phi: f64) -> f64 {
    (n as f64 * PI / 6.0 / phi).cbrt()
}

fn temperature<S: shaken::edmd::Spin>(e: &Engine<S>) -> f64 {
    let n = e.len() as f64;
    let p = e.momentum();
    (2.0 * e.kinetic_energy() - (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / n) / (3.0 * n)
}

/// Carnahan–Starling contact value.
fn g0(phi: f64) -> f64 {
    (1.0 - 0.5 * phi) / (1.0 - phi).powi(3)
}

/// Enskog collision frequency per particle, σ = m = 1.
fn enskog(phi: f64, t: f64) -> f64 {
    let n = phi * 6.0 / PI;
    4.0 * n * g0(phi) * (PI * t).sqrt()
}

/// Run an engine until it has made `pairs` more pair collisions.
fn run_pairs<S: shaken::edmd::Spin>(e: &mut Engine<S>, pairs: u64) {
    let target = e.stats().pair + pairs;
    while e.stats().pair < target {
        e.step();
    }
}

#[test]
fn elastic_gas_conserves_energy_and_momentum_without_overlap() {
    // Tolerances: |ΔE|/E ≤ 1e-10 over 10^6 collisions, |P| ≤ 1e-10 (per unit mass
    // and particle), no overlap deeper than 1e-10 σ.
    let n = 1000;
    let phi = 0.3;
    let l = box_side(n, phi);
    let init = cubic_gas(n, l, 1.0, 11);
    let mut e = Engine::<()>::new(gas_config(l, 1.0), &init, 0.0).expect("engine");
    let e0 = e.kinetic_energy();
    let p0 = e.momentum();
    run_pairs(&mut e, 1_000_000);
    let e1 = e.kinetic_energy();
    let p1 = e.momentum();
    let rel = (e1 - e0).abs() / e0;
    assert!(rel < 1e-10, "energy drift {rel:e}");
    for c in 0..3 {
        assert!(
            (p1[c] - p0[c]).abs() / (n as f64) < 1e-10,
            "momentum {p1:?}"
        );
    }
    let sep = e.min_separation();
    assert!(sep > -1e-10, "overlap {sep:e}");
}

fn equilibrium(phi: f64, seed: u64) -> (f64, f64) {
    // Returns (Z measured, ν measured / ν_Enskog).
    let n = 1000;
    let l = box_side(n, phi);
    let init = cubic_gas(n, l, 1.0, seed);
    let mut e = Engine::<()>::new(gas_config(l, 1.0), &init, 0.0).expect("engine");
    run_pairs(&mut e, 200 * n as u64); // melt the lattice, equilibrate
    let (t0, v0, c0) = (e.time(), e.stats().virial, e.stats().pair);
    run_pairs(&mut e, 1500 * n as u64);
    let dt = e.time() - t0;
    let temp = temperature(&e);
    let z = 1.0 + (e.stats().virial - v0) / (3.0 * n as f64 * temp * dt);
    let nu = 2.0 * (e.stats().pair - c0) as f64 / (n as f64 * dt);
    (z, nu / enskog(phi, temp))
}

#[test]
fn pressure_and_collision_frequency_match_carnahan_starling_and_enskog() {
    // Tolerances: Z within 2% of Carnahan–Starling, ν within 3% of Enskog.
    for (phi, seed) in [(0.2, 3), (0.35, 4)] {
        let (z, nu_ratio) = equilibrium(phi, seed);
        let zcs = (1.0 + phi + phi * phi - phi * phi * phi) / (1.0 - phi).powi(3);
        println!("phi {phi}: Z = {z:.4}, Z_CS = {zcs:.4}, nu/nu_E = {nu_ratio:.4}");
        assert!((z / zcs - 1.0).abs() < 0.02, "phi {phi}: Z {z} vs {zcs}");
        assert!(
            (nu_ratio - 1.0).abs() < 0.03,
            "phi {phi}: nu ratio {nu_ratio}"
        );
    }
}

#[test]
fn homogeneous_cooling_follows_haffs_law() {
    // Tolerance: T(t)/T_Haff(t) within 3% for T falling to about a third.
    let (n, phi, e_rest) = (1000, 0.1, 0.9);
    let l = box_side(n, phi);
    let init = cubic_gas(n, l, 1.0, 21);
    // Melt the lattice elastically first so the cooling starts from a gas.
    let mut el = Engine::<()>::new(gas_config(l, 1.0), &init, 0.0).expect("engine");
    run_pairs(&mut el, 20 * n as u64);
    let t_melt = el.time();
    let mut gas: Vec<ParticleInit> = (0..n)
        .map(|i| {
            let (r, v, _) = el.state_at(i, t_melt);
            ParticleInit {
                r,
                v,
                w: [0.0; 3],
                diameter: 1.0,
            }
        })
        .collect();
    shaken::edmd::init::set_temperature(&mut gas, 1.0);
    let mut e = Engine::<()>::new(gas_config(l, e_rest), &gas, 0.0).expect("engine");
    let t0_temp = temperature(&e);
    let a2 = 16.0 * (1.0 - e_rest) * (1.0 - 2.0 * e_rest * e_rest)
        / (81.0 - 17.0 * e_rest + 30.0 * e_rest * e_rest * (1.0 - e_rest));
    // dT/dt = -ζT with ζ = (1-e²)(1+3a2/16) ν_E/3 and ν_E ∝ sqrt(T) integrate to
    // T = T0/(1+t/t0)² with t0 = 6/[(1-e²)(1+3a2/16) ν_E(T0)]. (REFERENCES.md §3
    // writes 3 in the numerator, which is inconsistent with its own
    // collision-count form T = T0 exp(-(1-e²)(1+3a2/16) C/3); see the report.)
    let haff_t0 = 6.0 / ((1.0 - e_rest * e_rest) * enskog(phi, t0_temp) * (1.0 + 3.0 * a2 / 16.0));
    let mut worst: f64 = 0.0;
    // Up to t = t0, where T has fallen to a quarter, while the gas is homogeneous.
    for k in 1..=10 {
        let t = 0.1 * k as f64 * haff_t0;
        e.run_until(t, |_, _| {});
        let haff = t0_temp / (1.0 + t / haff_t0).powi(2);
        let ratio = temperature(&e) / haff;
        worst = worst.max((ratio - 1.0).abs());
    }
    println!("Haff: worst |T/T_Haff - 1| = {worst:.4}");
    assert!(worst < 0.03, "Haff's law off by {worst}");
}

/// A sphere's (position, velocity, angular velocity, radius, mass).
type Sphere = ([f64; 3], [f64; 3], [f64; 3], f64, f64);

fn angular_momentum_about(p: [f64; 3], bodies: &[Sphere]) -> [f64; 3] {
    let mut l = [0.0; 3];
    for &(r, v, w, rad, m) in bodies {
        let d = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
        let orb = cross(d, v);
        let i = K_SPHERE * m * rad * rad;
        for c in 0..3 {
            l[c] += m * orb[c] + i * w[c];
        }
    }
    l
}

#[test]
fn walton_rule_conserves_momenta_and_loses_the_analytic_energy() {
    // Tolerances: momentum and angular momentum about the contact point to 1e-12,
    // energy loss equal to ½m*(1-e²)v_n² + ½m*K/(1+K)(1-β²)|v_s|² to 1e-12.
    use rand::RngExt;
    let mut rng = shaken::seed::frozen::stream_in_state(99, 1);
    let mut sliding = 0;
    let mut rolling = 0;
    for k in 0..2000 {
        let (ra, rb): (f64, f64) = if k % 2 == 0 {
            (0.5, 0.5)
        } else {
            (rng.random_range(0.4..0.6), rng.random_range(0.4..0.6))
        };
        let (ma, mb): (f64, f64) = ((2.0 * ra).powi(3), (2.0 * rb).powi(3));
        let mut n: [f64; 3] = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ];
        let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        n = [n[0] / nn, n[1] / nn, n[2] / nn];
        let mut rv = || {
            [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ]
        };
        let (va, vb, wa, wb) = (rv(), rv(), rv(), rv());
        let vrel = [vb[0] - va[0], vb[1] - va[1], vb[2] - va[2]];
        if vrel[0] * n[0] + vrel[1] * n[1] + vrel[2] * n[2] >= 0.0 {
            continue;
        }
        let mu = if k % 3 == 0 { 0.05 } else { 5.0 };
        let fr = Friction { mu, beta0: 0.35 };
        let law = Restitution::Bizon { e0: 0.7, v0: 1.0 };
        let xa = [0.0; 3];
        let xb = [(ra + rb) * n[0], (ra + rb) * n[1], (ra + rb) * n[2]];
        let contact = [ra * n[0], ra * n[1], ra * n[2]];
        let before = [(xa, va, wa, ra, ma), (xb, vb, wb, rb, mb)];
        let mut a = Body {
            v: va,
            w: wa,
            r: ra,
            m: ma,
        };
        let mut b = Body {
            v: vb,
            w: wb,
            r: rb,
            m: mb,
        };
        let o = collide::<Omega>(n, &mut a, &mut b, &law, Some(fr));
        let after = [(xa, a.v, a.w, ra, ma), (xb, b.v, b.w, rb, mb)];
        // Linear momentum.
        for c in 0..3 {
            let p0 = ma * va[c] + mb * vb[c];
            let p1 = ma * a.v[c] + mb * b.v[c];
            assert!((p1 - p0).abs() < 1e-12, "momentum");
        }
        let l0 = angular_momentum_about(contact, &before);
        let l1 = angular_momentum_about(contact, &after);
        for c in 0..3 {
            assert!(
                (l1[c] - l0[c]).abs() < 1e-12,
                "angular momentum {l0:?} {l1:?}"
            );
        }
        let energy = |s: &[Sphere; 2]| -> f64 {
            s.iter()
                .map(|&(_, v, w, r, m)| {
                    0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                        + 0.5 * K_SPHERE * m * r * r * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
                })
                .sum()
        };
        let mstar = ma * mb / (ma + mb);
        let loss = 0.5 * mstar * (1.0 - o.e * o.e) * o.vn * o.vn
            + 0.5 * mstar * K_SPHERE / (1.0 + K_SPHERE) * (1.0 - o.beta * o.beta) * o.slip * o.slip;
        let de = energy(&before) - energy(&after);
        assert!((de - loss).abs() < 1e-12, "energy loss {de} vs {loss}");
        if o.beta < 0.35 {
            sliding += 1;
        } else {
            rolling += 1;
        }
    }
    assert!(
        sliding > 100 && rolling > 100,
        "branches: {sliding} sliding, {rolling} rolling"
    );
}

fn plate_config(amplitude: f64, omega: f64, wall: Restitution, pair: Restitution) -> EdmdConfig {
    EdmdConfig {
        size: [3.0, 3.0],
        sides: Sides::Periodic,
        vertical: Vertical::Plate {
            amplitude,
            omega,
            lid: None,
            cell_top: 10.0,
        },
        gravity: 1.0,
        pair_restitution: pair,
        wall_restitution: wall,
        friction: None,
        plate_tol: 1e-15,
        contact_time: 0.0,
        elastic_below: 0.0,
    }
}

/// Independent completely inelastic ball: returns the landing times after `t_start`.
fn ball_landings(gamma: f64, omega: f64, flights: usize) -> Vec<f64> {
    let a = gamma / (omega * omega);
    let zp = |t: f64| a * (omega * t).sin();
    let vp = |t: f64| a * omega * (omega * t).cos();
    let th = (1.0 / gamma).asin();
    let period = 2.0 * PI / omega;
    let mut out = Vec::new();
    // Start riding at t = 0: leave at the first take-off phase.
    let mut t0 = th / omega;
    for _ in 0..flights {
        let (z0, v0) = (zp(t0), vp(t0));
        let gap = |t: f64| z0 + v0 * (t - t0) - 0.5 * (t - t0) * (t - t0) - zp(t);
        // March with a fine step until the gap turns negative, then bisect.
        let dt = period / 20000.0;
        let mut lo = t0 + dt;
        while gap(lo + dt) > 0.0 {
            lo += dt;
        }
        let mut hi = lo + dt;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if gap(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let tl = 0.5 * (lo + hi);
        out.push(tl);
        // Leaves at once if the plate then accelerates below -g, else rides.
        t0 = if (omega * tl).sin() > 1.0 / gamma {
            tl
        } else {
            let k = ((omega * tl - th) / (2.0 * PI)).floor() + 1.0;
            (2.0 * PI * k + th) / omega
        };
    }
    out
}

#[test]
fn completely_inelastic_particle_reproduces_the_inelastic_ball() {
    // Tolerance: take-off phases and landing times within 1e-9 of an independent
    // march-and-bisect solution of the completely inelastic ball.
    let omega = 2.0 * PI * 0.4 / 5f64.sqrt();
    for gamma in [1.5, 2.5, 3.0, 3.7] {
        let a = gamma / (omega * omega);
        let cfg = plate_config(
            a,
            omega,
            Restitution::Constant(0.0),
            Restitution::Constant(1.0),
        );
        let init = [ParticleInit {
            r: [1.5, 1.5, 0.5],
            v: [0.0, 0.0, a * omega],
            w: [0.0; 3],
            diameter: 1.0,
        }];
        let mut e = Engine::<()>::new(cfg, &init, 0.0).expect("engine");
        let reference = ball_landings(gamma, omega, 25);
        let mut landings = Vec::new();
        let mut takeoffs = Vec::new();
        let t_end = reference[reference.len() - 1] + 1e-6;
        e.run_until(t_end, |_, ev| match ev.kind {
            EventKind::Plate => landings.push(ev.t),
            EventKind::TakeOff => takeoffs.push(ev.t),
            _ => {}
        });
        // The first plate event is the initial landing at t = 0 (riding starts).
        assert!(landings[0] < 1e-12);
        let landings = &landings[1..];
        assert_eq!(landings.len(), reference.len(), "Γ = {gamma}");
        for (k, (x, y)) in landings.iter().zip(&reference).enumerate() {
            assert!((x - y).abs() < 1e-9, "Γ = {gamma}, landing {k}: {x} vs {y}");
        }
        let th = (1.0 / gamma).asin() / (2.0 * PI);
        for t in takeoffs {
            let phase = (omega * t / (2.0 * PI)).fract();
            assert!((phase - th).abs() < 1e-12, "take-off phase {phase} vs {th}");
        }
    }
}

#[test]
fn elastic_particle_on_a_still_plate_bounces_at_constant_height() {
    // Tolerance: apex height within 1e-9 σ after 1000 bounces; energy to 1e-12.
    let cfg = plate_config(
        0.0,
        0.0,
        Restitution::Constant(1.0),
        Restitution::Constant(1.0),
    );
    let h = 5.0;
    let init = [ParticleInit {
        r: [1.5, 1.5, 0.5 + h],
        v: [0.0; 3],
        w: [0.0; 3],
        diameter: 1.0,
    }];
    let mut e = Engine::<()>::new(cfg, &init, 0.0).expect("engine");
    let bounce = 2.0 * (2.0 * h).sqrt();
    let en0 = e.kinetic_energy() + e.potential_energy();
    let mut bounces = 0;
    e.run_until(1000.5 * bounce, |_, ev| {
        if ev.kind == EventKind::Plate {
            bounces += 1;
        }
    });
    assert_eq!(bounces, 1000);
    // Apex of the present flight.
    let (r, v, _) = e.state_at(0, e.time());
    let apex = r[2] + 0.5 * v[2] * v[2] - 0.5;
    assert!((apex - h).abs() < 1e-9, "apex {apex}");
    let en1 = e.kinetic_energy() + e.potential_energy();
    assert!((en1 - en0).abs() / en0 < 1e-12);
}

#[test]
fn a_sphere_settling_on_a_still_plate_collapses_without_tc_and_bounces_at_tc_with_it() {
    // Bizon's law alone: e = 1 - B v^{3/4} makes the bounce speeds fall as
    // v_{k+1} - v_k = -B v_k^{7/4}, i.e. v_k ~ k^{-4/3}, whose flight times 2v_k/g
    // have a finite sum: infinitely many bounces before a finite time. Shown: 10^6
    // events do not take the sphere to t = 40 (with TC, 60 time units take a few
    // thousand).
    // With the TC model a bounce is dissipative only if the one before was at
    // least t_c earlier (2v/g ≥ t_c). After the last dissipative bounce the flight
    // time P = 2e(v)v/g is below t_c, so every later bounce is elastic with the
    // same P, and P ≥ e(v) t_c ≥ e(g t_c) t_c since v < g t_c/(2e) < g t_c. The
    // bounce rate 1/P thus settles in (1/t_c, 1/(e(g t_c) t_c)]: asserted exactly
    // for the bounces from t = 40 to 60 (more than 1000), whose flight times agree
    // to 1e-12 and over which kinetic plus potential energy is constant to 1e-12.
    let law = Restitution::Bizon { e0: 0.7, v0: 1.0 };
    let tc = 1e-2;
    let init = [ParticleInit {
        r: [1.5, 1.5, 1.5],
        v: [0.0; 3],
        w: [0.0; 3],
        diameter: 1.0,
    }];
    let mut cfg = plate_config(0.0, 0.0, law, law);
    let mut bare = Engine::<()>::new(cfg, &init, 0.0).expect("engine");
    assert!(
        !run_capped(&mut bare, 40.0, 1_000_000),
        "no collapse without TC"
    );
    println!("without TC: 10^6 events reach t = {:.4}", bare.time());
    cfg.contact_time = tc;
    let mut e = Engine::<()>::new(cfg, &init, 0.0).expect("engine");
    let mut bounces = Vec::new();
    let mut last_e = 0.0;
    e.run_until(40.0, |_, ev| {
        if let (EventKind::Plate, Some(o)) = (ev.kind, ev.outcome) {
            bounces.push(ev.t);
            if o.e < 1.0 {
                last_e = o.e;
            }
        }
    });
    let energy = |e: &Engine<()>| e.kinetic_energy() + e.potential_energy();
    let en0 = energy(&e);
    let start = bounces.len();
    e.run_until(60.0, |_, ev| {
        if ev.kind == EventKind::Plate {
            bounces.push(ev.t);
        }
    });
    assert!(
        bounces.len() - start > 1000,
        "{} bounces",
        bounces.len() - start
    );
    let flights: Vec<f64> = bounces[start..].windows(2).map(|w| w[1] - w[0]).collect();
    let (lo, hi) = flights
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &p| (a.min(p), b.max(p)));
    let floor = law.e(tc) * tc;
    println!(
        "TC: bounce period {lo:.9}..{hi:.9} (t_c = {tc}, e(g t_c) t_c = {floor:.9}, last e = {last_e:.6})"
    );
    assert!(hi - lo < 1e-12, "flight times vary: {lo}..{hi}");
    assert!(
        lo >= floor && hi < tc,
        "period {lo}..{hi} outside [{floor}, {tc})"
    );
    assert!(lo >= last_e * tc);
    assert!((energy(&e) - en0).abs() < 1e-12, "energy not conserved");
}

/// A layer of `n` rough grains (Bizon law) in an `l × l` periodic box on a plate
/// at (Γ, f*), depth `depth`, under the contact time and elastic floor given.
fn layer_engine(
    n: usize,
    l: f64,
    gamma: f64,
    f_star: f64,
    depth: f64,
    seed: u64,
    (contact_time, elastic_below): (f64, f64),
) -> Engine<Omega> {
    let omega = 2.0 * PI * f_star / depth.sqrt();
    let a = gamma / (omega * omega);
    let law = Restitution::Bizon { e0: 0.7, v0: 1.0 };
    let cfg = EdmdConfig {
        size: [l, l],
        sides: Sides::Periodic,
        vertical: Vertical::Plate {
            amplitude: a,
            omega,
            lid: None,
            cell_top: 3.0 * depth + 2.0 * a + 4.0,
        },
        gravity: 1.0,
        pair_restitution: law,
        wall_restitution: law,
        friction: Some(Friction {
            mu: 0.5,
            beta0: 0.35,
        }),
        plate_tol: 1e-13,
        contact_time,
        elastic_below,
    };
    let init = layer(n, [l, l], a, 1.1, 0.0, 1.0, seed);
    Engine::<Omega>::new(cfg, &init, 0.0).expect("engine")
}

/// Runs to `t_end` under an event cap; returns false if the cap was hit first.
fn run_capped<S: shaken::edmd::Spin>(e: &mut Engine<S>, t_end: f64, cap: u64) -> bool {
    let mut events = 0u64;
    while e.next_time() <= t_end {
        e.step();
        events += 1;
        if events > cap {
            return false;
        }
    }
    true
}

/// What a layer did over one window of time.
#[derive(Clone, Copy, Debug)]
struct Window {
    /// Collisions (pair and plate) per particle per unit time.
    rate: f64,
    /// Fraction of the collisions that were elastic and smooth (within t_c).
    elastic: f64,
    /// Plate impulse over the window / (layer weight × duration).
    load: f64,
    /// Pair virial `Σ J n_z² σ` over the window / (weight × (z̄ − R) × duration),
    /// `z̄` the mean centre height at the window's end.
    moment: f64,
}

/// Runs the layer `e` (unit spheres) from its clock to `t_end`, at most `cap`
/// events, and checks the TC rule on every collision: a dissipative one comes at
/// least `t_c` after each participant's previous collision (`last`, by original
/// index). `None` if the cap was hit.
fn tc_window(e: &mut Engine<Omega>, last: &mut [f64], t_end: f64, cap: u64) -> Option<Window> {
    let (t0, n, tc) = (e.time(), e.len() as f64, e.config().contact_time);
    let (mut coll, mut elastic, mut load, mut vir) = (0u64, 0u64, 0.0, 0.0);
    let mut events = 0u64;
    while e.next_time() <= t_end {
        events += 1;
        if events > cap {
            return None;
        }
        let Some(ev) = e.step() else { continue };
        let Some(o) = ev.outcome else { continue };
        let who: &[usize] = if ev.kind == EventKind::Pair {
            &[ev.i, ev.j]
        } else {
            &[ev.i]
        };
        let within = o.e == 1.0 && o.beta == -1.0;
        assert!(
            within || o.vn.abs() >= e.config().elastic_below,
            "a collision at {} slower than the elastic floor dissipated",
            ev.t
        );
        for &k in who {
            let id = e.id(k);
            assert!(
                within || ev.t - last[id] >= tc,
                "dissipative collision of particle {id} at {} only {} after its last",
                ev.t,
                ev.t - last[id]
            );
            last[id] = ev.t;
        }
        coll += 1;
        elastic += u64::from(within);
        match ev.kind {
            EventKind::Plate => load += o.jn,
            EventKind::Pair => {
                let dz = e.state_at(ev.j, ev.t).0[2] - e.state_at(ev.i, ev.t).0[2];
                vir += o.jn * dz * dz;
            }
            _ => {}
        }
    }
    e.run_until(t_end, |_, _| {});
    let dt = t_end - t0;
    let zbar = (0..e.len()).map(|i| e.state_at(i, t_end).0[2]).sum::<f64>() / n;
    Some(Window {
        rate: coll as f64 / (n * dt),
        elastic: elastic as f64 / coll.max(1) as f64,
        load: load / (n * dt),
        moment: vir / (n * (zbar - 0.5) * dt),
    })
}

/// Collisions per particle per unit time of a resting layer whose impact speeds
/// are `g t_c/6`, mean centre height `zbar` above the plate: see the two tests below.
fn resting_rate_bound(zbar: f64, tc: f64) -> f64 {
    3.0 * (6.0 * (zbar - 0.5) + 1.0) / tc
}

/// Mean centre height of the layer at the present.
fn mean_height(e: &Engine<Omega>) -> f64 {
    (0..e.len())
        .map(|i| e.state_at(i, e.time()).0[2])
        .sum::<f64>()
        / e.len() as f64
}

/// Each window's collision rate per particle in units of `1/t_c`, to two decimals.
fn rates_per_tc(windows: &[Window], tc: f64) -> Vec<f64> {
    windows
        .iter()
        .map(|w| (w.rate * tc * 100.0).round() / 100.0)
        .collect()
}

#[test]
fn settling_layer_on_a_still_plate_has_no_inelastic_collapse() {
    // A layer of 200 rough spheres (h ≈ 5σ, t_c = 0.01) released onto a still
    // plate, in windows of 10 up to t = 60. Asserted, each able to fail:
    // - the TC rule on every collision (see `tc_window`): a particle's dissipative
    //   collisions are at least t_c apart, at most 1 + t/t_c of them by time t,
    //   so no inelastic collapse;
    // - at rest over the last window: K/K0 < 1e-3, at least 99% of the
    //   collisions elastic (measured 99.8%), and a static momentum balance within
    //   1% — the plate's impulse carries the weight and the pair virial Σ J n_z² σ
    //   its moment N m g (z̄ − R) (measured 1.000 and 1.000);
    // - a bounded rate in every window. By those balances the rates are fixed by
    //   the impulses: ν_plate = g/⟨J/m⟩ and ν_pair = g(z̄ − R)/(σ⟨(J/m) n_z²⟩)
    //   per particle, with J/m = 2|v_n| at the plate and |v_n| between equal
    //   spheres when elastic. Resting grains keep impact speeds near g t_c/2 (a
    //   grain that bounces under gravity alone stops dissipating once its flights
    //   2v/g are shorter than t_c), giving ν ≈ (2(z̄ − R)/(σ⟨n_z²⟩) + 1)/t_c with
    //   ⟨n_z²⟩ = 1/3: 12/t_c for this layer. The bound is three times that (impact
    //   speeds down to g t_c/6). Measured: 4.5/t_c at t = 60; longer runs creep up
    //   as the plate contacts of grains idle for t_c keep draining the layer's
    //   residual motion (13/t_c at t = 300, 18/t_c at t = 1500, 1–2% per 100 time
    //   units).
    // The rate is not bounded for ever, and the realisation decides how soon it
    // grows: a grain left bouncing on the plate at a small speed v dissipates
    // once per t_c, losing a factor 1 − (1 − e0)(v/v0)^{3/4} of v, while its
    // elastic bounces come at g/(2v); so v falls like k^{-4/3} after k windows
    // of t_c and the rate grows like t^{4/3}. A last-bit change of the law (the
    // 3/4 power as two square roots) gave K/K0 = 2.2e-3 at t = 60 and ran out
    // of the event budget by t = 90.
    let (n, l, tc) = (200, 6.0, 1e-2);
    let mut e = layer_engine(n, l, 0.0, 0.4, 3.0, 5, (tc, 0.0));
    let k0 = e.kinetic_energy();
    let mut last = vec![f64::NEG_INFINITY; n];
    let cap = 10 * 5000 * n as u64;
    let windows: Vec<Window> = (1..=6)
        .map(|w| tc_window(&mut e, &mut last, 10.0 * w as f64, cap).expect("over budget"))
        .collect();
    let bound = resting_rate_bound(mean_height(&e), tc);
    let k = e.kinetic_energy();
    let rates = rates_per_tc(&windows, tc);
    let end = windows[windows.len() - 1];
    println!(
        "settling: K/K0 = {:.2e}; collisions per particle per t_c {rates:?}, bound {:.1}; \
         last window: elastic {:.4}, plate load {:.4}, pair moment {:.4}",
        k / k0,
        bound * tc,
        end.elastic,
        end.load,
        end.moment
    );
    assert!(k / k0 < 1e-3, "K/K0 = {}", k / k0);
    assert!(end.elastic > 0.99, "{end:?}");
    assert!((end.load - 1.0).abs() < 0.01, "{end:?}");
    assert!((end.moment - 1.0).abs() < 0.01, "{end:?}");
    for w in &windows {
        assert!(w.rate < bound, "rate {} over {bound}", w.rate);
    }
    assert!(e.min_separation() > -1e-9);
}

#[test]
fn layer_below_gamma_one_has_a_bounded_event_rate() {
    // The same layer on a plate at Γ = 0.8 (it never leaves the plate), one
    // window per drive cycle for 20 cycles. Asserted: the TC rule on every
    // collision (see `tc_window`); plate collisions in every cycle; over the last
    // cycle at least 99% of the collisions elastic (measured 99.9%) and the
    // plate's impulse equal to the weight times the period within 1% (measured
    // 1.000: the layer moves periodically with the plate); and in every cycle the
    // rate below the bound of the settling test with z̄ taken above the plate —
    // over a cycle the plate carries the weight as a still plate does (measured
    // 5.5/t_c in cycle 20 against a bound of 36/t_c; in longer runs 14/t_c after
    // 65 cycles, and 24/t_c after 69 cycles with t_c = 10⁻³).
    let (n, l, depth, tc) = (200, 6.0, 3.0, 1e-2);
    let mut e = layer_engine(n, l, 0.8, 0.4, depth, 6, (tc, 0.0));
    let period = depth.sqrt() / 0.4;
    let mut last = vec![f64::NEG_INFINITY; n];
    let cap = (5000.0 * period) as u64 * n as u64;
    let mut cycles = Vec::new();
    for c in 1..=20 {
        let plate = e.stats().plate;
        let w = tc_window(&mut e, &mut last, c as f64 * period, cap).expect("over budget");
        assert!(e.stats().plate > plate, "no plate collision in cycle {c}");
        cycles.push(w);
    }
    let (zp, _) = e.plate_at(e.time());
    let bound = resting_rate_bound(mean_height(&e) - zp, tc);
    let rates = rates_per_tc(&cycles, tc);
    let end = cycles[cycles.len() - 1];
    println!(
        "Γ = 0.8: collisions per particle per t_c {rates:?}, bound {:.1}; last cycle: elastic {:.4}, plate load {:.4}",
        bound * tc,
        end.elastic,
        end.load
    );
    assert!(end.elastic > 0.99, "{end:?}");
    assert!((end.load - 1.0).abs() < 0.01, "{end:?}");
    for w in &cycles {
        assert!(w.rate < bound, "rate {} over {bound}", w.rate);
    }
    assert!(e.min_separation() > -1e-9);
}

#[test]
fn layer_below_gamma_one_with_an_elastic_floor_settles_to_a_stationary_rate() {
    // The layer of `layer_below_gamma_one_has_a_bounded_event_rate` (Γ = 0.8,
    // t_c = 10⁻²) with impacts slower than v = 0.05 √(gσ) elastic (the scene
    // effect `rest`). Without the floor its rate keeps creeping up (5.5/t_c in
    // cycle 20, 14/t_c after 65 cycles): grains idle for t_c still lose energy
    // at their next impact however slow, so the micro-motion cools for ever.
    // With it, energy leaves the micro-motion only through impacts faster than
    // v, while the oscillating plate keeps feeding it, and the two balance.
    // Asserted: every impact slower than v is elastic (`tc_window`); the
    // plate's impulse carries the weight within 1% in every cycle after
    // settling; and the mean rate of cycles 46–60 is within 10% of that of
    // cycles 31–45 (measured over cycles 30–120: 888–939 collisions per
    // particle per cycle, 2.1/t_c; with v = 0.1, 500–530). The pass does not
    // hang on this realisation: seeds 1–4 gave late/early 0.995, 1.026,
    // 1.006 and 1.061.
    let (n, l, depth, tc, floor) = (200, 6.0, 3.0, 1e-2, 0.05);
    let mut e = layer_engine(n, l, 0.8, 0.4, depth, 6, (tc, floor));
    let period = depth.sqrt() / 0.4;
    let mut last = vec![f64::NEG_INFINITY; n];
    let cap = (5000.0 * period) as u64 * n as u64;
    let cycles: Vec<Window> = (1..=60)
        .map(|c| tc_window(&mut e, &mut last, c as f64 * period, cap).expect("over budget"))
        .collect();
    let mean = |w: &[Window]| w.iter().map(|w| w.rate * period).sum::<f64>() / w.len() as f64;
    let (early, late) = (mean(&cycles[30..45]), mean(&cycles[45..60]));
    println!(
        "Γ = 0.8 with the floor v = {floor}: collisions per particle per cycle {early:.1} (cycles 31–45), {late:.1} (46–60)"
    );
    for (c, w) in cycles.iter().enumerate().skip(30) {
        assert!((w.load - 1.0).abs() < 0.01, "cycle {}: {w:?}", c + 1);
    }
    assert!((late / early - 1.0).abs() < 0.1, "{early} then {late}");
    assert!(e.min_separation() > -1e-9);
}

#[test]
fn two_hundred_cycles_at_gamma_three_complete() {
    // Criterion: 200 drive cycles in a small periodic box finish within an event
    // budget, the layer keeps flying (plate collisions every cycle), no overlap.
    let (n, l, depth) = (120, 5.0, 4.0);
    let mut e = layer_engine(n, l, 3.0, 0.4, depth, 7, (1e-3, 0.0));
    let period = depth.sqrt() / 0.4;
    let mut cycles_with_plate = 0;
    for c in 0..200 {
        let before = e.stats().plate;
        assert!(
            run_capped(&mut e, (c + 1) as f64 * period, 5_000_000),
            "cycle {c}"
        );
        if e.stats().plate > before {
            cycles_with_plate += 1;
        }
    }
    assert_eq!(cycles_with_plate, 200);
    let s = e.stats();
    println!(
        "Γ = 3: {} collisions per particle per cycle",
        s.collisions() as f64 / (n as f64 * 200.0)
    );
    assert!(e.min_separation() > -1e-9);
}

/// What a layer on a still plate did over one window of time.
#[derive(Clone, Debug)]
struct RestWindow {
    /// The window, `[t0, t1)`.
    t: (f64, f64),
    /// Collisions (pair and plate) per particle per unit time.
    rate: f64,
    /// Translational temperature `⟨|v − v̄|²⟩/3`, averaged over `TEMP_SAMPLES`
    /// instants spread over the window.
    temp: f64,
    /// Normal impact speeds of the window's pair and plate collisions.
    speeds: ImpactSpeeds,
    /// Plate impulse / (weight × duration).
    load: f64,
    /// Pair virial `Σ J n_z² σ` / (weight × (z̄ − R) × duration).
    moment: f64,
    /// How far the mean centre height `z̄`, averaged over blocks of `BLOCK`
    /// temperature readings, fell from each block to the next ending in the
    /// window: the end of the block, and the potential energy released per
    /// grain over the block's temperature, `g Δz̄/T`.
    falls: Vec<(f64, f64)>,
}

impl RestWindow {
    /// The window's geometric middle.
    fn mid(&self) -> f64 {
        (self.t.0 * self.t.1).sqrt()
    }
}

/// The exact balances over a whole run: `(ΔE + D)/D` (energy: on a still plate
/// the collisions' losses D are all that changes E) and
/// `(ΔP_z − J_plate + M g Δt)/(M g Δt)` (vertical momentum).
#[derive(Clone, Copy, Debug)]
struct Balances {
    energy: f64,
    momentum: f64,
}

/// Instants per window at which the temperature is read.
const TEMP_SAMPLES: usize = 100;

/// Readings of `z̄` and T averaged per block in a window's `falls`.
const BLOCK: usize = 10;

/// A fall `g Δz̄/T` above which the packing rearranged: it released more
/// potential energy per grain than the temperature (fixed packings fall at
/// most 0.27 T in seeds 1–12, `docs/edmd-rest.md`).
const REARRANGED: f64 = 1.0;

/// Runs the rough layer `e` (unit spheres) on a still plate from its clock
/// through the windows between consecutive `edges`, checking on every
/// collision that none slower than the floor dissipated, and `z̄` with the
/// temperature at every reading.
fn still_plate_windows(e: &mut Engine<Omega>, edges: &[f64]) -> (Vec<RestWindow>, Balances) {
    let n = e.len() as f64;
    let g = e.config().gravity;
    let floor = e.config().elastic_below;
    let energy =
        |e: &Engine<Omega>| e.kinetic_energy() + e.rotational_energy() + e.potential_energy();
    let (e_start, p_start, t_start) = (energy(e), e.momentum()[2], e.time());
    let (mut dissipated, mut plate_impulse) = (0.0, 0.0);
    let mut windows = Vec::new();
    // The last block's mean z̄, and the running sums of this one's z̄ and T.
    let mut last_block: Option<f64> = None;
    let (mut block_z, mut block_t) = (0.0, 0.0);
    for w in edges.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let c0 = e.stats().pair + e.stats().plate;
        let mut speeds = ImpactSpeeds::new(100, 4.0 * floor);
        let (mut load, mut vir, mut temp) = (0.0, 0.0, 0.0);
        let mut falls = Vec::new();
        for k in 1..=TEMP_SAMPLES {
            let at = t0 + (t1 - t0) * k as f64 / TEMP_SAMPLES as f64;
            e.run_until(at, |e, ev| {
                let Some(o) = ev.outcome else { return };
                let mstar = if ev.kind == EventKind::Pair { 0.5 } else { 1.0 };
                assert!(
                    (o.e == 1.0 && o.beta == -1.0) || o.vn.abs() >= floor,
                    "a collision at {} slower than the floor dissipated",
                    ev.t
                );
                dissipated += 0.5 * mstar * (1.0 - o.e * o.e) * o.vn * o.vn;
                if o.beta > -1.0 {
                    dissipated += 0.5 * mstar * K_SPHERE / (1.0 + K_SPHERE)
                        * (1.0 - o.beta * o.beta)
                        * o.slip
                        * o.slip;
                }
                speeds.record(ev);
                match ev.kind {
                    EventKind::Plate => load += o.jn,
                    EventKind::Pair => {
                        let dz = e.state_at(ev.j, ev.t).0[2] - e.state_at(ev.i, ev.t).0[2];
                        vir += o.jn * dz * dz;
                    }
                    _ => {}
                }
            });
            let reading = temperature(e);
            temp += reading / TEMP_SAMPLES as f64;
            block_z += mean_height(e) / BLOCK as f64;
            block_t += reading / BLOCK as f64;
            if k % BLOCK == 0 {
                if let Some(z) = last_block {
                    falls.push((at, g * (z - block_z) / block_t));
                }
                last_block = Some(block_z);
                (block_z, block_t) = (0.0, 0.0);
            }
        }
        plate_impulse += load;
        let dt = t1 - t0;
        windows.push(RestWindow {
            t: (t0, t1),
            rate: (e.stats().pair + e.stats().plate - c0) as f64 / (n * dt),
            temp,
            speeds,
            load: load / (n * g * dt),
            moment: vir / (n * g * (mean_height(e) - 0.5) * dt),
            falls,
        });
    }
    let dt = e.time() - t_start;
    let balances = Balances {
        energy: (energy(e) - e_start + dissipated) / dissipated,
        momentum: (e.momentum()[2] - p_start - plate_impulse + n * g * dt) / (n * g * dt),
    };
    (windows, balances)
}

/// `x` on the branch `x > 5/2` of `x − (5/2) ln x = ln(t/t0)` (the cooling law
/// of `docs/edmd-rest.md` with its next term), for `ln(t/t0) > 0.21`.
fn rest_x(t: f64, t0: f64) -> f64 {
    let l = (t / t0).ln();
    let mut x = l + 2.5 * (l + 2.5).ln();
    for _ in 0..50 {
        x -= (x - 2.5 * x.ln() - l) / (1.0 - 2.5 / x);
    }
    x
}

/// The mean of `ln t` over `[a, b]`, `0 ≤ a < b`.
fn mean_log(a: f64, b: f64) -> f64 {
    let t_ln_t = |t: f64| if t > 0.0 { t * t.ln() } else { 0.0 };
    (t_ln_t(b) - t_ln_t(a)) / (b - a) - 1.0
}

/// Least squares of `y` on `a x + b` (`b = 0` when `through_origin`): `(a, b,
/// s)`, `s` the residuals' standard deviation (divided by the degrees of
/// freedom).
fn line_fit(x: &[f64], y: &[f64], through_origin: bool) -> (f64, f64, f64) {
    let n = x.len() as f64;
    let (a, b) = if through_origin {
        let sxy: f64 = x.iter().zip(y).map(|(x, y)| x * y).sum();
        (sxy / x.iter().map(|x| x * x).sum::<f64>(), 0.0)
    } else {
        let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(y).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = x.iter().map(|x| (x - mx) * (x - mx)).sum();
        (sxy / sxx, my - sxy / sxx * mx)
    };
    let dof = n - if through_origin { 1.0 } else { 2.0 };
    let ss: f64 = x.iter().zip(y).map(|(x, y)| (y - a * x - b).powi(2)).sum();
    (a, b, (ss / dof).sqrt())
}

/// The still-plate law fitted to windows: `ω² = β x(t)`, `x` from
/// [`rest_x`], `t0` by golden section on the relative residuals. Returns
/// `(β, t0, s)`, `s` the relative residuals' standard deviation.
fn fit_rest_law(t: &[f64], w2: &[f64]) -> (f64, f64, f64) {
    let cost = |lt0: f64| {
        let x: Vec<f64> = t.iter().map(|&t| rest_x(t, lt0.exp())).collect();
        // Relative residuals: fit 1 = β x/ω².
        let xr: Vec<f64> = x.iter().zip(w2).map(|(x, w)| x / w).collect();
        let (b, _, s) = line_fit(&xr, &vec![1.0; t.len()], true);
        (s, b)
    };
    // ln t0 well below the first window (x(t_1) between about 3 and 40).
    let (mut lo, mut hi) = (t[0].ln() - 30.0, t[0].ln() - 1.0);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (a, b) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if cost(a).0 < cost(b).0 {
            hi = b;
        } else {
            lo = a;
        }
    }
    let lt0 = 0.5 * (lo + hi);
    let (s, beta) = cost(lt0);
    (beta, lt0.exp(), s)
}

/// The still-plate law on one run of `n` rough grains in an `l × l` box, floor
/// `v`, seed `seed` (see `a_layer_at_rest_cools_logarithmically_with_an_elastic_floor`):
/// prints the windows and fits; returns each criterion's verdict, `Err` naming
/// what failed.
fn still_plate_law(n: usize, l: f64, seed: u64, v: f64) -> Vec<Result<String, String>> {
    let mut e = layer_engine(n, l, 0.0, 0.4, 3.0, seed, (0.0, v));
    // Settled by t = 100; then 12 windows, 8 a decade, to t = 10^3.5.
    let edges: Vec<f64> = (0..=12).map(|j| 10f64.powf(2.0 + j as f64 / 8.0)).collect();
    e.run_until(edges[0], |_, _| {});
    let (ws, bal) = still_plate_windows(&mut e, &edges);
    let t: Vec<f64> = ws.iter().map(RestWindow::mid).collect();
    let w2: Vec<f64> = ws.iter().map(|w| w.rate * w.rate).collect();
    let tu: Vec<f64> = ws
        .iter()
        .map(|w| w.speeds.pair.temperature(EventKind::Pair))
        .collect();
    let diss: Vec<f64> = ws
        .iter()
        .map(|w| (w.speeds.pair.dissipative() + w.speeds.plate.dissipative()) as f64)
        .collect();
    let mut out = Vec::new();
    let mut check = |ok: bool, what: String| out.push(if ok { Ok(what) } else { Err(what) });
    println!("seed {seed}: {n} grains, box {l}, v = {v}");
    println!(
        "   t_mid   rate  T_kin     ω√T_kin ⟨u⟩pair/√(πT) ⟨u⟩plate/√(πT/2) shape pair plate  T_u       dissipative  gΔz̄/T"
    );
    for (k, w) in ws.iter().enumerate() {
        let (p, q) = (&w.speeds.pair, &w.speeds.plate);
        let shape = |h: &shaken::edmd::impacts::SpeedHistogram| {
            h.mean_square() / (h.mean() * h.mean()) * PI / 4.0
        };
        println!(
            "  {:7.1} {:6.2} {:.3e} {:.4}  {:.4}        {:.4}           {:.4} {:.4}  {:.3e} {:11} {:+.2}",
            t[k],
            w.rate,
            w.temp,
            w.rate * w.temp.sqrt(),
            p.mean() / (PI * w.temp).sqrt(),
            q.mean() / (PI * w.temp / 2.0).sqrt(),
            shape(p),
            shape(q),
            tu[k],
            diss[k],
            w.falls
                .iter()
                .map(|f| f.1)
                .fold(f64::NEG_INFINITY, f64::max)
        );
    }
    // A. Balances: exact over the run, static in every window.
    check(
        bal.energy.abs() < 1e-6 && bal.momentum.abs() < 1e-9,
        format!(
            "(ΔE + D)/D = {:.1e}, momentum {:.1e}",
            bal.energy, bal.momentum
        ),
    );
    let worst = ws
        .iter()
        .map(|w| (w.load - 1.0).abs().max((w.moment - 1.0).abs()))
        .fold(0.0, f64::max);
    check(
        worst < 0.01,
        format!("plate load and pair moment within {worst:.4} of 1"),
    );
    // B. Flux-weighted Maxwellian impacts at the kinetic temperature.
    let mut dev: f64 = 0.0;
    let mut dev_shape: f64 = 0.0;
    for w in &ws {
        let (p, q) = (&w.speeds.pair, &w.speeds.plate);
        dev = dev.max((p.mean() / (PI * w.temp).sqrt() - 1.0).abs());
        dev = dev.max((q.mean() / (PI * w.temp / 2.0).sqrt() - 1.0).abs());
        for h in [p, q] {
            dev_shape =
                dev_shape.max((h.mean_square() / (h.mean() * h.mean()) * PI / 4.0 - 1.0).abs());
        }
    }
    check(
        dev < 0.03,
        format!("⟨u⟩ within {:.2}% of √(πT), √(πT/2)", 100.0 * dev),
    );
    check(
        dev_shape < 0.02,
        format!("π⟨u²⟩/4⟨u⟩² within {:.2}% of 1", 100.0 * dev_shape),
    );
    // C. The tail above the floor: e^{−v²/4T} of the pair impacts.
    let seen: f64 = ws.iter().map(|w| w.speeds.pair.at_least(v) as f64).sum();
    let expected: f64 = ws
        .iter()
        .zip(&tu)
        .map(|(w, t)| w.speeds.pair.count() as f64 * (-v * v / (4.0 * t)).exp())
        .sum();
    let xbar = tu.iter().map(|t| v * v / (4.0 * t)).sum::<f64>() / tu.len() as f64;
    let tol = 3.0 * (1.0 / expected + (0.01 * xbar).powi(2)).sqrt();
    check(
        (seen / expected - 1.0).abs() < tol,
        format!(
            "pair impacts above v: {seen} against e^(-v²/4T) {expected:.1} (tolerance {:.0}%)",
            100.0 * tol
        ),
    );
    // D. The rate: the leading law fitted to the first 6 windows bounds the
    // last 6, the law with its next term predicts them.
    let fit = 0..6;
    let lt: Vec<f64> = t.iter().map(|t| t.ln()).collect();
    let (b_lead, a_lead, s_abs) = line_fit(&lt[fit.clone()], &w2[fit.clone()], false);
    let t0_lead = (-a_lead / b_lead).exp();
    let s = s_abs / (w2[fit.clone()].iter().sum::<f64>() / 6.0);
    let (beta, t0, s_next) = fit_rest_law(&t[fit.clone()], &w2[fit.clone()]);
    let lbar = lt[fit.clone()].iter().sum::<f64>() / 6.0;
    let sll: f64 = lt[fit.clone()].iter().map(|l| (l - lbar).powi(2)).sum();
    println!(
        "  ω² = β ln(t/t0) on windows 1–6: β = {b_lead:.4e}, t0 = {t0_lead:.4e}, relative residuals s = {s:.2e}"
    );
    println!(
        "  ω² = β x, x − (5/2) ln x = ln(t/t0): β = {beta:.4e}, t0 = {t0:.4e}, s = {s_next:.2e}"
    );
    println!("  window  prediction/measured − 1: leading  next term   σ (fit, discreteness)");
    let mut lead_ok = true;
    let mut next_ok = true;
    for k in 6..12 {
        let r_lead = b_lead * (t[k] / t0_lead).ln() / w2[k] - 1.0;
        let r_next = beta * rest_x(t[k], t0) / w2[k] - 1.0;
        let sig_fit = s * (1.0 + 1.0 / 6.0 + (lt[k] - lbar).powi(2) / sll).sqrt();
        let events: f64 = diss[6..=k].iter().sum();
        let sig_disc = (ws[5].temp / ws[k].temp - 1.0) / events.max(1.0).sqrt();
        let sig = sig_fit.hypot(sig_disc);
        lead_ok &= r_lead >= -3.0 * sig;
        next_ok &= r_next.abs() <= 3.0 * sig;
        println!(
            "  {:7.1}  {:+.2}%  {:+.2}%   {:.2}% ({:.2}%, {:.2}%)",
            t[k],
            100.0 * r_lead,
            100.0 * r_next,
            100.0 * sig,
            100.0 * sig_fit,
            100.0 * sig_disc
        );
    }
    check(
        lead_ok,
        "windows 7–12 below the leading-law envelope + 3σ".into(),
    );
    check(
        next_ok,
        "windows 7–12 within 3σ of the law with its next term".into(),
    );
    // E. T(t): x = v²/4T_u grows with ln t at the derived slope 1/(1 − 5/2x),
    // t counted from the packing's last rearrangement (the law is for a fixed
    // packing; the potential energy a rearrangement releases reheats the
    // micro-motion, which cools again from then). Windows in which it
    // rearranged are left out, the others fitted with one slope and an
    // intercept per stretch between rearrangements, each window at its mean
    // ln t on the stretch's clock.
    let xs: Vec<f64> = tu.iter().map(|t| v * v / (4.0 * t)).collect();
    let mut since = 0.0;
    let mut stretches: Vec<Vec<(f64, usize)>> = vec![Vec::new()];
    for (k, w) in ws.iter().enumerate() {
        match w.falls.iter().rev().find(|f| f.1 > REARRANGED) {
            Some(&(t_r, _)) => {
                println!("  rearranged by t = {t_r:.1}: window {} left out", k + 1);
                since = t_r;
                stretches.push(Vec::new());
            }
            None => stretches
                .last_mut()
                .expect("a stretch")
                .push((mean_log(w.t.0 - since, w.t.1 - since), k)),
        }
    }
    let (mut sxy, mut sxx, mut x_sum, mut n_diss, mut fitted) = (0.0, 0.0, 0.0, 0.0, 0);
    for st in stretches.iter().filter(|st| st.len() > 1) {
        let m = st.len() as f64;
        let lm = st.iter().map(|&(l, _)| l).sum::<f64>() / m;
        let xm = st.iter().map(|&(_, k)| xs[k]).sum::<f64>() / m;
        for &(l, k) in st {
            sxy += (l - lm) * (xs[k] - xm);
            sxx += (l - lm) * (l - lm);
            n_diss += diss[k];
        }
        x_sum += xm * m;
        fitted += st.len();
    }
    let (bx, xbar) = (sxy / sxx, x_sum / fitted as f64);
    let ratio = bx * (1.0 - 2.5 / xbar);
    check(
        (ratio - 1.0).abs() <= 3.0 / n_diss.max(1.0).sqrt(),
        format!(
            "dx/dln t = {bx:.3} against 1/(1 − 5/(2 x̄)) = {:.3} at x̄ = {xbar:.2}: ratio {ratio:.3} (tolerance ±{:.3}, {n_diss} dissipative impacts in {fitted} windows)",
            1.0 / (1.0 - 2.5 / xbar),
            3.0 / n_diss.max(1.0).sqrt()
        ),
    );
    out
}

#[test]
#[ignore = "twelve seeds, about two minutes"]
fn still_plate_seeds() {
    for seed in 1..=12 {
        let clock = std::time::Instant::now();
        let r = still_plate_law(60, 5.3, seed, 0.2);
        println!("  {:.1} s", clock.elapsed().as_secs_f64());
        for x in r {
            println!("  {x:?}");
        }
    }
}

#[test]
fn a_layer_at_rest_cools_logarithmically_with_an_elastic_floor() {
    // 60 rough grains (Bizon's law, μ = 0.5) in a 5.3σ periodic box on a still
    // plate with the floor v = 0.2 √(gσ) and no contact time, settled by t = 100,
    // then 12 log-spaced windows to t = 10^3.5 (`docs/edmd-rest.md` derives the
    // law and tabulates seeds 1–12; `still_plate_seeds` reruns them). Asserted
    // (`still_plate_law`), each able to fail:
    // A. no impact slower than v dissipates; ΔE = −D within 1e-6 of D and
    //    ΔP_z = J_plate − M g Δt within 1e-9 of M g Δt over the run; the plate
    //    carries the weight and the pair virial its moment within 1% in every
    //    window;
    // B. the impacts are those of a Maxwellian at the kinetic temperature:
    //    ⟨u⟩ = √(πT) for pairs and √(πT/2) at the plate within 3% (six times
    //    the sampling error of T from 100 readings of 60 grains), and the
    //    Rayleigh shape π⟨u²⟩/4⟨u⟩² = 1 within 2%;
    // C. the impacts above v number e^{−v²/4T} of the pair impacts, within 3σ
    //    of Poisson counting and of a 1% error in T (amplified x = v²/4T times);
    // D. ω² = β ln(t/t0) fitted to windows 1–6 bounds windows 7–12 (the next
    //    term makes x concave in ln t: measured never more than 3σ above it),
    //    and ω² = β x with x − (5/2) ln x = ln(t/t0) predicts them within 3σ,
    //    σ the fit's prediction error from its residuals combined with the
    //    discreteness of the cooling: (T(t₆)/T(t) − 1)/√(dissipative impacts
    //    since t₆), each of them a step of about 2% in T;
    // E. x = v²/4T, T from the pair impacts' ⟨u²⟩/4, grows with ln t at the
    //    derived slope 1/(1 − 5/(2x)) within 3/√(dissipative impacts), t
    //    counted from the packing's last rearrangement: a fall of the mean
    //    height, block of 10 readings to the next, releasing more potential
    //    energy per grain than T (g Δz̄ > T; fixed packings fall at most 0.27 T,
    //    seed 5's rearrangement 1.75 T). Windows with one are left out, the
    //    stretches between fitted with one slope (seed 1 has none).
    let verdicts = still_plate_law(60, 5.3, 1, 0.2);
    for v in &verdicts {
        println!("{v:?}");
    }
    let failed: Vec<&String> = verdicts.iter().filter_map(|v| v.as_ref().err()).collect();
    assert!(failed.is_empty(), "{failed:?}");
}
