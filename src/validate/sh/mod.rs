//! The stochastic Swift–Hohenberg model against the noisy waves of an EDMD
//! layer below onset: the bundles of `models/reference/preonset/run.sh`
//! (`models/reference/preonset/GAMMA/`: a 100σ periodic box of 60,000 rough
//! grains, μ = 0.5, at the onset sweep's f* = 0.4 and h = 5.42σ), each measured
//! by `shaken edmd fluctuations` (the rings of `S(k)` with errors, the shells'
//! decay rates). Independent runs of a Γ (other seeds, bundled as
//! `GAMMA/seed-SEED/`) are combined with its own as one longer record (see
//! `runs`): records longer than a session are made of several runs.
//!
//! **The f/2 waves.** What is fitted is `S_{f/2}` (the power of the waves that
//! change sign from one cycle to the next, see
//! [`crate::edmd::fluctuations`]): the waves below an f/2 onset are
//! subharmonic, and the layer's slow heaping on the box's own scale, which is
//! not, would otherwise sit on top of them.
//!
//! **Background.** The surface of a layer of grains is rough on the grain
//! scale, which adds a nearly white part to `S(k)`; it is measured as the mean
//! of the rings with `1 < kσ < 2` (wavelengths of 3 to 6 σ) and subtracted
//! (errors added in quadrature) before the fits and the comparison. A Γ whose
//! highest ring near the peak stands less than [`PEAK_OVER_BACKGROUND`] times
//! the background has no f/2 peak.
//!
//! **Fits.** At each Γ the standard form `S = F'/(−ε' + (k² − k0²)²)` (k in
//! 1/σ) is fitted to the rings with `0.5 k0 < k < 1.5 k0`, weighted by their
//! errors, `k0` started at the peak shell and the window set again from the
//! fitted `k0` once. Goldman's form `F/(−ε + ξ0²(k² − k0²)²/(4k0²))` is the
//! same curve with `ε = ε'ξ0²/(4k0²)`; with `ε = (Γ − Γc)/Γc` (its definition
//! as the reduced drive) the straight line `ε'(Γ)` gives both `Γc` (its root)
//! and `ξ0 = 2k0/√(Γc dε'/dΓ)`. Goldman's ε at each Γ then follows, and the
//! fit in Goldman's form at that ε (`shaken sh fit --form goldman`) gives
//! `ξ0` and `F` per Γ. A Γ whose `S(k)` has no peak with a half maximum on
//! both sides in the window is reported and left out.
//!
//! **Criteria**, each printed with its number:
//! - the record: `S` at the peak shell has a statistical error of at most
//!   [`PEAK_ERROR_MAX`] at every Γ (with the cycles that would take, the error
//!   falling as `1/√N`);
//! - each fit `χ²/dof ≤ 2`;
//! - `ε'(Γ)` is a line (`χ²/dof ≤ 2`) whose root lies within ±0.05 of the
//!   onset measured by the onset sweep (`shaken validate onset`);
//! - `S_max = F'/|ε'| ∝ δ^γ` with `γ = −1 ± 0.15` and the full width at half
//!   maximum `∝ δ^ν` with `ν = 0.5 ± 0.1`, `δ = (Γc − Γ)/Γc` with the
//!   extrapolated Γc (against δ, not against the fitted ε', which would make
//!   ν = ½ by construction);
//! - the fitted `k0` within one k-shell (`2π/50σ`) of the pattern's
//!   wavenumber just above onset (the onset sweep's first Γ above Γc);
//! - the decay rate `r` of the peak shell's modes against Goldman's `|ε|/τ0`
//!   with `ε = (Γ − Γc)/Γc`: model-free, `r(Γ)` over the Γ with an f/2 peak is
//!   a line (`χ²/dof ≤ 2`) vanishing within ±0.05 of the measured onset; its
//!   slope is `−1/(Γc τ0)`;
//! - a linear Swift–Hohenberg run (`g3 = 0`, the fitted `ε'`, `k0`, `F'` in
//!   σ units, the same 100σ box and 1σ grid) reproduces the EDMD shells in the
//!   window within their errors (`χ²/dof ≤ 2`, both errors).
//!
//! A criterion that cannot be evaluated (fewer than three fitted Γ for a
//! line, no decay resolved) is MISSING, which fails.

mod figures;
mod runs;

