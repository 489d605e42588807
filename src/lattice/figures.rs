//! The lattice's plots: dispersion branches with measured points, the Lindemann
//! ratio of a run, the melting sweep, the closed zone path and the fit of peak
//! tracks. Each function builds a [`Figure`]; the caller saves it.

use std::f64::consts::PI;

use super::crystal::CrystalReport;
use super::dispersion::{BranchPoint, Direction, branch};
use super::fit::FitReport;
use super::spectrum::MeasuredPoint;
use super::structure::{LINDEMANN_MELT, MeltResult};
use super::{LatticeParams, TimeUnit};
use crate::output::plot::{Figure, Marker, Series};

/// Analytic branches along \[10\] and \[11\] (lines) with measured points (dots);
/// `|k|` in units of `π/a` on the x axis, frequencies in cycles per `unit`.
pub fn dispersion_figure(
    p: &LatticeParams,
    measured: &[MeasuredPoint],
    title: &str,
    unit: Option<TimeUnit>,
) -> Figure {
    let mut fig = Figure::new(title, "|k| a / π", TimeUnit::frequency_label(unit));
    let scale = p.a / PI;
    let mut color = 0;
    for dir in [Direction::D11, Direction::D10] {
        let b = branch(p, dir, 101);
        fig.push(Series::line(
            format!("[{}] T", dir.label()),
            b.iter().map(|x| (x.s * scale, x.f_t)).collect(),
            color,
        ));
        fig.push(Series::line(
            format!("[{}] L", dir.label()),
            b.iter().map(|x| (x.s * scale, x.f_l)).collect(),
            color + 1,
        ));
        for (transverse, c) in [(true, color), (false, color + 1)] {
            let pts: Vec<(f64, f64)> = measured
                .iter()
                .filter(|m| m.dir == dir && m.transverse == transverse)
                .map(|m| (m.k * scale, m.f))
                .collect();
            if !pts.is_empty() {
                fig.push(Series::dots("measured", pts, c, 5).unlabelled());
            }
        }
        color += 2;
    }
    fig
}

/// The instantaneous Lindemann ratio `series` (time, ratio) with its time
/// average `mean` and, for a harmonic lattice in a bath, the exact mode sum
/// `harmonic`; times in `unit`.
pub fn lindemann_figure(
    series: Vec<(f64, f64)>,
    mean: f64,
    harmonic: Option<f64>,
    unit: Option<TimeUnit>,
) -> Figure {
    let mut fig = Figure::new(
        "Lindemann ratio",
        TimeUnit::time_label(unit),
        "<|u_m - u_n|²>/a²",
    );
    let span = series.first().zip(series.last()).map(|(a, b)| (a.0, b.0));
    fig.push(Series::line("nearest-neighbour pairs", series, 0));
    if let Some((first, last)) = span {
        fig.push(Series::line(
            "time average",
            vec![(first, mean), (last, mean)],
            1,
        ));
        if let Some(h) = harmonic {
            fig.push(Series::line(
                "harmonic mode sum",
                vec![(first, h), (last, h)],
                2,
            ));
        }
    }
    fig
}

/// The Lindemann ratio of a friction sweep against μ, with the harmonic mode
/// sum, the melting line γ = 0.1 and the crossing; the defect fraction on its
/// own axis on the right.
pub fn melt_figure(r: &MeltResult) -> Figure {
    let mut fig = Figure::new(
        "melting of the oscillon lattice",
        "friction μ",
        "Lindemann ratio γ",
    );
    fig.push(
        Series::line(
            "simulated",
            r.points.iter().map(|p| (p.mu, p.lindemann)).collect(),
            0,
        )
        .with_dots(4),
    );
    fig.push(Series::line(
        "harmonic mode sum",
        r.points
            .iter()
            .filter_map(|p| p.lindemann_harmonic.map(|h| (p.mu, h)))
            .collect(),
        1,
    ));
    fig.y2_label = "defect fraction".into();
    fig.push(
        Series::line(
            "defect fraction",
            r.points.iter().map(|p| (p.mu, p.defect_fraction)).collect(),
            2,
        )
        .on_right(),
    );
    let (lo, hi) = (r.points[0].mu, r.points[r.points.len() - 1].mu);
    fig.push(Series::line(
        "γ = 0.1",
        vec![(lo, LINDEMANN_MELT), (hi, LINDEMANN_MELT)],
        3,
    ));
    if let Some(mu) = r.mu_melt {
        fig.markers.push(Marker {
            x: mu,
            label: format!("melts at μ = {mu:.3}"),
            color: 3,
            height: 1.0,
            legend: None,
        });
    }
    fig
}

