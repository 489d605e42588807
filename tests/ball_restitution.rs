//! The bouncing ball (0 < e < 1): Newton orbits and multipliers against the
//! closed-form period-n orbits, the Jacobian against finite differences, the
//! located transitions against the closed forms, the limit e → 0 against the
//! completely inelastic results, and coexisting attractors against brute force.

use shaken::ball::basins::{BasinOptions, scan};
use shaken::ball::impact::{
    first_contact_is_the_periodic_one, flight_jacobian, monodromy, period_n_birth,
    period_n_closed_form, period_n_doubling,
};
use shaken::ball::locate::locate;
use shaken::ball::orbit::{Attractor, SearchOptions, bouncing, find_attractor, rest_orbit};
use shaken::ball::sim::ChatterMode;
use shaken::ball::transitions::{Transition, TransitionOptions};
use shaken::ball::{Ball, BallParams, Tolerances};
use shaken::output::Progress;
use std::f64::consts::{PI, TAU};

fn params(gamma: f64, restitution: f64) -> BallParams {
    BallParams { gamma, restitution }
}

fn circ(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// Newton on the exact impact map, started 0.05 rad and 10% away, lands on the
/// closed-form orbit `cos θ* = nπ(1 − e)/((1 + e)Γ)`, `w* = 2πne/((1 + e)Γ)`, and
/// its multipliers are the roots of `λ² − (1 + e² − (1 + e)²Γ sin θ*)λ + e²`.
#[test]
fn newton_orbits_and_multipliers_match_the_closed_form_period_n_orbits() {
    let mut checked = 0;
    for (n, e) in [(1, 0.3), (1, 0.5), (1, 0.7), (2, 0.5), (2, 0.7)] {
        let (lo, hi) = (period_n_birth(n, e), period_n_doubling(n, e));
        for k in 1..8 {
            let gamma = lo + (hi - lo) * k as f64 / 8.0;
            if gamma <= 1.0 {
                continue;
            }
            let c = period_n_closed_form(n, e, gamma).unwrap();
            if !first_contact_is_the_periodic_one(n, gamma, c.theta, c.w) {
                continue;
            }
            let o = bouncing(
                params(gamma, e),
                Tolerances::default(),
                (c.theta + 0.05, 1.1 * c.w),
                1,
                u64::from(n),
            )
            .unwrap_or_else(|| panic!("no orbit at n = {n}, e = {e}, gamma = {gamma}"));
            let f = o.flights[0];
            assert!(circ(f.takeoff_theta, c.theta) < 1e-9, "{f:?} vs {c:?}");
            assert!((f.launch_speed - c.w).abs() < 1e-9);
            assert!((f.impact_speed - c.u).abs() < 1e-9);
            assert!((f.tau - TAU * f64::from(n)).abs() < 1e-9);
            let m = o.floquet.unwrap();
            for (a, b) in m.iter().zip(c.multipliers.iter()) {
                assert!(
                    (a.re - b.re).abs() < 1e-9 && (a.im.abs() - b.im.abs()).abs() < 1e-9,
                    "n = {n}, e = {e}, gamma = {gamma}: {m:?} vs {:?}",
                    c.multipliers
                );
            }
            assert!(m[0].norm() < 1.0);
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} orbits checked");
}

/// One flight's Jacobian against central differences of the simulated map.
#[test]
fn flight_jacobian_matches_finite_differences() {
    let (gamma, e) = (2.3, 0.6);
    let tol = Tolerances::default();
    let map = |theta: f64, w: f64| {
        let mut b = Ball::launched(params(gamma, e), tol, theta, w).unwrap();
        let f = b.next_flight().unwrap();
        (f.takeoff_theta + f.tau, e * f.impact_speed, f)
    };
    for (theta, w) in [(0.4, 0.9), (1.2, 0.3), (2.0, 1.5), (5.5, 0.7)] {
        let (_, _, f) = map(theta, w);
        let j = flight_jacobian(gamma, e, &f);
        let h = 1e-6;
        let (tp, wp, _) = map(theta + h, w);
        let (tm, wm, _) = map(theta - h, w);
        let (tq, wq, _) = map(theta, w + h);
        let (tr, wr, _) = map(theta, w - h);
        let fd = [
            [(tp - tm) / (2.0 * h), (tq - tr) / (2.0 * h)],
            [(wp - wm) / (2.0 * h), (wq - wr) / (2.0 * h)],
        ];
        for r in 0..2 {
            for c in 0..2 {
                assert!(
                    (fd[r][c] - j[r][c]).abs() < 1e-6 * (1.0 + j[r][c].abs()),
                    "({theta}, {w}) [{r}][{c}]: {} vs {}",
                    fd[r][c],
                    j[r][c]
                );
            }
        }
        // det J = e w / u: the map contracts areas by e w/u each flight.
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        assert!((det - e * w / f.impact_speed).abs() < 1e-10, "det {det}");
    }
}

/// Around any periodic orbit of p flights the multipliers multiply to e^(2p).
#[test]
fn multipliers_of_a_period_two_orbit_multiply_to_e_to_the_four() {
    let e = 0.5;
    let gamma = 1.6;
    let Attractor::Periodic(o) = (1..40)
        .map(|j| {
            shaken::ball::orbit::find_attractor_from(
                params(gamma, e),
                Tolerances::default(),
                SearchOptions::default(),
                Some((0.3 * j as f64, 1.0)),
            )
            .unwrap()
        })
        .find(|a| matches!(a, Attractor::Periodic(o) if !o.rests() && o.flights.len() == 2))
        .expect("no P2 bouncing orbit at gamma 1.6")
    else {
        unreachable!()
    };
    let m = monodromy(gamma, e, &o.flights);
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    assert!((det - e.powi(4)).abs() < 1e-9, "det {det}");
    let f = o.floquet.unwrap();
    let prod_re = f[0].re * f[1].re - f[0].im * f[1].im;
    assert!((prod_re - e.powi(4)).abs() < 1e-9);
}

fn transitions(lo: f64, hi: f64, grid: usize, e: f64) -> Vec<Transition> {
    let opts = TransitionOptions {
        gamma_min: lo,
        gamma_max: hi,
        grid,
        restitution: e,
        ..TransitionOptions::default()
    };
    locate(&opts, Tolerances::default(), &Progress::new(0, "", true)).unwrap()
}

/// The located birth (saddle-node, seen from above as a window start) and
/// period doubling of the period-1 orbit against the closed forms, to 1e-9.
#[test]
fn located_birth_and_period_doubling_match_the_closed_forms() {
    for e in [0.5, 0.35] {
        let (birth, pd) = (period_n_birth(1, e), period_n_doubling(1, e));
        let found = transitions(birth - 0.02, pd + 0.03, 80, e);
        let at = |g: f64, kind: &str| {
            found
                .iter()
                .find(|t| (t.gamma - g).abs() < 1e-9 && t.kind == kind)
                .unwrap_or_else(|| panic!("e = {e}: no {kind} at {g} in {found:#?}"))
        };
        let b = at(birth, "window_start");
        assert_eq!(b.above, "P1 (1 flight)");
        let m = b.multipliers.unwrap()[0];
        assert!((m.re - 1.0).abs() < 1e-3 && m.im == 0.0, "{m:?}");
        let d = at(pd, "period_doubling");
        assert!((d.multipliers.unwrap()[0].re + 1.0).abs() < 1e-3);
        assert_eq!(d.below, "P1 (1 flight)");
        assert!(
            ["P2 (2 flights)", "aperiodic"].contains(&d.above.as_str()),
            "{d:?}"
        );
    }
}

/// e → 0: the closed-form period doubling tends to the e = 0 one,
/// sqrt(4 + π²), linearly in e; the multipliers tend to the e = 0 relaunch
/// orbit's (computed by the e = 0 code) and 0; and the grazing where the
/// period-1 orbit becomes physical tends to the e = 0 whole-period flight
/// sqrt(1 + π²), where the e = 0 landing starts to relaunch, as e^(1/2).
#[test]
fn the_bouncing_orbits_connect_to_the_inelastic_results_as_e_goes_to_zero() {
    let pd0 = (4.0 + PI * PI).sqrt();
    let whole0 = (1.0 + PI * PI).sqrt();
    let gaps: Vec<f64> = [1e-2, 1e-3, 1e-4]
        .iter()
        .map(|&e| (period_n_doubling(1, e) - pd0).abs())
        .collect();
    assert!(
        gaps[0] > 5.0 * gaps[1] && gaps[1] > 5.0 * gaps[2] && gaps[2] < 1e-3,
        "{gaps:?}"
    );

    let Attractor::Periodic(inelastic) = find_attractor(
        params(3.5, 0.0),
        Tolerances::default(),
        SearchOptions::default(),
    )
    .unwrap() else {
        panic!("no e = 0 orbit at 3.5")
    };
    let lambda0 = inelastic.multiplier.unwrap();
    assert!((lambda0 - (1.0 - (3.5f64 * 3.5 - PI * PI).sqrt())).abs() < 1e-9);
    for e in [1e-3, 1e-5] {
        let c = period_n_closed_form(1, e, 3.5).unwrap();
        let o = bouncing(params(3.5, e), Tolerances::default(), (c.theta, c.w), 1, 1).unwrap();
        let m = o.floquet.unwrap();
        // Linear in e: d(tr)/de = −2Γ sin θ* − 2πΓ cos θ*/(Γ sin θ*) + … ≈ −18 here.
        assert!(
            (m[0].re - lambda0).abs() < 30.0 * e,
            "e = {e}: {m:?} vs {lambda0}"
        );
        assert!(m[1].norm() < 10.0 * e);
    }

    // Lowest Γ where the closed-form period-1 flight's first contact is the
    // periodic one (bisection on the independent contact search).
    let grazing = |e: f64| {
        let ok = |g: f64| {
            period_n_closed_form(1, e, g)
                .is_some_and(|c| first_contact_is_the_periodic_one(1, g, c.theta, c.w))
        };
        let (mut lo, mut hi) = (period_n_birth(1, e) + 1e-9, pd0);
        assert!(!ok(lo) && ok(hi));
        while hi - lo > 1e-10 {
            let mid = 0.5 * (lo + hi);
            if ok(mid) { hi = mid } else { lo = mid }
        }
        hi
    };
    // (For e above about 0.02 the orbit is physical from its birth on.)
    let d: Vec<f64> = [1e-2, 1e-3, 1e-4]
        .iter()
        .map(|&e| whole0 - grazing(e))
        .collect();
    // Leading order (module docs of ball::impact): Γ_g ≈ sqrt(1 + π²) −
    // 4π sqrt(e/3)/sqrt(1 + π²), so the gap closes as e^(1/2).
    let lead: Vec<f64> = [1e-2f64, 1e-3, 1e-4]
        .iter()
        .map(|&e| 4.0 * PI * (e / 3.0).sqrt() / whole0)
        .collect();
    let rel: Vec<f64> = d
        .iter()
        .zip(&lead)
        .map(|(a, b)| (a / b - 1.0).abs())
        .collect();
    assert!(d.iter().all(|&x| x > 0.0), "{d:?}");
    assert!(
        rel[0] > rel[1] && rel[1] > rel[2] && rel[2] < 0.02,
        "{d:?} vs {lead:?}"
    );
}

/// At e = 0.5, Γ = 1.3 the ball that starts at rest chatters to rest every
/// cycle, while a fast enough launch settles on the period-1 bouncing orbit:
/// two attractors, with fractions that add to one. Brute force (the bounce-by-
/// bounce simulation, no closed-form chattering) confirms both.
#[test]
fn complete_chattering_and_the_period_one_orbit_coexist() {
    let (gamma, e) = (1.3, 0.5);
    let basins = scan(
        params(gamma, e),
        Tolerances::default(),
        SearchOptions::default(),
        &BasinOptions::default(),
    )
    .unwrap();
    let names: Vec<String> = basins
        .iter()
        .map(|b| shaken::ball::transitions::describe(&b.attractor))
        .collect();
    assert!(
        names.contains(&"P1 chatter (1 flight)".to_string())
            && names.contains(&"P1 (1 flight)".to_string()),
        "{names:?}"
    );
    let total: f64 = basins.iter().map(|b| b.fraction).sum();
    assert!((total - 1.0).abs() < 1e-12);

    let brute = Tolerances {
        chatter_mode: ChatterMode::BounceByBounce,
        ..Tolerances::default()
    };
    let mut rest = Ball::new(params(gamma, e), brute).unwrap();
    let rests = (0..5000)
        .filter(|_| rest.next_flight().unwrap().outcome != shaken::ball::Outcome::Relaunch)
        .count();
    assert!(rests > 10, "bounce by bounce from rest: {rests} rests");
    let c = period_n_closed_form(1, e, gamma).unwrap();
    let mut p1 = Ball::launched(params(gamma, e), brute, c.theta + 0.02, c.w * 0.95).unwrap();
    let last = (0..2000).map(|_| p1.next_flight().unwrap()).last().unwrap();
    assert!(circ(last.landing_theta, c.theta) < 1e-9 && (last.tau - TAU).abs() < 1e-9);
}

/// The end of complete chattering located by continuation: just below, the
/// bounce-by-bounce simulation from rest comes back to rest every cycle; just
/// above, it does not within the cycle.
#[test]
fn end_of_complete_chattering_is_confirmed_bounce_by_bounce() {
    let e = 0.5;
    let found = transitions(1.4, 1.62, 40, e);
    let end = found
        .iter()
        .find(|t| t.kind == "chattering_ends" && t.below == "P1 chatter (1 flight)")
        .unwrap_or_else(|| panic!("{found:#?}"));
    let brute = Tolerances {
        chatter_mode: ChatterMode::BounceByBounce,
        ..Tolerances::default()
    };
    for (dg, expect) in [(-1e-4, true), (1e-4, false)] {
        let o = rest_orbit(params(end.gamma + dg, e), Tolerances::default(), 1).unwrap();
        assert_eq!(o.is_some(), expect, "closed form at {dg}");
        let mut ball = Ball::new(params(end.gamma + dg, e), brute).unwrap();
        let first = ball.next_flight().unwrap();
        let mut rested = false;
        while let Ok(f) = ball.next_flight() {
            if f.landing_cycle > first.takeoff_cycle + 1 {
                break;
            }
            if f.outcome != shaken::ball::Outcome::Relaunch {
                rested =
                    f.landing_cycle == first.takeoff_cycle || f.landing_theta < ball.arcs().theta_a;
                break;
            }
        }
        assert_eq!(rested, expect, "bounce by bounce at {dg}");
    }
}

/// Point `i` of the default 500-point grid over 1 < Γ < 11 at e > 0.
fn default_grid_point(i: usize) -> f64 {
    let lo = 1.0 + 1e-6;
    lo + (11.0 - lo) * i as f64 / 499.0
}

/// At e = 0.5 the orbit P6 (5 flights) lives from a saddle-node at
/// Γ = 3.1164757938369 to its period doubling at 3.1223541198270 (both from
/// `docs/ball-oracles/e05-p6-window.py`: the 5-flight map in 50 digits,
/// fixed point and det(J ∓ I) = 0 solved together). No point of the default
/// grid falls in that window: the grid sees its doubled orbit P12 (10
/// flights) at 3.1242, which, continued down, collapses onto it. Both ends are
/// found from there, to 1e-9. (Newton from the grid point, 5e-3 away, fails
/// at 3.1192392650, inside the window; the bisection once took that failure
/// for the end of an orbit and reported an `attractor_change`.)
#[test]
fn the_p6_window_seen_through_its_doubled_orbit_matches_the_oracle() {
    let (sn, pd) = (3.116_475_793_836_915, 3.122_354_119_826_974);
    let found = transitions(default_grid_point(100), default_grid_point(112), 13, 0.5);
    let at = |g: f64, kind: &str| {
        found
            .iter()
            .find(|t| t.kind == kind && (t.gamma - g).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no {kind} at {g} in {found:#?}"))
    };
    assert_eq!(at(sn, "window_start").above, "P6 (5 flights)");
    let d = at(pd, "period_doubling");
    assert_eq!(
        (d.below.as_str(), d.above.as_str()),
        ("P6 (5 flights)", "P12 (10 flights)")
    );
    assert!(
        found
            .iter()
            .all(|t| t.kind != "attractor_change" && (t.gamma - 3.119_239_265).abs() > 1e-6),
        "{found:#?}"
    );
}

/// The grazing where the period-1 orbit becomes physical at small e: its
/// flight's gap touches zero at a minimum on the convex arc,
/// `G(m) = G'(m) = 0`. Located by `ball transitions` as the lower end of
/// `P1 (1 flight)`, against `docs/ball-oracles/p1-grazing.py` (the
/// closed-form orbit and the two conditions solved by Newton in (m, Γ), 50
/// digits), to 1e-9.
#[test]
fn grazings_of_the_period_one_orbit_match_the_tangency_condition() {
    for (e, gamma_g, lo, hi, grid) in [
        (1e-2, 3.093_050_921_219_054, 3.0, 3.4, 40),
        (1e-3, 3.228_904_089_215_195, 3.0, 3.4, 40),
        (1e-4, 3.275_059_382_291_398, 3.2, 3.35, 30),
    ] {
        let found = transitions(lo, hi, grid, e);
        let t = found
            .iter()
            .find(|t| (t.gamma - gamma_g).abs() < 1e-9)
            .unwrap_or_else(|| panic!("e = {e}: nothing at {gamma_g} in {found:#?}"));
        assert_eq!(
            (t.kind, t.above.as_str()),
            ("grazing", "P1 (1 flight)"),
            "{t:?}"
        );
    }
}
