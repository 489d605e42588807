//! The normal modes of a square crystal of tracked peaks in a periodic box: the
//! analysis for patterns simulated with periodic sides, whose peaks tile the
//! box as one crystal.
//!
//! **Geometry.** A square crystal of `N` sites fits an `L × L` periodic box only
//! as `N = m² + n²`, with primitive vectors `a1 = (L/N)(m, n)`, `a2 = (L/N)(−n, m)`
//! (then `L x̂ = m a1 − n a2` and `L ŷ = n a1 + m a2` are lattice vectors): the
//! crystal is tilted by `atan(n/m)` and `a = L/√N`. The pair `(m, n)` is the one
//! whose angle is nearest to the orientation of the peaks' bonds; each site is
//! assigned to its ideal position, and an `N` that is no sum of two squares, an
//! orientation more than 5° off, or a site more than `0.3 a` from its ideal
//! position is refused (the pattern holds defects or two domains).
//!
//! **Tracks.** Ids whose wrapped mean positions lie within `a/4` of each other
//! and that are never seen in the same frame are one site (a tracker that lost a
//! peak for a while and gave it a new id); sites seen in fewer than half of the
//! frames are dropped. A site's missing frames are filled by linear
//! interpolation in time (held at the ends) and the fraction filled is reported.
//! Displacements are taken from each site's mean position, in the crystal's
//! axes, with the whole pattern's drift (the `k = 0` mode) removed per frame.
//!
//! **Modes.** The `N` wavevectors are the box's `(2π/L)(p, q)` modulo the
//! crystal's reciprocal vectors `b1 = (2π/L)(m, n)`, `b2 = (2π/L)(−n, m)`, each
//! taken in the first Brillouin zone; `u_k = N^{−1/2} Σ u_R e^{−ik·R}` (R the
//! ideal sites), and of each pair `±k` (`u_{−k} = u_k*`) one is kept.
//!
//! **Statics.** For a harmonic lattice of central springs `K1` (nearest) and `K2`
//! (next-nearest neighbours; [`super::dispersion::dynamical_matrix`]) with
//! fluctuations at temperature `T`, equipartition gives each branch the variance
//! `⟨|ê_s·u_k|²⟩ = T/κ_s(k)`, `κ_s` the eigenvalues of `K1 M1(k) + K2 M2(k)`.
//! A peak finder adds white noise of variance `σ_n²` per component, so the
//! fitted law is `T/κ_s(k) + σ_n²`, three parameters (`K1/T`, `K2/T`, `σ_n²`) for
//! `2 × (N − 1)/2` variances. A variance's standard error comes from the mode's
//! own correlation: for a complex Gaussian amplitude `SE² = s² · 2τ/n`
//! (`τ = ½ + Σ_{t≥1} |C(t)|²` summed to the window `W ≥ 5τ`), twice that for
//! a real one (the modes at `k ≡ −k`).
//!
//! **Dynamics.** Each branch's autocorrelation over the lags after the first
//! frame (lag 0 holds the detection noise) is fitted with damped oscillators in
//! one bath, `ω₀² = (K1/m) κ_s/K1` and a common damping rate `γ`, each branch
//! weighted by the share of its variance that the statics give the lattice; each
//! branch's own frequency is fitted beside the law ([`super::oscillator`]).
//!
//! **Lindemann ratio.** Over nearest-neighbour pairs seen together,
//! `γ = ⟨|u_m − u_n|²⟩/a²`; the model's is the same average from the fitted
//! variances, `γ = (N a²)⁻¹ Σ_k (2 − cos k·a1 − cos k·a2) tr C_k`, with and
//! without the detection noise.

use nalgebra::{Matrix2, SymmetricEigen, Vector2};
use rustfft::num_complex::Complex64;
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;

use super::LatticeError;
use super::LatticeParams;
use super::dispersion::dynamical_matrix;
use super::fit::{TrackRow, TrackSet, check_jumps};
use super::oscillator::{BranchRecord, OscillatorLaw, fit_dynamics};
use crate::analysis::fit::{CurveModel, Weights, fit_curve};

/// Largest angle between the bonds' orientation and the commensurate crystal's.
const MAX_TILT_ERROR_DEG: f64 = 5.0;
/// Largest distance of a site's mean position from its ideal one, in `a`.
const MAX_SITE_OFFSET: f64 = 0.3;

