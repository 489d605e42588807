//! Pattern metrics of an EDMD run over time, and the kind of pattern it settles
//! into: what `shaken edmd bundle` records and `shaken validate figure1` judges.
//!
//! For each recorded top-surface field `h(x, y)` (see [`super::pattern`]):
//! - **rms**: the standard deviation of `h` over the cells (σ), the pattern's
//!   height contrast;
//! - **k\***, **peak/mean**: the dominant wavenumber of that field alone and the
//!   height of its radial spectrum's peak over the spectrum's mean at `k > 0`;
//! - **Q2, Q4, Q6**: angular order of the power in the dominant band,
//!   `Q_m = |Σ S(k) e^{i m θ_k}| / Σ S(k)` over the Fourier modes `k` of the band
//!   (the band of the run's time-averaged spectrum, so that all fields are read
//!   in the same shells). Power sits at `±k`, so odd `m` vanish; stripes (one
//!   pair of peaks) give `Q2 = Q4 = Q6 = 1`, squares (two pairs at 90°) `Q2 = 0,
//!   Q4 = 1, Q6 = 0`, hexagons (three pairs at 60°) `Q2 = Q4 = 0, Q6 = 1`, and an
//!   isotropic ring small values of all three (not zero: a box holds few modes in
//!   a shell).
//!
//! The **summary** of a run averages over a window of cycles (by default the
//! second half of those recorded) at the recorded phase whose averaged spectrum
//! has the highest peak over mean (the phase where the pattern shows best):
//! - **period** from the band-limited correlation of fields at that phase
//!   `n = 1, 2, 4` cycles apart: a standing wave at `f/P` gives
//!   `c_n = cos(2πn/P)`, so f/2 is `c1 ≤ −½ and c2 ≥ ½`, f/4 is `c2 ≤ −½ and
//!   c4 ≥ ½`, a pattern at f is `c1 ≥ ½`; anything else has no period;
//! - **local order** of each field's pattern component (its modes in the
//!   dominant band, back in space; see [`LocalOrder`]): the coherence of the
//!   gradient in tiles of two wavelengths, and the bond order `ψ4`, `ψ6` of its
//!   peaks with their four and six nearest peaks. Unlike the `Q`s, these do not
//!   fall when the pattern is made of domains of different orientation;
//! - **kind**, in this order: *flat* when the averaged spectrum's peak over mean
//!   is below [`PATTERN_PEAK`]; *stripes* when the coherence is at least ½;
//!   *squares* when `ψ4 ≥ ψ6` and `ψ4 ≥ ½`; *hexagons* when `ψ6 > ψ4` and
//!   `ψ6 ≥ ½`; else *disordered*;
//! - **saturation**: the first cycle from which the five-cycle running mean of
//!   the rms stays within 15% of its window mean, a measure of how long the
//!   pattern took to grow;
//! - **shells**: the dominant shell of the window's fields at that phase,
//!   `n = k* L/2π` rounded, `L` the box's long side (the spectrum's shells are
//!   `2π/L` wide); in a strip narrow enough to hold only stripes across it, `n`
//!   is the number of stripes. The fields are taken once per pattern period
//!   `P` (all of them without a period): those whose cycle has the residue
//!   mod `P` at which the fields' peak over mean is highest on average. A
//!   layer whose flights alternate (past its period doubling) shows the
//!   pattern sharply after one landing and faintly after the other, where a
//!   field's strongest shell is often the layer's long undulation, not the
//!   pattern; a clean f/2 pattern shows alike in both. A pattern that gains or
//!   loses a wavelength in the window is still coarsening or refining: it has
//!   not selected one ([`ShellCount`], [`pattern_shells`]);
//! - **stationary**: saturation came before the window, no `Q` drifted by more
//!   than [`DRIFT`] between the window's halves, and (unless the layer is flat,
//!   where `k*` is noise) every field of the window is in the same shell.

use super::pattern::{
    Dominant, HeightFields, HeightSpectrum, band_modes, mode_correlation, pattern_component,
};
use crate::analysis::order::orientational_order;
use crate::analysis::spectrum::PowerSpectrum2d;
use serde::{Deserialize, Serialize};

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// The averaged spectrum's peak over its mean below which a layer is flat.
pub const PATTERN_PEAK: f64 = 5.0;
/// Order parameter above which a symmetry is called present.
pub const ORDER: f64 = 0.5;
/// Relative band around the window mean that the rms must stay in to count as
/// saturated.
pub const SATURATED: f64 = 0.15;
/// Largest change of a mean `Q` between the window's two halves for the
/// pattern to count as stationary.
pub const DRIFT: f64 = 0.1;
/// Lags (cycles) of the period correlations.
pub const LAGS: [u32; 3] = [1, 2, 4];

