//! The oscillon lattice against EDMD square patterns: the bundled runs of
//! `models/reference/lattice/run.sh` (`models/reference/lattice/mu-MU/`: a
//! 160σ periodic box of 84,275 grains at Γ = 3.0, f* = 0.25, h = 2.97σ, grain
//! friction μ = MU), whose peak tracks (`peaks.csv`, from `shaken edmd
//! peaks`, time in drive cycles) are analysed here. These make the friction
//! series, one box size, from which melting is located. Bundles of the same
//! drive in another box (`boxL/mu-MU/`, `run.sh` with `BOX=L`) are judged
//! alike but stay out of the series; the 170σ box holds a crystal of 65
//! peaks where the 160σ box holds one of 58.
//!
//! A bundle whose scene has periodic sides in a square box is analysed as one
//! crystal in that box ([`crystal_modes`]: its own normal modes); any other
//! (an experiment's field of view) as an open patch ([`fit_tracks`]: a block's
//! space–time spectrum). Every bundle's frames also give the order of the
//! peaks whatever their tracks ([`frame_order`]: defects and the global
//! four-fold order), which measures melting where no crystal is left.
//!
//! **Criteria**, per friction, for a crystal:
//! - *square*: the four-fold bond order of the sites `ψ4 > 0.8`;
//! - *springs*: the modes' variances follow the harmonic lattice of springs
//!   K1, K2 with white detection noise, `χ²/dof ≤ 2`;
//! - *Lindemann*: the fitted springs' Lindemann ratio within 20% of the
//!   measured one;
//! - *bath*: the modes' autocorrelations follow damped oscillators of the
//!   fitted springs in one bath (`ω₀² = (K1/m) κ/K1`, one damping rate),
//!   `χ²/dof ≤ 2`; its `√(K1/m)/π` is the crystal's `f_BZ/f`;
//! - *model*: the lattice model with those springs and that bath
//!   ([`predict`]: temperature from the mode variances, damping from the
//!   autocorrelations, the detection noise added), run for [`MODEL_FRAMES`]
//!   frames and analysed the same way, gives the measured Lindemann ratio
//!   within 20% and `√(K1/m)` within 5%. Reported beside it: the rate
//!   `K1/(mγ)`, all that an overdamped record pins down.
//!
//! Over all bundles, *size*: the largest square crystal judged has at least
//! [`CRYSTAL_SITES_MIN`] = 8 × 8 sites, so that its modes sample the zone on
//! at least eight wavevectors a side.
//!
//! For an open patch:
//! - *square* as above;
//! - *dispersion*: the \[11\] transverse branch follows `f_BZ |sin(ka/(2√2))|`
//!   with `χ²/dof ≤ 2`, each point's error taken as one frequency bin of its
//!   spectrum, `1/(frames · Δt)` (the peak is interpolated within a bin, so
//!   this is generous), and every point below the Nyquist frequency by more
//!   than a bin (a spectrum whose peak sits at Nyquist has no resolved mode).
//!
//! Reported, not judged: the least autocorrelation of the displacements
//! (negative only if the peaks swing back past their sites: underdamped
//! modes), `f_BZ/f` where a branch is resolved, beside the experiments'
//! zone-edge frequency of about f/20 (REFERENCES.md §4), `K2/K1`, and the
//! Lindemann ratio `γ = ⟨|u_m − u_n|²⟩/a²` against the 0.1 at which
//! two-dimensional solids melt.

