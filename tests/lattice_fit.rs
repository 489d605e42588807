//! `lattice fit` on peak tracks made by the model: the lattice constant, orientation
//! and `f_BZ = sqrt(K1/m)/π` come back despite noise, missing rows and untracked
//! peaks; data that are not a square lattice are refused with a clear error.

use rand::RngExt;
use rand_distr::{Distribution, Normal};
use shaken::lattice::fit::{fit_tracks, parse_tracks};
use shaken::lattice::run::{Record, RunResult, RunSpec, run};
use shaken::lattice::{Langevin, LatticeError, LatticeParams};
use shaken::seed::rng;
use std::fmt::Write;

fn params() -> LatticeParams {
    LatticeParams {
        n: 16,
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta: None,
        modulation: None,
    }
}

/// The run settings of the tracked runs: 4096 time units after 200 of equilibration.
fn spec(seed: u64) -> RunSpec {
    RunSpec {
        dt: 0.05,
        equilibrate: 200.0,
        duration: 4096.0,
        sample_every: 20,
        seed,
    }
}

/// Peak tracks of a run of `p` in a weak Langevin bath (γ = 0.01, T = 2e-3).
fn tracks(p: &LatticeParams, spec: &RunSpec) -> RunResult {
    let bath = Langevin {
        gamma: 0.01,
        temperature: 2e-3,
    };
    let record = Record {
        tracks: true,
        ..Record::default()
    };
    run(p, Some(&bath), bath.temperature, spec, record, |_| {}).expect("run")
}

/// Peak tracks of a simulated lattice in "camera" coordinates: rotated, scaled,
/// shifted, with detection noise, 5% missing rows and a few short spurious tracks.
fn camera_csv(angle_deg: f64, scale: f64) -> (String, f64) {
    let spec = spec(21);
    let r = tracks(&params(), &spec);
    let (c, s) = (angle_deg.to_radians().cos(), angle_deg.to_radians().sin());
    let mut g = rng(77, 0);
    let noise = Normal::new(0.0, 0.01 * scale).expect("normal");
    let mut csv = String::from("# simulated oscillon peaks\ntime,id,x,y\n");
    for (f, frame) in r.tracks.iter().enumerate() {
        let t = (f + 1) as f64 * spec.dt * spec.sample_every as f64;
        for (id, pos) in frame.iter().enumerate() {
            if g.random::<f64>() < 0.05 {
                continue;
            }
            let x = 40.0 + scale * (c * pos[0] - s * pos[1]) + noise.sample(&mut g);
            let y = 25.0 + scale * (s * pos[0] + c * pos[1]) + noise.sample(&mut g);
            writeln!(csv, "{t},{id},{x:.5},{y:.5}").expect("write");
        }
        if f % 500 == 0 {
            // A spurious peak seen for a few frames only.
            let x = 40.0 + scale * 7.5 * g.random::<f64>();
            writeln!(csv, "{t},{},{x:.5},{:.5}", 1000 + f, 30.0).expect("write");
        }
    }
    (csv, r.lindemann)
}

#[test]
fn fit_recovers_f_bz_from_noisy_rotated_tracks() {
    let (csv, lindemann) = camera_csv(17.0, 3.7);
    let rows = parse_tracks(&csv).expect("parse");
    let report = fit_tracks(&rows).expect("fit");
    let p = params();
    println!(
        "a = {:.4}, angle = {:.2}, f_bz = {:.5} ± {:.5} (exact {:.5}), K2/K1 = {:?}, lindemann {:.5} (run {:.5})",
        report.lattice_constant,
        report.orientation_deg,
        report.f_bz,
        report.f_bz_err,
        p.f_bz(),
        report.k2_over_k1,
        report.lindemann,
        lindemann
    );
    assert!(
        (report.lattice_constant / 3.7 - 1.0).abs() < 0.005,
        "a = {}",
        report.lattice_constant
    );
    assert!(
        (report.orientation_deg - 17.0).abs() < 0.5,
        "angle {}",
        report.orientation_deg
    );
    assert_eq!(report.sites, 256);
    assert_eq!(report.block, 16);
    assert!(report.dropped_ids >= 9, "dropped {}", report.dropped_ids);
    assert!(
        (report.f_bz / p.f_bz() - 1.0).abs() < 0.02,
        "f_bz {}",
        report.f_bz
    );
    assert!(report.f_bz_err > 0.0 && report.f_bz_err < 0.02 * p.f_bz());
    // Detection noise adds 2·2σ² to the squared pair distance.
    let noise_part = 4.0 * 0.01f64.powi(2);
    assert!(((report.lindemann - noise_part) / lindemann - 1.0).abs() < 0.05);
}

#[test]
fn triangular_lattice_is_refused() {
    let mut csv = String::from("time,id,x,y\n");
    let mut g = rng(3, 0);
    for f in 0..64 {
        for i in 0..12 {
            for j in 0..12 {
                let x = i as f64 + 0.5 * j as f64 + 0.02 * g.random::<f64>();
                let y = j as f64 * 3f64.sqrt() / 2.0 + 0.02 * g.random::<f64>();
                writeln!(csv, "{f},{},{x},{y}", i * 12 + j).expect("write");
            }
        }
    }
    let err = fit_tracks(&parse_tracks(&csv).expect("parse")).expect_err("hexagonal");
    assert!(matches!(err, LatticeError::NotSquare(_)), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("psi4") && msg.contains("6"), "{msg}");
}

