//! `shaken sweep`: a small local sweep of ball orbits writes its manifest and
//! a summary that pandas reads; a stopped sweep goes on where it stopped; the
//! Slurm script has one task per point; `--point` and `--collect` merge.

mod common;

use common::{scratch, shaken};
use std::path::Path;
use std::process::{Command, Output};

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
    assert_eq!(s[0][..3], ["drive.gamma", "status", "flights"]);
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
