//! Oscillon lattice: a square crystal of peaks coupled by springs.
//!
//! Goldman, Shattuck, Moon, Swift & Swinney (PRL 90, 104302, 2003) found that the
//! peaks of a square pattern in a vibrated granular layer oscillate about their sites
//! like atoms of a crystal, at a frequency about twenty times below the drive, with the
//! dispersion of balls on springs: along the diagonal
//! `f_L = f_BZ |sin(k a/(2√2))|`. This module is that reduced model.
//!
//! # Model
//! An `n × n` periodic square lattice of constant `a`; each site (mass `m`) carries an
//! in-plane displacement `u_R`. Every bond `b` (nearest, `K1`, along `a(1,0)`, `a(0,1)`;
//! next-nearest, `K2`, along `a(1,±1)`) has stretch `s_b = ê_b·(u_j − u_i)` measured
//! along its equilibrium direction `ê_b` and energy
//!
//! `V_b = φ(t) [K_b s_b²/2 + β s_b⁴/4]`,
//!
//! with `β` the optional anharmonic (quartic) term and `φ(t) = 1 + ε sin(2π f_mod t)`
//! the optional spring modulation (the analogue of modulating the drive at the lattice
//! frequency). Bonds are fixed (an oscillon keeps its neighbours); displacements are
//! small compared with `a` in the solid, which is where the fixed-direction
//! (linearised-geometry) stretch is the exact harmonic limit.
//!
//! Dynamics: `m ü = −∂V/∂u` by velocity Verlet, or the Langevin equation
//! `m ü = −∂V/∂u − mγ u̇ + sqrt(2 m γ T) ξ(t)` by BAOAB (Leimkuhler & Matthews,
//! Appl. Math. Res. Express 2013), whose configurational sampling is exact for the
//! harmonic lattice at any stable `dt` and whose kinetic temperature is low by
//! `ω² dt²/4` per mode; the tests check both.
//!
//! # Friction μ in the reduced model
//! In the granular layer, grain–grain friction μ removes horizontal momentum at every
//! collision, while the horizontal kicks that make the peaks wander come from the
//! collisions themselves. The reduced analogue is a Langevin bath whose damping `γ`
//! and temperature `T` depend on μ: a [`FrictionMap`]. Its measured form is what the
//! bundled EDMD crystals give ([`predict`], `shaken validate lattice`): at μ = 0.5 and
//! 0.35 the oscillator fit's damping (2.31 and 6.29 per cycle: less friction, more
//! damping, the opposite of what friction alone would do) and, by equipartition, the
//! temperature of the fitted `K1/T` (1.06e-3 and 1.64e-3 on the μ = 0.5 springs, in
//! units of the lattice constant and the cycle). Between and beyond the measured
//! values `ln γ` and `ln T` are linear in μ — our own choice, the simplest that keeps
//! both positive. The shipped sweep (`models/lattice-melt.toml`,
//! [`melt::MeltSweep::seed_defaults`]) uses it: the harmonic lattice's Lindemann
//! ratio rises from 0.0041 at μ = 0.5 to 0.017 at μ = 0 (extrapolated) and never
//! reaches the 0.1 of melting, whereas the EDMD crystal loses its order between
//! μ = 0.35 and 0.2 by losing peaks (defects), which bonds that never break cannot
//! do. The linear form, `γ(μ) = γ_0 + γ_μ μ` at fixed noise `q = 2mγT`, is kept for
//! teaching: with a hot enough `q` it melts the lattice by the Lindemann criterion.

//! # Observables
//! Lindemann ratio `γ = <|u_m − u_n|²>/a²` over nearest-neighbour pairs; defects
//! (sites with a neighbour count other than 4 within `(1+√2)a/2`, counted on
//! instantaneous positions, so thermal excursions across the cutoff count too and the
//! defect fraction grows smoothly with γ: about 0.1 at γ = 0.02, 0.2 at γ = 0.026,
//! 0.6 near γ = 0.1 on the shipped lattices; with bonds fixed the lattice cannot
//! flow, so melting is the Lindemann criterion, as in Goldman et al.); the Bragg contrast
//! of the spatial spectrum of positions on the ring `|q| = 2π/a`; the space–time
//! spectrum and its branch peaks ([`spectrum`]); the analytic dispersion
//! ([`dispersion`]); and the fit of measured peak tracks ([`fit`]).
//!
//! # Layout
//! - [`params`]: [`LatticeParams`] (a scene's `[lattice]` and `[effects]`, and the
//!   flags of `shaken lattice dispersion`), the bath, the friction map, and the
//!   run's steps ([`params::RunSpec`]) and records ([`params::Record`]), each
//!   checked by one `validate`;
//! - [`model`]: the stepper — the lattice's state, its spring forces, velocity
//!   Verlet and BAOAB;
//! - [`run`]: the loop ([`run::LatticeRun`], validated once as a whole) and the
//!   scene's run job;
//! - [`observe`]: the observers (frame log, space–time spectrum, peak tracks),
//!   each built only when asked for, on the crate's observer trait;
//! - [`scene`]: the TOML schema, turned into a run or a sweep;
//! - [`figures`]: the plots;
//! - [`structure`], [`spectrum`], [`dispersion`], [`fit`], [`crystal`]: the analysis;
//!   [`predict`]: the model of a measured crystal, measured alike;
//!   [`melt`]: the friction sweep through melting and its job.

pub mod crystal;
pub mod dispersion;
pub mod figures;
pub mod fit;
pub mod melt;
pub mod model;
pub mod observe;
pub mod oscillator;
pub mod params;
pub mod predict;
pub mod run;
pub mod scene;
pub mod spectrum;
pub mod structure;

pub use model::Lattice;
pub use params::{FrictionMap, Langevin, LatticeParams, Modulation, TimeUnit};

/// Errors of the lattice model and its analysis.
#[derive(Debug, thiserror::Error)]
pub enum LatticeError {
    /// A parameter out of range.
    #[error(transparent)]
    Param(#[from] crate::error::ParamError),
    /// Peak-track input that cannot be read.
    #[error("peak data, line {line}: {message}")]
    Input {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Data that do not form a square lattice, or too few of them.
    #[error("not a square lattice: {0}")]
    NotSquare(String),
    /// A fit that cannot be made.
    #[error("fit failed: {0}")]
    Fit(String),
    /// An observer that could not take its sample.
    #[error(transparent)]
    Observe(crate::scene::BoxError),
}
