//! Damped oscillators in a white bath, fitted to the autocorrelations of a
//! crystal's normal modes: the dynamics of [`super::crystal`].
//!
//! **Law.** A mode of stiffness `κ` and mass `m` in a Langevin bath of damping
//! rate `γ` is a damped oscillator; its normalised displacement autocorrelation
//! is
//!
//! ```text
//! C(t) = e^{−γt/2} [cos ω₁t + (γ/2ω₁) sin ω₁t],   ω₁² = ω₀² − γ²/4,   ω₀² = κ/m,
//! ```
//!
//! with `cosh`, `sinh` when `ω₀ < γ/2` and `e^{−γt/2}(1 + γt/2)` between. Springs
//! `K1`, `K2` in one bath give every branch `ω₀² = Ω² σ`, where `σ = κ/K1` is its
//! stiffness in units of `K1` and `Ω² = K1/m`: three parameters `(Ω, γ, K2/K1)`
//! for all modes, the last also fitted to the variances (the polarisations are
//! the statics'). The transverse \[11\] branch then runs to `f_BZ = Ω/π` at the zone
//! edge. An overdamped lattice is the limit `γ ≫ Ω`, where only `Ω²/γ` (rates in
//! proportion to stiffness) can be seen.
//!
//! **What is measured.** Lags `1..=L`, `L` a quarter of the frames (at most
//! [`MAX_LAGS`]). The peak positions carry white detection noise of
//! variance `σ_n²`, so at lags `ℓ ≥ 1` a branch's autocorrelation is
//! `ρ(ℓ) = A C(ℓΔ)`, with `A = (T/κ)/(T/κ + σ_n²)` from the variance fit. The
//! sites' mean positions come from the record itself, which biases the sample
//! autocorrelation `r(ℓ)` of `n` frames: to first order in `1/n`,
//! `E r(ℓ) = (ρ(ℓ) − V)/(1 − V)`, where `V = n⁻¹ Σ_{|j|<n} (1 − |j|/n) ρ(j)` is
//! the variance of the mean in units of the variance. That is the law fitted.
//!
//! **Errors.** The variance of `r(ℓ)` is Bartlett's,
//! `n⁻¹ Σ_{j≥1} (ρ(ℓ+j) + ρ(ℓ−j) − 2ρ(ℓ)ρ(j))²`, evaluated on the sample
//! autocorrelation over the lags measured (errors taken on the law instead
//! would let a law that hardly decays fit by inflating them). It is halved for a complex amplitude, whose real and
//! imaginary parts are independent series. Neighbouring lags are correlated, so
//! χ² summed over them keeps its mean (one per point), which a verdict can use,
//! but not its spread. The parameters' errors therefore come from a
//! delete-one-block jackknife over [`BLOCKS`] consecutive blocks of frames.
//! The jackknife holds the statics (each branch's `A` and polarisation)
//! fixed: on synthetic underdamped crystals the estimates scatter from seed
//! to seed about 1.4 times the errors it reports.
//!
//! **Per branch.** With `γ` held at the common value, each branch's own `ω₀` is
//! fitted alone, its error from the same jackknife: the measured dispersion, to
//! set beside the law's `Ω√σ`.

use rustfft::num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;
use std::ops::Range;

use crate::analysis::fit::{CurveModel, Weights, fit_curve};

/// Blocks of frames for the jackknife.
pub const BLOCKS: usize = 8;
/// Most lags fitted per branch (a quarter of the frames up to this).
pub const MAX_LAGS: usize = 256;

/// One branch's record: its amplitude per frame and what the statics know.
#[derive(Debug, Clone, Copy)]
pub struct BranchRecord<'a> {
    /// The branch's amplitude, one per frame.
    pub series: &'a [Complex64],
    /// A real amplitude (a mode at `k ≡ −k`), one series instead of two.
    pub real: bool,
    /// Projections of the branch's polarisation on the nearest- and
    /// next-nearest-neighbour spring matrices: its stiffness is
    /// `K1 (m1 + (K2/K1) m2)`.
    pub projections: [f64; 2],
    /// Share of the measured variance that is the lattice's, `A`.
    pub amplitude: f64,
}

