//! Located transitions checked against closed forms and against brute-force
//! simulation — not against the code path that located them.

use shaken::ball::locate::locate;
use shaken::ball::orbit::{Attractor, SearchOptions, find_attractor};
use shaken::ball::transitions::{Transition, TransitionOptions};
use shaken::ball::{BallParams, Tolerances};
use shaken::output::Progress;
use std::f64::consts::PI;

fn transitions(lo: f64, hi: f64, grid: usize) -> Vec<Transition> {
    let opts = TransitionOptions {
        gamma_min: lo,
        gamma_max: hi,
        grid,
        ..TransitionOptions::default()
    };
    locate(&opts, Tolerances::default(), &Progress::new(0, "", true)).unwrap()
}

fn near(found: &[Transition], gamma: f64) -> &Transition {
    found
        .iter()
        .min_by(|a, b| (a.gamma - gamma).abs().total_cmp(&(b.gamma - gamma).abs()))
        .expect("no transition found")
}

/// Closed forms. A flight from rest (launch at sin θ = 1/Γ) lasts exactly n periods
/// when `2πn cos θa = (2πn)²/(2Γ)`, i.e. `Γ = sqrt(1 + n²π²)`. The relaunch orbit
/// with flight n periods launches at `cos θ = nπ/Γ` and has multiplier
/// `1 − sqrt(Γ² − n²π²)`, which reaches −1 at `Γ = sqrt(4 + n²π²)`.
#[test]
fn whole_period_flights_and_period_doublings_match_closed_forms() {
    let found = transitions(1.0, 7.0, 600);
    for n in [1.0, 2.0] {
        let whole = (1.0 + n * n * PI * PI).sqrt();
        let t = near(&found, whole);
        assert_eq!(t.kind, "whole_period_flight", "{t:?}");
        assert!(
            (t.gamma - whole).abs() < 1e-9,
            "n = {n}: {} vs {whole}",
            t.gamma
        );

        let pd = (4.0 + n * n * PI * PI).sqrt();
        let t = near(&found, pd);
        assert_eq!(t.kind, "period_doubling", "{t:?}");
        assert!((t.gamma - pd).abs() < 1e-9, "n = {n}: {} vs {pd}", t.gamma);
    }
    assert!(found.windows(2).all(|w| w[0].gamma <= w[1].gamma));
}

fn attractor(gamma: f64) -> Attractor {
    let opts = SearchOptions {
        transient: 20_000,
        max_period: 64,
        repeat_tol: 1e-9,
    };
    find_attractor(
        BallParams {
            gamma,
            restitution: 0.0,
        },
        Tolerances::default(),
        opts,
    )
    .unwrap()
}

fn period(a: &Attractor) -> Option<(usize, u64, bool)> {
    match a {
        Attractor::Periodic(o) => Some((o.flights.len(), o.period_cycles, o.rests())),
        Attractor::Aperiodic(_) => None,
    }
}

/// Brute force: long simulations from rest on either side of each transition in
/// [1, 5] show a different attractor. At the soft landing the ball meets the plate
/// where the gap's curvature changes sign on the plate's way down,
/// `θb = π − arcsin(1/Γ)` (not the take-off phase `arcsin(1/Γ)`), so the gap has a
/// triple zero there: `G ≈ αΔΓ + G'''(τ − τ*)³/6` puts the contact at
/// `τ − τ* ∝ ΔΓ^(1/3)` and the impact speed `G' ∝ ΔΓ^(2/3)`, not the `ΔΓ^(1/2)` of
/// an ordinary grazing contact.
#[test]
fn brute_force_simulation_confirms_the_transitions_below_five() {
    let found = transitions(1.0, 5.0, 400);
    let kinds: Vec<&str> = found.iter().map(|t| t.kind).collect();
    for k in [
        "whole_period_flight",
        "period_doubling",
        "rest_begins",
        "soft_landing",
    ] {
        assert!(kinds.contains(&k), "missing {k} in {kinds:?}");
    }
    for t in found.iter().filter(|t| t.gamma < 4.7) {
        let d = 1e-3;
        let (below, above) = (
            period(&attractor(t.gamma - d)),
            period(&attractor(t.gamma + d)),
        );
        assert_ne!(
            below, above,
            "{} at {}: same attractor on both sides",
            t.kind, t.gamma
        );
    }
    let soft = found.iter().find(|t| t.kind == "soft_landing").unwrap();
    assert!(
        (soft.gamma - 4.6033).abs() < 1e-3,
        "soft landing at {}",
        soft.gamma
    );
    // Impact speed of the rest orbit just below the soft landing ~ (Γs − Γ)^(2/3).
    let speed = |dg: f64| match attractor(soft.gamma - dg) {
        Attractor::Periodic(o) => o.min_impact_speed(),
        Attractor::Aperiodic(_) => f64::NAN,
    };
    let (s1, s2) = (speed(1e-4), speed(1e-6));
    assert!(s2 < 2e-2 && s1 > s2, "speeds {s1} {s2}");
    let slope = (s1 / s2).log10() / 2.0;
    assert!(
        (slope - 2.0 / 3.0).abs() < 0.03,
        "impact speed scales as (ΔΓ)^{slope}"
    );
}

