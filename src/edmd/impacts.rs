//! Normal impact speeds: the speed `u = |v_n|` at which pairs meet and grains
//! hit the plate, binned per collision.
//!
//! A collision is counted when it happens, so a histogram of `u` over a window
//! is the *flux-weighted* distribution: fast approaches are met more often in
//! proportion to their speed. For grains of unit mass whose velocities are
//! Maxwellian at temperature `T` (`⟨v_x²⟩ = T`) and uncorrelated with their
//! positions, as in equilibrium, the relative velocity of a pair has variance
//! `2T` per component and
//!
//! ```text
//! pairs:         p(u) = (u/2T) e^{−u²/4T},   ⟨u⟩ = √(πT),    ⟨u²⟩ = 4T,  P(u > v) = e^{−v²/4T}
//! still plate:   p(u) = (u/T)  e^{−u²/2T},   ⟨u⟩ = √(πT/2),  ⟨u²⟩ = 2T,  P(u > v) = e^{−v²/2T}
//! ```
//!
//! so `⟨u²⟩/⟨u⟩² = 4/π` for either, whatever `T`: a check of the shape that needs
//! no temperature. [`SpeedHistogram::temperature`] reads `T` from `⟨u²⟩` by
//! these formulas. `docs/edmd-rest.md` holds them against a layer at rest.
//!
//! Observation only: the engine reports each collision's outcome to whoever
//! asks ([`super::Engine::run_until`]); nothing here feeds back.

use super::{Event, EventKind};

/// Normal impact speeds of one kind of collision: counts in `bins` equal bins
/// on `[0, max)`, the impacts at `max` or faster, and the exact moments.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedHistogram {
    width: f64,
    counts: Vec<u64>,
    over: u64,
    sum: f64,
    sum2: f64,
    dissipative: u64,
}

impl SpeedHistogram {
    /// An empty histogram of `bins` bins (≥ 1) on `[0, max)` (`max > 0`).
    pub fn new(bins: usize, max: f64) -> Self {
        SpeedHistogram {
            width: max / bins.max(1) as f64,
            counts: vec![0; bins.max(1)],
            over: 0,
            sum: 0.0,
            sum2: 0.0,
            dissipative: 0,
        }
    }

    /// Counts an impact at normal speed `u`; `dissipative` when it lost energy
    /// (restitution below 1 or a tangential impulse).
    #[inline]
    pub fn add(&mut self, u: f64, dissipative: bool) {
        let k = (u / self.width) as usize;
        match self.counts.get_mut(k) {
            Some(c) => *c += 1,
            None => self.over += 1,
        }
        self.sum += u;
        self.sum2 += u * u;
        self.dissipative += u64::from(dissipative);
    }

    /// Impacts counted.
    pub fn count(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.over
    }

    /// Counts per bin (bin `k` holds `k w ≤ u < (k + 1) w`, `w` = [`SpeedHistogram::width`]).
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }

    /// The bins' width.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Impacts at or above the last bin's upper edge.
    pub fn overflow(&self) -> u64 {
        self.over
    }

    /// Impacts that lost energy.
    pub fn dissipative(&self) -> u64 {
        self.dissipative
    }

    /// Mean normal speed `⟨u⟩` (NaN if empty).
    pub fn mean(&self) -> f64 {
        self.sum / self.count() as f64
    }

    /// Mean square normal speed `⟨u²⟩` (NaN if empty).
    pub fn mean_square(&self) -> f64 {
        self.sum2 / self.count() as f64
    }

    /// The temperature of the Maxwellian whose flux-weighted impacts have this
    /// `⟨u²⟩`: `⟨u²⟩/4` for pairs, `⟨u²⟩/2` for a still plate (module docs).
    pub fn temperature(&self, kind: EventKind) -> f64 {
        match kind {
            EventKind::Pair => self.mean_square() / 4.0,
            _ => self.mean_square() / 2.0,
        }
    }

    /// Impacts at speeds of at least `v`, counted from the bins: exact when `v`
    /// is a bin edge, else the bins from the one holding `v` up.
    pub fn at_least(&self, v: f64) -> u64 {
        let k = ((v / self.width).floor().max(0.0) as usize).min(self.counts.len());
        self.counts[k..].iter().sum::<u64>() + self.over
    }

    /// Adds `other` (same bins) to this histogram.
    pub fn merge(&mut self, other: &SpeedHistogram) {
        debug_assert_eq!(self.counts.len(), other.counts.len());
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.over += other.over;
        self.sum += other.sum;
        self.sum2 += other.sum2;
        self.dissipative += other.dissipative;
    }

    /// Empties the histogram, keeping its bins.
    pub fn clear(&mut self) {
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.over = 0;
        self.sum = 0.0;
        self.sum2 = 0.0;
        self.dissipative = 0;
    }
}

