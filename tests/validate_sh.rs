//! `shaken validate sh` on synthetic bundles made from the linear structure
//! factor (every criterion met, and a wrong exponent caught), and on the
//! bundled EDMD runs below onset.

use shaken::validate::sh::{self, Report};
use std::collections::BTreeMap;
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::Path;

const L: f64 = 100.0;
const GC: f64 = 2.32;
const K0: f64 = 0.19;
/// ε' per unit Γ − Γc, σ⁻⁴.
const SLOPE: f64 = 2e-3;
const BACKGROUND: f64 = 0.4;
const TAU0: f64 = 2.0;

/// Writes a bundle at `gamma` whose rings follow `F/(−ε' + (k² − k0²)²) + B`
/// exactly (3% errors), with `F = F0 |ε'|^(1 + gamma_exp)` and decay rate
/// `|ε|/τ0` at the peak shell.
fn bundle(dir: &Path, gamma: f64, gamma_exp: f64) {
    let eps = SLOPE * (gamma - GC);
    let f = 0.05 * eps.abs().powf(1.0 + gamma_exp);
    let s = |k: f64| f / (-eps + (k * k - K0 * K0).powi(2)) + BACKGROUND;
    let dk = TAU / L;
    let mut rings: BTreeMap<i64, usize> = BTreeMap::new();
    for mx in -50i64..50 {
        for my in -50i64..50 {
            let m2 = mx * mx + my * my;
            if m2 > 0 && (m2 as f64).sqrt().round() <= 60.0 {
                *rings.entry(m2).or_default() += 1;
            }
        }
    }
    std::fs::create_dir_all(dir).unwrap();
    let mut csv = String::from("k,S,S_err,S_half,S_half_err,modes\n");
    let mut shells: BTreeMap<usize, (f64, f64, usize)> = BTreeMap::new();
    for (&m2, &modes) in &rings {
        let k = dk * (m2 as f64).sqrt();
        let v = s(k);
        writeln!(csv, "{k},{v},{},{v},{},{modes}", 0.03 * v, 0.03 * v).unwrap();
        let e = shells.entry((k / dk).round() as usize).or_default();
        e.0 += k * modes as f64;
        e.1 += v * modes as f64;
        e.2 += modes;
    }
    std::fs::write(dir.join("fluctuations.csv"), csv).unwrap();
    let goldman_eps = (gamma - GC) / GC;
    let mut csv = String::from("k,S,S_err,S_half,S_half_err,modes,tau_int,rate,rate_err\n");
    for (_, (ks, vs, m)) in shells {
        let (k, v) = (ks / m as f64, vs / m as f64);
        let rate = goldman_eps.abs() / TAU0;
        writeln!(
            csv,
            "{k},{v},{},{v},{},{m},1,{rate},{}",
            0.03 * v,
            0.03 * v,
            0.05 * rate
        )
        .unwrap();
    }
    std::fs::write(dir.join("shells.csv"), csv).unwrap();
    let rate = goldman_eps.abs() / TAU0;
    let json = format!(
        "{{\"k_peak\": {K0}, \"frames\": 100, \"s_peak_relative_error\": 0.03, \"dk\": {dk}, \
         \"decay\": {{\"rate\": {rate}, \"error\": {}}}}}",
        0.05 * rate
    );
    std::fs::write(dir.join("fluctuations.json"), json).unwrap();
}

fn report(gamma_exp: f64, name: &str) -> Report {
    let root =
        std::env::temp_dir().join(format!("shaken-validate-sh-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    for g in [2.16, 2.2, 2.24, 2.28] {
        bundle(&root.join(format!("{g}")), g, gamma_exp);
    }
    let r = sh::validate(Some(&root), Some(GC), Some(K0)).unwrap();
    let _ = std::fs::remove_dir_all(&root);
    r
}

fn verdict<'a>(r: &'a Report, name: &str) -> &'a str {
    r.checks
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no check {name}"))
        .verdict
}

