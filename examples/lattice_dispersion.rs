//! The oscillon lattice as a crystal: its phonons and its thermal wandering.
//!
//! The peaks of a square pattern sit on a square lattice of constant `a` and
//! are held in place by their neighbours like masses `m` on springs (`K1` to
//! the four nearest, `K2` to the four diagonal ones). Two things to see:
//!
//! 1. **Dispersion.** A transverse wave along the diagonal [11] stretches only
//!    the `K1` bonds, and its frequency is that of a chain,
//!    `f = f_BZ |sin(k a / (2√2))|` with `f_BZ = sqrt(K1/m)/π`, whatever `K2`
//!    is. The example computes the branch three ways: the closed form, the
//!    eigenvalues of the 2 × 2 dynamical matrix `D(k)`, and the peak of the
//!    space–time spectrum of a simulated lattice in a heat bath. The first two
//!    agree to round-off; the simulated peaks scatter by about 1%, a fraction
//!    of the width γ/2π ≈ 0.008 the bath's damping gives each line, and a fit
//!    of `f_BZ` to all of them recovers `sqrt(K1/m)/π` to 0.1%.
//! 2. **Lindemann ratio.** In a bath at temperature `T` every normal mode holds
//!    `T` of energy, so the neighbour-distance fluctuation
//!    `γ = <|u_m − u_n|²>/a²` is a sum over modes, linear in `T`
//!    (`lattice::dispersion::lindemann_analytic`). The harmonic simulation
//!    reproduces it to the statistical error of the run. A lattice "melts"
//!    when γ reaches about 0.1 (Lindemann's criterion).
//!
//! To explore: set `k2: 0.0` (the [10] transverse branch goes soft, and the
//! Lindemann sum diverges: no shear rigidity); give the bonds a quartic term
//! (`beta: Some(1.0)`) and raise `T` to watch γ fall below the harmonic
//! prediction; raise `T` towards γ ≈ 0.1.
//!
//! `cargo run --release --example lattice_dispersion` (add `-- --quick` for a
//! smaller, shorter run).

use shaken::lattice::Langevin;
use shaken::lattice::LatticeParams;
use shaken::lattice::dispersion::{Direction, frequency_along, lindemann_analytic};
use shaken::lattice::run::{Record, RunSpec, run};
use shaken::lattice::spectrum::fit_dispersion;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let quick = std::env::args().any(|a| a == "--quick");
    // Units: a = m = K1 = 1, so f_BZ = 1/π ≈ 0.3183 and time is sqrt(m/K1).
    let p = LatticeParams {
        n: if quick { 12 } else { 24 },
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta: None,
        modulation: None,
    };
    let f_bz = p.f_bz();
    let closed = |k: f64| f_bz * (k * p.a / (2.0 * std::f64::consts::SQRT_2)).sin().abs();

    // A weak bath (damping time 1/γ = 20) keeps the spectral lines narrow;
    // T = 1e-3 keeps the lattice far from melting.
    let bath = Langevin {
        gamma: 0.05,
        temperature: 1e-3,
    };
    let spec = RunSpec {
        dt: 0.1,
        equilibrate: 100.0,
        duration: if quick { 1500.0 } else { 8000.0 },
        sample_every: 5,
        seed: 7,
    };
    let record = Record {
        dispersion: true,
        ..Record::default()
    };
    let r = run(&p, Some(&bath), bath.temperature, &spec, record, |_| {})?;

    // The [11] transverse branch at the wavevectors the periodic lattice
    // allows, k = √2 · 2π j / (n a), j = 1 … n/2.
    println!(
        "[11] transverse branch, {n} x {n} lattice, K1 = 1, K2 = 0.5",
        n = p.n
    );
    println!(
        "{:>8} {:>14} {:>14} {:>14}",
        "k a", "f_BZ|sin|", "eig D(k)", "measured"
    );
    let measured: Vec<_> = r
        .dispersion
        .iter()
        .filter(|q| q.dir == Direction::D11 && q.transverse)
        .collect();
    let mut worst_eig: f64 = 0.0;
    for q in &measured {
        let u = Direction::D11.unit();
        let f_eig = frequency_along(&p, [q.k * u[0], q.k * u[1]], Direction::D11.transverse());
        worst_eig = worst_eig.max((f_eig - closed(q.k)).abs());
        println!(
            "{:>8.4} {:>14.6} {:>14.6} {:>14.6}",
            q.k * p.a,
            closed(q.k),
            f_eig,
            q.f
        );
    }
    println!("largest |eig D(k) - f_BZ|sin|| = {worst_eig:.1e}");
    let fit = fit_dispersion(&r.dispersion, p.a)?;
    println!(
        "f_BZ fitted to the measured branch = {:.5} ± {:.5}, sqrt(K1/m)/pi = {f_bz:.5}",
        fit.f_bz.value, fit.f_bz.err
    );

    let harmonic = lindemann_analytic(&p, bath.temperature).ok_or("K2 = 0: no shear rigidity")?;
    println!(
        "Lindemann ratio measured = {:.5e}, harmonic mode sum = {harmonic:.5e} (ratio {:.4})",
        r.lindemann,
        r.lindemann / harmonic
    );
    println!(
        "kinetic temperature = {:.5e}, bath T = {:.5e}",
        r.kinetic_temperature, bath.temperature
    );
    Ok(())
}