/// Metrics of one field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FieldMetrics {
    /// Cycle the field was recorded in.
    pub cycle: f64,
    /// Phase in the cycle.
    pub phase: f64,
    /// Standard deviation of the top surface, σ.
    pub rms: f64,
    /// Dominant wavenumber of this field's spectrum, 1/σ.
    pub k: f64,
    /// Peak of this field's radial spectrum over its mean at `k > 0`.
    pub peak_over_mean: f64,
    /// `[Q2, Q4, Q6]` in the run's dominant band.
    pub q: [f64; 3],
}

/// The kind of pattern, from the summary's criteria (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PatternKind {
    /// No spectral peak.
    Flat,
    /// One pair of peaks.
    Stripes,
    /// Two pairs at right angles.
    Squares,
    /// Three pairs at 60°.
    Hexagons,
    /// A peak in a ring with no dominant symmetry.
    Disordered,
}

impl PatternKind {
    /// The name as REFERENCES.md and the tables write it.
    pub fn name(self) -> &'static str {
        match self {
            PatternKind::Flat => "flat",
            PatternKind::Stripes => "stripes",
            PatternKind::Squares => "squares",
            PatternKind::Hexagons => "hexagons",
            PatternKind::Disordered => "disordered",
        }
    }
}

/// A run's pattern over a window of cycles (module docs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Summary {
    /// Phase the summary is read at.
    pub phase: f64,
    /// First cycle of the window.
    pub from_cycle: f64,
    /// Last cycle recorded.
    pub last_cycle: f64,
    /// Fields averaged (at `phase`).
    pub samples: usize,
    /// Dominant wavelength of the averaged spectrum.
    pub dominant: Dominant,
    /// Mean `[Q2, Q4, Q6]` over the window.
    pub q: [f64; 3],
    /// Mean local order over the window.
    pub local: LocalOrder,
    /// Mean rms over the window, σ.
    pub rms: f64,
    /// Band-limited correlations [`LAGS`] cycles apart.
    pub corr: [f64; 3],
    /// Pattern period in cycles (`None`: no standing wave).
    pub period: Option<u32>,
    /// The kind of pattern.
    pub kind: PatternKind,
    /// First cycle from which the rms stays saturated (`None`: never).
    pub saturation_cycle: Option<f64>,
    /// Mean `[Q2, Q4, Q6]` over the window's second half minus its first half:
    /// a pattern still changing its symmetry drifts.
    pub order_drift: [f64; 3],
    /// The dominant shells of the window's fields, once per pattern period
    /// ([`pattern_shells`]; `None` in bundles written before they were
    /// recorded, or when no field of the window has a peak).
    #[serde(default)]
    pub shells: Option<ShellCount>,
    /// Whether saturation came before the window, no `Q` drifted by more
    /// than [`DRIFT`] and, unless the layer is flat, the shell held (module
    /// docs).
    pub stationary: bool,
}

/// The dominant shell of a field whose dominant wavenumber is `k` in a box of
/// sides `l`: `k L/2π` rounded, `L` the long side; in a strip holding only
/// stripes across it, the number of stripes. `None` when `k` is not a finite
/// positive number (a field without a peak).
pub fn shell(k: f64, l: [f64; 2]) -> Option<u32> {
    let n = (k * l[0].max(l[1]) / std::f64::consts::TAU).round();
    (k.is_finite() && k > 0.0 && n >= 1.0 && n <= f64::from(u32::MAX)).then_some(n as u32)
}

