//! The structure of a lattice snapshot: defects (sites without four nearest
//! neighbours) and the spatial spectrum on the Bragg ring, which tell a crystal
//! from a melted lattice; and the melting curve they make over a friction sweep,
//! with the Lindemann threshold it crosses.

use serde::Serialize;
use std::f64::consts::PI;

use super::Lattice;

/// Number of sites whose count of neighbours within `(1 + √2) a / 2` (halfway between
/// the first and second shells) is not 4. Candidates are the 24 sites within two
/// lattice steps, which covers every neighbour while rms displacements stay below `a`.
pub fn defect_count(lattice: &Lattice) -> usize {
    let n = lattice.n() as i64;
    let a = lattice.params().a;
    let rc2 = (0.5 * (1.0 + std::f64::consts::SQRT_2) * a).powi(2);
    let u = lattice.displacements();
    let mut defects = 0;
    for y in 0..n {
        for x in 0..n {
            let ui = u[(y * n + x) as usize];
            let mut count = 0;
            for dy in -2..=2_i64 {
                for dx in -2..=2_i64 {
                    if dx == 0 && dy == 0 {
                        continue;
                    }
                    let j = ((y + dy).rem_euclid(n) * n + (x + dx).rem_euclid(n)) as usize;
                    let rx = a * dx as f64 + u[j][0] - ui[0];
                    let ry = a * dy as f64 + u[j][1] - ui[1];
                    if rx * rx + ry * ry < rc2 {
                        count += 1;
                    }
                }
            }
            if count != 4 {
                defects += 1;
            }
        }
    }
    defects
}

/// Structure factor `S(q) = |Σ_j e^{−i q·r_j}|² / N` of positions `r`.
fn structure_factor(r: &[[f64; 2]], q: [f64; 2]) -> f64 {
    let (mut c, mut s) = (0.0, 0.0);
    for p in r {
        let phase = q[0] * p[0] + q[1] * p[1];
        c += phase.cos();
        s += phase.sin();
    }
    (c * c + s * s) / r.len() as f64
}

/// Spatial spectrum of positions on the ring `|q| = 2π/a`: the mean structure factor
/// at the four Bragg vectors (`N` times the Debye–Waller factor; `N` for a perfect
/// crystal), and its mean over 72 directions more than 10° from them (order 1 in a
/// liquid). A crystal has sharp peaks (`bragg ≫ ring`); a melted lattice a ring.
pub fn bragg_and_ring(r: &[[f64; 2]], a: f64) -> (f64, f64) {
    let g = 2.0 * PI / a;
    let bragg = (0..4)
        .map(|i| {
            let th = 0.5 * PI * i as f64;
            structure_factor(r, [g * th.cos(), g * th.sin()])
        })
        .sum::<f64>()
        / 4.0;
    let mut ring = 0.0;
    let mut count = 0;
    for i in 0..72 {
        let th = 2.0 * PI * (i as f64 + 0.5) / 72.0;
        let off = (th % (0.5 * PI)).min(0.5 * PI - th % (0.5 * PI));
        if off > 10f64.to_radians() {
            ring += structure_factor(r, [g * th.cos(), g * th.sin()]);
            count += 1;
        }
    }
    (bragg, ring / count as f64)
}

/// Lindemann ratio at which a two-dimensional solid melts.
pub const LINDEMANN_MELT: f64 = 0.1;

/// One point of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeltPoint {
    /// Friction.
    pub mu: f64,
    /// Damping it maps to.
    pub gamma: f64,
    /// Fluctuation level it maps to.
    pub temperature: f64,
    /// Time-averaged Lindemann ratio.
    pub lindemann: f64,
    /// The harmonic lattice's Lindemann ratio at that temperature (mode sum).
    pub lindemann_harmonic: Option<f64>,
    /// Mean defect fraction.
    pub defect_fraction: f64,
    /// Mean Bragg intensity `S(G)`.
    pub bragg: f64,
    /// Mean ring intensity `S(q)`, `|q| = 2π/a`, away from the Bragg directions.
    pub ring: f64,
}

/// Result of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeltResult {
    /// One point per μ, in increasing μ.
    pub points: Vec<MeltPoint>,
    /// μ where the Lindemann ratio crosses 0.1 (linear interpolation between the
    /// bracketing points), if it does.
    pub mu_melt: Option<f64>,
}

/// Linear interpolation of the first crossing of [`LINDEMANN_MELT`] in μ order.
pub fn crossing(points: &[MeltPoint]) -> Option<f64> {
    points.windows(2).find_map(|w| {
        let (p, q) = (w[0], w[1]);
        let (a, b) = (p.lindemann - LINDEMANN_MELT, q.lindemann - LINDEMANN_MELT);
        if a == 0.0 {
            Some(p.mu)
        } else if a * b < 0.0 {
            Some(p.mu + (q.mu - p.mu) * a / (a - b))
        } else {
            None
        }
    })
}
