//! The ball's plots: the bifurcation diagram with its transitions marked, an
//! orbit's ball and plate heights, and the map of orbit types over (Γ, e).
//! Each function builds a [`Figure`]; the caller saves it.

use super::map::{Cell, MapOptions, category};
use super::params::BallParams;
use super::sweep::{Sample, SweepOptions};
use super::transitions::Transition;
use crate::output::plot::{Figure, Marker, PALETTE, Series};

/// Flight time against Γ with the transitions as labelled vertical lines.
pub fn bifurcation_figure(
    samples: &[Sample],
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
    fig.x_range = Some((sweep.gamma_min, sweep.gamma_max));
    fig.size = (1400, 800);
    // Coexisting attractors (a basin scan) are coloured apart by basin rank.
    let ranks = samples
        .iter()
        .map(|s| s.attractor)
        .max()
        .map_or(1, |m| m + 1);
    for rank in 0..ranks {
        let pts = samples
            .iter()
            .filter(|s| s.attractor == rank)
            .map(|s| (s.gamma, s.flight_periods))
            .collect();
        let series = if sweep.basins.is_some() {
            let label = match rank {
                0 => "largest basin".to_string(),
                r => format!("attractor {} by basin size", r + 1),
            };
            Series::dots(label, pts, [0, 5, 6, 7][rank.min(3)], 1)
        } else {
            Series::dots("flights", pts, 0, 1).unlabelled()
        };
        fig.push(series);
    }
    // The main sequence gets labelled lines; the many window edges inside the
    // chaotic bands get ticks along the bottom.
    let main = |t: &Transition| {
        matches!(
            t.kind,
            "whole_period_flight" | "period_doubling" | "soft_landing"
        ) && !transitions
            .iter()
            .any(|u| u.gamma < t.gamma && u.gamma > t.gamma - 0.05 && u.kind == "soft_landing")
    };
    for t in transitions {
        let (color, height, label) = if main(t) {
            let color = match t.kind {
                "period_doubling" => 1,
                "soft_landing" => 2,
                _ => 3,
            };
            (color, 1.0, format!("{} {:.4}", short(t.kind), t.gamma))
        } else {
            (4, 0.025, String::new())
        };
        fig.markers.push(Marker {
            x: t.gamma,
            label,
            color,
            height,
        });
    }
    fig
}

fn short(kind: &str) -> &str {
    match kind {
        "period_doubling" => "period doubling",
        "soft_landing" => "soft landing",
        "whole_period_flight" => "flight = n periods",
        other => other,
    }
}

/// The seed's trajectory figure: plate sine, ball flights, and the height where
/// the plate's acceleration is −g.
pub fn orbit_figure(params: BallParams, rows: &[[f64; 3]]) -> Figure {
    let mut fig = Figure::new(
        format!(
            "Ball on a plate at Γ = {} (e = {})",
            params.gamma, params.restitution
        ),
        "time / drive period",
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