use crate::lattice::LatticeError;
pub use crate::lattice::crystal::FrameOrder;
use crate::lattice::crystal::{CrystalReport, crystal_modes, frame_order, site_lindemann};
use crate::lattice::dispersion::Direction;
use crate::lattice::dispersion::lindemann_analytic;
use crate::lattice::fit::{FitReport, TrackRow, fit_tracks, parse_tracks};
use crate::lattice::melt::MeltSweep;
pub use crate::lattice::oscillator::OscillatorLaw;
use crate::lattice::predict::predict;
use crate::output::plot::{Figure, Marker, Series};
use crate::scene::BoxError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Least four-fold bond order of a square lattice.
pub const PSI4_MIN: f64 = 0.8;
/// Largest χ²/dof of the \[11\] transverse branch.
pub const CHI2_MAX: f64 = 2.0;
/// The experiments' zone-edge frequency over the drive's, about 1/20.
pub const F_BZ_EXPERIMENT: f64 = 0.05;
/// The Lindemann ratio at which two-dimensional solids melt.
pub const LINDEMANN_MELT: f64 = 0.1;
/// Largest relative difference of the model's Lindemann ratio from EDMD's.
pub const LINDEMANN_TOLERANCE: f64 = 0.2;
/// Fewest sites of the largest square crystal: 8 × 8 peaks.
pub const CRYSTAL_SITES_MIN: usize = 64;
/// Largest difference of the model's melting friction from EDMD's.
pub const MELTING_TOLERANCE: f64 = 0.05;
/// Largest relative difference of the model's frequencies from EDMD's.
pub const FREQUENCY_TOLERANCE: f64 = 0.05;
/// Frames of the model run that predicts a crystal (four times the bundles'
/// 150, so that its own statistical error is half theirs).
pub const MODEL_FRAMES: usize = 600;
/// The model run's random stream.
pub const MODEL_SEED: u64 = 2003;

/// The lattice model run with a crystal's springs and bath, measured as the
/// crystal was ([`predict`]).
#[derive(Debug, Clone, Serialize)]
pub struct ModelCase {
    /// Sites of the model's `n × n` lattice.
    pub sites: usize,
    /// Frames it ran.
    pub frames: usize,
    /// The bath's damping (per cycle) and temperature (K1 σ² units of `m = 1`).
    pub damping: f64,
    /// The bath's temperature `K1/(K1/T)`.
    pub temperature: f64,
    /// Its Lindemann ratio, with the detection noise, as measured.
    pub lindemann: f64,
    /// Its oscillator law, as measured.
    pub dynamics: Option<OscillatorLaw>,
    /// Its springs' χ²/dof.
    pub chi2_dof: f64,
}

/// What the crystal analysis adds to a case.
#[derive(Debug, Clone, Serialize)]
pub struct CrystalCase {
    /// `(m, n)` of the crystal in the box.
    pub cell: [i64; 2],
    /// `K1/T` (1/σ²).
    pub k1_over_t: f64,
    /// Detection-noise variance per component (σ²).
    pub noise_variance: f64,
    /// Damped oscillators in one bath fitted to the modes (per cycle).
    pub dynamics: Option<OscillatorLaw>,
    /// The model run with these springs and this bath (None: no dynamics).
    pub model: Option<ModelCase>,
    /// The fitted springs' Lindemann ratio without the detection noise.
    pub lindemann_intrinsic: f64,
    /// The least autocorrelation of any mode.
    pub autocorrelation_min: f64,
}

