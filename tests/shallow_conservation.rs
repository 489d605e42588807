//! Mass to round-off, h ≥ 0 with dry spots, and a flat layer staying flat.
use shaken::shallow::{Cycle, Numerics, ShallowParams, scheme, scheme::Field, sim};

/// A strongly driven layer (three times the default kick) whose troughs run dry.
fn strong() -> ShallowParams {
    ShallowParams {
        lateral: 3.0,
        ..ShallowParams::default()
    }
}

#[test]
fn mass_is_conserved_and_depth_stays_non_negative_through_saturation() {
    // Noise grows fast at these parameters, so within 20 cycles the 2D layer
    // saturates into a pattern with dry troughs.
    let cycle = Cycle::new(&strong()).unwrap();
    let mut f = Field::flat(32, 32, 20.0, 20.0);
    sim::add_noise(&mut f, 0.05, 7);
    let m0 = f.mass();
    let mut layer = sim::Layer::new(cycle.clone(), f, Numerics::default());
    let mut worst = 0.0f64;
    for _ in 0..20 {
        layer.advance_period();
        worst = worst.max(((layer.field.mass() - m0) / m0).abs());
    }
    println!(
        "largest relative mass error {worst:.3e}, smallest depth seen {:.3e}",
        layer.min_h_seen
    );
    assert!(worst < 1e-13, "mass drift {worst}");
    assert!(layer.min_h_seen >= 0.0);
    // The test is only meaningful if the troughs really went (nearly) dry.
    assert!(
        layer.min_h_seen < 1e-3,
        "troughs never dried: {}",
        layer.min_h_seen
    );
}

#[test]
fn flow_onto_a_dry_bed_keeps_mass_and_positivity() {
    let n = 200;
    let mut f = Field::flat(n, 1, 10.0, 1.0);
    for i in 0..n {
        if i >= n / 2 {
            f.h[i] = 0.0;
        } else {
            f.mx[i] = 1.0 - 2.0 * (i as f64 / n as f64);
        }
    }
    let m0 = f.mass();
    let mut ws = scheme::Workspace::default();
    let mut t = 0.0;
    while t < 4.0 {
        let dt = f.cfl_dt(0.5, 0.0).min(4.0 - t);
        scheme::transport_step(&mut f, dt, 0.0, &mut ws);
        t += dt;
        assert!(f.min_h() >= 0.0, "negative depth {} at t = {t}", f.min_h());
    }
    assert!(((f.mass() - m0) / m0).abs() < 1e-14);
}

#[test]
fn flat_layer_stays_exactly_flat_without_noise() {
    let cycle = Cycle::new(&strong()).unwrap();
    for &(nx, ny) in &[(64, 1), (16, 16)] {
        let f = Field::flat(nx, ny, 12.0, 12.0);
        let mut layer = sim::Layer::new(cycle.clone(), f, Numerics::default());
        for _ in 0..10 {
            layer.advance_period();
        }
        assert!(layer.field.h.iter().all(|&h| h == 1.0));
        assert!(
            layer
                .field
                .mx
                .iter()
                .chain(&layer.field.my)
                .all(|&m| m == 0.0)
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
    /// Any non-negative field with any velocities: transport at the CFL bound
    /// keeps h ≥ 0 and the mass to round-off, and produces no NaN.
    #[test]
    fn transport_keeps_positivity_and_mass(
        hs in proptest::collection::vec(0.0f64..3.0, 48),
        us in proptest::collection::vec(-2.0f64..2.0, 48),
        dry in proptest::collection::vec(proptest::bool::ANY, 48),
        c2 in 0.0f64..0.2,
    ) {
        let mut f = Field::flat(48, 1, 12.0, 1.0);
        for i in 0..48 {
            f.h[i] = if dry[i] { 0.0 } else { hs[i] };
            f.mx[i] = f.h[i] * us[i];
        }
        let m0 = f.mass();
        let mut ws = scheme::Workspace::default();
        for _ in 0..40 {
            let dt = f.cfl_dt(0.5, c2).min(0.1);
            scheme::transport_step(&mut f, dt, c2, &mut ws);
            proptest::prop_assert!(f.min_h() >= 0.0);
            proptest::prop_assert!(f.h.iter().chain(&f.mx).all(|x| x.is_finite()));
        }
        proptest::prop_assert!((f.mass() - m0).abs() <= 1e-13 * m0.max(1.0));
    }
}
