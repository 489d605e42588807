//! Parameters of the lattice, the bath, the friction mapping and the run (its
//! steps and what it records), each validated by one function.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, require, require_memory};

/// Largest lattice side accepted (memory and time stay sane below it).
pub const MAX_N: usize = 1024;

/// Sinusoidal modulation of all spring constants, `K → K (1 + ε sin(2π f_mod t))`: the
/// analogue of modulating the drive at the lattice frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table like { amplitude = 0.1, frequency = 0.2 }"
)]
pub struct Modulation {
    /// Relative amplitude ε, `0 ≤ ε < 1`.
    pub amplitude: f64,
    /// Modulation frequency `f_mod` (cycles per unit time), `> 0`.
    pub frequency: f64,
}

/// Mechanical parameters of the lattice, validated by [`LatticeParams::validate`].
///
/// A scene fills them from `[lattice]` and `[effects]`; the command line
/// (`shaken lattice dispersion`) fills the spring constants, the mass and the
/// lattice constant through the same struct, its lattice the smallest (the
/// analytic branches do not depend on its size) and harmonic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(deny_unknown_fields)]
pub struct LatticeParams {
    /// Side in sites (`n × n` sites, periodic), `2 ≤ n ≤ 1024`.
    #[arg(skip = 2_usize)]
    pub n: usize,
    /// Nearest-neighbour spring constant K1 (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub k1: f64,
    /// Next-nearest (diagonal) spring constant K2 (>= 0; 0 leaves the transverse
    /// branch along an axis soft: no shear rigidity).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub k2: f64,
    /// Oscillon mass m (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub m: f64,
    /// Lattice constant a (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub a: f64,
    /// Quartic bond coefficient β (bond energy `K s²/2 + β s⁴/4`); `None` is harmonic.
    #[arg(skip)]
    pub beta: Option<f64>,
    /// Spring modulation; `None` keeps the springs constant.
    #[arg(skip)]
    pub modulation: Option<Modulation>,
}

/// Langevin bath: damping rate γ and fluctuation level T (energy units, `k_B = 1`).
/// The noise variance rate `2 m γ T` is tied to γ by fluctuation–dissipation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Langevin {
    /// Damping rate γ `≥ 0` (1/time).
    pub gamma: f64,
    /// Fluctuation level `T ≥ 0`.
    pub temperature: f64,
}

/// The reduced analogue of grain friction μ (see the module docs of
/// [`crate::lattice`]): the Langevin bath as a function of μ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum FrictionMap {
    /// `γ(μ) = gamma_floor + gamma_per_mu · μ` at a fixed noise variance rate
    /// `q`, so the fluctuation level is `T(μ) = q / (2 m γ(μ))`: friction
    /// damps the peaks, the collisions that make the noise do not depend on it.
    Linear {
        /// Damping left at μ = 0 (inelastic collisions), `> 0`.
        gamma_floor: f64,
        /// Damping added per unit μ, `≥ 0`.
        gamma_per_mu: f64,
        /// Noise variance rate `q = 2 m γ T`, `> 0`.
        noise: f64,
    },
    /// Baths measured at friction values `mu` (strictly increasing): damping
    /// `gamma` and temperature `temperature` at each. Between two of them
    /// `ln γ` and `ln T` are linear in μ, and outside the range they continue
    /// the nearest segment's line (so both stay positive); one value is a
    /// bath that does not depend on μ.
    Measured {
        /// Friction values.
        mu: Vec<f64>,
        /// Damping rate at each.
        gamma: Vec<f64>,
        /// Temperature at each.
        temperature: Vec<f64>,
    },
}

/// Most friction values a measured map holds.
pub const MAX_MEASURED: usize = 64;

