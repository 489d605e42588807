//! The shallow-layer model against the bundled EDMD runs, with verdicts.
//!
//! **Onsets** (calibration targets). The model's onset Γc at f* = 0.4
//! ([`crate::shallow::linear::onset`]) with μ = 0.5 and with μ = 0, beside
//! the onsets fitted on the bundled EDMD sweeps at the same f* (the up and
//! the down leg of each, [`crate::validate::onset`]). PASS when the model is
//! within ±[`ONSET_TOLERANCE`] of each leg. Two of the model's calibrated
//! constants were fitted to these numbers (viscosity ν̂ to the frictionless
//! onset, slip ŝ to the frictional one; [`crate::shallow`]), so this row checks
//! that the calibration still holds, not that the model predicts the onsets.
//!
//! **Wavelengths and periods.** At each f/2 case of Bizon's Figure 1 bundled
//! in `models/reference/figure1/` ([`CASES`]: a, b, cd; 100σ × 100σ boxes)
//! and at each strip run bundled in `models/reference/shallow/` (long
//! periodic strips 12σ wide, where the stripes run across the strip and the
//! long side holds about ten wavelengths), the model's fastest Floquet mode
//! at the run's Γ and f* with μ = 0.5 against the layer's λ/h: PASS when
//! within ±[`LAMBDA_TOLERANCE`] (relative) of the EDMD value and the model's
//! pattern period is the layer's. A Figure-1 case whose drive (Γ, f*) a strip
//! repeats is judged on that strip, which resolves λ about three times finer
//! than the square box (three to five wavelengths across 100σ); the square's
//! value is kept beside it ([`SquareRun`]) and the strip gets no row of its
//! own. Every strip bundle is a row of its own, whatever its Γ; two seeds
//! at one drive are two rows, each judged. The kick's prefactor K̂ was
//! calibrated on case b's square ([`crate::shallow`]), so that row checks the
//! calibration; every other row is a prediction. The law
//! λ/h = 1 + 1.1 f*^−1.32 is printed beside them, not judged; so is, when
//! asked for ([`validate`] with `saturated`), the wavelength the direct
//! simulation saturates at ([`saturated_wavelength`]).
//!
//! **Stationarity.** A wavelength is a measurement of the one the layer
//! selects only if the pattern kept it through the window the bundle
//! averages over. Each row's dominant shell is counted frame by frame
//! over that window (the bundle's `metrics.csv` at its summary's phase,
//! `n = k* L/2π` rounded, L the long side: in a strip the number of stripes;
//! once per pattern period, at the stage of the period where the pattern
//! shows best: [`crate::edmd::metrics::pattern_shells`]). A row whose count
//! changed is not judged on λ: it FAILs as *not stationary*, with the
//! counts, unless a run at the same f* whose count held is bundled (at the
//! same drive if there is one), which is then the measurement at that f*;
//! the unsettled one is shown, reported and not judged, with its reason. `shaken edmd bundle` requires the same of a patterned run's
//! `stationary` flag ([`crate::edmd::metrics`]); the count is taken here from
//! `metrics.csv`, so bundles written before the flag knew it are judged alike.
//! A steady count over the window is necessary, not sufficient: a coarsening
//! pattern can rest on one count for longer than a window
//! (`docs/shallow-f066.md`).
//!
//! **The earlier case-b spectrum** (reported, not judged): the bundled
//! 60-cycle run of case b (`models/reference/edmd-bizon-b/`): scene and radial
//! height-field spectrum written by `shaken edmd pattern` (definitions in
//! [`crate::edmd::pattern`]), its dominant wavelength and period beside the
//! model's ([`compare`]). The box holds only wavenumbers `2πn/100σ`, so the
//! layer's wavelength is known to about half a shell.
//!
//! Everything is read from bundled files; no EDMD is run.