/// The impact speeds of pair and plate collisions over one window.
#[derive(Clone, Debug, PartialEq)]
pub struct ImpactSpeeds {
    /// Grain–grain collisions.
    pub pair: SpeedHistogram,
    /// Grain–plate collisions.
    pub plate: SpeedHistogram,
}

impl ImpactSpeeds {
    /// Empty histograms of `bins` bins on `[0, max)`.
    pub fn new(bins: usize, max: f64) -> Self {
        ImpactSpeeds {
            pair: SpeedHistogram::new(bins, max),
            plate: SpeedHistogram::new(bins, max),
        }
    }

    /// Counts `ev` if it is a pair or plate collision.
    #[inline]
    pub fn record(&mut self, ev: &Event) {
        let Some(o) = ev.outcome else { return };
        let h = match ev.kind {
            EventKind::Pair => &mut self.pair,
            EventKind::Plate => &mut self.plate,
            _ => return,
        };
        h.add(o.vn.abs(), o.e < 1.0 || o.beta > -1.0);
    }

    /// Empties both histograms.
    pub fn clear(&mut self) {
        self.pair.clear();
        self.plate.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_edges_overflow_and_moments() {
        let mut h = SpeedHistogram::new(4, 1.0);
        for (u, d) in [
            (0.0, false),
            (0.25, false),
            (0.3, true),
            (0.99, false),
            (1.0, true),
            (3.0, false),
        ] {
            h.add(u, d);
        }
        assert_eq!(h.counts(), &[1, 2, 0, 1]);
        assert_eq!((h.overflow(), h.count(), h.dissipative()), (2, 6, 2));
        assert_eq!(h.at_least(0.25), 5);
        assert_eq!(h.at_least(1.0), 2);
        assert_eq!(h.at_least(7.0), 2);
        assert!((h.mean() - 5.54 / 6.0).abs() < 1e-15);
        let m2 = (0.0625 + 0.09 + 0.9801 + 1.0 + 9.0) / 6.0;
        assert!((h.mean_square() - m2).abs() < 1e-15);
        assert!((h.temperature(EventKind::Pair) - m2 / 4.0).abs() < 1e-15);
        assert!((h.temperature(EventKind::Plate) - m2 / 2.0).abs() < 1e-15);
        let mut g = h.clone();
        g.merge(&h);
        assert_eq!((g.count(), g.counts()[1], g.overflow()), (12, 4, 4));
        g.clear();
        assert_eq!(g.count(), 0);
        assert!(g.mean().is_nan());
    }

    #[test]
    fn a_sampled_flux_weighted_maxwellian_gives_its_temperature() {
        // Flux-weighted pair speeds at T = 0.01 drawn by inverting the
        // cumulative 1 − e^{−u²/4T}: ⟨u⟩ → √(πT), ⟨u²⟩/⟨u⟩² → 4/π, the share
        // above v → e^{−v²/4T}.
        let t = 0.01;
        let mut h = SpeedHistogram::new(200, 1.0);
        let n = 200_000;
        for k in 0..n {
            let p = (k as f64 + 0.5) / n as f64;
            h.add((-4.0 * t * (1.0 - p).ln()).sqrt(), false);
        }
        assert!((h.mean() / (std::f64::consts::PI * t).sqrt() - 1.0).abs() < 1e-3);
        assert!((h.temperature(EventKind::Pair) / t - 1.0).abs() < 1e-3);
        let share = h.at_least(0.3) as f64 / n as f64;
        assert!(
            (share / (-0.09f64 / (4.0 * t)).exp() - 1.0).abs() < 1e-2,
            "{share}"
        );
    }
}
