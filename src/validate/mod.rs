//! Cross-validation of the reduced models against bundled EDMD reference runs.
//!
//! - [`ball`]: the layer's flights (take-off phase, flight time) in a small,
//!   pattern-free box against the completely inelastic ball.
//! - [`shallow`]: the dominant wavelength and period of the pattern of a
//!   full-size layer against the shallow-layer model and the dispersion law.

pub mod ball;
pub mod shallow;