use crate::edmd::bundle::BundleSummary;
use crate::edmd::metrics::{ShellCount, pattern_shells};
use crate::edmd::pattern::HeightSpectrum;
use crate::edmd::scene::EdmdScene;
use crate::output::Table;
use crate::output::plot::{Figure, Series};
use crate::scene::SceneFile;
use crate::shallow::ShallowParams;
use crate::shallow::analysis::{law_lambda_over_h, saturated_wavelength, wavelength};
use crate::shallow::linear;
use crate::validate::{figure1, onset};
use serde::Serialize;
use std::path::{Path, PathBuf};

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// The bundled reference: scene and spectrum.
const BUNDLED: (&str, &str) = (
    include_str!("../../models/reference/edmd-bizon-b/scene.toml"),
    include_str!("../../models/reference/edmd-bizon-b/height_spectrum.csv"),
);

/// One comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Drive acceleration.
    pub gamma: f64,
    /// Dimensionless frequency.
    pub f_star: f64,
    /// Layer depth at rest, σ.
    pub depth: f64,
    /// Height fields averaged in the reference.
    pub samples: usize,
    /// The layer's dominant wavelength, units of h.
    pub edmd_lambda_over_h: f64,
    /// Half a shell either side, units of h.
    pub edmd_lambda_over_h_range: [f64; 2],
    /// Spectral peak over the mean spectrum.
    pub edmd_contrast: f64,
    /// Same-phase correlation of fields one and two cycles apart.
    pub edmd_corr: [f64; 2],
    /// Pattern period of the layer in cycles read off `edmd_corr` (2 for
    /// `(< −0.5, > 0.5)`, 1 for `(> 0.5, > 0.5)`), if it is one of these.
    pub edmd_pattern_period: Option<u64>,
    /// The shallow model's selected wavelength, units of h.
    pub shallow_lambda_over_h: f64,
    /// The shallow model's pattern period in cycles.
    pub shallow_pattern_period: Option<u64>,
    /// The shallow model's onset Γc at this f*.
    pub shallow_gamma_c: f64,
    /// The measured dispersion law at this f*.
    pub law_lambda_over_h: f64,
}

/// Compare the shallow model with the reference in `dir` (its `scene.toml` and
/// `height_spectrum.csv`), or with `None` the bundled one.
pub fn compare(dir: Option<&Path>) -> Result<Comparison, BoxError> {
    let (scene_text, spectrum_text, name) = match dir {
        Some(d) => (
            std::fs::read_to_string(d.join("scene.toml"))
                .map_err(|e| format!("{}: {e}", d.join("scene.toml").display()))?,
            std::fs::read_to_string(d.join("height_spectrum.csv"))
                .map_err(|e| format!("{}: {e}", d.join("height_spectrum.csv").display()))?,
            d.display().to_string(),
        ),
        None => (
            BUNDLED.0.to_string(),
            BUNDLED.1.to_string(),
            "(bundled) models/reference/edmd-bizon-b".to_string(),
        ),
    };
    let file = SceneFile::from_text(&Path::new(&name).join("scene.toml"), scene_text)?;
    let sc = EdmdScene::from_file(&file)?;
    let (gamma, f_star) = sc.drive();
    let sp = HeightSpectrum::parse(&spectrum_text, &format!("{name}/height_spectrum.csv"))?;
    let d = sp
        .dominant()
        .ok_or_else(|| format!("{name}: the spectrum has no shell at k > 0"))?;
    let h = sc.depth;
    let p = ShallowParams {
        gamma,
        f_star,
        mu: MU_ROUGH,
        ..ShallowParams::default()
    };
    let w = wavelength(&p, h)?;
    let [c1, c2] = sp.corr;
    let edmd_pattern_period = if c1 < -0.5 && c2 > 0.5 {
        Some(2)
    } else if c1 > 0.5 && c2 > 0.5 {
        Some(1)
    } else {
        None
    };
    Ok(Comparison {
        gamma,
        f_star,
        depth: h,
        samples: sp.samples,
        edmd_lambda_over_h: d.lambda / h,
        edmd_lambda_over_h_range: [d.lambda_range[0] / h, d.lambda_range[1] / h],
        edmd_contrast: d.contrast,
        edmd_corr: sp.corr,
        edmd_pattern_period,
        shallow_lambda_over_h: w.lambda_over_h,
        shallow_pattern_period: w.pattern_period,
        shallow_gamma_c: w.gamma_c,
        law_lambda_over_h: law_lambda_over_h(f_star),
    })
}

