//! Parameters of the stochastic Swift–Hohenberg model and their validation:
//! the equation ([`ShParams`], checked by [`ShParams::coefficients`]) and the
//! numerics ([`Numerics`]). The command line fills the same structs a scene
//! does (they derive `clap::Args`).

use serde::{Deserialize, Serialize};

use super::SolverError;
use crate::error::{ParamError, require, require_within};

/// Largest magnitude of `k0`, `g2`, `g3`, `gs` and the noise strength `F`.
pub const MAX_COEFFICIENT: f64 = 100.0;

/// The name of a [`Form`], as a scene's `params.form` and the command line's
/// `--form` spell it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum FormName {
    /// [`Form::Standard`].
    #[default]
    Standard,
    /// [`Form::Goldman`].
    Goldman,
}

/// Which way the linear operator and the noise are written.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Form {
    /// `∂t ψ = εψ − (∇² + k0²)²ψ + N(ψ) + η`, `<ηη> = 2F δδ`.
    #[default]
    Standard,
    /// Goldman, Swift & Swinney (2004):
    /// `τ0 ∂t ψ = [ε − ξ0²(∇² + k0²)²/(4k0²)]ψ + N(ψ) + η`, `<ηη> = 2Fτ0 δδ`.
    Goldman {
        /// Coherence length ξ0 (> 0).
        xi0: f64,
        /// Relaxation time τ0 (> 0).
        tau0: f64,
    },
}

/// Physical parameters. The nonlinearity is
/// `N(ψ) = g2 ψ² − g3 ψ³ + gs ∇·(|∇ψ|²∇ψ)`. As command-line flags
/// (`--epsilon`, `--noise`, …) the form is always the standard one.
#[derive(Debug, Clone, Copy, PartialEq, clap::Args)]
pub struct ShParams {
    /// Distance from onset ε.
    #[arg(long, allow_hyphen_values = true)]
    pub epsilon: f64,
    /// Critical wavenumber k0 (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub k0: f64,
    /// Quadratic coefficient g2 (favours hexagons).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub g2: f64,
    /// Cubic coefficient g3 (≥ 0; alone it gives stripes).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub g3: f64,
    /// Coefficient gs (≥ 0) of the square-selecting term `∇·(|∇ψ|²∇ψ)`.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub gs: f64,
    /// Noise strength F (≥ 0) of `<ηη> = 2F δδ`.
    #[arg(long, allow_negative_numbers = true)]
    pub noise: f64,
    /// Standard or Goldman form.
    #[arg(skip)]
    pub form: Form,
}

impl ShParams {
    /// Standard form with `k0 = 1`, `g3 = 1`, no quadratic term, no square term, no noise.
    pub fn standard(epsilon: f64) -> Self {
        Self {
            epsilon,
            k0: 1.0,
            g2: 0.0,
            g3: 1.0,
            gs: 0.0,
            noise: 0.0,
            form: Form::Standard,
        }
    }

    /// Checks every value and returns the coefficients of the equation the solver integrates.
    pub fn coefficients(&self) -> Result<Coefficients, SolverError> {
        // The equation is an expansion about onset in units where its
        // coefficients are of order one: ε is a small distance from onset, the
        // others are bounded well past any use of the model.
        require_within(
            "epsilon",
            self.epsilon,
            -1.0,
            1.0,
            " (the distance from onset of an expansion about onset; it holds for |epsilon| << 1)",
        )?;
        let coefficient = " (a coefficient of order one)";
        check(
            "k0",
            self.k0,
            "0 < k0 <= 100",
            self.k0 > 0.0 && self.k0 <= MAX_COEFFICIENT,
        )?;
        require_within(
            "g2",
            self.g2,
            -MAX_COEFFICIENT,
            MAX_COEFFICIENT,
            coefficient,
        )?;
        require_within("g3", self.g3, 0.0, MAX_COEFFICIENT, coefficient)?;
        require_within("gs", self.gs, 0.0, MAX_COEFFICIENT, coefficient)?;
        require_within("noise", self.noise, 0.0, MAX_COEFFICIENT, coefficient)?;
        let (c, inv_tau) = match self.form {
            Form::Standard => (1.0, 1.0),
            Form::Goldman { xi0, tau0 } => {
                check("xi0", xi0, "0 < xi0 <= 1000", xi0 > 0.0 && xi0 <= 1000.0)?;
                check(
                    "tau0",
                    tau0,
                    "0 < tau0 <= 1000",
                    tau0 > 0.0 && tau0 <= 1000.0,
                )?;
                (xi0 * xi0 / (4.0 * self.k0 * self.k0 * tau0), 1.0 / tau0)
            }
        };
        if self.g2 != 0.0 && self.g3 == 0.0 && self.gs == 0.0 {
            return Err(ParamError::Inconsistent(
                "g2 != 0 needs g3 > 0 or gs > 0: a quadratic term alone does not saturate".into(),
            )
            .into());
        }
        Ok(Coefficients {
            r: self.epsilon * inv_tau,
            c,
            k0: self.k0,
            g2: self.g2 * inv_tau,
            g3: self.g3 * inv_tau,
            gs: self.gs * inv_tau,
            d: self.noise * inv_tau,
        })
    }