impl FrictionMap {
    /// The Langevin bath this map gives at friction `mu`.
    pub fn bath(&self, mu: f64, m: f64) -> Langevin {
        match self {
            Self::Linear {
                gamma_floor,
                gamma_per_mu,
                noise,
            } => {
                let gamma = gamma_floor + gamma_per_mu * mu;
                Langevin {
                    gamma,
                    temperature: noise / (2.0 * m * gamma),
                }
            }
            Self::Measured {
                mu: at,
                gamma,
                temperature,
            } => {
                if at.len() < 2 {
                    return Langevin {
                        gamma: gamma[0],
                        temperature: temperature[0],
                    };
                }
                // The segment that holds `mu`, or the nearest one.
                let i = at[1..at.len() - 1].partition_point(|&x| x < mu);
                let w = (mu - at[i]) / (at[i + 1] - at[i]);
                let log_lerp = |y: &[f64]| (y[i].ln() + w * (y[i + 1].ln() - y[i].ln())).exp();
                Langevin {
                    gamma: log_lerp(gamma),
                    temperature: log_lerp(temperature),
                }
            }
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            Self::Linear {
                gamma_floor,
                gamma_per_mu,
                noise,
            } => {
                positive("friction.gamma_floor", *gamma_floor)?;
                non_negative("friction.gamma_per_mu", *gamma_per_mu)?;
                positive("friction.noise", *noise)
            }
            Self::Measured {
                mu,
                gamma,
                temperature,
            } => {
                if mu.is_empty() || mu.len() > MAX_MEASURED {
                    return Err(ParamError::Inconsistent(format!(
                        "a measured friction map needs 1 to {MAX_MEASURED} friction values, has {}",
                        mu.len()
                    )));
                }
                if gamma.len() != mu.len() || temperature.len() != mu.len() {
                    return Err(ParamError::Inconsistent(format!(
                        "a measured friction map needs one `gamma` and one `temperature` per \
                         friction value: {} values of `mu`, {} of `gamma`, {} of `temperature`",
                        mu.len(),
                        gamma.len(),
                        temperature.len()
                    )));
                }
                for &m in mu {
                    require("friction.mu", m, "0 <= mu <= 2", (0.0..=2.0).contains(&m))?;
                }
                if mu.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(ParamError::Inconsistent(format!(
                        "the friction values of a measured map must increase strictly, got {mu:?}"
                    )));
                }
                for &g in gamma {
                    positive("friction.gamma", g)?;
                }
                for &t in temperature {
                    positive("friction.temperature", t)?;
                }
                Ok(())
            }
        }
    }

    /// One line for reports and provenance.
    pub fn describe(&self) -> String {
        match self {
            Self::Linear {
                gamma_floor,
                gamma_per_mu,
                noise,
            } => format!("γ(μ) = {gamma_floor} + {gamma_per_mu} μ, noise {noise:.4e}"),
            Self::Measured {
                mu,
                gamma,
                temperature,
            } => {
                let points: Vec<String> = mu
                    .iter()
                    .zip(gamma)
                    .zip(temperature)
                    .map(|((m, g), t)| format!("μ {m}: γ {g:.4}, T {t:.4e}"))
                    .collect();
                format!(
                    "measured baths ({}), ln γ and ln T linear in μ",
                    points.join("; ")
                )
            }
        }
    }
}

/// Largest value of any dimensional lattice parameter (length, mass, spring
/// constant, rate, temperature): the model's units are chosen so that the
/// lattice constant, the mass and `f_BZ` are of order one.
pub const MAX_SCALE: f64 = 1e6;

fn positive(key: &str, value: f64) -> Result<(), ParamError> {
    require(
        key,
        value,
        "> 0, at most 1e6",
        value > 0.0 && value <= MAX_SCALE,
    )
}

/// Checks `0 <= value <= 1e6` ([`MAX_SCALE`]).
pub(crate) fn non_negative(key: &str, value: f64) -> Result<(), ParamError> {
    require(
        key,
        value,
        ">= 0, at most 1e6",
        (0.0..=MAX_SCALE).contains(&value),
    )
}

impl LatticeParams {
    /// Check every field; the error names the key, the value and what is allowed.
    pub fn validate(&self) -> Result<(), ParamError> {
        require(
            "lattice.n",
            self.n as f64,
            "an integer 2..=1024",
            (2..=MAX_N).contains(&self.n),
        )?;
        positive("lattice.a", self.a)?;
        positive("lattice.m", self.m)?;
        positive("lattice.k1", self.k1)?;
        non_negative("lattice.k2", self.k2)?;
        if let Some(beta) = self.beta {
            non_negative("anharmonic.beta", beta)?;
        }
        if let Some(m) = self.modulation {
            require(
                "modulation.amplitude",
                m.amplitude,
                "0 <= amplitude < 1",
                (0.0..1.0).contains(&m.amplitude),
            )?;
            positive("modulation.frequency", m.frequency)?;
        }
        Ok(())
    }

    /// Zone-edge frequency of the transverse \[11\] branch, `f_BZ = sqrt(K1/m)/π`.
    pub fn f_bz(&self) -> f64 {
        (self.k1 / self.m).sqrt() / std::f64::consts::PI
    }

    /// Largest angular frequency of the harmonic lattice, `2 sqrt((K1+K2)/m)` at the
    /// X point (stability of explicit steps needs `ω_max dt < 2`).
    pub fn omega_max(&self) -> f64 {
        2.0 * ((self.k1 + self.k2) / self.m).sqrt()
    }
}