/// One branch of one mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModeBranch {
    /// Wavevector in the crystal's axes (1/length).
    pub k: [f64; 2],
    /// `|k| a`.
    pub ka: f64,
    /// 0 for the softer branch, 1 for the stiffer.
    pub branch: usize,
    /// `κ_s/K1`: the branch's stiffness in units of `K1` (at the fitted `K2/K1`).
    pub stiffness: f64,
    /// The measured variance `⟨|ê_s·u_k|²⟩`.
    pub variance: f64,
    /// Its standard error (the relative error from the mode's correlation
    /// times the law's variance).
    pub variance_err: f64,
    /// The fitted law's variance `T/κ_s + σ_n²`.
    pub variance_model: f64,
    /// The branch's own angular frequency `ω₀` per unit time, at the common
    /// damping (None: not fitted).
    pub frequency: Option<f64>,
    /// Its jackknife error.
    pub frequency_err: Option<f64>,
    /// The law's, `Ω √(κ_s/K1)` at the dynamics' own `K2/K1`.
    pub frequency_model: Option<f64>,
    /// Least autocorrelation over the window (negative only if the mode swings back).
    pub autocorrelation_min: f64,
}

/// What the crystal analysis finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrystalReport {
    /// Side of the periodic box.
    pub box_side: f64,
    /// Sites.
    pub sites: usize,
    /// `(m, n)` with `m² + n² = N`.
    pub cell: [i64; 2],
    /// Lattice constant `L/√N`.
    pub lattice_constant: f64,
    /// Orientation of the crystal's axes, degrees.
    pub orientation_deg: f64,
    /// Four-fold bond order.
    pub psi4: f64,
    /// Six-fold bond order.
    pub psi6: f64,
    /// Frames and their spacing.
    pub frames: usize,
    /// Frame interval.
    pub dt: f64,
    /// Ids in the input (several may make one site; sites seen in fewer than
    /// half the frames are dropped).
    pub ids: usize,
    /// Fraction of (site, frame) slots filled by interpolation.
    pub filled_fraction: f64,
    /// `K1/T` (1/length²) and its error.
    pub k1_over_t: f64,
    /// Its standard error.
    pub k1_over_t_err: f64,
    /// `K2/T` and its error.
    pub k2_over_t: f64,
    /// Its standard error.
    pub k2_over_t_err: f64,
    /// `K2/K1`.
    pub k2_over_k1: f64,
    /// Detection-noise variance per component (length²).
    pub noise_variance: f64,
    /// χ²/dof of the variances against the harmonic law.
    pub chi2_dof: f64,
    /// Its degrees of freedom.
    pub dof: usize,
    /// Lindemann ratio over nearest-neighbour pairs seen together.
    pub lindemann: f64,
    /// The fitted harmonic lattice's, with the detection noise.
    pub lindemann_model: f64,
    /// The same without the detection noise: the peaks' own.
    pub lindemann_intrinsic: f64,
    /// Damped oscillators in one bath fitted to the modes' autocorrelations.
    pub dynamics: Option<OscillatorLaw>,
    /// Every branch.
    pub modes: Vec<ModeBranch>,
}

/// The sites as tracks: frame → unwrapped position.
type SiteTrack = BTreeMap<usize, [f64; 2]>;

fn wrap(x: f64, l: f64) -> f64 {
    x - l * (x / l).floor()
}

fn minimum_image(d: f64, l: f64) -> f64 {
    d - l * (d / l).round()
}

/// Circular mean of positions in a periodic box, in `[0, L)`.
fn periodic_mean(points: impl Iterator<Item = [f64; 2]>, l: f64) -> [f64; 2] {
    let mut s = [[0.0; 2]; 2];
    for p in points {
        for c in 0..2 {
            let ph = 2.0 * PI * p[c] / l;
            s[c][0] += ph.cos();
            s[c][1] += ph.sin();
        }
    }
    [0, 1].map(|c| wrap(l * s[c][1].atan2(s[c][0]) / (2.0 * PI), l))
}

/// Merges ids that are one site (close wrapped means, never in the same frame),
/// shifting each merged id by the box multiple that puts it on the site, and
/// keeps the sites seen in at least half the frames.
fn sites_of(
    tracks: &BTreeMap<u64, Vec<(usize, f64, f64)>>,
    frames: usize,
    l: f64,
) -> Vec<SiteTrack> {
    let mut ids: Vec<&Vec<(usize, f64, f64)>> = tracks.values().collect();
    // Longest first (stable: ties keep the ids' order).
    ids.sort_by_key(|v| std::cmp::Reverse(v.len()));
    let long = ids.iter().filter(|v| 2 * v.len() >= frames).count().max(1);
    let radius = 0.25 * l / (long as f64).sqrt();
    let mut sites: Vec<(SiteTrack, [f64; 2])> = Vec::new();
    for v in ids {
        let mean = periodic_mean(v.iter().map(|p| [p.1, p.2]), l);
        let home = sites.iter().position(|(t, c)| {
            minimum_image(mean[0] - c[0], l).hypot(minimum_image(mean[1] - c[1], l)) < radius
                && v.iter().all(|p| !t.contains_key(&p.0))
        });
        match home {
            Some(s) => {
                let (t, _) = &mut sites[s];
                let ref_pos = *t.values().next().expect("a site has a row");
                let first = v[0];
                let shift = [
                    l * ((ref_pos[0] - first.1) / l).round(),
                    l * ((ref_pos[1] - first.2) / l).round(),
                ];
                for &(f, x, y) in v {
                    t.insert(f, [x + shift[0], y + shift[1]]);
                }
            }
            None => sites.push((v.iter().map(|&(f, x, y)| (f, [x, y])).collect(), mean)),
        }
    }
    sites
        .into_iter()
        .map(|(t, _)| t)
        .filter(|t| 2 * t.len() >= frames)
        .collect()
}

