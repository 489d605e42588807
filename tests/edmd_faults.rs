//! EDMD runs survive faults: killed with SIGKILL at random moments and resumed,
//! a run ends in exactly the state of an uninterrupted one; SIGINT writes the
//! state and says how to resume; a damaged or truncated `state.bin` is refused
//! with a message that names what is wrong; a directory holding a run is not
//! overwritten unless asked.

mod common;

use common::{scratch, shaken, small_edmd_scene};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The scene of these tests with `cycles` cycles.
fn scene(cycles: u64) -> String {
    small_edmd_scene(
        8.0,
        4.0,
        cycles,
        5,
        "flight = { bins = 100 }\nheight_field = { phases = [0.0], cell = 1.0 }",
    )
}

/// A checkpoint after every cycle (0.1 ms of wall time between checkpoints).
const EVERY_CYCLE: &str = "0.0000017";

fn run_args(dir: &str, resume: bool) -> Vec<&str> {
    let mut a = vec!["-q", "edmd", "run"];
    if resume {
        a.extend(["--resume", dir]);
    } else {
        a.extend(["scene.toml", "--out", dir, "--force"]);
    }
    a.extend(["--checkpoint", EVERY_CYCLE]);
    a
}

/// A small deterministic generator for the kill moments (xorshift).
fn next(x: &mut u64) -> u64 {
    *x ^= *x << 13;
    *x ^= *x >> 7;
    *x ^= *x << 17;
    *x
}

#[test]
fn killed_runs_resume_to_the_uninterrupted_state() {
    let d = scratch("faults-kill");
    std::fs::write(d.join("scene.toml"), scene(24)).unwrap();
    let start = Instant::now();
    let o = shaken(&run_args("full", false), &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let full_time = start.elapsed();
    let full = std::fs::read(d.join("full/state.bin")).unwrap();
    // Kill moments spread over the run's length, from the start of the process.
    let span = full_time.as_micros() as u64 + 1;
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut kills = 0;
    let mut resumed = 0;
    while kills < 20 {
        // Resume an unfinished run; start afresh once one has finished.
        let resume = shaken::edmd::run_dir::next_cycle(&d.join("part")).is_ok_and(|c| c < 24);
        resumed += resume as u32;
        let mut child = Command::new(env!("CARGO_BIN_EXE_shaken"))
            .args(run_args("part", resume))
            .current_dir(&d)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let wait = Duration::from_micros(next(&mut seed) % span);
        std::thread::sleep(wait);
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        child.wait().unwrap();
    }
    assert!(resumed >= 10, "only {resumed} of the runs were resumes");
    // Finish: resume the last run (or start one, if the last kill came before
    // a fresh run's first checkpoint) until the scene's 24 cycles.
    if !shaken::edmd::run_dir::next_cycle(&d.join("part")).is_ok_and(|c| c == 24) {
        let resume = d.join("part/state.bin").exists();
        let o = shaken(&run_args("part", resume), &d);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let part = std::fs::read(d.join("part/state.bin")).unwrap();
    assert!(part == full, "the resumed run's final state differs");
    // The height fields of all segments together are those of the full run.
    let fields = |dir: &str| shaken::edmd::pattern::HeightFields::read_run(&d.join(dir)).unwrap();
    let (a, b) = (fields("full"), fields("part"));
    assert_eq!(a.cycle, b.cycle);
    // Bit for bit (empty cells are NaN, which `==` would call different).
    let bits = |f: &[f64]| f.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert!((0..a.cycle.len()).all(|s| bits(a.field(s)) == bits(b.field(s))));
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn sigint_writes_the_state_and_says_how_to_resume() {
    let d = scratch("faults-int");
    std::fs::write(d.join("scene.toml"), scene(400)).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_shaken"))
        .args(["-q", "edmd", "run", "scene.toml", "--out", "r"])
        .current_dir(&d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(400));
    // SAFETY: sending a signal to our own child process.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "an interrupted run must exit non-zero");
    assert!(
        err.contains("resume with `shaken edmd run --resume r`"),
        "{err}"
    );
    let next = shaken::edmd::run_dir::next_cycle(&d.join("r")).unwrap();
    assert!(next > 0 && next < 400, "state at cycle {next}");
    // The resume without --cycles goes on to the scene's run.cycles.
    let o = shaken(&["-q", "edmd", "run", "--resume", "r", "--cycles", "1"], &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        shaken::edmd::run_dir::next_cycle(&d.join("r")).unwrap(),
        next + 1
    );
    std::fs::remove_dir_all(d).unwrap();
}

fn refusal(d: &Path, bytes: &[u8]) -> String {
    std::fs::write(d.join("bad/state.bin"), bytes).unwrap();
    let o = shaken(
        &["-q", "edmd", "run", "--resume", "bad", "--cycles", "1"],
        d,
    );
    assert!(!o.status.success(), "a damaged state was resumed");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn damaged_states_are_refused_and_runs_are_not_overwritten() {
    let d = scratch("faults-damage");
    std::fs::write(d.join("scene.toml"), scene(2)).unwrap();
    let o = shaken(&["-q", "edmd", "run", "scene.toml", "--out", "bad"], &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let good = std::fs::read(d.join("bad/state.bin")).unwrap();
    let n = good.len();
    // Header, engine header, a particle record at the start, middle and end
    // (each holds the particle's scheduled event: the calendar), the tail.
    let cases = [
        (12, "run header"),
        (70, "engine header"),
        (200, "particle records"),
        (n / 2, "particle records"),
        (n - 40, "particle records"),
        (n - 14, "fails its checksum"),
        (n - 3, "tail"),
    ];
    for (at, what) in cases {
        let mut b = good.clone();
        b[at] ^= 0x01;
        let err = refusal(&d, &b);
        assert!(
            err.contains(what) && err.contains("state.bin"),
            "byte {at}: {err}"
        );
    }
    for keep in [0, 30, 1000, n - 1] {
        let err = refusal(&d, &good[..keep]);
        assert!(
            err.contains("truncated") || err.contains("not an EDMD run state"),
            "{keep} bytes: {err}"
        );
    }
    std::fs::write(d.join("bad/state.bin"), &good).unwrap();
    let o = shaken(&["-q", "edmd", "run", "scene.toml", "--out", "bad"], &d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("holds another run"),
        "{err}"
    );
    assert_eq!(std::fs::read(d.join("bad/state.bin")).unwrap(), good);
    std::fs::remove_dir_all(d).unwrap();
}