/// Largest distance of the model's onset from an EDMD leg's for a PASS.
pub const ONSET_TOLERANCE: f64 = 0.1;

/// Largest relative distance of the model's λ/h from the EDMD one for a PASS.
pub const LAMBDA_TOLERANCE: f64 = 0.1;

/// f* of the bundled onset sweeps.
pub const ONSET_F_STAR: f64 = 0.4;

/// The Figure-1 cases whose patterns are f/2 waves: the wavelength checks.
pub const CASES: [&str; 3] = ["a", "b", "cd"];

/// Grain friction of the Figure-1 runs and of the frictional sweep.
pub const MU_ROUGH: f64 = 0.5;

/// One leg of one EDMD onset sweep against the model.
#[derive(Debug, Clone, Serialize)]
pub struct OnsetRow {
    /// `friction` or `frictionless`.
    pub sweep: &'static str,
    /// `up` or `down`.
    pub leg: &'static str,
    /// Grain friction of the sweep and of the model.
    pub mu: f64,
    /// The EDMD leg's fitted onset (`None`: not bundled or not fitted).
    pub edmd_gamma_c: Option<f64>,
    /// Its error.
    pub edmd_err: Option<f64>,
    /// The model's onset at f* = [`ONSET_F_STAR`] (NaN: none below Γ = 3.7).
    pub model_gamma_c: f64,
    /// [`onset_pass`].
    pub pass: bool,
}

/// A Figure-1 case's own 100σ square, shown beside the strip it is judged on.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SquareRun {
    /// The square's λ/h.
    pub lambda_over_h: f64,
    /// The square's resolution of it.
    pub lambda_over_h_range: [f64; 2],
}

/// Whether a wavelength row is judged (module docs, *Stationarity*).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Standing {
    /// Judged: PASS needs a steady count, λ and the period.
    Judged,
    /// Its count moved in the window and the run named here, at the same f*,
    /// kept its own: shown, not judged.
    Unsettled {
        /// The row judged at this f* instead (its `case`).
        judged_on: String,
    },
}

/// One drive against the model: a Figure-1 case (judged on the strip at its
/// drive where one is bundled, else on its square) or a strip of its own.
#[derive(Debug, Clone, Serialize)]
pub struct WavelengthRow {
    /// The drive: the Figure-1 case (`a`, `b`, `cd`) or the strip bundle's name.
    pub case: String,
    /// The bundle judged: `figure1/CASE` or `shallow/STRIP`.
    pub reference: String,
    /// Its geometry: `figure1` (the 100σ square) or `strip`.
    pub source: &'static str,
    /// The Figure-1 square at this drive when the row is judged on a strip.
    pub square: Option<SquareRun>,
    /// The judged run's box, σ.
    pub box_size: [f64; 2],
    /// Γ.
    pub gamma: f64,
    /// f*.
    pub f_star: f64,
    /// The layer's λ/h in the judged run.
    pub edmd_lambda_over_h: f64,
    /// The judged run's resolution of it.
    pub edmd_lambda_over_h_range: [f64; 2],
    /// The judged run's dominant shell frame by frame over its window (in a
    /// strip, its stripes); `None` if no field there has a peak.
    pub shells: Option<ShellCount>,
    /// The count held over the window.
    pub steady: bool,
    /// Judged, or shown beside the run judged at its f*.
    pub standing: Standing,
    /// The layer's pattern period in cycles.
    pub edmd_period: Option<u32>,
    /// The model's fastest mode at the case's Γ, λ/h (NaN: below onset).
    pub model_lambda_over_h: f64,
    /// The model's critical wavelength at its onset for this f*, λc/h.
    pub model_lambda_c_over_h: f64,
    /// The wavelengths of the model's saturated pattern (direct simulation),
    /// λ/h, one per seed of [`SATURATED_SEEDS`]; empty unless asked for.
    pub saturated_lambda_over_h: Vec<f64>,
    /// The model's pattern period in cycles.
    pub model_period: Option<u64>,
    /// The law 1 + 1.1 f*^−1.32.
    pub law_lambda_over_h: f64,
    /// Model λ over EDMD λ, minus one.
    pub lambda_error: f64,
    /// [`lambda_pass`].
    pub lambda_pass: bool,
    /// The periods agree.
    pub period_pass: bool,
}

