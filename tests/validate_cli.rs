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
    let bundled =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/reference/figure1/a");
    let case = d.join("ref/a");
    std::fs::create_dir_all(&case).unwrap();
    for f in ["summary.json", "provenance.json"] {
        std::fs::copy(bundled.join(f), case.join(f)).unwrap();
    }
    let o = shaken(&["validate", "figure1", "--reference", "ref", "--json"], &d);
    assert!(!o.status.success(), "six panels are missing here");
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 7);
    assert_eq!(rows[0]["panel"]["case"], "a");
    assert_eq!(rows[0]["pass"], true, "{}", rows[0]);
    assert!(
        rows[1..]
            .iter()
            .all(|r| r["bundled"] == false && r["pass"] == false)
    );
    // The same bundle claiming stripes fails panel a, and says why.
    let text = std::fs::read_to_string(case.join("summary.json")).unwrap();
    std::fs::write(
        case.join("summary.json"),
        text.replace("\"squares\"", "\"stripes\""),
    )
    .unwrap();
    let o = shaken(&["validate", "figure1", "--reference", "ref"], &d);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success());
    assert!(
        out.contains("FAIL: pattern stripes, published squares"),
        "{out}"
    );
    assert!(out.contains("criterion:"), "{out}");
    std::fs::remove_dir_all(d).unwrap();
}
