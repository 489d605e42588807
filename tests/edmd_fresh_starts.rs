//! `shaken edmd fresh-starts`: small fresh starts of two Figure-1 scenes, rough
//! and smooth, pass with the deepest overlap at every collision far below
//! 1e-10 σ; the verdict fails when a criterion cannot be met, and says why.

use std::path::{Path, PathBuf};
use std::process::Command;

fn shaken() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shaken"))
}

fn scenes() -> Vec<PathBuf> {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    ["edmd-bizon-b.toml", "edmd-bizon-h.toml"]
        .iter()
        .map(|s| models.join(s))
        .collect()
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shaken-fresh-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(out: &Path, side: &str, extra: &[&str]) -> std::process::Output {
    shaken()
        .args(["-q", "edmd", "fresh-starts"])
        .args(scenes())
        .args(["--seeds", "2", "--cycles", "1", "--box", side, "--out"])
        .arg(out)
        .args(extra)
        .output()
        .expect("shaken runs")
}

#[test]
fn fresh_starts_pass_with_overlaps_at_rounding_level() {
    let out = out_dir("pass");
    let o = run(&out, "8", &["--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v["pass"], true);
    let runs = v["runs"].as_array().unwrap();
    // Two scenes × rough and smooth × two seeds.
    assert_eq!(runs.len(), 8);
    for r in runs {
        assert_eq!(r["outcome"]["status"], "done", "{r}");
        assert_eq!(r["cycles"], 1);
        let d = r["deepest_overlap"].as_f64().unwrap();
        // Contacts are exact to rounding: far below the 1e-10 σ limit.
        assert!(d < 1e-12, "{r}");
        assert!(r["collisions"].as_u64().unwrap() > 0, "{r}");
    }
    let smooth = runs.iter().filter(|r| r["variant"] == "smooth").count();
    assert_eq!(smooth, 4);
    let csv = std::fs::read_to_string(out.join("fresh-starts.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows.len(), 9, "header and 8 runs");
    assert!(out.join("fresh-starts.png").is_file());
    assert!(out.join("fresh-starts-rate.png").is_file());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_verdict_fails_on_a_stall_and_on_an_overlap_limit_below_contact() {
    // One collision per particle per cycle cannot be met by a falling layer:
    // every run stalls in its first cycle.
    let out = out_dir("stall");
    let o = run(&out, "8", &["--max-rate", "1", "--no-smooth"]);
    assert!(!o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Stall { cycle: 0 }"), "{text}");
    assert!(text.contains("verdict: FAIL"), "{text}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("a run FAILs"));
    // A limit below the touching distance's rounding (a clearance of 0.1 σ
    // at every contact) fails every run.
    let o = run(&out, "8", &["--overlap-limit", "-0.1", "--no-smooth"]);
    assert!(!o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("FAIL edmd-bizon-b scene seed 1: Done"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_options_are_refused_before_any_run() {
    let out = out_dir("bad");
    let o = run(&out, "1", &[]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--box 1: allowed 3 ≤ L ≤ 10000"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!out.join("fresh-starts.csv").exists());
}
