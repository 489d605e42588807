//! Continuation in the restitution at fixed Γ: the period-1 bouncing orbit
//! (one impact per cycle) ends at its period doubling as e rises and at its
//! birth as e falls, both known in closed form:
//! `Γpd(e)² = (π(1 − e)/(1 + e))² + 4(1 + e²)²/(1 + e)⁴` and
//! `e_birth = (π − Γ)/(π + Γ)`.

mod common;

use shaken::ball::Tolerances;
use shaken::ball::continuation::{ContinuationOptions, continue_in_restitution};
use std::f64::consts::PI;

/// The e where the period-1 orbit doubles at `gamma`, by bisection of the
/// closed form (Γpd falls with e, from sqrt(4 + π²) to 1).
fn e_doubling(gamma: f64) -> f64 {
    let gpd = |e: f64| {
        ((PI * (1.0 - e) / (1.0 + e)).powi(2) + 4.0 * (1.0 + e * e).powi(2) / (1.0 + e).powi(4))
            .sqrt()
    };
    let (mut lo, mut hi) = (1e-9, 1.0 - 1e-9);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if gpd(mid) > gamma { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

fn period_one_end(gamma: f64, e_from: f64, e_to: f64) -> (&'static str, f64) {
    let opts = ContinuationOptions {
        gamma,
        e_from,
        e_to,
        steps: 100,
        ..ContinuationOptions::default()
    };
    let branches = continue_in_restitution(&opts, Tolerances::default()).expect("continuation");
    let b = branches
        .iter()
        .find(|b| b.orbit == "P1 (1 flight)")
        .unwrap_or_else(|| panic!("no period-1 bouncing orbit at gamma {gamma}, e {e_from}"));
    let end = b.end.as_ref().expect("the orbit ends inside the range");
    (end.kind, end.restitution)
}

#[test]
fn the_period_one_orbit_ends_at_its_closed_form_doubling_and_birth() {
    for (gamma, e_start) in [(1.4, 0.5), (2.0, 0.3)] {
        let (kind, e) = period_one_end(gamma, e_start, 0.95);
        let exact = e_doubling(gamma);
        assert_eq!(kind, "period_doubling", "gamma {gamma}");
        assert!((e - exact).abs() < 1e-9, "gamma {gamma}: {e} vs {exact}");

        let (kind, e) = period_one_end(gamma, e_start, 0.05);
        let exact = (PI - gamma) / (PI + gamma);
        assert_eq!(kind, "window_start", "gamma {gamma}");
        assert!((e - exact).abs() < 1e-9, "gamma {gamma}: {e} vs {exact}");
    }
}

#[test]
fn ball_continue_reports_each_branch_and_writes_its_table() {
    let d = common::scratch("ball-continue");
    let o = common::shaken(
        &[
            "ball", "continue", "--gamma", "1.4", "--e-from", "0.5", "--e-to", "0.9", "--csv",
            "c.csv",
        ],
        &d,
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("P1 (1 flight) (basin 0.31): period_doubling at e = 0.558318674"),
        "{out}"
    );
    let table = std::fs::read_to_string(d.join("c.csv")).expect("csv");
    let rows = table
        .lines()
        .filter(|l| l.starts_with("\"P1 (1 flight)\"") || l.starts_with("P1 (1 flight)"))
        .count();
    assert!(rows > 10, "{table}");

    for (args, needle) in [
        (["--e-from", "0.5", "--e-to", "0.5"], "give two different"),
        (["--e-from", "0.5", "--e-to", "1.0"], "0 < e < 1"),
    ] {
        let mut all = vec!["ball", "continue", "--gamma", "1.4"];
        all.extend(args);
        let o = common::shaken(&all, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(needle), "{err}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