/// The law fitted to all branches at once.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OscillatorLaw {
    /// `Ω = √(K1/m)`, angular frequency per unit time.
    pub omega: f64,
    /// Its jackknife error.
    pub omega_err: f64,
    /// The bath's damping rate `γ` per unit time.
    pub damping: f64,
    /// Its jackknife error.
    pub damping_err: f64,
    /// `K2/K1` as the frequencies see it.
    pub k2_over_k1: f64,
    /// Its jackknife error.
    pub k2_over_k1_err: f64,
    /// `f_BZ = Ω/π`, cycles per unit time.
    pub f_bz: f64,
    /// Its error.
    pub f_bz_err: f64,
    /// χ²/dof over every branch's lags.
    pub chi2_dof: f64,
    /// Lags fitted (over all branches).
    pub points: usize,
    /// Lags per branch, from 1.
    pub lags: usize,
    /// Branches whose law frequency `Ω√σ` lies above the frames' Nyquist frequency.
    pub above_nyquist: usize,
}

/// The law and each branch's own frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamics {
    /// The common law.
    pub law: OscillatorLaw,
    /// Per branch, its own `ω₀` per unit time and the error (None: no fit).
    pub frequencies: Vec<Option<(f64, f64)>>,
}

/// `C(t)` of a damped oscillator; `w0sq`, `g` and `t` in units of the lag.
fn oscillator(w0sq: f64, g: f64, t: f64) -> f64 {
    let h = 0.5 * g;
    let d = w0sq - h * h;
    if d.abs() <= 1e-9 * (w0sq + h * h) {
        (-h * t).exp() * (1.0 + h * t)
    } else if d > 0.0 {
        let w = d.sqrt();
        (-h * t).exp() * ((w * t).cos() + h / w * (w * t).sin())
    } else {
        let w = (-d).sqrt();
        0.5 * ((1.0 + h / w) * (-(h - w) * t).exp() + (1.0 - h / w) * (-(h + w) * t).exp())
    }
}

/// One branch's sample autocorrelation, lags `1..=lags`, about the mean of the
/// frames outside `skip`, and the number of frames used.
fn sample(x: &[Complex64], lags: usize, skip: Range<usize>) -> (Vec<f64>, usize) {
    let keep = |t: &usize| !skip.contains(t);
    let n = (0..x.len()).filter(keep).count();
    let mean = (0..x.len()).filter(keep).map(|t| x[t]).sum::<Complex64>() / n as f64;
    let c0 = (0..x.len())
        .filter(keep)
        .map(|t| (x[t] - mean).norm_sqr())
        .sum::<f64>()
        / n as f64;
    let r = (1..=lags)
        .map(|lag| {
            let (mut s, mut count) = (0.0, 0usize);
            for t in (0..x.len() - lag).filter(|t| keep(t) && keep(&(t + lag))) {
                s += ((x[t + lag] - mean) * (x[t] - mean).conj()).re;
                count += 1;
            }
            s / count.max(1) as f64 / c0
        })
        .collect();
    (r, n)
}

/// A branch as the fit sees it.
struct Branch {
    projections: [f64; 2],
    amplitude: f64,
    frames: usize,
    r: Vec<f64>,
    /// Bartlett's standard errors of `r`, from the sample itself.
    errors: Vec<f64>,
}

/// Largest variance of the mean, in units of the variance, that the
/// first-order bias correction is trusted with: a law whose modes hardly
/// decay within the record is refused rather than fitted.
const MAX_MEAN_VARIANCE: f64 = 0.25;

impl Branch {
    /// Stiffness in units of `K1` at the ratio `K2/K1`.
    fn stiffness(&self, ratio: f64) -> f64 {
        self.projections[0] + ratio * self.projections[1]
    }

