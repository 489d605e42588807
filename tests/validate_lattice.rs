//! `validate lattice` on bundles whose answer is known: the peak tracks of an
//! underdamped mass-and-spring lattice pass (square, [11] branch resolved and
//! fitted, displacements that swing back past their sites), the same sites
//! with independent jitter from frame to frame fail the dispersion criterion
//! (no mode below Nyquist), and a bundle that is not a lattice is refused.

use rand_distr::{Distribution, Normal};
use shaken::lattice::run::{Record, RunSpec, run};
use shaken::lattice::{Langevin, LatticeParams};
use shaken::seed::rng;
use shaken::validate::lattice::validate;
use std::fmt::Write;
use std::path::Path;

fn write_bundle(root: &Path, mu: &str, csv: &str) {
    let dir = root.join(format!("mu-{mu}"));
    std::fs::create_dir_all(&dir).expect("bundle dir");
    std::fs::write(dir.join("peaks.csv"), csv).expect("peaks");
}

/// Tracks of a 12 × 12 lattice (a = 1, K1 = 1, K2 = 0.5) in a weak bath,
/// 1024 frames one time unit apart.
fn lattice_tracks() -> String {
    let p = LatticeParams {
        n: 12,
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta: None,
        modulation: None,
    };
    let spec = RunSpec {
        dt: 0.05,
        equilibrate: 200.0,
        duration: 1024.0,
        sample_every: 20,
        seed: 9,
    };
    let bath = Langevin {
        gamma: 0.01,
        temperature: 2e-3,
    };
    let record = Record {
        tracks: true,
        ..Record::default()
    };
    let r = run(&p, Some(&bath), bath.temperature, &spec, record, |_| {}).expect("run");
    let mut csv = String::from("time,id,x,y\n");
    for (f, frame) in r.tracks.iter().enumerate() {
        for (id, pos) in frame.iter().enumerate() {
            writeln!(csv, "{f},{id},{},{}", pos[0], pos[1]).expect("write");
        }
    }
    csv
}

/// The sites of a 12 × 12 square lattice with independent Gaussian jitter of
/// 0.05 a in every frame.
fn jitter_tracks() -> String {
    let mut g = rng(4, 0);
    let noise = Normal::new(0.0, 0.05).expect("normal");
    let mut csv = String::from("time,id,x,y\n");
    for f in 0..256 {
        for i in 0..12 {
            for j in 0..12 {
                let (x, y) = (
                    i as f64 + noise.sample(&mut g),
                    j as f64 + noise.sample(&mut g),
                );
                writeln!(csv, "{f},{},{x},{y}", i * 12 + j).expect("write");
            }
        }
    }
    csv
}

