//! Work-precision: what each model's accuracy costs in time.
//!
//! Each submodule sweeps one model's accuracy knobs, measures the error against a
//! reference computed at the tightest setting (or a closed form) and the time,
//! and reports one row per setting. Where runs are stochastic (EDMD), the error is
//! the systematic one, estimated over independent runs, and carries its
//! statistical error ([`Point::stat`]). Figures are error against time on log–log
//! axes, one curve per knob ([`figure`]), with the statistical error as a bar; a
//! point the statistics do not resolve is drawn as an upper limit, and an error of
//! exactly zero on the axis floor, each named in the legend.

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
    /// Error against the reference: for stochastic runs, the systematic error
    /// (the size of the mean difference).
    pub error: f64,
    /// Statistical (one standard error) uncertainty of `error`; `None` where
    /// the error is not a statistical estimate.
    pub stat: Option<f64>,
    /// Time of one run in seconds (each sweep says whether wall or CPU time).
    pub seconds: f64,
}

impl Point {
    /// Whether `error` is resolved: above twice its statistical error, or not
    /// a statistical estimate at all.
    pub fn resolved(&self) -> bool {
        self.stat.is_none_or(|s| self.error > 2.0 * s)
    }

    /// The most the error can be by the data: `error + 2 stat` (`error` itself
    /// when it is not a statistical estimate).
    pub fn upper_limit(&self) -> f64 {
        self.error + 2.0 * self.stat.unwrap_or(0.0)
    }
}

/// The work-precision figure of `points`: error against time (axis title
/// `time`), log–log, one curve per [`Point::curve`]. A curve's resolved points
/// are joined in order of time, with their statistical error as a bar; its
/// unresolved ones are drawn as upper limits at [`Point::upper_limit`] in the
/// curve's colour (one legend entry for them all, after the curves').
pub fn figure(points: &[Point], title: &str, time: &str) -> Figure {
    let mut fig = Figure::new(title, time, "error").log_log();
    let mut curves: Vec<&str> = points.iter().map(|p| p.curve.as_str()).collect();
    curves.sort_unstable();
    curves.dedup();
    let mut limits = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let mut pts: Vec<&Point> = points.iter().filter(|p| p.curve == *c).collect();
        pts.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
        let (resolved, unresolved): (Vec<&Point>, Vec<&Point>) =
            pts.into_iter().partition(|p| p.resolved());
        let bars = resolved.iter().map(|p| p.stat.unwrap_or(0.0)).collect();
        let xy = resolved.iter().map(|p| (p.seconds, p.error)).collect();
        fig.push(Series::line(*c, xy, i).with_dots(4).with_y_err(bars));
        if !unresolved.is_empty() {
            let xy = unresolved
                .iter()
                .map(|p| (p.seconds, p.upper_limit()))
                .collect();
            let limit = Series::upper_limits("not resolved (error < 2 SE): upper limit", xy, i);
            limits.push(if limits.is_empty() {
                limit
            } else {
                limit.unlabelled()
            });
        }
    }
    for s in limits {
        fig.push(s);
    }
    fig
}
