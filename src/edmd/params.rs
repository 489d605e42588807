//! The engine's parameters ([`EdmdConfig`]): box, boundaries, gravity, the
//! collision laws and the accuracy knobs, validated in one place.

use super::EdmdError;
use super::rules::{Friction, Restitution};
use crate::error::short;

/// Horizontal side boundaries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sides {
    /// Periodic in x and y.
    Periodic,
    /// Stationary walls at `x = 0, Lx` and `y = 0, Ly`.
    Walls,
}

/// Vertical boundaries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Vertical {
    /// Periodic in z with the given period (no gravity; bulk tests).
    Periodic {
        /// Period along z.
        height: f64,
    },
    /// A plate `z_p = A sin(ωt)` below, open above or closed by a stationary lid.
    Plate {
        /// Amplitude `A` (0 for a still plate).
        amplitude: f64,
        /// Angular frequency `ω`.
        omega: f64,
        /// Height of a stationary lid, if any.
        lid: Option<f64>,
        /// Height up to which cells are stacked without a lid; particles above
        /// share the top layer of cells of their column.
        cell_top: f64,
    },
}

/// Everything the engine needs besides the particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdmdConfig {
    /// Horizontal box size `[Lx, Ly]`.
    pub size: [f64; 2],
    /// Horizontal boundaries.
    pub sides: Sides,
    /// Vertical boundaries.
    pub vertical: Vertical,
    /// Gravity `g` (0 or positive; 1 in engine units).
    pub gravity: f64,
    /// Restitution between particles.
    pub pair_restitution: Restitution,
    /// Restitution against plate, walls and lid.
    pub wall_restitution: Restitution,
    /// Coulomb friction (rough spheres) or `None` (smooth).
    pub friction: Option<Friction>,
    /// Relative time tolerance of the plate root finder.
    pub plate_tol: f64,
    /// Contact duration `t_c` of the TC model (Luding & McNamara 1998): a collision
    /// of a particle that already collided less than `t_c` ago is elastic and
    /// smooth. Without it a layer at rest collapses: any restitution law with
    /// `e < 1` at small speeds — Bizon's included, under which a bouncing grain
    /// slows as `dv/dt ∝ -v^{3/4}` — stops in finite time through infinitely many
    /// collisions. With it a particle's dissipative collisions are at least `t_c`
    /// apart. The elastic ones are not capped by the rule but by the weight: at
    /// rest the plate's impulse carries it and the pair virial `Σ J n_z² σ` its
    /// moment `N m g (z̄ - R)`, so the rates per particle are `g/⟨J/m⟩` (plate) and
    /// `g (z̄ - R)/(σ ⟨(J/m) n_z²⟩)` (pairs). Grains stop dissipating once their
    /// flights under gravity are shorter than `t_c`, so impact speeds settle near
    /// `g t_c/2` and a resting layer makes `≈ (2(z̄ - R)/(σ⟨n_z²⟩) + 1)/t_c`
    /// collisions per particle per unit time — with `⟨n_z²⟩ ≈ 1/3`, 12/t_c for a
    /// 5σ layer. Grains that idle for `t_c` still dissipate at their next impact,
    /// cooling the layer further, so the rate keeps creeping up, late on by about
    /// 3/t_c per e-fold of time: measured on a still plate 13/t_c after 300 time
    /// units and 18/t_c after 1500 (`t_c = 10⁻²`), 24/t_c after 300 at Γ = 0.8
    /// (`t_c = 10⁻³`, `⟨n_z²⟩ = 0.29`). With `t_c = 10⁻⁴` the layer was still
    /// compacting after 150 time units, 10–17% of its collisions dissipative and
    /// about 0.5/t_c of them per particle per unit time. 0 switches it off.
    pub contact_time: f64,
    /// Normal impact speed (√(gσ)) below which a collision is elastic and
    /// smooth, whatever the time since the last; 0 switches it off. With the
    /// contact time alone a resting layer cools for ever, and its collision
    /// rate creeps up with it: a grain idle for `t_c` dissipates at its next
    /// impact however slow. With this floor an impact slower than `v` loses
    /// nothing (Bizon's law already tends to `e = 1` as the speed falls; the
    /// floor makes it exactly 1 below `v`, `e(0.05) = 0.968` for `e0 = 0.7`),
    /// so energy leaves a resting layer's micro-motion only through its rare
    /// faster impacts, and on a moving plate that loss balances what the plate
    /// feeds in: the rate becomes stationary. Measured at Γ = 0.8 (332 rough
    /// grains, depth 3σ, `t_c = 10⁻⁴`, `v = 0.05`): 1,241–1,248 collisions per
    /// particle per cycle in each 100-cycle window from cycle 100 to 900, where
    /// without the floor 20 cycles did not finish in two minutes. The floor
    /// sets the rate, not `t_c`: with `t_c = 10⁻²`, 888–939 per cycle at
    /// `v = 0.05` and 500–530 at `v = 0.1` (`tests/edmd_validation.rs`).
    /// Scene effect `rest` ([`crate::edmd::scene`]).
    pub elastic_below: f64,
}

