//! The ball's plots: the bifurcation diagram with its transitions marked, an
//! orbit's ball and plate heights, and the map of orbit types over (Γ, e).
//! Each function builds a [`Figure`]; the caller saves it.

use super::map::{Cell, MapOptions, category};
use super::params::BallParams;
use super::sweep::{Sample, SweepOptions};
use super::transitions::Transition;
use crate::output::plot::{Density, Figure, Marker, PALETTE, Series};

/// The empty density of a diagram's flights over its Γ range: a column per Γ
/// value (at most 1200), 512 rows (at least 256 after [`Density::crop`], so
/// that every row keeps a pixel of the figure), one layer per attractor rank
/// when basins are scanned.
pub fn bifurcation_density(sweep: &SweepOptions) -> Density {
    let layers = match &sweep.basins {
        Some(_) => (0..4)
            .map(|rank| {
                let label = match rank {
                    0 => "largest basin".to_string(),
                    3 => "attractors 4 and on by basin size".to_string(),
                    r => format!("attractor {} by basin size", r + 1),
                };
                ([0, 5, 6, 7][rank], Some(label))
            })
            .collect(),
        None => vec![(0, None)],
    };
    Density::new(
        (sweep.gamma_min, sweep.gamma_max),
        (0.0, 1.0),
        (sweep.steps.min(1200), 512),
        layers,
    )
}

/// Counts a diagram's samples into its density ([`bifurcation_density`]).
pub fn count_samples(density: &mut Density, samples: &[Sample]) {
    for s in samples {
        density.add(s.attractor.min(3), s.gamma, s.flight_periods);
    }
}

/// Flight time against Γ as a density of the recorded flights (log-scaled
/// counts per cell), with the transitions as labelled vertical lines.
pub fn bifurcation_figure(
    mut density: Density,
    transitions: &[Transition],
    sweep: &SweepOptions,
) -> Figure {
    let mut fig = Figure::new(
        format!(
            "Inelastic ball (e = {}): flight time against plate acceleration",
            sweep.restitution
        ),
        "plate acceleration Γ = Aω²/g",
        "flight time / drive period",
    );
    density.crop();
    fig.x_range = Some(density.x);
    fig.y_range = Some(density.y);
    fig.size = (1400, 800);
    fig.density = Some(density);
    // The main sequence gets labelled lines; the many window edges inside the
    // chaotic bands get ticks along the bottom, named in the legend.
    let main = |t: &Transition| {
        matches!(
            t.kind,
            "whole_period_flight" | "period_doubling" | "soft_landing"
        ) && !transitions
            .iter()
            .any(|u| u.gamma < t.gamma && u.gamma > t.gamma - 0.05 && u.kind == "soft_landing")
    };
    let mut ticked: Vec<String> = transitions
        .iter()
        .filter(|t| !main(t))
        .map(|t| short(t.kind))
        .collect();
    ticked.sort_unstable();
    ticked.dedup();
    let ticks_legend = format!("ticks: other transitions ({})", ticked.join(", "));
    for t in transitions {
        let (color, height, label, legend) = if main(t) {
            let color = match t.kind {
                "period_doubling" => 1,
                "soft_landing" => 2,
                _ => 3,
            };
            (
                color,
                1.0,
                format!("{} {:.4}", short(t.kind), t.gamma),
                None,
            )
        } else {
            (4, 0.025, String::new(), Some(ticks_legend.clone()))
        };
        fig.markers.push(Marker {
            x: t.gamma,
            label,
            color,
            height,
            legend,
        });
    }
    fig
}

fn short(kind: &str) -> String {
    match kind {
        "period_doubling" => "period doubling",
        "soft_landing" => "soft landing",
        "whole_period_flight" => "flight = n periods",
        other => return other.replace('_', " "),
    }
    .to_string()
}

/// The seed's trajectory figure: plate sine, ball flights, and the height where
/// the plate's acceleration is −g.
pub fn orbit_figure(params: BallParams, rows: &[[f64; 3]]) -> Figure {
    let mut fig = Figure::new(
        format!(
            "Ball on a plate at Γ = {} (e = {})",
            params.gamma, params.restitution
        ),
        "t (drive periods)",
        "height / A",
    );
    fig.push(Series::line(
        "plate",
        rows.iter().map(|r| (r[0], r[2])).collect(),
        0,
    ));
    fig.push(Series::line(
        "ball",
        rows.iter().map(|r| (r[0], r[1])).collect(),
        1,
    ));
    let (t0, t1) = (
        rows.first().map_or(0.0, |r| r[0]),
        rows.last().map_or(1.0, |r| r[0]),
    );
    let z = 1.0 / params.gamma;
    fig.push(Series::line(
        "plate acceleration = -g",
        vec![(t0, z), (t1, z)],
        2,
    ));
    fig
}

/// A category's index, label and grid points.
type CategoryPoints = (usize, String, Vec<(f64, f64)>);

/// The map as a scatter of grid points, one colour per [`category`].
pub fn map_figure(cells: &[Cell], opts: &MapOptions) -> Figure {
    let mut fig = Figure::new(
        "Ball on a plate: attractor reached from rest over (Γ, e)",
        "plate acceleration Γ = Aω²/g",
        "coefficient of restitution e",
    );
    fig.size = (1400, 800);
    let pad_g = 0.5 * (opts.gamma_max - opts.gamma_min) / opts.gamma_steps.max(2) as f64;
    let pad_e = 0.5 * (opts.e_max - opts.e_min).max(0.02) / opts.e_steps.max(2) as f64;
    fig.x_range = Some((opts.gamma_min - pad_g, opts.gamma_max + pad_g));
    fig.y_range = Some((opts.e_min - pad_e, opts.e_max + pad_e));
    let radius = (600 / opts.gamma_steps.max(1)).clamp(1, 6) as u32;
    let mut series: Vec<CategoryPoints> = Vec::new();
    for c in cells {
        let (idx, label) = category(c);
        match series.iter_mut().find(|(i, _, _)| *i == idx) {
            Some((_, _, pts)) => pts.push((c.gamma, c.restitution)),
            None => series.push((idx, label, vec![(c.gamma, c.restitution)])),
        }
    }
    series.sort_by_key(|(i, _, _)| *i);
    for (idx, label, pts) in series {
        fig.push(Series::dots(label, pts, idx % PALETTE.len(), radius));
    }
    fig
}