/// The [`ShellCount`] of a window's fields at one phase, given as
/// `(cycle, k*, peak over mean)` in the order recorded, in a box of sides
/// `l`, taken once per pattern period `period` (module docs: the residue of
/// the cycle with the highest mean peak over mean; every field when the
/// period is `None` or 1). The stride and residue are returned with it.
pub fn pattern_shells(
    fields: &[(f64, f64, f64)],
    period: Option<u32>,
    l: [f64; 2],
) -> Option<(ShellCount, u32, u32)> {
    let p = period.unwrap_or(1).max(1);
    let residue = |c: f64| (c.round() as i64).rem_euclid(i64::from(p)) as u32;
    let contrast = |r: u32| {
        let v: Vec<f64> = fields
            .iter()
            .filter(|f| residue(f.0) == r && f.2.is_finite())
            .map(|f| f.2)
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let best = (0..p).max_by(|&a, &b| contrast(a).total_cmp(&contrast(b)))?;
    let c = ShellCount::of(
        fields
            .iter()
            .filter(|f| residue(f.0) == best)
            .map(|f| shell(f.1, l)),
    )?;
    Some((c, p, best))
}

/// How the dominant shell moves over a window's fields, in the order they
/// were recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShellCount {
    /// Shell of the window's first field with one.
    pub first: u32,
    /// Shell of its last.
    pub last: u32,
    /// Smallest shell in the window.
    pub min: u32,
    /// Largest.
    pub max: u32,
    /// Fields whose shell differs from the one before.
    pub changes: usize,
    /// Fields counted.
    pub fields: usize,
    /// The shell most fields are in (the smallest of a tie).
    pub modal: u32,
    /// Fields in it.
    pub modal_fields: usize,
}

impl ShellCount {
    /// The counts of `shells` in order (fields without a shell skipped);
    /// `None` if none has one.
    pub fn of(shells: impl IntoIterator<Item = Option<u32>>) -> Option<Self> {
        let mut out: Option<Self> = None;
        let mut tally = std::collections::BTreeMap::<u32, usize>::new();
        for n in shells.into_iter().flatten() {
            *tally.entry(n).or_default() += 1;
            out = Some(match out {
                None => ShellCount {
                    first: n,
                    last: n,
                    min: n,
                    max: n,
                    changes: 0,
                    fields: 1,
                    modal: n,
                    modal_fields: 1,
                },
                Some(c) => ShellCount {
                    last: n,
                    min: c.min.min(n),
                    max: c.max.max(n),
                    changes: c.changes + usize::from(n != c.last),
                    fields: c.fields + 1,
                    ..c
                },
            });
        }
        let (&modal, &modal_fields) = tally.iter().rev().max_by_key(|&(_, &count)| count)?;
        out.map(|c| ShellCount {
            modal,
            modal_fields,
            ..c
        })
    }

    /// Every field in the same shell.
    pub fn steady(&self) -> bool {
        self.changes == 0
    }

    /// `8`, `8 → 7`, or `8 → 7 (7..9, 5 changes; 7 in 30 of 50 fields)`
    /// when the count wandered.
    pub fn describe(&self) -> String {
        if self.steady() {
            self.first.to_string()
        } else if self.changes == 1 {
            format!("{} → {}", self.first, self.last)
        } else {
            format!(
                "{} → {} ({}..{}, {} changes; {} in {} of {} fields)",
                self.first,
                self.last,
                self.min,
                self.max,
                self.changes,
                self.modal,
                self.modal_fields,
                self.fields
            )
        }
    }
}

