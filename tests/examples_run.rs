//! Every program in `examples/` runs in its quick mode (`--quick`), exits with
//! status 0 and prints the numbers it teaches, each checked against its closed
//! form (or the module's documented value) within a stated tolerance.
//!
//! `cargo test` builds the examples, with the profile of the tests, into
//! `examples/` beside the `shaken` binary; a run that selects this test alone
//! (`cargo test --test examples_run`) does not, so the test builds them itself
//! first with the same cargo and profile (a no-op when they are fresh).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The examples this file checks, one test each below.
const COVERED: [&str; 5] = [
    "ball_bifurcation",
    "edmd_layer",
    "lattice_dispersion",
    "sh_hartree",
    "shallow_onset",
];

/// `target/<profile>/`, where the `shaken` binary of this test run is.
fn profile_dir() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_shaken"))
        .parent()
        .expect("the shaken binary has a directory")
        .to_path_buf()
}

/// Builds the examples once per test run, with the profile this test was
/// built with (`debug` is the dev profile).
fn build_examples() {
    static BUILT: OnceLock<()> = OnceLock::new();
    BUILT.get_or_init(|| {
        let dir = profile_dir();
        let profile = match dir.file_name().and_then(|n| n.to_str()) {
            Some("debug") | None => "dev".to_string(),
            Some(other) => other.to_string(),
        };
        let status = Command::new(env!("CARGO"))
            .args(["build", "--quiet", "--examples", "--profile", &profile])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .expect("cargo runs");
        assert!(status.success(), "cargo build --examples failed");
    });
}

/// Runs example `name` with `--quick`; returns its standard output after
/// checking that it exited with status 0.
fn run_quick(name: &str) -> String {
    build_examples();
    let exe = profile_dir().join("examples").join(name);
    let out = Command::new(&exe)
        .arg("--quick")
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", exe.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{name} --quick exited with {}:\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The one line of `out` that contains `key`.
fn line<'a>(out: &'a str, key: &str) -> &'a str {
    let mut found = out.lines().filter(|l| l.contains(key));
    let first = found
        .next()
        .unwrap_or_else(|| panic!("no line with `{key}` in:\n{out}"));
    assert!(found.next().is_none(), "more than one line with `{key}`");
    first
}

/// The number that follows the first `label` in `text`.
fn after(text: &str, label: &str) -> f64 {
    let rest = &text[text
        .find(label)
        .unwrap_or_else(|| panic!("no `{label}` in `{text}`"))
        + label.len()..];
    let word: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || "+-.e".contains(*c))
        .collect();
    word.parse()
        .unwrap_or_else(|_| panic!("no number after `{label}` in `{text}`"))
}

fn close(what: &str, value: f64, expected: f64, tol: f64) {
    assert!(
        (value - expected).abs() <= tol,
        "{what}: {value} is not within {tol} of {expected}"
    );
}

/// Every file in `examples/` is covered by a test of this file.
#[test]
fn every_example_is_covered() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("examples/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .map(|p| {
            p.file_stem()
                .expect("a file name")
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    assert_eq!(
        names, COVERED,
        "add a test to tests/examples_run.rs for every example (and list it in COVERED)"
    );
}

/// The whole-period flight and the period doubling of the ball have closed
/// forms, sqrt(1 + π²) and sqrt(4 + π²); printed to 1e-10.
#[test]
fn ball_bifurcation() {
    let out = run_quick("ball_bifurcation");
    let gamma = |kind: &str| after(line(&out, kind), "Γ =");
    close(
        "whole-period flight",
        gamma("whole_period_flight"),
        (1.0 + PI * PI).sqrt(),
        1e-9,
    );
    close(
        "period doubling",
        gamma("period_doubling"),
        (4.0 + PI * PI).sqrt(),
        1e-9,
    );
}

