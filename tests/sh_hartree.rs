//! The one-loop (Hartree) shift of ε by the cubic term: the fitted ε of a
//! noisy nonlinear run is the self-consistent Hartree prediction, the bare ε
//! comes back from the spectrum, and the grid sum behind the prediction holds
//! the closed-form integral and the `F^(2/3)` shift of onset.

mod common;

use std::f64::consts::TAU;

use shaken::output::Progress;
use shaken::swift_hohenberg::fit::{
    FitForm, MeasuredSpectrum, fit_report, fit_spectrum, mean_square,
};
use shaken::swift_hohenberg::hartree::{hartree, hartree_stepper, mean_square_2d};
use shaken::swift_hohenberg::run::{Outputs, RunOutput, RunSpec, run};
use shaken::swift_hohenberg::{Form, Grid, Numerics, Scheme, ShParams};

/// A run of 8 wavelengths on 32 × 32 points (the README's spacing) from ψ = 0.
fn spec(eps: f64, g3: f64, noise: f64, dt: f64, time: f64, seed: u64) -> RunSpec {
    scheme_spec(eps, g3, noise, dt, time, seed, Scheme::Etdrk2)
}

fn scheme_spec(
    eps: f64,
    g3: f64,
    noise: f64,
    dt: f64,
    time: f64,
    seed: u64,
    scheme: Scheme,
) -> RunSpec {
    RunSpec {
        params: ShParams {
            g3,
            noise,
            ..ShParams::standard(eps)
        },
        n: 32,
        periods: 8.0,
        numerics: Numerics {
            dt,
            scheme,
            dealias: false,
        },
        time,
        transient: 100.0,
        seed,
        initial_amplitude: 0.0,
        snapshots: 0,
    }
}

fn simulate(spec: &RunSpec) -> RunOutput {
    let (steps, _) = spec.steps();
    run(spec, &Outputs::default(), &Progress::new(steps, "sh", true)).unwrap()
}

#[test]
fn fitted_epsilon_is_the_self_consistent_hartree_prediction() {
    // (ε, g3, F, dt, scheme): shifts 3g3<ψ²> from 0.006 to 0.011, the
    // README's dt and a smaller one, and the other two schemes.
    let cases = [
        (-0.1, 4.0, 1e-3, 1.0, Scheme::Etdrk2),
        (-0.05, 2.0, 1e-3, 1.0, Scheme::Etdrk2),
        (-0.2, 2.0, 4e-3, 1.0, Scheme::Etdrk2),
        (-0.1, 4.0, 1e-3, 0.25, Scheme::Etdrk2),
        (-0.1, 4.0, 1e-3, 1.0, Scheme::Etd1),
        (-0.1, 4.0, 1e-3, 1.0, Scheme::Etdrk4),
    ];
    for (eps, g3, f, dt, scheme) in cases {
        let nonlinear = scheme_spec(eps, g3, f, dt, 1100.0, 3, scheme);
        let linear = scheme_spec(eps, 0.0, f, dt, 1100.0, 3, scheme);
        let grid = nonlinear.grid().unwrap();
        let (a, b) = (simulate(&nonlinear), simulate(&linear));
        let (da, db) = (a.measured(), b.measured());
        let fa = fit_report(&da, FitForm::Standard, Some(g3)).unwrap();
        let fb = fit_spectrum(&db, FitForm::Standard).unwrap();

        let stepper = hartree_stepper(&nonlinear.params, grid, nonlinear.numerics).unwrap();
        let bare = hartree_stepper(&linear.params, grid, linear.numerics).unwrap();
        let continuum = hartree(&nonlinear.params, grid).unwrap();
        let predicted = stepper.fit_like(&da).unwrap().epsilon.value;
        let predicted_bare = bare.fit_like(&db).unwrap().epsilon.value;
        let shift = fa.fit.epsilon.value - fb.epsilon.value;
        let predicted_shift = predicted - predicted_bare;
        eprintln!(
            "eps {eps} g3 {g3} F {f} dt {dt} {scheme:?}: fitted {:.5} ± {:.5}, predicted {predicted:.5}; \
             shift against g3 = 0: {shift:.6}, stepper {predicted_shift:.6}, continuous time {:.6}; \
             <psi^2> data {:.4e}, stepper {:.4e}",
            fa.fit.epsilon.value,
            fa.fit.epsilon.error,
            -continuum.shift(),
            fa.mean_square.value,
            stepper.mean_square,
        );
        // The fit agrees with the prediction within its error ...
        assert!(
            (fa.fit.epsilon.value - predicted).abs() < 2.0 * fa.fit.epsilon.error,
            "fitted {:?} vs predicted {predicted}",
            fa.fit.epsilon
        );
        // ... and, against the same noise without the cubic term, the shift is
        // the stepper's to 5%, while continuous time overstates it for ETDRK2
        // at dt = 1 (its predictor stage lacks the step's noise).
        assert!(
            (shift / predicted_shift - 1.0).abs() < 0.05,
            "shift {shift} vs stepper {predicted_shift}"
        );
        if dt == 1.0 && scheme == Scheme::Etdrk2 {
            assert!(shift / -continuum.shift() < 0.85, "{shift}");
        }
        // The spectrum's <ψ²> is the prediction's, and the bare ε undoes the
        // continuous-time shift of the fitted one.
        assert!((fa.mean_square.value / stepper.mean_square - 1.0).abs() < 0.02);
        let bare_eps = fa.epsilon_bare.unwrap();
        let undone = 3.0 * g3 * fa.mean_square.value;
        assert!((bare_eps.value - fa.fit.epsilon.value - undone).abs() < 1e-15);
    }
}