/// Mean and standard deviation of the finite cells.
fn mean_rms(field: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = field.iter().copied().filter(|h| h.is_finite()).collect();
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|h| (h - mean) * (h - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// `[Q2, Q4, Q6]` of a field's power in the band `band[0] ≤ |k| ≤ band[1]`.
pub fn angular_order(field: &[f64], nx: usize, ny: usize, l: [f64; 2], band: [f64; 2]) -> [f64; 3] {
    let (mean, _) = mean_rms(field);
    let centred: Vec<f64> = field
        .iter()
        .map(|&h| if h.is_finite() { h - mean } else { 0.0 })
        .collect();
    let ps = PowerSpectrum2d::of_field(&centred, nx, ny, l[0], l[1]);
    orientational_order(ps.modes(), band[0], band[1]).map_or([0.0; 3], |o| [o.q2, o.q4, o.q6])
}

/// Local order of a band-limited field (its pattern component): how stripe-like
/// it is and how its peaks are arranged. Domains of different orientation,
/// which dilute the global `Q`s, do not dilute these.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LocalOrder {
    /// Coherence of the gradient's structure tensor in tiles of about two
    /// wavelengths, weighted by the tiles' gradient energy: 1 for stripes (all
    /// gradients along one axis), near 0 for squares and hexagons.
    pub coherence: f64,
    /// Mean over peaks of `|Σ e^{4iθ}|/4` over the four nearest peaks.
    pub psi4: f64,
    /// Mean over peaks of `|Σ e^{6iθ}|/6` over the six nearest peaks.
    pub psi6: f64,
    /// Peaks found (local maxima above the field's rms).
    pub peaks: usize,
}

/// Bond order `ψ_m` of the peaks of `part` (maxima above its rms), with the
/// `m` nearest peaks of each, on the periodic `l` box.
fn bond_order(part: &[f64], nx: usize, ny: usize, l: [f64; 2], m: usize) -> (f64, usize) {
    let (_, rms) = mean_rms(part);
    let at = |ix: isize, iy: isize| {
        part[(iy.rem_euclid(ny as isize) as usize) * nx + ix.rem_euclid(nx as isize) as usize]
    };
    let mut peaks = Vec::new();
    for iy in 0..ny as isize {
        for ix in 0..nx as isize {
            let v = at(ix, iy);
            // Ties (a crest between two cells) go to the first cell in
            // reading order.
            let top = v > rms
                && (-1..=1).all(|dy| {
                    (-1..=1).all(|dx| {
                        let w = at(ix + dx, iy + dy);
                        match (dy, dx).cmp(&(0, 0)) {
                            std::cmp::Ordering::Less => w < v,
                            std::cmp::Ordering::Equal => true,
                            std::cmp::Ordering::Greater => w <= v,
                        }
                    })
                });
            if top {
                peaks.push([
                    (ix as f64 + 0.5) * l[0] / nx as f64,
                    (iy as f64 + 0.5) * l[1] / ny as f64,
                ]);
            }
        }
    }
    if peaks.len() <= m {
        return (0.0, peaks.len());
    }
    let wrap = |d: f64, side: f64| d - side * (d / side).round();
    let mut sum = 0.0;
    for (i, p) in peaks.iter().enumerate() {
        let mut near: Vec<(f64, f64)> = peaks
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, q)| {
                let (dx, dy) = (wrap(q[0] - p[0], l[0]), wrap(q[1] - p[1], l[1]));
                (dx.hypot(dy), dy.atan2(dx))
            })
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (c, s) = near[..m].iter().fold((0.0, 0.0), |(c, s), &(_, th)| {
            (c + (m as f64 * th).cos(), s + (m as f64 * th).sin())
        });
        sum += c.hypot(s) / m as f64;
    }
    (sum / peaks.len() as f64, peaks.len())
}

/// The [`LocalOrder`] of a pattern component with dominant wavelength `lambda`.
/// Peaks are read on the field and on its negative (hexagons are up or down),
/// and the sign with the clearer arrangement is kept.
pub fn local_order(part: &[f64], nx: usize, ny: usize, l: [f64; 2], lambda: f64) -> LocalOrder {
    let cell = [l[0] / nx as f64, l[1] / ny as f64];
    let at = |ix: usize, iy: usize| part[(iy % ny) * nx + ix % nx];
    let tile = [
        ((2.0 * lambda / cell[0]).round() as usize).clamp(2, nx),
        ((2.0 * lambda / cell[1]).round() as usize).clamp(2, ny),
    ];
    let (mut num, mut den) = (0.0, 0.0);
    for ty in 0..ny / tile[1] {
        for tx in 0..nx / tile[0] {
            let (mut jxx, mut jyy, mut jxy) = (0.0, 0.0, 0.0);
            for iy in ty * tile[1]..(ty + 1) * tile[1] {
                for ix in tx * tile[0]..(tx + 1) * tile[0] {
                    let gx = (at(ix + 1, iy) - at(ix + nx - 1, iy)) / (2.0 * cell[0]);
                    let gy = (at(ix, iy + 1) - at(ix, iy + ny - 1)) / (2.0 * cell[1]);
                    jxx += gx * gx;
                    jyy += gy * gy;
                    jxy += gx * gy;
                }
            }
            let energy = jxx + jyy;
            if energy > 0.0 {
                num += ((jxx - jyy) * (jxx - jyy) + 4.0 * jxy * jxy).sqrt();
                den += energy;
            }
        }
    }
    let coherence = if den > 0.0 { num / den } else { 0.0 };
    let neg: Vec<f64> = part.iter().map(|v| -v).collect();
    let (mut best, mut peaks) = ((0.0f64, 0.0f64), 0);
    for f in [part, &neg[..]] {
        let (p4, n) = bond_order(f, nx, ny, l, 4);
        let (p6, _) = bond_order(f, nx, ny, l, 6);
        if p4.max(p6) > best.0.max(best.1) {
            (best, peaks) = ((p4, p6), n);
        }
    }
    LocalOrder {
        coherence,
        psi4: best.0,
        psi6: best.1,
        peaks,
    }
}

