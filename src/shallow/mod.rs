//! Shallow-water-like model of the vibrated layer.
//!
//! A depth-averaged description in the spirit of Eggers & Riecke (PRE 59, 4476,
//! 1999): the layer is a thin sheet of thickness `h(x, y, t)` carrying a
//! horizontal velocity `u(x, y, t)`; its vertical motion is that of the
//! completely inelastic ball (Mehta & Luck, PRL 65, 393, 1990), and it is
//! driven horizontally only through its impacts on the plate.
//!
//! # Units
//!
//! Lengths in the rest depth h₀, times in drive periods 1/f, so that
//! `g = 1/f*²` (f* = f sqrt(h₀/g)), velocities in h₀ f. Wavenumbers k are in 1/h₀.
//!
//! # Equations
//!
//! Vertically the layer follows the attractor of the completely inelastic ball
//! at Γ ([`crate::ball`]): on the period-1 orbit it leaves the plate at the
//! phase φ_T with sin 2πφ_T = 1/Γ, flies for T_f periods, lands with the impact
//! speed w relative to the plate and rides the plate for T_c = 1 − T_f until the
//! next take-off (above Γ = sqrt(1 + π²) it leaves again at once, T_c = 0; above
//! Γ ≈ 3.72 the orbit has period 2, and so on). The horizontal fields obey, in
//! every phase,
//!
//! ```text
//! ∂t h + ∇·(h u) = 0
//! ∂t u + (u·∇) u = −c² ∇h / h − γ χ_contact(t) u + ν ∇²u,     c² = θ̂ w̄²,  ν = ν̂ w̄ h₀
//! ```
//!
//! (w̄ the mean impact speed of the orbit) and at each landing the velocity jumps,
//!
//! ```text
//! u⁺ = r u⁻ − K w G / sqrt(1 + |G|²),   G = ∇ 𝒯[h − ⟨h⟩],   𝒯 = tanh(|k| h₀)/(|k| h₀)
//! ```
//!
//! (𝒯 a Fourier multiplier). Mass enters only through the flux term, so it is
//! conserved exactly (to round-off in the finite-volume scheme, [`scheme`]).
//!
//! # Derivation and assumptions
//!
//! * **Flight.** In free fall the effective gravity in the layer's frame is
//!   zero, so there is no hydrostatic pressure. What remains is the pressure of
//!   the fluidised layer as a granular gas, depth-integrated and isothermal:
//!   P = h T, with a granular temperature T = c² set by the energy the impacts
//!   inject, T = θ̂ w̄². The dilated layer also exchanges momentum by collisions:
//!   a viscosity ν = ν̂ w̄ h₀, the kinetic estimate (fluctuation speed ×
//!   free path) with the fluctuation speed ∝ w̄ and the free path ∝ h₀, the
//!   only length of a thin layer. These are the only forces in flight.
//! * **Impact.** When the dense layer meets the plate its base is arrested in
//!   a time short against the flight. Pressure-impulse theory (Cooker &
//!   Peregrine, J. Fluid Mech. 297, 193, 1995) gives for an incompressible layer
//!   stopped from below an impulse Π with ∇²Π = 0 inside, Π = 0 on the free
//!   surface and ∂zΠ = ρw at the base; the flat layer has Π = ρw(h − z). For a
//!   surface h₀(1 + a cos kx) the correction is Π₁ = ρ w a h₀ cosh(kz)/cosh(kh₀) cos kx,
//!   and the depth-averaged horizontal velocity change −⟨∂xΠ⟩/ρ is
//!   `w a h₀ tanh(k h₀) sin kx = −w ∂x 𝒯h`: thickness gradients turn the vertical
//!   momentum of the landing into horizontal momentum, pushing material from
//!   thick to thin places, with the finite-depth factor tanh(kh₀)/(kh₀) that
//!   the long-wave limit (𝒯 = 1) lacks. A granular packing redirects only a part of
//!   the vertical stress sideways; the factor K plays the role of the lateral
//!   stress coefficient of Savage–Hutter theory (K = 1: the liquid value). In
//!   the nonlinear model the operator acts on h − ⟨h⟩ with the mean depth in 𝒯
//!   (small-slope closure), and the kick is bounded: no more than K w of sideways
//!   speed can come out of a landing at speed w, reached for slopes ≫ 1 where the
//!   small-slope theory fails anyway; G/sqrt(1 + |G|²) is the simplest smooth
//!   interpolation (this bound is what saturates the pattern; without it the
//!   kicked layer collapses into ever taller spikes). The same impact stops the
//!   layer's earlier horizontal motion by friction with the plate: `u ← r u`
//!   ("strong damping"; r = 0 stops it completely, a linear stand-in for Coulomb
//!   sticking, whose friction impulse μw exceeds the small pre-impact velocities
//!   of linear theory).
//! * **Contact.** Between landing and take-off the compacted layer rests on
//!   the plate. A packing whose surface slopes stay below the angle of repose does
//!   not slump, so the hydrostatic pressure of the effective gravity is left out
//!   (no gravity-wave term; with it, the weakly damped shallow-water waves on
//!   the plate are parametrically excited near Γ = 1, which granular layers do
//!   not show); the velocity received at impact decays by basal friction at the
//!   rate γ (per period) and by the viscosity ν.
//!
//! # The f/2 instability
//!
//! Linearising about h = 1, u = 0 ([`linear`]), a mode a cos kx is kicked to
//! the velocity K w tanh(k) a, carries material from crests to troughs while the
//! velocity decays, and is then stopped at the next landing. For r = 0 and
//! c² = 0 the Floquet multiplier over one cycle of the period-1 orbit is
//!
//! ```text
//! μ(k) = 1 − K w k tanh(k) [ D_c + e^{−(γ+νk²) T_c} D_f ],
//! D_c = (1 − e^{−(γ+νk²) T_c})/(γ + νk²),   D_f = (1 − e^{−νk² T_f})/(νk²).
//! ```
//!
//! Overshoot (μ < −1) inverts the pattern every cycle: a standing wave at f/2,
//! excited by kicks rather than by resonance of a free wave. The factor k tanh k
//! favours short waves, the viscous travel D favours long ones; their balance
//! selects λ ∝ sqrt(ν T) ∝ 1/f* at fixed Γ when λ ≫ h₀. The pressure c² h adds
//! free waves of speed c between kicks and smooths short waves further.
//!
//! # What is not from the literature, and the free parameters
//!
//! The text of Eggers & Riecke was not available here; only its summary (the
//! seed review and REFERENCES.md §6: flight with little dissipation, impact that
//! converts vertical into horizontal momentum through thickness gradients, strong
//! damping, agreement of the dispersion relation with experiment). Everything
//! specific above is this module's own closure: the pressure-impulse kick with
//! its tanh factor and its bound, the isothermal granular pressure, the
//! viscosity scaling, the neglect of hydrostatic pressure on the plate and the
//! linear drags. The free parameters and their defaults:
//!
//! | key | symbol | default | role |
//! |---|---|---|---|
//! | `lateral` | K | 1.0 | fraction of the landing impulse turned sideways |
//! | `viscosity` | ν̂ | 0.1 | viscosity ν = ν̂ w̄ h₀ |
//! | `temperature` | θ̂ | 0.02 | granular temperature c² = θ̂ w̄² |
//! | `friction` | γ | 2.0 | basal friction rate on the plate, per period |
//! | `impact_memory` | r | 0.0 | horizontal velocity kept through an impact |
//!
//! They were chosen by a coarse scan (K ∈ {1, 1.5, 2}, ν̂ ∈ {0.1, 0.15, 0.2,
//! 0.25}, θ̂ ∈ {0.02, 0.05, 0.1}, γ ∈ {1, 2}, r = 0) of the rms of ln(λ/λ_US) for
//! the most unstable λ at Γ = 3 over f* = 0.2, 0.3, …, 0.8, against
//! λ_US/h = 1 + 1.1 f*^−1.32 (Umbanhowar & Swinney, Physica A 288, 344, 2000).
//! The best settings (rms ≈ 0.08) share ν̂ = 0.1, θ̂ = 0.02; among them K = 1,
//! the liquid value, and γ = 2 put the onset at f* = 0.44 at Γc ≈ 1.82, near
//! the frictionless onset Γ ≈ 1.9 (Moon et al., PRE 69, 031301, 2004). With
//! friction the measured onset is ≈ 2.5; the model has no grain friction.
//!
//! # Known limitations
//!
//! * The onset Γc(f*) rises with f* but the critical wavelength depends only
//!   weakly on f*: the f*-dependence of λ comes from above onset (see
//!   `shaken shallow wavelength`), where the fastest mode is selected.
//! * No Coulomb nonlinearity, no dependence of the flight on the local
//!   thickness, no feedback of h on the vertical motion, one granular
//!   temperature for the whole orbit.
//! * Neutral-curve scans stop at Γ = 3.7, below the ball's period doubling;
//!   direct simulation and single multipliers work on any periodic attractor.
//! * At Γ = 3 the fastest mode follows the law for 0.15 ≲ f* ≲ 0.8. Above
//!   f* ≈ 0.85 Γ = 3 is below onset (Γc grows with f*); below f* ≈ 0.1 the
//!   granular sound speed (∝ w ∝ f*⁻²) makes the multipliers of long waves
//!   complex and the selected λ irregular (at f* = 0.05 no mode grows at Γ = 3).

