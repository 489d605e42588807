//! Located transitions checked against closed forms and against brute-force
//! simulation — not against the code path that located them.

use shaken::ball::locate::locate;
use shaken::ball::orbit::{
    Attractor, MAX_REST_CYCLES, SearchOptions, describe, find_attractor, rest_orbit,
};
use shaken::ball::transitions::{Transition, TransitionOptions};
use shaken::ball::{Ball, BallParams, ChatterMode, Tolerances};
use shaken::output::Progress;
use std::f64::consts::PI;

fn transitions(lo: f64, hi: f64, grid: usize) -> Vec<Transition> {
    transitions_at(lo, hi, grid, 0.0)
}

fn transitions_at(lo: f64, hi: f64, grid: usize, restitution: f64) -> Vec<Transition> {
    let opts = TransitionOptions {
        gamma_min: lo,
        gamma_max: hi,
        grid,
        restitution,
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

/// The conditions of a grazing inside an orbit through rest (`e = 0`),
/// written from the ball's and the plate's positions alone: flights
/// `1 … n` launched with the plate's velocity, from `θa = arcsin(1/Γ)` and
/// then each from the previous landing (where the plate accelerates down
/// faster than g, so the ball leaves again at once), land after `τk`; the
/// next flight's gap `G(t) = sin θ + t cos θ − t²/(2Γ) − sin(θ + t)` touches
/// zero at its minimum, `G = G' = 0` at `t = m`. The `n + 2` conditions on
/// `x = [Γ, τ1 … τn, m]` are solved by Newton's method with a
/// finite-difference Jacobian (Gaussian elimination); returns `x` and the
/// phase of the tangency.
fn grazing_from_rest(mut x: Vec<f64>) -> (Vec<f64>, f64) {
    let n = x.len() - 2;
    let residual = |x: &[f64]| -> (Vec<f64>, f64) {
        let gamma = x[0];
        let gap =
            |th: f64, t: f64| th.sin() + th.cos() * t - t * t / (2.0 * gamma) - (th + t).sin();
        let mut th = (1.0 / gamma).asin();
        let mut r = Vec::with_capacity(n + 2);
        for &tau in &x[1..=n] {
            r.push(gap(th, tau));
            th += tau;
        }
        let m = x[n + 1];
        r.push(gap(th, m));
        r.push(th.cos() - m / gamma - (th + m).cos());
        (r, th + m)
    };
    for _ in 0..50 {
        let (r, _) = residual(&x);
        // Columns of the Jacobian, then J δ = −r by elimination with pivoting.
        let mut a: Vec<Vec<f64>> = vec![vec![0.0; n + 3]; n + 2];
        for j in 0..n + 2 {
            let h = 1e-7 * x[j].abs().max(1.0);
            let mut xp = x.clone();
            xp[j] += h;
            let (rp, _) = residual(&xp);
            for i in 0..n + 2 {
                a[i][j] = (rp[i] - r[i]) / h;
            }
        }
        for i in 0..n + 2 {
            a[i][n + 2] = -r[i];
        }
        for c in 0..n + 2 {
            let p = (c..n + 2)
                .max_by(|&i, &k| a[i][c].abs().total_cmp(&a[k][c].abs()))
                .unwrap();
            a.swap(c, p);
            let pivot = a[c].clone();
            for row in &mut a[c + 1..] {
                let f = row[c] / pivot[c];
                for (v, p) in row[c..].iter_mut().zip(&pivot[c..]) {
                    *v -= f * p;
                }
            }
        }
        for c in (0..n + 2).rev() {
            let tail: f64 = (c + 1..n + 2).map(|k| a[c][k] * a[k][n + 2]).sum();
            a[c][n + 2] = (a[c][n + 2] - tail) / a[c][c];
        }
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += a[j][n + 2];
        }
    }
    let (r, theta) = residual(&x);
    assert!(r.iter().all(|v| v.abs() < 1e-12), "residual {r:?}");
    (x, theta)
}

/// A grazing inside an orbit through rest, located against an independent
/// solve of its condition ([`grazing_from_rest`]). Near Γ = 7.184 the e = 0
/// attractor is one flight from rest, landing where the plate accelerates
/// down faster than g, and a second flight that lands and rests; where the
/// minimum of the second flight's gap touches zero the flight splits in two.
#[test]
fn grazing_inside_a_rest_orbit_matches_the_tangency_condition() {
    let tau = 2.0 * PI;
    let (x, theta) = grazing_from_rest(vec![7.18398, 2.142198 * tau, 1.171104 * tau]);
    let gamma_g = x[0];
    // The tangency is a minimum on a convex arc, away from θb.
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

/// Grazings deep inside long orbits through rest, once named
/// `attractor_change`: eight flights from rest, each relaunched at once, then
/// a ninth whose gap's minimum touches zero. The eight flights before
/// amplify a change in Γ so much that the new contact is no faster than
/// 1e-3 only within a few 1e-11 of the tangency, so the contact's speed at
/// the bisection's far end does not tell the grazing; the secant of the
/// gap's minimum does. Checked against [`grazing_from_rest`], from the
/// flights on either side, and on the grid points of the default 2000-point
/// grid (1 + 10 i/1999) that find it.
#[test]
fn grazings_after_eight_relaunches_match_the_tangency_condition() {
    let tau = 2.0 * PI;
    let h = 10.0 / 1999.0;
    let cases = [
        (
            1260,
            [
                7.3381183,
                2.175661932,
                0.903400785,
                1.943387494,
                2.136296520,
                0.994023157,
                1.037319790,
                0.840725226,
                2.114211181,
                1.164920934,
            ],
        ),
        (
            1830,
            [
                10.18457627,
                3.118747534,
                2.093246788,
                0.833743951,
                3.001829269,
                2.994732379,
                3.014757133,
                2.955557917,
                3.100105778,
                2.241177120,
            ],
        ),
    ];
    for (i0, guess) in cases {
        let x: Vec<f64> = std::iter::once(guess[0])
            .chain(guess[1..].iter().map(|p| p * tau))
            .collect();
        let (x, theta) = grazing_from_rest(x);
        let gamma_g = x[0];
        assert!(
            theta.sin() - 1.0 / gamma_g > 0.05,
            "curvature at the tangency"
        );
        let found = transitions(1.0 + i0 as f64 * h, 1.0 + (i0 + 15) as f64 * h, 16);
        let t = near(&found, gamma_g);
        assert_eq!(t.kind, "grazing", "{t:?}");
        assert!(
            (t.gamma - gamma_g).abs() < 1e-9,
            "located {} vs tangency {gamma_g}",
            t.gamma
        );
    }
}

/// Point `i` of the default 2000-point grid over 1 < Γ < 11.
fn default_grid_point(i: usize) -> f64 {
    let lo = 1.0 + 1e-6;
    lo + (11.0 - lo) * i as f64 / 1999.0
}

/// Near Γ = 10.6 the orbit through rest runs through windows of long
/// itineraries. Grid point 1920 (Γ = 10.60480244) lies in the 7.4e-8 wide
/// window of P24 rest (11 flights): nine flights relaunched at once, a
/// tenth that lands softly and relaunches, an eleventh that rests. Going
/// down, the tenth flight's contact speed vanishes as the square root of the
/// distance (its gap's minimum past the contact rises to zero): a grazing,
/// once named `attractor_change` because the orbit does not last the 1e-7
/// of the secant's second point. Checked against [`grazing_from_rest`] (the
/// nine flights, then the tangency of the next), to 1e-9; the window's upper
/// end, 7.4e-8 above, is a landing that reaches the take-off phase
/// (`rest_ends`).
#[test]
fn grazing_at_the_edge_of_a_narrow_window_matches_the_tangency_condition() {
    let tau = 2.0 * PI;
    let guess = [
        3.210936, 0.848442, 3.006714, 2.973685, 3.095445, 1.990076, 2.089677, 0.829396, 3.075759,
        2.2281,
    ];
    let x: Vec<f64> = std::iter::once(10.6048024153)
        .chain(guess.iter().map(|p| p * tau))
        .collect();
    let (x, theta) = grazing_from_rest(x);
    let gamma_g = x[0];
    assert!(
        theta.sin() - 1.0 / gamma_g > 0.05,
        "curvature at the tangency"
    );
    let found = transitions(default_grid_point(1913), default_grid_point(1922), 10);
    let t = near(&found, gamma_g);
    assert_eq!(t.kind, "grazing", "{t:?}");
    assert_eq!(t.above, "P24 rest (11 flights)");
    assert!(
        (t.gamma - gamma_g).abs() < 1e-9,
        "located {} vs tangency {gamma_g}",
        t.gamma
    );
    let upper = near(&found, gamma_g + 7.4e-8);
    assert_eq!(upper.kind, "rest_ends", "{upper:?}");
    assert!(
        found.iter().all(|t| t.kind != "attractor_change"),
        "{found:#?}"
    );
}

/// The relaunch orbit P4 (2 flights) at e = 0 is born in a saddle-node at
/// Γ = 10.6647886 and lasts until its landing reaches the take-off phase
/// (rest begins) at 10.6660712. An `attractor_change` at 10.6654577623, an
/// eighth of a grid step above grid point 1932, was a Newton failure from
/// that point mistaken for the orbit's end. Brute force on either side of
/// it: long runs from rest settle on the same two-flight orbit without rest.
#[test]
fn no_transition_inside_the_p4_relaunch_window() {
    let found = transitions(default_grid_point(1928), default_grid_point(1936), 9);
    let inside: Vec<&Transition> = found
        .iter()
        .filter(|t| t.gamma > 10.6648 && t.gamma < 10.6660)
        .collect();
    assert!(inside.is_empty(), "{inside:#?}");
    let sn = near(&found, 10.6647886);
    assert_eq!(
        (sn.kind, sn.above.as_str()),
        ("window_start", "P4 (2 flights)")
    );
    let rest = near(&found, 10.6660712);
    assert_eq!(
        (rest.kind, rest.below.as_str()),
        ("rest_begins", "P4 (2 flights)")
    );
    for g in [10.665_457_762_3 - 1e-6, 10.665_457_762_3 + 1e-6] {
        assert_eq!(period(&attractor(g)), Some((2, 4, false)), "at {g}");
    }
}

/// The first flight from rest, launched at `θa = arcsin(1/Γ)` with the
/// plate's velocity, lands at `θb = π − θa` with no relative speed where
/// `G'(τ) = 2 cos θa − τ/Γ = 0` with `τ = (2k + 1)π − 2θa`; `G(τ) =
/// τ (cos θa − τ/(2Γ))` then vanishes too. That is
/// `2 sqrt(Γ² − 1) = (2k + 1)π − 2 arcsin(1/Γ)`, for any e: solved here by
/// Newton, and in 50 digits by `docs/ball-oracles/e05-p10-landing-at-theta-b.py`.
fn first_flight_soft_landing(k: u32) -> f64 {
    let f =
        |g: f64| 2.0 * (g * g - 1.0).sqrt() - f64::from(2 * k + 1) * PI + 2.0 * (1.0 / g).asin();
    let df = |g: f64| 2.0 * g / (g * g - 1.0).sqrt() - 2.0 / (g * (g * g - 1.0).sqrt());
    let mut g = f64::from(2 * k + 1) * PI / 2.0;
    for _ in 0..50 {
        g -= f(g) / df(g);
    }
    g
}

/// At e = 0.5 the orbit through rest is one flight from rest, a chattering
/// and a rest, every two, three and four cycles above Γ = 4.5736, 7.7675 and
/// 10.9300. Below the soft landings of the first flight
/// ([`first_flight_soft_landing`]) that flight meets the plate just before
/// `θb`, bounces off slowly and lands again: its name counts one flight
/// more. Located inside the orbit's range, where the bisection of its end
/// does not look, to 1e-9 against the closed form and the oracle.
#[test]
fn soft_landings_inside_chattering_orbits_match_the_closed_form() {
    let oracle = [
        4.603_338_848_751_7,
        7.789_705_767_492_725,
        10.949_879_869_826_265,
    ];
    for (k, (lo, hi, period)) in [(4.58, 4.63, 2), (7.77, 7.81, 3), (10.935, 10.97, 4)]
        .into_iter()
        .enumerate()
    {
        let gamma_s = first_flight_soft_landing(k as u32 + 1);
        assert!(
            (gamma_s - oracle[k]).abs() < 1e-12,
            "{gamma_s} vs {}",
            oracle[k]
        );
        let found = transitions_at(lo, hi, 6, 0.5);
        let t = near(&found, gamma_s);
        assert!(
            (t.gamma - gamma_s).abs() < 1e-9,
            "located {} vs {gamma_s}",
            t.gamma
        );
        assert_eq!(
            (t.kind, t.below.as_str(), t.above.as_str()),
            (
                "soft_landing",
                format!("P{period} chatter (2 flights)").as_str(),
                format!("P{period} chatter (1 flight)").as_str()
            )
        );
    }
}

/// The e = 0.5 orbit P10 through rest lives between Γ = 3.06394 and
/// 3.06414; its name goes from 7 flights to 8 at Γ = 3.06409736208881
/// (`docs/ball-oracles/e05-p10-landing-at-theta-b.py`), where its seventh
/// landing slides across `θb` and the bounce launched there leaves the
/// count of the chattering's bounces. Nothing touches the plate there (every
/// contact is faster than 0.4): the name changes within 1e-10 of the
/// oracle, and no transition is reported inside the orbit's range.
#[test]
fn the_p10_chattering_orbit_changes_its_name_but_not_its_flights() {
    let theta_b_crossing = 3.064_097_362_088_809;
    let name = |g: f64| {
        let p = BallParams {
            gamma: g,
            restitution: 0.5,
        };
        let o = rest_orbit(p, Tolerances::default(), MAX_REST_CYCLES).unwrap();
        describe(&Attractor::Periodic(o.expect("an orbit through rest")))
    };
    assert_eq!(name(theta_b_crossing - 1e-10), "P10 chatter (7 flights)");
    assert_eq!(name(theta_b_crossing + 1e-10), "P10 chatter (8 flights)");
    // Grid points 102 to 104 of the default 500-point grid at e > 0: only
    // the middle one, 3.0641292, falls on P10.
    let found = transitions_at(bouncing_grid_point(102), bouncing_grid_point(104), 3, 0.5);
    let begins = near(&found, 3.063_937_242);
    let ends = near(&found, 3.064_139_222);
    assert_eq!(
        (begins.kind, begins.above.as_str()),
        ("chattering_begins", "P10 chatter (7 flights)")
    );
    assert_eq!(
        (ends.kind, ends.below.as_str()),
        ("chattering_ends", "P10 chatter (8 flights)")
    );
    assert!(
        found
            .iter()
            .all(|t| t.gamma <= begins.gamma || t.gamma >= ends.gamma),
        "{found:#?}"
    );
}

/// Point `i` of the default 500-point grid over 1 < Γ < 11 at e > 0.
fn bouncing_grid_point(i: usize) -> f64 {
    let lo = 1.0 + 1e-6;
    lo + (11.0 - lo) * i as f64 / 499.0
}

/// A grazing inside an orbit through rest at e = 0.5: P6, a flight from
/// rest, a bounce and a complete chattering back to rest every six cycles,
/// lives between Γ = 8.31225 and 8.32154, and only grid point 365 of the
/// default grid falls on it. Below Γ = 8.31289508096210 the second flight's
/// gap touches the plate at a minimum on a convex arc (`G'' = 0.29` there)
/// and the ball bounces off it slowly; above it flies past. Against
/// `docs/ball-oracles/e05-p6-chatter-grazing.py` (the two flights and the
/// tangency solved together in 50 digits), to 1e-9.
#[test]
fn grazing_inside_a_chattering_orbit_matches_the_oracle() {
    let gamma_g = 8.312_895_080_962_1;
    let found = transitions_at(bouncing_grid_point(364), bouncing_grid_point(366), 3, 0.5);
    let t = near(&found, gamma_g);
    assert!(
        (t.gamma - gamma_g).abs() < 1e-9,
        "located {} vs {gamma_g}",
        t.gamma
    );
    assert_eq!(
        (t.kind, t.below.as_str(), t.above.as_str()),
        (
            "grazing",
            "P6 chatter (3 flights)",
            "P6 chatter (2 flights)"
        )
    );
}

/// The cycles at which the ball from rest comes back to rest, its first
/// `n` rests, followed bounce by bounce (no chattering summed in closed form).
fn rests_bounce_by_bounce(gamma: f64, restitution: f64, n: usize) -> Vec<u64> {
    let brute = Tolerances {
        chatter_mode: ChatterMode::BounceByBounce,
        ..Tolerances::default()
    };
    let mut ball = Ball::new(BallParams { gamma, restitution }, brute).unwrap();
    let mut rests = Vec::new();
    for _ in 0..100_000 {
        if rests.len() == n {
            break;
        }
        ball.next_flight().unwrap();
        if ball.is_resting() {
            rests.push(ball.time().0);
        }
    }
    rests
}

/// At e = 0.5 the orbit through rest `P2 chatter (2 flights)` begins at
/// Γ = 4.5736335437, where the accumulation point of its chattering reaches
/// the take-off phase. Just below, the chattering is cut short there and the
/// ball goes round once more before it rests: followed bounce by bounce from
/// rest, it comes back to rest every four cycles 1e-8, 1e-6, 1e-5 and 1e-4
/// below (closer in, windows of longer returns accumulate on the threshold:
/// every six cycles 1e-7 below, every 36 at 1e-9), and the side below is
/// named that orbit. It was once named `P11 chatter (8 flights)`, an orbit
/// that ends 0.06 lower, at 4.5120574843: the three grid points in between
/// were passed over because the ball from rest comes back to rest there only
/// every 24 or 25 cycles (an exact answer, not a transient; beyond the 12
/// cycles of [`MAX_REST_CYCLES`], so `aperiodic`).
#[test]
fn the_orbit_below_the_p2_chattering_is_where_the_ball_settles() {
    let found = transitions_at(bouncing_grid_point(174), bouncing_grid_point(180), 7, 0.5);
    let begins = near(&found, 4.573_633_543_7);
    assert_eq!(
        (begins.kind, begins.above.as_str()),
        ("chattering_begins", "P2 chatter (2 flights)"),
        "{found:#?}"
    );
    for d in [1e-8, 1e-6, 1e-5, 1e-4] {
        let rests = rests_bounce_by_bounce(begins.gamma - d, 0.5, 6);
        let every: Vec<u64> = rests.windows(2).map(|w| w[1] - w[0]).collect();
        assert_eq!(every, [4; 5], "rests at {rests:?}, {d} below");
    }
    assert!(begins.below.starts_with("P4 chatter ("), "{}", begins.below);
    let ends = near(&found, 4.512_057_484_3);
    assert_eq!(
        (ends.kind, ends.below.as_str(), ends.above.as_str()),
        ("chattering_ends", "P11 chatter (7 flights)", "aperiodic")
    );
    let rests = rests_bounce_by_bounce(ends.gamma + 1e-5, 0.5, 3);
    assert!(rests[2] - rests[1] > MAX_REST_CYCLES, "rests at {rests:?}");
}

/// At e = 0 the orbit through rest `P4 rest (3 flights)` ends at Γ =
/// 7.2201029051, where a landing reaches the take-off phase: above, the
/// ball relaunches there and flies the same three flights every four
/// cycles without rest, up to a period doubling and then a new rest at
/// 7.2204394694, both inside one grid step. Long runs from rest confirm
/// both sides, which were once both named after the grid points around
/// the window (`P4 rest (3 flights)` below, `P8 rest (6 flights)` above).
#[test]
fn the_relaunch_window_after_a_rest_ends_names_both_sides() {
    let found = transitions(default_grid_point(1242), default_grid_point(1246), 5);
    let ends = near(&found, 7.220_102_905_1);
    let begins = near(&found, 7.220_439_469_4);
    assert_eq!(
        (ends.kind, ends.below.as_str(), ends.above.as_str()),
        ("rest_ends", "P4 rest (3 flights)", "P4 (3 flights)"),
        "{found:#?}"
    );
    assert_eq!(
        (begins.kind, begins.below.as_str(), begins.above.as_str()),
        ("rest_begins", "P8 (6 flights)", "P8 rest (6 flights)")
    );
    assert_eq!(period(&attractor(ends.gamma + 1e-5)), Some((3, 4, false)));
    assert_eq!(period(&attractor(begins.gamma - 1e-5)), Some((6, 8, false)));
}
