//! The figures of EDMD runs and bundles: maps of the top surface and of its
//! pattern component, the height spectrum with its dominant wavenumber, and
//! the pattern metrics against time.

use super::metrics::{FieldMetrics, Summary};
use super::pattern::{Dominant, HeightFields, HeightSpectrum, finite_mean, pattern_component};
use crate::output::plot::{ColorMap, Figure, Heatmap, Marker, Series};

/// Maps of the last recorded field: as recorded, and its pattern component in
/// the dominant `band`.
pub fn last_field_maps(r: &HeightFields, band: [f64; 2]) -> [Heatmap; 2] {
    let (nx, ny, samples) = (r.nx, r.ny, r.cycle.len());
    let (last, at) = (r.cycle[samples - 1], r.phase[samples - 1]);
    let field = r.field(samples - 1);
    let part = pattern_component(field, nx, ny, r.l, band);
    [
        height_map(
            field,
            (nx, ny),
            r.l,
            format!("top surface - its mean, cycle {last}, phase {at:.2}"),
        ),
        height_map(
            &part,
            (nx, ny),
            r.l,
            format!(
                "pattern component ({:.3} <= |k| < {:.3}), cycle {last}, phase {at:.2}",
                band[0], band[1]
            ),
        ),
    ]
}

/// A map of a height field of `nx × ny` cells over a box of sides `l` (σ),
/// relative to its mean.
pub fn height_map(field: &[f64], (nx, ny): (usize, usize), l: [f64; 2], title: String) -> Heatmap {
    let mean = finite_mean(field);
    let mut map = Heatmap::new(
        title,
        field.iter().map(|h| h - mean).collect(),
        (nx, ny),
        ColorMap::Diverging,
    )
    .with_axes((0.0, l[0]), (0.0, l[1]), "x (σ)", "y (σ)");
    map.scale = (600 / nx.max(ny)).clamp(1, 16) as u32;
    map.value_label = "height - mean (σ)".into();
    map
}

/// `S(k)` with the dominant wavenumber marked, up to five times it.
pub fn spectrum_figure(sp: &HeightSpectrum, d: &Dominant, title: String) -> Figure {
    let mut fig = Figure::new(title, "k (1/σ)", "S(k) (σ⁴)");
    let pts = sp.k.iter().zip(&sp.s).map(|(&k, &s)| (k, s)).collect();
    fig.push(Series::line("S(k)", pts, 0).with_dots(2));
    let k_max = sp.k.last().copied().unwrap_or(1.0);
    fig.x_range = Some((0.0, (5.0 * d.k).min(k_max)));
    fig.markers.push(Marker {
        x: d.k,
        label: format!("λ = {:.1} σ", d.lambda),
        color: 1,
        height: 1.0,
        legend: None,
    });
    fig
}

/// The pattern metrics (rms, Q2, Q4, Q6) of every field at the summary's
/// phase against the cycle.
pub fn metrics_figure(all: &[FieldMetrics], s: &Summary) -> Figure {
    let mut fig = Figure::new(
        format!("pattern metrics at phase {:.2}", s.phase),
        "t (drive cycles)",
        "rms (σ), Q2, Q4, Q6",
    );
    let at: Vec<&FieldMetrics> = all.iter().filter(|m| m.phase == s.phase).collect();
    fig.push(Series::line(
        "rms (σ)",
        at.iter().map(|m| (m.cycle, m.rms)).collect(),
        0,
    ));
    for (j, name) in ["Q2", "Q4", "Q6"].iter().enumerate() {
        fig.push(Series::line(
            *name,
            at.iter().map(|m| (m.cycle, m.q[j])).collect(),
            j + 1,
        ));
    }
    fig
}
