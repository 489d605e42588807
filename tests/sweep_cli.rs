//! `shaken sweep`: a small local sweep of ball orbits writes its manifest and
//! a summary that pandas reads, its columns the swept values in `--over`
//! order and then the numbers in the order the runs report them; a stopped
//! sweep goes on where it stopped, an EDMD point killed mid-run resuming
//! from its checkpoint to the state of an uninterrupted run; the Slurm
//! script has one task per point; `--point` and `--collect` merge.

mod common;

use common::{scratch, shaken};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn orbit() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models/ball-orbit.toml")
        .to_string_lossy()
        .into_owned()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Rows of a CSV (comment lines skipped) as fields.
fn rows(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .has_headers(false)
        .from_path(path)
        .unwrap();
    r.records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect()
}

fn column(table: &[Vec<String>], name: &str) -> Vec<String> {
    let i = table[0]
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no {name}"));
    table[1..].iter().map(|r| r[i].clone()).collect()
}

/// A three-point sweep over Γ into `dir`, with `extra` arguments.
fn sweep(dir: &Path, extra: &[&str]) -> Output {
    let (scene, out) = (orbit(), dir.to_str().unwrap().to_string());
    let mut args = vec![
        "-q",
        "sweep",
        &scene,
        "--over",
        "drive.gamma=4.2:4.8:0.3",
        "--set",
        "run.impacts=2",
        "--jobs",
        "2",
        "--out",
        &out,
    ];
    args.extend(extra);
    shaken(&args, dir.parent().unwrap())
}

#[test]
fn a_local_sweep_writes_the_manifest_and_a_summary_pandas_reads() {
    let d = scratch("sweep-local").join("s");
    let _ = std::fs::remove_dir_all(&d);
    let stdout = ok(&sweep(&d, &[]));
    assert!(
        stdout.contains("3 points, 0 done before and skipped; now 3 done"),
        "{stdout}"
    );
    for name in ["gamma=4.2", "gamma=4.5", "gamma=4.8"] {
        assert!(
            d.join(name).join("figures/ball-orbit.png").exists(),
            "{name}"
        );
    }
    let m = rows(&d.join("manifest.csv"));
    assert_eq!(
        m[0],
        [
            "point",
            "dir",
            "drive.gamma",
            "status",
            "exit_code",
            "wall_seconds"
        ]
    );
    assert_eq!(column(&m, "status"), ["done"; 3]);
    assert_eq!(column(&m, "exit_code"), ["0"; 3]);
    let s = rows(&d.join("summary.csv"));
    // The orbit reports periodic, period_cycles, flights, rests, multiplier_modulus.
    assert_eq!(
        s[0],
        [
            "drive.gamma",
            "status",
            "periodic",
            "period_cycles",
            "flights",
            "rests",
            "multiplier_modulus"
        ]
    );
    assert_eq!(column(&s, "drive.gamma"), ["4.2", "4.5", "4.8"]);
    assert_eq!(column(&s, "flights"), ["2", "2", "1"]);

    let load = "import pandas, sys\n\
        df = pandas.read_csv(sys.argv[1], comment='#')\n\
        print(len(df), list(df.columns)[:2], list(df['flights']))";
    let py = Command::new("python3")
        .args(["-c", load])
        .arg(d.join("summary.csv"))
        .output()
        .expect("python3 (CI installs pandas: .ci/run)");
    assert_eq!(ok(&py).trim(), "3 ['drive.gamma', 'status'] [2, 2, 1]");

    // Other arguments for the same directory are refused.
    let o = shaken(
        &[
            "sweep",
            &orbit(),
            "--over",
            "drive.gamma=4.2,4.5",
            "--out",
            d.to_str().unwrap(),
        ],
        &d,
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("holds a sweep with other arguments"),
        "{e}"
    );
}

#[test]
fn a_stopped_sweep_skips_its_finished_points_and_completes() {
    let d = scratch("sweep-resume").join("s");
    let _ = std::fs::remove_dir_all(&d);
    ok(&sweep(&d, &[]));
    // As `kill -9` leaves it: one point running, one never started.
    std::fs::write(
        d.join("gamma=4.5/status.json"),
        "{\"status\":\"running\",\"exit_code\":null,\"wall_seconds\":null}",
    )
    .unwrap();
    std::fs::remove_dir_all(d.join("gamma=4.8")).unwrap();
    std::fs::write(d.join("gamma=4.2/marker"), "kept").unwrap();
    let stdout = ok(&sweep(&d, &[]));
    assert!(
        stdout.contains("3 points, 1 done before and skipped; now 3 done"),
        "{stdout}"
    );
    assert!(
        d.join("gamma=4.2/marker").exists(),
        "a finished point was run again"
    );
    assert!(d.join("gamma=4.8/summary.json").exists());
    assert_eq!(
        column(&rows(&d.join("manifest.csv")), "status"),
        ["done"; 3]
    );
}