impl Langevin {
    /// Check both fields.
    pub fn validate(&self) -> Result<(), ParamError> {
        non_negative("langevin.gamma", self.gamma)?;
        non_negative("langevin.temperature", self.temperature)
    }
}

/// How to run the lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Time step `dt > 0` with `ω_max dt < 2`.
    pub dt: f64,
    /// Time spent equilibrating before recording (`≥ 0`).
    pub equilibrate: f64,
    /// Time recorded after equilibration (`> 0`).
    pub duration: f64,
    /// Steps between recorded frames (`≥ 1`).
    pub sample_every: usize,
    /// Seed of the random streams.
    pub seed: u64,
}

/// The unit a scene's times are in, when it names one (`run.time_unit`).
///
/// The model computes in whatever unit `dt`, the durations and the
/// modulation frequency are given in; the unit only names that unit on the
/// figures and in the CSV headers (`t (s)`, `f (Hz)`). Without it they say
/// "the scene's time unit" and "cycles per time unit".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimeUnit {
    /// Seconds: frequencies in Hz.
    #[serde(rename = "s")]
    Seconds,
    /// Milliseconds: frequencies in kHz.
    #[serde(rename = "ms")]
    Milliseconds,
}

impl TimeUnit {
    /// The label of a time axis in `unit`.
    pub fn time_label(unit: Option<Self>) -> &'static str {
        match unit {
            Some(Self::Seconds) => "t (s)",
            Some(Self::Milliseconds) => "t (ms)",
            None => "t (the scene's time unit)",
        }
    }

    /// The label of a frequency axis in cycles per `unit`.
    pub fn frequency_label(unit: Option<Self>) -> &'static str {
        match unit {
            Some(Self::Seconds) => "f (Hz)",
            Some(Self::Milliseconds) => "f (kHz)",
            None => "f (cycles per time unit)",
        }
    }

    /// The unit and its frequencies, for a CSV header: `s (frequencies in Hz)`.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Seconds => "s (t in s, frequencies in Hz)",
            Self::Milliseconds => "ms (t in ms, frequencies in kHz)",
        }
    }
}

/// What to record (a scene's `[observe]` table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Record {
    /// Space–time spectrum along \[10\] and \[11\] and its branch peaks.
    pub dispersion: bool,
    /// Defect count and Bragg/ring intensities each frame.
    pub structure: bool,
    /// Absolute positions of every site each frame (peak tracks).
    pub tracks: bool,
}

impl RunSpec {
    /// Check the fields against the lattice they will drive.
    pub fn validate(&self, p: &LatticeParams) -> Result<(), ParamError> {
        let limit = 2.0 / p.omega_max();
        require(
            "run.dt",
            self.dt,
            &format!("0 < dt < 2/omega_max = {limit:.4}"),
            self.dt > 0.0 && self.dt < limit,
        )?;
        require(
            "run.equilibrate",
            self.equilibrate,
            ">= 0 and at most 1e8 steps",
            self.equilibrate >= 0.0 && self.equilibrate / self.dt <= 1e8,
        )?;
        require(
            "run.duration",
            self.duration,
            "> 0 and at most 1e8 steps",
            self.duration > 0.0 && self.duration / self.dt <= 1e8,
        )?;
        require(
            "run.sample_every",
            self.sample_every as f64,
            "an integer from 1 to the run's steps",
            self.sample_every >= 1
                && self.sample_every as f64 <= (self.duration / self.dt).max(1.0),
        )
    }

    /// What a run of `p` recording `record` will hold, in bytes: the lattice's
    /// state, and per frame its summary, the positions of every site and their
    /// rows in the peaks CSV (tracks), and the probed modes (dispersion).
    pub fn memory_bytes(&self, p: &LatticeParams, record: Record) -> f64 {
        let sites = (p.n * p.n) as f64;
        let frames = ((self.duration / self.dt).round().max(1.0) / self.sample_every as f64).ceil();
        let mut per_frame = 200.0;
        if record.tracks {
            per_frame += sites * (16.0 + 2.0 * 60.0);
        }
        if record.dispersion {
            per_frame += 8.0 * p.n as f64 * 16.0;
        }
        sites * 100.0 + frames * per_frame
    }

    /// Refuses a run whose [`RunSpec::memory_bytes`] is above the limit.
    pub fn check_memory(&self, p: &LatticeParams, record: Record) -> Result<(), ParamError> {
        require_memory(
            &format!(
                "a {n} x {n} lattice run recording {} frames",
                ((self.duration / self.dt).round().max(1.0) / self.sample_every as f64).ceil(),
                n = p.n
            ),
            self.memory_bytes(p, record),
            "sample less often (run.sample_every), run shorter, or use a smaller lattice",
        )
    }
}
