//! The model's plots: the radial structure factor against linear theory, a
//! field snapshot, and a measured spectrum against its fit.

use super::fit::{MeasuredSpectrum, SpectrumFit};
use super::{Grid, ShParams};
use crate::output::plot::{ColorMap, Figure, Heatmap, Series};

/// S(k) of a run of `p` on a log axis (`s` at the shell wavenumbers `k`),
/// with the binned linear theory `s_linear` below onset.
pub fn spectrum_figure(k: &[f64], s: &[f64], s_linear: Option<&[f64]>, p: &ShParams) -> Figure {
    let mut fig = Figure::new(
        format!(
            "Swift–Hohenberg structure factor: ε = {}, F = {}",
            p.epsilon, p.noise
        ),
        "wavenumber k",
        "S(k)",
    );
    fig.y_log = true;
    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
        k.iter()
            .copied()
            .zip(v.iter().copied())
            .filter(|(_, s)| *s > 0.0)
            .collect()
    };
    fig.push(Series::dots("simulation", pts(s), 0, 3));
    if let Some(l) = s_linear {
        fig.push(Series::line(
            "linear theory F/(−ε + ξ0²(k² − k0²)²/4k0²)",
            pts(l),
            1,
        ));
    }
    fig
}

/// The field `psi` at time `t` on `grid` as a diverging heat map.
pub fn field_heatmap(t: f64, psi: &[f64], grid: &Grid) -> Heatmap {
    let mut map = Heatmap::new(
        format!("psi at t = {t}"),
        psi.to_vec(),
        (grid.nx, grid.ny),
        ColorMap::Diverging,
    )
    .with_axes((0.0, grid.lx), (0.0, grid.ly), "x", "y");
    map.scale = (512 / grid.nx as u32).max(1);
    map.value_label = "psi".into();
    map
}

/// A measured spectrum (dots) against its fitted curve, on a log axis;
/// `name` names the data in the title.
pub fn fit_figure(name: &str, data: &MeasuredSpectrum, fit: &SpectrumFit) -> Figure {
    let mut fig = Figure::new(
        format!("Swift–Hohenberg fit of {name}"),
        "wavenumber k",
        "S(k)",
    );
    fig.y_log = true;
    fig.push(Series::dots(
        "data",
        data.k.iter().copied().zip(data.s.iter().copied()).collect(),
        0,
        3,
    ));
    let (lo, hi) = (data.k[0], data.k[data.k.len() - 1]);
    let curve = (0..=400)
        .map(|i| lo + (hi - lo) * i as f64 / 400.0)
        .map(|k| (k, fit.eval(k)))
        .filter(|p| p.1 > 0.0)
        .collect();
    fig.push(Series::line("fit", curve, 1));
    fig
}
