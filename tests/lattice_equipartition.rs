//! Harmonic lattice in a Langevin bath: equipartition in every normal mode, the
//! Lindemann ratio against the exact mode sum, and the temperature over a long run.

use shaken::lattice::dispersion::{ModeProjector, lindemann_analytic};
use shaken::lattice::{Langevin, Lattice, LatticeParams};
use shaken::seed::rng;

fn params(n: usize) -> LatticeParams {
    LatticeParams {
        n,
        a: 1.0,
        m: 1.3,
        k1: 1.0,
        k2: 0.5,
        beta: None,
        modulation: None,
    }
}

/// Every mode holds T in potential and in kinetic energy within 2%, and the Lindemann
/// ratio matches the mode sum within 3%.
#[test]
fn equipartition_per_mode_and_lindemann() {
    let p = params(6);
    let bath = Langevin {
        gamma: 1.0,
        temperature: 0.02,
    };
    let dt = 0.05;
    let mut lattice = Lattice::new(p);
    let mut rng = rng(5, 0);
    lattice.randomize_velocities(bath.temperature, &mut rng);
    for _ in 0..2000 {
        lattice.baoab_step(dt, &bath, &mut rng);
    }
    let mut projector = ModeProjector::new(&p);
    let samples = 160_000;
    let mut pot = vec![0.0; 2 * 36 - 2];
    let mut kin = vec![0.0; 2 * 36 - 2];
    let mut lind = 0.0;
    for _ in 0..samples {
        for _ in 0..20 {
            lattice.baoab_step(dt, &bath, &mut rng);
        }
        for (i, e) in projector.energies(&lattice).iter().enumerate() {
            pot[i] += e.potential;
            kin[i] += e.kinetic;
        }
        lind += lattice.lindemann();
    }
    let t = bath.temperature;
    let (mut worst_p, mut worst_k): (f64, f64) = (0.0, 0.0);
    for (i, (u, k)) in pot.iter().zip(&kin).enumerate() {
        let (u, k) = (u / samples as f64 / t, k / samples as f64 / t);
        worst_p = worst_p.max((u - 1.0).abs());
        worst_k = worst_k.max((k - 1.0).abs());
        assert!((u - 1.0).abs() < 0.02, "mode {i}: potential {u} T");
        assert!((k - 1.0).abs() < 0.02, "mode {i}: kinetic {k} T");
    }
    let lind = lind / samples as f64;
    let exact = lindemann_analytic(&p, t).expect("K2 > 0");
    println!(
        "worst potential {worst_p:.4}, kinetic {worst_k:.4}; Lindemann {lind:.5} vs {exact:.5}"
    );
    assert!(
        (lind / exact - 1.0).abs() < 0.03,
        "Lindemann {lind} vs mode sum {exact}"
    );
}

/// A long run on a 32 × 32 lattice keeps the temperature: in each of ten blocks the
/// kinetic temperature is within 1% of the BAOAB value `T (1 − ω² dt²/4)` averaged
/// over modes, and the spring energy within 1% of `(2n² − 2) T/2`.
#[test]
fn long_langevin_run_keeps_temperature() {
    let p = params(32);
    let bath = Langevin {
        gamma: 0.2,
        temperature: 0.05,
    };
    let dt = 0.05;
    let dofs = 2.0 * (32 * 32) as f64;
    // BAOAB kinetic bias: modes at k = 0 are free (no bias).
    let mut bias_sum = 2.0;
    for jy in 0..32 {
        for jx in 0..32 {
            if jx + jy == 0 {
                continue;
            }
            let k = [
                2.0 * std::f64::consts::PI * jx as f64 / 32.0,
                2.0 * std::f64::consts::PI * jy as f64 / 32.0,
            ];
            for (w2, _) in shaken::lattice::dispersion::modes(&p, k) {
                bias_sum += 1.0 - w2 * dt * dt / 4.0;
            }
        }
    }
    let t_kin = bath.temperature * bias_sum / dofs;
    let mut lattice = Lattice::new(p);
    let mut rng = rng(9, 3);
    lattice.randomize_velocities(bath.temperature, &mut rng);
    for _ in 0..2000 {
        lattice.baoab_step(dt, &bath, &mut rng);
    }
    for block in 0..10 {
        let (mut k, mut u, mut count) = (0.0, 0.0, 0.0);
        for _ in 0..400 {
            for _ in 0..50 {
                lattice.baoab_step(dt, &bath, &mut rng);
            }
            k += lattice.kinetic_temperature();
            u += lattice.potential_energy();
            count += 1.0;
        }
        let (k, u) = (
            k / count,
            u / count / ((dofs - 2.0) * bath.temperature / 2.0),
        );
        assert!(
            (k / t_kin - 1.0).abs() < 0.01,
            "block {block}: kinetic T {k} vs {t_kin}"
        );
        assert!(
            (u - 1.0).abs() < 0.01,
            "block {block}: spring energy {u} of equipartition"
        );
    }
}