    /// χ² over the lags at `ω₀² = w0sq`, `γ = g` per lag; None where the
    /// mean's bias is too large to correct.
    fn chi2(&self, w0sq: f64, g: f64) -> Option<f64> {
        let v = mean_variance(w0sq, g, self.amplitude, self.frames);
        if v.is_nan() || v.abs() > MAX_MEAN_VARIANCE {
            return None;
        }
        Some(
            self.r
                .iter()
                .zip(&self.errors)
                .enumerate()
                .map(|(l, (r, s))| {
                    let rho = self.amplitude * oscillator(w0sq, g, (l + 1) as f64);
                    ((r - (rho - v) / (1.0 - v)) / s).powi(2)
                })
                .sum(),
        )
    }
}

/// `V = n⁻¹ Σ_{|j|<n} (1 − |j|/n) ρ(j)` (`ρ(0) = 1`, `ρ(j) = A C(j)`) in
/// closed form: `C(j) = Σ± a± z±^j` with `z± = e^{−h ± d}`,
/// `a± = (1 ± h/d)/2`, `d = √(h² − ω₀²)` (complex when underdamped), and
/// `Σ_{j=1}^{n−1} (1 − j/n) z^j = (z − zⁿ)/(1 − z) − z(1 − n zⁿ⁻¹ + (n − 1) zⁿ)/(n (1 − z)²)`;
/// summed term by term within 10⁻⁶ of critical damping, where `a±` diverge.
fn mean_variance(w0sq: f64, g: f64, amplitude: f64, frames: usize) -> f64 {
    let (h, n) = (0.5 * g, frames as f64);
    let d = Complex64::new(h * h - w0sq, 0.0).sqrt();
    let sum: f64 = if d.norm() <= 1e-6 * h.max(w0sq.sqrt()) {
        (1..frames)
            .map(|j| (1.0 - j as f64 / n) * oscillator(w0sq, g, j as f64))
            .sum()
    } else {
        let one = Complex64::new(1.0, 0.0);
        [1.0, -1.0]
            .iter()
            .map(|sign| {
                let a = (one + h * sign / d) * 0.5;
                let z = (-h + d * sign).exp();
                let zn = z.powu(frames as u32);
                let geometric = (z - zn) / (one - z);
                let weighted = z * (one - zn / z * n + zn * (n - 1.0)) / ((one - z) * (one - z));
                (a * (geometric - weighted / n)).re
            })
            .sum()
    };
    (1.0 + 2.0 * amplitude * sum) / n
}

/// The common law's χ² over all branches at `(ln(Ω²/γ), ln γ, K2/K1)`, rates
/// per lag: an overdamped lattice fixes the first (its rates per unit
/// stiffness) and leaves the second free, a valley along a coordinate rather
/// than across.
fn law_chi2(set: &[Branch], p: [f64; 3]) -> Option<f64> {
    let (omega_sq, g) = ((p[0] + p[1]).exp(), p[1].exp());
    set.iter().try_fold(0.0, |acc, b| {
        Some(acc + b.chi2(omega_sq * b.stiffness(p[2]), g)?)
    })
}

/// Bartlett's `n⁻¹ Σ_{j≥1} (r(ℓ+j) + r(ℓ−j) − 2 r(ℓ) r(j))²` on the sample
/// autocorrelation `r` (lags `1..`, `r(0) = 1`, zero beyond the lags measured),
/// over `series` independent series of `frames` frames.
fn bartlett(r: &[f64], frames: usize, series: f64) -> Vec<f64> {
    let at = |j: i64| match j.unsigned_abs() as usize {
        0 => 1.0,
        j => r.get(j - 1).copied().unwrap_or(0.0),
    };
    let m = r.len() as i64;
    (1..=m)
        .map(|l| {
            let w: f64 = (1..=m)
                .map(|j| (at(l + j) + at(l - j) - 2.0 * at(l) * at(j)).powi(2))
                .sum();
            (w / (series * frames as f64)).sqrt().max(1e-6)
        })
        .collect()
}

/// Most rounds of the compass search.
const MAX_ROUNDS: usize = 2000;

/// Where a search starts: the best point of a `grid^D` grid over the box, or a
/// point already near the minimum (a jackknife sample's, from the whole
/// record's), searched with an eighth of that grid's spacing.
#[derive(Clone, Copy)]
enum Start<const D: usize> {
    Grid,
    Near([f64; D]),
}

