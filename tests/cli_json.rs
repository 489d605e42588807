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

#[test]
fn scene_check_validate_and_a_summary_struct_keep_the_order_of_their_numbers() {
    let d = common::scratch("cli-json-order");
    let model = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models")
            .join(name)
            .to_string_lossy()
            .into_owned()
    };

    // `scene check --json`: the effective scene's numbers in the file's order
    // ([params] before [effects], [domain] and [run]; epsilon, k0, g3 as
    // written), an override in place; the summary goes to stderr.
    let sh = model("sh-preonset.toml");
    let o = common::shaken(
        &["scene", "check", &sh, "--set", "params.k0=0.8", "--json"],
        &d,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let v: Value = serde_json::from_str(&text).expect(&text);
    assert_eq!(v["model"], "swift-hohenberg");
    assert_eq!(v["numbers"]["params.k0"], 0.8);
    assert_eq!(v["numbers"]["domain.n"], 128.0);
    assert!(
        v["scene"]
            .as_str()
            .unwrap()
            .ends_with("--set params.k0=0.8")
    );
    assert!(
        increasing(&key_order(
            &text,
            &[
                "params.epsilon",
                "params.k0",
                "params.g3",
                "effects.noise.strength",
                "domain.n",
                "run.time",
                "run.dt",
            ]
        )),
        "{text}"
    );
    assert!(!String::from_utf8_lossy(&o.stderr).is_empty(), "no summary");

    // A Swift–Hohenberg run's numbers in the order of its summary's fields
    // (alphabetically, samples would come before steps and linear_* before peak_*).
    let (text, _) = json(
        &[
            "sh",
            "run",
            &sh,
            "--set",
            "domain.n=16",
            "--set",
            "domain.periods=4",
            "--set",
            "run.time=20.0",
            "--set",
            "run.transient=5.0",
            "--out",
            d.to_str().unwrap(),
            "--json",
        ],
        &d,
    );
    assert!(
        increasing(&key_order(
            &text,
            &[
                "peak_k",
                "peak_s",
                "linear_peak_s",
                "rms",
                "steps",
                "samples",
                "wall_seconds"
            ]
        )),
        "{text}"
    );

    // Bare `validate --json`: one object, each validation's pass first and its
    // numbers after, in the order of the text lines, with the verdicts of the text.
    let o = common::shaken(&["validate", "--json"], &d);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let v: Value = serde_json::from_str(&text).expect(&text);
    let names = ["ball", "figure1", "onset", "shallow", "lattice", "sh"];
    let passes: Vec<String> = names.iter().map(|n| format!("{n}.pass")).collect();
    let passes: Vec<&str> = passes.iter().map(String::as_str).collect();
    assert!(increasing(&key_order(&text, &passes)), "{text}");
    assert!(increasing(&key_order(
        &text,
        &["ball.pass", "ball.rows", "figure1.pass"]
    )));
    assert!(v["ball.rows"].as_f64().unwrap() >= 1.0);
    let lines = common::shaken(&["validate"], &d);
    assert_eq!(o.status.code(), lines.status.code());
    for (line, name) in String::from_utf8_lossy(&lines.stdout).lines().zip(names) {
        let pass = line.split_whitespace().nth(1) == Some("PASS");
        assert!(line.starts_with(name), "{line}");
        assert_eq!(
            v[format!("{name}.pass")],
            f64::from(u8::from(pass)),
            "{line}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}