#[test]
fn bad_input_names_the_line() {
    let err = parse_tracks("time,id,x,y\n0,1,0.5,0.5\n0,2,abc,1\n").expect_err("bad x");
    assert!(
        err.to_string().contains("line 3") && err.to_string().contains("abc"),
        "{err}"
    );
    let err = parse_tracks("time,id,x\n").expect_err("bad header");
    assert!(err.to_string().contains("time,id,x,y"), "{err}");
    let err = parse_tracks("0,1,2\n").expect_err("short row");
    assert!(err.to_string().contains("line 1"), "{err}");
    // A NaN position is refused with its line: leave the row out instead.
    let err = parse_tracks("0,2,1,2\n0,1,nan,2\n").expect_err("nan");
    assert!(
        err.to_string().contains("line 2") && err.to_string().contains("not finite"),
        "{err}"
    );
    let err = fit_tracks(&parse_tracks("0,1,0,0\n1,1,0,0\n").expect("parse")).expect_err("tiny");
    assert!(err.to_string().contains("frames"), "{err}");
}

/// A 12 × 12 window cut out of a 24 × 24 lattice (open boundaries, as in a camera's
/// field of view): the window's Fourier modes are not normal modes and neighbouring
/// modes leak into each (a half-size window gives them weight 0.41), so a branch point
/// can land on a neighbour's line; the fitted f_BZ stays within 3% and its reported
/// uncertainty covers the error.
#[test]
fn fit_on_a_window_of_a_larger_lattice() {
    let p = LatticeParams { n: 24, ..params() };
    let r = tracks(&p, &spec(8));
    let mut csv = String::new();
    for (f, frame) in r.tracks.iter().enumerate() {
        for (id, pos) in frame.iter().enumerate() {
            let (x, y) = (id % 24, id / 24);
            if (3..15).contains(&x) && (5..17).contains(&y) {
                writeln!(csv, "{f},{id},{},{}", pos[0], pos[1]).expect("write");
            }
        }
    }
    let report = fit_tracks(&parse_tracks(&csv).expect("parse")).expect("fit");
    println!("window: f_bz = {} ± {}", report.f_bz, report.f_bz_err);
    assert_eq!(report.block, 12);
    // Frames are numbered, so frequencies are per frame interval (20 dt = 1 time unit).
    assert!(
        (report.f_bz / p.f_bz() - 1.0).abs() < 0.03,
        "f_bz {}",
        report.f_bz
    );
    assert!(
        (report.f_bz - p.f_bz()).abs() < 2.5 * report.f_bz_err,
        "{} ± {}",
        report.f_bz,
        report.f_bz_err
    );
}

/// Rows that would spoil the fit without a word are refused, naming them: a
/// second row for one peak in one frame, and a peak that jumps by more than a
/// lattice constant from one frame to the next (a misdetection), which unchecked
/// doubled the Lindemann ratio or threw f_BZ and K2/K1 off.
#[test]
fn duplicate_and_jumping_rows_are_refused_by_name() {
    let p = LatticeParams { n: 8, ..params() };
    let r = tracks(
        &p,
        &RunSpec {
            duration: 400.0,
            ..spec(5)
        },
    );
    let rows: Vec<String> = r
        .tracks
        .iter()
        .enumerate()
        .flat_map(|(f, frame)| {
            frame
                .iter()
                .enumerate()
                .map(move |(id, pos)| format!("{f},{id},{},{}", pos[0], pos[1]))
        })
        .collect();
    let csv = |rows: &[String]| format!("time,id,x,y\n{}\n", rows.join("\n"));
    fit_tracks(&parse_tracks(&csv(&rows)).expect("parse")).expect("clean tracks fit");

    let mut jump = rows.clone();
    let at = jump
        .iter()
        .position(|l| l.starts_with("10,5,"))
        .expect("row");
    let f: Vec<&str> = jump[at].split(',').collect();
    let x: f64 = f[2].parse().expect("x");
    jump[at] = format!("10,5,{},{}", x + 50.0, f[3]);
    let err = fit_tracks(&parse_tracks(&csv(&jump)).expect("parse")).expect_err("jump");
    let msg = err.to_string();
    assert!(
        msg.contains("id 5 moves")
            && msg.contains("time 9 and 10")
            && msg.contains("lattice constant"),
        "{msg}"
    );

    let mut twice = rows.clone();
    let dup = twice
        .iter()
        .find(|l| l.starts_with("3,7,"))
        .expect("row")
        .clone();
    twice.push(dup);
    let err = fit_tracks(&parse_tracks(&csv(&twice)).expect("parse")).expect_err("duplicate");
    assert!(
        err.to_string().contains("id 7 has two rows at time 3"),
        "{err}"
    );
}
