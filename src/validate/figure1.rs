//! The seven patterns of Figure 1 of Bizon et al. (PRL 80, 57, 1998), measured
//! on the bundled full-size EDMD runs.
//!
//! Each case (60 000 grains, 100σ × 100σ, h = 5.42σ, periodic sides, μ = 0.5,
//! β0 = 0.35, Bizon's restitution law with e0 = 0.7) is bundled under
//! `models/reference/figure1/<case>/` by `shaken edmd bundle`
//! ([`crate::edmd::bundle`]); the measured kind, period and wavelength are the
//! summary's of [`crate::edmd::metrics`], over the second half of the run.
//!
//! **Criterion** per panel, all of:
//! - the measured kind is the published one (squares, stripes, hexagons, flat);
//! - the period is the published one: for a patterned layer the pattern period
//!   from the band-limited correlations 1, 2 and 4 cycles apart; for a flat
//!   layer, which has no pattern, the period of the layer's flights;
//! - for the f/2 patterns only, the law `λ/h = 1 + 1.1 f*^−1.32` (Umbanhowar &
//!   Swinney 2000, fitted to f/2 squares and stripes) lies within the box's
//!   resolution of the measured wavelength (half a shell either side). For the
//!   f/4 patterns the law is printed beside the measurement and not judged: it
//!   was not fitted to them.
//!
//! A case not bundled yet is reported as MISSING, which fails the validation.

use crate::edmd::bundle::BundleSummary;
use serde::Serialize;
use std::path::{Path, PathBuf};

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// One panel of Figure 1 as published (REFERENCES.md §3).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Panel {
    /// The case's letter(s).
    pub case: &'static str,
    /// Γ.
    pub gamma: f64,
    /// f*.
    pub f_star: f64,
    /// The published pattern, as [`crate::edmd::metrics::PatternKind::name`] writes it.
    pub pattern: &'static str,
    /// The published pattern period in cycles.
    pub period: u32,
    /// How the paper names it.
    pub described: &'static str,
}

/// Figure 1's panels.
pub const PANELS: [Panel; 7] = [
    panel("a", 3.0, 0.27, "squares", 2, "squares"),
    panel("b", 3.0, 0.44, "stripes", 2, "stripes"),
    panel("cd", 4.0, 0.38, "hexagons", 2, "alternating-phase hexagons"),
    panel("e", 5.0, 0.44, "flat", 2, "flat"),
    panel("f", 5.79, 0.47, "squares", 4, "squares"),
    panel("g", 6.0, 0.84, "stripes", 4, "stripes"),
    panel("h", 7.0, 0.75, "hexagons", 4, "hexagons"),
];

const fn panel(
    case: &'static str,
    gamma: f64,
    f_star: f64,
    pattern: &'static str,
    period: u32,
    described: &'static str,
) -> Panel {
    Panel {
        case,
        gamma,
        f_star,
        pattern,
        period,
        described,
    }
}

/// The verdict on one panel.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// The published panel.
    pub panel: Panel,
    /// Whether a bundle was found.
    pub bundled: bool,
    /// Cycles the run made.
    pub cycles: Option<u64>,
    /// Measured kind.
    pub measured_pattern: Option<String>,
    /// Measured period (pattern period, or the layer's for a flat layer).
    pub measured_period: Option<u32>,
    /// Measured `λ/h` and the box's resolution of it.
    pub lambda_over_h: Option<f64>,
    /// Resolution range of `λ/h`.
    pub lambda_over_h_range: Option<[f64; 2]>,
    /// The law's `λ/h` at f*.
    pub law_lambda_over_h: f64,
    /// Whether the wavelength is judged (f/2 patterns).
    pub lambda_judged: bool,
    /// Whether the pattern was stationary over the window.
    pub stationary: Option<bool>,
    /// The checks that failed, in words (empty: PASS).
    pub failures: Vec<String>,
    /// PASS or FAIL.
    pub pass: bool,
}

/// The bundled reference directory: `models/reference/figure1` below the
/// current directory, else in the source tree the binary was built from.
pub fn default_dir() -> PathBuf {
    super::reference_dir("figure1")
}

fn judge(panel: Panel, dir: &Path) -> Result<Row, BoxError> {
    let law = crate::shallow::analysis::law_lambda_over_h(panel.f_star);
    let case_dir = dir.join(panel.case);
    let path = case_dir.join("summary.json");
    let mut row = Row {
        panel,
        bundled: false,
        cycles: None,
        measured_pattern: None,
        measured_period: None,
        lambda_over_h: None,
        lambda_over_h_range: None,
        law_lambda_over_h: law,
        lambda_judged: panel.period == 2 && panel.pattern != "flat",
        stationary: None,
        failures: Vec::new(),
        pass: false,
    };
    if !path.exists() {
        row.failures.push("MISSING: not bundled yet".into());
        return Ok(row);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let s: BundleSummary =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if (s.gamma - panel.gamma).abs() > 1e-9 || (s.f_star - panel.f_star).abs() > 1e-9 {
        return Err(format!(
            "{}: Γ = {}, f* = {}, not case {}'s Γ = {}, f* = {}",
            path.display(),
            s.gamma,
            s.f_star,
            panel.case,
            panel.gamma,
            panel.f_star
        )
        .into());
    }
    let prov = case_dir.join("provenance.json");
    row.cycles = std::fs::read_to_string(&prov)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v.get("cycles").and_then(serde_json::Value::as_u64));
    row.bundled = true;
    let kind = s.pattern.kind.name();
    row.measured_pattern = Some(kind.to_string());
    row.measured_period = if kind == "flat" {
        s.layer_period
    } else {
        s.pattern.period
    };
    row.lambda_over_h = Some(s.lambda_over_h);
    row.lambda_over_h_range = Some(s.lambda_over_h_range);
    row.stationary = Some(s.pattern.stationary);
    if kind != panel.pattern {
        row.failures
            .push(format!("pattern {kind}, published {}", panel.pattern));
    }
    if row.measured_period != Some(panel.period) {
        row.failures.push(format!(
            "period {}, published {} cycles",
            row.measured_period
                .map_or("none".to_string(), |p| format!("{p} cycles")),
            panel.period
        ));
    }
    let [lo, hi] = s.lambda_over_h_range;
    if row.lambda_judged && !(lo <= law && law <= hi) {
        row.failures.push(format!(
            "law λ/h = {law:.3} outside the measured {lo:.3}..{hi:.3}"
        ));
    }
    row.pass = row.failures.is_empty();
    Ok(row)
}

/// The verdict on every panel, from the bundles in `dir`
/// (default [`default_dir`]).
pub fn validate(dir: Option<&Path>) -> Result<Vec<Row>, BoxError> {
    let dir = dir.map_or_else(default_dir, Path::to_path_buf);
    PANELS.iter().map(|&p| judge(p, &dir)).collect()
}
