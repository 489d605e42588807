//! Melting of the oscillon lattice: lower friction means less damping at fixed noise,
//! a higher Lindemann ratio, more defects, and Bragg peaks that fade into a ring; the
//! sweep locates μ where the ratio crosses 0.1.

use shaken::lattice::melt::{LINDEMANN_MELT, MeltSweep, crossing};
use shaken::lattice::run::RunSpec;
use shaken::lattice::structure::{bragg_and_ring, defect_count};
use shaken::lattice::{Lattice, LatticeParams};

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
    let mut sweep = MeltSweep::seed_defaults();
    sweep.lattice.n = 12;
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