pub use figures::{s_max_figure, spectra_figure};

use crate::analysis::fit::{Line, fit_line};
use crate::edmd::bundle::BundleSummary;
use crate::edmd::fluctuations::K_MAX;
use crate::output::{Progress, Table};
use crate::scene::BoxError;
use crate::swift_hohenberg::fit::{
    FitForm, MeasuredSpectrum, SpectrumFit, SpectrumFitError, fit_spectrum,
};
use crate::swift_hohenberg::params::Numerics;
use crate::swift_hohenberg::params::ShParams;
use crate::swift_hohenberg::run::{Outputs, RunSpec, run};
use serde::Serialize;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

/// Largest χ²/dof of a fit or a comparison.
pub const CHI2_MAX: f64 = 2.0;
/// How far the extrapolated onset may lie from the measured one.
pub const ONSET_TOLERANCE: f64 = 0.05;
/// Expected exponent of the peak height, and its tolerance.
pub const GAMMA_EXPONENT: (f64, f64) = (-1.0, 0.15);
/// Expected exponent of the peak width, and its tolerance.
pub const NU_EXPONENT: (f64, f64) = (0.5, 0.1);
/// The onset sweep's box side, σ: its k-shell is the tolerance on `k0`.
pub const ONSET_BOX: f64 = 50.0;
/// A spectrum has a peak when its highest ring stands this many times the
/// background.
pub const PEAK_OVER_BACKGROUND: f64 = 2.0;
/// Largest relative statistical error of `S` at the peak shell.
pub const PEAK_ERROR_MAX: f64 = 0.05;
/// The column fitted: the f/2 part of the spectrum.
const S: &str = "S_half";
/// Its error.
const S_ERR: &str = "S_half_err";

/// One Γ.
#[derive(Debug, Clone, Serialize)]
pub struct Level {
    /// Γ.
    pub gamma: f64,
    /// The bundle.
    pub dir: PathBuf,
    /// Cycles averaged, over every run.
    pub frames: usize,
    /// The bundles of its runs: the Γ's own first, then its `seed-*/` runs.
    pub run_dirs: Vec<PathBuf>,
    /// Cycles of each run, in the same order.
    pub run_frames: Vec<usize>,
    /// The rings, the runs combined.
    #[serde(skip)]
    pub rings: Table,
    /// The white background subtracted before fitting, σ⁴, and its error.
    pub background: (f64, f64),
    /// Relative error of `S` at the peak shell.
    pub peak_error: f64,
    /// The peak shell's wavenumber, 1/σ.
    pub k_peak: f64,
    /// The peak shell's decay rate per cycle and its error, if resolved.
    pub peak_decay: Option<(f64, f64)>,
    /// The standard-form fit, if the spectrum has a peak.
    pub standard: Option<SpectrumFit>,
    /// Why there is no fit.
    pub no_fit: Option<String>,
    /// The rings the fit used.
    #[serde(skip)]
    pub window: Option<MeasuredSpectrum>,
    /// Goldman's ε (from the line ε'(Γ)).
    pub epsilon: Option<f64>,
    /// The Goldman-form fit at that ε.
    pub goldman: Option<SpectrumFit>,
    /// `F'/|ε'|`, σ⁴.
    pub s_max: Option<f64>,
    /// Full width at half maximum of the fitted curve, 1/σ.
    pub width: Option<f64>,
    /// Decay rate of the peak shell's modes, per cycle, and its error.
    pub decay: Option<(f64, f64)>,
    /// χ²/dof of the linear SH run against the EDMD shells in the window.
    pub sh_chi2_dof: Option<f64>,
    /// Why the SH run could not be made.
    pub sh_note: Option<String>,
}

/// One verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is checked.
    pub name: &'static str,
    /// The criterion in words.
    pub criterion: String,
    /// The measured value in words.
    pub measured: String,
    /// PASS, FAIL or MISSING (which fails).
    pub verdict: &'static str,
}