/// The window's averaged spectrum at one phase, with the fields it used.
fn window_spectrum(
    r: &HeightFields,
    phase: f64,
    from: f64,
) -> Option<(HeightSpectrum, Vec<usize>)> {
    let chosen: Vec<usize> = (0..r.cycle.len())
        .filter(|&s| r.phase[s] == phase && r.cycle[s] >= from)
        .collect();
    if chosen.is_empty() {
        return None;
    }
    let fields: Vec<&[f64]> = chosen.iter().map(|&s| r.field(s)).collect();
    Some((HeightSpectrum::of_fields(&fields, r.nx, r.ny, r.l), chosen))
}

/// The recorded phases, in order of first appearance.
fn phases(r: &HeightFields) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for &p in &r.phase {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// Metrics of every field, read in `band`.
pub fn series(r: &HeightFields, band: [f64; 2]) -> Vec<FieldMetrics> {
    (0..r.cycle.len())
        .map(|s| {
            let field = r.field(s);
            let (_, rms) = mean_rms(field);
            let own = HeightSpectrum::of_fields(&[field], r.nx, r.ny, r.l).dominant();
            FieldMetrics {
                cycle: r.cycle[s],
                phase: r.phase[s],
                rms,
                k: own.map_or(f64::NAN, |d| d.k),
                peak_over_mean: own.map_or(f64::NAN, |d| d.contrast),
                q: angular_order(field, r.nx, r.ny, r.l, band),
            }
        })
        .collect()
}

/// The first cycle from which the five-cycle running mean of `rms` stays within
/// [`SATURATED`] of `target`.
fn saturation(cycles: &[f64], rms: &[f64], target: f64) -> Option<f64> {
    const RUN: usize = 5;
    if rms.len() < RUN {
        return None;
    }
    let means: Vec<f64> = rms
        .windows(RUN)
        .map(|w| w.iter().sum::<f64>() / RUN as f64)
        .collect();
    let inside = |m: f64| (m - target).abs() <= SATURATED * target;
    let last_out = means.iter().rposition(|&m| !inside(m));
    match last_out {
        None => Some(cycles[0]),
        Some(j) if j + 1 < means.len() => Some(cycles[j + 1]),
        Some(_) => None,
    }
}

/// The summary of a run over the window from `from_cycle` (default: the second
/// half of the cycles recorded), with the metrics of every field.
pub fn summarize(
    r: &HeightFields,
    from_cycle: Option<f64>,
) -> Result<(Summary, Vec<FieldMetrics>), BoxError> {
    let (first, last) = (r.cycle[0], r.cycle[r.cycle.len() - 1]);
    let from = from_cycle.unwrap_or(((first + last) / 2.0).ceil());
    let best = phases(r)
        .into_iter()
        .filter_map(|p| {
            let (sp, chosen) = window_spectrum(r, p, from)?;
            let d = sp.dominant()?;
            Some((p, sp, chosen, d))
        })
        .max_by(|a, b| a.3.contrast.total_cmp(&b.3.contrast));
    let Some((phase, _, chosen, dominant)) = best else {
        return Err(format!(
            "{}: no field with a spectrum at k > 0 from cycle {from} on (box too small, or \
             the run ends at cycle {last})",
            r.name()
        )
        .into());
    };
    let all = series(r, dominant.band);
    let at_phase: Vec<&FieldMetrics> = all.iter().filter(|m| m.phase == phase).collect();
    let window: Vec<&FieldMetrics> = chosen.iter().map(|&s| &all[s]).collect();
    let n = window.len() as f64;
    let q = [0, 1, 2].map(|j| window.iter().map(|m| m.q[j]).sum::<f64>() / n);
    let rms = window.iter().map(|m| m.rms).sum::<f64>() / n;
    let corr = LAGS.map(|lag| {
        let c: Vec<f64> = chosen
            .iter()
            .filter_map(|&s| {
                let t = (0..r.cycle.len())
                    .find(|&t| r.cycle[t] == r.cycle[s] + lag as f64 && r.phase[t] == phase)?;
                let a = band_modes(r.field(s), r.nx, r.ny, r.l, dominant.band);
                let b = band_modes(r.field(t), r.nx, r.ny, r.l, dominant.band);
                Some(mode_correlation(&a, &b))
            })
            .filter(|c| c.is_finite())
            .collect();
        if c.is_empty() {
            f64::NAN
        } else {
            c.iter().sum::<f64>() / c.len() as f64
        }
    });
    let period = if corr[0] <= -ORDER && corr[1] >= ORDER {
        Some(2)
    } else if corr[1] <= -ORDER && corr[2] >= ORDER {
        Some(4)
    } else if corr[0] >= ORDER {
        Some(1)
    } else {
        None
    };
    let locals: Vec<LocalOrder> = chosen
        .iter()
        .map(|&s| {
            let part = pattern_component(r.field(s), r.nx, r.ny, r.l, dominant.band);
            local_order(&part, r.nx, r.ny, r.l, dominant.lambda)
        })
        .collect();
    let mean_of = |f: fn(&LocalOrder) -> f64| locals.iter().map(f).sum::<f64>() / n;
    let local = LocalOrder {
        coherence: mean_of(|o| o.coherence),
        psi4: mean_of(|o| o.psi4),
        psi6: mean_of(|o| o.psi6),
        peaks: (locals.iter().map(|o| o.peaks).sum::<usize>() as f64 / n).round() as usize,
    };
    let kind = if dominant.contrast < PATTERN_PEAK {
        PatternKind::Flat
    } else if local.coherence >= ORDER {
        PatternKind::Stripes
    } else if local.psi4 >= local.psi6 && local.psi4 >= ORDER {
        PatternKind::Squares
    } else if local.psi6 > local.psi4 && local.psi6 >= ORDER {
        PatternKind::Hexagons
    } else {
        PatternKind::Disordered
    };
    let half = window.len() / 2;
    let mean_q = |part: &[&FieldMetrics], j: usize| {
        part.iter().map(|m| m.q[j]).sum::<f64>() / part.len().max(1) as f64
    };
    let order_drift = [0, 1, 2].map(|j| mean_q(&window[half..], j) - mean_q(&window[..half], j));
    let cycles: Vec<f64> = at_phase.iter().map(|m| m.cycle).collect();
    let rms_series: Vec<f64> = at_phase.iter().map(|m| m.rms).collect();
    let saturation_cycle = saturation(&cycles, &rms_series, rms);
    let frames: Vec<(f64, f64, f64)> = window
        .iter()
        .map(|m| (m.cycle, m.k, m.peak_over_mean))
        .collect();
    let shells = pattern_shells(&frames, period, r.l).map(|(c, _, _)| c);
    Ok((
        Summary {
            phase,
            from_cycle: from,
            last_cycle: last,
            samples: window.len(),
            dominant,
            q,
            local,
            rms,
            corr,
            period,
            kind,
            saturation_cycle,
            order_drift,
            shells,
            stationary: saturation_cycle.is_some_and(|c| c <= from)
                && order_drift.iter().all(|d| d.abs() <= DRIFT)
                && (kind == PatternKind::Flat || shells.is_some_and(|c| c.steady())),
        },
        all,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A `n × n` field on an `l`-box: a mean height of 5 plus `amp` times a sum
    /// of cosines along `angles` at wavenumber `k`.
    fn wave(n: usize, l: f64, k: f64, angles: &[f64], amp: f64) -> Vec<f64> {
        let mut f = vec![0.0; n * n];
        for iy in 0..n {
            for ix in 0..n {
                let (x, y) = (
                    (ix as f64 + 0.5) * l / n as f64,
                    (iy as f64 + 0.5) * l / n as f64,
                );
                f[iy * n + ix] = 5.0
                    + amp
                        * angles
                            .iter()
                            .map(|a| (k * (x * a.cos() + y * a.sin())).cos())
                            .sum::<f64>();
            }
        }
        f
    }

    #[test]
    fn stripes_squares_and_hexagons_have_their_order_parameters() {
        let (n, l) = (64, 64.0);
        let k = TAU * 8.0 / l;
        let band = [k - 0.05, k + 0.05];
        let q = |angles: &[f64]| angular_order(&wave(n, l, k, angles, 1.0), n, n, [l, l], band);
        let [q2, q4, q6] = q(&[0.0]);
        assert!(
            q2 > 0.99 && q4 > 0.99 && q6 > 0.99,
            "stripes {q2} {q4} {q6}"
        );
        let [q2, q4, q6] = q(&[0.0, TAU / 4.0]);
        assert!(
            q2 < 0.01 && q4 > 0.99 && q6 < 0.01,
            "squares {q2} {q4} {q6}"
        );
        // Hexagons need modes at 60°: on the box's grid they sit near it, so the
        // order is high but not exact.
        let hex = [0.0, TAU / 6.0, TAU / 3.0];
        let [q2, q4, q6] = q(&hex);
        assert!(q2 < 0.2 && q4 < 0.2 && q6 > 0.5, "hexagons {q2} {q4} {q6}");
    }

    #[test]
    fn local_order_tells_stripes_squares_and_hexagons_apart_across_domains() {
        let (n, l) = (96, 96.0);
        let k = TAU * 6.0 / l;
        let lambda = TAU / k;
        let order = |f: &[f64]| {
            let mean = f.iter().sum::<f64>() / f.len() as f64;
            let part: Vec<f64> = f.iter().map(|h| h - mean).collect();
            local_order(&part, n, n, [l, l], lambda)
        };
        let stripes = order(&wave(n, l, k, &[0.3], 1.0));
        assert!(stripes.coherence > 0.9, "{stripes:?}");
        let squares = order(&wave(n, l, k, &[0.0, TAU / 4.0], 1.0));
        assert!(squares.coherence < 0.2 && squares.psi4 > 0.9, "{squares:?}");
        // Hexagons in two domains turned by 30°: the left and right halves.
        let a = wave(n, l, k, &[0.0, TAU / 6.0, TAU / 3.0], 1.0);
        let b = wave(n, l, k, &[TAU / 12.0, TAU / 4.0, 5.0 * TAU / 12.0], 1.0);
        let two: Vec<f64> = (0..n * n)
            .map(|j| if j % n < n / 2 { a[j] } else { b[j] })
            .collect();
        let hex = order(&two);
        assert!(
            hex.coherence < 0.3 && hex.psi6 > 0.7 && hex.psi6 > hex.psi4,
            "{hex:?}"
        );
        let band = [k - 0.5 * TAU / l, k + 0.5 * TAU / l];
        let [_, _, q6] = angular_order(&two, n, n, [l, l], band);
        assert!(q6 < hex.psi6, "global Q6 {q6} against local {}", hex.psi6);
    }

    #[test]
    fn shells_count_stripes_and_their_changes() {
        let l = [160.0, 12.0];
        assert_eq!(shell(TAU * 7.0 / 160.0, l), Some(7));
        assert_eq!(shell(TAU * 7.4 / 160.0, l), Some(7));
        assert_eq!(shell(f64::NAN, l), None);
        assert_eq!(shell(0.0, l), None);
        let c = ShellCount::of([Some(8), None, Some(8), Some(9), Some(8)]).unwrap();
        assert_eq!((c.first, c.last, c.min, c.max), (8, 8, 8, 9));
        assert_eq!((c.changes, c.fields), (2, 4));
        assert_eq!((c.modal, c.modal_fields), (8, 3));
        assert!(!c.steady());
        assert_eq!(c.describe(), "8 → 8 (8..9, 2 changes; 8 in 3 of 4 fields)");
        // A tie goes to the smaller shell.
        let tie = ShellCount::of([Some(9), Some(8)]).unwrap();
        assert_eq!((tie.modal, tie.modal_fields), (8, 1));
        assert!(ShellCount::of([Some(7); 3]).unwrap().steady());
        assert_eq!(ShellCount::of([None, None]), None);
    }

    #[test]
    fn shells_are_read_once_per_period_where_the_pattern_shows() {
        let l = [160.0, 12.0];
        let k = |n: f64| TAU * n / 160.0;
        // Seven stripes sharp on even cycles, the long undulation (one shell)
        // on odd ones, where the pattern is faint.
        let fields: Vec<(f64, f64, f64)> = (0..20)
            .map(|c| {
                if c % 2 == 0 {
                    (c as f64, k(7.0), 60.0)
                } else {
                    (c as f64, k(1.0), 12.0)
                }
            })
            .collect();
        let (c, stride, residue) = pattern_shells(&fields, Some(2), l).unwrap();
        assert_eq!((stride, residue), (2, 0));
        assert!(c.steady() && c.first == 7 && c.fields == 10, "{c:?}");
        // Every field, without a period: the faint ones move the count.
        let (all, stride, _) = pattern_shells(&fields, None, l).unwrap();
        assert_eq!(stride, 1);
        assert_eq!((all.changes, all.fields), (19, 20));
        // A change on the sharp cycles is still one.
        let mut lost = fields.clone();
        lost[12].1 = k(6.0);
        lost[14].1 = k(6.0);
        let (c, _, _) = pattern_shells(&lost, Some(2), l).unwrap();
        assert_eq!((c.first, c.last, c.changes), (7, 7, 2));
    }

    #[test]
    fn a_strip_that_loses_a_stripe_in_the_window_is_not_stationary() {
        // f/2 stripes across a 64 × 4 strip, saturated from the start: eight
        // throughout, or eight until cycle 30 and seven after. The window is
        // cycles 20–39.
        let (nx, ny, l) = (64, 4, [64.0, 4.0]);
        let run = |lose_at: usize| {
            let mut height = Vec::new();
            let (mut cycle, mut phase) = (Vec::new(), Vec::new());
            for c in 0..40 {
                let n = if c < lose_at { 8.0 } else { 7.0 };
                let sign = if c % 2 == 0 { 1.0 } else { -1.0 };
                for i in 0..nx * ny {
                    let x = (i % nx) as f64 + 0.5;
                    height.push(5.0 + sign * (TAU * n * x / l[0]).cos());
                }
                cycle.push(c as f64);
                phase.push(0.0);
            }
            summarize(
                &HeightFields::from_parts(nx, ny, l, height, cycle, phase),
                None,
            )
            .unwrap()
            .0
        };
        let steady = run(40);
        assert!(steady.stationary, "{steady:?}");
        assert_eq!(steady.shells.map(|c| (c.first, c.changes)), Some((8, 0)));
        let lost = run(30);
        assert!(!lost.stationary, "{lost:?}");
        assert_eq!(
            lost.shells.map(|c| (c.first, c.last, c.changes)),
            Some((8, 7, 1))
        );
        // Saturation and symmetry alone would have called it stationary.
        assert!(lost.saturation_cycle.is_some_and(|c| c <= lost.from_cycle));
        assert!(lost.order_drift.iter().all(|d| d.abs() <= DRIFT));
        // A loss before the window leaves it stationary.
        assert!(run(15).stationary);
    }

    #[test]
    fn a_growing_f_over_4_square_pattern_is_summarized() {
        let (n, l) = (48, 48.0);
        let k = TAU * 6.0 / l;
        let mut height = Vec::new();
        let (mut cycle, mut phase) = (Vec::new(), Vec::new());
        for c in 0..40 {
            // Amplitude grows and saturates by cycle 10; a standing wave at f/4
            // sampled once per cycle: cos(2πc/4 + π/4) = +, -, -, +, …
            let amp = (c as f64 / 10.0).min(1.0) * (TAU * c as f64 / 4.0 + TAU / 8.0).cos();
            let mut f = wave(n, l, k, &[0.0, TAU / 4.0], amp);
            // Grain-scale roughness that no standing wave has.
            for (j, h) in f.iter_mut().enumerate() {
                *h += 0.05 * ((j * 7919) % 13) as f64 / 13.0;
            }
            height.extend(f);
            cycle.push(c as f64);
            phase.push(0.0);
        }
        let r = HeightFields::from_parts(n, n, [l, l], height, cycle, phase);
        let (s, all) = summarize(&r, None).unwrap();
        assert_eq!(all.len(), 40);
        assert_eq!(s.kind, PatternKind::Squares, "{s:?}");
        assert_eq!(s.period, Some(4), "{s:?}");
        assert!((s.dominant.k - k).abs() < 0.5 * TAU / l, "{s:?}");
        assert!(s.corr[1] < -0.9 && s.corr[2] > 0.9, "{:?}", s.corr);
    }
}
