//! Work-precision: what each model's accuracy costs in wall time.
//!
//! Each submodule sweeps one model's accuracy knobs, measures the error against a
//! reference computed at the tightest setting (or a closed form) and the wall time,
//! and reports one row per setting. Figures are error against time on log–log axes,
//! one curve per knob ([`figure`]); an error of exactly zero is drawn on the
//! axis floor and named in the legend.

pub mod ball;
pub mod edmd;
pub mod lattice;
pub mod sh;
pub mod shallow;

use crate::output::plot::{Figure, Series};

/// One point of a work-precision curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Point {
    /// The curve: which knob or method.
    pub curve: String,
    /// The knob's value.
    pub setting: f64,
    /// Error against the reference.
    pub error: f64,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// The work-precision figure of `points`: error against wall time, log–log,
/// one curve per [`Point::curve`], each joined in order of wall time.
pub fn figure(points: &[Point], title: &str) -> Figure {
    let mut fig = Figure::new(title, "wall time (s)", "error").log_log();
    let mut curves: Vec<&str> = points.iter().map(|p| p.curve.as_str()).collect();
    curves.sort_unstable();
    curves.dedup();
    for (i, c) in curves.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.curve == *c)
            .map(|p| (p.seconds, p.error))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        fig.push(Series::line(*c, pts, i).with_dots(4));
    }
    fig
}