/// The whole comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Every Γ bundled.
    pub levels: Vec<Level>,
    /// The onset measured by the onset sweep.
    pub gamma_c_measured: Option<f64>,
    /// The root of ε'(Γ).
    pub gamma_c_extrapolated: Option<f64>,
    /// Its error.
    pub gamma_c_extrapolated_err: Option<f64>,
    /// `ξ0`, σ.
    pub xi0: Option<f64>,
    /// The exponent of `S_max` against δ.
    pub s_max_exponent: Option<f64>,
    /// Its error.
    pub s_max_exponent_err: Option<f64>,
    /// The exponent of the width against δ.
    pub width_exponent: Option<f64>,
    /// Its error.
    pub width_exponent_err: Option<f64>,
    /// `τ0` in cycles, from the slope of the decay rates.
    pub tau0: Option<f64>,
    /// Where the line of the decay rates against Γ vanishes, and its error.
    pub decay_root: Option<(f64, f64)>,
    /// The pattern's wavenumber just above onset, 1/σ.
    pub k_pattern: Option<f64>,
    /// The verdicts.
    pub checks: Vec<Check>,
    /// Whether every check passed.
    pub pass: bool,
}

/// The bundled runs below onset: `models/reference/preonset` below the current
/// directory, else in the source tree the binary was built from.
pub fn default_dir() -> PathBuf {
    super::reference_dir("preonset")
}