    /// Linear structure factor `S(k) = F / [−ε + ξ0²(k² − k0²)²/(4k0²)]`
    /// (`ξ0 = 2k0` in the standard form). Meaningful for ε < 0.
    pub fn linear_structure_factor(&self, k: f64) -> f64 {
        let q = k * k - self.k0 * self.k0;
        let c = match self.form {
            Form::Standard => 1.0,
            Form::Goldman { xi0, .. } => xi0 * xi0 / (4.0 * self.k0 * self.k0),
        };
        self.noise / (-self.epsilon + c * q * q)
    }
}

/// [`require`] with the error lifted into [`SolverError`].
fn check(key: &str, value: f64, allowed: &str, ok: bool) -> Result<(), SolverError> {
    Ok(require(key, value, allowed, ok)?)
}

/// The equation in the solver's own form:
/// `∂t ψ = rψ − c(∇² + k0²)²ψ + g2ψ² − g3ψ³ + gs∇·(|∇ψ|²∇ψ) + η`, `<ηη> = 2d δδ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Linear growth at k = k0.
    pub r: f64,
    /// Curvature of the growth rate around k0.
    pub c: f64,
    /// Critical wavenumber.
    pub k0: f64,
    /// Quadratic coefficient.
    pub g2: f64,
    /// Cubic coefficient.
    pub g3: f64,
    /// Square-selecting gradient coefficient.
    pub gs: f64,
    /// Noise intensity.
    pub d: f64,
}

impl Coefficients {
    /// Linear growth rate `L(k) = r − c(k² − k0²)²` at `k² = k2`.
    pub fn growth_rate(&self, k2: f64) -> f64 {
        let q = k2 - self.k0 * self.k0;
        self.r - self.c * q * q
    }

    /// True when every nonlinear coefficient vanishes.
    pub fn is_linear(&self) -> bool {
        self.g2 == 0.0 && self.g3 == 0.0 && self.gs == 0.0
    }
}

/// Exponential time-differencing scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// Exponential Euler, first order.
    Etd1,
    /// Cox–Matthews ETDRK2, second order.
    #[default]
    Etdrk2,
    /// Cox–Matthews ETDRK4, fourth order.
    Etdrk4,
}

impl Scheme {
    /// All schemes, lowest order first.
    pub const ALL: [Scheme; 3] = [Scheme::Etd1, Scheme::Etdrk2, Scheme::Etdrk4];

    /// Name as used in scenes and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Etd1 => "etd1",
            Scheme::Etdrk2 => "etdrk2",
            Scheme::Etdrk4 => "etdrk4",
        }
    }

    /// Formal order of accuracy for the deterministic equation.
    pub fn order(self) -> u32 {
        match self {
            Scheme::Etd1 => 1,
            Scheme::Etdrk2 => 2,
            Scheme::Etdrk4 => 4,
        }
    }
}

/// Numerical knobs: time step, scheme, dealiasing.
#[derive(Debug, Clone, Copy, PartialEq, clap::Args)]
pub struct Numerics {
    /// Time step (> 0; the linear part and the noise are exact for any dt).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub dt: f64,
    /// Time-stepping scheme.
    #[arg(long, value_enum, default_value_t = Scheme::Etdrk2)]
    pub scheme: Scheme,
    /// Apply the 2/3 rule to the nonlinear term.
    #[arg(long)]
    pub dealias: bool,
}

impl Numerics {
    /// Checks the time step.
    pub fn validate(&self) -> Result<(), SolverError> {
        check(
            "dt",
            self.dt,
            "0 < dt <= 100",
            self.dt > 0.0 && self.dt <= 100.0,
        )
    }
}
