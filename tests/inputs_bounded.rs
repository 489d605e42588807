//! Big inputs are bounded: a run estimates what it will allocate before it
//! allocates, and refuses above the limit with the estimate and the limit;
//! every parameter has an upper bound, and out-of-range values print short.
//! Each case must fail at once (at parse or check time), never by aborting on a
//! failed allocation.

mod common;

use common::{scene, scratch, shaken};

/// Runs the binary and returns stderr, checking it failed cleanly (exit 1,
/// not an abort by signal).
fn refused(args: &[&str]) -> String {
    let d = scratch("bounded");
    let o = shaken(args, &d);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "shaken {}: {err}", args.join(" "));
    err
}

fn scene_error(text: &str) -> String {
    match scene(text) {
        Ok(_) => panic!("scene accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn ball_orbit_of_a_billion_cycles_is_refused_with_its_estimate() {
    let err = refused(&[
        "ball",
        "orbit",
        "--gamma",
        "3.5",
        "--cycles",
        "1000000000",
        "--png",
        "o.png",
    ]);
    assert!(
        err.contains("1000000000 cycles")
            && err.contains("GiB")
            && err.contains("limit of 4.0 GiB"),
        "{err}"
    );
    let err = refused(&[
        "-q",
        "ball",
        "bifurcation",
        "--steps",
        "1000000",
        "--impacts",
        "10000",
    ]);
    assert!(err.contains("limit of 4.0 GiB"), "{err}");
}

#[test]
fn huge_gamma_is_out_of_range_and_prints_short() {
    let err = refused(&["ball", "orbit", "--gamma", "1e300"]);
    assert!(
        err.contains("`gamma` = 1e300 is out of range") && err.contains("at most 100"),
        "{err}"
    );
    assert!(!err.contains("00000000000"), "{err}");
    let err = refused(&["ball", "bifurcation", "--gamma-max", "1e9"]);
    assert!(err.contains("`gamma_max` = 1e9"), "{err}");
}

const EDMD: &str = r#"
model = "edmd"
[drive]
gamma = 3.0
f_star = 0.4
[layer]
box = [100.0, 100.0]
depth = 5.0
sides = "periodic"
[effects]
restitution = { e0 = 0.7, law = "bizon" }
[run]
cycles = 10
seed = 1
[observe]
flight = { bins = 20 }
"#;

#[test]
fn edmd_scene_check_bounds_the_drive_and_the_grid() {
    scene(EDMD).expect("the base scene is fine");
    let err = scene_error(&EDMD.replace("gamma = 3.0", "gamma = 1e9"));
    assert!(
        err.contains("`drive.gamma` = 1e9") && err.contains("<= 100"),
        "{err}"
    );
    let err = scene_error(&EDMD.replace("f_star = 0.4", "f_star = 1e-6"));
    assert!(err.contains("`drive.f_star`"), "{err}");
    // Within both ranges, a slow strong drive lifts the plate so far that the
    // cell grid alone would take tens of GiB: refused at check time.
    let err = scene_error(
        &EDMD
            .replace("gamma = 3.0", "gamma = 99.0")
            .replace("f_star = 0.4", "f_star = 0.011"),
    );
    assert!(
        err.contains("cells") && err.contains("GiB") && err.contains("limit of 4.0 GiB"),
        "{err}"
    );
}

#[test]
fn lattice_and_sh_scenes_estimate_their_memory() {
    let lattice = r#"
model = "lattice"
[lattice]
n = 1024
a = 1.0
m = 1.0
k1 = 1.0
[run]
dt = 0.05
duration = 40000.0
sample_every = 1
initial_temperature = 1e-3
[observe]
tracks = true
"#;
    let err = scene_error(lattice);
    assert!(
        err.contains("1024 x 1024") && err.contains("limit of 4.0 GiB"),
        "{err}"
    );
    let err = scene_error(&lattice.replace("k1 = 1.0", "k1 = 1e300"));
    assert!(err.contains("`lattice.k1` = 1e300"), "{err}");
    let sh = r#"
model = "swift-hohenberg"
[params]
epsilon = -0.1
[effects]
noise = { strength = 0.01 }
[domain]
n = 4096
periods = 64
[run]
time = 50.0
dt = 0.5
snapshots = 1000
"#;
    let err = scene_error(sh);
    assert!(
        err.contains("4096 x 4096") && err.contains("1000 snapshots") && err.contains("GiB"),
        "{err}"
    );
}
