//! Dispersion from time series: space–time Fourier transform, peak frequency per
//! wavevector, and least-squares fits of the branch amplitudes.
//!
//! The displacement field on an `L × L` grid of sites is Fourier transformed in space
//! each frame (`u_k = L⁻¹ Σ_R u_R e^{−i k·R}`, [`Fft2`]: rows then columns), the
//! component along a polarisation is kept for the requested wavevectors, and each of
//! those series is Fourier transformed in time with a Hann window. The power at `±f`
//! is summed (a real field has both), spectra of symmetry-equivalent wavevectors are
//! averaged, weighted by `f²` (the velocity spectrum), and the peak is located by a
//! Gaussian (log-parabola) fit to the three highest bins of a lightly smoothed spectrum.

use rustfft::{FftPlanner, num_complex::Complex64};
use std::f64::consts::PI;

use super::LatticeError;
use super::LatticeParams;
use super::dispersion::{Direction, frequency_along};
use crate::analysis::spectrum::Fft2;

/// A wavevector on the `L × L` grid, `k = (2π/(L a)) (jx, jy)`, with the polarisation
/// whose amplitude is recorded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// Grid indices (may be negative; taken modulo L).
    pub j: [i64; 2],
    /// Unit polarisation.
    pub pol: [f64; 2],
}

/// A group of symmetry-equivalent probes that share one branch point.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeGroup {
    /// Direction of the branch.
    pub dir: Direction,
    /// `true` for the transverse branch, `false` for the longitudinal.
    pub transverse: bool,
    /// Step along the direction (`k = step · 2π/(L a)` along \[10\], `step · 2π√2/(L a)`
    /// along \[11\]).
    pub step: usize,
    /// The equivalent probes.
    pub probes: Vec<Probe>,
}

impl ProbeGroup {
    /// `|k|` of the group on an `l`-site grid of spacing `a`.
    pub fn k(&self, l: usize, a: f64) -> f64 {
        let base = 2.0 * PI * self.step as f64 / (l as f64 * a);
        match self.dir {
            Direction::D10 => base,
            Direction::D11 => base * std::f64::consts::SQRT_2,
        }
    }
}

/// All groups along `dir` for steps `1..=l/2`, both polarisations, each with its four
/// symmetry-equivalent wavevectors (the square's rotations by 90°).
pub fn probe_groups(dir: Direction, l: usize) -> Vec<ProbeGroup> {
    let mut groups = Vec::new();
    for transverse in [true, false] {
        for step in 1..=l / 2 {
            let s = step as i64;
            let u = dir.unit();
            let pol0 = if transverse { dir.transverse() } else { u };
            let base = match dir {
                Direction::D10 => [s, 0],
                Direction::D11 => [s, s],
            };
            // Rotations by 90°: (x, y) → (−y, x), applied to k and polarisation.
            let mut probes = Vec::new();
            let (mut j, mut pol) = (base, pol0);
            for _ in 0..4 {
                probes.push(Probe { j, pol });
                j = [-j[1], j[0]];
                pol = [-pol[1], pol[0]];
            }
            groups.push(ProbeGroup {
                dir,
                transverse,
                step,
                probes,
            });
        }
    }
    groups
}

/// Records `u_k · pol` for a list of probes, one complex number per probe per frame.
pub struct ModeRecorder {
    l: usize,
    probes: Vec<Probe>,
    fft: Fft2,
    gx: Vec<Complex64>,
    gy: Vec<Complex64>,
    /// `series[p][frame]`.
    series: Vec<Vec<Complex64>>,
}

impl ModeRecorder {
    /// A recorder for an `l × l` grid.
    pub fn new(l: usize, probes: Vec<Probe>) -> Self {
        let count = probes.len();
        Self {
            l,
            probes,
            fft: Fft2::new(l, l),
            gx: vec![Complex64::new(0.0, 0.0); l * l],
            gy: vec![Complex64::new(0.0, 0.0); l * l],
            series: vec![Vec::new(); count],
        }
    }

    /// Add one frame of displacements (`y * l + x`; length `l²`).
    pub fn record(&mut self, u: &[[f64; 2]]) {
        for ((gx, gy), u) in self.gx.iter_mut().zip(self.gy.iter_mut()).zip(u) {
            *gx = Complex64::new(u[0], 0.0);
            *gy = Complex64::new(u[1], 0.0);
        }
        self.fft.forward(&mut self.gx);
        self.fft.forward(&mut self.gy);
        let l = self.l as i64;
        let norm = 1.0 / self.l as f64;
        for (probe, series) in self.probes.iter().zip(self.series.iter_mut()) {
            let x = probe.j[0].rem_euclid(l) as usize;
            let y = probe.j[1].rem_euclid(l) as usize;
            let i = y * self.l + x;
            series.push((self.gx[i] * probe.pol[0] + self.gy[i] * probe.pol[1]) * norm);
        }
    }

    /// The recorded series, one per probe.
    pub fn series(&self) -> &[Vec<Complex64>] {
        &self.series
    }