impl WavelengthRow {
    /// The row's verdict: `None` when it is not judged, else whether the
    /// count held and λ and the period pass.
    pub fn verdict(&self) -> Option<bool> {
        match self.standing {
            Standing::Judged => Some(self.steady && self.lambda_pass && self.period_pass),
            Standing::Unsettled { .. } => None,
        }
    }
}

/// Everything `shaken validate shallow` judges and reports.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The onsets, four rows (two sweeps × two legs).
    pub onsets: Vec<OnsetRow>,
    /// The wavelength and period at each of [`CASES`], then at each strip
    /// run no case is judged on, in order of f*, then Γ, then name.
    pub wavelengths: Vec<WavelengthRow>,
    /// The earlier case-b spectrum, reported.
    pub spectrum: Comparison,
    /// Every judged row passes.
    pub pass: bool,
}

/// The onset verdict: a fitted EDMD onset exists and the model's is finite
/// and within ±[`ONSET_TOLERANCE`] of it.
pub fn onset_pass(model: f64, edmd: Option<f64>) -> bool {
    edmd.is_some_and(|e| model.is_finite() && (model - e).abs() <= ONSET_TOLERANCE)
}

/// The wavelength verdict: the model's λ is finite and within a relative
/// ±[`LAMBDA_TOLERANCE`] of the layer's.
pub fn lambda_pass(model: f64, edmd: f64) -> bool {
    model.is_finite() && edmd > 0.0 && (model / edmd - 1.0).abs() <= LAMBDA_TOLERANCE
}

/// The model's onset at f* = [`ONSET_F_STAR`] and grain friction `mu`, the
/// rest of the closure at its defaults.
pub fn model_onset(mu: f64) -> Result<f64, BoxError> {
    let p = ShallowParams {
        f_star: ONSET_F_STAR,
        mu,
        ..ShallowParams::default()
    };
    let on = linear::onset(
        &p,
        crate::shallow::analysis::K_MAX,
        crate::shallow::analysis::D_GAMMA,
    )?;
    Ok(on.map_or(f64::NAN, |o| o.gamma_c))
}

/// The onset rows from the sweeps in `onset_dir` (default: bundled).
pub fn onset_rows(onset_dir: Option<&Path>) -> Result<Vec<OnsetRow>, BoxError> {
    let mut rows = Vec::new();
    for o in onset::validate(onset_dir)? {
        let mu = if o.sweep.name == "friction" {
            MU_ROUGH
        } else {
            0.0
        };
        let model = model_onset(mu)?;
        for (leg, name) in [(&o.up, "up"), (&o.down, "down")] {
            let edmd = leg.fit.map(|f| f.gamma_c);
            rows.push(OnsetRow {
                sweep: o.sweep.name,
                leg: name,
                mu,
                edmd_gamma_c: edmd,
                edmd_err: leg.fit.map(|f| f.err),
                model_gamma_c: model,
                pass: onset_pass(model, edmd),
            });
        }
    }
    Ok(rows)
}

/// The bundled strip runs: `models/reference/shallow` below the current
/// directory, else in the source tree the binary was built from.
pub fn strip_dir() -> PathBuf {
    super::reference_dir("shallow")
}

