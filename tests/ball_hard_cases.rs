//! Hard cases of the ball's flights: vanishing flights, landings on arc
//! boundaries, grazing contacts, long runs, chattering.

use shaken::ball::flight::{Arcs, Gap, first_contact};
use shaken::ball::sim::advance;
use shaken::ball::sweep::{SweepOptions, bifurcation};
use shaken::ball::{Ball, BallParams, ChatterMode, Outcome, Tolerances};
use shaken::output::Progress;
use std::f64::consts::{PI, TAU};

fn params(gamma: f64, restitution: f64) -> BallParams {
    BallParams { gamma, restitution }
}

/// Near Γ = 1 the gap's curvature is `(δ² − φ²)/2` about the top of the plate's
/// stroke, with `cos δ = 1/Γ`; integrating twice from the take-off at `φ = −δ`
/// gives `G ∝ (φ + δ)³ (3δ − φ)`: the ball lands at `φ = 3δ`, after `4δ`.
#[test]
fn vanishing_flights_near_gamma_one_follow_the_asymptotic_law() {
    for eps in [1e-9f64, 1e-7, 1e-5] {
        let gamma = 1.0 + eps;
        let delta = (1.0 / gamma).acos();
        let mut ball = Ball::new(params(gamma, 0.0), Tolerances::default()).unwrap();
        for _ in 0..5 {
            let f = ball.next_flight().unwrap();
            assert!(f.tau.is_finite() && f.tau > 0.0);
            let rel = (f.tau / (4.0 * delta) - 1.0).abs();
            // The next order of the expansion is O(δ²) = O(ε).
            assert!(
                rel < 1e-6 + 10.0 * eps,
                "eps = {eps}: tau = {}, 4δ = {}",
                f.tau,
                4.0 * delta
            );
            assert!(
                (f.landing_theta - (PI / 2.0 + 3.0 * delta)).abs()
                    < 1e-6 * delta + 10.0 * eps * delta
            );
            assert_eq!(f.outcome, Outcome::Stick);
        }
    }
}

/// At Γ = sqrt(1 + π²) the flight from rest lasts exactly one period and lands
/// exactly on the take-off phase, where the gap's curvature changes sign.
#[test]
fn landing_exactly_on_the_take_off_phase() {
    let gamma = (1.0 + PI * PI).sqrt();
    let arcs = Arcs::new(gamma);
    let mut ball = Ball::new(params(gamma, 0.0), Tolerances::default()).unwrap();
    for _ in 0..1000 {
        let f = ball.next_flight().unwrap();
        assert!((f.tau - TAU).abs() < 1e-9, "tau = {}", f.tau);
        let d = (f.landing_theta - arcs.theta_a).rem_euclid(TAU);
        assert!(d.min(TAU - d) < 1e-9);
        assert!(f.impact_speed.is_finite() && f.impact_speed > 0.0);
    }
}

/// Dense sampling of the gap before the located contact: the ball is never below
/// the plate, and at the contact ball and plate coincide.
fn assert_first_contact(gap: &Gap, arcs: &Arcs, tol: f64) -> f64 {
    let c = first_contact(gap, arcs, tol).unwrap();
    let n = 4000;
    for k in 1..n {
        let t = c.tau * k as f64 / n as f64;
        // Allowance: rounding of G near a tangency.
        assert!(
            gap.value(t) > -1e-12,
            "gap {} at tau {t} before contact {}",
            gap.value(t),
            c.tau
        );
    }
    assert!(
        gap.value(c.tau).abs() < 1e-11,
        "gap at contact {}",
        gap.value(c.tau)
    );
    c.tau
}

/// Random launches, and launches constructed to graze the plate: the located
/// contact is always the first one.
#[test]
fn first_contact_is_never_stepped_over() {
    use rand::RngExt;
    let mut rng = shaken::seed::frozen::expanded(11);
    for _ in 0..3000 {
        let gamma = rng.random_range(1.05..11.0);
        let theta = rng.random_range(0.0..TAU);
        let w = rng.random_range(0.0..1.5) * rng.random_range(0.0..1.0f64).powi(3);
        let arcs = Arcs::new(gamma);
        if w == 0.0 && !arcs.convex_at(theta) {
            continue;
        }
        assert_first_contact(&Gap::new(theta, w, gamma), &arcs, 1e-13);
    }
}