/// Grid points per coordinate.
const GRID: usize = 16;
/// Compass steps below this (in `ln` of the parameters) end the search.
const TOLERANCE: f64 = 1e-3;

/// Minimise `f` over the box `lo..hi` in each coordinate by compass search
/// from `start`; the minimum and its value.
fn minimise<const D: usize>(
    f: impl Fn([f64; D]) -> Option<f64>,
    lo: [f64; D],
    hi: [f64; D],
    start: Start<D>,
) -> Option<([f64; D], f64)> {
    let score = |p: [f64; D]| f(p).filter(|v| v.is_finite()).unwrap_or(f64::INFINITY);
    let spacing: [f64; D] = std::array::from_fn(|d| (hi[d] - lo[d]) / (GRID - 1) as f64);
    let (mut best, mut step) = match start {
        Start::Near(p) => ((p, score(p)), spacing.map(|s| s / 8.0)),
        Start::Grid => ((lo, f64::INFINITY), spacing),
    };
    let grid = if matches!(start, Start::Grid) {
        GRID
    } else {
        0
    };
    for index in 0..grid.pow(D as u32) {
        let mut p = lo;
        let mut rest = index;
        for d in 0..D {
            p[d] = lo[d] + (hi[d] - lo[d]) * (rest % grid) as f64 / (grid - 1) as f64;
            rest /= grid;
        }
        let v = score(p);
        if v < best.1 {
            best = (p, v);
        }
    }
    if !best.1.is_finite() {
        return None;
    }
    let mut rounds = 0;
    while step.iter().any(|s| *s > TOLERANCE) && rounds < MAX_ROUNDS {
        rounds += 1;
        let mut moved = false;
        for d in 0..D {
            for sign in [1.0, -1.0] {
                let mut p = best.0;
                p[d] = (p[d] + sign * step[d]).clamp(lo[d], hi[d]);
                let v = score(p);
                if v < best.1 {
                    best = (p, v);
                    moved = true;
                }
            }
        }
        // Grow along a valley, shrink at a minimum.
        let factor = if moved { 1.5 } else { 0.5 };
        step.iter_mut().for_each(|s| *s *= factor);
    }
    Some(best)
}

/// `√((G − 1)/G Σ (θ_b − θ̄)²)` of the block estimates.
fn jackknife(values: &[f64]) -> f64 {
    let g = values.len() as f64;
    let mean = values.iter().sum::<f64>() / g;
    ((g - 1.0) / g * values.iter().map(|v| (v - mean).powi(2)).sum::<f64>()).sqrt()
}

fn branches(records: &[BranchRecord], lags: usize, skip: Range<usize>) -> Vec<Branch> {
    records
        .iter()
        .map(|m| {
            let (r, frames) = sample(m.series, lags, skip.clone());
            let series = if m.real { 1.0 } else { 2.0 };
            Branch {
                projections: m.projections,
                amplitude: m.amplitude,
                frames,
                errors: bartlett(&r, frames, series),
                r,
            }
        })
        .collect()
}

/// The common law over every branch's lags as a curve for
/// [`fit_curve`], to polish the compass search's minimum: `x` indexes the
/// `(branch, lag)` points, the parameters are those of [`law_chi2`].
struct LawCurve<'a> {
    set: &'a [Branch],
    points: Vec<(usize, usize)>,
}

impl LawCurve<'_> {
    fn measured(&self) -> (Vec<f64>, Vec<f64>) {
        self.points
            .iter()
            .map(|&(b, l)| (self.set[b].r[l - 1], self.set[b].errors[l - 1]))
            .unzip()
    }
}

impl CurveModel for LawCurve<'_> {
    fn n_params(&self) -> usize {
        3
    }

    fn value(&self, x: f64, p: &[f64]) -> f64 {
        let (b, l) = self.points[x as usize];
        let branch = &self.set[b];
        let (omega_sq, g) = ((p[0] + p[1]).exp(), p[1].exp());
        let w0sq = omega_sq * branch.stiffness(p[2]);
        let v = mean_variance(w0sq, g, branch.amplitude, branch.frames);
        (branch.amplitude * oscillator(w0sq, g, l as f64) - v) / (1.0 - v)
    }

    fn gradient(&self, x: f64, p: &[f64], grad: &mut [f64]) {
        for j in 0..3 {
            let h = 1e-6 * p[j].abs().max(1e-3);
            let (mut up, mut down) = (p.to_vec(), p.to_vec());
            up[j] += h;
            down[j] -= h;
            grad[j] = (self.value(x, &up) - self.value(x, &down)) / (2.0 * h);
        }
    }
}

