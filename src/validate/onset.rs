//! The onset of patterns with and without friction, measured on the bundled
//! EDMD sweeps (`models/reference/onset/`, made by
//! `models/reference/onset/sweep.sh`).
//!
//! Each sweep is a 50σ × 50σ layer (15,000 grains, h = 5.42σ, periodic
//! sides, Bizon's restitution law with e0 = 0.7) at f* = 0.4, with friction
//! (μ = 0.5, β0 = 0.35) or without (μ = 0, no rotation), Γ raised in steps of
//! 0.1 and then lowered, each Γ continuing from the state the one before left
//! (40 cycles each; the summary reads the second half).
//!
//! **Order parameter.** The mean square top-surface height fluctuation `m =
//! ⟨rms²⟩` at the pattern's phase over each Γ's window. A flat layer has only
//! its grain-scale roughness; a standing wave adds its amplitude squared,
//! which grows linearly in `Γ − Γc` above a supercritical onset. The
//! standard error of each point is that of block means over blocks of four
//! cycles (the fields of nearby cycles are correlated).
//!
//! **Onset.** On each leg, the weighted least-squares fit of the hockey
//! stick `m = a + b·max(0, Γ − Γc)`, scanned over `Γc` at steps of 0.001;
//! its error is the larger of two: the half-width of the `Γc` where `χ²`
//! rises by `max(1, χ²_min/dof)` over its minimum (the residuals inflate it
//! when the stick is too simple for the data), and the jackknife's over the
//! fits leaving one point out (which sees how much the onset rests on the
//! few points nearest it, where noise rounds the bifurcation). The sweep's onset is the up leg's;
//! the hysteresis is `Γc(up) − Γc(down)`, reported, not judged.
//!
//! **Criterion.** The up leg's `Γc` within ±0.15 of the published onset:
//! 2.5 with friction, 1.9 without (Moon, Swift & Swinney, PRE 69, 031301,
//! 2004; REFERENCES.md §1); those are rounded values from other boxes and
//! depths, so the band is wider than the fit's error. A sweep not bundled
//! (or an up leg with fewer than five points) is MISSING, which fails.

use crate::edmd::bundle::BundleSummary;
use crate::output::Table;
use crate::output::plot::{Figure, Series};
use crate::scene::BoxError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Cycles per block for the standard error of a point.
const BLOCK: f64 = 4.0;

/// How far the up leg's onset may lie from the published one.
pub const TOLERANCE: f64 = 0.15;

/// One sweep as published.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Sweep {
    /// `friction` or `frictionless`, the key of the JSON output.
    pub name: &'static str,
    /// The bundle's directory under `models/reference/onset`.
    pub dir: &'static str,
    /// The published onset.
    pub published: f64,
}

/// The two sweeps.
pub const SWEEPS: [Sweep; 2] = [
    Sweep {
        name: "friction",
        dir: "rough",
        published: 2.5,
    },
    Sweep {
        name: "frictionless",
        dir: "smooth",
        published: 1.9,
    },
];

/// One Γ of a leg.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    /// Γ.
    pub gamma: f64,
    /// `⟨rms²⟩` of the top surface at the pattern's phase, σ².
    pub m: f64,
    /// Its standard error.
    pub m_err: f64,
    /// The pattern's kind there.
    pub kind: String,
}

/// The hockey-stick fit of one leg.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Fit {
    /// The onset.
    pub gamma_c: f64,
    /// Its error.
    pub err: f64,
    /// `a`: the flat layer's `⟨rms²⟩`.
    pub baseline: f64,
    /// `b`: growth of `⟨rms²⟩` per unit Γ above onset.
    pub slope: f64,
    /// `χ²` per degree of freedom at the best fit.
    pub chi2_dof: f64,
}

/// A leg of a sweep: its points in the order run and its fit.
#[derive(Debug, Clone, Serialize)]
pub struct Leg {
    /// The points, by Γ as swept.
    pub points: Vec<Point>,
    /// The fit, when there are five points or more.
    pub fit: Option<Fit>,
}

/// The verdict on one sweep.
#[derive(Debug, Clone, Serialize)]
pub struct Onset {
    /// The sweep.
    pub sweep: Sweep,
    /// Γ raised.
    pub up: Leg,
    /// Γ lowered.
    pub down: Leg,
    /// The onset (the up leg's), if fitted.
    pub gamma_c: Option<f64>,
    /// Its error.
    pub err: Option<f64>,
    /// `Γc(up) − Γc(down)`, if both legs are fitted.
    pub hysteresis: Option<f64>,
    /// Its error.
    pub hysteresis_err: Option<f64>,
    /// The checks that failed, in words (empty: PASS).
    pub failures: Vec<String>,
    /// PASS or FAIL.
    pub pass: bool,
}

/// The bundled sweeps: `models/reference/onset` below the current directory,
/// else in the source tree the binary was built from.
pub fn default_dir() -> PathBuf {
    super::reference_dir("onset")
}

