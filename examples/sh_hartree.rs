//! The one-loop (Hartree) shift of ε by the cubic term, measured and
//! predicted: for each (ε, g3, F, dt), the README's run (16 wavelengths on
//! 64 points, t = 2000, seed 2) with the cubic term and without it (the same
//! noise), both fitted; then the prediction of the shift between the two fits
//! for this solver's stepper and for continuous time, and the bare ε the
//! spectrum gives back.
//!
//! `cargo run --release --example sh_hartree` (add `-- --quick` for the first
//! case alone, at dt = 1).

use shaken::output::Progress;
use shaken::swift_hohenberg::fit::{FitForm, fit_report};
use shaken::swift_hohenberg::hartree::{hartree, hartree_stepper};
use shaken::swift_hohenberg::run::{Outputs, RunSpec, run};
use shaken::swift_hohenberg::{Numerics, Scheme, ShParams};

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let quick = std::env::args().any(|a| a == "--quick");
    let cases = [
        (-0.1, 1.0, 1e-3),
        (-0.1, 4.0, 1e-3),
        (-0.05, 2.0, 1e-3),
        (-0.2, 2.0, 4e-3),
        (-0.05, 1.0, 1e-2),
    ];
    println!(
        "{:>6} {:>3} {:>6} {:>4} | {:>17} {:>9} | {:>8} {:>8} {:>8} | {:>17}",
        "eps", "g3", "F", "dt", "fitted eps_R", "g3 = 0", "shift", "stepper", "dt -> 0", "bare eps"
    );
    let (cases, dts): (&[_], &[f64]) = if quick {
        (&cases[..1], &[1.0])
    } else {
        (&cases, &[1.0, 0.1])
    };
    for &dt in dts {
        for &(eps, g3, noise) in cases {
            let spec = |g3| RunSpec {
                params: ShParams {
                    g3,
                    noise,
                    ..ShParams::standard(eps)
                },
                n: 64,
                periods: 16.0,
                numerics: Numerics {
                    dt,
                    scheme: Scheme::Etdrk2,
                    dealias: false,
                },
                time: 2000.0,
                transient: 400.0,
                seed: 2,
                initial_amplitude: 0.0,
                snapshots: 0,
            };
            let (with, without) = (spec(g3), spec(0.0));
            let grid = with.grid()?;
            let mut fits = Vec::new();
            let mut data = Vec::new();
            for s in [&with, &without] {
                let (steps, _) = s.steps();
                let out = run(s, &Outputs::default(), &Progress::new(steps, "sh", true))?;
                let d = out.measured();
                fits.push(fit_report(&d, FitForm::Standard, Some(s.params.g3))?);
                data.push(d);
            }
            // Each prediction is fitted as its run is: same shells, same weights.
            let predicted = |h: &shaken::swift_hohenberg::hartree::Hartree, i: usize| {
                h.fit_like(&data[i]).map(|f| f.epsilon.value)
            };
            let stepper = predicted(&hartree_stepper(&with.params, grid, with.numerics)?, 0)?
                - predicted(
                    &hartree_stepper(&without.params, grid, without.numerics)?,
                    1,
                )?;
            let continuum = predicted(&hartree(&with.params, grid)?, 0)?
                - predicted(&hartree(&without.params, grid)?, 1)?;
            let (a, b) = (&fits[0], &fits[1]);
            let bare = a.epsilon_bare.ok_or("no bare epsilon")?;
            println!(
                "{eps:>6} {g3:>3} {noise:>6} {dt:>4} | {:>9.5} ± {:.5} {:>9.5} | {:>8.5} {stepper:>8.5} {continuum:>8.5} | {:>9.5} ± {:.5}",
                a.fit.epsilon.value,
                a.fit.epsilon.error,
                b.fit.epsilon.value,
                a.fit.epsilon.value - b.fit.epsilon.value,
                bare.value,
                bare.error,
            );
        }
    }
    Ok(())
}