/// The lower and upper branches along the closed path Γ → X → M → Γ; the path
/// length in units of `π/a` on the x axis.
pub fn zone_figure(path: &[BranchPoint], a: f64) -> Figure {
    let scale = a / PI;
    let mut fig = Figure::new(
        "dispersion on Γ → X → M → Γ",
        "path length × a/π",
        TimeUnit::frequency_label(None),
    );
    fig.push(Series::line(
        "lower",
        path.iter().map(|b| (b.s * scale, b.f_t)).collect(),
        0,
    ));
    fig.push(Series::line(
        "upper",
        path.iter().map(|b| (b.s * scale, b.f_l)).collect(),
        1,
    ));
    fig
}

/// The branch points measured from peak tracks and the fitted \[11\] branch
/// `f_BZ |sin(k a/(2√2))|`.
pub fn fit_figure(r: &FitReport) -> Figure {
    let mut fig = Figure::new(
        "peak-track dispersion",
        "|k| a / π",
        TimeUnit::frequency_label(None),
    );
    let scale = r.lattice_constant / PI;
    for (i, (dir, transverse, name)) in [
        (Direction::D11, true, "[11] T"),
        (Direction::D11, false, "[11] L"),
        (Direction::D10, true, "[10] T"),
        (Direction::D10, false, "[10] L"),
    ]
    .into_iter()
    .enumerate()
    {
        let pts: Vec<(f64, f64)> = r
            .points
            .iter()
            .filter(|p| p.dir == dir && p.transverse == transverse)
            .map(|p| (p.k * scale, p.f))
            .collect();
        fig.push(Series::dots(name, pts, i, 5));
    }
    let edge = Direction::D11.k_edge(r.lattice_constant);
    let fitted = (0..=100)
        .map(|i| {
            let k = edge * i as f64 / 100.0;
            (
                k * scale,
                r.f_bz * Direction::D11.shape(k, r.lattice_constant),
            )
        })
        .collect();
    fig.push(Series::line(
        format!("f_BZ |sin(ka/2√2)|, f_BZ = {:.4}", r.f_bz),
        fitted,
        0,
    ));
    fig
}

/// Each crystal mode's variance against its stiffness, with the fitted
/// harmonic law `T/(K1 s) + σ_n²` (s the stiffness in units of K1).
pub fn crystal_figure(r: &CrystalReport) -> Figure {
    let mut fig = Figure::new(
        "crystal modes: variance against stiffness",
        "stiffness κ/K1 of the mode",
        "variance <|e·u_k|²>",
    );
    fig.x_log = true;
    fig.y_log = true;
    for branch in 0..2 {
        let pts = r
            .modes
            .iter()
            .filter(|m| m.branch == branch)
            .map(|m| (m.stiffness, m.variance))
            .collect();
        let name = if branch == 0 {
            "softer branch"
        } else {
            "stiffer branch"
        };
        fig.push(Series::dots(name, pts, branch, 4));
    }
    let (lo, hi) = r.modes.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), m| {
        (lo.min(m.stiffness), hi.max(m.stiffness))
    });
    let law = (0..=60)
        .map(|i| {
            let s = lo * (hi / lo).powf(i as f64 / 60.0);
            (s, 1.0 / (r.k1_over_t * s) + r.noise_variance)
        })
        .collect();
    fig.push(Series::line(
        format!(
            "T/(K1 s) + noise, K1/T = {:.3}, noise {:.3}",
            r.k1_over_t, r.noise_variance
        ),
        law,
        2,
    ));
    fig
}