/// The law's minimum: compass search from `start`, then Levenberg–Marquardt
/// from there (kept only where it lowers χ² inside the box).
fn fit_law(set: &[Branch], lo: [f64; 3], hi: [f64; 3], start: Start<3>) -> Option<([f64; 3], f64)> {
    let (p, chi2) = minimise(|q| law_chi2(set, q), lo, hi, start)?;
    let lags = set.first()?.r.len();
    let curve = LawCurve {
        set,
        points: (0..set.len())
            .flat_map(|b| (1..=lags).map(move |l| (b, l)))
            .collect(),
    };
    let (y, errors) = curve.measured();
    let x: Vec<f64> = (0..y.len()).map(|i| i as f64).collect();
    let polished = fit_curve(&curve, &x, &y, Weights::Absolute(&errors), &p)
        .ok()
        .and_then(|r| {
            let q = [r.params[0], r.params[1], r.params[2]];
            let inside = (0..3).all(|d| (lo[d]..=hi[d]).contains(&q[d]));
            let chi2 = law_chi2(set, q)?;
            inside.then_some((q, chi2))
        });
    Some(match polished {
        Some((q, c)) if c < chi2 => (q, c),
        _ => (p, chi2),
    })
}

/// Largest `K2/K1` searched.
const MAX_RATIO: f64 = 4.0;

/// The search box of `(ln(Ω²/γ), ln γ, K2/K1)` per lag: `γ` from 10⁻⁴ to 10²
/// per lag, `Ω²/γ` such that `ω₀` runs from 10⁻³ of a radian per lag to 2π at
/// the stiffest branch (beyond that the sampled law repeats) at either end of
/// `γ`, `K2/K1` from 0 to [`MAX_RATIO`].
fn bounds(stiffest: f64) -> ([f64; 3], [f64; 3]) {
    let (g_lo, g_hi) = ((1e-4f64).ln(), (1e2f64).ln());
    (
        [(1e-6f64).ln() - g_hi, g_lo, 0.0],
        [(4.0 * PI * PI / stiffest).ln() - g_lo, g_hi, MAX_RATIO],
    )
}

/// Each branch's own `ln ω₀²` per lag at the damping `g` per lag.
/// (`near`: the whole record's, to start a jackknife sample's search from).
fn own_frequencies(set: &[Branch], g: f64, near: Option<&[Option<f64>]>) -> Vec<Option<f64>> {
    set.iter()
        .enumerate()
        .map(|(i, b)| {
            let start = match near {
                Some(w) => Start::Near([w[i]?]),
                None => Start::Grid,
            };
            let (p, _) = minimise(
                |[w]| b.chi2(w.exp(), g),
                [(1e-6f64).ln()],
                [(4.0 * PI * PI).ln()],
                start,
            )?;
            Some(p[0])
        })
        .collect()
}