/// Seeds of the saturated-pattern simulations: the pattern settles anywhere
/// in a band of stable wavelengths, so the noise it grew from matters.
pub const SATURATED_SEEDS: [u64; 3] = [7, 8, 9];

/// A bundle's summary, `DIR/summary.json`.
fn summary(dir: &Path) -> Result<BundleSummary, BoxError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?)
}

/// The same drive: Γ and f* equal to rounding.
fn same_drive(a: &BundleSummary, b: &BundleSummary) -> bool {
    (a.gamma - b.gamma).abs() < 1e-9 && (a.f_star - b.f_star).abs() < 1e-9
}

/// The dominant shells of the fields in the metrics table `metrics` (a
/// bundle's `metrics.csv`) recorded at `phase` from cycle `from` on, in a box
/// of sides `l`, once per pattern period `period` at the stage where the
/// pattern shows best ([`pattern_shells`]).
pub fn window_shells(
    metrics: &Path,
    phase: f64,
    from: f64,
    l: [f64; 2],
    period: Option<u32>,
) -> Result<Option<ShellCount>, BoxError> {
    let t = Table::read(metrics).map_err(|e| format!("{}: {e}", metrics.display()))?;
    let (Some(c), Some(ph), Some(k), Some(pm)) = (
        t.column("cycle"),
        t.column("phase"),
        t.column("k"),
        t.column("peak_over_mean"),
    ) else {
        return Err(format!(
            "{}: no cycle, phase, k and peak_over_mean columns",
            metrics.display()
        )
        .into());
    };
    let fields: Vec<(f64, f64, f64)> = t
        .rows
        .iter()
        .filter(|r| r[ph] == phase && r[c] >= from)
        .map(|r| (r[c], r[k], r[pm]))
        .collect();
    Ok(pattern_shells(&fields, period, l).map(|(count, _, _)| count))
}

/// The row of the run `s` in `dir` (bundle `reference`), the model at its
/// drive; judged (the caller decides otherwise).
fn row(
    case: String,
    reference: String,
    source: &'static str,
    square: Option<SquareRun>,
    (dir, s): (&Path, &BundleSummary),
    saturated: bool,
) -> Result<WavelengthRow, BoxError> {
    let shells = window_shells(
        &dir.join("metrics.csv"),
        s.pattern.phase,
        s.pattern.from_cycle,
        s.box_size,
        s.pattern.period,
    )?;
    let p = ShallowParams {
        gamma: s.gamma,
        f_star: s.f_star,
        mu: MU_ROUGH,
        ..ShallowParams::default()
    };
    let w = wavelength(&p, s.depth)?;
    let edmd_period = s.pattern.period;
    Ok(WavelengthRow {
        case,
        reference,
        source,
        square,
        box_size: s.box_size,
        gamma: s.gamma,
        f_star: s.f_star,
        edmd_lambda_over_h: s.lambda_over_h,
        edmd_lambda_over_h_range: s.lambda_over_h_range,
        shells,
        steady: shells.is_some_and(|c| c.steady()),
        standing: Standing::Judged,
        edmd_period,
        model_lambda_over_h: w.lambda_over_h,
        model_lambda_c_over_h: w.lambda_c_over_h,
        saturated_lambda_over_h: if saturated {
            SATURATED_SEEDS
                .iter()
                .map(|&seed| saturated_wavelength(&p, seed))
                .collect::<Result<_, _>>()?
        } else {
            Vec::new()
        },
        model_period: w.pattern_period,
        law_lambda_over_h: law_lambda_over_h(s.f_star),
        lambda_error: w.lambda_over_h / s.lambda_over_h - 1.0,
        lambda_pass: lambda_pass(w.lambda_over_h, s.lambda_over_h),
        period_pass: edmd_period.is_some() && edmd_period.map(u64::from) == w.pattern_period,
    })
}