/// A checkpoint after every cycle (0.1 ms of wall time between checkpoints).
const EVERY_CYCLE: &str = "0.0000017";

#[test]
fn an_edmd_point_killed_mid_run_resumes_to_the_uninterrupted_state() {
    const CYCLES: u64 = 60;
    let d = scratch("sweep-edmd");
    let scene = d.join("edmd.toml");
    let text = common::small_edmd_scene(8.0, 4.0, CYCLES, 5, "flight = { bins = 100 }");
    std::fs::write(&scene, text).unwrap();
    let sweep = |out: &str| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_shaken"));
        c.args(["-q", "sweep"])
            .arg(&scene)
            .args(["--over", "drive.gamma=3.0", "--jobs", "1"])
            .args(["--checkpoint", EVERY_CYCLE, "--out", out])
            .current_dir(&d);
        c
    };
    let _ = std::fs::remove_dir_all(d.join("full"));
    let _ = std::fs::remove_dir_all(d.join("cut"));
    ok(&sweep("full").output().unwrap());
    let full = std::fs::read(d.join("full/gamma=3/state.bin")).unwrap();

    // Kill the sweep (its run dies with it) once the point has checkpointed
    // a few cycles and before it ends.
    let point = d.join("cut/gamma=3");
    let mut child = sweep("cut")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let clock = Instant::now();
    loop {
        let at = shaken::edmd::run_dir::next_cycle(&point).unwrap_or(0);
        if (3..CYCLES / 2).contains(&at) {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it could be killed mid-run (cycle {at})"
        );
        assert!(clock.elapsed() < Duration::from_secs(120), "no checkpoint");
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let at = shaken::edmd::run_dir::next_cycle(&point).unwrap();
    assert!(at < CYCLES, "killed at cycle {at}");
    let status = std::fs::read_to_string(point.join("status.json")).unwrap();
    assert!(status.contains("running"), "{status}");

    // Run again: the point goes on from its checkpoint.
    let stdout = ok(&sweep("cut").output().unwrap());
    assert!(
        stdout.contains("1 points, 0 done before and skipped; now 1 done"),
        "{stdout}"
    );
    let resumed: Vec<String> = std::fs::read_dir(&point)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("run-from-"))
        .collect();
    assert!(
        !resumed.is_empty(),
        "the point started afresh instead of resuming from cycle {at}"
    );
    assert_eq!(
        std::fs::read(point.join("state.bin")).unwrap(),
        full,
        "the resumed point ends in another state than the uninterrupted one"
    );
    let s = rows(&d.join("cut/summary.csv"));
    assert_eq!(column(&s, "status"), ["done"]);

    // Only EDMD points checkpoint.
    let o = shaken(
        &[
            "sweep",
            &orbit(),
            "--over",
            "drive.gamma=3.0",
            "--checkpoint",
            "1",
            "--out",
            "orbit",
        ],
        &d,
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("only EDMD scenes checkpoint"),
        "{e}"
    );
}

#[test]
fn a_bad_point_is_refused_before_anything_runs() {
    let d = scratch("sweep-bad").join("s");
    let _ = std::fs::remove_dir_all(&d);
    let o = shaken(
        &[
            "sweep",
            &orbit(),
            "--over",
            "drive.gamma=3,0.5",
            "--out",
            d.to_str().unwrap(),
        ],
        d.parent().unwrap(),
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("point 1 (gamma=0.5)")
            && e.contains("--set drive.gamma=0.5")
            && e.contains("out of range"),
        "{e}"
    );
    assert!(!d.join("gamma=3").exists());
    let o = shaken(
        &["sweep", &orbit(), "--over", "drive.gamma=1:2"],
        d.parent().unwrap(),
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("is not a range a:b:step"), "{e}");
}

