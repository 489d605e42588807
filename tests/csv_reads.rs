//! Every CSV the command line writes loads in pandas as the table it claims to
//! be: `pandas.read_csv(path, comment='#')` gives the documented columns, a
//! plain row index (no field spilled into an extra column) and the text fields
//! whole, commas and all.
//!
//! The check is pandas itself, not our own reader. CI installs it (`.ci/run`);
//! without it the test fails and says how to install it.

mod common;

use common::{scratch, shaken};
use std::path::Path;
use std::process::Command;

/// Loads each CSV with pandas; per file: columns, row count, whether the index
/// is the plain `RangeIndex`, the first field of the first row, or the error.
const LOAD: &str = r##"
import json, sys, warnings
warnings.simplefilter("error")
import pandas
out = {}
for p in sys.argv[1:]:
    try:
        df = pandas.read_csv(p, comment="#")
        out[p] = {
            "columns": [str(c) for c in df.columns],
            "rows": len(df),
            "plain_index": isinstance(df.index, pandas.RangeIndex),
            "first": str(df.iloc[0, 0]) if len(df) else "",
        }
    except Exception as e:
        out[p] = {"error": f"{type(e).__name__}: {e}"}
print(json.dumps(out))
"##;

fn run_ok(args: &[&str], dir: &Path) {
    let o = shaken(args, dir);
    assert!(
        o.status.success(),
        "shaken {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn require_pandas() {
    let ok = Command::new("python3")
        .args(["-c", "import numpy, pandas"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "this test loads the CSVs with pandas, which python3 cannot import: pip install pandas numpy"
    );
}

#[test]
fn every_cli_csv_loads_in_pandas_with_its_columns() {
    require_pandas();
    let d = scratch("csv-reads");
    let seed = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/lattice-seed.toml");
    let seed = seed.to_str().expect("UTF-8 path");
    run_ok(
        &[
            "ball",
            "orbit",
            "--gamma",
            "3.5",
            "--csv",
            "orbit.csv",
            "--png",
            "orbit.png",
        ],
        &d,
    );
    run_ok(
        &[
            "-q",
            "ball",
            "bifurcation",
            "--gamma-min",
            "2",
            "--gamma-max",
            "5",
            "--steps",
            "20",
            "--impacts",
            "4",
            "--csv",
            "bif.csv",
            "--png",
            "bif.png",
        ],
        &d,
    );
    run_ok(
        &[
            "-q",
            "sh",
            "spectrum",
            "--epsilon",
            "-0.1",
            "--noise",
            "0.01",
            "--n",
            "32",
            "--periods",
            "8",
            "--time",
            "100",
            "--csv",
            "sh.csv",
        ],
        &d,
    );
    run_ok(&["-q", "lattice", "run", seed, "--out", "lattice"], &d);
    run_ok(&["lattice", "dispersion", "--csv", "ldisp.csv"], &d);
    run_ok(
        &[
            "shallow",
            "neutral",
            "--points",
            "20",
            "--csv",
            "neutral.csv",
        ],
        &d,
    );
    run_ok(
        &[
            "-q", "cost", "lattice", "--png", "cost.png", "--csv", "cost.csv",
        ],
        &d,
    );

    let expected: &[(&str, &[&str])] = &[
        ("orbit.csv", &["time_cycles", "ball_z", "plate_z"]),
        (
            "bif.csv",
            &[
                "gamma",
                "sample",
                "flight_periods",
                "takeoff_phase",
                "landing_phase",
                "impact_velocity",
            ],
        ),
        ("sh.csv", &["k", "S", "S_err", "S_linear", "mode_density"]),
        (
            "lattice/frames.csv",
            &[
                "t",
                "lindemann",
                "kinetic_temperature",
                "energy",
                "defect_fraction",
                "bragg",
                "ring",
            ],
        ),
        (
            "lattice/dispersion.csv",
            &["direction", "branch", "k", "f_measured", "f_analytic"],
        ),
        ("lattice/peaks.csv", &["time", "id", "x", "y"]),
        (
            "ldisp.csv",
            &["direction", "k", "f_transverse", "f_longitudinal"],
        ),
        (
            "neutral.csv",
            &["k", "lambda_over_h", "gamma_c", "subharmonic"],
        ),
        ("cost.csv", &["curve", "setting", "error", "seconds"]),
    ];
    let o = Command::new("python3")
        .arg("-c")
        .arg(LOAD)
        .args(expected.iter().map(|(f, _)| *f))
        .current_dir(&d)
        .output()
        .expect("run python3");
    assert!(
        o.status.success(),
        "python3: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let loaded: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("JSON from the loader");
    for (file, columns) in expected {
        let r = &loaded[*file];
        assert!(
            r["error"].is_null(),
            "{file}: pandas failed: {}",
            r["error"]
        );
        let got: Vec<&str> = r["columns"]
            .as_array()
            .expect("columns")
            .iter()
            .filter_map(|c| c.as_str())
            .collect();
        assert_eq!(&got, columns, "{file}: columns as pandas reads them");
        assert_eq!(
            r["plain_index"], true,
            "{file}: rows wider than the header (pandas made an index of the extra field)"
        );
        assert!(r["rows"].as_u64().is_some_and(|n| n > 0), "{file}: no rows");
    }
    // The cost table's curve names hold commas; each must come back whole.
    assert_eq!(
        loaded["cost.csv"]["first"],
        "verlet: trajectory, anharmonic"
    );
    std::fs::remove_dir_all(&d).unwrap();
}
