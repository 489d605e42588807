//! `--json` means the same on every command that prints numbers: the result
//! as JSON on stdout instead of the text (a command that runs a job, its
//! summary numbers as one object in the order the job reports them), the
//! "wrote" lines still on stderr.

mod common;

use serde_json::Value;
use std::path::Path;

/// Runs `args` in `dir`, checks success, and parses stdout as one JSON value.
fn json(args: &[&str], dir: &Path) -> (String, Value) {
    let o = common::shaken(args, dir);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let v = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"));
    (out, v)
}

/// The keys of the first JSON object in `text`, in the order written.
fn key_order(text: &str, keys: &[&str]) -> Vec<usize> {
    keys.iter()
        .map(|k| {
            text.find(&format!("\"{k}\""))
                .unwrap_or_else(|| panic!("no {k} in {text}"))
        })
        .collect()
}

fn increasing(v: &[usize]) -> bool {
    v.windows(2).all(|w| w[0] < w[1])
}

#[test]
fn commands_that_print_numbers_print_them_as_json() {
    let d = common::scratch("cli-json");

    // A job's numbers, in the order the orbit reports them.
    let (text, v) = json(
        &[
            "ball", "orbit", "--gamma", "3.5", "--json", "--png", "o.png",
        ],
        &d,
    );
    assert_eq!(v["period_cycles"], 1.0);
    assert!((v["multiplier_modulus"].as_f64().unwrap() - 0.542853).abs() < 1e-6);
    let order = key_order(
        &text,
        &[
            "periodic",
            "period_cycles",
            "flights",
            "rests",
            "multiplier_modulus",
        ],
    );
    assert!(increasing(&order), "{text}");
    assert!(d.join("o.png").exists());

    // The analytic branches: f_BZ and the points of both directions.
    let (_, v) = json(
        &[
            "lattice",
            "dispersion",
            "--k1",
            "1",
            "--k2",
            "0.5",
            "--points",
            "5",
            "--json",
        ],
        &d,
    );
    let f_bz = 1.0 / std::f64::consts::PI;
    assert!((v["f_bz"].as_f64().unwrap() - f_bz).abs() < 1e-12);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 10);
    let edge = &points[9];
    assert_eq!(edge["direction"], "11");
    assert!(
        (edge["f_t"].as_f64().unwrap() - f_bz).abs() < 1e-12,
        "{edge}"
    );

    // The neutral curve: its minimum, as the scene's run reports it, and the points.
    let (text, v) = json(&["shallow", "neutral", "--points", "8", "--json"], &d);
    assert_eq!(v["curve"].as_array().unwrap().len(), 8);
    let gamma_c = v["gamma_c"].as_f64().unwrap();
    assert!(gamma_c > 1.0 && gamma_c < 5.0, "{text}");
    assert!(increasing(&key_order(
        &text,
        &["gamma_c", "lambda_c_over_h", "curve"]
    )));

    // A scene's run, as `shaken run --json` prints it.
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/shallow-neutral.toml");
    let (_, v) = json(
        &[
            "shallow",
            "run",
            scene.to_str().unwrap(),
            "--set",
            "run.points=8",
            "--out",
            d.to_str().unwrap(),
            "--json",
        ],
        &d,
    );
    assert!(
        v["scene"]
            .as_str()
            .unwrap()
            .contains("shallow-neutral.toml")
    );
    assert_eq!(v["numbers"]["gamma_c"].as_f64().unwrap(), gamma_c);
    std::fs::remove_dir_all(&d).unwrap();
}