fn param(key: &str, value: impl std::fmt::Display, allowed: &str) -> EdmdError {
    EdmdError::Param {
        key: key.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

fn check_law(key: &str, law: &Restitution) -> Result<(), EdmdError> {
    match *law {
        Restitution::Constant(e) => {
            if !(0.0..=1.0).contains(&e) {
                return Err(param(key, e, "0 ≤ e ≤ 1"));
            }
        }
        Restitution::Bizon { e0, v0 } => {
            if !(0.0..=1.0).contains(&e0) {
                return Err(param(&format!("{key}.e0"), e0, "0 ≤ e0 ≤ 1"));
            }
            if !(v0 > 0.0 && v0.is_finite()) {
                return Err(param(&format!("{key}.v0"), v0, "v0 > 0, finite"));
            }
        }
    }
    Ok(())
}

impl EdmdConfig {
    /// Check ranges and combinations; errors name the key, value and allowed range.
    pub fn validate(&self) -> Result<(), EdmdError> {
        for (k, &l) in self.size.iter().enumerate() {
            if !(l > 0.0 && l.is_finite()) {
                return Err(param(&format!("layer.box[{k}]"), l, "> 0, finite"));
            }
        }
        if !(self.gravity >= 0.0 && self.gravity.is_finite()) {
            return Err(param("gravity", self.gravity, "≥ 0, finite"));
        }
        check_law("restitution", &self.pair_restitution)?;
        check_law("wall_restitution", &self.wall_restitution)?;
        if let Some(f) = self.friction {
            if !(0.0..=10.0).contains(&f.mu) {
                return Err(param("effects.friction.mu", short(f.mu), "0 ≤ μ ≤ 10"));
            }
            if !(-1.0..=1.0).contains(&f.beta0) {
                return Err(param(
                    "effects.friction.beta0",
                    short(f.beta0),
                    "-1 ≤ β0 ≤ 1 (+1 perfectly rough)",
                ));
            }
        }
        if !(self.contact_time >= 0.0 && self.contact_time.is_finite()) {
            return Err(param("contact_time", self.contact_time, "t_c ≥ 0, finite"));
        }
        if !(self.elastic_below >= 0.0 && self.elastic_below.is_finite()) {
            return Err(param("elastic_below", self.elastic_below, "v ≥ 0, finite"));
        }
        if !(self.plate_tol > 0.0 && self.plate_tol < 1e-3) {
            return Err(param("plate_tol", self.plate_tol, "0 < tol < 1e-3"));
        }
        match self.vertical {
            Vertical::Periodic { height } => {
                if !(height > 0.0 && height.is_finite()) {
                    return Err(param("layer.height", height, "> 0, finite"));
                }
                if self.gravity != 0.0 {
                    return Err(param(
                        "gravity",
                        self.gravity,
                        "0 with a periodic vertical axis",
                    ));
                }
            }
            Vertical::Plate {
                amplitude,
                omega,
                lid,
                cell_top,
            } => {
                if !(amplitude >= 0.0 && amplitude.is_finite()) {
                    return Err(param("drive.amplitude", amplitude, "A ≥ 0, finite"));
                }
                if !(omega >= 0.0 && omega.is_finite()) {
                    return Err(param("drive.omega", omega, "ω ≥ 0, finite"));
                }
                if self.gravity <= 0.0 {
                    return Err(param("gravity", self.gravity, "> 0 above a plate"));
                }
                if !(cell_top > 0.0 && cell_top.is_finite()) {
                    return Err(param("layer.cell_top", cell_top, "> 0, finite"));
                }
                if let Some(h) = lid {
                    if !(h > amplitude && h.is_finite()) {
                        return Err(param(
                            "layer.lid",
                            h,
                            "a finite height above the plate's highest point",
                        ));
                    }
                }
                if let Restitution::Constant(e) = self.wall_restitution {
                    if e > 0.0 && e < 1.0 {
                        return Err(param(
                            "wall_restitution",
                            e,
                            "1, 0 (completely inelastic, one particle), or the Bizon law: a \
                             constant 0 < e < 1 against a plate under gravity ends in \
                             inelastic collapse (infinitely many bounces in finite time)",
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