//!
//! # Layout
//!
//! [`params`] (the closure, [`ShallowParams`], and the simulation's
//! [`Numerics`]), [`scheme`] (the fields and their finite-volume and
//! spectral operators, on the grid shared with Swift–Hohenberg,
//! [`crate::analysis::grid`]), [`sim`] (the driven [`sim::Layer`] and what
//! is measured on a field), [`linear`] and [`analysis`] (the Floquet theory
//! and what it predicts), [`run`] (the jobs: the simulation loop, the
//! neutral curve, the dispersion relation), [`observe`] (the simulation's
//! observers), [`scene`] (the TOML schema → a job) and [`figures`] (the plots).

pub mod analysis;
pub mod figures;
pub mod linear;
pub mod observe;
pub mod params;
pub mod run;
pub mod scene;
pub mod scheme;
pub mod sim;

pub use params::{Numerics, ShallowParams};

/// Errors of the shallow-layer model.
#[derive(Debug, thiserror::Error)]
pub enum ShallowError {
    /// The ball's attractor at this Γ is not periodic (chaos).
    #[error(
        "gamma = {gamma}: the layer's vertical motion is not periodic (chaotic ball attractor)"
    )]
    Aperiodic {
        /// Γ given.
        gamma: f64,
    },
    /// The ball model failed.
    #[error(transparent)]
    Ball(#[from] crate::ball::BallError),
    /// A parameter outside its allowed range.
    #[error(transparent)]
    Param(#[from] crate::error::ParamError),
    /// Every mode decays at this Γ: no wavelength is selected.
    #[error(
        "gamma = {gamma} is below the model's onset {onset} at f* = {f_star}: every mode decays (largest Floquet multiplier modulus {modulus:.4} < 1), so no wavelength is selected; take gamma above the onset"
    )]
    BelowOnset {
        /// Γ given.
        gamma: f64,
        /// f* given.
        f_star: f64,
        /// `gamma_c = …`, or that the neutral curve has no minimum in the scan.
        onset: String,
        /// `|μ|` of the least stable mode.
        modulus: f64,
    },
    /// Neutral-curve search started inside the unstable region.
    #[error("mode k = {k} is already unstable at gamma = {gamma}")]
    UnstableAtStart {
        /// Wavenumber.
        k: f64,
        /// Γ at the start of the scan.
        gamma: f64,
    },
}

