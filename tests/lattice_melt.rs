//! Melting of the oscillon lattice. With the linear friction map (less damping at
//! fixed noise as friction falls) a hot enough bath melts it: a higher Lindemann
//! ratio, more defects, and Bragg peaks that fade into a ring, and the sweep locates
//! μ where the ratio crosses 0.1. The shipped sweep's map, measured on the EDMD
//! crystals, stays far below it at every μ.

use shaken::lattice::dispersion::lindemann_analytic;
use shaken::lattice::melt::{LINDEMANN_MELT, MeltSweep, crossing};
use shaken::lattice::run::RunSpec;
use shaken::lattice::structure::{bragg_and_ring, defect_count};
use shaken::lattice::{FrictionMap, Lattice, LatticeParams};

#[test]
fn perfect_crystal_has_sharp_peaks_and_no_defects() {
    let p = LatticeParams {
        n: 12,
        a: 1.5,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta: None,
        modulation: None,
    };
    let l = Lattice::new(p);
    assert_eq!(defect_count(&l), 0);
    let (bragg, ring) = bragg_and_ring(&l.positions(), p.a);
    assert!((bragg - 144.0).abs() < 1e-9, "bragg {bragg}");
    assert!(ring < 0.5, "ring {ring}");
}

#[test]
fn friction_sweep_melts_the_lattice() {
    let harmonic = LatticeParams {
        n: 12,
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta: None,
        modulation: None,
    };
    // γ(μ) = 0.05 + μ, the noise that brings the harmonic lattice to 0.1 at μ = 0.1.
    let per_t = lindemann_analytic(&harmonic, 1.0).expect("K2 > 0");
    let mut sweep = MeltSweep {
        lattice: LatticeParams {
            beta: Some(1.0),
            ..harmonic
        },
        friction: FrictionMap::Linear {
            gamma_floor: 0.05,
            gamma_per_mu: 1.0,
            noise: 2.0 * 0.15 * LINDEMANN_MELT / per_t,
        },
        ..MeltSweep::seed_defaults()
    };
    sweep.mu = vec![0.0, 0.05, 0.1, 0.2, 0.5];
    sweep.run = RunSpec {
        dt: 0.1,
        equilibrate: 100.0,
        duration: 1500.0,
        sample_every: 20,
        seed: 4,
    };
    let r = sweep.run().expect("sweep");
    for p in &r.points {
        println!("{p:?}");
    }
    // Monotone in μ: Lindemann and defects fall, Bragg intensity rises.
    for w in r.points.windows(2) {
        assert!(w[1].lindemann < w[0].lindemann, "{w:?}");
        assert!(w[1].bragg > w[0].bragg, "{w:?}");
        assert!(w[1].defect_fraction <= w[0].defect_fraction, "{w:?}");
    }
    // The quartic term stiffens the bonds: below the harmonic value, close to it when cold.
    let cold = r.points.last().expect("points");
    let harmonic = cold.lindemann_harmonic.expect("K2 > 0");
    assert!(
        cold.lindemann < harmonic && cold.lindemann > 0.9 * harmonic,
        "{cold:?}"
    );
    // Melted end: defects everywhere, peaks down to the ring; crystal end: none.
    let hot = r.points[0];
    assert!(hot.lindemann > LINDEMANN_MELT && cold.lindemann < LINDEMANN_MELT);
    assert!(
        hot.defect_fraction > 0.5 && cold.defect_fraction < 0.5 * hot.defect_fraction,
        "{hot:?} {cold:?}"
    );
    let (hot_c, cold_c) = (hot.bragg / hot.ring, cold.bragg / cold.ring);
    assert!(
        hot_c < 10.0 && cold_c > 10.0 * hot_c,
        "contrast hot {hot_c}, cold {cold_c}"
    );
    let mu = r.mu_melt.expect("crossing");
    assert!((0.03..0.2).contains(&mu), "melting at mu = {mu}");
    assert_eq!(crossing(&r.points), Some(mu));
}

/// The measured map gives each bundled crystal's bath at its friction and
/// continues `ln γ`, `ln T` linearly beyond; on the springs of the μ = 0.5
/// crystal the harmonic lattice's Lindemann ratio, measured by the sweep, is
/// the closed form's and stays below a fifth of the melting value at every μ
/// down to 0: a lattice of fixed bonds in the measured bath does not melt.
#[test]
fn the_measured_bath_leaves_the_lattice_solid_at_every_friction() {
    let mut sweep = MeltSweep::seed_defaults();
    let map = sweep.friction.clone();
    let at = |mu: f64| map.bath(mu, 1.0);
    assert!((at(0.5).gamma / 2.3073 - 1.0).abs() < 1e-12);
    assert!((at(0.35).temperature / 1.6353e-3 - 1.0).abs() < 1e-12);
    // Geometric means halfway; the line continued below 0.35.
    assert!((at(0.425).gamma / (6.2901f64 * 2.3073).sqrt() - 1.0).abs() < 1e-12);
    let slope = (6.2901f64 / 2.3073).ln() / 0.15;
    assert!((at(0.0).gamma.ln() - (6.2901f64.ln() + 0.35 * slope)).abs() < 1e-12);
    assert!(at(0.0).gamma > 40.0 && at(0.0).temperature < 5e-3);

    sweep.lattice.n = 12;
    sweep.mu = vec![0.0, 0.2, 0.35, 0.5];
    sweep.run.duration = 1000.0;
    let r = sweep.run().expect("sweep");
    for p in &r.points {
        println!("{p:?}");
        let exact = p.lindemann_harmonic.expect("harmonic");
        assert!((p.lindemann / exact - 1.0).abs() < 0.05, "{p:?}");
        assert!(p.lindemann < 0.2 * LINDEMANN_MELT, "{p:?}");
    }
    assert_eq!(r.mu_melt, None);
}

/// A measured map needs one bath per friction value, increasing friction and
/// positive baths; the error says which.
#[test]
fn a_measured_map_refuses_what_it_cannot_interpolate() {
    let map = |mu: Vec<f64>, gamma: Vec<f64>, temperature: Vec<f64>| {
        FrictionMap::Measured {
            mu,
            gamma,
            temperature,
        }
        .validate()
        .map_err(|e| e.to_string())
    };
    let lengths = map(vec![0.35, 0.5], vec![6.3], vec![1e-3, 1e-3]).unwrap_err();
    assert!(
        lengths.contains("one `gamma` and one `temperature`"),
        "{lengths}"
    );
    let order = map(vec![0.5, 0.35], vec![1.0, 2.0], vec![1e-3, 1e-3]).unwrap_err();
    assert!(order.contains("increase strictly"), "{order}");
    let negative = map(vec![0.35, 0.5], vec![1.0, -2.0], vec![1e-3, 1e-3]).unwrap_err();
    assert!(negative.contains("friction.gamma"), "{negative}");
    assert!(map(vec![], vec![], vec![]).is_err());
    // One value: a bath that does not depend on μ.
    let one = FrictionMap::Measured {
        mu: vec![0.3],
        gamma: vec![2.0],
        temperature: vec![1e-3],
    };
    assert!(one.validate().is_ok());
    assert_eq!(one.bath(0.0, 1.0), one.bath(0.5, 1.0));
}