/// Each site's mean (unwrapped) position.
fn site_means(sites: &[SiteTrack]) -> Vec<[f64; 2]> {
    sites
        .iter()
        .map(|t| {
            let c = t.len() as f64;
            [
                t.values().map(|p| p[0]).sum::<f64>() / c,
                t.values().map(|p| p[1]).sum::<f64>() / c,
            ]
        })
        .collect()
}

/// `⟨|u_m − u_n|²⟩/a²` over the pairs of sites whose mean positions are within
/// `1.2 a` (minimum image), each pair over the frames where both are seen.
fn pair_lindemann(sites: &[SiteTrack], means: &[[f64; 2]], l: f64, a: f64) -> Option<f64> {
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..sites.len() {
        for j in i + 1..sites.len() {
            let d = [
                minimum_image(means[j][0] - means[i][0], l),
                minimum_image(means[j][1] - means[i][1], l),
            ];
            if d[0].hypot(d[1]) >= 1.2 * a {
                continue;
            }
            for (fr, p) in &sites[i] {
                if let Some(q) = sites[j].get(fr) {
                    let du = [
                        p[0] - means[i][0] - q[0] + means[j][0],
                        p[1] - means[i][1] - q[1] + means[j][1],
                    ];
                    sum += du[0] * du[0] + du[1] * du[1];
                    count += 1;
                }
            }
        }
    }
    (count > 0).then(|| sum / count as f64 / (a * a))
}