#[test]
fn the_spectrum_holds_the_runs_mean_square() {
    let s = spec(-0.1, 1.0, 1e-3, 1.0, 300.0, 4);
    let out = simulate(&s);
    let grid = s.grid().unwrap();
    let data = out.measured();
    let fit = fit_spectrum(&data, FitForm::Standard).unwrap();
    let m = mean_square(&data, &fit);
    // Parseval: the shells' sum is the run's <ψ²> less its k = 0 mode.
    let k0_mode = out.spectrum.average().mean()[0] / grid.volume();
    let rms2 = out.summary.rms.powi(2);
    assert!(
        ((m.value + k0_mode) / rms2 - 1.0).abs() < 1e-10,
        "{m:?} + {k0_mode} vs {rms2}"
    );
    assert!(m.error > 0.0 && m.error < 0.02 * m.value, "{m:?}");
    // Without the grid's mode count the annuli in k stand in for it.
    let annuli = MeasuredSpectrum {
        mode_density: None,
        ..data.clone()
    };
    let a = mean_square(&annuli, &fit);
    assert!((a.value / m.value - 1.0).abs() < 0.03, "{a:?} vs {m:?}");
    // Relative weights: the error comes from the fit's scatter instead.
    let relative = MeasuredSpectrum {
        s_err: None,
        ..data
    };
    let fit = fit_spectrum(&relative, FitForm::Standard).unwrap();
    let r = mean_square(&relative, &fit);
    assert_eq!(r.value, m.value);
    assert!(r.error > 0.0 && r.error < 0.05 * r.value, "{r:?}");
}

#[test]
fn hartree_sum_is_self_consistent_and_holds_the_integral() {
    let p = ShParams {
        noise: 1e-3,
        g3: 1.0,
        ..ShParams::standard(-0.1)
    };
    // Eight points per wavelength, so that the grid reaches |k| = 4k0.
    let l = 64.0 * TAU;
    let grid = Grid::new(512, 512, l, l).unwrap();
    let h = hartree(&p, grid).unwrap();
    // S is the linear spectrum at ε_R, and ε_R = ε − 3g3<ψ²> of that S.
    for ((kx, ky, _), &s) in grid.modes().zip(&h.s).step_by(997) {
        let q = kx * kx + ky * ky - 1.0;
        let want = p.noise / (-h.epsilon_renormalised + q * q);
        assert!((s / want - 1.0).abs() < 1e-9, "{s} vs {want}");
    }
    assert!((h.epsilon_renormalised - (p.epsilon - 3.0 * h.mean_square)).abs() < 1e-15);
    // The grid sum approaches the integral over the plane; the README's
    // four points per wavelength end the grid at |k| = 2k0 and miss the 3%
    // of the integral beyond.
    let integral = mean_square_2d(&p, h.epsilon_renormalised);
    assert!(
        (h.mean_square / integral - 1.0).abs() < 0.01,
        "{} vs {integral}",
        h.mean_square
    );
    let coarse = hartree(&p, Grid::new(256, 256, l, l).unwrap()).unwrap();
    let ratio = coarse.mean_square / mean_square_2d(&p, coarse.epsilon_renormalised);
    assert!((0.96..0.98).contains(&ratio), "{ratio}");
    // The Goldman form with ξ0 = 2k0, τ0 = 3 is the same equation in other units.
    let g = ShParams {
        form: Form::Goldman {
            xi0: 2.0,
            tau0: 3.0,
        },
        ..p
    };
    let hg = hartree(&g, grid).unwrap();
    assert!((hg.epsilon_renormalised / h.epsilon_renormalised - 1.0).abs() < 1e-12);
    // At onset the fluctuations alone set ε_R ≈ −(3g3F/4)^(2/3): the onset
    // moves to ε > 0 by an amount growing as F^(2/3).
    for f in [1e-4, 1e-3] {
        let h = hartree(
            &ShParams {
                noise: f,
                ..ShParams::standard(0.0)
            },
            grid,
        )
        .unwrap();
        let law = -(0.75 * f).powf(2.0 / 3.0);
        let off = (h.epsilon_renormalised / law - 1.0).abs();
        assert!(off < 0.1, "F = {f}: {} vs {law}", h.epsilon_renormalised);
    }
}