/// `⟨rms²⟩` and its block standard error over the window of the bundle in `dir`.
fn point(dir: &Path) -> Result<Point, BoxError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let s: BundleSummary =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let metrics = dir.join("metrics.csv");
    let t = Table::read(&metrics).map_err(|e| format!("{}: {e}", metrics.display()))?;
    let (Some(c), Some(ph), Some(r)) = (t.column("cycle"), t.column("phase"), t.column("rms"))
    else {
        return Err(format!("{}: no cycle, phase and rms columns", metrics.display()).into());
    };
    let from = s.pattern.from_cycle;
    let mut blocks: Vec<(f64, f64)> = Vec::new();
    for row in &t.rows {
        if row[c] < from || row[ph] != s.pattern.phase {
            continue;
        }
        let b = ((row[c] - from) / BLOCK).floor() as usize;
        if blocks.len() <= b {
            blocks.resize(b + 1, (0.0, 0.0));
        }
        blocks[b].0 += row[r] * row[r];
        blocks[b].1 += 1.0;
    }
    let means: Vec<f64> = blocks
        .iter()
        .filter(|b| b.1 > 0.0)
        .map(|b| b.0 / b.1)
        .collect();
    if means.len() < 2 {
        return Err(format!("{}: fewer than two blocks in the window", metrics.display()).into());
    }
    let n = means.len() as f64;
    let m = means.iter().sum::<f64>() / n;
    let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    Ok(Point {
        gamma: s.gamma,
        m,
        m_err: (var / n).sqrt(),
        kind: s.pattern.kind.name().to_string(),
    })
}

/// The points of the leg in `dir` (subdirectories named by Γ), in the order
/// the leg ran (`ascending` for the up leg).
fn leg_points(dir: &Path, ascending: bool) -> Result<Vec<Point>, BoxError> {
    let mut points = Vec::new();
    if !dir.is_dir() {
        return Ok(points);
    }
    for entry in std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))? {
        let p = entry?.path();
        if p.join("summary.json").is_file() {
            points.push(point(&p)?);
        }
    }
    points.sort_by(|a, b| a.gamma.total_cmp(&b.gamma));
    if !ascending {
        points.reverse();
    }
    Ok(points)
}

/// `χ²` and `(a, b)` of the weighted straight-line fit of `m` against
/// `max(0, Γ − Γc)`.
fn stick(points: &[Point], gamma_c: f64) -> (f64, f64, f64) {
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let w = 1.0 / (p.m_err * p.m_err);
        let x = (p.gamma - gamma_c).max(0.0);
        sw += w;
        sx += w * x;
        sy += w * p.m;
        sxx += w * x * x;
        sxy += w * x * p.m;
    }
    let det = sw * sxx - sx * sx;
    let (a, b) = if det > 0.0 {
        ((sxx * sy - sx * sxy) / det, (sw * sxy - sx * sy) / det)
    } else {
        (sy / sw, 0.0)
    };
    let chi2 = points
        .iter()
        .map(|p| {
            let x = (p.gamma - gamma_c).max(0.0);
            ((p.m - a - b * x) / p.m_err).powi(2)
        })
        .sum();
    (chi2, a, b)
}

/// The hockey-stick fit over `Γc` between the leg's lowest and highest Γ,
/// its error the larger of the χ² profile's and the jackknife's.
pub fn fit(points: &[Point]) -> Option<Fit> {
    let mut best = profile_fit(points)?;
    let n = points.len();
    let others: Vec<f64> = (0..n)
        .filter_map(|k| {
            let rest: Vec<Point> = points
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != k)
                .map(|(_, p)| p.clone())
                .collect();
            profile_fit(&rest).map(|f| f.gamma_c)
        })
        .collect();
    if others.len() == n {
        let mean = others.iter().sum::<f64>() / n as f64;
        let jack = ((n - 1) as f64 / n as f64
            * others.iter().map(|g| (g - mean).powi(2)).sum::<f64>())
        .sqrt();
        best.err = best.err.max(jack);
    }
    Some(best)
}

/// The stick fitted by the χ² profile alone.
fn profile_fit(points: &[Point]) -> Option<Fit> {
    if points.len() < 5 || points.iter().any(|p| p.m_err.is_nan() || p.m_err <= 0.0) {
        return None;
    }
    let lo = points.iter().map(|p| p.gamma).fold(f64::INFINITY, f64::min);
    let hi = points
        .iter()
        .map(|p| p.gamma)
        .fold(f64::NEG_INFINITY, f64::max);
    let steps = ((hi - lo) / 1e-3).round() as usize;
    let scan: Vec<(f64, f64, f64, f64)> = (0..=steps)
        .map(|k| {
            let g = lo + (hi - lo) * k as f64 / steps as f64;
            let (chi2, a, b) = stick(points, g);
            (g, chi2, a, b)
        })
        .collect();
    let &(gamma_c, chi2, baseline, slope) = scan.iter().min_by(|x, y| x.1.total_cmp(&y.1))?;
    let dof = (points.len() - 3) as f64;
    let rise = (chi2 / dof).max(1.0);
    let inside: Vec<f64> = scan
        .iter()
        .filter(|s| s.1 <= chi2 + rise)
        .map(|s| s.0)
        .collect();
    let (a, b) = (inside[0], inside[inside.len() - 1]);
    Some(Fit {
        gamma_c,
        err: 0.5 * (b - a).max(1e-3),
        baseline,
        slope,
        chi2_dof: chi2 / dof,
    })
}

