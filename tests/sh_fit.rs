//! The spectrum fit recovers known parameters, its uncertainties are honest
//! (pulls of unit width over many noisy realisations), it maps a simulated
//! pre-onset spectrum back onto the parameters that made it, and bad input is
//! refused with a clear error.

use std::f64::consts::PI;

use rand_distr::{Distribution, StandardNormal};
use shaken::output::Table;
use shaken::seed::frozen::seed_mixed;
use shaken::swift_hohenberg::fit::{
    FitForm, MeasuredSpectrum, SpectrumFit, SpectrumFitError, fit_spectrum,
};
use shaken::swift_hohenberg::observe::SpectrumAverage;
use shaken::swift_hohenberg::{Form, Grid, Numerics, Scheme, ShParams, Solver};

fn standard(k: f64, eps: f64, k0: f64, f: f64) -> f64 {
    f / (-eps + (k * k - k0 * k0).powi(2))
}

fn grid_k() -> Vec<f64> {
    (1..80).map(|i| i as f64 * 0.025).collect()
}

#[test]
fn exact_data_give_exact_parameters() {
    let k = grid_k();
    let s: Vec<f64> = k.iter().map(|&k| standard(k, -0.04, 1.05, 0.2)).collect();
    let fit = fit_spectrum(
        &MeasuredSpectrum {
            k: k.clone(),
            s,
            s_err: None,
            mode_density: None,
        },
        FitForm::Standard,
    )
    .unwrap();
    assert!((fit.epsilon.value + 0.04).abs() < 1e-9, "{fit:?}");
    assert!((fit.k0.value - 1.05).abs() < 1e-9);
    assert!((fit.noise.value - 0.2).abs() < 1e-9);

    // Goldman form at known ε: S = F/(−ε + ξ0²(k² − k0²)²/(4k0²)).
    let (eps, k0, xi0, f) = (-0.1, 0.9, 2.6, 0.05);
    let s: Vec<f64> = k
        .iter()
        .map(|&k| f / (-eps + xi0 * xi0 * (k * k - k0 * k0).powi(2) / (4.0 * k0 * k0)))
        .collect();
    let fit = fit_spectrum(
        &MeasuredSpectrum {
            k,
            s,
            s_err: None,
            mode_density: None,
        },
        FitForm::Goldman { epsilon: eps },
    )
    .unwrap();
    let xi = fit.xi0.unwrap();
    assert!(
        (fit.k0.value - k0).abs() < 1e-9
            && (xi.value - xi0).abs() < 1e-8
            && (fit.noise.value - f).abs() < 1e-9,
        "{fit:?}"
    );
    // The Goldman parameters reproduce the data through the solver's own formula.
    let mut p = ShParams::standard(eps);
    p.k0 = k0;
    p.noise = f;
    p.form = Form::Goldman { xi0, tau0: 1.0 };
    assert!((p.linear_structure_factor(1.3) - fit.eval(1.3)).abs() < 1e-9);
}

