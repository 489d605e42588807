//! `shaken`: reduced models of vertically vibrated granular layers.
//!
//! A layer of grains on a plate shaken up and down (plate `z = A sin ωt`,
//! acceleration `Γ = Aω²/g`) forms standing-wave patterns above Γ ≈ 2.5 and
//! localized oscillons just below. This crate provides fast reduced models of
//! that system, each exposing its accuracy knobs:
//!
//! - [`ball`]: the completely inelastic ball (centre of mass of the layer) and its
//!   finite-restitution relative: exact flights, chattering, periodic orbits,
//!   bifurcation diagrams and located transitions.
//! - [`edmd`]: event-driven molecular dynamics of inelastic, optionally rough,
//!   hard spheres on the vibrating plate — the ground truth the reduced models are
//!   checked against.
//! - [`lattice`]: the oscillon lattice, masses on nearest- and next-nearest-neighbour
//!   springs: Verlet and Langevin dynamics, dispersion, Lindemann melting, and fits
//!   of measured peak tracks.
//! - [`shallow`]: a shallow-water-like layer driven by its impacts on the plate:
//!   f/2 standing waves, Floquet neutral curve, and the wavelength law λ(f*).
//! - [`swift_hohenberg`]: the stochastic Swift–Hohenberg equation for the noisy
//!   waves before onset: an exponential-time-differencing spectral solver with
//!   exact per-mode noise, structure factors, pattern selection, and fits of
//!   measured spectra.
//! - [`analysis`]: shared numerics — radially averaged spectra, peaks, orientational
//!   order, least-squares fits with uncertainties.
//!
//! # Units
//! Each model computes in its own dimensionless units; [`drive`] holds every
//! conversion. Scenes and outputs speak Γ, f*, h/σ and phases in cycles. The
//! oscillon lattice computes in whatever time unit its scene's times are in,
//! which the scene may name ([`lattice::TimeUnit`]) for its figures and CSV
//! headers.
//!
//! # Scenes
//! A scene file (TOML) names a model, its parameters, the effects that are on, the
//! run and the outputs; [`scene`] parses and validates it strictly and
//! [`registry`] names the models it can pick. `--set key=value` changes a
//! scene's document before it is checked ([`scene::overrides`]), and
//! [`sweep`] runs a scene over a grid of such changes, here or as a Slurm job
//! array.
//!
//! # Randomness
//! Every stochastic run takes a `u64` seed; [`seed`] turns it into the
//! run's generators, one stream per task.

#![warn(missing_docs)]

pub mod analysis;
pub mod ball;
pub mod cost;
pub mod drive;
pub mod edmd;
pub mod error;
pub mod lattice;
pub mod memory;
pub mod observe;
pub mod output;
pub mod registry;
pub mod scene;
pub mod seed;
pub mod shallow;
pub mod sweep;
pub mod swift_hohenberg;
pub mod validate;