/// Fit the law to every branch and each branch's own frequency; `dt` is the
/// frame interval, `ratio` the statics' `K2/K1`, where the search over `K2/K1`
/// starts (the grid covers `Ω²/γ` and `γ` at that ratio). None with fewer
/// than two branches or eight frames per block, or where no law lets the
/// modes decay within the record.
pub fn fit_dynamics(records: &[BranchRecord], dt: f64, ratio: f64) -> Option<Dynamics> {
    let frames = records.first()?.series.len();
    if records.len() < 2 || frames < 8 * BLOCKS {
        return None;
    }
    let lags = (frames / 4).min(MAX_LAGS);
    let full = branches(records, lags, 0..0);
    let stiffest = full
        .iter()
        .map(|b| b.stiffness(MAX_RATIO))
        .fold(0.0, f64::max);
    let (lo, hi) = bounds(stiffest.max(1e-9));
    let ratio = ratio.clamp(0.0, MAX_RATIO);
    let ([q0, q1], _) = minimise(
        |[q0, q1]| law_chi2(&full, [q0, q1, ratio]),
        [lo[0], lo[1]],
        [hi[0], hi[1]],
        Start::Grid,
    )?;
    let (p, chi2) = fit_law(&full, lo, hi, Start::Near([q0, q1, ratio]))?;
    let own = own_frequencies(&full, p[1].exp(), None);

    // Delete-one-block jackknife.
    let block = frames / BLOCKS;
    let (mut omegas, mut dampings, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let mut own_estimates: Vec<Vec<f64>> = vec![Vec::new(); full.len()];
    for j in 0..BLOCKS {
        let part = branches(records, lags, j * block..(j + 1) * block);
        let (q, _) = fit_law(&part, lo, hi, Start::Near(p))?;
        omegas.push((0.5 * (q[0] + q[1])).exp() / dt);
        dampings.push(q[1].exp() / dt);
        ratios.push(q[2]);
        for (b, w) in own_frequencies(&part, q[1].exp(), Some(&own))
            .into_iter()
            .enumerate()
        {
            if let Some(w) = w {
                own_estimates[b].push((0.5 * w).exp() / dt);
            }
        }
    }
    let omega = (0.5 * (p[0] + p[1])).exp() / dt;
    let omega_err = jackknife(&omegas);
    let points = full.len() * lags;
    let frequencies = own
        .iter()
        .zip(&own_estimates)
        .map(|(w, est)| {
            let w = (*w)?;
            (est.len() == BLOCKS).then(|| ((0.5 * w).exp() / dt, jackknife(est)))
        })
        .collect();
    Some(Dynamics {
        law: OscillatorLaw {
            omega,
            omega_err,
            damping: p[1].exp() / dt,
            damping_err: jackknife(&dampings),
            k2_over_k1: p[2],
            k2_over_k1_err: jackknife(&ratios),
            f_bz: omega / PI,
            f_bz_err: omega_err / PI,
            chi2_dof: chi2 / (points - 2) as f64,
            points,
            lags,
            above_nyquist: full
                .iter()
                .filter(|b| (p[0] + p[1]).exp() * b.stiffness(p[2]) > PI * PI)
                .count(),
        },
        frequencies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closed_form_variance_of_the_mean_is_the_sum() {
        for (w0sq, g) in [(0.3, 0.2), (0.01, 2.0), (0.25, 1.0 + 1e-3), (2.0, 0.05)] {
            let frames = 300;
            let n = frames as f64;
            let direct = (1.0
                + 2.0
                    * 0.7
                    * (1..frames)
                        .map(|j| (1.0 - j as f64 / n) * oscillator(w0sq, g, j as f64))
                        .sum::<f64>())
                / n;
            let closed = mean_variance(w0sq, g, 0.7, frames);
            assert!(
                (closed - direct).abs() < 1e-12,
                "ω₀² {w0sq}, γ {g}: {closed} against {direct}"
            );
        }
    }

    #[test]
    fn oscillator_is_continuous_through_critical_damping() {
        // ω₀ = 0.5 per lag: critical at γ = 1.
        for t in [0.5, 2.0, 7.0] {
            let c = oscillator(0.25, 1.0, t);
            for g in [1.0 - 1e-5, 1.0 + 1e-5] {
                assert!((oscillator(0.25, g, t) - c).abs() < 1e-4, "t {t}, γ {g}");
            }
        }
        // Undamped: a cosine; C(0) = 1 and C'(0) = 0 in every regime.
        assert!((oscillator(1.0, 0.0, 2.0) - 2f64.cos()).abs() < 1e-12);
        for (w, g) in [(1.0, 0.3), (0.01, 3.0), (0.25, 1.0)] {
            assert!((oscillator(w, g, 0.0) - 1.0).abs() < 1e-12);
            let slope = (oscillator(w, g, 1e-6) - 1.0) / 1e-6;
            assert!(slope.abs() < 1e-4, "C'(0) = {slope} at ω₀² {w}, γ {g}");
        }
    }
}