#[test]
fn the_linear_structure_factor_meets_every_criterion() {
    let r = report(-1.0, "linear");
    for l in &r.levels {
        assert!(l.standard.is_some(), "Γ {}: {:?}", l.gamma, l.no_fit);
    }
    let gc = r.gamma_c_extrapolated.unwrap();
    assert!((gc - GC).abs() < 1e-3, "Γc {gc}");
    let g = r.s_max_exponent.unwrap();
    assert!((g + 1.0).abs() < 0.02, "γ {g}");
    let nu = r.width_exponent.unwrap();
    assert!((nu - 0.5).abs() < 0.03, "ν {nu}");
    let tau0 = r.tau0.unwrap();
    assert!((tau0 - TAU0).abs() < 0.05 * TAU0, "τ0 {tau0}");
    // ξ0 from the slope: ε' = ε·4k0²/ξ0² with ε = (Γ − Γc)/Γc.
    let xi0 = r.xi0.unwrap();
    let expect = 2.0 * K0 / (GC * SLOPE).sqrt();
    assert!((xi0 - expect).abs() < 0.02 * expect, "ξ0 {xi0} vs {expect}");
    for c in &r.checks {
        assert_eq!(c.verdict, "PASS", "{c:?}");
    }
    assert!(r.pass);
}

#[test]
fn a_peak_growing_too_slowly_fails_its_exponent() {
    // F ∝ |ε|^0.5: S_max ∝ δ^-0.5.
    let r = report(-0.5, "slow");
    let g = r.s_max_exponent.unwrap();
    assert!((g + 0.5).abs() < 0.05, "γ {g}");
    assert_eq!(verdict(&r, "s_max"), "FAIL");
    assert_eq!(verdict(&r, "onset"), "PASS");
    assert!(!r.pass);
}

/// The bundled runs: what they show today, pinned so that a change of the
/// analysis that changes a verdict is seen.
#[test]
fn bundled_runs_below_onset() {
    let (gc, k) = sh::onset_reference(None);
    let r = sh::validate(None, gc, k).unwrap();
    let by_gamma = |g: f64| {
        r.levels
            .iter()
            .find(|l| (l.gamma - g).abs() < 1e-9)
            .unwrap()
    };
    // Γ = 2.2: no wave above the grain-scale roughness.
    let low = by_gamma(2.2);
    assert!(low.no_fit.as_deref().unwrap().starts_with("no f/2 peak"));
    // Γ = 2.3 (380 cycles): fitted; Γ = 2.32: its fit leaves the window.
    let g230 = by_gamma(2.3);
    assert_eq!(g230.frames, 380);
    assert!(g230.standard.is_some(), "{:?}", g230.no_fit);
    let g232 = by_gamma(2.32);
    assert!(
        g232.no_fit
            .as_deref()
            .unwrap()
            .contains("leaves the window")
    );
    // The decay rates of the long runs vanish by the measured onset.
    let (root, _) = r.decay_root.unwrap();
    assert!((root - gc.unwrap()).abs() < 0.05, "decay root {root}");
    assert!(!r.pass);
}

#[test]
fn a_short_record_fails_and_says_how_long_it_needs() {
    let root =
        std::env::temp_dir().join(format!("shaken-validate-sh-short-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    for g in [2.16, 2.2, 2.24, 2.28] {
        bundle(&root.join(format!("{g}")), g, -1.0);
    }
    // Γ = 2.24 measured to 8%: 100 · (8/5)² = 256 cycles for 5%.
    let json = root.join("2.24/fluctuations.json");
    let text = std::fs::read_to_string(&json).unwrap();
    std::fs::write(
        &json,
        text.replace(
            "\"s_peak_relative_error\": 0.03",
            "\"s_peak_relative_error\": 0.08",
        ),
    )
    .unwrap();
    // Γ = 2.16 holds a second seed: combined, 200 cycles at 3%/√2.
    bundle(&root.join("2.16/seed-9"), 2.16, -1.0);
    let r = sh::validate(Some(&root), Some(GC), Some(K0)).unwrap();
    let _ = std::fs::remove_dir_all(&root);
    let record = r.checks.iter().find(|c| c.name == "record").unwrap();
    assert_eq!(record.verdict, "FAIL", "{record:?}");
    assert!(
        record
            .measured
            .contains("Γ 2.24: 8.0% (about 256 cycles for 5%)"),
        "{}",
        record.measured
    );
    let two = r
        .levels
        .iter()
        .find(|l| (l.gamma - 2.16).abs() < 1e-9)
        .unwrap();
    assert_eq!(two.run_frames, vec![100, 100]);
    assert_eq!(two.cycles(), "100+100");
    assert!(
        (two.peak_error - 0.03 / 2f64.sqrt()).abs() < 1e-9,
        "{}",
        two.peak_error
    );
    // Every other verdict is that of the exact spectrum.
    for c in r.checks.iter().filter(|c| c.name != "record") {
        assert_eq!(c.verdict, "PASS", "{c:?}");
    }
}
