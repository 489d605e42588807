//! A Swift–Hohenberg run that cannot give a spectrum stops with a non-zero
//! exit and says why, instead of writing `inf` or NaN and exiting 0: a growth
//! nothing saturates, an ε outside the model's range, and a time step at which
//! the explicit nonlinear step blows up.

mod common;

use common::{scratch, shaken};

/// Runs `sh spectrum` on a 32 × 32 grid with `extra` flags and a CSV output;
/// returns stderr after checking the run failed and wrote no CSV.
fn refused(extra: &[&str], name: &str) -> String {
    let d = scratch(name);
    let mut args = vec![
        "-q",
        "sh",
        "spectrum",
        "--n",
        "32",
        "--periods",
        "8",
        "--time",
        "400",
        "--csv",
        "s.csv",
    ];
    args.extend_from_slice(extra);
    let o = shaken(&args, &d);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success(), "{extra:?} exited 0: {out}");
    assert!(!d.join("s.csv").exists(), "{extra:?} wrote a CSV");
    std::fs::remove_dir_all(&d).unwrap();
    err
}

#[test]
fn unsaturated_growth_is_refused_before_the_run() {
    let err = refused(
        &["--epsilon", "0.5", "--g3", "0", "--noise", "0.01"],
        "sh-unsaturated",
    );
    assert!(
        err.contains("epsilon = 0.5 > 0 with g3 = 0") && err.contains("without bound"),
        "{err}"
    );
}

#[test]
fn epsilon_out_of_range_prints_short() {
    let err = refused(&["--epsilon=-1e308", "--noise", "0.01"], "sh-eps");
    assert!(
        err.contains("`epsilon` = -1e308") && err.contains("-1 <= epsilon <= 1"),
        "{err}"
    );
    assert!(!err.contains("NaN"), "{err}");
}

#[test]
fn a_diverging_time_step_is_caught_and_named() {
    let err = refused(
        &[
            "--epsilon",
            "0.9",
            "--g3",
            "100",
            "--noise",
            "1",
            "--scheme",
            "etd1",
            "--dt",
            "5",
        ],
        "sh-dt",
    );
    assert!(
        err.contains("the run diverged") && err.contains("dt = 5"),
        "{err}"
    );
}
