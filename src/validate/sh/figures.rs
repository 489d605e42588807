//! The figures of `shaken validate sh`: the EDMD spectra with the fitted
//! curves, and the peak height against the distance from onset.

use super::{Report, S};
use crate::output::plot::{Figure, Series};

/// The EDMD rings at each Γ (its runs combined) with the fitted curves, log axes.
pub fn spectra_figure(report: &Report) -> Figure {
    let mut fig = Figure::new(
        "EDMD S_f/2(k) and the fitted Swift–Hohenberg curves (plus background)".to_string(),
        "k (1/σ)",
        "S(k) (σ⁴)",
    );
    fig.y_log = true;
    for (c, l) in report.levels.iter().enumerate() {
        let rings = &l.rings;
        let (ck, cs) = (rings.column("k").unwrap_or(0), rings.column(S).unwrap_or(1));
        let pts: Vec<(f64, f64)> = rings
            .rows
            .iter()
            .filter(|r| r[ck] < 0.6 && r[cs] > 0.0)
            .map(|r| (r[ck], r[cs]))
            .collect();
        fig.push(Series::dots(format!("Γ = {}", l.gamma), pts, c, 3));
        if let Some(f) = &l.standard {
            let curve = (1..=200)
                .map(|i| {
                    let k = 0.6 * i as f64 / 200.0;
                    (k, f.eval(k) + l.background.0)
                })
                .collect();
            fig.push(Series::line("", curve, c).unlabelled());
        }
    }
    fig
}

/// `S_max` against δ on log axes with the fitted exponent, δ taken from the
/// extrapolated Γc where it passes the onset verdict, else from the measured
/// onset (None: neither).
pub fn s_max_figure(report: &Report) -> Option<Figure> {
    let passed = report
        .checks
        .iter()
        .any(|c| c.name == "onset" && c.verdict == "PASS");
    let (gc, which) = match (report.gamma_c_extrapolated, report.gamma_c_measured) {
        (Some(g), _) if passed => (g, "extrapolated"),
        (Some(_), Some(g)) => (g, "measured onset, extrapolation failed"),
        (None, Some(g)) => (g, "measured onset; too few fits to extrapolate"),
        (Some(g), None) => (g, "extrapolated, no measured onset to judge it"),
        (None, None) => return None,
    };
    let pts: Vec<(f64, f64)> = report
        .levels
        .iter()
        .filter(|l| l.gamma < gc)
        .filter_map(|l| Some(((gc - l.gamma) / gc, l.s_max?)))
        .collect();
    let mut fig = Figure::new(
        format!("peak height against δ = (Γc − Γ)/Γc, Γc = {gc:.3} ({which})"),
        "δ",
        "S_max (σ⁴)",
    )
    .log_log();
    if let Some(&(d0, s0)) = pts.first() {
        let (lo, hi) = pts
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        if let Some(g) = report.s_max_exponent {
            let line = [lo, hi]
                .iter()
                .map(|&d| (d, s0 * (d / d0).powf(g)))
                .collect();
            fig.push(Series::line(format!("δ^{g:.2}"), line, 1));
        }
        fig.push(Series::line(
            "δ^-1",
            [lo, hi].iter().map(|&d| (d, s0 * d0 / d)).collect(),
            2,
        ));
    }
    fig.push(Series::dots("EDMD", pts, 0, 4));
    Some(fig)
}