    /// Number of frames recorded.
    pub fn frames(&self) -> usize {
        self.series.first().map_or(0, Vec::len)
    }
}

/// Power spectrum of a complex series sampled every `dt`, Hann-windowed, with the
/// power at `+f` and `−f` summed: returns `P[i]` at `f_i = i/(len dt)`, `i = 0..=len/2`.
pub fn folded_power(series: &[Complex64]) -> Vec<f64> {
    let len = series.len();
    if len < 4 {
        return Vec::new();
    }
    let mut buf: Vec<Complex64> = series
        .iter()
        .enumerate()
        .map(|(i, z)| z * (0.5 - 0.5 * (2.0 * PI * i as f64 / len as f64).cos()))
        .collect();
    FftPlanner::new().plan_fft_forward(len).process(&mut buf);
    (0..=len / 2)
        .map(|i| {
            let plus = buf[i].norm_sqr();
            let minus = if i == 0 || 2 * i == len {
                0.0
            } else {
                buf[len - i].norm_sqr()
            };
            plus + minus
        })
        .collect()
}

/// Frequency of the highest peak of `power` (bins of width `df`, DC bin excluded),
/// refined by a Gaussian fit to the three top bins of the spectrum smoothed with a
/// `2 half + 1` bin running mean. `None` if there is no interior maximum.
pub fn peak_frequency(power: &[f64], df: f64, half: usize) -> Option<f64> {
    let len = power.len();
    if len < 5 {
        return None;
    }
    let smooth: Vec<f64> = (0..len)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half).min(len - 1);
            power[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
        })
        .collect();
    let (imax, _) = smooth
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    if imax < 1 || imax + 1 >= len {
        return Some(imax as f64 * df);
    }
    let (a, b, c) = (smooth[imax - 1], smooth[imax], smooth[imax + 1]);
    if a <= 0.0 || b <= 0.0 || c <= 0.0 {
        return Some(imax as f64 * df);
    }
    let (la, lb, lc) = (a.ln(), b.ln(), c.ln());
    let denom = la - 2.0 * lb + lc;
    let delta = if denom < 0.0 {
        0.5 * (la - lc) / denom
    } else {
        0.0
    };
    Some((imax as f64 + delta.clamp(-0.5, 0.5)) * df)
}

/// One measured branch point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MeasuredPoint {
    /// Direction of the branch.
    pub dir: Direction,
    /// `true` for transverse.
    pub transverse: bool,
    /// `|k|`.
    pub k: f64,
    /// Peak frequency.
    pub f: f64,
}

impl MeasuredPoint {
    /// The analytic frequency of the harmonic lattice `p` at this point's
    /// wavevector, on the branch of this point's polarisation.
    pub fn analytic_frequency(&self, p: &LatticeParams) -> f64 {
        let u = self.dir.unit();
        let pol = if self.transverse {
            self.dir.transverse()
        } else {
            u
        };
        frequency_along(p, [self.k * u[0], self.k * u[1]], pol)
    }
}

/// Peak frequency of every group from recorded series (frames every `dt_frame`):
/// `series` holds one series per probe, groups in order and probes in group order
/// (as [`ModeRecorder`] records them for the flattened probe list).
pub fn measure_groups(
    groups: &[ProbeGroup],
    series: &[Vec<Complex64>],
    l: usize,
    a: f64,
    dt_frame: f64,
) -> Vec<MeasuredPoint> {
    let mut out = Vec::new();
    let mut index = 0;
    for g in groups {
        let mut total: Vec<f64> = Vec::new();
        for _ in &g.probes {
            let p = folded_power(&series[index]);
            index += 1;
            if total.is_empty() {
                total = p;
            } else {
                for (t, q) in total.iter_mut().zip(&p) {
                    *t += q;
                }
            }
        }
        let len = series.get(index - 1).map_or(0, Vec::len);
        if len == 0 {
            continue;
        }
        let df = 1.0 / (len as f64 * dt_frame);
        // Velocity spectrum, `(2πf)²` times the displacement one: equipartition gives
        // every mode the same velocity variance, so modes leaking in from neighbouring
        // k (open windows) do not pull the peak towards the softer ones, and a damped
        // line peaks at its undamped frequency.
        for (i, p) in total.iter_mut().enumerate() {
            *p *= (i as f64 * df).powi(2);
        }
        let half = (len / 2048).max(1);
        if let Some(f) = peak_frequency(&total, df, half) {
            out.push(MeasuredPoint {
                dir: g.dir,
                transverse: g.transverse,
                k: g.k(l, a),
                f,
            });
        }
    }
    out
}

/// A fitted amplitude with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Amplitude {
    /// Best-fit amplitude.
    pub value: f64,
    /// Standard error from the residual scatter.
    pub err: f64,
    /// Number of points used.
    pub points: usize,
}

