//! The lattice in the house: every shipped lattice scene loads and passes
//! `scene check`, an effect of another model is refused naming its owner, and
//! the files each observer writes are read back by the crate's own readers
//! (`lattice fit` for the peak tracks, the numeric table reader for the frame
//! log and the sweep table) and agree with what the run reported.

mod common;

use shaken::lattice::fit::{fit_tracks, parse_tracks};
use shaken::output::Table;
use shaken::registry::{MODELS, load};
use shaken::scene::RunContext;
use std::path::Path;

const BASE: &str = r#"
model = "lattice"
lattice = { n = 8, a = 1.0, m = 1.0, f_bz = 0.31830988618379067 }
run = { seed = 5, dt = 0.05, equilibrate = 20.0, duration = 1280.0, sample_every = 20 }
[effects]
langevin = { gamma = 0.05, temperature = 1e-3 }
k2 = { k2 = 0.5 }
[observe]
structure = true
dispersion = true
tracks = true
[output]
frames = "frames.csv"
lindemann_png = "lindemann.png"
dispersion = "dispersion.csv"
png = "dispersion.png"
peaks = "peaks.csv"
"#;

#[test]
fn shipped_lattice_scenes_load_and_pass_scene_check() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("models/") {
        let path = entry.expect("entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if !(name.starts_with("lattice-") && name.ends_with(".toml")) {
            continue;
        }
        let job = load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(job.summary().contains("lattice"), "{name}");
        assert!(!job.outputs().is_empty(), "{name} writes nothing");
        let path = path.to_string_lossy();
        let o = common::shaken(&["scene", "check", &path], &dir);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success() && out.contains(": ok: lattice"),
            "{name}: {out}"
        );
        names.push(name.to_string());
    }
    assert!(names.len() >= 4, "found {names:?}");
}

#[test]
fn an_effect_of_another_model_is_refused_naming_its_owner() {
    let lattice = MODELS
        .iter()
        .find(|m| m.name == "lattice")
        .expect("lattice");
    let mut tried = 0;
    for model in MODELS.iter().filter(|m| m.name != "lattice") {
        for effect in model
            .effects
            .iter()
            .filter(|e| !lattice.effects.contains(e))
        {
            let text = BASE.replace("[effects]", &format!("[effects]\n{effect} = {{ x = 1.0 }}"));
            let err = common::scene(&text).err().expect("accepted").to_string();
            assert!(
                err.contains(&format!("does not have the effect `{effect}`"))
                    && err.contains(&format!("`{}`", model.name))
                    && err.contains("test.toml"),
                "{effect} of {}: {err}",
                model.name
            );
            tried += 1;
        }
    }
    assert!(tried >= 5, "{tried} foreign effects");
}

#[test]
fn each_observer_writes_files_the_crate_reads_back() {
    let out = common::scratch("lattice-house");
    let job = common::scene(BASE).expect("scene");
    let ctx = RunContext {
        out_dir: out.clone(),
        quiet: true,
    };
    let report = job.run(&ctx).expect("run");
    let names: Vec<String> = report
        .files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "frames.csv",
            "lindemann.png",
            "dispersion.csv",
            "dispersion.png",
            "peaks.csv"
        ]
    );
    let frames_expected = (1280.0 / 0.05 / 20.0) as usize;

    // The frame log: one row per frame; its mean Lindemann ratio is the report's.
    let frames = Table::read(&out.join("frames.csv")).expect("frames.csv");
    assert_eq!(frames.rows.len(), frames_expected);
    let col = |name: &str| frames.column(name).unwrap_or_else(|| panic!("{name}"));
    let (t, lindemann, defects) = (col("t"), col("lindemann"), col("defect_fraction"));
    let mean = frames.rows.iter().map(|r| r[lindemann]).sum::<f64>() / frames_expected as f64;
    let reported = format!("Lindemann ratio {mean:.6e}");
    assert!(
        report.lines[0].contains(&reported),
        "{reported}: {:?}",
        report.lines
    );
    assert!(
        (frames.rows[0][t] - 21.0).abs() < 1e-9,
        "first frame at {}",
        frames.rows[0][t]
    );
    assert!(
        frames
            .rows
            .iter()
            .all(|r| (0.0..=1.0).contains(&r[defects]))
    );

    // The peak tracks: `lattice fit` reads them, on the frames' time grid.
    let text = std::fs::read_to_string(out.join("peaks.csv")).expect("peaks.csv");
    let fit = fit_tracks(&parse_tracks(&text).expect("parse")).expect("fit");
    assert_eq!((fit.sites, fit.frames), (64, frames_expected));
    assert!((fit.dt - 1.0).abs() < 1e-9, "frame interval {}", fit.dt);
    // The fit measures displacements from each track's mean position, the run
    // from the ideal sites: the two agree to the sites' small mean offsets.
    assert!(
        (fit.lindemann / mean - 1.0).abs() < 0.05,
        "{} against {mean}",
        fit.lindemann
    );

    // The branch points: one row per measured point, close to the analytic branch.
    let text = std::fs::read_to_string(out.join("dispersion.csv")).expect("dispersion.csv");
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4 * 4, "{text}");
    for r in &rows {
        let (measured, exact): (f64, f64) = (r[3].parse().unwrap(), r[4].parse().unwrap());
        assert!((measured / exact - 1.0).abs() < 0.05, "{r:?}");
    }
    std::fs::remove_dir_all(&out).expect("clean up");
}

#[test]
fn observers_not_asked_for_write_nothing_and_the_sweep_table_reads_back() {
    let out = common::scratch("lattice-house-quiet");
    let text = BASE
        .replace("dispersion = true\n", "")
        .replace("tracks = true\n", "");
    // Their outputs are refused without them (tests/scene_strict.rs) ...
    assert!(common::scene(&text).is_err());
    // ... and without those the run writes only the frame log and its figure.
    let text = text
        .replace("dispersion = \"dispersion.csv\"\n", "")
        .replace("png = \"dispersion.png\"\n", "")
        .replace("peaks = \"peaks.csv\"\n", "");
    let job = common::scene(&text).expect("scene");
    assert_eq!(job.outputs().len(), 2, "{:?}", job.outputs());
    let ctx = RunContext {
        out_dir: out.clone(),
        quiet: true,
    };
    let report = job.run(&ctx).expect("run");
    assert_eq!(report.files.len(), 2, "{:?}", report.files);
    assert!(!out.join("peaks.csv").exists() && !out.join("dispersion.csv").exists());
    assert!(!report.lines.iter().any(|l| l.contains("f_BZ")));

    let melt = r#"
model = "lattice"
job = "melt"
[lattice]
n = 6
a = 1.0
m = 1.0
k1 = 1.0
[effects]
k2 = { k2 = 0.5 }
langevin = { gamma_floor = 0.05, gamma_per_mu = 1.0, noise = 0.02 }
[sweep]
mu = [0.0, 0.5]
[run]
dt = 0.1
equilibrate = 10.0
duration = 40.0
sample_every = 10
seed = 9
[output]
csv = "melt.csv"
"#;
    let report = common::scene(melt).expect("melt").run(&ctx).expect("sweep");
    let table = Table::read(&out.join("melt.csv")).expect("melt.csv");
    assert_eq!(table.rows.len(), 2);
    let mu = table.column("mu").expect("mu");
    assert_eq!((table.rows[0][mu], table.rows[1][mu]), (0.0, 0.5));
    assert_eq!(report.lines.len(), 4, "{:?}", report.lines);
    std::fs::remove_dir_all(&out).expect("clean up");
}
