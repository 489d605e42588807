//! Shared numerics for spectra of 2D fields: the periodic spectral grid and
//! its FFTs ([`grid`]), power spectra and radial
//! averages ([`spectrum`]), peaks of periodic fields tracked from frame to frame
//! ([`tracks`]), peak position, height and width ([`peak`]), the
//! orientational order of a spectral shell ([`order`]) and a thin
//! Levenberg–Marquardt curve-fitting wrapper with parameter uncertainties ([`fit`]),
//! and sample statistics ([`stats`]).
//!
//! Everything here is model-agnostic: the Swift–Hohenberg and shallow-layer
//! models step their fields on the one [`grid::Grid`], and the Swift–Hohenberg
//! and lattice models both feed the rest `(k, value, weight)` modes or plain
//! `(x, y)` samples.

pub mod fit;
pub mod grid;
pub mod order;
pub mod peak;
pub mod spectrum;
pub mod stats;
pub mod tracks;
