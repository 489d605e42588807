//! Grain friction in the shallow layer: the Coulomb drag on the plate against
//! its closed form, the earth-pressure coefficient, the limit of smooth grains,
//! the validation's verdicts (with the stripe count's stationarity) and the
//! errors a user meets with a bad `--mu`.

mod common;

use common::{scratch, shaken};
use shaken::shallow::params::earth_pressure;
use shaken::shallow::scheme::Field;
use shaken::shallow::{Cycle, Numerics, ShallowParams, linear, sim};
use shaken::validate::shallow::{
    Standing, lambda_pass, onset_pass, wavelength_rows, window_shells,
};
use std::path::Path;

fn params(gamma: f64, f_star: f64, mu: f64) -> ShallowParams {
    ShallowParams {
        gamma,
        f_star,
        mu,
        ..ShallowParams::default()
    }
}

/// G(s) = sqrt(s² + ε²) − ε ln((ε + sqrt(s² + ε²))/s): along the regularised
/// Coulomb law ds/dt = −μ N s / sqrt(s² + ε²), G(s(t)) = G(s₀) − μ ∫N dt.
fn g_of(s: f64, eps: f64) -> f64 {
    let r = (s * s + eps * eps).sqrt();
    r - eps * ((eps + r) / s).ln()
}

