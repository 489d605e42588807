//! `--set key=value` on the commands that read a scene: the override changes
//! the run, is recorded in the run directory's scene, and a bad one is
//! refused with the message the same value gives in a file, naming the --set.

mod common;

use common::{scratch, shaken};
use std::path::Path;
use std::process::Output;

fn model(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn refused(o: &Output) -> String {
    assert!(
        !o.status.success(),
        "accepted: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn an_override_changes_the_run_and_the_run_directory_records_it() {
    let d = scratch("set-run");
    let orbit = model("ball-orbit.toml");
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["-q", "run", &orbit, "--json"];
        args.extend(extra);
        serde_json::from_str(&ok(&shaken(&args, &d))).unwrap()
    };
    // At the scene's Γ = 4.2 the ball flies twice in its two cycles, at 4.7 once.
    let base = json(&[]);
    let set = json(&["--set", "drive.gamma=4.7"]);
    assert_eq!(base["numbers"]["flights"], 2.0, "{base}");
    assert_eq!(set["numbers"]["flights"], 1.0, "{set}");
    assert!(
        set["scene"]
            .as_str()
            .unwrap()
            .ends_with("with --set drive.gamma=4.7"),
        "{set}"
    );

    // The EDMD run directory saves the effective scene, which resumes.
    let out = d.join("edmd");
    let o = shaken(
        &[
            "-q",
            "edmd",
            "run",
            &model("edmd-ball-check.toml"),
            "--cycles",
            "1",
            "--out",
            out.to_str().unwrap(),
            "--set",
            "drive.gamma=2.5",
            "--set",
            "run.seed=12",
            "--set",
            "effects.friction.mu=0",
        ],
        &d,
    );
    ok(&o);
    let saved: toml::Table =
        toml::from_str(&std::fs::read_to_string(out.join("scene.toml")).unwrap()).unwrap();
    assert_eq!(saved["drive"]["gamma"].as_float(), Some(2.5));
    assert_eq!(saved["run"]["seed"].as_integer(), Some(12));
    assert_eq!(saved["effects"]["friction"]["mu"].as_integer(), Some(0));
    assert_eq!(saved["effects"]["friction"]["beta0"].as_float(), Some(0.35));
    let o = shaken(
        &[
            "-q",
            "edmd",
            "run",
            "--resume",
            out.to_str().unwrap(),
            "--cycles",
            "1",
        ],
        &d,
    );
    ok(&o);
    let o = shaken(
        &[
            "edmd",
            "run",
            "--resume",
            out.to_str().unwrap(),
            "--set",
            "drive.gamma=3",
        ],
        &d,
    );
    assert!(refused(&o).contains("--set cannot change a resumed run"));
}

#[test]
fn a_bad_override_gets_the_files_message_and_names_the_set() {
    let d = scratch("set-bad");
    let orbit = model("ball-orbit.toml");
    let check = |set: &str| refused(&shaken(&["scene", "check", &orbit, "--set", set], &d));
    let in_file = |line: &str| {
        let text = std::fs::read_to_string(&orbit)
            .unwrap()
            .replace("gamma = 4.2", line);
        let f = d.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        refused(&shaken(&["scene", "check", f.to_str().unwrap()], &d))
    };
    for (set, line, message) in [
        (
            "drive.gama=3",
            "gama = 3",
            "unknown field `gama`, expected one of `gamma`, `gamma_min`, `gamma_max`",
        ),
        (
            "drive.gamma=0.5",
            "gamma = 0.5",
            "`gamma` = 0.5 is out of range: allowed a finite gamma > 1",
        ),
        (
            "drive.gamma=abc",
            "gamma = \"abc\"",
            "invalid type: the string \"abc\", expected a number",
        ),
    ] {
        let e = check(set);
        assert!(
            e.contains(message) && e.contains(&format!("--set {}", set.replace("abc", "\"abc\""))),
            "{e}"
        );
        let f = in_file(line);
        assert!(f.contains(message), "{f}");
    }
    let e = check("effects.friction.mu=0");
    assert!(
        e.contains("--set effects.friction.mu=0")
            && e.contains("model `ball` does not have the effect `friction`"),
        "{e}"
    );
    let e = check("drive");
    assert!(e.contains("`drive` has no `=`: give KEY=VALUE"), "{e}");
    let e = check("drive.gamma=[1,");
    assert!(e.contains("is not a TOML value"), "{e}");
    // Every command that reads a scene takes --set.
    let e = refused(&shaken(&["run", &orbit, "--set", "drive.gamma=0.5"], &d));
    assert!(e.contains("--set drive.gamma=0.5"), "{e}");
    for (cmd, scene) in [
        ("lattice", "lattice-melt.toml"),
        ("shallow", "shallow-neutral.toml"),
        ("sh", "sh-preonset.toml"),
        ("edmd", "edmd-ball-check.toml"),
    ] {
        let e = refused(&shaken(
            &[cmd, "run", &model(scene), "--set", "nope.x=1"],
            &d,
        ));
        assert!(
            e.contains("--set nope.x=1") && e.contains("unknown field `nope`"),
            "{cmd}: {e}"
        );
    }
}
