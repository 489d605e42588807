//! Above onset the nonlinearity picks the pattern: the quadratic term gives
//! hexagons, the cubic-only form stripes, the gradient (square) variant squares.
//! The oracle is the orientational order `q2, q4, q6` of the dominant spectral
//! shell, computed from the final state of a run started from random noise.

use std::f64::consts::PI;

use shaken::analysis::order::{Orientation, Symmetry};
use shaken::swift_hohenberg::observe::pattern_summary;
use shaken::swift_hohenberg::{Grid, Numerics, Scheme, ShParams, Solver};

/// Runs on a 64² grid of `wx × wy` wavelengths from a small random field and
/// returns the class of the final pattern and a description for messages.
fn grow(params: ShParams, wx: f64, wy: f64, dt: f64, time: f64, seed: u64) -> (Symmetry, String) {
    let lambda = 2.0 * PI / params.k0;
    let grid = Grid::new(64, 64, wx * lambda, wy * lambda).unwrap();
    let num = Numerics {
        dt,
        scheme: Scheme::Etdrk2,
        dealias: true,
    };
    let mut s = Solver::new(grid, &params, num, seed).unwrap();
    s.set_random_field(0.05, seed);
    s.run((time / dt).round() as u64);
    assert!(s.field().iter().all(|v| v.is_finite()));
    let p = pattern_summary(&s).expect("a pattern has grown");
    assert!(p.rms > 0.1, "{p:?}");
    let o = Orientation {
        q2: p.q2,
        q4: p.q4,
        q6: p.q6,
    };
    (o.classify(0.9), format!("{p:?}"))
}

#[test]
fn quadratic_term_gives_hexagons() {
    let mut p = ShParams::standard(0.05);
    p.g2 = 0.5;
    // 8 × 14/√3 wavelengths: a box that holds an undistorted hexagonal lattice.
    // Not every random start anneals to one domain: some (seed 11 here) freeze
    // with a grain boundary between two orientations (q6 ≈ 0.5). Seeds 1 to 6
    // all reach a single hexagonal domain by t = 1500.
    let (sym, info) = grow(p, 8.0, 14.0 / 3f64.sqrt(), 0.5, 1500.0, 2);
    assert_eq!(sym, Symmetry::Hexagons, "{info}");
}

#[test]
fn cubic_only_gives_stripes() {
    let p = ShParams::standard(0.3);
    let (sym, info) = grow(p, 8.0, 8.0, 0.5, 1000.0, 1);
    assert_eq!(sym, Symmetry::Stripes, "{info}");
}

#[test]
fn gradient_term_gives_squares() {
    let mut p = ShParams::standard(0.3);
    p.g3 = 0.0;
    p.gs = 1.0;
    let (sym, info) = grow(p, 8.0, 8.0, 0.2, 800.0, 1);
    assert_eq!(sym, Symmetry::Squares, "{info}");
}