/// The speed s with G(s) = `target` (G increases with s), by bisection on ln s.
fn solve_g(target: f64, eps: f64) -> f64 {
    let (mut lo, mut hi) = ((1e-200f64).ln(), (1e6f64).ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g_of(mid.exp(), eps) > target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

#[test]
fn sliding_on_a_flat_layer_follows_the_coulomb_closed_form() {
    // A flat layer moving uniformly on the plate: no gradients, so transport,
    // viscosity and kick do nothing and the speed obeys the regularised
    // Coulomb law under the plate's varying load N = g(1 − Γ sin 2πt).
    let cycle = Cycle::new(&params(2.4, 0.4, 0.5)).unwrap();
    let seg = cycle.segments[0];
    let eps = cycle.slip_speed;
    for &(s0, angle) in &[(20.0 * eps, 0.3), (0.5 * eps, 1.1), (3.0 * eps, 2.0)] {
        let mut f = Field::flat(16, 4, 4.0, 1.0);
        let (u0, v0) = (s0 * f64::cos(angle), s0 * f64::sin(angle));
        f.mx.iter_mut().for_each(|m| *m = u0);
        f.my.iter_mut().for_each(|m| *m = v0);
        let mut layer = sim::Layer::new(
            cycle.clone(),
            f,
            Numerics {
                min_steps: 20_000,
                ..Numerics::default()
            },
        );
        let t = 0.5 * seg.contact;
        layer.advance_contact(seg.landing, t);
        let load = cycle.load_impulse(seg.landing, seg.landing + t);
        // Sanity of the load: ∫ g(1 − Γ sin 2πt) dt by the midpoint rule.
        let n = 100_000;
        let mid: f64 = (0..n)
            .map(|i| {
                let tt = seg.landing + (i as f64 + 0.5) * t / n as f64;
                cycle.g * (1.0 - cycle.gamma * (std::f64::consts::TAU * tt).sin())
            })
            .sum::<f64>()
            * t
            / n as f64;
        assert!((load - mid).abs() < 1e-8 * mid, "{load} vs {mid}");
        let want = solve_g(g_of(s0, eps) - cycle.mu * load, eps);
        let f = &layer.field;
        for c in 0..f.h.len() {
            let (u, v) = (f.mx[c] / f.h[c], f.my[c] / f.h[c]);
            let s = u.hypot(v);
            assert!(
                (s - want).abs() < 1e-3 * want.max(1e-12 * s0),
                "s0 {s0}: {s} vs closed form {want}"
            );
            // Friction opposes the motion: the direction is kept.
            assert!((v.atan2(u) - angle).abs() < 1e-9);
        }
        if s0 > 10.0 * eps {
            // Sliding fast: nearly the bare Coulomb deceleration μ ∫N dt.
            let bare = s0 - cycle.mu * load;
            assert!((want - bare).abs() < 0.05 * (s0 - bare), "{want} vs {bare}");
        }
    }
}

#[test]
fn earth_pressure_is_savage_hutter_at_equal_angles() {
    // K = 2 sec²φ − 1 with tan φ = μ; the liquid value 1 for smooth grains.
    assert_eq!(earth_pressure(0.0), 1.0);
    for &mu in &[0.1, 0.5, 1.0, 3.0] {
        let phi = f64::atan(mu);
        let k = 2.0 / phi.cos().powi(2) - 1.0;
        assert!((earth_pressure(mu) - k).abs() < 1e-12);
    }
    // The kick is K̂ K_SH(μ), K̂ = 0.61 calibrated on case b's wavelength.
    let c = Cycle::new(&params(2.5, 0.4, 0.5)).unwrap();
    assert!((c.lateral - 0.61 * 1.5).abs() < 1e-12);
}

#[test]
fn smooth_grains_have_no_basal_drag() {
    // μ = 0: the contact is the flight's exact map over its duration (only
    // viscosity and pressure act), so the contact map is one exponential.
    let c = Cycle::new(&params(2.0, 0.4, 0.0)).unwrap();
    let s = c.segments[0];
    for &k in &[0.5, 1.3, 4.0] {
        let m = c.contact_map(k, s.landing, s.contact);
        let e = Cycle::drift_map(k, c.sound2, c.viscosity * k * k, s.contact);
        for i in 0..2 {
            for j in 0..2 {
                assert!((m[i][j] - e[i][j]).abs() < 1e-14);
            }
        }
    }
    assert_eq!(c.coulomb_rate(s.landing, s.landing + s.contact), 0.0);
}

#[test]
fn friction_raises_the_onset_and_floquet_matches_direct_simulation() {
    let on = |mu: f64| {
        linear::onset(&params(2.0, 0.4, mu), 20.0, 0.02)
            .unwrap()
            .unwrap()
            .gamma_c
    };
    let (smooth, rough) = (on(0.0), on(0.5));
    assert!(rough > smooth + 0.3, "{smooth} {rough}");
    // The linear drag of the regularised law in the simulation against the
    // piecewise-exact contact map of the Floquet theory.
    let cycle = Cycle::new(&params(2.6, 0.4, 0.5)).unwrap();
    let (k, mu) = linear::most_unstable(&cycle, 20.0);
    let mut f = Field::flat(64, 1, std::f64::consts::TAU / k, 1.0);
    for i in 0..64 {
        f.h[i] += 1e-8 * (k * (i as f64 + 0.5) * f.dx).cos();
    }
    let mut layer = sim::Layer::new(cycle, f, Numerics::default());
    for _ in 0..3 {
        layer.advance_period();
    }
    let a0 = sim::mode_x(&layer.field, 1).0;
    layer.advance_period();
    let ratio = sim::mode_x(&layer.field, 1).0 / a0;
    assert!(
        (ratio / mu.re - 1.0).abs() < 0.02,
        "direct {ratio} vs Floquet {}",
        mu.re
    );
}

#[test]
fn validation_verdicts() {
    assert!(onset_pass(2.40, Some(2.354)));
    assert!(onset_pass(1.85, Some(1.94)));
    assert!(!onset_pass(2.50, Some(2.354)));
    assert!(!onset_pass(f64::NAN, Some(2.354)));
    assert!(!onset_pass(2.354, None));
    assert!(lambda_pass(4.5, 4.183));
    assert!(!lambda_pass(5.311, 4.183));
    assert!(!lambda_pass(3.70, 4.183));
    assert!(!lambda_pass(f64::NAN, 4.183));
}

/// A bundled strip run (`models/reference/shallow/`).
struct Strip {
    name: &'static str,
    /// The Figure-1 case at the same drive, judged on this strip.
    case: Option<&'static str>,
    gamma: f64,
    f_star: f64,
    /// The strip's long side, σ.
    lx: f64,
    /// The layer's λ/h.
    edmd: f64,
    /// The model's fastest mode.
    model: f64,
    /// Stripes in the strip: in every field of the window (once per pattern
    /// period), or in most of them when the count moves.
    stripes: u32,
    /// The count moves in the window, and the row is reported beside this
    /// steady run at its drive.
    unsettled_beside: Option<&'static str>,
}

const STRIPS: [Strip; 10] = [
    Strip {
        name: "strip-f027",
        case: Some("a"),
        gamma: 3.0,
        f_star: 0.27,
        lx: 360.0,
        edmd: 6.646,
        model: 7.367,
        stripes: 10,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f033",
        case: None,
        gamma: 3.0,
        f_star: 0.33,
        lx: 300.0,
        edmd: 5.539,
        model: 5.709,
        stripes: 10,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f038-g27",
        case: None,
        gamma: 2.7,
        f_star: 0.38,
        lx: 250.0,
        edmd: 5.128,
        model: 4.626,
        stripes: 9,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f038",
        case: None,
        gamma: 3.0,
        f_star: 0.38,
        lx: 250.0,
        edmd: 4.615,
        model: 4.861,
        stripes: 10,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f038-g4",
        case: Some("cd"),
        gamma: 4.0,
        f_star: 0.38,
        lx: 250.0,
        edmd: 4.196,
        model: 4.898,
        stripes: 11,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f044",
        case: Some("b"),
        gamma: 3.0,
        f_star: 0.44,
        lx: 240.0,
        edmd: 4.028,
        model: 4.167,
        stripes: 11,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f055",
        case: None,
        gamma: 3.0,
        f_star: 0.55,
        lx: 200.0,
        edmd: 3.692,
        model: 3.351,
        stripes: 10,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f066",
        case: None,
        gamma: 3.0,
        f_star: 0.66,
        lx: 160.0,
        edmd: 4.220,
        model: 2.823,
        stripes: 7,
        unsettled_beside: None,
    },
    Strip {
        name: "strip-f066-g4",
        case: None,
        gamma: 4.0,
        f_star: 0.66,
        lx: 240.0,
        edmd: 3.692,
        model: 2.814,
        stripes: 12,
        unsettled_beside: Some("strip-f066-g4-s2"),
    },
    Strip {
        name: "strip-f066-g4-s2",
        case: None,
        gamma: 4.0,
        f_star: 0.66,
        lx: 240.0,
        edmd: 3.692,
        model: 2.814,
        stripes: 12,
        unsettled_beside: None,
    },
];

#[test]
fn validate_shallow_reports_rows_and_fails_on_a_fail() {
    let d = scratch("shallow-validate");
    let o = shaken(&["validate", "shallow", "--json"], &d);
    let out = String::from_utf8_lossy(&o.stdout);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let onsets = v["onsets"].as_array().unwrap();
    assert_eq!(onsets.len(), 4);
    for r in onsets {
        assert_eq!(r["pass"].as_bool(), Some(true), "{r}");
    }
    let waves = v["wavelengths"].as_array().unwrap();
    let own = STRIPS.iter().filter(|s| s.case.is_none()).count();
    assert_eq!(waves.len(), 3 + own);
    let num = |r: &serde_json::Value, key: &str| r[key].as_f64().unwrap();
    let range = |r: &serde_json::Value| [0, 1].map(|i| r[i].as_f64().unwrap());
    // The Figure-1 cases first, each judged on the strip at its drive where
    // one is bundled, with its 100σ square beside.
    for (r, case) in waves.iter().zip(["a", "b", "cd"]) {
        assert_eq!(r["case"], case, "{r}");
        match STRIPS.iter().find(|s| s.case == Some(case)) {
            Some(s) => {
                assert_eq!(r["reference"], format!("shallow/{}", s.name));
                assert_eq!(r["source"], "strip");
                assert!((num(r, "edmd_lambda_over_h") - s.edmd).abs() < 1e-3, "{r}");
                let sq = &r["square"];
                let [lo, hi] = range(&sq["lambda_over_h_range"]);
                let l = sq["lambda_over_h"].as_f64().unwrap();
                assert!(lo < l && l < hi, "{r}");
                // The strip resolves λ more finely than the square.
                let [slo, shi] = range(&r["edmd_lambda_over_h_range"]);
                assert!(shi / slo < hi / lo, "{r}");
            }
            None => {
                assert_eq!(r["reference"], format!("figure1/{case}"));
                assert_eq!(r["source"], "figure1");
                assert!(r["square"].is_null());
            }
        }
    }
    // Case b's square is the calibration of K̂: the model's fastest mode is
    // the square's λ; its strip (same drive, other geometry) lies inside the
    // square's resolution and the square's value inside the strip's.
    let b = &waves[1];
    let sq = num(&b["square"], "lambda_over_h");
    assert!(
        (num(b, "model_lambda_over_h") / sq - 1.0).abs() < 0.01,
        "{b}"
    );
    let inside = |r: &serde_json::Value, x: f64| {
        let [lo, hi] = range(r);
        lo <= x && x <= hi
    };
    assert!(inside(
        &b["square"]["lambda_over_h_range"],
        num(b, "edmd_lambda_over_h")
    ));
    assert!(inside(&b["edmd_lambda_over_h_range"], sq));
    // Every strip, judged for a case or on its own row (in order of f*, then
    // Γ): non-square boxes read by the bundle's pattern measure, and
    // predictions of the model.
    let mut rest = waves[3..].iter();
    for s in &STRIPS {
        let r = match s.case {
            Some(case) => waves.iter().find(|r| r["case"] == case).unwrap(),
            None => rest.next().unwrap(),
        };
        assert_eq!(r["reference"], format!("shallow/{}", s.name), "{r}");
        if s.case.is_none() {
            assert_eq!(r["case"], s.name);
        }
        assert_eq!(r["source"], "strip");
        assert_eq!(r["box_size"], serde_json::json!([s.lx, 12.0]));
        assert!((num(r, "gamma") - s.gamma).abs() < 1e-12);
        assert!((num(r, "f_star") - s.f_star).abs() < 1e-12);
        assert!((num(r, "edmd_lambda_over_h") - s.edmd).abs() < 1e-3, "{r}");
        assert!(
            (num(r, "model_lambda_over_h") - s.model).abs() < 2e-3,
            "{r}"
        );
        let [lo, hi] = range(&r["edmd_lambda_over_h_range"]);
        // Seven to eleven wavelengths in the long side: half a shell either
        // way is under 8%.
        assert!(lo < s.edmd && s.edmd < hi && hi / lo < 1.16, "{r}");
        assert_eq!(r["edmd_period"].as_u64(), Some(2));
        assert_eq!(
            r["lambda_pass"].as_bool(),
            Some((s.model / s.edmd - 1.0).abs() <= 0.1)
        );
        // The stripes held through the window, and the row is judged on its
        // λ; or they moved, and it is reported beside a steady run.
        let stripes = Some(u64::from(s.stripes));
        assert_eq!(r["shells"]["modal"].as_u64(), stripes, "{r}");
        match s.unsettled_beside {
            None => {
                assert_eq!(r["shells"]["first"].as_u64(), stripes, "{r}");
                assert_eq!(r["shells"]["changes"].as_u64(), Some(0), "{r}");
                assert_eq!(r["steady"].as_bool(), Some(true), "{r}");
                assert_eq!(r["standing"], "judged", "{r}");
            }
            Some(beside) => {
                assert!(r["shells"]["changes"].as_u64() > Some(0), "{r}");
                assert_eq!(r["steady"].as_bool(), Some(false), "{r}");
                assert_eq!(
                    r["standing"],
                    serde_json::json!({ "unsettled": { "judged_on": beside } }),
                    "{r}"
                );
            }
        }
        // λ is the stripes' spacing, to within the shell's mean.
        let lambda = s.lx / f64::from(s.stripes) / num(r, "edmd_lambda_over_h");
        assert!((lambda / 5.4165 - 1.0).abs() < 0.03, "{r}");
    }
    let all = onsets.iter().all(|r| r["pass"].as_bool() == Some(true))
        && waves.iter().all(|r| {
            r["standing"] != "judged"
                || (r["steady"].as_bool() == Some(true)
                    && r["lambda_pass"].as_bool() == Some(true)
                    && r["period_pass"].as_bool() == Some(true))
        });
    assert_eq!(v["pass"].as_bool(), Some(all));
    assert_eq!(o.status.success(), all);
}

/// Copies the bundle `models/reference/shallow/NAME` to `to`, with `k` of
/// every field at phase 0 from cycle `from` to `until` replaced by `k`.
fn copy_strip(name: &str, to: &Path, from: f64, until: f64, k: f64) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models/reference/shallow")
        .join(name);
    std::fs::create_dir_all(to).unwrap();
    for f in ["summary.json", "scene.toml", "provenance.json"] {
        std::fs::copy(src.join(f), to.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(src.join("metrics.csv")).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let cols: Vec<&str> = line.split(',').collect();
        let (cycle, phase) = (
            cols[0].parse::<f64>(),
            cols.get(1).map(|p| p.parse::<f64>()),
        );
        let line = match (cycle, phase) {
            (Ok(c), Some(Ok(p))) if p == 0.0 && (from..until).contains(&c) => {
                let mut cols: Vec<String> = cols.iter().map(|c| c.to_string()).collect();
                cols[3] = k.to_string();
                cols.join(",")
            }
            _ => line.to_string(),
        };
        out.push_str(&line);
        out.push('\n');
    }
    std::fs::write(to.join("metrics.csv"), out).unwrap();
}

#[test]
fn a_strip_whose_stripes_change_in_its_window_is_not_judged_on_its_wavelength() {
    use std::f64::consts::TAU;
    let d = scratch("shallow-stripes");
    // strip-f066 (160σ, window cycles 200–399 at phase 0, seven stripes
    // throughout) with eight stripes over cycles 200–259: a stripe lost in the
    // window.
    let alone = d.join("alone");
    let moving = alone.join("moving");
    copy_strip("strip-f066", &moving, 200.0, 260.0, TAU * 8.0 / 160.0);
    let c = window_shells(
        &moving.join("metrics.csv"),
        0.0,
        200.0,
        [160.0, 12.0],
        Some(2),
    )
    .unwrap()
    .unwrap();
    assert_eq!((c.first, c.last, c.min, c.max, c.changes), (8, 7, 7, 8, 1));
    assert_eq!(c.fields, 100);
    assert!(!c.steady());
    assert_eq!(c.describe(), "8 → 7");
    // The same window from cycle 260 on holds seven.
    let later = window_shells(
        &moving.join("metrics.csv"),
        0.0,
        260.0,
        [160.0, 12.0],
        Some(2),
    )
    .unwrap()
    .unwrap();
    assert!(later.steady() && later.first == 7, "{later:?}");
    // Alone at its f*, it fails as not stationary, whatever its λ.
    let rows = wavelength_rows(None, Some(&alone), false).unwrap();
    let r = rows.iter().find(|r| r.case == "moving").unwrap();
    assert!(!r.steady);
    assert_eq!(r.standing, Standing::Judged);
    assert_eq!(r.verdict(), Some(false));
    // Beside a steady run at the same f*, it is reported, not judged, and the
    // steady one is judged.
    let both = d.join("both");
    copy_strip(
        "strip-f066",
        &both.join("moving"),
        200.0,
        260.0,
        TAU * 8.0 / 160.0,
    );
    copy_strip("strip-f066", &both.join("steady"), 0.0, 0.0, 0.0);
    let rows = wavelength_rows(None, Some(&both), false).unwrap();
    let r = rows.iter().find(|r| r.case == "moving").unwrap();
    assert_eq!(
        r.standing,
        Standing::Unsettled {
            judged_on: "steady".into()
        }
    );
    assert_eq!(r.verdict(), None);
    let s = rows.iter().find(|r| r.case == "steady").unwrap();
    assert!(s.steady && s.standing == Standing::Judged);
    assert_eq!(s.verdict(), Some(s.lambda_pass && s.period_pass));
}

#[test]
fn bad_mu_is_a_clear_error() {
    let d = scratch("shallow-bad-mu");
    for bad in ["-0.1", "11", "nan", "inf"] {
        for cmd in [
            vec!["shallow", "wavelength", "--f-star", "0.4", "--mu", bad],
            vec!["shallow", "neutral", "--mu", bad],
        ] {
            let o = shaken(&cmd, &d);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{cmd:?}");
            assert!(
                err.contains("mu") && err.contains("0 <= mu <= 10"),
                "{cmd:?}: {err}"
            );
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    let o = shaken(
        &["shallow", "wavelength", "--f-star", "0.4", "--mu", "x"],
        &d,
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--mu"));
}