/// The Lindemann ratio of the peaks that last, whether or not they form one
/// crystal: the sites seen in at least half the frames (ids merged as in
/// [`crystal_modes`]), `a` their median nearest-neighbour distance, pairs
/// within `1.2 a`. Returns the sites and the ratio, or None with fewer than 16
/// sites (no lattice left to index: the peaks do not last).
pub fn site_lindemann(rows: &[TrackRow], box_side: f64) -> Option<(usize, f64)> {
    let set = TrackSet::from_rows(rows).ok()?;
    let sites = sites_of(&set.tracks, set.frames, box_side);
    if sites.len() < 16 {
        return None;
    }
    let means = site_means(&sites);
    let mut nearest: Vec<f64> = (0..means.len())
        .map(|i| {
            (0..means.len())
                .filter(|&j| j != i)
                .map(|j| {
                    minimum_image(means[j][0] - means[i][0], box_side)
                        .hypot(minimum_image(means[j][1] - means[i][1], box_side))
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    nearest.sort_by(f64::total_cmp);
    let a = nearest[nearest.len() / 2];
    pair_lindemann(&sites, &means, box_side, a).map(|g| (sites.len(), g))
}

/// `N = m² + n²` with the angle of `(m, n)` nearest to `theta` (radians, modulo
/// 90°), and that angle's distance from `theta`.
fn commensurate(n_sites: usize, theta: f64) -> Option<([i64; 2], f64, f64)> {
    let n = n_sites as i64;
    let mut best: Option<([i64; 2], f64, f64)> = None;
    let r = (n as f64).sqrt().ceil() as i64;
    for m in 1..=r {
        for k in -m..=m {
            if m * m + k * k != n || k == -m {
                continue;
            }
            let angle = (k as f64).atan2(m as f64);
            let off = minimum_image(angle - theta, 0.5 * PI).abs();
            if best.is_none_or(|b| off < b.2) {
                best = Some(([m, k], angle, off));
            }
        }
    }
    best
}

/// The mode wavevectors in box units `(p, q)`: one per class of the box grid
/// modulo the crystal's reciprocal lattice, nearest to the origin, `k = 0` first;
/// with, for each, whether it is its own conjugate (`k ≡ −k`).
fn mode_classes(cell: [i64; 2]) -> Vec<([i64; 2], bool)> {
    let [m, n] = cell;
    let big = m * m + n * n;
    let key = |p: i64, q: i64| {
        (
            (p * m + q * n).rem_euclid(big),
            (-p * n + q * m).rem_euclid(big),
        )
    };
    let mut best: BTreeMap<(i64, i64), [i64; 2]> = BTreeMap::new();
    let r = m.abs() + n.abs();
    for p in -r..=r {
        for q in -r..=r {
            let e = best.entry(key(p, q)).or_insert([p, q]);
            if p * p + q * q < e[0] * e[0] + e[1] * e[1] {
                *e = [p, q];
            }
        }
    }
    let mut out: Vec<([i64; 2], bool)> = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    let mut classes: Vec<_> = best.into_iter().collect();
    classes.sort_by_key(|(_, pq)| (pq[0] * pq[0] + pq[1] * pq[1], *pq));
    for (k, pq) in classes {
        if seen.contains(&k) {
            continue;
        }
        let conj = key(-pq[0], -pq[1]);
        seen.insert(k);
        seen.insert(conj);
        out.push((pq, conj == k));
    }
    out
}

/// Normalised autocorrelation `Re⟨x(t+τ) x*(t)⟩/⟨|x|²⟩` for lags `0..=max_lag`.
fn autocorrelation(x: &[Complex64], max_lag: usize) -> Vec<f64> {
    let n = x.len();
    let c0: f64 = x.iter().map(Complex64::norm_sqr).sum::<f64>() / n as f64;
    (0..=max_lag.min(n - 1))
        .map(|lag| {
            let s: f64 = (0..n - lag).map(|t| (x[t + lag] * x[t].conj()).re).sum();
            s / (n - lag) as f64 / c0
        })
        .collect()
}

/// `τ = ½ + Σ_{t=1}^{W} C(t)²` with the smallest window `W ≥ 5τ(W)`.
fn integrated_time(c: &[f64]) -> f64 {
    let mut tau = 0.5;
    for (w, v) in c.iter().enumerate().skip(1) {
        tau += v * v;
        if w as f64 >= 5.0 * tau {
            break;
        }
    }
    tau
}

/// The variance law `T/κ_s + σ_n²` over branches indexed by `x`, with the
/// branches' `(M1, M2)` projections; parameters `K1/T`, `K2/T`, `σ_n²`.
struct VarianceLaw {
    proj: Vec<[f64; 2]>,
}

impl CurveModel for VarianceLaw {
    fn n_params(&self) -> usize {
        3
    }
    fn value(&self, x: f64, p: &[f64]) -> f64 {
        let [m1, m2] = self.proj[x as usize];
        1.0 / (p[0] * m1 + p[1] * m2) + p[2]
    }
    fn gradient(&self, x: f64, p: &[f64], g: &mut [f64]) {
        let [m1, m2] = self.proj[x as usize];
        let kappa = p[0] * m1 + p[1] * m2;
        g[0] = -m1 / (kappa * kappa);
        g[1] = -m2 / (kappa * kappa);
        g[2] = 1.0;
    }
}

/// Analyse tracks from a periodic `box_side × box_side` box (see the module docs).
pub fn crystal_modes(rows: &[TrackRow], box_side: f64) -> Result<CrystalReport, LatticeError> {
    if !(box_side.is_finite() && box_side > 0.0) {
        return Err(LatticeError::Fit(format!(
            "the periodic box side must be positive and finite, found {box_side}"
        )));
    }
    let l = box_side;
    let set = TrackSet::from_rows(rows)?;
    let (frames, dt) = (set.frames, set.dt);
    check_jumps(&set.tracks, &set.time_of)?;
    let sites = sites_of(&set.tracks, frames, l);
    let count = sites.len();
    if count < 16 {
        return Err(LatticeError::NotSquare(format!(
            "only {count} sites are seen in at least half of the {frames} frames; need 16"
        )));
    }
    let means = site_means(&sites);
    let sep = |i: usize, j: usize| {
        [
            minimum_image(means[j][0] - means[i][0], l),
            minimum_image(means[j][1] - means[i][1], l),
        ]
    };

    // Bonds, orientation, order.
    let nominal = l / (count as f64).sqrt();
    let (mut z4, mut z6, mut bonds) = ([0.0; 2], [0.0; 2], 0usize);
    let mut neighbours = vec![0usize; count];
    for i in 0..count {
        for j in i + 1..count {
            let d = sep(i, j);
            if d[0].hypot(d[1]) < 1.2 * nominal {
                let th = d[1].atan2(d[0]);
                z4[0] += (4.0 * th).cos();
                z4[1] += (4.0 * th).sin();
                z6[0] += (6.0 * th).cos();
                z6[1] += (6.0 * th).sin();
                bonds += 1;
                neighbours[i] += 1;
                neighbours[j] += 1;
            }
        }
    }
    let psi4 = z4[0].hypot(z4[1]) / bonds.max(1) as f64;
    let psi6 = z6[0].hypot(z6[1]) / bonds.max(1) as f64;
    let theta_bonds = 0.25 * z4[1].atan2(z4[0]);
    let Some((cell, theta, off)) = commensurate(count, theta_bonds) else {
        return Err(LatticeError::NotSquare(format!(
            "{count} sites cannot tile the periodic box as one square crystal (N = m² + n² has no \
             solution): the pattern holds defects or more than one domain"
        )));
    };
    if off.to_degrees() > MAX_TILT_ERROR_DEG {
        return Err(LatticeError::NotSquare(format!(
            "the peaks' bonds point at {:.1}°, but {count} sites tile the box as a crystal \
             tilted by {:.1}° (m, n = {}, {}): the pattern is not one crystal",
            theta_bonds.to_degrees(),
            theta.to_degrees(),
            cell[0],
            cell[1]
        )));
    }
    let a = l / (count as f64).sqrt();
    let (c, s) = (theta.cos(), theta.sin());
    let to_crystal = |p: [f64; 2]| [c * p[0] + s * p[1], -s * p[0] + c * p[1]];
    let a1 = [a * c, a * s];
    let a2 = [-a * s, a * c];

    // Ideal sites: the origin from the circular mean of the fractional coordinates.
    let frac: Vec<[f64; 2]> = means
        .iter()
        .map(|&p| {
            let q = to_crystal(p);
            [q[0] / a, q[1] / a]
        })
        .collect();
    let origin = [0, 1].map(|k| {
        let (cs, sn) = frac.iter().fold((0.0, 0.0), |(cs, sn), f| {
            let ph = 2.0 * PI * f[k];
            (cs + ph.cos(), sn + ph.sin())
        });
        sn.atan2(cs) / (2.0 * PI)
    });
    let mut ideal = Vec::with_capacity(count);
    let mut taken = std::collections::BTreeSet::new();
    for (i, f) in frac.iter().enumerate() {
        let idx = [(f[0] - origin[0]).round(), (f[1] - origin[1]).round()];
        let off = (f[0] - origin[0] - idx[0]).hypot(f[1] - origin[1] - idx[1]);
        if off > MAX_SITE_OFFSET {
            return Err(LatticeError::NotSquare(format!(
                "site {i} at ({:.3}, {:.3}) lies {off:.2} a from the crystal's nearest ideal site \
                 (at most {MAX_SITE_OFFSET} a): the pattern is strained or holds a defect",
                means[i][0], means[i][1]
            )));
        }
        // Sites one box translation apart, (i, j) + (m, −n) or + (n, m), are one.
        let (i_, j_) = (idx[0] as i64, idx[1] as i64);
        let key = (
            (cell[0] * i_ - cell[1] * j_).rem_euclid(count as i64),
            (cell[1] * i_ + cell[0] * j_).rem_euclid(count as i64),
        );
        let (x, y) = (origin[0] + idx[0], origin[1] + idx[1]);
        let r = [x * a1[0] + y * a2[0], x * a1[1] + y * a2[1]];
        if !taken.insert(key) {
            return Err(LatticeError::NotSquare(format!(
                "two sites fall on one ideal site near ({:.3}, {:.3}): the pattern holds a defect",
                means[i][0], means[i][1]
            )));
        }
        ideal.push(r);
    }

    // Displacements in crystal axes, gaps filled, drift removed.
    let mut filled = 0usize;
    let mut u = vec![vec![[0.0; 2]; count]; frames];
    for (i, t) in sites.iter().enumerate() {
        let seen: Vec<(usize, [f64; 2])> = t.iter().map(|(f, p)| (*f, *p)).collect();
        let mut next = 0usize;
        for (fr, row) in u.iter_mut().enumerate() {
            while next < seen.len() && seen[next].0 < fr {
                next += 1;
            }
            let p = if next < seen.len() && seen[next].0 == fr {
                seen[next].1
            } else {
                filled += 1;
                match (next.checked_sub(1).map(|k| seen[k]), seen.get(next)) {
                    (Some((f0, p0)), Some(&(f1, p1))) => {
                        let w = (fr - f0) as f64 / (f1 - f0) as f64;
                        [p0[0] + w * (p1[0] - p0[0]), p0[1] + w * (p1[1] - p0[1])]
                    }
                    (Some((_, p0)), None) => p0,
                    (None, Some(&(_, p1))) => p1,
                    (None, None) => means[i],
                }
            };
            row[i] = to_crystal([p[0] - means[i][0], p[1] - means[i][1]]);
        }
    }
    for row in &mut u {
        let d = [0, 1].map(|k| row.iter().map(|v| v[k]).sum::<f64>() / count as f64);
        for v in row.iter_mut() {
            v[0] -= d[0];
            v[1] -= d[1];
        }
    }

    let Some(lindemann) = pair_lindemann(&sites, &means, l, a) else {
        return Err(LatticeError::NotSquare(
            "no nearest-neighbour pair is ever seen together".into(),
        ));
    };

    // Mode amplitudes.
    let classes = mode_classes(cell);
    let norm = (count as f64).sqrt().recip();
    let k_of =
        |pq: [i64; 2]| to_crystal([2.0 * PI * pq[0] as f64 / l, 2.0 * PI * pq[1] as f64 / l]);
    let modes: Vec<([f64; 2], bool, Vec<[Complex64; 2]>)> = classes
        .iter()
        .skip(1)
        .map(|&(pq, real)| {
            let kb = [2.0 * PI * pq[0] as f64 / l, 2.0 * PI * pq[1] as f64 / l];
            let phase: Vec<Complex64> = ideal
                .iter()
                .map(|r| Complex64::from_polar(norm, -(kb[0] * r[0] + kb[1] * r[1])))
                .collect();
            let series = u
                .iter()
                .map(|row| {
                    let mut z = [Complex64::new(0.0, 0.0); 2];
                    for (v, ph) in row.iter().zip(&phase) {
                        z[0] += ph * v[0];
                        z[1] += ph * v[1];
                    }
                    z
                })
                .collect();
            (k_of(pq), real, series)
        })
        .collect();
    if modes.len() < 4 {
        return Err(LatticeError::Fit(format!(
            "{count} sites give {} independent modes; need 4",
            modes.len()
        )));
    }
    let unit = |k1: f64, k2: f64| LatticeParams {
        n: 2,
        a,
        m: 1.0,
        k1,
        k2,
        beta: None,
        modulation: None,
    };
    let (m1_of, m2_of) = (unit(1.0, 0.0), unit(0.0, 1.0));
    let mats: Vec<(Matrix2<f64>, Matrix2<f64>)> = modes
        .iter()
        .map(|(k, _, _)| (dynamical_matrix(&m1_of, *k), dynamical_matrix(&m2_of, *k)))
        .collect();

    // Per branch, at a ratio K2/K1: projections, variance with error, series.
    struct Branch {
        proj: [f64; 2],
        variance: f64,
        /// Relative standard error of the variance.
        rel: f64,
        series: Vec<Complex64>,
        /// Normalised autocorrelation of the series, lags up to a quarter of it.
        autocorrelation: Vec<f64>,
    }
    let branches_at = |ratio: f64| -> Vec<Branch> {
        let mut out = Vec::new();
        for ((_, real, series), (m1, m2)) in modes.iter().zip(&mats) {
            let eig = SymmetricEigen::new(m1 + m2 * ratio);
            let mut order = [0usize, 1];
            order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
            for s in order {
                let e: Vector2<f64> = eig.eigenvectors.column(s).into_owned();
                let q: Vec<Complex64> = series.iter().map(|z| z[0] * e[0] + z[1] * e[1]).collect();
                let n = q.len() as f64;
                let variance = q.iter().map(Complex64::norm_sqr).sum::<f64>() / n;
                let c = autocorrelation(&q, q.len() / 4);
                let tau = integrated_time(&c);
                let factor = if *real { 4.0 } else { 2.0 };
                out.push(Branch {
                    proj: [(e.transpose() * m1 * e)[0], (e.transpose() * m2 * e)[0]],
                    variance,
                    rel: (factor * tau / n).sqrt(),
                    series: q,
                    autocorrelation: c,
                });
            }
        }
        out
    };
    // Iteratively reweighted: each variance's error is its relative error times
    // the law's variance (errors from the measured values would weight the
    // points that scatter low the most and bias the law low), and the branches'
    // polarisations follow the fitted K2/K1.
    let mut ratio = 0.5;
    let mut params: Option<Vec<f64>> = None;
    let mut fit = None;
    for _ in 0..30 {
        let b = branches_at(ratio);
        let law = VarianceLaw {
            proj: b.iter().map(|b| b.proj).collect(),
        };
        let p0 = params.clone().unwrap_or_else(|| {
            start_values(&b.iter().map(|b| (b.proj, b.variance)).collect::<Vec<_>>())
        });
        let x: Vec<f64> = (0..b.len()).map(|i| i as f64).collect();
        let y: Vec<f64> = b.iter().map(|b| b.variance).collect();
        let e: Vec<f64> = x
            .iter()
            .zip(&b)
            .map(|(&x, b)| b.rel * law.value(x, &p0).abs())
            .collect();
        let r = fit_curve(&law, &x, &y, Weights::Absolute(&e), &p0)
            .map_err(|e| LatticeError::Fit(format!("the variances' harmonic fit: {e}")))?;
        let change = r
            .params
            .iter()
            .zip(&p0)
            .map(|(new, old)| (new - old).abs() / old.abs().max(1e-12))
            .fold(0.0, f64::max);
        ratio = r.params[1] / r.params[0];
        params = Some(r.params.clone());
        fit = Some(r);
        if change < 1e-7 {
            break;
        }
    }
    let fit = fit.expect("fitted");
    let [k1t, k2t, noise] = [fit.params[0], fit.params[1], fit.params[2]];
    let branches = branches_at(ratio);

    // Dynamics: each branch weighted by the lattice's share of its variance.
    let share = |b: &Branch| {
        let lattice = 1.0 / (k1t * b.proj[0] + k2t * b.proj[1]);
        (lattice / (lattice + noise.max(0.0))).clamp(0.0, 1.0)
    };
    let stiffness_of = |b: &Branch| b.proj[0] + ratio * b.proj[1];
    let records: Vec<BranchRecord> = branches
        .iter()
        .enumerate()
        .map(|(i, b)| BranchRecord {
            series: &b.series,
            real: modes[i / 2].1,
            projections: b.proj,
            amplitude: share(b),
        })
        .collect();
    let dynamics = fit_dynamics(&records, dt, ratio);
    let mut report_modes = Vec::with_capacity(branches.len());
    for (i, b) in branches.iter().enumerate() {
        let (k, _, _) = &modes[i / 2];
        let stiffness = stiffness_of(b);
        let own = dynamics.as_ref().and_then(|d| d.frequencies[i]);
        let variance_model = 1.0 / (k1t * b.proj[0] + k2t * b.proj[1]) + noise;
        report_modes.push(ModeBranch {
            k: *k,
            ka: k[0].hypot(k[1]) * a,
            branch: i % 2,
            stiffness,
            variance: b.variance,
            variance_err: b.rel * variance_model,
            variance_model,
            frequency: own.map(|f| f.0),
            frequency_err: own.map(|f| f.1),
            frequency_model: dynamics
                .as_ref()
                .map(|d| d.law.omega * (b.proj[0] + d.law.k2_over_k1 * b.proj[1]).sqrt()),
            autocorrelation_min: b
                .autocorrelation
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min),
        });
    }

    // The model's Lindemann ratio over all N wavevectors (both of each ±k pair).
    let (mut with_noise, mut intrinsic) = (0.0, 0.0);
    for ((k, real, _), (m1, m2)) in modes.iter().zip(&mats) {
        let weight = 2.0 - (k[0] * a).cos() - (k[1] * a).cos();
        let d = m1 * k1t + m2 * k2t;
        let Some(inv) = d.try_inverse() else {
            continue;
        };
        let copies = if *real { 1.0 } else { 2.0 };
        intrinsic += copies * weight * inv.trace();
        with_noise += copies * weight * (inv.trace() + 2.0 * noise);
    }
    let scale = (count as f64 * a * a).recip();

    Ok(CrystalReport {
        box_side: l,
        sites: count,
        cell,
        lattice_constant: a,
        orientation_deg: theta.to_degrees(),
        psi4,
        psi6,
        frames,
        dt,
        ids: set.total_ids,
        filled_fraction: filled as f64 / (frames * count) as f64,
        k1_over_t: k1t,
        k1_over_t_err: fit.errors[0],
        k2_over_t: k2t,
        k2_over_t_err: fit.errors[1],
        k2_over_k1: ratio,
        noise_variance: noise,
        chi2_dof: fit.reduced_chi2(),
        dof: fit.dof,
        lindemann,
        lindemann_model: with_noise * scale,
        lindemann_intrinsic: intrinsic * scale,
        dynamics: dynamics.map(|d| d.law),
        modes: report_modes,
    })
}

/// Starting values of the variance fit: `1/variance` against the `M1`
/// projection through the origin, `K2/T` at half of `K1/T`, no noise.
fn start_values(points: &[([f64; 2], f64)]) -> Vec<f64> {
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), (p, v)| {
        let s = p[0] + 0.5 * p[1];
        (a + s / v, b + s * s)
    });
    let k1 = sxy / sxx;
    vec![k1, 0.5 * k1, 0.0]
}

impl CrystalReport {
    /// The report as text, one finding per line.
    pub fn summary(&self) -> String {
        let mut out = format!(
            "{} sites ({} ids) in the periodic {} box: a square crystal (m, n) = ({}, {}), a = {:.4}, \
             tilted {:.2}°, psi4 {:.3}, psi6 {:.3}\n\
             {} frames every {}, {:.1}% of the site-frames filled by interpolation\n",
            self.sites,
            self.ids,
            self.box_side,
            self.cell[0],
            self.cell[1],
            self.lattice_constant,
            self.orientation_deg,
            self.psi4,
            self.psi6,
            self.frames,
            self.dt,
            100.0 * self.filled_fraction
        );
        out += &format!(
            "variances: K1/T = {:.4} ± {:.4}, K2/T = {:.4} ± {:.4} (K2/K1 = {:.3}), detection noise {:.4} \
             per component; chi2/dof {:.2} over {} dof\n",
            self.k1_over_t,
            self.k1_over_t_err,
            self.k2_over_t,
            self.k2_over_t_err,
            self.k2_over_k1,
            self.noise_variance,
            self.chi2_dof,
            self.dof
        );
        match self.dynamics {
            Some(d) => {
                out += &format!(
                    "dynamics, damped oscillators in one bath: sqrt(K1/m) = {:.5} ± {:.5} rad per time unit \
                     (f_BZ = {:.5} ± {:.5}), damping {:.5} ± {:.5}, K2/K1 = {:.3} ± {:.3}; chi2/dof {:.2} \
                     over {} lags of every branch\n",
                    d.omega,
                    d.omega_err,
                    d.f_bz,
                    d.f_bz_err,
                    d.damping,
                    d.damping_err,
                    d.k2_over_k1,
                    d.k2_over_k1_err,
                    d.chi2_dof,
                    d.points
                );
                if d.above_nyquist > 0 {
                    out += &format!(
                        "  {} branches lie above the frames' Nyquist frequency\n",
                        d.above_nyquist
                    );
                }
            }
            None => out += "dynamics: too few frames for the oscillator fit\n",
        }
        let least = self
            .modes
            .iter()
            .map(|m| m.autocorrelation_min)
            .fold(f64::INFINITY, f64::min);
        out += &format!(
            "least autocorrelation of any mode {least:.3} (an underdamped mode swings below zero)\n\
             Lindemann ratio {:.5} measured, {:.5} from the fitted springs with the noise, {:.5} without\n",
            self.lindemann, self.lindemann_model, self.lindemann_intrinsic
        );
        out
    }
}

/// The order of the peaks frame by frame, whatever their tracks: the measure of
/// melting that needs no crystal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameOrder {
    /// Frames.
    pub frames: usize,
    /// Mean peaks per frame.
    pub peaks: f64,
    /// Mean fraction of the peaks with other than four neighbours within
    /// `1.2 L/√n` (n the frame's peaks): the defects of a square crystal.
    pub defect_fraction: f64,
    /// Mean over frames of the frame's global four-fold bond order
    /// `|⟨e^{4iθ}⟩|`: near 1 for one crystal (sharp Bragg peaks), near 0 for
    /// many orientations or a liquid (a ring).
    pub psi4: f64,
}

