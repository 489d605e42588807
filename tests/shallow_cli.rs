//! The shallow model's command line and scenes as a user meets them.

mod common;

use common::{scratch, shaken};
use std::path::{Path, PathBuf};
use std::process::Output;

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn wavelength_json_has_lambda_and_gamma_c() {
    let d = scratch("shallow-wl");
    let o = shaken(&["shallow", "wavelength", "--f-star", "0.44", "--json"], &d);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lam = v["lambda_over_h"].as_f64().unwrap();
    let gc = v["gamma_c"].as_f64().unwrap();
    assert!(lam > 3.0 && lam < 7.0, "{lam}");
    assert!(gc > 1.0 && gc < 3.0, "{gc}");
    assert_eq!(v["pattern_period"].as_u64(), Some(2));
    // --depth only rescales λ into grain diameters.
    let o = shaken(
        &[
            "shallow",
            "wavelength",
            "--f-star",
            "0.44",
            "--depth",
            "10",
            "--json",
        ],
        &d,
    );
    let v2: serde_json::Value = serde_json::from_str(&text(&o).0).unwrap();
    assert_eq!(v2["lambda_over_h"].as_f64(), Some(lam));
    assert!((v2["lambda_sigma"].as_f64().unwrap() - 10.0 * lam).abs() < 1e-9);
}

#[test]
fn bad_values_are_clear_errors() {
    let d = scratch("shallow-bad");
    for (args, key) in [
        (vec!["shallow", "wavelength", "--f-star=-1"], "f_star"),
        (
            vec!["shallow", "wavelength", "--f-star", "0.4", "--gamma", "0.5"],
            "gamma",
        ),
        (
            vec!["shallow", "wavelength", "--f-star", "0.4", "--depth", "0"],
            "depth",
        ),
        (vec!["shallow", "neutral", "--f-star", "nan"], "f_star"),
    ] {
        let o = shaken(&args, &d);
        let (_, err) = text(&o);
        assert!(!o.status.success());
        assert!(err.contains(key), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn neutral_writes_csv_and_figure() {
    let d = scratch("shallow-neutral");
    let o = shaken(
        &[
            "shallow", "neutral", "--f-star", "0.44", "--points", "24", "--csv", "n.csv", "--png",
            "n.png",
        ],
        &d,
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("gamma_c"));
    let csv = std::fs::read_to_string(d.join("n.csv")).unwrap();
    assert!(csv.starts_with('#'));
    assert!(
        csv.lines()
            .any(|l| l == "k,lambda_over_h,gamma_c,subharmonic")
    );
    assert!(std::fs::metadata(d.join("n.png")).unwrap().len() > 1000);
}

fn write_scene(d: &Path, name: &str, body: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn simulate_scene_runs_and_writes_outputs() {
    let d = scratch("shallow-sim");
    let scene = write_scene(
        &d,
        "s.toml",
        r#"model = "shallow"
job = "simulate"
[drive]
gamma = 3.0
f_star = 0.44
[layer]
box = [16.0]
cells = [64]
[effects]
noise = { amplitude = 1e-3 }
[run]
cycles = 6
seed = 3
[output]
csv = "out/s.csv"
npz = "out/s.npz"
png = "out/s.png"
"#,
    );
    let args = [
        "shallow",
        "run",
        scene.to_str().unwrap(),
        "--out",
        d.to_str().unwrap(),
    ];
    let o = shaken(&args, &d);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("Floquet") && out.contains("mass relative error"));
    let csv = std::fs::read_to_string(d.join("out/s.csv")).unwrap();
    assert!(csv.contains("# seed: 3") || csv.contains("seed"), "{csv}");
    assert_eq!(csv.lines().filter(|l| !l.starts_with('#')).count(), 7);
    assert!(d.join("out/s.npz").exists() && d.join("out/s.png").exists());
    // Same seed, same bytes.
    let first = std::fs::read(d.join("out/s.npz")).unwrap();
    let o = shaken(&args, &d);
    assert!(o.status.success());
    assert_eq!(first, std::fs::read(d.join("out/s.npz")).unwrap());
}

#[test]
fn scene_errors_name_the_key() {
    let d = scratch("shallow-scene-err");
    let base = "model = \"shallow\"\njob = \"neutral\"\n[drive]\ngamma = 2.0\nf_star = 0.44\n";
    for (body, needle) in [
        (format!("{base}[params]\nlateral = -1.0\n"), "lateral"),
        (format!("{base}[params]\nviscosty = 0.1\n"), "viscosty"),
        (format!("{base}[effects]\nrestitution = {{ e = 0.5 }}\n"), "restitution"),
        (format!("{base}[effects]\nfriction = {{ mu = -0.5 }}\n"), "effects.friction.mu"),
        (format!("{base}[effects]\nfriction = {{ mu = 0.5, beta0 = 0.35 }}\n"), "beta0"),
        (format!("{base}[run]\npoints = 1\n"), "points"),
        ("model = \"shallow\"\njob = \"simulate\"\n[drive]\ngamma = 3.0\nf_star = 0.44\n[layer]\nbox = [10.0, 10.0]\ncells = [32]\n".to_string(), "cells"),
    ] {
        let p = write_scene(&d, "bad.toml", &body);
        let o = shaken(&["scene", "check", p.to_str().unwrap()], &d);
        let (_, err) = text(&o);
        assert!(!o.status.success(), "{body}");
        assert!(err.contains(needle) && err.contains("bad.toml"), "{body}: {err}");
    }
}

#[test]
fn shipped_scenes_are_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for entry in std::fs::read_dir(root.join("models")).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("shallow-") && name.ends_with(".toml") {
            let o = shaken(&["scene", "check", p.to_str().unwrap()], root);
            assert!(o.status.success(), "{name}: {}", text(&o).1);
            n += 1;
        }
    }
    assert!(n >= 3);
}

#[test]
fn wavelength_below_onset_is_refused_with_gamma_c() {
    let d = scratch("shallow-below");
    let o = shaken(
        &[
            "shallow",
            "wavelength",
            "--f-star",
            "0.44",
            "--gamma",
            "1.5",
        ],
        &d,
    );
    let (out, err) = text(&o);
    assert!(!o.status.success(), "exit 0 below onset: {out}");
    assert!(!out.contains("NaN"), "{out}");
    assert!(
        err.contains("below the model's onset gamma_c = 2.4") && err.contains("no wavelength"),
        "{err}"
    );
    // Above onset the text names the pattern period plainly.
    let o = shaken(&["shallow", "wavelength", "--f-star", "0.44"], &d);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("pattern period 2 cycles (f/2)"), "{out}");
    assert!(!out.contains("Some("), "{out}");
}