/// The soft landing is at `θb = π − arcsin(1/Γ)`, where the gap's curvature
/// changes sign on the plate's way down, and the landing phase closes on it as
/// `ΔΓ^(1/3)`: at `Γs − 1e-6` the softest landing of the rest orbit is at
/// 2.8999 rad against `θb = 2.9226`, and a hundredfold smaller ΔΓ brings it
/// 100^(1/3) ≈ 4.6 times closer.
#[test]
fn soft_landing_phase_closes_on_theta_b_as_the_cube_root_of_the_distance() {
    let found = transitions(4.55, 4.65, 40);
    let soft = found.iter().find(|t| t.kind == "soft_landing").unwrap();
    let theta_b = PI - (1.0 / soft.gamma).asin();
    let landing = |dg: f64| match attractor(soft.gamma - dg) {
        Attractor::Periodic(o) => {
            o.flights
                .iter()
                .min_by(|a, b| a.impact_speed.total_cmp(&b.impact_speed))
                .unwrap()
                .landing_theta
        }
        Attractor::Aperiodic(_) => f64::NAN,
    };
    let (l4, l6, l8) = (landing(1e-4), landing(1e-6), landing(1e-8));
    assert!((theta_b - 2.9226).abs() < 5e-5, "theta_b = {theta_b}");
    assert!(
        (l6 - 2.8999).abs() < 5e-5,
        "landing phase {l6} at 1e-6 below"
    );
    assert!(
        l4 < l6 && l6 < l8 && l8 < theta_b,
        "{l4} {l6} {l8} {theta_b}"
    );
    for (a, b) in [(l4, l6), (l6, l8)] {
        let exponent = ((theta_b - a) / (theta_b - b)).log10() / 2.0;
        assert!(
            (exponent - 1.0 / 3.0).abs() < 0.02,
            "landing phase closes as ΔΓ^{exponent}"
        );
    }
}

/// A grazing inside an orbit through rest, located against an independent
/// solve of its condition. Near Γ = 7.184 the e = 0 attractor is one flight
/// from rest (launched at `θa = arcsin(1/Γ)`), landing after `τ1` where the
/// plate accelerates down faster than g, so the ball leaves again at once
/// from `θ1 = θa + τ1`, and a second flight that lands and rests. The second
/// flight passes over a minimum of its gap
/// `G2(t) = sin θ1 + t cos θ1 − t²/(2Γ) − sin(θ1 + t)`; where that minimum
/// touches zero (`G2 = G2' = 0` at `t = m`) the flight splits in two. The
/// three conditions on (Γ, τ1, m) — the first landing and the tangency — are
/// solved here by Newton's method with a finite-difference Jacobian, written
/// from the ball's and the plate's positions alone.
#[test]
fn grazing_inside_a_rest_orbit_matches_the_tangency_condition() {
    let residual = |x: [f64; 3]| -> [f64; 3] {
        let [gamma, tau1, m] = x;
        let ta = (1.0 / gamma).asin();
        let t1 = ta + tau1;
        [
            ta.sin() + ta.cos() * tau1 - tau1 * tau1 / (2.0 * gamma) - t1.sin(),
            t1.sin() + t1.cos() * m - m * m / (2.0 * gamma) - (t1 + m).sin(),
            t1.cos() - m / gamma - (t1 + m).cos(),
        ]
    };
    let tau = 2.0 * PI;
    let mut x = [7.18398, 2.142198 * tau, 1.171104 * tau];
    for _ in 0..50 {
        let r = residual(x);
        let mut jac = [[0.0; 3]; 3];
        for j in 0..3 {
            let h = 1e-7 * x[j].abs().max(1.0);
            let mut xp = x;
            xp[j] += h;
            let rp = residual(xp);
            for i in 0..3 {
                jac[i][j] = (rp[i] - r[i]) / h;
            }
        }
        // Cramer's rule for J δ = −r.
        let det3 = |a: [[f64; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let d = det3(jac);
        for (j, xj) in x.iter_mut().enumerate() {
            let mut a = jac;
            for i in 0..3 {
                a[i][j] = -r[i];
            }
            *xj += det3(a) / d;
        }
    }
    let r = residual(x);
    assert!(r.iter().all(|v| v.abs() < 1e-12), "residual {r:?}");
    let [gamma_g, tau1, m] = x;
    // The tangency is a minimum on a convex arc, away from θb.
    let theta = (1.0 / gamma_g).asin() + tau1 + m;
    assert!(
        theta.sin() - 1.0 / gamma_g > 0.05,
        "curvature at the tangency"
    );

    let found = transitions(7.17, 7.2, 30);
    let t = near(&found, gamma_g);
    assert_eq!(t.kind, "grazing", "{t:?}");
    assert!(
        (t.gamma - gamma_g).abs() < 1e-9,
        "located {} vs tangency {gamma_g}",
        t.gamma
    );
    // Brute force on either side: the second flight splits in two.
    let flights = |g: f64| period(&attractor(g)).map(|p| p.0);
    assert_eq!(flights(gamma_g - 1e-4), Some(2));
    assert_eq!(flights(gamma_g + 1e-4), Some(3));
}