#[test]
fn uncertainties_have_unit_pulls() {
    let k = grid_k();
    let (eps, k0, f) = (-0.05, 1.0, 0.1);
    let mut rng = seed_mixed(42, 0);
    let mut pulls = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..300 {
        let truth: Vec<f64> = k.iter().map(|&k| standard(k, eps, k0, f)).collect();
        let err: Vec<f64> = truth.iter().map(|s| 0.05 * s).collect();
        let s: Vec<f64> = truth
            .iter()
            .zip(&err)
            .map(|(t, e)| {
                let z: f64 = StandardNormal.sample(&mut rng);
                t + e * z
            })
            .collect();
        let fit = fit_spectrum(
            &MeasuredSpectrum {
                k: k.clone(),
                s,
                s_err: Some(err),
                mode_density: None,
            },
            FitForm::Standard,
        )
        .unwrap();
        pulls[0].push((fit.epsilon.value - eps) / fit.epsilon.error);
        pulls[1].push((fit.k0.value - k0) / fit.k0.error);
        pulls[2].push((fit.noise.value - f) / fit.noise.error);
    }
    for (name, p) in ["epsilon", "k0", "F"].iter().zip(&pulls) {
        let n = p.len() as f64;
        let mean = p.iter().sum::<f64>() / n;
        let sd = (p.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        eprintln!("{name}: pull mean {mean:.3}, sd {sd:.3}");
        assert!(
            mean.abs() < 0.2 && (sd - 1.0).abs() < 0.15,
            "{name}: pull mean {mean}, sd {sd}"
        );
    }
}

/// Runs the nonlinear solver (g3 = 1) below onset and fits the radial spectrum
/// over 0.5 < k < 1.5; returns the fit, the fit of the linear theory binned into
/// the same shells (noise-free, so it shows the bias of shell averaging alone)
/// and the time-averaged <ψ²>.
fn simulate_and_fit(eps: f64, f: f64, seed: u64) -> (SpectrumFit, SpectrumFit, f64) {
    let mut p = ShParams::standard(eps);
    p.noise = f;
    let l = 32.0 * 2.0 * PI;
    let grid = Grid::new(128, 128, l, l).unwrap();
    let num = Numerics {
        dt: 1.0,
        scheme: Scheme::Etdrk2,
        dealias: true,
    };
    let mut s = Solver::new(grid, &p, num, seed).unwrap();
    s.run(200);
    let mut avg = SpectrumAverage::new(grid);
    let mut psi2 = 0.0;
    let samples = 6000;
    for _ in 0..samples {
        s.step();
        avg.sample(&s);
        psi2 += s.rms().powi(2);
    }
    let r = avg.radial();
    let keep: Vec<usize> = (0..r.k.len())
        .filter(|&i| r.k[i] > 0.5 && r.k[i] < 1.5)
        .collect();
    let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let data = MeasuredSpectrum {
        k: pick(&r.k),
        s: pick(&r.value),
        s_err: None,
        mode_density: None,
    };
    let theory = avg.radial_of(|k| p.linear_structure_factor(k));
    let binned = MeasuredSpectrum {
        k: pick(&theory.k),
        s: pick(&theory.value),
        s_err: None,
        mode_density: None,
    };
    (
        fit_spectrum(&data, FitForm::Standard).unwrap(),
        fit_spectrum(&binned, FitForm::Standard).unwrap(),
        psi2 / samples as f64,
    )
}

#[test]
fn simulated_spectrum_maps_back_to_its_parameters() {
    // Weak noise: linear theory holds and the fit returns the bare parameters.
    let (eps, f) = (-0.05, 1e-4);
    let (fit, binned, _) = simulate_and_fit(eps, f, 8);
    eprintln!("weak noise: {fit:?}\nbinned theory: {binned:?}");
    let pairs = [
        ("epsilon", fit.epsilon, binned.epsilon, eps),
        ("k0", fit.k0, binned.k0, 1.0),
        ("F", fit.noise, binned.noise, f),
    ];
    for (name, e, b, want) in pairs {
        // Statistically consistent with the binned theory ...
        assert!(
            (e.value - b.value).abs() < 4.0 * e.error,
            "{name}: {} ± {} vs binned {}",
            e.value,
            e.error,
            b.value
        );
        // ... and within 5% of the bare parameter (shell averaging biases ε by ~1%).
        assert!(
            (e.value / want - 1.0).abs() < 0.05,
            "{name}: {} vs {want}",
            e.value
        );
    }
}

#[test]
fn strong_noise_fit_sees_the_hartree_shift() {
    // At F = 0.01 the fluctuations renormalise the linear coefficient:
    // ε_eff ≈ ε − 3g3<ψ²> (Hartree), further from onset than the bare ε.
    let (eps, f) = (-0.05, 1e-2);
    let (fit, _, psi2) = simulate_and_fit(eps, f, 9);
    let hartree = eps - 3.0 * psi2;
    eprintln!(
        "strong noise: <ψ²> = {psi2:.5}, Hartree ε_eff = {hartree:.5}, fitted {:?}",
        fit.epsilon
    );
    assert!(fit.epsilon.value < eps - 0.01, "{:?}", fit.epsilon);
    assert!(
        (fit.epsilon.value / hartree - 1.0).abs() < 0.2,
        "fitted {:?} vs Hartree {hartree}",
        fit.epsilon
    );
}

#[test]
fn bad_spectra_are_refused() {
    let read = |text: &str| MeasuredSpectrum::from_table(&Table::parse(text, "test.csv").unwrap());
    let ok = "# provenance line\nk,S,S_err\n1.0,3.0,0.1\n0.5,1.0,0.1\n0,9.0,1.0\n1.5,1.0,0.1\n";
    assert_eq!(read(ok).unwrap().k, vec![0.5, 1.0, 1.5]);
    let too_few = fit_spectrum(&read(ok).unwrap(), FitForm::Standard);
    assert!(
        matches!(too_few, Err(SpectrumFitError::TooFewPoints { got: 3, .. })),
        "{too_few:?}"
    );
    let negative = read("k,S\n0.5,1.0\n1.0,-3.0\n");
    assert!(
        matches!(negative, Err(SpectrumFitError::NegativeS { row: 2, .. })),
        "{negative:?}"
    );
    let missing = read("k,P\n0.5,1.0\n");
    assert!(matches!(
        missing,
        Err(SpectrumFitError::MissingColumn("S", _))
    ));
    assert!(Table::parse("k,S\n0.5,abc\n", "bad.csv").is_err());
    let k = grid_k();
    let monotone: Vec<f64> = k.iter().map(|&k| 1.0 / (1.0 + k)).collect();
    let e = fit_spectrum(
        &MeasuredSpectrum {
            k: k.clone(),
            s: monotone,
            s_err: None,
            mode_density: None,
        },
        FitForm::Standard,
    );
    assert!(matches!(e, Err(SpectrumFitError::NoPeak(_))), "{e:?}");
    let s: Vec<f64> = k.iter().map(|&k| standard(k, -0.04, 1.0, 0.2)).collect();
    let e = fit_spectrum(
        &MeasuredSpectrum {
            k,
            s,
            s_err: None,
            mode_density: None,
        },
        FitForm::Goldman { epsilon: 0.1 },
    );
    assert!(matches!(e, Err(SpectrumFitError::Epsilon(_))));
}