/// The onset of the bundled friction sweep (`shaken validate onset`) and the
/// pattern's dominant wavenumber at its up leg's first Γ above that onset.
pub fn onset_reference(onset_dir: Option<&Path>) -> (Option<f64>, Option<f64>) {
    let Ok(onsets) = super::onset::validate(onset_dir) else {
        return (None, None);
    };
    let Some(gc) = onsets
        .iter()
        .find(|o| o.sweep.name == "friction")
        .and_then(|o| o.gamma_c)
    else {
        return (None, None);
    };
    let up = onset_dir
        .map_or_else(super::onset::default_dir, Path::to_path_buf)
        .join("rough/up");
    let k = std::fs::read_dir(&up).ok().and_then(|entries| {
        entries
            .filter_map(|e| {
                let text = std::fs::read_to_string(e.ok()?.path().join("summary.json")).ok()?;
                let s: BundleSummary = serde_json::from_str(&text).ok()?;
                (s.gamma > gc).then_some((s.gamma, s.pattern.dominant.k))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|p| p.1)
    });
    (Some(gc), k)
}

/// The white background of grain-scale roughness: the mean `S_{f/2}` of the
/// rings with `K_MAX < k < 2 K_MAX` (wavelengths of 3 to 6 σ, shorter than any
/// wave of the layer), and its standard error.
fn background(rings: &Table) -> (f64, f64) {
    let (ck, cs) = (rings.column("k").unwrap_or(0), rings.column(S).unwrap_or(1));
    let v: Vec<f64> = rings
        .rows
        .iter()
        .filter(|r| r[ck] > K_MAX && r[ck] < 2.0 * K_MAX)
        .map(|r| r[cs])
        .collect();
    let n = v.len() as f64;
    if n < 2.0 {
        return (0.0, 0.0);
    }
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// The rings of a bundle with `lo < k < hi` as a spectrum, the background
/// `bg = (B, error)` subtracted.
fn window(rings: &Table, lo: f64, hi: f64, bg: (f64, f64)) -> MeasuredSpectrum {
    let (ck, cs, ce) = (
        rings.column("k").unwrap_or(0),
        rings.column(S).unwrap_or(1),
        rings.column(S_ERR).unwrap_or(2),
    );
    let rows: Vec<&Vec<f64>> = rings
        .rows
        .iter()
        .filter(|r| r[ck] > lo && r[ck] < hi)
        .collect();
    MeasuredSpectrum {
        k: rows.iter().map(|r| r[ck]).collect(),
        s: rows.iter().map(|r| r[cs] - bg.0).collect(),
        s_err: Some(rows.iter().map(|r| r[ce].hypot(bg.1)).collect()),
        mode_density: None,
    }
}

/// Fits the standard form in the window around `k0`, then again around the
/// fitted `k0` (unless that window holds fewer rings, and fewer than five);
/// returns the fit and the rings of its window.
fn fit_level(
    rings: &Table,
    k_peak: f64,
    bg: (f64, f64),
) -> Result<(SpectrumFit, MeasuredSpectrum), String> {
    let explain = |e: SpectrumFitError| match e {
        SpectrumFitError::AboveOnset(eps) => format!(
            "the peak is sharper than any spectrum below onset (best ε' = {eps:.2e} ≥ 0): \
             at or above onset in this box"
        ),
        e => e.to_string(),
    };
    let first = window(rings, 0.5 * k_peak, 1.5 * k_peak, bg);
    let top = first.s.iter().copied().fold(f64::NAN, f64::max);
    if top.is_nan() || top < (PEAK_OVER_BACKGROUND - 1.0) * bg.0 {
        return Err(format!(
            "no f/2 peak: the highest ring near k = {k_peak:.3}/σ stands {:.2}× the \
             grain-scale background {:.3} σ⁴ (a peak needs {PEAK_OVER_BACKGROUND}×)",
            1.0 + top / bg.0,
            bg.0
        ));
    }
    let f = fit_spectrum(&first, FitForm::Standard).map_err(explain)?;
    let k0 = f.k0.value;
    if !(0.5 * k_peak..1.5 * k_peak).contains(&k0) {
        return Err(format!(
            "the fitted k0 = {k0:.4}/σ leaves the window around the peak shell's {k_peak:.4}/σ"
        ));
    }
    let data = window(rings, 0.5 * k0, 1.5 * k0, bg);
    if data.k.len() < first.k.len().min(5) {
        // The window around the fitted k0 holds too few rings to refit.
        return Ok((f, first));
    }
    let f = fit_spectrum(&data, FitForm::Standard).map_err(explain)?;
    Ok((f, data))
}

/// Full width at half maximum of `F/(−ε + (k² − k0²)²)` in k.
fn fwhm(fit: &SpectrumFit) -> f64 {
    let (k0, e) = (fit.k0.value, fit.epsilon.value.abs().sqrt());
    let hi = (k0 * k0 + e).sqrt();
    let lo = (k0 * k0 - e).max(0.0).sqrt();
    hi - lo
}

fn verdict(ok: bool) -> &'static str {
    if ok { "PASS" } else { "FAIL" }
}

fn missing(name: &'static str, criterion: String, why: &str) -> Check {
    Check {
        name,
        criterion,
        measured: why.to_string(),
        verdict: "MISSING",
    }
}

/// A linear SH run with the standard-form parameters `fit` in the EDMD box,
/// against the EDMD shells in the window: χ²/dof with both errors.
///
/// The run is made in units of `1/k0`: lengths `x̃ = k0 x` and times
/// `t̃ = k0⁴ t` turn `∂tψ = ε'ψ − (∇² + k0²)²ψ + η`, `⟨ηη⟩ = 2F'δδ`, into the
/// solver's standard form with `k̃0 = 1`, `ε̃ = ε'/k0⁴`, `F̃ = F'/k0²`, and its
/// spectrum back into σ units is `S = S̃/k0²` at `k = k0 k̃`.
fn sh_against_shells(
    fit: &SpectrumFit,
    shells: &Table,
    box_side: f64,
    bg: (f64, f64),
    seed: u64,
) -> Result<f64, BoxError> {
    let k0 = fit.k0.value;
    let eps = fit.epsilon.value / k0.powi(4);
    // With g3 = 0 the equation is linear and its exponential integrator exact
    // for any step: steps of a quarter of the slowest relaxation time (at most
    // the solver's 100), 400 of those times after a transient of 20.
    let relax = 1.0 / eps.abs();
    let dt = (0.25 * relax).min(100.0);
    let spec = RunSpec {
        params: ShParams {
            epsilon: eps,
            k0: 1.0,
            g2: 0.0,
            g3: 0.0,
            gs: 0.0,
            noise: fit.noise.value / (k0 * k0),
            form: crate::swift_hohenberg::params::Form::Standard,
        },
        n: (box_side.round() as usize).max(8) & !1,
        periods: box_side * k0 / TAU,
        numerics: Numerics {
            dt,
            scheme: crate::swift_hohenberg::params::Scheme::Etdrk2,
            dealias: false,
        },
        time: 420.0 * relax,
        transient: 20.0 * relax,
        seed,
        initial_amplitude: 0.0,
        snapshots: 0,
    };
    let out = run(&spec, &Outputs::default(), &Progress::new(0, "", true))?;
    let (ck, cs, ce) = (
        shells.column("k").unwrap_or(0),
        shells.column(S).unwrap_or(1),
        shells.column(S_ERR).unwrap_or(2),
    );
    let mut chi2 = 0.0;
    let mut points = 0;
    for r in shells
        .rows
        .iter()
        .filter(|r| r[ck] > 0.5 * k0 && r[ck] < 1.5 * k0)
    {
        let Some(i) = out
            .k
            .iter()
            .position(|&k| (k * k0 - r[ck]).abs() < 1e-6 * r[ck])
        else {
            continue;
        };
        let (s, e) = (out.s[i] / (k0 * k0), out.s_err[i] / (k0 * k0));
        chi2 += (s - (r[cs] - bg.0)).powi(2) / (r[ce].powi(2) + bg.1.powi(2) + e * e);
        points += 1;
    }
    if points == 0 {
        return Err("no EDMD shell matches a shell of the SH run".into());
    }
    Ok(chi2 / points as f64)
}

/// Reads every `GAMMA/` bundle under `reference` (default [`default_dir`]),
/// each with the independent runs bundled below it as `GAMMA/seed-SEED/`
/// (combined, see `runs`),
/// fits and judges them. `gamma_c` is the measured onset, `k_pattern` the
/// pattern's wavenumber just above it.
pub fn validate(
    reference: Option<&Path>,
    gamma_c: Option<f64>,
    k_pattern: Option<f64>,
) -> Result<Report, BoxError> {
    let root = reference.map_or_else(default_dir, Path::to_path_buf);
    let mut dirs: Vec<(f64, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(&root).map_err(|e| {
        format!(
            "{}: cannot list the bundles below onset: {e}",
            root.display()
        )
    })? {
        let path = entry?.path();
        if let Some(g) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.parse::<f64>().ok())
            && path.join("fluctuations.csv").is_file()
        {
            dirs.push((g, path));
        }
    }
    dirs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut levels = Vec::new();
    for (gamma, dir) in dirs {
        let runs::Measured {
            dirs: run_dirs,
            frames: run_frames,
            rings,
            shells,
            k_peak,
            peak_error,
            peak_decay,
            dk,
        } = runs::read_level(&dir)?;
        let bg = background(&rings);
        let (standard, window, no_fit) = match fit_level(&rings, k_peak, bg) {
            Ok((f, w)) => (Some(f), Some(w), None),
            Err(e) => (None, None, Some(e)),
        };
        let decay = standard.as_ref().and_then(|f| {
            let (ck, cr, ce) = (
                shells.column("k")?,
                shells.column("rate")?,
                shells.column("rate_err")?,
            );
            let row = shells.rows.iter().min_by(|a, b| {
                (a[ck] - f.k0.value)
                    .abs()
                    .total_cmp(&(b[ck] - f.k0.value).abs())
            })?;
            (row[cr].is_finite() && row[ce].is_finite()).then_some((row[cr], row[ce]))
        });
        let box_side = dk.map_or(100.0, |dk| TAU / dk);
        let (sh_chi2_dof, sh_note) = match &standard {
            Some(f) => match sh_against_shells(f, &shells, box_side, bg, 1) {
                Ok(c) => (Some(c), None),
                Err(e) => (None, Some(e.to_string())),
            },
            None => (None, None),
        };
        levels.push(Level {
            gamma,
            dir,
            frames: run_frames.iter().sum(),
            run_dirs,
            run_frames,
            rings,
            background: bg,
            peak_error,
            k_peak,
            peak_decay,
            s_max: standard
                .as_ref()
                .map(|f| f.noise.value / f.epsilon.value.abs()),
            width: standard.as_ref().map(fwhm),
            standard,
            no_fit,
            window,
            epsilon: None,
            goldman: None,
            decay,
            sh_chi2_dof,
            sh_note,
        });
    }
    if levels.is_empty() {
        return Err(format!("{}: no GAMMA/ bundle with fluctuations.csv", root.display()).into());
    }
    judge(levels, gamma_c, k_pattern)
}

fn line_of(points: &[(f64, f64, f64)]) -> Option<Line> {
    let x: Vec<f64> = points.iter().map(|p| p.0).collect();
    let y: Vec<f64> = points.iter().map(|p| p.1).collect();
    let e: Vec<f64> = points.iter().map(|p| p.2).collect();
    fit_line(&x, &y, Some(&e)).ok()
}

fn judge(
    mut levels: Vec<Level>,
    gamma_c: Option<f64>,
    k_pattern: Option<f64>,
) -> Result<Report, BoxError> {
    let mut checks = Vec::new();
    let fitted: Vec<usize> = (0..levels.len())
        .filter(|&i| levels[i].standard.is_some())
        .collect();
    let standard: Vec<Option<SpectrumFit>> = levels.iter().map(|l| l.standard.clone()).collect();
    let fits = |i: usize| standard[i].as_ref().expect("fitted");
    // The record: S at the peak within PEAK_ERROR_MAX. Errors fall as
    // 1/√N, which gives the cycles a Γ needs.
    let worst = levels.iter().map(|l| l.peak_error).fold(f64::NAN, f64::max);
    checks.push(Check {
        name: "record",
        criterion: format!(
            "S at the peak shell within {:.0}% (statistical error) at every Γ",
            100.0 * PEAK_ERROR_MAX
        ),
        measured: levels
            .iter()
            .map(|l| {
                let need = l.frames as f64 * (l.peak_error / PEAK_ERROR_MAX).powi(2);
                if l.peak_error <= PEAK_ERROR_MAX {
                    format!("Γ {}: {:.1}%", l.gamma, 100.0 * l.peak_error)
                } else {
                    format!(
                        "Γ {}: {:.1}% (about {:.0} cycles for {:.0}%)",
                        l.gamma,
                        100.0 * l.peak_error,
                        need.ceil(),
                        100.0 * PEAK_ERROR_MAX
                    )
                }
            })
            .collect::<Vec<_>>()
            .join(", "),
        verdict: verdict(worst <= PEAK_ERROR_MAX),
    });
    // Each fit.
    let worst = fitted
        .iter()
        .map(|&i| fits(i).reduced_chi2)
        .fold(f64::NAN, f64::max);
    checks.push(if fitted.is_empty() {
        missing(
            "fits",
            format!("χ²/dof ≤ {CHI2_MAX} at every Γ"),
            "no Γ has a peak to fit",
        )
    } else {
        Check {
            name: "fits",
            criterion: format!("χ²/dof ≤ {CHI2_MAX} at every Γ over 0.5 k0 < k < 1.5 k0"),
            measured: fitted
                .iter()
                .map(|&i| format!("Γ {}: {:.2}", levels[i].gamma, fits(i).reduced_chi2))
                .collect::<Vec<_>>()
                .join(", "),
            verdict: verdict(worst <= CHI2_MAX),
        }
    });
    // ε'(Γ).
    let eps_points: Vec<(f64, f64, f64)> = fitted
        .iter()
        .map(|&i| {
            (
                levels[i].gamma,
                fits(i).epsilon.value,
                fits(i).epsilon.error,
            )
        })
        .collect();
    let line = (eps_points.len() >= 3)
        .then(|| line_of(&eps_points))
        .flatten();
    let criterion = format!(
        "ε'(Γ) a line (χ²/dof ≤ {CHI2_MAX}) crossing zero within ±{ONSET_TOLERANCE} of the measured Γc"
    );
    let (mut gc_ext, mut gc_err, mut xi0) = (None, None, None);
    match (&line, gamma_c) {
        (Some(l), Some(gc)) => {
            let (root, err) = l.root();
            gc_ext = Some(root);
            gc_err = Some(err);
            let chi = l.chi2 / l.dof.max(1) as f64;
            checks.push(Check {
                name: "onset",
                criterion,
                measured: format!(
                    "root {root:.3} ± {err:.3} (measured {gc:.3}), line χ²/dof {chi:.2}"
                ),
                verdict: verdict((root - gc).abs() <= ONSET_TOLERANCE && chi <= CHI2_MAX),
            });
            // Goldman's ε = (Γ − Γc)/Γc.
            let k0_mean =
                fitted.iter().map(|&i| fits(i).k0.value).sum::<f64>() / fitted.len() as f64;
            if l.slope > 0.0 {
                xi0 = Some(2.0 * k0_mean / (root * l.slope).sqrt());
            }
            for &i in &fitted {
                let eps = (levels[i].gamma - root) / root;
                levels[i].epsilon = Some(eps);
                if eps < 0.0
                    && let Some(w) = &levels[i].window
                {
                    levels[i].goldman = fit_spectrum(w, FitForm::Goldman { epsilon: eps }).ok();
                }
            }
        }
        (None, _) => checks.push(missing("onset", criterion, "fewer than three Γ fitted")),
        (_, None) => checks.push(missing(
            "onset",
            criterion,
            "the onset sweep is not bundled",
        )),
    }
    // Exponents against δ.
    let mut exps = [None, None];
    for (slot, (name, (want, tol), value)) in [
        ("S_max exponent γ", GAMMA_EXPONENT, 0usize),
        ("width exponent ν", NU_EXPONENT, 1usize),
    ]
    .into_iter()
    .enumerate()
    {
        let criterion = format!("{name} = {want} ± {tol} against δ = (Γc − Γ)/Γc");
        let Some(gc) = gc_ext else {
            checks.push(missing(
                if slot == 0 { "s_max" } else { "width" },
                criterion,
                "no extrapolated Γc",
            ));
            continue;
        };
        let pts: Vec<(f64, f64, f64)> = fitted
            .iter()
            .filter(|&&i| levels[i].gamma < gc)
            .map(|&i| {
                let f = fits(i);
                let d = ((gc - levels[i].gamma) / gc).ln();
                let re = f.epsilon.error / f.epsilon.value.abs();
                if value == 0 {
                    let rf = f.noise.error / f.noise.value;
                    (
                        (d),
                        (f.noise.value / f.epsilon.value.abs()).ln(),
                        (rf * rf + re * re).sqrt(),
                    )
                } else {
                    (d, fwhm(f).ln(), 0.5 * re)
                }
            })
            .collect();
        match (pts.len() >= 2).then(|| line_of(&pts)).flatten() {
            Some(l) => {
                exps[slot] = Some((l.slope, l.slope_err));
                checks.push(Check {
                    name: if slot == 0 { "s_max" } else { "width" },
                    criterion,
                    measured: format!("{:.3} ± {:.3} over {} Γ", l.slope, l.slope_err, pts.len()),
                    verdict: verdict((l.slope - want).abs() <= tol),
                });
            }
            None => checks.push(missing(
                if slot == 0 { "s_max" } else { "width" },
                criterion,
                "fewer than two fitted Γ below the extrapolated onset",
            )),
        }
    }
    // k0 against the pattern just above onset.
    let dk = TAU / ONSET_BOX;
    let criterion = format!(
        "k0 within one k-shell (2π/{ONSET_BOX}σ = {dk:.4}/σ) of the pattern's k just above onset"
    );
    match (k_pattern, fitted.last()) {
        (Some(kp), Some(&i)) => {
            let k0 = fits(i).k0.value;
            checks.push(Check {
                name: "k0",
                criterion,
                measured: format!("k0 {k0:.4}/σ at Γ {} against {kp:.4}/σ", levels[i].gamma),
                verdict: verdict((k0 - kp).abs() <= dk),
            });
        }
        _ => checks.push(missing(
            "k0",
            criterion,
            "no fit or no pattern above onset bundled",
        )),
    }
    // Decay rates against |ε|/τ0, model-free: Goldman's r = |ε|/τ0 with
    // ε = (Γ − Γc)/Γc is a line in Γ through zero at Γc, of slope −1/(Γc τ0).
    let criterion = format!(
        "decay rate r(Γ) of the peak's modes a line (χ²/dof ≤ {CHI2_MAX}) vanishing within \
         ±{ONSET_TOLERANCE} of the measured Γc (r = |ε|/τ0)"
    );
    let rates: Vec<(f64, f64, f64)> = levels
        .iter()
        .filter(|l| {
            !l.no_fit
                .as_deref()
                .is_some_and(|w| w.starts_with("no f/2 peak"))
        })
        .filter_map(|l| Some((l.gamma, l.peak_decay?.0, l.peak_decay?.1)))
        .filter(|p| p.2 > 0.0)
        .collect();
    let mut tau0 = None;
    let mut decay_root = None;
    match (
        (rates.len() >= 3).then(|| line_of(&rates)).flatten(),
        gamma_c,
    ) {
        (Some(l), Some(gc)) => {
            let (root, err) = l.root();
            let chi = l.chi2 / l.dof.max(1) as f64;
            decay_root = Some((root, err));
            tau0 = (l.slope < 0.0).then(|| -1.0 / (root * l.slope));
            checks.push(Check {
                name: "decay",
                criterion,
                measured: format!(
                    "r = 0 at Γ {root:.3} ± {err:.3} (measured Γc {gc:.3}), χ²/dof {chi:.2}, \
                     τ0 = {} cycles ({})",
                    tau0.map_or("-".into(), |t| format!("{t:.2}")),
                    rates
                        .iter()
                        .map(|p| format!("Γ {}: {:.4} ± {:.4}", p.0, p.1, p.2))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                verdict: verdict(
                    l.slope < 0.0 && (root - gc).abs() <= ONSET_TOLERANCE && chi <= CHI2_MAX,
                ),
            });
        }
        (None, _) => checks.push(missing(
            "decay",
            criterion,
            "fewer than three Γ with an f/2 peak and a resolved decay",
        )),
        (_, None) => checks.push(missing(
            "decay",
            criterion,
            "the onset sweep is not bundled",
        )),
    }
    // The SH run.
    let criterion = format!(
        "a linear SH run with the fitted parameters matches the EDMD shells (χ²/dof ≤ {CHI2_MAX})"
    );
    let sh: Vec<(f64, f64)> = levels
        .iter()
        .filter_map(|l| Some((l.gamma, l.sh_chi2_dof?)))
        .collect();
    checks.push(if sh.is_empty() {
        missing("sh_run", criterion, "no Γ fitted")
    } else {
        Check {
            name: "sh_run",
            criterion,
            measured: sh
                .iter()
                .map(|(g, c)| format!("Γ {g}: {c:.2}"))
                .collect::<Vec<_>>()
                .join(", "),
            verdict: verdict(sh.iter().all(|p| p.1 <= CHI2_MAX)),
        }
    });
    let pass = checks.iter().all(|c| c.verdict == "PASS");
    Ok(Report {
        levels,
        gamma_c_measured: gamma_c,
        gamma_c_extrapolated: gc_ext,
        gamma_c_extrapolated_err: gc_err,
        xi0,
        s_max_exponent: exps[0].map(|e| e.0),
        s_max_exponent_err: exps[0].map(|e| e.1),
        width_exponent: exps[1].map(|e| e.0),
        width_exponent_err: exps[1].map(|e| e.1),
        tau0,
        decay_root,
        k_pattern,
        checks,
        pass,
    })
}

impl Level {
    /// The cycles averaged, by run where there are several (`380+400`).
    pub fn cycles(&self) -> String {
        self.run_frames
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join("+")
    }
}

impl Report {
    /// The table and the verdicts, as printed by `shaken validate sh`.
    pub fn lines(&self) -> Vec<String> {
        let mut out = vec![format!(
            "{:>6} {:>9} {:>9} {:>11} {:>8} {:>9} {:>10} {:>8} {:>9} {:>8} {:>7}",
            "Γ", "cycles", "S_pk err", "ε'", "k0", "F'", "S_max", "width", "ε", "r/cycle", "SH χ²"
        )];
        for l in &self.levels {
            let Some(f) = &l.standard else {
                out.push(format!(
                    "{:>6} {:>9} {:>8.1}%  peak shell k {:.4}/σ{}; no fit: {}",
                    l.gamma,
                    l.cycles(),
                    100.0 * l.peak_error,
                    l.k_peak,
                    l.peak_decay.map_or(String::new(), |d| format!(
                        ", r {:.4} ± {:.4}/cycle",
                        d.0, d.1
                    )),
                    l.no_fit.as_deref().unwrap_or("")
                ));
                continue;
            };
            out.push(format!(
                "{:>6} {:>9} {:>8.1}% {:>11.3e} {:>8.4} {:>9.3e} {:>10.2} {:>8.4} {:>9} {:>8} {:>7}",
                l.gamma,
                l.cycles(),
                100.0 * l.peak_error,
                f.epsilon.value,
                f.k0.value,
                f.noise.value,
                l.s_max.unwrap_or(f64::NAN),
                l.width.unwrap_or(f64::NAN),
                l.epsilon.map_or("-".into(), |e| format!("{e:.4}")),
                l.decay.map_or("-".into(), |d| format!("{:.4}", d.0)),
                l.sh_chi2_dof.map_or("-".into(), |c| format!("{c:.2}")),
            ));
        }
        if let Some(x) = self.xi0 {
            out.push(format!("ξ0 = {x:.2} σ from the slope of ε'(Γ)"));
        }
        for c in &self.checks {
            out.push(format!(
                "{:<7} {:<8} {} — {}",
                c.verdict, c.name, c.measured, c.criterion
            ));
        }
        out
    }
}
