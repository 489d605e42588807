//! The model's plots: the layer after a simulation, the neutral curve and
//! the dispersion relation against Umbanhowar–Swinney.

use super::analysis::{self, Wavelength};
use super::linear::NeutralPoint;
use super::scheme::Field;
use crate::output::plot::{ColorMap, Figure, Heatmap, Plot, Series};
use std::f64::consts::TAU;

/// The layer after `cycles` drive cycles: a heat map of the thickness in 2D;
/// in 1D the thickness now and one orbit period (`period` cycles) earlier.
pub fn layer_figure(
    f: &Field,
    previous: &Field,
    cycles: u64,
    period: u64,
    (gamma, f_star): (f64, f64),
) -> Plot {
    if f.ny > 1 {
        let mut map = Heatmap::new(
            format!("Layer thickness h/h0 after {cycles} cycles (Γ = {gamma}, f* = {f_star})"),
            f.h.clone(),
            (f.nx, f.ny),
            ColorMap::Sequential,
        )
        .with_axes(
            (0.0, f.nx as f64 * f.dx),
            (0.0, f.ny as f64 * f.dy),
            "x / h0",
            "y / h0",
        );
        map.scale = (768 / f.nx.max(f.ny)).max(1) as u32;
        map.value_label = "h / h0".into();
        Plot::Map(map)
    } else {
        let xs = |fl: &Field| {
            fl.h.iter()
                .enumerate()
                .map(|(i, &h)| ((i as f64 + 0.5) * fl.dx, h))
                .collect::<Vec<_>>()
        };
        let mut fig = Figure::new(
            format!("Layer thickness, two successive periods (Γ = {gamma}, f* = {f_star})"),
            "x / h",
            "h / h0",
        );
        fig.push(Series::line(
            format!("cycle {}", cycles - period),
            xs(previous),
            0,
        ));
        fig.push(Series::line(format!("cycle {cycles}"), xs(f), 1));
        Plot::Chart(fig)
    }
}

/// Figure of a neutral curve, Γc against λ/h.
pub fn neutral_figure(curve: &[NeutralPoint], f_star: f64, mu: f64) -> Figure {
    let mut fig = Figure::new(
        format!("Shallow-layer model: neutral curve at f* = {f_star}, μ = {mu}"),
        "wavelength λ / h",
        "Γc (onset of the mode)",
    );
    let pts: Vec<(f64, f64)> = curve
        .iter()
        .filter_map(|p| p.gamma_c.map(|g| (TAU / p.k, g)))
        .collect();
    fig.push(Series::line("Γc(λ), Floquet multiplier −1", pts, 0).with_dots(2));
    fig
}

/// Figure of a dispersion sweep at Γ = `gamma`: the fastest and the
/// critical wavelength against f*, with the Umbanhowar–Swinney law.
pub fn dispersion_figure(rows: &[Wavelength], gamma: f64, mu: f64) -> Figure {
    let mut fig = Figure::new(
        format!("Shallow-layer model: selected wavelength against f* (Γ = {gamma}, μ = {mu})"),
        "f* = f sqrt(h/g)",
        "λ / h",
    );
    let fine: Vec<(f64, f64)> = (0..=60)
        .map(|i| {
            let f = 0.2 + 0.01 * i as f64;
            (f, analysis::law_lambda_over_h(f))
        })
        .collect();
    fig.push(Series::line(
        "Umbanhowar & Swinney: 1 + 1.1 f*^-1.32",
        fine,
        0,
    ));
    fig.push(
        Series::line(
            format!("model, fastest mode at Γ = {gamma}"),
            rows.iter()
                .filter(|r| r.lambda_over_h.is_finite())
                .map(|r| (r.f_star, r.lambda_over_h))
                .collect(),
            1,
        )
        .with_dots(4),
    );
    fig.push(
        Series::line(
            "model, critical mode at onset",
            rows.iter()
                .filter(|r| r.lambda_c_over_h.is_finite())
                .map(|r| (r.f_star, r.lambda_c_over_h))
                .collect(),
            2,
        )
        .with_dots(3),
    );
    fig
}