/// Least-squares fit of `f = A s` through the origin: `A = Σ f s / Σ s²`, standard
/// error `sqrt(Σ r² / ((N−1) Σ s²))`. Points whose residual exceeds five robust
/// standard deviations (`1.4826 · median |r|`) are dropped once and the fit repeated
/// (a peak picked from a neighbouring mode in open-boundary data). Needs at least two
/// points with `s > 0`.
pub fn fit_amplitude(points: &[(f64, f64)]) -> Result<Amplitude, LatticeError> {
    let used: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(s, f)| *s > 0.0 && f.is_finite())
        .collect();
    if used.len() < 2 {
        return Err(LatticeError::Fit(format!(
            "need at least two branch points to fit, have {}",
            used.len()
        )));
    }
    let first = through_origin(&used);
    let mut abs_res: Vec<f64> = used
        .iter()
        .map(|(s, f)| (f - first.value * s).abs())
        .collect();
    abs_res.sort_by(f64::total_cmp);
    let sigma = 1.4826 * abs_res[abs_res.len() / 2];
    let kept: Vec<(f64, f64)> = used
        .iter()
        .copied()
        .filter(|(s, f)| (f - first.value * s).abs() <= 5.0 * sigma)
        .collect();
    if sigma > 0.0 && kept.len() >= 3 && kept.len() < used.len() {
        Ok(through_origin(&kept))
    } else {
        Ok(first)
    }
}

fn through_origin(points: &[(f64, f64)]) -> Amplitude {
    let sss: f64 = points.iter().map(|(s, _)| s * s).sum();
    let sfs: f64 = points.iter().map(|(s, f)| s * f).sum();
    let value = sfs / sss;
    let rss: f64 = points.iter().map(|(s, f)| (f - value * s).powi(2)).sum();
    Amplitude {
        value,
        err: (rss / ((points.len() - 1) as f64 * sss)).sqrt(),
        points: points.len(),
    }
}

/// Fitted branch amplitudes: `f_BZ` from the \[11\] transverse branch, and (when the
/// \[10\] branches were measured) `K2/K1 = A_T² / (A_L² − A_T²)` from
/// `f_T = sqrt(K2/m)/π |sin(ka/2)|`, `f_L = sqrt((K1+K2)/m)/π |sin(ka/2)|`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DispersionFit {
    /// Zone-edge frequency of the \[11\] transverse branch.
    pub f_bz: Amplitude,
    /// `K2/K1` and its propagated standard error, if the \[10\] data allow.
    pub k2_over_k1: Option<(f64, f64)>,
}

/// Fit `f_BZ` (and `K2/K1`) to measured points on a lattice of constant `a`.
pub fn fit_dispersion(points: &[MeasuredPoint], a: f64) -> Result<DispersionFit, LatticeError> {
    let pick = |dir: Direction, transverse: bool| -> Vec<(f64, f64)> {
        points
            .iter()
            .filter(|p| p.dir == dir && p.transverse == transverse)
            .map(|p| (dir.shape(p.k, a), p.f))
            .collect()
    };
    let f_bz = fit_amplitude(&pick(Direction::D11, true))?;
    let k2_over_k1 = match (
        fit_amplitude(&pick(Direction::D10, true)),
        fit_amplitude(&pick(Direction::D10, false)),
    ) {
        (Ok(t), Ok(l)) if l.value > t.value => {
            let (t2, l2) = (t.value * t.value, l.value * l.value);
            let r = t2 / (l2 - t2);
            // d r / d t = 2 t l² / (l² − t²)², d r / d l = −2 l t² / (l² − t²)².
            let d = (l2 - t2).powi(2);
            let err = ((2.0 * t.value * l2 / d * t.err).powi(2)
                + (2.0 * l.value * t2 / d * l.err).powi(2))
            .sqrt();
            Some((r, err))
        }
        _ => None,
    };
    Ok(DispersionFit { f_bz, k2_over_k1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pure tone off the bin grid is located to a small fraction of a bin.
    #[test]
    fn peak_of_a_tone() {
        let (len, dt, f0) = (4096, 0.5, 0.1234567);
        let series: Vec<Complex64> = (0..len)
            .map(|i| Complex64::new((2.0 * PI * f0 * i as f64 * dt).cos(), 0.0))
            .collect();
        let df = 1.0 / (len as f64 * dt);
        let f = peak_frequency(&folded_power(&series), df, 0).expect("peak");
        assert!((f - f0).abs() < 0.05 * df, "{f} vs {f0}, bin {df}");
    }

    /// A point from the wrong line is rejected and the amplitude recovered.
    #[test]
    fn robust_amplitude() {
        let mut pts: Vec<(f64, f64)> = (1..=8)
            .map(|i| {
                let s = i as f64 / 8.0;
                (s, 2.0 * s * (1.0 + 1e-3 * ((i * 7 % 5) as f64 - 2.0)))
            })
            .collect();
        pts[3].1 *= 0.85;
        let a = fit_amplitude(&pts).expect("fit");
        assert_eq!(a.points, 7);
        assert!((a.value - 2.0).abs() < 3e-3, "{a:?}");
        assert!(fit_amplitude(&pts[..1]).is_err());
    }
}
