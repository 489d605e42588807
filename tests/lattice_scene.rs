//! Lattice scenes: bad ones fail naming the key, a run writes peak tracks
//! that `lattice fit` reads back, and a scene's time unit names the axes of
//! its figures and the headers of its CSV files (the shipped scenes are
//! loaded in `lattice_house.rs`).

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
        (
            BASE.replace("seed = 3", "seed = 3\ntime_unit = \"sec\""),
            "unknown variant `sec`, expected `s` or `ms`",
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

/// Whether an SVG figure has the text `text` (its backend writes each text on
/// a line of its own).
fn label(svg: &str, text: &str) -> bool {
    svg.lines().any(|l| l.trim() == text)
}

#[test]
fn a_time_unit_names_the_axes_and_the_headers() {
    // A short run with the Lindemann figure as SVG, whose text holds its labels.
    let short = BASE
        .replace("duration = 1280.0", "duration = 40.0")
        .replace("[observe]\ntracks = true\n", "[observe]\n")
        .replace("peaks = \"peaks.csv\"\n", "")
        + "frames = \"frames.csv\"\nlindemann_png = \"lindemann.svg\"\npng = \"dispersion.svg\"\n";
    let run = |text: &str, name: &str| {
        let out = common::scratch(name);
        scene(text)
            .expect("scene")
            .run(&RunContext {
                out_dir: out.clone(),
                quiet: true,
            })
            .expect("run");
        let read = |f: &str| std::fs::read_to_string(out.join(f)).expect(f);
        let files = [
            read("lindemann.svg"),
            read("dispersion.svg"),
            read("frames.csv"),
            read("dispersion.csv"),
        ];
        std::fs::remove_dir_all(&out).expect("clean up");
        files
    };
    let [lindemann, dispersion, frames, branches] = run(
        &short.replace("seed = 3", "seed = 3\ntime_unit = \"s\""),
        "lattice-seconds",
    );
    assert!(label(&lindemann, "t (s)"), "the time axis in s");
    assert!(label(&dispersion, "f (Hz)"), "the frequency axis in Hz");
    for csv in [&frames, &branches] {
        assert!(
            csv.lines()
                .any(|l| l == "# time_unit: s (t in s, frequencies in Hz)"),
            "{csv}"
        );
    }
    let [lindemann, dispersion, frames, _] = run(&short, "lattice-no-unit");
    assert!(
        lindemann
            .lines()
            .any(|l| l.trim().starts_with("t (the scene"))
    );
    assert!(label(&dispersion, "f (cycles per time unit)"));
    assert!(!label(&dispersion, "f (Hz)"));
    assert!(!frames.contains("time_unit"));
    // A melt sweep draws no time axis: the key is refused there.
    let melt = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/lattice-melt.toml"),
    )
    .unwrap();
    let err = scene(&melt.replace("[run]", "[run]\ntime_unit = \"s\""))
        .err()
        .expect("melt with a time unit");
    assert!(err.contains("`run.time_unit`"), "{err}");
}