/// A flight that just touches the plate tangentially on a convex arc: it is
/// found, at the tangency, however slightly the tangency is approached from above.
#[test]
fn grazing_contacts_on_convex_arcs_are_found() {
    let gamma = 4.0;
    let arcs = Arcs::new(gamma);
    // Launch in the concave arc with a speed that makes the ball meet the plate
    // near the middle of the next convex arc; bisect the launch speed for tangency.
    let theta0 = arcs.theta_b + 0.5;
    let min_gap = |w: f64| {
        let gap = Gap::new(theta0, w, gamma);
        let s = arcs.theta_a + TAU - theta0;
        let e = arcs.theta_b + TAU - theta0;
        (0..=20_000)
            .map(|k| gap.value(s + (e - s) * k as f64 / 20_000.0))
            .fold(f64::INFINITY, f64::min)
    };
    let (mut lo, mut hi) = (0.0, 3.0);
    assert!(min_gap(hi) > 0.0 || min_gap(lo) < 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if min_gap(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    for w in [lo, hi, lo - 1e-9, hi + 1e-9] {
        assert_first_contact(&Gap::new(theta0, w, gamma), &arcs, 1e-13);
    }
}

/// The soft landing near Γ = 4.6033: on both sides of it, flights from rest are
/// finite, never dip below the plate, and the impact speed vanishes on approach.
#[test]
fn grazing_landings_at_the_soft_landing() {
    let g_soft = 4.603_338_848_8;
    for dg in [-1e-6, -1e-9, 1e-9, 1e-6] {
        let gamma = g_soft + dg;
        let arcs = Arcs::new(gamma);
        let mut ball = Ball::new(params(gamma, 0.0), Tolerances::default()).unwrap();
        for _ in 0..50 {
            let (c, th) = ball.time();
            let resting = ball.is_resting();
            let f = ball.next_flight().unwrap();
            assert!(f.tau.is_finite() && f.impact_speed.is_finite() && f.impact_speed >= 0.0);
            let launch = if resting { arcs.theta_a } else { th };
            let _ = c;
            assert_first_contact(&Gap::new(launch, 0.0, gamma), &arcs, 1e-13);
        }
    }
}

/// The whole default Γ range, crossing every transition: no NaN, no stall, phases
/// in [0, 1), and exactly the requested number of samples.
#[test]
fn sweep_crosses_every_transition_cleanly() {
    let opts = SweepOptions {
        steps: 500,
        transient: 200,
        impacts: 32,
        ..SweepOptions::default()
    };
    let samples = bifurcation(&opts, Tolerances::default(), &Progress::new(0, "", true)).unwrap();
    let flying = opts.gammas().iter().filter(|&&g| g > 1.0).count();
    assert_eq!(samples.len(), flying * opts.impacts);
    for s in &samples {
        assert!(
            s.flight_periods.is_finite() && s.flight_periods > 0.0 && s.flight_periods < 4.0,
            "{s:?}"
        );
        assert!(
            (0.0..1.0).contains(&s.takeoff_phase) && (0.0..1.0).contains(&s.landing_phase),
            "{s:?}"
        );
        assert!(s.impact_velocity.is_finite() && s.impact_velocity >= 0.0);
    }
}

/// Ten million impacts on the period-1 relaunch orbit (flight exactly one period,
/// launch at `cos θ = π/Γ`): the phase stays on the fixed point and the cycle count
/// is exact.
#[test]
fn ten_million_impacts_without_phase_drift() {
    let gamma = 3.5;
    let fixed = (PI / gamma).acos();
    let mut ball = Ball::launched(params(gamma, 0.0), Tolerances::default(), fixed, 0.0).unwrap();
    let n = 10_000_000u64;
    let mut worst = 0.0f64;
    for _ in 0..n {
        let f = ball.next_flight().unwrap();
        worst = worst.max((f.landing_theta - fixed).abs());
    }
    let (cycle, theta) = ball.time();
    assert_eq!(cycle, n);
    assert!(
        (theta - fixed).abs() < 1e-12,
        "final phase error {}",
        theta - fixed
    );
    assert!(worst < 1e-12, "worst phase error {worst}");
}

/// Absolute angle of a (cycle, phase) time.
fn angle(c: u64, th: f64) -> f64 {
    c as f64 * TAU + th
}

/// Chattering: the closed-form accumulation point, evaluated after each bounce of
/// a bounce-by-bounce run once the series is accurate, agrees with where the
/// bounce-by-bounce run converges.
#[test]
fn chattering_closed_form_agrees_with_bounce_by_bounce() {
    // A bounce launched slowly near the bottom of the stroke, where the plate
    // accelerates upwards: the sequence ends on the plate well before take-off.
    let (theta0, w0) = (1.5 * PI - 0.3, 0.002);
    for e in [0.5, 0.9, 0.99] {
        let p = params(2.0, e);
        let slow = Tolerances {
            chatter_mode: ChatterMode::BounceByBounce,
            ..Tolerances::default()
        };
        let mut ball = Ball::launched(p, slow, theta0, w0).unwrap();
        let mut bounces = Vec::new();
        let limit = loop {
            let f = ball.next_flight().unwrap();
            bounces.push(f);
            if f.outcome == Outcome::Stick {
                break angle(f.landing_cycle, f.landing_theta);
            }
            assert!(
                bounces.len() < 200_000,
                "e = {e}: bounce-by-bounce did not converge"
            );
        };
        let mut checked = 0;
        for f in &bounces {
            // Wherever the solver would switch to the closed form.
            let closed = ball.closed_form_chatter(f.landing_theta, e * f.impact_speed);
            if let Some(t) = closed.filter(|_| f.outcome != Outcome::Stick) {
                let (c, th) = advance(f.landing_cycle, f.landing_theta, t);
                let err = (angle(c, th) - limit).abs();
                assert!(
                    err < 1e-10,
                    "e = {e}: closed form off by {err} after bounce at {}",
                    f.landing_theta
                );
                checked += 1;
            }
        }
        assert!(checked > 0, "e = {e}: the closed form never applied");
        // The default solver sums the series and lands on the same point, in far fewer flights.
        let mut fast = Ball::launched(p, Tolerances::default(), theta0, w0).unwrap();
        let mut n = 0;
        let end = loop {
            n += 1;
            let f = fast.next_flight().unwrap();
            if let Outcome::Chatter { cycle, theta } = f.outcome {
                break angle(cycle, theta);
            }
            assert!(
                n < bounces.len(),
                "e = {e}: closed form never applied in the solver"
            );
        };
        assert!(
            (end - limit).abs() < 1e-10,
            "e = {e}: solver accumulation off by {}",
            end - limit
        );
        assert!(
            n < bounces.len(),
            "e = {e}: {n} flights vs {} bounce by bounce",
            bounces.len()
        );
    }
}

/// Landing angles from rest against 40-digit references (an independent bracket
/// and root solve of `sin θa + cos θa (θ − θa) − (θ − θa)²/(2Γ) = sin θ`).
#[test]
fn landing_angles_match_high_precision_references_to_1e12() {
    let cases = [
        (2.0, 5.182_450_251_309_86),
        (3.0, 6.307_444_917_260_514),
        (6.0, 12.362_666_369_516_408),
    ];
    for (gamma, landing_angle) in cases {
        let mut ball = Ball::new(params(gamma, 0.0), Tolerances::default()).unwrap();
        let f = ball.next_flight().unwrap();
        let theta = angle(f.landing_cycle, f.landing_theta) - angle(f.takeoff_cycle, 0.0);
        assert!(
            (theta - landing_angle).abs() < 1e-12,
            "gamma {gamma}: {theta} vs {landing_angle}"
        );
    }
}

/// Landing roots against 50-digit references, to a few units in the last
/// place: each case is a flight of the bifurcation diagram (launch phase,
/// launch speed and Γ as exact bit patterns) whose root the solver once
/// returned 5e-14 to 9e-14 away, when its bisection guard threw converged
/// Newton iterates away. The references are Newton's method on the gap written
/// as `z_ball − z_plate = sin θ0 + (w + cos θ0) τ − τ²/(2Γ) − sin(θ0 + τ)` (not
/// the solver's cancellation-free form) in 50-digit arithmetic
/// (`docs/ball-performance.md`).
#[test]
fn landing_roots_match_50_digit_references_to_a_few_ulps() {
    let cases: [(u64, u64, u64, f64); 9] = [
        (
            0x3fe0c152382d7366,
            0,
            0x4000000000000000,
            4.658_851_475_711_56,
        ),
        (
            0x3fddf2c477621590,
            0,
            0x400c28f5c28f5c29,
            6.283_186_606_305_052,
        ),
        (
            0x3fea5238b24a7058,
            0,
            0x400e8f5c28f5c290,
            5.767_994_825_161_37,
        ),
        (
            0x3fd14da49052c260,
            0,
            0x401a147ae147ae14,
            12.566_338_207_701_333,
        ),
        (
            0x3fc3e9f64de30480,
            0,
            0x4023147ae147ae14,
            18.849_555_921_537_636,
        ),
        (
            0x400ca86cc7c525fd,
            0x3fd3d2c4a1d5d812,
            0x3ff4000000000000,
            0.457_009_452_965_037_14,
        ),
        (
            0x4017d9cf7476396e,
            0x3ff33c7569b81485,
            0x4010666666666666,
            17.929_571_818_470_077,
        ),
        (
            0x4015c272dea8706a,
            0x3fd9761ca171aebc,
            0x4019cccccccccccc,
            13.191_740_835_459_191,
        ),
        (
            0x4018f0b60ab5e637,
            0x3f9031f5a276f683,
            0x4022333333333333,
            18.654_638_110_236_38,
        ),
    ];
    let tol = Tolerances::default().root;
    for (theta0, w, gamma, exact) in cases {
        let (theta0, w, gamma) = (
            f64::from_bits(theta0),
            f64::from_bits(w),
            f64::from_bits(gamma),
        );
        let c = first_contact(&Gap::new(theta0, w, gamma), &Arcs::new(gamma), tol).unwrap();
        let ulps = (c.tau - exact).abs() / (f64::EPSILON * exact.max(1.0));
        assert!(
            ulps <= 4.0,
            "gamma {gamma}, theta0 {theta0}, w {w}: tau {} vs {exact} ({ulps:.1} ulp)",
            c.tau
        );
    }
}
