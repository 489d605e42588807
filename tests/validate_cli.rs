//! `shaken validate` as a user runs it: a verdict per row, the criterion
//! printed, and a non-zero exit on a failure.

mod common;

use common::{scratch, shaken};

#[test]
fn validate_ball_gives_a_verdict_and_the_layers_doubling() {
    let d = scratch("validate-ball");
    let o = shaken(&["validate", "ball"], &d);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(out.matches("PASS").count(), 9, "{out}");
    assert!(out.contains("criterion:") && out.contains("Γ_pd"), "{out}");
    let o = shaken(&["validate", "ball", "--json"], &d);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pd = v["doubling"]["gamma_pd"].as_f64().unwrap();
    // The bundled sweep: the layer doubles below the ball's sqrt(4 + π²).
    assert!(pd > 3.5 && pd < 3.72, "{pd}");
    assert!(
        v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["pass"] == true)
    );
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn validate_figure1_judges_each_panel_and_fails_on_a_wrong_or_missing_one() {
    let d = scratch("validate-fig1");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let case = d.join("ref/cd");
    std::fs::create_dir_all(&case).unwrap();
    for f in ["summary.json", "provenance.json"] {
        std::fs::copy(
            root.join("models/reference/figure1/cd").join(f),
            case.join(f),
        )
        .unwrap();
    }
    let text = std::fs::read_to_string(case.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let run = |v: &serde_json::Value| {
        std::fs::write(case.join("summary.json"), v.to_string()).unwrap();
        shaken(&["validate", "figure1", "--reference", "ref", "--json"], &d)
    };
    // A bundle that measures what the paper shows passes its panel: hexagons at
    // f/2, the law inside the wavelength's resolution.
    v["pattern"]["kind"] = "hexagons".into();
    v["pattern"]["period"] = 2.into();
    v["lambda_over_h_range"] = serde_json::json!([4.5, 5.5]);
    let o = run(&v);
    assert!(!o.status.success(), "six panels are missing here");
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 7);
    let cd = rows.iter().find(|r| r["panel"]["case"] == "cd").unwrap();
    assert_eq!(cd["pass"], true, "{cd}");
    assert!(
        rows.iter()
            .filter(|r| r["panel"]["case"] != "cd")
            .all(|r| r["bundled"] == false && r["pass"] == false)
    );
    // Each wrong measurement fails the panel and says why.
    for (key, value, why) in [
        (
            "kind",
            serde_json::json!("squares"),
            "pattern squares, published hexagons",
        ),
        (
            "period",
            serde_json::json!(4),
            "period 4 cycles, published 2 cycles",
        ),
    ] {
        let mut w = v.clone();
        w["pattern"][key] = value;
        std::fs::write(case.join("summary.json"), w.to_string()).unwrap();
        let o = shaken(&["validate", "figure1", "--reference", "ref"], &d);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(!o.status.success());
        assert!(out.contains(why), "{why}: {out}");
        assert!(out.contains("criterion:"), "{out}");
    }
    let mut w = v.clone();
    w["lambda_over_h_range"] = serde_json::json!([3.8, 4.8]);
    let o = run(&w);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("outside the measured 3.800..4.800"), "{out}");
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn quiet_hides_progress_not_the_files_written() {
    // -q hides progress bars only: every command still says on stderr which
    // files it wrote, validate as `cost` and the run commands do.
    let d = scratch("validate-quiet");
    for args in [
        &["-q", "validate", "onset", "--png", "on.png"][..],
        &["-q", "cost", "lattice", "--png", "cl.png"][..],
    ] {
        let o = shaken(args, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{args:?}: {err}");
        let png = args[args.len() - 1];
        assert!(err.contains(&format!("wrote {png}")), "{args:?}: {err}");
        assert!(d.join(png).exists());
    }
    std::fs::remove_dir_all(d).unwrap();
}