/// The shift of ε by the cubic term against its one-loop prediction for the
/// stepper (within 5%; the README's table has 2%), and the bare ε recovered
/// within 0.002 of the ε of the equation.
#[test]
fn sh_hartree() {
    let out = run_quick("sh_hartree");
    let row = out
        .lines()
        .find(|l| l.trim_start().starts_with("-0.1 "))
        .unwrap_or_else(|| panic!("no ε = -0.1 row in:\n{out}"));
    let parts: Vec<&str> = row.split('|').collect();
    assert_eq!(parts.len(), 4, "{row}");
    let shifts: Vec<f64> = parts[2]
        .split_whitespace()
        .map(|w| w.parse().expect("a number"))
        .collect();
    let (shift, stepper) = (shifts[0], shifts[1]);
    close("shift", shift, stepper, 0.05 * stepper.abs());
    let bare: f64 = parts[3]
        .split_whitespace()
        .next()
        .and_then(|w| w.parse().ok())
        .expect("bare ε");
    close("bare ε", bare, -0.1, 0.002);
}

/// The [11] transverse branch: the dynamical matrix against f_BZ |sin(ka/(2√2))|
/// to round-off, the fit of the measured branch within 2% of sqrt(K1/m)/π,
/// and the Lindemann ratio of the harmonic run within 10% of the mode sum.
#[test]
fn lattice_dispersion() {
    let out = run_quick("lattice_dispersion");
    let eig = after(line(&out, "largest |eig D(k)"), "=");
    assert!(eig < 1e-12, "{eig}");
    let fit = line(&out, "f_BZ fitted");
    close("f_BZ", after(fit, "branch ="), 1.0 / PI, 0.02 / PI);
    close(
        "Lindemann ratio / harmonic",
        after(line(&out, "Lindemann ratio"), "(ratio"),
        1.0,
        0.1,
    );
}

/// The multiplier of the bare layer against its closed form, the take-off
/// phase against arcsin(1/Γ)/2π, and the onset at f* = 0.4 with μ = 0.5 at
/// the calibrated Γc = 2.370 (`src/shallow/mod.rs`), below every point of
/// the neutral curve.
#[test]
fn shallow_onset() {
    let out = run_quick("shallow_onset");
    let mu = after(line(&out, "largest |mu - closed form|"), "=");
    assert!(mu < 1e-9, "{mu}");
    let takeoff = line(&out, "take-off at phase");
    close(
        "take-off phase",
        after(takeoff, "phase"),
        after(takeoff, "2π ="),
        1e-6,
    );
    let gamma_c = after(line(&out, "onset Γc"), "Γc =");
    close("onset", gamma_c, 2.370, 0.002);
    let curve: Vec<f64> = out
        .lines()
        .skip_while(|l| !l.contains("Γc(k)"))
        .skip(1)
        .take_while(|l| !l.contains("onset"))
        .filter_map(|l| l.split_whitespace().nth(2)?.parse().ok())
        .collect();
    assert!(curve.len() >= 5, "{out}");
    for g in curve {
        assert!(
            g >= gamma_c - 1e-4,
            "neutral curve {g} below the onset {gamma_c}"
        );
    }
}

/// The plate's mean force on the layer is its weight (momentum balance,
/// exact to the printed digits), the energy balance closes to 1e-6 of the
/// plate's work, the ball leaves at arcsin(1/Γ)/2π, and the layer leaves
/// after the ball but within 0.2 cycles of it.
#[test]
fn edmd_layer() {
    let out = run_quick("edmd_layer");
    let mean = line(&out, "mean F/Mg");
    close(
        "mean force",
        after(mean, "="),
        after(mean, "Δp/(Mg t) ="),
        2e-4,
    );
    close("mean force", after(mean, "="), 1.0, 0.1);
    let residual = after(line(&out, "energy:"), "residual");
    assert!(residual.abs() < 1e-6, "{residual}");
    let ball = line(&out, "ball: take-off");
    let ball_off = after(ball, "take-off");
    close("ball take-off", ball_off, after(ball, "2π ="), 1e-4);
    let layer_off = after(line(&out, "layer: take-off"), "take-off");
    assert!(
        (ball_off..ball_off + 0.2).contains(&layer_off),
        "layer take-off {layer_off}, ball {ball_off}"
    );
}
