//! `lattice fit --periodic`: the normal modes of a square crystal tilted in a
//! periodic box, on tracks whose answer is known — a harmonic lattice of
//! central springs (K1, K2) in a white bath, overdamped or with inertia,
//! simulated on the crystal's own sites, with white detection noise added to
//! each position.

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
    /// None: overdamped, `damping` the friction coefficient; Some(m): masses
    /// `m` and `damping` the rate γ of the bath.
    mass: Option<f64>,
    noise: f64,
    frames: usize,
    frame_dt: f64,
}

/// Langevin dynamics of the crystal, overdamped (`γ du = F dt + √(2Tγ dt) ξ`)
/// or with inertia (`m dv = F dt − mγ v dt + √(2mγT dt) ξ`, split as kick,
/// drift, exact Ornstein–Uhlenbeck velocity step, drift, kick), sampled every
/// `frame_dt` with white noise of `noise` (standard deviation) added to each
/// position.
fn tracks(c: &Crystal, seed: u64) -> Vec<TrackRow> {
    let pos = sites(c.cell, c.l);
    let a = c.l / (pos.len() as f64).sqrt();
    let bonds = springs(&pos, c.l, a, c.k1, c.k2);
    let mut g = rng(seed, 0);
    let normal = Normal::new(0.0, 1.0).expect("normal");
    let sub = 40;
    let h = c.frame_dt / sub as f64;
    let kick = (2.0 * c.temperature * h / c.damping).sqrt();
    let forces = |u: &[[f64; 2]]| {
        let mut f = vec![[0.0; 2]; u.len()];
        for &(i, j, e, k) in &bonds {
            let s = e[0] * (u[j][0] - u[i][0]) + e[1] * (u[j][1] - u[i][1]);
            for q in 0..2 {
                f[i][q] += k * s * e[q];
                f[j][q] -= k * s * e[q];
            }
        }
        f
    };
    let mut u = vec![[0.0; 2]; pos.len()];
    let mut v = vec![[0.0; 2]; pos.len()];
    let mut rows = Vec::new();
    let warm = 200;
    for frame in 0..warm + c.frames {
        for _ in 0..sub {
            match c.mass {
                None => {
                    let f = forces(&u);
                    for (ui, fi) in u.iter_mut().zip(&f) {
                        for q in 0..2 {
                            ui[q] += h * fi[q] / c.damping + kick * normal.sample(&mut g);
                        }
                    }
                }
                Some(m) => {
                    let decay = (-c.damping * h).exp();
                    let spread = (c.temperature / m * (1.0 - decay * decay)).sqrt();
                    let f = forces(&u);
                    for i in 0..u.len() {
                        for q in 0..2 {
                            v[i][q] += 0.5 * h * f[i][q] / m;
                            u[i][q] += 0.5 * h * v[i][q];
                            v[i][q] = decay * v[i][q] + spread * normal.sample(&mut g);
                            u[i][q] += 0.5 * h * v[i][q];
                        }
                    }
                    let f = forces(&u);
                    for i in 0..u.len() {
                        for q in 0..2 {
                            v[i][q] += 0.5 * h * f[i][q] / m;
                        }
                    }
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
        mass: None,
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
    // Dynamics: overdamped springs relax at r = κ/γ, so only Ω²/γ = K1/γ is
    // seen, and the oscillator law must find it.
    let d = r.dynamics.expect("dynamics");
    assert!(d.chi2_dof < 1.5, "dynamics chi2/dof {}", d.chi2_dof);
    let rate = d.omega * d.omega / d.damping;
    assert!(
        (rate / (c.k1 / c.damping) - 1.0).abs() < 0.1,
        "K1/γ {rate} against {}",
        c.k1 / c.damping
    );
    assert!(
        d.omega < 0.5 * d.damping,
        "overdamped: Ω {} γ {}",
        d.omega,
        d.damping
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
fn an_underdamped_crystal_gives_back_its_frequency_damping_and_dispersion() {
    // Ω = √(K1/m) = 1 and γ = 0.5 per unit time: the soft modes oscillate a
    // few times before they decay, the stiffest (ω₀ ≈ 2.5) stays below the
    // frames' Nyquist frequency π/0.5.
    let c = Crystal {
        damping: 0.5,
        mass: Some(1.0),
        frame_dt: 0.5,
        ..tilted()
    };
    let omega = (c.k1 / c.mass.expect("mass")).sqrt();
    let mut omegas = Vec::new();
    for seed in 21..25 {
        let r = crystal_modes(&tracks(&c, seed), c.l).expect("a crystal");
        let d = r.dynamics.expect("dynamics");
        assert!(d.chi2_dof < 1.5, "seed {seed}: chi2/dof {}", d.chi2_dof);
        assert!(
            (d.omega / omega - 1.0).abs() < 0.03,
            "seed {seed}: Ω {} ± {} against {omega}",
            d.omega,
            d.omega_err
        );
        assert!(
            (d.damping / c.damping - 1.0).abs() < 0.1,
            "seed {seed}: γ {} ± {} against {}",
            d.damping,
            d.damping_err,
            c.damping
        );
        assert!(
            (d.k2_over_k1 / (c.k2 / c.k1) - 1.0).abs() < 0.1,
            "seed {seed}: K2/K1 {} ± {} against {}",
            d.k2_over_k1,
            d.k2_over_k1_err,
            c.k2 / c.k1
        );
        assert_eq!(d.above_nyquist, 0);
        omegas.push((d.omega, d.omega_err));
        // Each branch's own frequency against the true ω₀ = Ω √(κ/K1): the
        // pulls are of order one.
        let pulls: Vec<f64> = r
            .modes
            .iter()
            .filter_map(|m| {
                let (f, e) = (m.frequency?, m.frequency_err?);
                Some((f - omega * m.stiffness.sqrt()) / e)
            })
            .collect();
        assert!(
            pulls.len() >= 50,
            "seed {seed}: {} branches fitted",
            pulls.len()
        );
        let within = pulls.iter().filter(|p| p.abs() < 3.0).count();
        assert!(
            within as f64 >= 0.9 * pulls.len() as f64,
            "seed {seed}: {within} of {} own frequencies within 3 errors",
            pulls.len()
        );
    }
    // No bias: the seeds' mean Ω within three of its standard errors, and the
    // jackknife's errors of the size of the seeds' scatter (within a factor 3).
    let n = omegas.len() as f64;
    let mean = omegas.iter().map(|o| o.0).sum::<f64>() / n;
    let scatter = (omegas.iter().map(|o| (o.0 - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let reported = omegas.iter().map(|o| o.1).sum::<f64>() / n;
    assert!(
        (mean - omega).abs() < 3.0 * scatter / n.sqrt(),
        "mean Ω {mean} against {omega}, scatter {scatter}"
    );
    assert!(
        (scatter / reported) > 1.0 / 3.0 && (scatter / reported) < 3.0,
        "scatter {scatter} against the reported {reported}"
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
