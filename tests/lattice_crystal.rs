//! `lattice fit --periodic`: the normal modes of a square crystal tilted in a
//! periodic box, on tracks whose answer is known — an overdamped harmonic
//! lattice of central springs (K1, K2) in a white bath, simulated on the
//! crystal's own sites, with white detection noise added to each position.

use rand_distr::{Distribution, Normal};
use shaken::lattice::crystal::crystal_modes;
use shaken::lattice::fit::TrackRow;
use shaken::seed::rng;

/// The `m² + n²` ideal sites of the crystal `(m, n)` in an `l × l` box.
fn sites(cell: [i64; 2], l: f64) -> Vec<[f64; 2]> {
    let n = cell[0] * cell[0] + cell[1] * cell[1];
    let s = l / n as f64;
    let (a1, a2) = (
        [s * cell[0] as f64, s * cell[1] as f64],
        [-s * cell[1] as f64, s * cell[0] as f64],
    );
    let mut out: Vec<[f64; 2]> = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            let p = [
                (0.3 + i as f64 * a1[0] + j as f64 * a2[0]).rem_euclid(l),
                (0.7 + i as f64 * a1[1] + j as f64 * a2[1]).rem_euclid(l),
            ];
            let near = |q: &[f64; 2]| {
                let d = |x: f64| x - l * (x / l).round();
                d(p[0] - q[0]).hypot(d(p[1] - q[1])) < 1e-6 * l
            };
            if !out.iter().any(near) {
                out.push(p);
            }
        }
    }
    assert_eq!(out.len() as i64, n);
    out
}

/// Springs of the crystal: `(i, j, unit vector from i to j, constant)`.
fn springs(
    pos: &[[f64; 2]],
    l: f64,
    a: f64,
    k1: f64,
    k2: f64,
) -> Vec<(usize, usize, [f64; 2], f64)> {
    let d = |x: f64| x - l * (x / l).round();
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let v = [d(pos[j][0] - pos[i][0]), d(pos[j][1] - pos[i][1])];
            let r = v[0].hypot(v[1]);
            let k = if (r - a).abs() < 1e-6 * a {
                k1
            } else if (r - a * std::f64::consts::SQRT_2).abs() < 1e-6 * a {
                k2
            } else {
                continue;
            };
            out.push((i, j, [v[0] / r, v[1] / r], k));
        }
    }
    out
}

struct Crystal {
    cell: [i64; 2],
    l: f64,
    k1: f64,
    k2: f64,
    temperature: f64,
    damping: f64,
    noise: f64,
    frames: usize,
    frame_dt: f64,
}

/// Overdamped Langevin dynamics `γ du = F dt + √(2Tγ dt) ξ` of the crystal,
/// sampled every `frame_dt` with white noise of `noise` (standard deviation)
/// added to each position.
fn tracks(c: &Crystal, seed: u64) -> Vec<TrackRow> {
    let pos = sites(c.cell, c.l);
    let a = c.l / (pos.len() as f64).sqrt();
    let bonds = springs(&pos, c.l, a, c.k1, c.k2);
    let mut g = rng(seed, 0);
    let normal = Normal::new(0.0, 1.0).expect("normal");
    let sub = 40;
    let h = c.frame_dt / sub as f64;
    let kick = (2.0 * c.temperature * h / c.damping).sqrt();
    let mut u = vec![[0.0; 2]; pos.len()];
    let mut rows = Vec::new();
    let warm = 200;
    for frame in 0..warm + c.frames {
        for _ in 0..sub {
            let mut f = vec![[0.0; 2]; pos.len()];
            for &(i, j, e, k) in &bonds {
                let s = e[0] * (u[j][0] - u[i][0]) + e[1] * (u[j][1] - u[i][1]);
                for q in 0..2 {
                    f[i][q] += k * s * e[q];
                    f[j][q] -= k * s * e[q];
                }
            }
            for (ui, fi) in u.iter_mut().zip(&f) {
                for q in 0..2 {
                    ui[q] += h * fi[q] / c.damping + kick * normal.sample(&mut g);
                }
            }
        }
        if frame >= warm {
            for (id, (p, d)) in pos.iter().zip(&u).enumerate() {
                rows.push(TrackRow {
                    time: (frame - warm) as f64 * c.frame_dt,
                    id: id as u64,
                    x: p[0] + d[0] + c.noise * normal.sample(&mut g),
                    y: p[1] + d[1] + c.noise * normal.sample(&mut g),
                });
            }
        }
    }
    rows
}