#[test]
fn an_underdamped_lattice_passes_and_white_jitter_fails() {
    let root = std::env::temp_dir().join(format!("shaken-validate-lattice-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    write_bundle(&root, "0.5", &lattice_tracks());
    write_bundle(&root, "0.2", &jitter_tracks());
    write_bundle(&root, "0", "time,id,x,y\n0,1,0.5,0.5\n1,1,0.5,0.5\n");
    // Another box's bundle: judged, listed after the series, kept out of it.
    write_bundle(&root.join("box12"), "0.3", &jitter_tracks());
    let (cases, refused) = validate(Some(&root)).expect("validate");
    let _ = std::fs::remove_dir_all(&root);

    assert_eq!(cases.len(), 3);
    let (lattice, jitter) = (&cases[0], &cases[1]);
    assert!(lattice.series && jitter.series);
    assert_eq!(
        (cases[2].mu, cases[2].series),
        (0.3, false),
        "{:?}",
        cases[2]
    );
    assert_eq!(lattice.mu, 0.5);
    assert!(lattice.square && lattice.psi4 > 0.99, "{lattice:?}");
    assert!(lattice.dispersion && lattice.pass, "{lattice:?}");
    assert!(lattice.chi2_dof.expect("χ²") <= 2.0, "{lattice:?}");
    // f_BZ = sqrt(K1/m)/π per time unit.
    assert!((lattice.f_bz_over_f.expect("f_BZ") / std::f64::consts::FRAC_1_PI - 1.0).abs() < 0.03);
    assert_eq!(lattice.analysis, "open patch");
    assert!(lattice.autocorrelation_min < -0.2, "{lattice:?}");

    assert_eq!(jitter.mu, 0.2);
    assert!(jitter.square, "{jitter:?}");
    assert!(!jitter.dispersion && !jitter.pass, "{jitter:?}");
    assert!(jitter.autocorrelation_min.abs() < 0.1, "{jitter:?}");
    // 2 · 2 · 0.05² per nearest-neighbour pair.
    assert!(
        (jitter.lindemann_edmd / 0.01 - 1.0).abs() < 0.05,
        "{jitter:?}"
    );

    assert_eq!(refused.len(), 1);
    assert_eq!(refused[0].mu, 0.0);
    assert!(
        refused[0].reason.contains("frames"),
        "{}",
        refused[0].reason
    );
}

/// The bundled EDMD references as measured, each a periodic box analysed as
/// one crystal: at μ = 0.5 and 0.35 a square crystal of peaks without
/// defects, whose fitted springs give its Lindemann ratio and whose modes
/// relax as damped oscillators of those springs in one bath; at μ = 0.2
/// defects (the peak count is no sum of two squares: not one crystal), at
/// μ = 0.1 and 0 no lasting lattice, with the defect fraction of the frames
/// rising and their four-fold order falling as friction goes: melting
/// measured by defects.
#[test]
fn bundled_references_are_a_square_crystal_that_melts_as_friction_goes() {
    let (cases, refused) = validate(None).expect("bundled lattice references");
    let rough = cases.iter().find(|c| c.mu == 0.5).expect("μ = 0.5 bundled");
    assert_eq!(rough.analysis, "crystal");
    assert!(rough.square && rough.psi4 > 0.95, "{rough:?}");
    assert_eq!(rough.lindemann, Some(true), "{rough:?}");
    assert!(rough.lindemann_edmd < 0.1, "{rough:?}");
    assert!(rough.dispersion, "the springs misfit: {rough:?}");
    assert_eq!(rough.bath, Some(true), "{rough:?}");
    let crystal = rough.crystal.as_ref().expect("crystal");
    assert_eq!(crystal.cell, [7, 3]);
    let dynamics = crystal.dynamics.expect("dynamics");
    // Overdamped at the scale of K1: the peaks hardly ring.
    assert!(dynamics.omega < 0.5 * dynamics.damping, "{dynamics:?}");
    assert!(rough.f_bz_over_f.is_some());
    // The lattice model with these springs and this bath, measured alike,
    // predicts the Lindemann ratio within 20% and √(K1/m) within 5%.
    assert_eq!(rough.predicted, Some(true), "{rough:?}");
    let model = crystal.model.as_ref().expect("model run");
    assert!(
        (model.lindemann / rough.lindemann_edmd - 1.0).abs() < 0.2,
        "{model:?}"
    );
    let rate = |d: &shaken::validate::lattice::OscillatorLaw| d.omega * d.omega / d.damping;
    let model_law = model.dynamics.expect("model dynamics");
    assert!(
        (model_law.omega / dynamics.omega - 1.0).abs() < 0.05,
        "{model:?}"
    );
    let mid = cases
        .iter()
        .find(|c| c.mu == 0.35)
        .expect("μ = 0.35 bundled");
    assert!(mid.square && mid.lindemann == Some(true), "{mid:?}");
    // Ten times overdamped, the model's own fit does not pin √(K1/m) to 5%,
    // but its Lindemann ratio and its relaxation rate K1/(mγ) are the EDMD's.
    let mid_crystal = mid.crystal.as_ref().expect("crystal");
    let (mid_model, mid_law) = (
        mid_crystal.model.as_ref().expect("model run"),
        mid_crystal.dynamics.expect("dynamics"),
    );
    assert!(
        (mid_model.lindemann / mid.lindemann_edmd - 1.0).abs() < 0.2,
        "{mid_model:?}"
    );
    let mid_rate = rate(&mid_model.dynamics.expect("model dynamics")) / rate(&mid_law);
    assert!((mid_rate - 1.0).abs() < 0.1, "rate ratio {mid_rate}");
    // The shipped melt sweep's map is these measurements, in units of the
    // lattice constant and the cycle, on the springs of the μ = 0.5 crystal.
    let sweep = shaken::lattice::melt::MeltSweep::seed_defaults();
    let k1 = sweep.lattice.k1;
    assert!((k1 / dynamics.omega.powi(2) - 1.0).abs() < 1e-3, "K1 {k1}");
    assert!((sweep.lattice.k2 / k1 / rough.k2_over_k1.expect("K2/K1") - 1.0).abs() < 1e-3);
    for c in [rough, mid] {
        let x = c.crystal.as_ref().expect("crystal");
        let bath = sweep.friction.bath(c.mu, 1.0);
        let damping = x.dynamics.expect("dynamics").damping;
        let temperature = k1 / (x.k1_over_t * c.lattice_constant.powi(2));
        assert!(
            (bath.gamma / damping - 1.0).abs() < 1e-3,
            "μ {}: {bath:?}",
            c.mu
        );
        assert!(
            (bath.temperature / temperature - 1.0).abs() < 1e-3,
            "μ {}: {bath:?} against T {temperature}",
            c.mu
        );
    }
    // In that bath the fixed-bond lattice stays solid down to μ = 0, while the
    // EDMD peaks' Lindemann ratio reaches 0.1 between μ = 0.2 and 0.1.
    let (model_mu, model_top) = shaken::validate::lattice::model_melting();
    assert_eq!(model_mu, None);
    assert!(
        model_top < 0.02,
        "model's largest Lindemann ratio {model_top}"
    );
    let edmd_mu = shaken::validate::lattice::melting_mu(&cases, &refused).expect("EDMD melts");
    assert!(
        (0.1..0.2).contains(&edmd_mu),
        "EDMD melting at μ = {edmd_mu}"
    );
    let order = |mu: f64| {
        cases
            .iter()
            .find(|c| c.mu == mu)
            .and_then(|c| c.order)
            .or_else(|| refused.iter().find(|r| r.mu == mu).and_then(|r| r.order))
            .expect("order")
    };
    let (o5, o35, o2, o1, o0) = (order(0.5), order(0.35), order(0.2), order(0.1), order(0.0));
    assert!(o5.defect_fraction < 0.01 && o5.psi4 > 0.9, "{o5:?}");
    assert!(o35.defect_fraction < 0.01 && o35.psi4 > 0.9, "{o35:?}");
    assert!(o2.defect_fraction > 0.1, "{o2:?}");
    assert!(o1.defect_fraction > o2.defect_fraction, "{o1:?}");
    assert!(o0.defect_fraction > 0.5 && o0.psi4 < 0.3, "{o0:?}");
    let defects = refused
        .iter()
        .find(|r| r.mu == 0.2)
        .expect("μ = 0.2 refused");
    assert!(defects.reason.contains("cannot tile"), "{}", defects.reason);
    assert!(refused.iter().any(|r| r.mu == 0.0), "μ = 0 is no crystal");
    assert!(refused.iter().any(|r| r.mu == 0.1), "μ = 0.1 is no crystal");
    // The 170σ box holds the (8, 1) crystal of 65 peaks, which passes every
    // verdict and is the largest; it stays out of the friction series.
    let big = cases.iter().find(|c| !c.series).expect("the 170σ bundle");
    assert_eq!((big.mu, big.box_side, big.sites), (0.5, Some(170.0), 65));
    assert_eq!(big.crystal.as_ref().expect("crystal").cell, [8, 1]);
    assert!(big.pass, "{big:?}");
    let largest = shaken::validate::lattice::largest_crystal(&cases).expect("a crystal");
    assert!(largest.sites >= shaken::validate::lattice::CRYSTAL_SITES_MIN);
    assert_eq!(largest.dir, big.dir);
}
