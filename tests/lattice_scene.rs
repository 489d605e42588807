//! Lattice scenes: bad ones fail naming the key, and a run writes peak tracks
//! that `lattice fit` reads back (the shipped scenes are loaded in
//! `lattice_house.rs`).

mod common;

use shaken::lattice::fit::{fit_tracks, parse_tracks};
use shaken::scene::RunContext;

fn scene(text: &str) -> Result<Box<dyn shaken::scene::Job>, String> {
    common::scene(text).map_err(|e| e.to_string())
}

const BASE: &str = r#"
model = "lattice"
[lattice]
n = 8
a = 1.0
m = 1.0
k1 = 1.0
[effects]
k2 = { k2 = 0.5 }
langevin = { gamma = 0.02, temperature = 1e-3 }
[run]
dt = 0.05
duration = 1280.0
sample_every = 20
seed = 3
[observe]
tracks = true
dispersion = true
[output]
peaks = "peaks.csv"
dispersion = "dispersion.csv"
"#;

#[test]
fn bad_scenes_name_the_problem() {
    assert!(scene(BASE).is_ok());
    let cases = [
        (BASE.replace("dt = 0.05", "dt = 2.0"), "run.dt"),
        (BASE.replace("n = 8", "n = 1"), "lattice.n"),
        (
            BASE.replace("k1 = 1.0", "k1 = 1.0\nf_bz = 0.3"),
            "exactly one of `k1` and `f_bz`",
        ),
        (
            BASE.replace("seed = 3", "seed = 3\nsteps = 4"),
            "unknown field `steps`",
        ),
        (
            BASE.replace("[effects]", "[effects]\nrestitution = { e = 0.5 }"),
            "restitution",
        ),
        (
            BASE.replace("[effects]", "[effects]\nfriction = { mu = 0.5 }"),
            "friction",
        ),
        (
            BASE.replace("temperature = 1e-3", "temperature = -1.0"),
            "langevin.temperature",
        ),
        (
            BASE.replace("gamma = 0.02, temperature = 1e-3", "gamma = 0.02"),
            "both `gamma` and `temperature`",
        ),
        (BASE.replace("k2 = 0.5", "k2 = nan"), "lattice.k2"),
        (
            BASE.replace(
                "[effects]",
                "[effects]\nmodulation = { amplitude = 1.5, frequency = 1.0 }",
            ),
            "modulation.amplitude",
        ),
        (
            BASE.replace("model = \"lattice\"", "model = \"lattice\"\njob = \"melt\""),
            "job = \"melt\"",
        ),
    ];
    for (text, needle) in cases {
        let err = scene(&text)
            .err()
            .unwrap_or_else(|| panic!("accepted: {needle}"));
        assert!(
            err.contains(needle) && err.contains("test.toml"),
            "{needle}: {err}"
        );
    }
}

#[test]
fn run_writes_tracks_that_fit_reads() {
    let job = scene(BASE).expect("scene");
    let out = common::scratch("lattice-scene");
    let report = job
        .run(&RunContext {
            out_dir: out.clone(),
            quiet: true,
        })
        .expect("run");
    assert!(
        report.lines.iter().any(|l| l.contains("f_BZ fitted")),
        "{:?}",
        report.lines
    );
    let text = std::fs::read_to_string(out.join("peaks.csv")).expect("peaks.csv");
    assert!(text.starts_with("# "), "provenance header");
    let fit = fit_tracks(&parse_tracks(&text).expect("parse")).expect("fit");
    let f_bz = 1.0 / std::f64::consts::PI;
    assert!((fit.f_bz / f_bz - 1.0).abs() < 0.02, "{}", fit.f_bz);
    assert!((fit.lattice_constant - 1.0).abs() < 1e-3);
    assert!(out.join("dispersion.csv").exists());
    std::fs::remove_dir_all(&out).expect("clean up");
}

#[test]
fn negative_spring_constants_are_read_as_numbers_and_refused() {
    // `--k1 -1` is a value, not an unknown flag: the error is the range.
    let d = common::scratch("lattice-negative");
    for (args, needle) in [
        (
            ["--k1", "-1"],
            "`lattice.k1` = -1 is out of range: allowed > 0",
        ),
        (
            ["--k2", "-0.1"],
            "`lattice.k2` = -0.1 is out of range: allowed >= 0",
        ),
    ] {
        let mut all = vec!["lattice", "dispersion"];
        all.extend(args);
        let o = common::shaken(&all, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
    }
    std::fs::remove_dir_all(&d).expect("clean up");
}