fn tilted() -> Crystal {
    Crystal {
        cell: [7, 3],
        l: 100.0,
        k1: 1.0,
        k2: 0.4,
        temperature: 0.02,
        damping: 4.0,
        noise: 0.03,
        frames: 600,
        frame_dt: 1.0,
    }
}

#[test]
fn a_tilted_harmonic_crystal_gives_back_its_springs_noise_and_rates() {
    let c = tilted();
    let r = crystal_modes(&tracks(&c, 11), c.l).expect("a crystal");
    assert_eq!(r.sites, 58);
    assert_eq!(r.cell, [7, 3]);
    assert!((r.orientation_deg - 3f64.atan2(7.0).to_degrees()).abs() < 1e-9);
    assert!(r.psi4 > 0.95, "psi4 {}", r.psi4);
    // Statics: K/T within three standard errors, the law acceptable.
    let (k1t, k2t) = (c.k1 / c.temperature, c.k2 / c.temperature);
    assert!(
        (r.k1_over_t - k1t).abs() < 3.0 * r.k1_over_t_err,
        "K1/T {} ± {} against {k1t}",
        r.k1_over_t,
        r.k1_over_t_err
    );
    assert!(
        (r.k2_over_t - k2t).abs() < 3.0 * r.k2_over_t_err,
        "K2/T {} ± {} against {k2t}",
        r.k2_over_t,
        r.k2_over_t_err
    );
    assert!(
        (r.noise_variance / (c.noise * c.noise) - 1.0).abs() < 0.3,
        "noise {} against {}",
        r.noise_variance,
        c.noise * c.noise
    );
    assert!(r.chi2_dof < 2.0, "variance chi2/dof {}", r.chi2_dof);
    // Dynamics: overdamped springs relax at r = κ/γ, so c = K1/γ.
    let springs = r.springs.expect("rates");
    assert!(
        springs.chi2_dof < 2.0,
        "springs chi2/dof {}",
        springs.chi2_dof
    );
    assert!(
        (springs.value / (c.k1 / c.damping) - 1.0).abs() < 0.1,
        "c {} against {}",
        springs.value,
        c.k1 / c.damping
    );
    let common = r.common.expect("rates");
    assert!(
        common.chi2_dof > 5.0,
        "a common rate fits: {}",
        common.chi2_dof
    );
    // Lindemann ratio: the fitted springs reproduce the measured one.
    assert!(
        (r.lindemann_model / r.lindemann - 1.0).abs() < 0.1,
        "Lindemann {} model {}",
        r.lindemann,
        r.lindemann_model
    );
}

#[test]
fn an_axis_aligned_crystal_and_a_track_split_in_two_ids_are_one_crystal() {
    let c = Crystal {
        cell: [8, 0],
        l: 80.0,
        frames: 200,
        ..tilted()
    };
    let mut rows = tracks(&c, 3);
    // Site 5 loses its peak for frames 90–99 and comes back as id 1000.
    rows.retain(|r| !(r.id == 5 && (90.0..100.0).contains(&r.time)));
    for r in rows.iter_mut().filter(|r| r.id == 5 && r.time >= 100.0) {
        r.id = 1000;
    }
    let r = crystal_modes(&rows, c.l).expect("a crystal");
    assert_eq!((r.sites, r.cell, r.ids), (64, [8, 0], 65));
    assert!(r.orientation_deg.abs() < 1e-9);
    assert!((r.filled_fraction - 10.0 / (64.0 * 200.0)).abs() < 1e-12);
}

#[test]
fn defects_and_strain_are_refused_by_name() {
    let c = Crystal {
        frames: 64,
        ..tilted()
    };
    let rows = tracks(&c, 5);
    // A missing site: 57 is no sum of two squares.
    let missing: Vec<TrackRow> = rows.iter().copied().filter(|r| r.id != 7).collect();
    let e = crystal_modes(&missing, c.l)
        .expect_err("57 sites")
        .to_string();
    assert!(e.contains("57 sites cannot tile"), "{e}");
    // A site pushed 0.4 a off its place.
    let a = c.l / 58f64.sqrt();
    let shifted: Vec<TrackRow> = rows
        .iter()
        .map(|r| TrackRow {
            x: if r.id == 7 { r.x + 0.4 * a } else { r.x },
            ..*r
        })
        .collect();
    let e = crystal_modes(&shifted, c.l)
        .expect_err("strained")
        .to_string();
    assert!(e.contains("from the crystal's nearest ideal site"), "{e}");
    let e = crystal_modes(&rows, -1.0).expect_err("bad box").to_string();
    assert!(e.contains("must be positive"), "{e}");
}