/// The wavelength rows: the Figure-1 [`CASES`] bundled in `figure1_dir`, each
/// judged on the strip at its drive if `strip_dir` has one, then every other
/// bundle (a folder with a `summary.json`) in `strip_dir` in order of f*,
/// then Γ, then name (defaults: the bundled ones); with `saturated`, each with the model's
/// saturated wavelength (a direct simulation per row, seconds each). A row
/// whose count moved is then marked unsettled when a steady row shares its f*
/// (module docs).
pub fn wavelength_rows(
    figure1_dir: Option<&Path>,
    strip_dir: Option<&Path>,
    saturated: bool,
) -> Result<Vec<WavelengthRow>, BoxError> {
    let fig = figure1_dir.map_or_else(figure1::default_dir, Path::to_path_buf);
    let strips = strip_dir.map_or_else(self::strip_dir, Path::to_path_buf);
    let entries = std::fs::read_dir(&strips).map_err(|e| format!("{}: {e}", strips.display()))?;
    let mut names: Vec<String> = Vec::new();
    for e in entries {
        let e = e.map_err(|e| format!("{}: {e}", strips.display()))?;
        if e.path().join("summary.json").is_file() {
            names.push(e.file_name().to_string_lossy().into_owned());
        }
    }
    let mut strip_runs = Vec::new();
    for name in names {
        let s = summary(&strips.join(&name))?;
        strip_runs.push((name, s));
    }
    strip_runs.sort_by(|a, b| {
        a.1.f_star
            .total_cmp(&b.1.f_star)
            .then(a.1.gamma.total_cmp(&b.1.gamma))
            .then_with(|| a.0.cmp(&b.0))
    });
    let mut rows = Vec::new();
    for case in CASES {
        let sq = summary(&fig.join(case))?;
        match strip_runs.iter().position(|(_, s)| same_drive(s, &sq)) {
            Some(i) => {
                let (name, s) = strip_runs.remove(i);
                let square = SquareRun {
                    lambda_over_h: sq.lambda_over_h,
                    lambda_over_h_range: sq.lambda_over_h_range,
                };
                rows.push(row(
                    case.to_string(),
                    format!("shallow/{name}"),
                    "strip",
                    Some(square),
                    (&strips.join(&name), &s),
                    saturated,
                )?);
            }
            None => rows.push(row(
                case.to_string(),
                format!("figure1/{case}"),
                "figure1",
                None,
                (&fig.join(case), &sq),
                saturated,
            )?),
        }
    }
    for (name, s) in strip_runs {
        rows.push(row(
            name.clone(),
            format!("shallow/{name}"),
            "strip",
            None,
            (&strips.join(&name), &s),
            saturated,
        )?);
    }
    mark_unsettled(&mut rows);
    Ok(rows)
}

/// Marks each row whose count moved as unsettled when a steady row shares
/// its f*: a steady row at its very drive (another seed) if there is one,
/// else the first at its f*, in the rows' order.
pub fn mark_unsettled(rows: &mut [WavelengthRow]) {
    let steady: Vec<(f64, f64, String)> = rows
        .iter()
        .filter(|r| r.steady)
        .map(|r| (r.f_star, r.gamma, r.case.clone()))
        .collect();
    for r in rows.iter_mut().filter(|r| !r.steady) {
        let at_f = |s: &&(f64, f64, String)| (s.0 - r.f_star).abs() < 1e-9;
        let at_drive = |s: &&(f64, f64, String)| at_f(s) && (s.1 - r.gamma).abs() < 1e-9;
        if let Some((_, _, case)) = steady
            .iter()
            .find(at_drive)
            .or_else(|| steady.iter().find(at_f))
        {
            r.standing = Standing::Unsettled {
                judged_on: case.clone(),
            };
        }
    }
}

