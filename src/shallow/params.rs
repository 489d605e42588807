//! Parameters of the shallow-layer model ([`ShallowParams`]) and the
//! accuracy knobs of its direct simulation ([`Numerics`]), each checked by
//! its own `validate`.

use crate::error::{ParamError, require, require_count};
use serde::Deserialize;

/// Parameters of the model, see the module docs. A scene's `[params]` table
/// and the command line's flags (`--lateral`, …) fill the closure; Γ and f*
/// come from a scene's `[drive]` and from each command's own flags.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, clap::Args)]
#[serde(deny_unknown_fields, default)]
pub struct ShallowParams {
    /// Plate acceleration Γ, 1 < Γ ≤ 8.
    #[serde(skip)]
    #[arg(skip = 3.0)]
    pub gamma: f64,
    /// Dimensionless frequency f* = f sqrt(h₀/g) > 0.
    #[serde(skip)]
    #[arg(skip = 0.44)]
    pub f_star: f64,
    /// Grain friction μ, 0 ≤ μ ≤ 10 (0: smooth grains): Coulomb friction at
    /// the base on the plate and the earth-pressure coefficient of the kick.
    /// A scene sets it as the effect `friction = { mu = … }` (absent: 0).
    #[serde(skip)]
    #[arg(long = "mu", default_value_t = 0.5, allow_negative_numbers = true)]
    pub mu: f64,
    /// Prefactor K̂ ≥ 0 of the kick's earth-pressure coefficient K = K̂ K_SH(μ)
    /// (calibrated on the wavelength of Figure-1 case b).
    #[arg(long, default_value_t = 0.61)]
    pub lateral: f64,
    /// Viscosity coefficient ν̂ > 0: ν = ν̂ w h₀ (calibrated on the
    /// frictionless EDMD onset).
    #[arg(long, default_value_t = 0.119)]
    pub viscosity: f64,
    /// Granular temperature coefficient θ̂ ≥ 0: pressure c² h with c² = θ̂ w².
    #[arg(long, default_value_t = 0.02)]
    pub temperature: f64,
    /// Slip speed of the regularised Coulomb friction in units of the
    /// granular sound speed c, 0 < ŝ ≤ 100 (calibrated on the frictional
    /// EDMD onset).
    #[arg(long, default_value_t = 1.57)]
    pub slip: f64,
    /// Fraction r ∈ [0, 1] of the horizontal velocity kept through an impact.
    #[arg(long, default_value_t = 0.0)]
    pub impact_memory: f64,
}

impl Default for ShallowParams {
    fn default() -> Self {
        ShallowParams {
            gamma: 3.0,
            f_star: 0.44,
            mu: 0.5,
            lateral: 0.61,
            viscosity: 0.119,
            impact_memory: 0.0,
            slip: 1.57,
            temperature: 0.02,
        }
    }
}

impl ShallowParams {
    /// Check every parameter against its allowed range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let check = require;
        check(
            "gamma",
            self.gamma,
            "1 < gamma <= 8 (at gamma <= 1 the layer never leaves the plate)",
            self.gamma > 1.0 && self.gamma <= 8.0,
        )?;
        check(
            "f_star",
            self.f_star,
            "0 < f_star <= 10",
            self.f_star > 0.0 && self.f_star <= 10.0,
        )?;
        check(
            "lateral",
            self.lateral,
            "0 <= lateral <= 100",
            (0.0..=100.0).contains(&self.lateral),
        )?;
        check(
            "viscosity",
            self.viscosity,
            "0 < viscosity <= 100",
            self.viscosity > 0.0 && self.viscosity <= 100.0,
        )?;
        check(
            "impact_memory",
            self.impact_memory,
            "0 <= impact_memory <= 1",
            (0.0..=1.0).contains(&self.impact_memory),
        )?;
        check_mu(self.mu, "mu")?;
        check(
            "slip",
            self.slip,
            "0 < slip <= 100",
            self.slip > 0.0 && self.slip <= 100.0,
        )?;
        check(
            "temperature",
            self.temperature,
            "0 <= temperature <= 10",
            (0.0..=10.0).contains(&self.temperature),
        )?;
        if self.mu > 0.0 && self.temperature == 0.0 {
            return Err(ParamError::Inconsistent(format!(
                "mu = {} needs temperature > 0: the Coulomb friction is regularised below the \
                 slip speed slip * c, and c^2 = temperature * w^2 is zero",
                self.mu
            )));
        }
        Ok(())
    }

    /// Earth-pressure coefficient of the landing kick, K = K̂ K_SH(μ)
    /// ([`earth_pressure`]).
    pub fn kick_coefficient(&self) -> f64 {
        self.lateral * earth_pressure(self.mu)
    }
}

/// Checks the grain friction μ (finite, 0 ≤ μ ≤ 10), naming it `key` in
/// the error (`mu` on the command line, `effects.friction.mu` in a scene).
pub fn check_mu(mu: f64, key: &str) -> Result<(), ParamError> {
    require(
        key,
        mu,
        "0 <= mu <= 10 (grain friction; 0 for smooth grains)",
        (0.0..=10.0).contains(&mu),
    )
}

/// Savage–Hutter earth-pressure coefficient for a bed friction angle equal to
/// the internal one, tan δ = tan φ = μ: `K = 2 sec²φ − 1 = 1 + 2μ²` (the
/// active and passive values coincide there). K = 1 at μ = 0, the liquid value.
pub fn earth_pressure(mu: f64) -> f64 {
    1.0 + 2.0 * mu * mu
}

/// Accuracy knobs of the direct simulation (a scene's `[accuracy]`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Courant number of the transport (0 < cfl ≤ 0.5).
    pub cfl: f64,
    /// Smallest number of time steps per drive cycle (bounds dt when the flow is slow).
    pub min_steps: usize,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            cfl: 0.4,
            min_steps: 200,
        }
    }
}

impl Numerics {
    /// Checks the knobs.
    pub fn validate(&self) -> Result<(), ParamError> {
        require(
            "cfl",
            self.cfl,
            "0 < cfl <= 0.5",
            self.cfl > 0.0 && self.cfl <= 0.5,
        )?;
        require_count(
            "min_steps",
            self.min_steps as u64,
            10,
            1_000_000,
            " steps per cycle",
        )
    }
}
