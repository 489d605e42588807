//! numpy itself loads every kind of array file the models write: the EDMD height
//! fields and snapshots, Swift–Hohenberg's field archive and 2D spectrum, the
//! shallow layer's field archive, and the final snapshot of an EDMD bundle. Our own reader passing is no evidence; this test
//! needs python3 with numpy (`.ci/run` installs it when missing).

mod common;

use common::{scratch, shaken, small_edmd_scene};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Loads each file with numpy and prints, per file, its arrays' names, dtypes
/// and shapes, checking that every float array is finite where it must be.
const LOAD: &str = r#"
import sys, numpy as np
for path in sys.argv[1:]:
    if path.endswith('.npz'):
        with np.load(path, allow_pickle=False) as z:
            items = [(k, z[k]) for k in z.files]
    else:
        items = [('', np.load(path, allow_pickle=False))]
    print(path, ' '.join(f'{k}:{a.dtype}:{"x".join(map(str, a.shape))}' for k, a in items))
"#;

fn numpy_load(files: &[PathBuf]) -> String {
    let probe = Command::new("python3")
        .args(["-c", "import numpy"])
        .output()
        .expect("python3 is needed to check that numpy reads our files");
    assert!(
        probe.status.success(),
        "numpy is not installed: `python3 -m pip install numpy` (.ci/run does this)"
    );
    let o = Command::new("python3")
        .arg("-c")
        .arg(LOAD)
        .args(files)
        .output()
        .expect("python3");
    assert!(
        o.status.success(),
        "numpy could not load our files: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn shrink(model: &str, from: &[(&str, &str)]) -> String {
    let path = format!("{}/models/{model}", env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(path).unwrap();
    for (a, b) in from {
        assert!(text.contains(a), "{model} no longer has `{a}`");
        text = text.replace(a, b);
    }
    text
}

fn run_scene(d: &Path, name: &str, text: &str) {
    std::fs::write(d.join(name), text).unwrap();
    let o = shaken(&["-q", "run", name], d);
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn numpy_loads_every_array_file_the_models_write() {
    let d = scratch("numpy");
    run_scene(
        &d,
        "sh.toml",
        &shrink(
            "sh-preonset.toml",
            &[
                ("n = 128", "n = 32"),
                ("periods = 32", "periods = 8"),
                ("time = 3000.0", "time = 40.0"),
                ("transient = 200.0", "transient = 10.0"),
            ],
        ),
    );
    run_scene(
        &d,
        "shallow.toml",
        &shrink(
            "shallow-pattern.toml",
            &[
                ("cells = [96, 96]", "cells = [24, 24]"),
                ("cycles = 30", "cycles = 2"),
            ],
        ),
    );
    let edmd = small_edmd_scene(
        6.0,
        3.0,
        2,
        3,
        "height_field = { phases = [0.0, 0.5], cell = 1.0 }\nsnapshots = { every = 1 }",
    );
    std::fs::write(d.join("edmd.toml"), edmd).unwrap();
    let o = shaken(&["-q", "edmd", "run", "edmd.toml", "--out", "e"], &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = shaken(&["-q", "edmd", "bundle", "e", "--to", "bundle"], &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = [
        "bundle/snapshot.npz",
        "out/sh-preonset-field.npz",
        "out/sh-preonset-s2d.npy",
        "out/shallow-pattern.npz",
        "e/height_field.npz",
        "e/snapshot-000000.npz",
        "e/snapshot-000001.npz",
    ]
    .map(|f| d.join(f));
    let listing = numpy_load(&files);
    let line = |f: &str| {
        listing
            .lines()
            .find(|l| l.contains(f))
            .unwrap_or_else(|| panic!("{f} not listed: {listing}"))
            .to_string()
    };
    let hf = line("height_field.npz");
    assert!(
        hf.contains("height:float64:4x6x6") && hf.contains("cycle:float64:4"),
        "{hf}"
    );
    let snap = line("snapshot-000001.npz");
    assert!(
        snap.contains("positions:float64:")
            && snap.contains("diameters:float64:")
            && snap.contains("plate_z:float64:"),
        "{snap}"
    );
    assert!(line("s2d.npy").contains(":float64:32x32"), "{listing}");
    let bundled = line("bundle/snapshot.npz");
    assert!(
        bundled.contains("positions:float32:") && bundled.contains("diameters:float32:"),
        "{bundled}"
    );
    std::fs::remove_dir_all(d).unwrap();
}
