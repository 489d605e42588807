//! The shallow-layer model's pattern against a full-size EDMD layer.
//!
//! The bundled reference (`models/reference/edmd-bizon-b/`) is Figure 1 case b
//! of Bizon et al. 1998 (Γ = 3, f* = 0.44, 60 000 grains, 100σ × 100σ, h = 5.42σ,
//! periodic sides, friction, Bizon's restitution law): its scene and the radial
//! height-field spectrum written by `shaken edmd pattern` (definitions in
//! [`crate::edmd::pattern`]). The comparison reads the layer's dominant
//! wavelength and pattern period off that spectrum and sets them beside the
//! shallow model's fastest-growing Floquet mode at the same Γ and f*
//! ([`crate::shallow::analysis::wavelength`], default closure) and the measured
//! dispersion law `λ/h = 1 + 1.1 f*^−1.32`. The box holds only wavenumbers
//! `2πn/100σ`, so the layer's wavelength is known to about half a shell; the
//! table gives that range and reports agreement and disagreement as they are.

use crate::edmd::pattern::HeightSpectrum;
use crate::edmd::scene::EdmdScene;
use crate::scene::SceneFile;
use crate::shallow::ShallowParams;
use crate::shallow::analysis::{law_lambda_over_h, wavelength};
use serde::Serialize;
use std::path::Path;

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// The bundled reference: scene and spectrum.
const BUNDLED: (&str, &str) = (
    include_str!("../../models/reference/edmd-bizon-b/scene.toml"),
    include_str!("../../models/reference/edmd-bizon-b/height_spectrum.csv"),
);

/// One comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Drive acceleration.
    pub gamma: f64,
    /// Dimensionless frequency.
    pub f_star: f64,
    /// Layer depth at rest, σ.
    pub depth: f64,
    /// Height fields averaged in the reference.
    pub samples: usize,
    /// The layer's dominant wavelength, units of h.
    pub edmd_lambda_over_h: f64,
    /// Half a shell either side, units of h.
    pub edmd_lambda_over_h_range: [f64; 2],
    /// Spectral peak over the mean spectrum.
    pub edmd_contrast: f64,
    /// Same-phase correlation of fields one and two cycles apart.
    pub edmd_corr: [f64; 2],
    /// Pattern period of the layer in cycles read off `edmd_corr` (2 for
    /// `(< −0.5, > 0.5)`, 1 for `(> 0.5, > 0.5)`), if it is one of these.
    pub edmd_pattern_period: Option<u64>,
    /// The shallow model's selected wavelength, units of h.
    pub shallow_lambda_over_h: f64,
    /// The shallow model's pattern period in cycles.
    pub shallow_pattern_period: Option<u64>,
    /// The shallow model's onset Γc at this f*.
    pub shallow_gamma_c: f64,
    /// The measured dispersion law at this f*.
    pub law_lambda_over_h: f64,
}

/// Compare the shallow model with the reference in `dir` (its `scene.toml` and
/// `height_spectrum.csv`), or with `None` the bundled one.
pub fn compare(dir: Option<&Path>) -> Result<Comparison, BoxError> {
    let (scene_text, spectrum_text, name) = match dir {
        Some(d) => (
            std::fs::read_to_string(d.join("scene.toml"))
                .map_err(|e| format!("{}: {e}", d.join("scene.toml").display()))?,
            std::fs::read_to_string(d.join("height_spectrum.csv"))
                .map_err(|e| format!("{}: {e}", d.join("height_spectrum.csv").display()))?,
            d.display().to_string(),
        ),
        None => (
            BUNDLED.0.to_string(),
            BUNDLED.1.to_string(),
            "(bundled) models/reference/edmd-bizon-b".to_string(),
        ),
    };
    let file = SceneFile::from_text(&Path::new(&name).join("scene.toml"), scene_text)?;
    let sc = EdmdScene::from_file(&file)?;
    let (gamma, f_star) = sc.drive();
    let sp = HeightSpectrum::parse(&spectrum_text, &format!("{name}/height_spectrum.csv"))?;
    let d = sp
        .dominant()
        .ok_or_else(|| format!("{name}: the spectrum has no shell at k > 0"))?;
    let h = sc.depth;
    let p = ShallowParams {
        gamma,
        f_star,
        ..ShallowParams::default()
    };
    let w = wavelength(&p, h)?;
    let [c1, c2] = sp.corr;
    let edmd_pattern_period = if c1 < -0.5 && c2 > 0.5 {
        Some(2)
    } else if c1 > 0.5 && c2 > 0.5 {
        Some(1)
    } else {
        None
    };
    Ok(Comparison {
        gamma,
        f_star,
        depth: h,
        samples: sp.samples,
        edmd_lambda_over_h: d.lambda / h,
        edmd_lambda_over_h_range: [d.lambda_range[0] / h, d.lambda_range[1] / h],
        edmd_contrast: d.contrast,
        edmd_corr: sp.corr,
        edmd_pattern_period,
        shallow_lambda_over_h: w.lambda_over_h,
        shallow_pattern_period: w.pattern_period,
        shallow_gamma_c: w.gamma_c,
        law_lambda_over_h: law_lambda_over_h(f_star),
    })
}