fn judge(sweep: Sweep, dir: &Path) -> Result<Onset, BoxError> {
    let base = dir.join(sweep.dir);
    let up = leg_points(&base.join("up"), true)?;
    let down = leg_points(&base.join("down"), false)?;
    let up = Leg {
        fit: fit(&up),
        points: up,
    };
    let down = Leg {
        fit: fit(&down),
        points: down,
    };
    let mut failures = Vec::new();
    let (gamma_c, err) = match up.fit {
        Some(f) => {
            if (f.gamma_c - sweep.published).abs() > TOLERANCE {
                failures.push(format!(
                    "Γc = {:.3} ± {:.3}, published {} ± {TOLERANCE}",
                    f.gamma_c, f.err, sweep.published
                ));
            }
            (Some(f.gamma_c), Some(f.err))
        }
        None => {
            failures.push(format!(
                "MISSING: {} of at least 5 points of the up leg bundled",
                up.points.len()
            ));
            (None, None)
        }
    };
    let (hysteresis, hysteresis_err) = match (up.fit, down.fit) {
        (Some(u), Some(d)) => (
            Some(u.gamma_c - d.gamma_c),
            Some((u.err * u.err + d.err * d.err).sqrt()),
        ),
        _ => (None, None),
    };
    Ok(Onset {
        sweep,
        pass: failures.is_empty(),
        up,
        down,
        gamma_c,
        err,
        hysteresis,
        hysteresis_err,
        failures,
    })
}

/// The verdict on both sweeps, from the bundles in `dir` (default
/// [`default_dir`]).
pub fn validate(dir: Option<&Path>) -> Result<Vec<Onset>, BoxError> {
    let dir = dir.map_or_else(default_dir, Path::to_path_buf);
    SWEEPS.iter().map(|&s| judge(s, &dir)).collect()
}

/// `⟨rms²⟩` against Γ for every leg, with the fitted sticks.
pub fn figure(onsets: &[Onset]) -> Figure {
    let mut fig = Figure::new(
        "Onset of patterns: top-surface height variance against Γ (f* = 0.4, 50σ box)",
        "Γ",
        "⟨rms²⟩ of the top surface (σ²)",
    );
    let mut color = 0;
    for o in onsets {
        for (leg, name) in [(&o.up, "up"), (&o.down, "down")] {
            if leg.points.is_empty() {
                continue;
            }
            let pts: Vec<(f64, f64)> = leg.points.iter().map(|p| (p.gamma, p.m)).collect();
            fig.push(Series::dots(
                format!("{}, Γ {name}", o.sweep.name),
                pts,
                color,
                4,
            ));
            if let Some(f) = leg.fit {
                let lo = leg
                    .points
                    .iter()
                    .map(|p| p.gamma)
                    .fold(f64::INFINITY, f64::min);
                let hi = leg
                    .points
                    .iter()
                    .map(|p| p.gamma)
                    .fold(f64::NEG_INFINITY, f64::max);
                let line = [lo, f.gamma_c, hi]
                    .iter()
                    .map(|&g| (g, f.baseline + f.slope * (g - f.gamma_c).max(0.0)))
                    .collect();
                fig.push(
                    Series::line(
                        format!(
                            "{} {name}: Γc = {:.3} ± {:.3}",
                            o.sweep.name, f.gamma_c, f.err
                        ),
                        line,
                        color,
                    )
                    .unlabelled(),
                );
            }
            color += 1;
        }
    }
    fig
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(gc: f64, noise: &[f64]) -> Vec<Point> {
        (0..11)
            .map(|k| {
                let g = 2.0 + 0.1 * k as f64;
                Point {
                    gamma: g,
                    m: 0.3 + 25.0 * (g - gc).max(0.0) + noise[k % noise.len()],
                    m_err: 0.05,
                    kind: String::new(),
                }
            })
            .collect()
    }

    #[test]
    fn the_stick_finds_a_known_onset_and_its_error_grows_with_misfit() {
        let exact = fit(&pts(2.43, &[0.0])).unwrap();
        assert!((exact.gamma_c - 2.43).abs() < 2e-3, "{exact:?}");
        assert!((exact.slope - 25.0).abs() < 1e-6 && (exact.baseline - 0.3).abs() < 1e-6);
        let noisy = fit(&pts(2.43, &[0.2, -0.3, 0.1, 0.25, -0.15])).unwrap();
        assert!((noisy.gamma_c - 2.43).abs() < 0.03, "{noisy:?}");
        assert!(noisy.chi2_dof > 1.0 && noisy.err > exact.err, "{noisy:?}");
        assert!(fit(&pts(2.43, &[0.0])[..4]).is_none());
        // One point far off the stick near onset: the jackknife widens the error.
        let mut odd = pts(2.43, &[0.0]);
        odd[4].m += 3.0;
        let f = fit(&odd).unwrap();
        assert!(f.err > 0.02, "{f:?}");
    }
}