/// One bundled friction.
#[derive(Debug, Clone, Serialize)]
pub struct LatticeCase {
    /// Grain friction of the run.
    pub mu: f64,
    /// The bundle.
    pub dir: PathBuf,
    /// Side of its periodic square box (None: an open patch).
    pub box_side: Option<f64>,
    /// Whether it belongs to the friction series (the bundles directly under
    /// the reference directory, one box size), whose Lindemann ratios locate
    /// melting; the bundles of other boxes (`boxL/mu-MU/`) are judged alone.
    pub series: bool,
    /// Frames of tracks, and their spacing in cycles.
    pub frames: usize,
    /// Cycles between frames.
    pub frame_cycles: f64,
    /// Tracked sites.
    pub sites: usize,
    /// Four-fold bond order.
    pub psi4: f64,
    /// Six-fold bond order.
    pub psi6: f64,
    /// Lattice constant, σ.
    pub lattice_constant: f64,
    /// How the tracks were analysed: "crystal" (periodic box) or "open patch".
    pub analysis: &'static str,
    /// Zone-edge frequency of the \[11\] transverse branch over the drive's
    /// (a crystal: `√(K1/m)/π` of its oscillator fit).
    pub f_bz_over_f: Option<f64>,
    /// Its standard error.
    pub f_bz_err: Option<f64>,
    /// `K2/K1` from the \[10\] branches, if they allow.
    pub k2_over_k1: Option<f64>,
    /// χ²/dof of the crystal's mode variances against the springs, or of an
    /// open patch's \[11\] transverse points (one bin as each point's error).
    pub chi2_dof: Option<f64>,
    /// \[11\] transverse points of an open patch.
    pub points: usize,
    /// Points within a bin of the Nyquist frequency.
    pub at_nyquist: usize,
    /// Nyquist frequency of the frames, over the drive's.
    pub nyquist: f64,
    /// The EDMD Lindemann ratio.
    pub lindemann_edmd: f64,
    /// Cycles over which the displacement autocorrelation (a crystal: the
    /// envelope of its modes, `2/γ`) falls to 1/e (None: not within the lags
    /// measured).
    pub relaxation_cycles: Option<f64>,
    /// The least displacement autocorrelation over the lags measured.
    pub autocorrelation_min: f64,
    /// The fitted springs' (crystal only; with the detection noise, as measured).
    pub lindemann_model: Option<f64>,
    /// The crystal analysis.
    pub crystal: Option<CrystalCase>,
    /// The peaks' order frame by frame.
    pub order: Option<FrameOrder>,
    /// `ψ4 > 0.8`.
    pub square: bool,
    /// Crystal: the variances follow the springs; open patch: the \[11\]
    /// branch resolved and fitted; each within `χ²/dof ≤ 2`.
    pub dispersion: bool,
    /// Crystal: the model's Lindemann ratio within 20%.
    pub lindemann: Option<bool>,
    /// Crystal: the modes follow damped oscillators of the springs in one bath.
    pub bath: Option<bool>,
    /// Crystal: the model run with the fitted springs and bath gives the
    /// measured Lindemann ratio within 20% and `√(K1/m)` within 5%.
    pub predicted: Option<bool>,
    /// All verdicts.
    pub pass: bool,
}

/// Why a bundle could not be judged: its tracks are not a lattice `lattice
/// fit` accepts.
#[derive(Debug, Clone, Serialize)]
pub struct Refused {
    /// Grain friction of the run.
    pub mu: f64,
    /// The bundle.
    pub dir: PathBuf,
    /// Side of its periodic square box (None: an open patch).
    pub box_side: Option<f64>,
    /// Whether it belongs to the friction series (see [`LatticeCase::series`]).
    pub series: bool,
    /// What `lattice fit` said.
    pub reason: String,
    /// The peaks' order frame by frame (periodic bundles).
    pub order: Option<FrameOrder>,
    /// The lasting peaks' Lindemann ratio (periodic bundles with 16 or more
    /// sites seen in half the frames): sites, ratio.
    pub lindemann_sites: Option<(usize, f64)>,
}

/// The default bundle directory.
pub fn default_dir() -> PathBuf {
    super::reference_dir("lattice")
}

/// Fits the tracks of every `mu-*` bundle under `reference` (default
/// [`default_dir`]), the friction series, in order of friction, then those of
/// other boxes, `boxL/mu-*`.
pub fn validate(reference: Option<&Path>) -> Result<(Vec<LatticeCase>, Vec<Refused>), BoxError> {
    let root = reference.map_or_else(default_dir, Path::to_path_buf);
    let mut dirs = bundles(&root, true)?;
    for entry in std::fs::read_dir(&root)
        .map_err(|e| format!("{}: cannot list the lattice bundles: {e}", root.display()))?
    {
        let path = entry?.path();
        let other_box = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("box"));
        if other_box && path.is_dir() {
            dirs.extend(bundles(&path, false)?);
        }
    }
    if dirs.is_empty() {
        return Err(format!(
            "{}: no bundle mu-MU/peaks.csv (make one with models/reference/lattice/run.sh)",
            root.display()
        )
        .into());
    }
    dirs.sort_by(|a, b| b.2.cmp(&a.2).then(b.0.total_cmp(&a.0)));
    let mut cases = Vec::new();
    let mut refused = Vec::new();
    for (mu, dir, series) in dirs {
        let file = dir.join("peaks.csv");
        let text = std::fs::read_to_string(&file)
            .map_err(|e| format!("{}: cannot read: {e}", file.display()))?;
        let rows = parse_tracks(&text).map_err(|e| format!("{}: {e}", file.display()))?;
        let side = periodic_side(&dir)?;
        let order = side.map(|l| frame_order(&rows, l));
        let judged = match side {
            Some(l) => {
                crystal_modes(&rows, l).and_then(|r| judge_crystal(mu, dir.clone(), &r, order))
            }
            None => fit_tracks(&rows).map(|report| {
                let auto = autocorrelation(&rows, MAX_LAG.min(report.frames / 4));
                judge(mu, dir.clone(), &report, &auto)
            }),
        };
        match judged {
            Ok(case) => cases.push(LatticeCase {
                box_side: side,
                series,
                ..case
            }),
            Err(e) => refused.push(Refused {
                mu,
                dir,
                box_side: side,
                series,
                reason: e.to_string(),
                order,
                lindemann_sites: side.and_then(|l| site_lindemann(&rows, l)),
            }),
        }
    }
    Ok((cases, refused))
}

