//! The ball's command line and scenes as a user meets them: outputs, JSON, and
//! clear errors that leave earlier results intact.

mod common;

use common::{scratch, shaken};
use std::path::Path;
use std::process::Output;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn bifurcation_writes_csv_with_the_documented_columns_and_figures() {
    let d = scratch("cli-bif");
    let o = shaken(
        &[
            "ball",
            "bifurcation",
            "--gamma-min",
            "2",
            "--gamma-max",
            "5",
            "--steps",
            "40",
            "--impacts",
            "8",
            "--svg",
            "b.svg",
            "-q",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("ball-bifurcation.csv")).unwrap();
    let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(
        header,
        "gamma,sample,flight_periods,takeoff_phase,landing_phase,impact_velocity"
    );
    assert_eq!(
        csv.lines().filter(|l| !l.starts_with('#')).count(),
        1 + 40 * 8
    );
    assert!(
        std::fs::read(d.join("ball-bifurcation.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    assert!(
        std::fs::read_to_string(d.join("b.svg"))
            .unwrap()
            .contains("<svg")
    );
}

#[test]
fn transitions_json_is_sorted_and_named() {
    let d = scratch("cli-tr");
    let o = shaken(
        &[
            "ball",
            "transitions",
            "--gamma-min",
            "3",
            "--gamma-max",
            "4",
            "--grid",
            "50",
            "--json",
            "-q",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let arr = v.as_array().unwrap();
    let gammas: Vec<f64> = arr.iter().map(|t| t["gamma"].as_f64().unwrap()).collect();
    assert!(gammas.windows(2).all(|w| w[0] <= w[1]));
    let kinds: Vec<&str> = arr.iter().map(|t| t["kind"].as_str().unwrap()).collect();
    assert!(
        kinds.contains(&"whole_period_flight") && kinds.contains(&"period_doubling"),
        "{kinds:?}"
    );
}

#[test]
fn bad_values_are_explained() {
    let d = scratch("cli-bad");
    let cases: [(&[&str], &str); 7] = [
        (&["ball", "orbit", "--gamma", "1.0"], "never leaves"),
        // Negative numbers are values, refused by range, not unknown flags.
        (
            &["ball", "orbit", "--gamma", "-3"],
            "allowed a finite gamma > 1",
        ),
        (
            &["ball", "orbit", "--gamma", "3", "--restitution", "-0.5"],
            "0 <= restitution < 1",
        ),
        (
            &["ball", "orbit", "--gamma", "3", "--restitution", "1.2"],
            "0 <= restitution < 1",
        ),
        (&["ball", "orbit", "--gamma", "NaN"], "NaN"),
        (
            &[
                "ball",
                "bifurcation",
                "--gamma-min",
                "5",
                "--gamma-max",
                "3",
            ],
            "gamma_max > gamma_min",
        ),
        (
            &["ball", "transitions", "--restitution", "1"],
            "`restitution` = 1 is out of range: allowed 0 <= restitution < 1",
        ),
    ];
    for (args, needle) in cases {
        let o = shaken(args, &d);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_failed_run_leaves_earlier_output_intact() {
    let d = scratch("cli-keep");
    std::fs::write(d.join("ball-bifurcation.csv"), "earlier result\n").unwrap();
    let o = shaken(&["ball", "bifurcation", "--steps", "1"], &d);
    assert!(!o.status.success());
    assert_eq!(
        std::fs::read_to_string(d.join("ball-bifurcation.csv")).unwrap(),
        "earlier result\n"
    );
}

fn check(scene: &str, d: &Path) -> Output {
    let p = d.join("scene.toml");
    std::fs::write(&p, scene).unwrap();
    shaken(&["scene", "check", p.to_str().unwrap()], d)
}

#[test]
fn scene_errors_name_the_file_the_key_and_what_is_allowed() {
    let d = scratch("cli-scene");
    let base = "model = \"ball\"\njob = \"orbit\"\n[drive]\ngamma = 3.0\n";
    assert!(
        check(base, &d).status.success(),
        "{}",
        stderr(&check(base, &d))
    );

    let o = check(&format!("{base}[run]\ncylces = 3\n"), &d);
    let e = stderr(&o);
    assert!(
        !o.status.success()
            && e.contains("scene.toml")
            && e.contains("cylces")
            && e.contains("impacts"),
        "{e}"
    );

    let o = check(&format!("{base}[effects]\nfriction = {{ mu = 0.5 }}\n"), &d);
    let e = stderr(&o);
    assert!(
        !o.status.success()
            && e.contains("does not have the effect `friction`")
            && e.contains("it is an effect of")
            && e.contains("`edmd`")
            && e.contains("`ball` has `restitution`"),
        "{e}"
    );

    let o = check(&format!("{base}[effects]\nwind = {{ speed = 1 }}\n"), &d);
    assert!(
        stderr(&o).contains("unknown effect `wind`"),
        "{}",
        stderr(&o)
    );

    let o = check(
        &format!("{base}[effects]\nrestitution = {{ e = 1.5 }}\n"),
        &d,
    );
    let e = stderr(&o);
    assert!(
        e.contains("scene.toml")
            && e.contains("`restitution` = 1.5")
            && e.contains("0 <= restitution < 1"),
        "{e}"
    );

    let o = check(
        "model = \"ball\"\njob = \"orbit\"\n[drive]\ngamma = 0.5\n",
        &d,
    );
    assert!(stderr(&o).contains("gamma > 1"), "{}", stderr(&o));

    // The basin scan of an orbit is checked like that of the other jobs.
    let o = check(
        &format!("{base}[run]\nbasins = {{ phases = 0, speeds = 3 }}\n"),
        &d,
    );
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("`phases` = 0") && e.contains("launch phases"),
        "{e}"
    );

    let o = check("model = \"balls\"\n", &d);
    assert!(
        stderr(&o).contains("`model` = \"balls\"") && stderr(&o).contains("`ball`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn shipped_scenes_are_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for entry in std::fs::read_dir(root.join("models")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let o = shaken(&["scene", "check", p.to_str().unwrap()], root);
            assert!(o.status.success(), "{}: {}", p.display(), stderr(&o));
        }
    }
}

#[test]
fn orbit_scene_runs_and_reports_the_attractor() {
    let d = scratch("cli-orbit");
    let scene = "model = \"ball\"\njob = \"orbit\"\n[drive]\ngamma = 3.5\n[output]\npng = \"o.png\"\ncsv = \"o.csv\"\n";
    std::fs::write(d.join("o.toml"), scene).unwrap();
    let o = shaken(&["run", "o.toml", "-q"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("P1 (1 flight)") && out.contains("rest on plate: no"),
        "{out}"
    );
    assert!(d.join("o.png").exists() && d.join("o.csv").exists());
}

#[test]
fn transitions_and_orbits_at_finite_restitution() {
    let d = scratch("cli-e");
    let args = [
        "ball",
        "transitions",
        "--restitution",
        "0.5",
        "--gamma-min",
        "1.02",
        "--gamma-max",
        "1.56",
        "--grid",
        "40",
        "--basins",
        "--json",
        "-q",
    ];
    let o = shaken(&args, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let kinds: Vec<&str> = v["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["kind"].as_str().unwrap())
        .collect();
    assert!(
        kinds.contains(&"window_start") && kinds.contains(&"period_doubling"),
        "{kinds:?}"
    );
    let ranges = v["coexistence"].as_array().unwrap();
    assert!(
        ranges.iter().any(|r| r["attractors"]
            .as_array()
            .unwrap()
            .iter()
            .any(|a| a[0] == "P1 (1 flight)")),
        "{ranges:?}"
    );

    let o = shaken(
        &[
            "ball",
            "orbit",
            "--gamma",
            "1.3",
            "--restitution",
            "0.5",
            "--png",
            "o.png",
            "-q",
        ],
        &d,
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && out.contains("P1 chatter") && out.contains("multipliers: 0"),
        "{out}{}",
        stderr(&o)
    );
}

#[test]
fn map_writes_its_csv_and_figure() {
    let d = scratch("cli-map");
    let o = shaken(
        &[
            "ball",
            "map",
            "--gamma-min",
            "1.2",
            "--gamma-max",
            "4",
            "--gamma-steps",
            "8",
            "--e-min",
            "0",
            "--e-max",
            "0.6",
            "--e-steps",
            "3",
            "-q",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("ball-map.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(
        rows[0],
        "gamma,restitution,attractor,flights,period_cycles,rests"
    );
    assert_eq!(rows.len(), 1 + 8 * 3);
    assert!(rows.iter().any(|r| r.contains("P1 rest (1 flight)")));
    assert!(rows.iter().any(|r| r.contains("P1 chatter")));
    assert!(
        std::fs::read(d.join("ball-map.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    let o = shaken(&["ball", "map", "--e-max", "1"], &d);
    assert!(
        !o.status.success() && stderr(&o).contains("e_max") && stderr(&o).contains("< 1"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn bifurcation_with_basins_tags_coexisting_attractors() {
    let d = scratch("cli-bif-basins");
    let o = shaken(
        &[
            "ball",
            "bifurcation",
            "--gamma-min",
            "1.25",
            "--gamma-max",
            "1.45",
            "--steps",
            "5",
            "--impacts",
            "4",
            "--restitution",
            "0.5",
            "--basins",
            "-q",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("ball-bifurcation.csv")).unwrap();
    let mut rows = csv.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        rows.next().unwrap(),
        "gamma,sample,flight_periods,takeoff_phase,landing_phase,impact_velocity,attractor,basin_fraction"
    );
    // The complete chattering (largest basin) and the period-1 bouncing orbit,
    // whose flights last exactly one period, at every Γ.
    let second: Vec<Vec<f64>> = rows
        .map(|r| {
            r.split(',')
                .map(|x| x.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        .filter(|v| v[6] == 1.0)
        .collect();
    assert_eq!(second.len(), 5 * 4, "{csv}");
    assert!(
        second
            .iter()
            .all(|v| (v[2] - 1.0).abs() < 1e-9 && v[7] < 0.5)
    );
}