/// One flight of the layer's orbit and what follows it, in model units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Flight duration (cycles).
    pub flight: f64,
    /// Impact speed w at the landing (units h₀ f).
    pub impact_speed: f64,
    /// Drive phase of the landing (cycles, in [0, 1)): the plate's
    /// acceleration, and so the normal load on the plate, follows from it.
    pub landing: f64,
    /// Time on the plate after the landing until the next take-off (cycles;
    /// zero when the layer leaves again at once).
    pub contact: f64,
}

/// One period of the drive as the layer lives it, in model units (length h₀,
/// time 1/f): the flights of the inelastic ball's attractor and the model's
/// coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle {
    /// Γ.
    pub gamma: f64,
    /// g in model units, 1/f*².
    pub g: f64,
    /// Take-off phase of the first flight (cycles, in [0, 1)).
    pub takeoff: f64,
    /// The flights of one period of the orbit, starting at a take-off.
    pub segments: Vec<Segment>,
    /// Period of the orbit in drive cycles.
    pub period_cycles: u64,
    /// Earth-pressure coefficient of the kick, K = K̂ K_SH(μ).
    pub lateral: f64,
    /// ν = ν̂ w̄ (units h₀² f), w̄ the mean impact speed of the orbit.
    pub viscosity: f64,
    /// r.
    pub impact_memory: f64,
    /// Grain friction μ.
    pub mu: f64,
    /// Slip speed ε = ŝ c of the regularised Coulomb friction (units h₀ f).
    pub slip_speed: f64,
    /// Squared sound speed c² = θ̂ w̄² of the layer's pressure c² h (units h₀² f²).
    pub sound2: f64,
}

