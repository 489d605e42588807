//! Output paths are checked before any work: a path that cannot be written is
//! refused at once, the message names it, and no other output of the same
//! command is left behind.
//!
//! The unwritable place is a directory path through a plain file
//! (`plain/x.png`), which no user, root included, can create; on Linux the
//! `/proc` pseudo-filesystem is tried too.

mod common;

use common::{scratch, shaken};
use std::path::Path;

/// Runs `args` in `dir`, expects a refusal naming `bad`, and checks that none
/// of `kept_out` was written.
fn refused(args: &[&str], dir: &Path, bad: &str, kept_out: &[&str]) {
    let o = shaken(args, dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "shaken {} succeeded", args.join(" "));
    assert!(
        err.contains(bad),
        "shaken {}: the message does not name {bad}: {err}",
        args.join(" ")
    );
    for f in kept_out {
        assert!(
            !dir.join(f).exists(),
            "shaken {}: wrote {f} before refusing",
            args.join(" ")
        );
    }
}

#[test]
fn unwritable_outputs_are_refused_before_the_work_and_named() {
    let d = scratch("outputs-first");
    std::fs::write(d.join("plain"), b"not a directory").unwrap();
    let seed = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/lattice-seed.toml");
    let seed = seed.to_str().expect("UTF-8 path");
    refused(
        &[
            "ball",
            "orbit",
            "--gamma",
            "3.5",
            "--csv",
            "ok.csv",
            "--png",
            "plain/o.png",
        ],
        &d,
        "plain/o.png",
        &["ok.csv"],
    );
    refused(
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
            "--csv",
            "ok.csv",
            "--png",
            "plain/s.png",
        ],
        &d,
        "plain/s.png",
        &["ok.csv"],
    );
    refused(
        &["-q", "lattice", "run", seed, "--out", "plain/run"],
        &d,
        "plain/run",
        &[],
    );
    refused(
        &[
            "shallow",
            "neutral",
            "--csv",
            "plain/n.csv",
            "--png",
            "n.png",
        ],
        &d,
        "plain/n.csv",
        &["n.png"],
    );
    refused(
        &[
            "lattice",
            "dispersion",
            "--csv",
            "ok.csv",
            "--png",
            "plain/d.png",
        ],
        &d,
        "plain/d.png",
        &["ok.csv"],
    );
    refused(
        &[
            "-q",
            "cost",
            "lattice",
            "--png",
            "c.png",
            "--csv",
            "plain/c.csv",
        ],
        &d,
        "plain/c.csv",
        &["c.png"],
    );
    // A directory given where a file goes.
    refused(
        &["ball", "orbit", "--gamma", "3.5", "--png", "."],
        &d,
        "is a directory",
        &[],
    );
    if Path::new("/proc/self").exists() {
        refused(
            &[
                "ball",
                "orbit",
                "--gamma",
                "3.5",
                "--csv",
                "ok.csv",
                "--png",
                "/proc/x/o.png",
            ],
            &d,
            "/proc/x/o.png",
            &["ok.csv"],
        );
        refused(
            &["-q", "lattice", "run", seed, "--out", "/proc/x"],
            &d,
            "/proc/x",
            &[],
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}
