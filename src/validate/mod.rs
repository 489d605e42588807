//! Cross-validation of the reduced models against bundled EDMD reference runs.
//!
//! - [`ball`]: the layer's flights (take-off phase, flight time) in a small,
//!   pattern-free box against the completely inelastic ball.
//! - [`figure1`]: the seven patterns of Bizon et al.'s Figure 1 on the bundled
//!   full-size EDMD runs, against the published kinds and periods and the
//!   wavelength law.
//! - [`lattice`]: the oscillon lattice's square order, dispersion and
//!   Lindemann ratio on the peak tracks of bundled EDMD square patterns.
//! - [`onset`]: the onset of patterns with and without friction, and its
//!   hysteresis, on the bundled EDMD sweeps.
//! - [`sh`]: the stochastic Swift–Hohenberg structure factor, its scaling and
//!   decay against the noisy waves of bundled EDMD layers below onset.
//! - [`shallow`]: the dominant wavelength and period of the pattern of a
//!   full-size layer against the shallow-layer model and the dispersion law.

pub mod ball;
pub mod figure1;
pub mod lattice;
pub mod onset;
pub mod sh;
pub mod shallow;

use std::path::{Path, PathBuf};

/// The bundles `models/reference/NAME`: below the current directory, else in
/// the source tree the binary was built from.
pub fn reference_dir(name: &str) -> PathBuf {
    let here = Path::new("models/reference").join(name);
    if here.is_dir() {
        here
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models/reference")
            .join(name)
    }
}
