//! Scenes and command line of the Swift–Hohenberg model: the shipped scenes
//! load, bad scenes are refused with errors naming the key, runs are
//! reproducible byte for byte, and the `sh` commands print what scripts parse.

mod common;

use std::path::Path;

use common::{scene, scratch, shaken};
use shaken::output::Table;
use shaken::scene::{RunContext, SceneFile};

const SMALL: &str = r#"
model = "swift-hohenberg"
[params]
epsilon = -0.1
[effects]
noise = { strength = 0.01 }
quadratic = { g2 = 0.2 }
dealiasing = {}
[domain]
n = 32
periods = 4
[run]
time = 50.0
transient = 10.0
dt = 0.5
seed = 3
snapshots = 2
[output]
csv = "s.csv"
field_npz = "f.npz"
field_png = "f.png"
spectrum_npy = "s2d.npy"
json = "summary.json"
"#;

#[test]
fn shipped_scenes_build() {
    for f in ["models/sh-preonset.toml", "models/sh-patterns.toml"] {
        let job = shaken::registry::build(&SceneFile::read(Path::new(f)).unwrap()).unwrap();
        assert!(job.summary().starts_with("swift-hohenberg"), "{f}");
    }
}

#[test]
fn bad_scenes_name_the_problem() {
    let cases = [
        (
            SMALL.replace("epsilon = -0.1", "epsilon = -0.1\neps = 2"),
            "eps",
        ),
        (
            SMALL.replace("noise = { strength = 0.01 }", "restitution = { e = 0.5 }"),
            "restitution",
        ),
        (
            SMALL.replace("strength = 0.01", "strength = -1.0"),
            "`effects.noise.strength`",
        ),
        (
            SMALL.replace("[params]", "[params]\nform = \"goldman\"\nxi0 = 2.0"),
            "tau0",
        ),
        (
            SMALL.replace("noise = { strength = 0.01 }", ""),
            "initial_amplitude",
        ),
        (SMALL.replace("dt = 0.5", "dt = 0.0"), "dt"),
        (
            SMALL.replace("seed = 3", "seed = 3\nscheme = \"rk4\""),
            "rk4",
        ),
        (SMALL.replace("n = 32", "n = 6"), "`domain.n`"),
    ];
    for (text, key) in cases {
        let err = match scene(&text) {
            Ok(_) => panic!("accepted a scene with bad `{key}`"),
            Err(e) => e.to_string(),
        };
        assert!(
            err.contains(key) && err.contains("test.toml"),
            "error for `{key}`: {err}"
        );
    }
}

#[test]
fn same_seed_same_bytes() {
    let job = scene(SMALL).unwrap();
    let (a, b) = (scratch("sh-a"), scratch("sh-b"));
    for d in [&a, &b] {
        let report = job
            .run(&RunContext {
                out_dir: d.clone(),
                quiet: true,
            })
            .unwrap();
        assert_eq!(report.files.len(), 5);
    }
    for f in ["s.csv", "f.npz", "s2d.npy", "f.png"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let t = Table::read(&a.join("s.csv")).unwrap();
    assert_eq!(t.columns, ["k", "S", "S_err", "S_linear", "mode_density"]);
    assert!(t.rows.iter().all(|r| r[1] > 0.0 && r[2] > 0.0));
    let text = std::fs::read_to_string(a.join("s.csv")).unwrap();
    assert!(text.contains("# seed: 3") && text.contains("# epsilon: -0.1"));
    // NPZ holds 2 snapshots of 32 × 32 plus their times (deflated, so its size
    // says little: read it back).
    let npz = shaken::output::npy::read_npz_f64(&a.join("f.npz")).unwrap();
    let shapes: Vec<(&str, &[usize])> = npz
        .iter()
        .map(|m| (m.name.as_str(), m.shape.as_slice()))
        .collect();
    assert_eq!(shapes, [("field", &[2, 32, 32][..]), ("time", &[2][..])]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 100);
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn spectrum_command_prints_json_and_fit_reads_its_csv() {
    let d = scratch("sh-cli");
    let csv = d.join("s.csv");
    let out = shaken(
        &[
            "sh",
            "spectrum",
            "--epsilon",
            "-0.1",
            "--noise",
            "0.001",
            "--n",
            "64",
            "--periods",
            "16",
            "--time",
            "1200",
            "--dt",
            "1",
            "--seed",
            "5",
            "--csv",
            csv.to_str().unwrap(),
            "--json",
        ],
        &d,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["peak_k", "peak_s", "width", "wall_seconds", "steps"] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    assert_eq!(v["steps"], 1200);
    assert!((v["peak_k"].as_f64().unwrap() - 1.0).abs() < 0.05);
    let fit = shaken(
        &[
            "sh",
            "fit",
            csv.to_str().unwrap(),
            "--json",
            "--png",
            d.join("fit.png").to_str().unwrap(),
        ],
        &d,
    );
    assert!(
        fit.status.success(),
        "{}",
        String::from_utf8_lossy(&fit.stderr)
    );
    let f: serde_json::Value = serde_json::from_slice(&fit.stdout).unwrap();
    let eps = f["epsilon"]["value"].as_f64().unwrap();
    assert!((eps + 0.1).abs() < 0.01, "{f}");
    assert!(d.join("fit.png").exists());
    // Bad input: a negative S is refused with its row named.
    let bad = d.join("bad.csv");
    std::fs::write(&bad, "k,S\n0.5,1\n1.0,-2\n1.5,1\n2.0,0.5\n").unwrap();
    let e = shaken(
        &[
            "sh",
            "fit",
            bad.to_str().unwrap(),
            "--png",
            d.join("x.png").to_str().unwrap(),
        ],
        &d,
    );
    assert!(!e.status.success());
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(msg.contains("row 2") && msg.contains("-2"), "{msg}");
    std::fs::remove_dir_all(d).unwrap();
}