#[test]
fn the_slurm_script_has_one_task_per_point_and_collect_merges_the_tasks() {
    let d = scratch("sweep-slurm").join("s");
    let _ = std::fs::remove_dir_all(&d);
    let o = sweep(&d, &["--slurm", "--slurm-opt=--time=00:05:00"]);
    ok(&o);
    let script = std::fs::read_to_string(d.join("sweep.sbatch")).unwrap();
    assert!(script.starts_with("#!/bin/bash\n"), "{script}");
    assert!(script.contains("\n#SBATCH --array=0-2\n"), "{script}");
    assert!(script.contains("\n#SBATCH --time=00:05:00\n"), "{script}");
    assert!(script.contains(" -q sweep --point "), "{script}");
    let syntax = Command::new("bash")
        .arg("-n")
        .arg(d.join("sweep.sbatch"))
        .output()
        .unwrap();
    ok(&syntax);
    assert_eq!(
        column(&rows(&d.join("manifest.csv")), "status"),
        ["pending"; 3]
    );
    assert!(!d.join("gamma=4.2").exists(), "--slurm ran a point");

    // Two of the tasks, as Slurm would run them, then the merge.
    for k in ["0", "2"] {
        ok(&shaken(
            &["-q", "sweep", "--point", d.to_str().unwrap(), k],
            &d,
        ));
    }
    let o = shaken(&["sweep", "--collect", d.to_str().unwrap()], &d);
    assert!(ok(&o).contains("2 done, 0 failed, 0 running or stopped, 1 pending"));
    assert_eq!(
        column(&rows(&d.join("manifest.csv")), "status"),
        ["done", "pending", "done"]
    );
    let s = rows(&d.join("summary.csv"));
    assert_eq!(column(&s, "flights"), ["2", "", "1"]);
    let o = shaken(&["sweep", "--point", d.to_str().unwrap(), "3"], &d);
    assert!(String::from_utf8_lossy(&o.stderr).contains("allowed a point 0 to 2"));

    // A 21-point grid gives a 21-task array.
    let d21 = d.with_file_name("s21");
    let _ = std::fs::remove_dir_all(&d21);
    let o = shaken(
        &[
            "sweep",
            &orbit(),
            "--over",
            "drive.gamma=2.0:3.0:0.05",
            "--slurm",
            "--out",
            d21.to_str().unwrap(),
        ],
        &d,
    );
    ok(&o);
    let script = std::fs::read_to_string(d21.join("sweep.sbatch")).unwrap();
    assert!(script.contains("\n#SBATCH --array=0-20\n"), "{script}");
    let m = rows(&d21.join("manifest.csv"));
    assert_eq!(column(&m, "dir")[1], "gamma=2.05");
    assert_eq!(column(&m, "dir")[3], "gamma=2.15");
}

#[test]
fn sweep_json_records_the_checkpoint_interval_and_a_rerun_may_change_it() {
    // An EDMD sweep written for Slurm (nothing runs): its tasks read the
    // interval from sweep.json, so --checkpoint must be recorded there; a rerun
    // with another interval (it changes no result) records the new one.
    let d = scratch("sweep-checkpoint");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/edmd-ball-check.toml");
    let spec = |minutes: &str| {
        ok(&shaken(
            &[
                "sweep",
                scene.to_str().unwrap(),
                "--over",
                "drive.gamma=2.5,3.0",
                "--checkpoint",
                minutes,
                "--out",
                "b",
                "--slurm",
            ],
            &d,
        ));
        let text = std::fs::read_to_string(d.join("b/sweep.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()["checkpoint"].clone()
    };
    let _ = std::fs::remove_dir_all(d.join("b"));
    assert_eq!(spec("0.5"), 0.5);
    assert_eq!(spec("2"), 2.0);
    // A sweep of another model does not checkpoint: null.
    let o = sweep(&d.join("o"), &["--slurm"]);
    ok(&o);
    let text = std::fs::read_to_string(d.join("o/sweep.json")).unwrap();
    assert!(text.contains("\"checkpoint\": null"), "{text}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sweep_json_prints_the_counts_in_order() {
    let d = scratch("sweep-json").join("s");
    let _ = std::fs::remove_dir_all(&d);
    let text = ok(&sweep(&d, &["--json"]));
    let v: serde_json::Value = serde_json::from_str(&text).expect(&text);
    assert_eq!(
        (v["points"].as_f64(), v["done"].as_f64()),
        (Some(3.0), Some(3.0))
    );
    let at = |k: &str| text.find(&format!("\"{k}\"")).expect(k);
    let order = ["points", "skipped", "done", "failed", "running", "pending"].map(at);
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{text}");
    // Run again: every point skipped; --collect prints the same counts.
    let again: serde_json::Value = serde_json::from_str(&ok(&sweep(&d, &["--json"]))).unwrap();
    assert_eq!(again["skipped"], 3.0);
    let collected: serde_json::Value = serde_json::from_str(&ok(&shaken(
        &["sweep", "--collect", d.to_str().unwrap(), "--json"],
        &d,
    )))
    .unwrap();
    assert_eq!(
        (collected["points"].as_f64(), collected["done"].as_f64()),
        (Some(3.0), Some(3.0))
    );
    std::fs::remove_dir_all(&d).unwrap();
}
