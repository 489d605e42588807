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
//! ∂t u + (u·∇) u = −c² ∇h / h − χ_contact(t) μ N(t) u / sqrt(|u|² + ε²) + ν ∇²u,
//! N(t) = g + z̈_p = g (1 − Γ sin 2πt),   c² = θ̂ w̄²,   ε = ŝ c,   ν = ν̂ w̄ h₀
//! ```
//!
//! (w̄ the mean impact speed of the orbit, μ the grain friction) and at each
//! landing the velocity jumps,
//!
//! ```text
//! u⁺ = r u⁻ − K w G / sqrt(1 + |G|²),   G = ∇ 𝒯[h − ⟨h⟩],   𝒯 = tanh(|k| h₀)/(|k| h₀),
//! K = K̂ K_SH(μ),   K_SH = 2 sec²φ − 1 = 1 + 2μ²   (tan φ = tan δ = μ)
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
//!   the long-wave limit (𝒯 = 1) lacks. In a liquid the sideways stress equals
//!   the vertical one; in a granular packing their ratio is the earth-pressure
//!   coefficient K. Savage & Hutter (J. Fluid Mech. 199, 177, 1989) give it
//!   from the Mohr–Coulomb yield with internal friction angle φ and bed
//!   friction angle δ ≤ φ: K_act/pass = 2 sec²φ [1 ∓ sqrt(1 − cos²φ sec²δ)] − 1.
//!   *Our choice*: both angles from the one grain friction, tan φ = tan δ = μ
//!   (the plate is made of the same contact law as the grains, and the
//!   macroscopic friction of a packing is of the order of the grains' own;
//!   this ignores that even frictionless packings have some internal
//!   friction). At δ = φ the active and passive branches meet, so there is
//!   no need to decide whether the impact extends or compresses the layer,
//!   and K = 2 sec²φ − 1 = 1 + 2μ²: the liquid value 1 for smooth grains and
//!   1.5 at μ = 0.5. The prefactor K̂ (`lateral`) scales the kick for both
//!   frictions; it is calibrated (below). In the nonlinear model the operator acts on
//!   h − ⟨h⟩ with the mean depth in 𝒯 (small-slope closure), and the kick is
//!   bounded: no more than K w of sideways speed can come out of a landing at
//!   speed w, reached for slopes ≫ 1 where the small-slope theory fails anyway;
//!   G/sqrt(1 + |G|²) is the simplest smooth interpolation (this bound is what
//!   saturates the pattern). The same impact stops the layer's earlier
//!   horizontal motion by friction with the plate: `u ← r u` (r = 0 stops it
//!   completely: the friction impulse μw of the landing exceeds the small
//!   pre-impact velocities of linear theory).
//! * **Contact.** Between landing and take-off the compacted layer rests on
//!   the plate. A packing whose surface slopes stay below the angle of repose does
//!   not slump, so the hydrostatic pressure of the effective gravity is left out
//!   (no gravity-wave term; with it, the weakly damped shallow-water waves on
//!   the plate are parametrically excited near Γ = 1, which granular layers do
//!   not show). The base slides on the plate under Coulomb friction: the
//!   shear stress is μ times the normal stress ρhN, N = g + z̈_p the effective
//!   gravity in the plate's frame, so du/dt = −μ N û (the depth-averaged form
//!   of the basal friction term of Savage–Hutter). *Our regularisation*: the
//!   grains at the base do not all move with the mean velocity u; their
//!   velocities spread by the fluctuation speed, so the mean friction force
//!   on a slow mean flow is linear in u, and û is replaced by u/sqrt(|u|² + ε²)
//!   with a slip speed ε = ŝ c proportional to the granular sound speed. Fast
//!   sliding (|u| ≫ ε) decelerates at μN; slow flow decays at the rate μN/ε,
//!   which is all the linear theory sees. Smooth grains (μ = 0) feel no basal
//!   drag at all: with μ = 0 the plate collisions of the EDMD conserve the
//!   horizontal momentum, so the closure does not reduce to the earlier one,
//!   whose linear drag γ = 2 per period stood in for friction that is absent
//!   here. Viscosity ν acts on the plate as in flight.
//!
//! # The f/2 instability
//!
//! Linearising about h = 1, u = 0 ([`linear`]), a mode a cos kx is kicked to
//! the velocity K w tanh(k) a, carries material from crests to troughs while the
//! velocity decays, and is then stopped at the next landing. For μ = 0, r = 0
//! and c² = 0 the Floquet multiplier over one cycle of the period-1 orbit is
//!
//! ```text
//! μ(k) = 1 − K w k tanh(k) (1 − e^{−νk²})/(νk²).
//! ```
//!
//! Overshoot (μ < −1) inverts the pattern every cycle: a standing wave at f/2,
//! excited by kicks rather than by resonance of a free wave. The factor k tanh k
//! favours short waves, the viscous travel favours long ones. Friction shortens
//! the travel on the plate, to ≈ ε/(μN) after each landing, and so raises the
//! onset. The pressure c² h adds free waves of speed c between kicks and
//! smooths short waves further.
//!
//! **What sets the wavelength.** Where tanh k ≈ 1, with x = νk², the overshoot
//! is `1 − μ(k) = K w (1 − e^{−x})/sqrt(ν x)`, largest at x* ≈ 1.256 (where
//! e^{−x}(1 + 2x) = 1) with the value 0.638 K w/sqrt(ν). The onset (μ = −1)
//! is therefore at ν = (0.319 K w)², and its wavelength is λc ≈ 1.79 K w h₀: the
//! distance the kicked layer would travel in one period. An onset calibration
//! fixes the viscosity *given* the kick, ν ∝ K², and leaves the length scale
//! to K: at calibrated onsets the selected wavelength grows with K̂ (as K̂^0.5
//! for K̂ in 0.6–1, where tanh k < 1 and the pressure weaken the limit's
//! K̂¹). The onsets cannot tell K̂; a wavelength can.
//!
//! # What is not from the literature, and the free parameters
//!
//! The text of Eggers & Riecke was not available here; only its summary (the
//! seed review and REFERENCES.md §6: flight with little dissipation, impact that
//! converts vertical into horizontal momentum through thickness gradients, strong
//! damping, agreement of the dispersion relation with experiment). Everything
//! specific above is this module's own closure: the pressure-impulse kick with
//! its tanh factor and its bound, the choice tan φ = tan δ = μ in the
//! Savage–Hutter coefficient, the regularisation speed of the Coulomb law, the
//! isothermal granular pressure, the viscosity scaling and the neglect of
//! hydrostatic pressure on the plate. The parameters and their defaults:
//!
//! | key | symbol | default | role | origin |
//! |---|---|---|---|---|
//! | `friction = { mu }` (effect), `--mu` | μ | 0.5 (`--mu`); 0 if a scene has no `friction` effect | grain friction | Bizon et al. 1998 |
//! | `viscosity` | ν̂ | 0.119 | viscosity ν = ν̂ w̄ h₀ | **calibrated**: frictionless EDMD onset |
//! | `slip` | ŝ | 1.57 | slip speed ε = ŝ c of the Coulomb law | **calibrated**: frictional EDMD onset |
//! | `temperature` | θ̂ | 0.02 | granular temperature c² = θ̂ w̄² | kept from the earlier fit to the λ law |
//! | `lateral` | K̂ | 0.61 | prefactor of K_SH(μ) | **calibrated**: wavelength of Figure-1 case b |
//! | `impact_memory` | r | 0.0 | horizontal velocity kept through an impact | not fitted |
//!
//! Calibration, three constants on three EDMD numbers: K̂ so that the
//! fastest mode at Figure-1 case b (Γ = 3, f* = 0.44, μ = 0.5) is the
//! layer's λ/h = 4.155, with ν̂ and ŝ refitted at each trial K̂; then ν̂ so that
//! the frictionless onset at f* = 0.4 is Γc = 1.91 (the bundled EDMD sweeps fit
//! 1.940 ± 0.060 going up and 1.883 ± 0.033 going down;
//! [`crate::validate::onset`]); with ν̂ fixed, ŝ so that the frictional onset is
//! Γc = 2.37 (EDMD 2.354 ± 0.063 up, 2.365 ± 0.087 down). Each was found by
//! bisection and rounded (K̂ = 0.607 → 0.61). K̂ < 1 says that a landing
//! turns 0.61 of the incompressible pressure-impulse value into sideways speed;
//! that number is fitted, not derived (a granular layer lands dilated and is
//! arrested from below over a finite time, which the impulse theory ignores).
//! With K̂ = 1 the same onsets give waves 28–41% too long at cases a, b and
//! cd. Every other wavelength (cases a and cd, the strip runs at other f*)
//! is a prediction, which `shaken validate shallow` judges.
//!
//! # Known limitations
//!
//! * The wavelength calibrated on case b leaves the model's λ/h nearly a
//!   fixed multiple of the law 1 + 1.1 f*^−1.32 (0.97–1.02 over f* = 0.27–0.66
//!   at Γ = 3); where the EDMD layer departs from the law, so does the
//!   model's error (`shaken validate shallow`). The layer does at large f*,
//!   where the plate's speed Γ sqrt(h/σ)/(2π f*) falls below the
//!   grain-mobility speed ≈ 3 sqrt(gσ): at f* = 0.66 (1.7 sqrt(gσ)) its λ/h is
//!   45% above the law and the model's 33% short. Nothing in the closure knows
//!   about grain mobility, and nothing can without a new length: every speed
//!   of the closure is a multiple of w̄ and every length of h₀, so λ/h depends
//!   on Γ and f* only, while mobility is a matter of v_p/sqrt(gσ), which
//!   needs h/σ. The layer's λ stops shrinking near 20σ there; the closure's
//!   own terms cannot make that floor (more viscosity lengthens the waves but
//!   lifts the onset above Γ = 3 first; `docs/shallow-wavelength.md`).
//! * The model's λ grows with Γ from onset (ν ∝ w̄), by about 14% to Γ = 3
//!   at f* = 0.44, and then stays: 4.86 and 4.90 at Γ = 3 and 4, f* = 0.38,
//!   where the EDMD strips fall by one shell (4.62 to 4.20), so the model is
//!   17% long at Figure-1 case cd. It cannot fall: w̄ is the ball's, which
//!   is g/f at every Γ once the ball leaves the plate again at once
//!   (Γ ≥ sqrt(1 + π²)), and its saturated pattern holds the same stripe
//!   count at Γ = 2.7, 3 and 4. The layer's waves shorten while its own
//!   impacts get harder; what the closure lacks is the layer's vertical
//!   motion (shorter flights, longer rests, and at Γ = 4 period-doubled
//!   flights in the opposite order to the ball's; `docs/shallow-rows-a-cd.md`).
//! * The saturated pattern of the direct simulation settles anywhere in a
//!   band of stable wavelengths around the fastest linear mode, on average a
//!   little longer (1D boxes of 30.5 fastest wavelengths, three noise seeds:
//!   −5 to +13% of it at the validation's runs,
//!   [`analysis::saturated_wavelength`]): selection above onset does not
//!   shorten the waves.
//! * The onset calibration holds at f* = 0.4 only; elsewhere Γc(f*) is a
//!   prediction nobody has checked.
//! * No dependence of the flight on the local thickness, no feedback of h on
//!   the vertical motion, one granular temperature for the whole orbit; the
//!   internal friction of frictionless packings is ignored in K.
//! * Neutral-curve scans stop at Γ = 3.7, below the ball's period doubling;
//!   direct simulation and single multipliers work on any periodic attractor.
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
        let j = self.g * (t1 - t0 + self.gamma * ((TAU * t1).cos() - (TAU * t0).cos()) / TAU);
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