/// The `mu-MU` bundles with tracks directly under `dir`: `(μ, path, series)`.
fn bundles(dir: &Path, series: bool) -> Result<Vec<(f64, PathBuf, bool)>, BoxError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: cannot list the lattice bundles: {e}", dir.display()))?;
    let mut found = Vec::new();
    for entry in entries {
        let path = entry?.path();
        let Some(mu) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_prefix("mu-"))
            .and_then(|m| m.parse::<f64>().ok())
        else {
            continue;
        };
        if path.join("peaks.csv").is_file() {
            found.push((mu, path, series));
        }
    }
    Ok(found)
}

/// The largest square crystal judged (most sites; the first of equals), if
/// any.
pub fn largest_crystal(cases: &[LatticeCase]) -> Option<&LatticeCase> {
    cases
        .iter()
        .filter(|c| c.crystal.is_some() && c.square)
        .min_by_key(|c| std::cmp::Reverse(c.sites))
}

/// `(μ, Lindemann ratio)` of every bundle of the friction series that has one
/// (a crystal's, or the lasting peaks' where no crystal is left), in order of
/// friction.
fn lindemann_by_friction(cases: &[LatticeCase], refused: &[Refused]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = cases
        .iter()
        .filter(|c| c.series)
        .map(|c| (c.mu, c.lindemann_edmd))
        .chain(
            refused
                .iter()
                .filter(|r| r.series)
                .filter_map(|r| r.lindemann_sites.map(|(_, g)| (r.mu, g))),
        )
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

/// The friction at which the lasting peaks' Lindemann ratio crosses the
/// melting value 0.1, interpolating `ln γ` linearly in μ between the two
/// bundles that bracket it; None if no pair brackets it.
pub fn melting_mu(cases: &[LatticeCase], refused: &[Refused]) -> Option<f64> {
    lindemann_by_friction(cases, refused)
        .windows(2)
        .find_map(|w| {
            let ((m0, g0), (m1, g1)) = (w[0], w[1]);
            ((g0 - LINDEMANN_MELT) * (g1 - LINDEMANN_MELT) <= 0.0 && g0 != g1)
                .then(|| m0 + (m1 - m0) * (LINDEMANN_MELT.ln() - g0.ln()) / (g1.ln() - g0.ln()))
        })
}

/// The lattice model's Lindemann ratio at friction `mu` in the measured
/// bath: the shipped melt sweep ([`MeltSweep::seed_defaults`], the friction
/// map of these bundles' crystals), harmonic, so in closed form.
pub fn model_lindemann(mu: f64) -> Option<f64> {
    let s = MeltSweep::seed_defaults();
    lindemann_analytic(&s.lattice, s.friction.bath(mu, s.lattice.m).temperature)
}

/// Friction values of the model's melting curve: 0 to 0.6 by 0.01.
fn model_mus() -> impl Iterator<Item = f64> {
    (0..=60).map(|i| 0.01 * f64::from(i))
}

/// Where the model's Lindemann ratio in the measured bath reaches the melting
/// value over `0 ≤ μ ≤ 0.6` (None: nowhere), and its largest value there.
pub fn model_melting() -> (Option<f64>, f64) {
    let curve: Vec<(f64, f64)> = model_mus()
        .filter_map(|mu| model_lindemann(mu).map(|g| (mu, g)))
        .collect();
    let top = curve.iter().map(|p| p.1).fold(0.0, f64::max);
    let mu = curve.windows(2).find_map(|w| {
        let ((m0, g0), (m1, g1)) = (w[0], w[1]);
        ((g0 - LINDEMANN_MELT) * (g1 - LINDEMANN_MELT) <= 0.0 && g0 != g1)
            .then(|| m0 + (m1 - m0) * (LINDEMANN_MELT - g0) / (g1 - g0))
    });
    (mu, top)
}

/// Whether the model's melting friction in the measured bath (`model_mu`, from
/// [`model_melting`]) lies within [`MELTING_TOLERANCE`] of the EDMD one
/// (`edmd_mu`, from [`melting_mu`]); false if either is missing.
pub fn melting_agrees(model_mu: Option<f64>, edmd_mu: Option<f64>) -> bool {
    matches!((model_mu, edmd_mu), (Some(m), Some(e)) if (m - e).abs() <= MELTING_TOLERANCE)
}

/// The box side when the bundle's scene has periodic sides in a square box.
fn periodic_side(dir: &Path) -> Result<Option<f64>, BoxError> {
    let file = dir.join("scene.toml");
    let Ok(text) = std::fs::read_to_string(&file) else {
        return Ok(None);
    };
    let scene: toml::Value =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", file.display()))?;
    let layer = scene.get("layer");
    let periodic = layer
        .and_then(|l| l.get("sides"))
        .and_then(toml::Value::as_str)
        == Some("periodic");
    let side = layer
        .and_then(|l| l.get("box"))
        .and_then(toml::Value::as_array)
        .and_then(|b| match b.as_slice() {
            [x, y] => Some((x.as_float()?, y.as_float()?)),
            _ => None,
        });
    Ok(match side {
        Some((x, y)) if periodic && x == y => Some(x),
        _ => None,
    })
}

/// The verdicts on a crystal.
fn judge_crystal(
    mu: f64,
    dir: PathBuf,
    r: &CrystalReport,
    order: Option<FrameOrder>,
) -> Result<LatticeCase, LatticeError> {
    let model = match r.dynamics {
        Some(_) => {
            let p = predict(r, MODEL_FRAMES, MODEL_SEED)?;
            Some(ModelCase {
                sites: p.report.sites,
                frames: p.report.frames,
                damping: p.bath.gamma,
                temperature: p.bath.temperature,
                lindemann: p.report.lindemann,
                dynamics: p.report.dynamics,
                chi2_dof: p.report.chi2_dof,
            })
        }
        None => None,
    };
    let predicted = match (&model, r.dynamics) {
        (Some(m), Some(d)) => Some(
            (m.lindemann / r.lindemann - 1.0).abs() <= LINDEMANN_TOLERANCE
                && m.dynamics
                    .is_some_and(|md| (md.omega / d.omega - 1.0).abs() <= FREQUENCY_TOLERANCE),
        ),
        _ => None,
    };
    let square = r.psi4 > PSI4_MIN;
    let dispersion = r.chi2_dof <= CHI2_MAX;
    let lindemann = (r.lindemann_model / r.lindemann - 1.0).abs() <= LINDEMANN_TOLERANCE;
    let bath = r.dynamics.is_some_and(|d| d.chi2_dof <= CHI2_MAX);
    let least = r
        .modes
        .iter()
        .map(|m| m.autocorrelation_min)
        .fold(f64::INFINITY, f64::min);
    Ok(LatticeCase {
        mu,
        dir,
        box_side: None,
        series: true,
        analysis: "crystal",
        frames: r.frames,
        frame_cycles: r.dt,
        sites: r.sites,
        psi4: r.psi4,
        psi6: r.psi6,
        lattice_constant: r.lattice_constant,
        f_bz_over_f: r.dynamics.map(|d| d.f_bz),
        f_bz_err: r.dynamics.map(|d| d.f_bz_err),
        k2_over_k1: Some(r.k2_over_k1),
        chi2_dof: Some(r.chi2_dof),
        points: 0,
        at_nyquist: 0,
        nyquist: 0.5 / r.dt,
        lindemann_edmd: r.lindemann,
        relaxation_cycles: r.dynamics.map(|d| 2.0 / d.damping),
        autocorrelation_min: least,
        lindemann_model: Some(r.lindemann_model),
        crystal: Some(CrystalCase {
            cell: r.cell,
            k1_over_t: r.k1_over_t,
            noise_variance: r.noise_variance,
            dynamics: r.dynamics,
            model,
            lindemann_intrinsic: r.lindemann_intrinsic,
            autocorrelation_min: least,
        }),
        order,
        square,
        dispersion,
        lindemann: Some(lindemann),
        bath: Some(bath),
        predicted,
        pass: square && dispersion && lindemann && bath && predicted == Some(true),
    })
}

/// Most frames of lag over which the displacement autocorrelation is measured.
const MAX_LAG: usize = 40;

/// The autocorrelation `⟨δ(t)·δ(t + n Δt)⟩/⟨δ²⟩` of the fluctuations `δ` of
/// nearest-neighbour separations (the quantity the Lindemann ratio averages)
/// for lags `n = 0..=max_lag` frames, over the ids seen in at least half the
/// frames. Neighbours are the pairs whose mean positions lie within 1.2 times
/// the median nearest-neighbour distance. The separations leave out the
/// drift of the whole pattern and are dominated by the short waves, so a
/// lattice of underdamped springs makes them swing through zero within a
/// period of the zone-edge mode.
fn autocorrelation(rows: &[TrackRow], max_lag: usize) -> Vec<f64> {
    let mut times: Vec<f64> = rows.iter().map(|r| r.time).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let dt = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let mut by_id: BTreeMap<u64, BTreeMap<usize, [f64; 2]>> = BTreeMap::new();
    for r in rows {
        let frame = ((r.time - times[0]) / dt).round() as usize;
        by_id.entry(r.id).or_default().insert(frame, [r.x, r.y]);
    }
    let tracks: Vec<&BTreeMap<usize, [f64; 2]>> = by_id
        .values()
        .filter(|t| 2 * t.len() >= times.len())
        .collect();
    let means: Vec<[f64; 2]> = tracks
        .iter()
        .map(|t| {
            let n = t.len() as f64;
            [
                t.values().map(|p| p[0]).sum::<f64>() / n,
                t.values().map(|p| p[1]).sum::<f64>() / n,
            ]
        })
        .collect();
    let dist = |a: usize, b: usize| (means[a][0] - means[b][0]).hypot(means[a][1] - means[b][1]);
    let mut nearest: Vec<f64> = (0..means.len())
        .map(|a| {
            (0..means.len())
                .filter(|&b| b != a)
                .map(|b| dist(a, b))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    nearest.sort_by(f64::total_cmp);
    let (mut sum, mut count) = (vec![0.0; max_lag + 1], vec![0usize; max_lag + 1]);
    let Some(&median) = nearest.get(nearest.len() / 2) else {
        return sum;
    };
    for a in 0..means.len() {
        for b in a + 1..means.len() {
            if dist(a, b) > 1.2 * median {
                continue;
            }
            let sep: BTreeMap<usize, [f64; 2]> = tracks[a]
                .iter()
                .filter_map(|(f, p)| tracks[b].get(f).map(|q| (*f, [p[0] - q[0], p[1] - q[1]])))
                .collect();
            let n = sep.len() as f64;
            let mean = [
                sep.values().map(|d| d[0]).sum::<f64>() / n,
                sep.values().map(|d| d[1]).sum::<f64>() / n,
            ];
            for (&f, d) in &sep {
                let u = [d[0] - mean[0], d[1] - mean[1]];
                for lag in 0..=max_lag {
                    if let Some(w) = sep.get(&(f + lag)) {
                        sum[lag] += u[0] * (w[0] - mean[0]) + u[1] * (w[1] - mean[1]);
                        count[lag] += 1;
                    }
                }
            }
        }
    }
    let c0 = sum[0] / count[0].max(1) as f64;
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| {
            if c > 0 && c0 > 0.0 {
                s / c as f64 / c0
            } else {
                0.0
            }
        })
        .collect()
}

/// The verdicts on one fit, with the displacement autocorrelation `auto`.
fn judge(mu: f64, dir: PathBuf, r: &FitReport, auto: &[f64]) -> LatticeCase {
    let bin = 1.0 / (r.frames as f64 * r.dt);
    let nyquist = 0.5 / r.dt;
    let t11: Vec<(f64, f64)> = r
        .points
        .iter()
        .filter(|p| p.dir == Direction::D11 && p.transverse)
        .map(|p| (Direction::D11.shape(p.k, r.lattice_constant), p.f))
        .collect();
    let at_nyquist = t11.iter().filter(|(_, f)| *f > nyquist - bin).count();
    let chi2_dof = (t11.len() > 1).then(|| {
        let chi2: f64 = t11
            .iter()
            .map(|(s, f)| ((f - r.f_bz * s) / bin).powi(2))
            .sum();
        chi2 / (t11.len() - 1) as f64
    });
    let square = r.psi4 > PSI4_MIN;
    let dispersion = at_nyquist == 0 && chi2_dof.is_some_and(|c| c <= CHI2_MAX);
    LatticeCase {
        mu,
        dir,
        box_side: None,
        series: true,
        frames: r.frames,
        frame_cycles: r.dt,
        sites: r.sites,
        psi4: r.psi4,
        psi6: r.psi6,
        lattice_constant: r.lattice_constant,
        analysis: "open patch",
        f_bz_over_f: Some(r.f_bz),
        f_bz_err: Some(r.f_bz_err),
        k2_over_k1: r.k2_over_k1,
        chi2_dof,
        points: t11.len(),
        at_nyquist,
        nyquist,
        lindemann_edmd: r.lindemann,
        relaxation_cycles: auto
            .iter()
            .position(|&c| c < (-1.0f64).exp())
            .map(|n| n as f64 * r.dt),
        autocorrelation_min: auto.iter().copied().fold(f64::INFINITY, f64::min),
        lindemann_model: None,
        crystal: None,
        order: None,
        square,
        dispersion,
        lindemann: None,
        bath: None,
        predicted: None,
        pass: square && dispersion,
    }
}

/// The Lindemann ratio against friction, EDMD and the fitted springs, with
/// the melting value; and the defect fraction of every bundle's frames.
pub fn figure(cases: &[LatticeCase], refused: &[Refused]) -> Figure {
    let mut fig = Figure::new(
        "EDMD square pattern: Lindemann ratio and defects against grain friction",
        "grain friction μ",
        "Lindemann ratio <|u_m - u_n|²>/a²",
    );
    fig.push(Series::dots(
        "EDMD, lasting peaks (160σ box, Γ = 3, f* = 0.25)",
        lindemann_by_friction(cases, refused),
        0,
        5,
    ));
    let model = cases
        .iter()
        .filter(|c| c.series)
        .filter_map(|c| c.lindemann_model.map(|l| (c.mu, l)))
        .collect();
    fig.push(Series::dots("fitted springs (crystal modes)", model, 3, 4));
    fig.push(Series::line(
        "lattice model in the measured bath (lattice melt; no detection noise)",
        model_mus()
            .filter_map(|mu| model_lindemann(mu).map(|g| (mu, g)))
            .collect(),
        5,
    ));
    fig.push(Series::line(
        "melting, 0.1",
        vec![(0.0, LINDEMANN_MELT), (0.6, LINDEMANN_MELT)],
        1,
    ));
    let mut defects: Vec<(f64, f64)> = cases
        .iter()
        .filter(|c| c.series)
        .filter_map(|c| c.order.map(|o| (c.mu, o.defect_fraction)))
        .chain(
            refused
                .iter()
                .filter(|r| r.series)
                .filter_map(|r| r.order.map(|o| (r.mu, o.defect_fraction))),
        )
        .collect();
    defects.sort_by(|a, b| a.0.total_cmp(&b.0));
    fig.y2_label = "fraction of peaks with ≠ 4 neighbours".into();
    fig.push(
        Series::line("defect fraction", defects, 4)
            .with_dots(4)
            .on_right(),
    );
    fig.x_range = Some((-0.05, 0.6));
    fig.y_log = true;
    fig.markers.push(Marker {
        x: 0.1,
        label: "MD melting μ ≈ 0.1".into(),
        color: 2,
        height: 0.9,
        legend: None,
    });
    fig
}