impl Cycle {
    /// Build from parameters (validated first): the attractor of the completely
    /// inelastic ball at Γ from [`crate::ball`], converted to model units. The
    /// ball's impact speed u (units Aω) is Γu in units g/ω, so w = Γ u g/(2π).
    pub fn new(p: &ShallowParams) -> Result<Self, ShallowError> {
        use crate::ball::{
            Attractor, BallParams, Tolerances, find_attractor, orbit::SearchOptions,
        };
        use std::f64::consts::TAU;
        p.validate()?;
        let bp = BallParams {
            gamma: p.gamma,
            restitution: 0.0,
        };
        let orbit = match find_attractor(bp, Tolerances::default(), SearchOptions::default())? {
            Attractor::Periodic(o) => o,
            Attractor::Aperiodic(_) => return Err(ShallowError::Aperiodic { gamma: p.gamma }),
        };
        let g = 1.0 / (p.f_star * p.f_star);
        let fl = &orbit.flights;
        let n = fl.len();
        let time = |cycle: u64, theta: f64| cycle as f64 + theta / TAU;
        let t0 = time(fl[0].takeoff_cycle, fl[0].takeoff_theta);
        let segments: Vec<Segment> = (0..n)
            .map(|i| {
                let next_takeoff = if i + 1 < n {
                    time(fl[i + 1].takeoff_cycle, fl[i + 1].takeoff_theta)
                } else {
                    t0 + orbit.period_cycles as f64
                };
                let landing = time(fl[i].landing_cycle, fl[i].landing_theta);
                Segment {
                    flight: fl[i].periods(),
                    impact_speed: p.gamma * fl[i].impact_speed * g / TAU,
                    landing: (fl[i].landing_theta / TAU).rem_euclid(1.0),
                    contact: (next_takeoff - landing).max(0.0),
                }
            })
            .collect();
        let w_mean = segments.iter().map(|s| s.impact_speed).sum::<f64>() / n as f64;
        Ok(Cycle {
            gamma: p.gamma,
            g,
            takeoff: fl[0].takeoff_theta / TAU,
            segments,
            period_cycles: orbit.period_cycles,
            lateral: p.kick_coefficient(),
            viscosity: p.viscosity * w_mean,
            impact_memory: p.impact_memory,
            mu: p.mu,
            slip_speed: p.slip * p.temperature.sqrt() * w_mean,
            sound2: p.temperature * w_mean * w_mean,
        })
    }

    /// Normal load impulse per unit mass on the plate between the drive
    /// times `t0` and `t1` (cycles): ∫ (g + z̈_p) dt = g [t1 − t0 +
    /// Γ (cos 2πt1 − cos 2πt0)/2π], z̈_p = −Γ g sin 2πt; never negative (the
    /// layer rests on the plate only while g + z̈_p ≥ 0).
    pub fn load_impulse(&self, t0: f64, t1: f64) -> f64 {
        use std::f64::consts::TAU;
        let j = self.g
            * (t1 - t0 + self.gamma * ((TAU * t1).cos() - (TAU * t0).cos()) / TAU);
        j.max(0.0)
    }

    /// Linear drag rate of the regularised Coulomb friction for slow flows
    /// (|u| ≪ ε), averaged over the contact stretch [`t0`, `t1`]:
    /// μ ∫(g + z̈_p) dt / (ε (t1 − t0)); zero without friction.
    pub fn coulomb_rate(&self, t0: f64, t1: f64) -> f64 {
        if self.mu == 0.0 || t1 <= t0 {
            0.0
        } else {
            self.mu * self.load_impulse(t0, t1) / (self.slip_speed * (t1 - t0))
        }
    }
}