/// The [`FrameOrder`] of the rows' frames in a periodic `box_side` box.
pub fn frame_order(rows: &[TrackRow], box_side: f64) -> FrameOrder {
    let l = box_side;
    let mut by_time: BTreeMap<u64, Vec<[f64; 2]>> = BTreeMap::new();
    for r in rows {
        by_time
            .entry(r.time.to_bits())
            .or_default()
            .push([wrap(r.x, l), wrap(r.y, l)]);
    }
    let (mut peaks, mut defects, mut psi4) = (0.0, 0.0, 0.0);
    let mut frames = 0usize;
    for points in by_time.values().filter(|p| p.len() >= 4) {
        let n = points.len();
        let reach = 1.2 * l / (n as f64).sqrt();
        let mut count = vec![0usize; n];
        let mut z = [0.0; 2];
        let mut bonds = 0usize;
        for i in 0..n {
            for j in i + 1..n {
                let d = [
                    minimum_image(points[j][0] - points[i][0], l),
                    minimum_image(points[j][1] - points[i][1], l),
                ];
                if d[0].hypot(d[1]) < reach {
                    count[i] += 1;
                    count[j] += 1;
                    let th = 4.0 * d[1].atan2(d[0]);
                    z[0] += th.cos();
                    z[1] += th.sin();
                    bonds += 1;
                }
            }
        }
        peaks += n as f64;
        defects += count.iter().filter(|&&c| c != 4).count() as f64 / n as f64;
        psi4 += z[0].hypot(z[1]) / bonds.max(1) as f64;
        frames += 1;
    }
    let f = frames.max(1) as f64;
    FrameOrder {
        frames,
        peaks: peaks / f,
        defect_fraction: defects / f,
        psi4: psi4 / f,
    }
}
