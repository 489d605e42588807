//! `edmd peaks` on height fields whose peaks move in a known way: the peaks of
//! a simulated square lattice of masses and springs are drawn as bumps on a
//! periodic grid; tracking them must give back the tracks, and `lattice fit`
//! of the tracked rows the same `f_BZ` and Lindemann ratio as the fit of the
//! true positions, and `lattice fit --periodic` the springs' K/T.

use shaken::edmd::pattern::HeightFields;
use shaken::edmd::peaks::{PeakOptions, PeakTracks};
use shaken::lattice::crystal::crystal_modes;
use shaken::lattice::fit::{TrackRow, fit_tracks};
use shaken::lattice::run::{Record, RunSpec, run};
use shaken::lattice::{Langevin, LatticeParams};

/// Sites per side, and grid cells per lattice constant.
const N: usize = 12;
const CELLS: usize = 8;

#[test]
fn tracking_drawn_lattice_peaks_gives_the_fit_of_the_true_tracks() {
    let p = LatticeParams {
        n: N,
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta: None,
        modulation: None,
    };
    let spec = RunSpec {
        dt: 0.05,
        equilibrate: 200.0,
        duration: 2048.0,
        sample_every: 20,
        seed: 5,
    };
    let bath = Langevin {
        gamma: 0.01,
        temperature: 2e-3,
    };
    let record = Record {
        tracks: true,
        ..Record::default()
    };
    let r = run(&p, Some(&bath), bath.temperature, &spec, record, |_| {}).expect("run");
    let frame_dt = spec.dt * spec.sample_every as f64;

    // The true tracks, and the same peaks drawn as Gaussian bumps (width a/6, so that a
    // neighbour's tail, which pulls a peak towards it, is below 1e-9)
    // on an (N·CELLS)² grid (to 6 widths, where they are below 1e-7), one field
    // every other "cycle".
    let side = N * CELLS;
    let l = N as f64;
    let cell = l / side as f64;
    let w = 1.0 / 6.0;
    let reach = (6.0 * w / cell).ceil() as isize;
    let mut truth = Vec::new();
    let mut height = Vec::new();
    let mut cycle = Vec::new();
    for (f, frame) in r.tracks.iter().enumerate() {
        let mut field = vec![0.0; side * side];
        for (id, pos) in frame.iter().enumerate() {
            truth.push(TrackRow {
                time: f as f64 * frame_dt,
                id: id as u64,
                x: pos[0],
                y: pos[1],
            });
            let (cx, cy) = (pos[0].rem_euclid(l), pos[1].rem_euclid(l));
            let (i0, j0) = ((cx / cell) as isize, (cy / cell) as isize);
            for dj in -reach..=reach {
                for di in -reach..=reach {
                    let (i, j) = (i0 + di, j0 + dj);
                    let (x, y) = ((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
                    let d2 = (x - cx).powi(2) + (y - cy).powi(2);
                    let (i, j) = (
                        i.rem_euclid(side as isize) as usize,
                        j.rem_euclid(side as isize) as usize,
                    );
                    field[j * side + i] += (-d2 / (2.0 * w * w)).exp();
                }
            }
        }
        height.extend(field);
        cycle.push(2.0 * f as f64);
    }
    let frames = cycle.len();
    let fields = HeightFields::from_parts(side, side, [l, l], height, cycle, vec![0.0; frames]);
    let opts = PeakOptions {
        from_cycle: Some(0.0),
        ..PeakOptions::default()
    };
    let tracked = PeakTracks::of_fields(&fields, &opts).expect("track");
    assert_eq!(tracked.frames, frames);
    assert!(
        (tracked.lambda - 1.0).abs() < 0.05,
        "λ = {}",
        tracked.lambda
    );
    assert_eq!(tracked.tracks, (N * N) as u64, "one track per site");
    assert_eq!(tracked.long_tracks, N * N);

    let rows: Vec<TrackRow> = tracked
        .rows
        .iter()
        .map(|(t, q)| TrackRow {
            time: *t,
            id: q.id,
            x: q.x,
            y: q.y,
        })
        .collect();
    let measured = fit_tracks(&rows).expect("fit of the tracked peaks");
    let exact = fit_tracks(&truth).expect("fit of the true tracks");
    // Frames are two cycles and `frame_dt` time units apart: f per cycle is
    // f per time unit times frame_dt / 2.
    let f_bz = measured.f_bz * 2.0 / frame_dt;
    println!(
        "f_BZ tracked {f_bz:.5}, true {:.5}, exact {:.5}; Lindemann tracked {:.5}, true {:.5}",
        exact.f_bz,
        p.f_bz(),
        measured.lindemann,
        exact.lindemann
    );
    assert!(
        (f_bz / exact.f_bz - 1.0).abs() < 0.01,
        "f_BZ {f_bz} vs {}",
        exact.f_bz
    );
    assert!(
        (measured.lindemann / exact.lindemann - 1.0).abs() < 0.01,
        "Lindemann {} vs {}",
        measured.lindemann,
        exact.lindemann
    );
    // The same rows as one crystal in the periodic box: equipartition gives
    // back K/T of the springs, as it does from the true positions.
    let crystal = crystal_modes(&rows, l).expect("crystal of the tracked peaks");
    let true_crystal = crystal_modes(&truth, l).expect("crystal of the true tracks");
    println!(
        "K1/T tracked {:.1} ± {:.1}, true tracks {:.1}, model {:.1}; K2/T {:.1} / {:.1} / {:.1}",
        crystal.k1_over_t,
        crystal.k1_over_t_err,
        true_crystal.k1_over_t,
        p.k1 / bath.temperature,
        crystal.k2_over_t,
        true_crystal.k2_over_t,
        p.k2 / bath.temperature
    );
    assert_eq!((crystal.sites, crystal.cell), (N * N, [N as i64, 0]));
    for (got, want, err) in [
        (
            crystal.k1_over_t,
            p.k1 / bath.temperature,
            crystal.k1_over_t_err,
        ),
        (
            crystal.k2_over_t,
            p.k2 / bath.temperature,
            crystal.k2_over_t_err,
        ),
    ] {
        assert!(
            (got - want).abs() < 3.0 * err,
            "{got} ± {err} against {want}"
        );
    }
    assert!(
        (crystal.k1_over_t / true_crystal.k1_over_t - 1.0).abs() < 0.01,
        "tracked {} vs true {}",
        crystal.k1_over_t,
        true_crystal.k1_over_t
    );
}