#[test]
fn goldman_form_takes_the_given_epsilon_as_bare() {
    // Data of Goldman's form at ε_R; the report, told the bare ε and g3, fixes
    // ε_R = ε − 3g3<ψ²> and recovers k0, ξ0, F.
    let (k0, xi0, f) = (1.0, 2.6, 0.002);
    let dk = 0.02;
    let k: Vec<f64> = (1..140).map(|i| i as f64 * dk).collect();
    let density: Vec<f64> = k.iter().map(|k| k * dk / TAU).collect();
    let spectrum_at = |eps_r: f64| -> Vec<f64> {
        k.iter()
            .map(|&k| f / (-eps_r + xi0 * xi0 * (k * k - k0 * k0).powi(2) / (4.0 * k0 * k0)))
            .collect()
    };
    let (g3, eps_r) = (2.0, -0.12);
    let s = spectrum_at(eps_r);
    let psi2: f64 = s.iter().zip(&density).map(|(s, d)| s * d).sum();
    let eps = eps_r + 3.0 * g3 * psi2;
    let data = MeasuredSpectrum {
        k: k.clone(),
        s,
        s_err: None,
        mode_density: Some(density),
    };
    let r = fit_report(&data, FitForm::Goldman { epsilon: eps }, Some(g3)).unwrap();
    assert!(
        (r.epsilon_renormalised.value - eps_r).abs() < 1e-12,
        "{r:?}"
    );
    assert_eq!(r.epsilon_bare.unwrap().value, eps);
    let xi = r.fit.xi0.unwrap().value;
    assert!(
        (xi - xi0).abs() < 1e-6 && (r.fit.noise.value - f).abs() < 1e-9,
        "{r:?}"
    );
    // Without g3 nothing is bare, and a negative g3 is refused.
    let plain = fit_report(&data, FitForm::Standard, None).unwrap();
    assert!(plain.epsilon_bare.is_none() && plain.hartree_shift.is_none());
    assert!(fit_report(&data, FitForm::Standard, Some(-1.0)).is_err());
}

#[test]
fn fit_command_reports_the_bare_epsilon() {
    let d = common::scratch("sh-hartree");
    let csv = d.join("s.csv");
    let args = [
        "-q",
        "sh",
        "spectrum",
        "--epsilon",
        "-0.1",
        "--g3",
        "4",
        "--noise",
        "0.001",
        "--n",
        "32",
        "--periods",
        "8",
        "--time",
        "600",
        "--dt",
        "1",
        "--csv",
        csv.to_str().unwrap(),
    ];
    assert!(common::shaken(&args, &d).status.success());
    let fit = |extra: &[&str]| {
        let mut a = vec!["sh", "fit", csv.to_str().unwrap(), "--png", "f.png"];
        a.extend_from_slice(extra);
        let out = common::shaken(&a, &d);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let v: serde_json::Value = serde_json::from_str(&fit(&["--g3", "4", "--json"])).unwrap();
    let num = |key: &str| v[key]["value"].as_f64().unwrap();
    assert_eq!(num("epsilon"), num("epsilon_renormalised"));
    assert!((num("hartree_shift") - 12.0 * num("mean_square")).abs() < 1e-15);
    assert!((num("epsilon_bare") - num("epsilon") - num("hartree_shift")).abs() < 1e-15);
    assert!(num("epsilon_bare") > num("epsilon") + 0.005, "{v}");
    let plain: serde_json::Value = serde_json::from_str(&fit(&["--json"])).unwrap();
    assert!(plain["epsilon_bare"].is_null() && plain["g3"].is_null());
    let text = fit(&[]);
    assert!(
        text.contains("renormalised") && !text.contains("eps_bare"),
        "{text}"
    );
    let text = fit(&["--g3", "4"]);
    assert!(
        text.contains("eps_bare") && text.contains("shift"),
        "{text}"
    );
    std::fs::remove_dir_all(d).unwrap();
}