/// The whole validation on the bundled data; `spectrum_dir` replaces the
/// bundled case-b spectrum of the reported comparison ([`compare`]);
/// `saturated` adds the model's saturated wavelength to each row.
pub fn validate(spectrum_dir: Option<&Path>, saturated: bool) -> Result<Report, BoxError> {
    let onsets = onset_rows(None)?;
    let wavelengths = wavelength_rows(None, None, saturated)?;
    let spectrum = compare(spectrum_dir)?;
    let pass =
        onsets.iter().all(|r| r.pass) && wavelengths.iter().all(|r| r.verdict() != Some(false));
    Ok(Report {
        onsets,
        wavelengths,
        spectrum,
        pass,
    })
}

/// f* of the model's curve in [`figure`]: 0.25, 0.275, …, 0.7.
fn curve_f_stars() -> Vec<f64> {
    (0..=18).map(|i| 0.25 + 0.025 * i as f64).collect()
}

/// λ/h against f*: the EDMD runs of `report` with their resolution bars
/// (Figure-1 cases and strips apart), the model's fastest mode at Γ = 3
/// (μ = 0.5) as a curve and at each run's own Γ as dots, the saturated
/// wavelengths where the rows have them, and the law 1 + 1.1 f*^−1.32. The
/// Figure-1 squares are drawn at every case, also where the case is judged on
/// a strip.
pub fn figure(report: &Report) -> Result<Figure, BoxError> {
    let mut fig = Figure::new(
        "Pattern wavelength against f*: EDMD, the shallow model (μ = 0.5) and the law",
        "f* = f sqrt(h/g)",
        "λ/h",
    );
    let base = ShallowParams {
        gamma: 3.0,
        mu: MU_ROUGH,
        ..ShallowParams::default()
    };
    let rows = crate::shallow::analysis::dispersion(&base, &curve_f_stars(), 5.42)?;
    let model: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.lambda_over_h.is_finite())
        .map(|r| (r.f_star, r.lambda_over_h))
        .collect();
    fig.push(Series::line("model: fastest mode at Γ = 3", model, 0));
    let law: Vec<(f64, f64)> = curve_f_stars()
        .iter()
        .map(|&f| (f, law_lambda_over_h(f)))
        .collect();
    fig.push(Series::line("law 1 + 1.1 f*^-1.32", law, 1));
    let w = &report.wavelengths;
    fig.push(Series::dots(
        "model: fastest mode at each run's Γ",
        w.iter()
            .map(|r| (r.f_star, r.model_lambda_over_h))
            .collect(),
        0,
        4,
    ));
    let saturated: Vec<(f64, f64)> = w
        .iter()
        .flat_map(|r| r.saturated_lambda_over_h.iter().map(|&s| (r.f_star, s)))
        .collect();
    if !saturated.is_empty() {
        fig.push(Series::dots(
            format!(
                "model: saturated pattern (1D, {} seeds)",
                SATURATED_SEEDS.len()
            ),
            saturated,
            4,
            3,
        ));
    }
    // (f*, λ/h, resolution) of the squares and of the strips.
    let squares: Vec<(f64, f64, [f64; 2])> = w
        .iter()
        .filter_map(|r| match (r.source, r.square) {
            ("figure1", _) => Some((r.f_star, r.edmd_lambda_over_h, r.edmd_lambda_over_h_range)),
            (_, Some(s)) => Some((r.f_star, s.lambda_over_h, s.lambda_over_h_range)),
            _ => None,
        })
        .collect();
    let strips: Vec<(f64, f64, [f64; 2])> = w
        .iter()
        .filter(|r| r.source == "strip")
        .map(|r| (r.f_star, r.edmd_lambda_over_h, r.edmd_lambda_over_h_range))
        .collect();
    for (runs, label, color) in [
        (squares, "EDMD, Figure 1 (100σ box)", 2),
        (strips, "EDMD, strips (12σ wide)", 3),
    ] {
        if runs.is_empty() {
            continue;
        }
        fig.push(Series::dots(
            label,
            runs.iter().map(|&(f, l, _)| (f, l)).collect(),
            color,
            5,
        ));
        for (f, _, [lo, hi]) in runs {
            fig.push(Series::line("", vec![(f, lo), (f, hi)], color).unlabelled());
        }
    }
    Ok(fig)
}
