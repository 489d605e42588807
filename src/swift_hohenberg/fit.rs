//! Fitting the linear Swift–Hohenberg structure factor to a measured,
//! radially averaged spectrum, and the bare ε behind the fitted one.
//!
//! Standard form: `S(k) = F/(−ε + (k² − k0²)²)`, fitted parameters `(ε, k0, F)`.
//! Goldman's form: `S(k) = F/(−ε + ξ0²(k² − k0²)²/(4k0²))`. Its four parameters
//! are degenerate — `(F, ε, ξ0²) → λ(F, ε, ξ0²)` leaves `S` unchanged — so ε is
//! taken as known (in the granular layer, the reduced distance from onset of the
//! drive, as Goldman, Swift & Swinney do) and `(k0, ξ0, F)` are fitted.
//!
//! With an `S_err` column the fit is weighted by those absolute errors; without
//! one, all points get the same relative error (a time-averaged periodogram has
//! a standard error proportional to `S`) and the covariance is scaled by the
//! reduced χ². The starting point comes from the measured peak: `k0` at the
//! peak, the width `w ≈ √|ε|/k0` (standard) and the height `F/|ε|`.
//!
//! # The fitted ε is the renormalised one
//!
//! The form is exact for the linear equation only. With the cubic term
//! `−g3ψ³` the fluctuations renormalise ε: to one loop (Hartree, `ψ³ → 3<ψ²>ψ`;
//! derivation in [`super::hartree`]) the spectrum keeps the linear form at
//!
//! ```text
//! ε_R = ε − 3 g3 <ψ²>,   <ψ²> = ∫ d²k/(2π)² S(k),
//! ```
//!
//! so the ε a fit returns is `ε_R`, further from onset than the bare ε of the
//! equation. The data hold `<ψ²>` themselves ([`mean_square`]: the spectrum
//! summed over its shells, exactly with a `mode_density` column), so, given
//! the `g3` the data are assumed to have, [`fit_report`] returns the bare
//! `ε = ε_R + 3 g3 <ψ²>` with `ε_R`; in Goldman's form, where ε is not fitted,
//! the given ε is taken as the bare one and `ε_R = ε − 3g3<ψ²>` is held fixed.
//!
//! Measured on the README's run (ε = −0.1, F = 10⁻³, g3 = 1; 16 wavelengths on
//! 64 points, dt = 1, seed 2): `ε_R = −0.10209 ± 0.00046`, `<ψ²> = 6.843·10⁻⁴`,
//! so `3g3<ψ²> = 0.00205` and the bare `ε = −0.10004 ± 0.00046`; the same run
//! with `g3 = 0` fits `−0.10066 ± 0.00046` (fits of the shell-averaged linear
//! theory itself return ε about 0.00015 low). The relation is the
//! continuous-time equation's; this crate's ETDRK2 runs realise only part of
//! the shift at large dt (0.69 of it at dt = 1, 0.94 at dt = 0.1, as
//! [`super::hartree::hartree_stepper`] predicts), so the bare ε from such a run
//! is high by the rest. Beyond one loop: against runs the predicted shift
//! holds to 2% while it is below a tenth of |ε|, to 3% at half of it.

use std::f64::consts::PI;
use std::path::Path;

use serde::Serialize;

use crate::analysis::fit::{CurveModel, FitError, FitResult, Weights, fit_curve};
use crate::analysis::peak::find_peak;
use crate::output::{Table, TableError};

/// Errors reading or fitting a spectrum.
#[derive(Debug, thiserror::Error)]
pub enum SpectrumFitError {
    /// The file could not be read as a numeric CSV table.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A required column is missing.
    #[error(
        "column `{0}` is missing: the header has {header} (need k and S, optionally S_err)",
        header = .1.join(",")
    )]
    MissingColumn(&'static str, Vec<String>),
    /// A row holds an unusable value.
    #[error("data row {row}: {what}")]
    BadRow {
        /// 1-based data row (comment and header lines not counted).
        row: usize,
        /// What is wrong.
        what: String,
    },
    /// Negative or zero S (a structure factor is positive).
    #[error("data row {row}: S = {value} at k = {k}: a structure factor must be > 0")]
    NegativeS {
        /// 1-based data row.
        row: usize,
        /// Wavenumber of the row.
        k: f64,
        /// The value.
        value: f64,
    },
    /// Too few points for the fit.
    #[error("{got} points with k > 0: fitting 3 parameters needs at least {need}")]
    TooFewPoints {
        /// Points given.
        got: usize,
        /// Points needed.
        need: usize,
    },
    /// No peak to fit.
    #[error("no peak in S(k): {0}")]
    NoPeak(String),
    /// Goldman's form needs a known ε < 0.
    #[error(
        "epsilon = {0}: Goldman's form needs the known distance from onset, a finite number < 0"
    )]
    Epsilon(f64),
    /// The least-squares fit failed.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// A prediction binned on other shells than the data's.
    #[error("the data have {got} shells, the prediction {want}: not a run on the same grid")]
    Shells {
        /// Shells of the data.
        got: usize,
        /// Shells of the prediction.
        want: usize,
    },
    /// The cubic coefficient is not a number >= 0.
    #[error("g3 = {0}: the cubic coefficient must be a finite number >= 0")]
    G3(f64),
    /// The best fit is not a spectrum below onset.
    #[error("the best fit has epsilon = {0} >= 0, not a spectrum below onset")]
    AboveOnset(f64),
}

/// A radially averaged spectrum read from a `k,S[,S_err]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredSpectrum {
    /// Wavenumbers (increasing, > 0).
    pub k: Vec<f64>,
    /// Structure factor.
    pub s: Vec<f64>,
    /// Absolute standard errors of `s`, if given.
    pub s_err: Option<Vec<f64>>,
    /// Fourier modes of each shell per unit box area, if given, so that
    /// `<ψ²> = Σ mode_density·S` exactly (see [`mean_square`]).
    pub mode_density: Option<Vec<f64>>,
}

impl MeasuredSpectrum {
    /// Reads a `k,S[,S_err]` CSV file (see [`MeasuredSpectrum::from_table`]).
    pub fn read(path: &Path) -> Result<Self, SpectrumFitError> {
        Self::from_table(&Table::read(path)?)
    }

    /// Takes the columns `k`, `S` and optionally `S_err` and `mode_density` of
    /// a table (any order, other columns ignored). Rows with `k = 0` (the mean
    /// mode) are dropped and rows are sorted by `k`.
    pub fn from_table(table: &Table) -> Result<Self, SpectrumFitError> {
        let col = |name: &'static str| table.columns.iter().position(|n| n == name);
        let missing = |name| SpectrumFitError::MissingColumn(name, table.columns.clone());
        let ik = col("k").ok_or_else(|| missing("k"))?;
        let is = col("S").ok_or_else(|| missing("S"))?;
        let ie = col("S_err");
        let id = col("mode_density");
        let mut rows: Vec<[f64; 4]> = Vec::new();
        for (i, r) in table.rows.iter().enumerate() {
            let row = i + 1;
            let (k, s) = (r[ik], r[is]);
            let e = ie.map_or(1.0, |j| r[j]);
            let density = id.map_or(1.0, |j| r[j]);
            if !(k.is_finite() && s.is_finite() && e.is_finite() && density.is_finite()) {
                return Err(SpectrumFitError::BadRow {
                    row,
                    what: format!(
                        "k = {k}, S = {s}, S_err = {e}, mode_density = {density}: values must be finite"
                    ),
                });
            }
            if density <= 0.0 {
                return Err(SpectrumFitError::BadRow {
                    row,
                    what: format!("mode_density = {density} must be > 0"),
                });
            }
            if k < 0.0 {
                return Err(SpectrumFitError::BadRow {
                    row,
                    what: format!("k = {k} must be >= 0"),
                });
            }
            if s <= 0.0 {
                return Err(SpectrumFitError::NegativeS { row, k, value: s });
            }
            if e <= 0.0 {
                return Err(SpectrumFitError::BadRow {
                    row,
                    what: format!("S_err = {e} must be > 0"),
                });
            }
            if k > 0.0 {
                rows.push([k, s, e, density]);
            }
        }
        rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let column = |j: usize| rows.iter().map(|r| r[j]).collect::<Vec<f64>>();
        Ok(Self {
            k: column(0),
            s: column(1),
            s_err: ie.map(|_| column(2)),
            mode_density: id.map(|_| column(3)),
        })
    }
}

/// Which form to fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FitForm {
    /// Fit `(ε, k0, F)` of `F/(−ε + (k² − k0²)²)`.
    Standard,
    /// Fit `(k0, ξ0, F)` of Goldman's form at the given, known `ε < 0`.
    Goldman {
        /// Known distance from onset.
        epsilon: f64,
    },
}

/// A fitted value with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Best-fit value.
    pub value: f64,
    /// One-standard-deviation uncertainty (`0` for a fixed value).
    pub error: f64,
}

/// Result of a spectrum fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpectrumFit {
    /// `"standard"` or `"goldman"`.
    pub form: &'static str,
    /// Distance from onset (fixed, with zero error, in Goldman's form).
    pub epsilon: Estimate,
    /// Critical wavenumber.
    pub k0: Estimate,
    /// Noise strength.
    pub noise: Estimate,
    /// Coherence length (Goldman's form only).
    pub xi0: Option<Estimate>,
    /// χ² of the weighted residuals.
    pub chi2: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// χ²/dof.
    pub reduced_chi2: f64,
    /// Points fitted.
    pub points: usize,
    /// `"S_err"` or `"relative"`.
    pub weights: &'static str,
}

impl SpectrumFit {
    /// The fitted curve at `k`.
    pub fn eval(&self, k: f64) -> f64 {
        let q = k * k - self.k0.value * self.k0.value;
        let c = self.xi0.map_or(1.0, |x| {
            x.value * x.value / (4.0 * self.k0.value * self.k0.value)
        });
        self.noise.value / (-self.epsilon.value + c * q * q)
    }
}

/// `F/(−ε + (k² − k0²)²)`, parameters `[ε, k0, F]`.
struct StandardModel;

impl CurveModel for StandardModel {
    fn n_params(&self) -> usize {
        3
    }
    fn value(&self, k: f64, p: &[f64]) -> f64 {
        let q = k * k - p[1] * p[1];
        p[2] / (-p[0] + q * q)
    }
    fn gradient(&self, k: f64, p: &[f64], g: &mut [f64]) {
        let q = k * k - p[1] * p[1];
        let d = -p[0] + q * q;
        g[0] = p[2] / (d * d);
        g[1] = 4.0 * p[2] * q * p[1] / (d * d);
        g[2] = 1.0 / d;
    }
}

/// `F/(−ε + ξ0²(k² − k0²)²/(4k0²))` at fixed ε, parameters `[k0, ξ0, F]`.
struct GoldmanModel {
    epsilon: f64,
}

impl CurveModel for GoldmanModel {
    fn n_params(&self) -> usize {
        3
    }
    fn value(&self, k: f64, p: &[f64]) -> f64 {
        let q = k * k - p[0] * p[0];
        let c = p[1] * p[1] / (4.0 * p[0] * p[0]);
        p[2] / (-self.epsilon + c * q * q)
    }
    fn gradient(&self, k: f64, p: &[f64], g: &mut [f64]) {
        let (k0, xi0, f) = (p[0], p[1], p[2]);
        let q = k * k - k0 * k0;
        let c = xi0 * xi0 / (4.0 * k0 * k0);
        let d = -self.epsilon + c * q * q;
        let dd_dk0 = -2.0 * c / k0 * q * q - 4.0 * c * k0 * q;
        let dd_dxi0 = 2.0 * c / xi0 * q * q;
        g[0] = -f / (d * d) * dd_dk0;
        g[1] = -f / (d * d) * dd_dxi0;
        g[2] = 1.0 / d;
    }
}

/// Fits `form` to `data`.
pub fn fit_spectrum(
    data: &MeasuredSpectrum,
    form: FitForm,
) -> Result<SpectrumFit, SpectrumFitError> {
    let n = data.k.len();
    if n < 4 {
        return Err(SpectrumFitError::TooFewPoints { got: n, need: 4 });
    }
    let peak = find_peak(&data.k, &data.s).map_err(|e| SpectrumFitError::NoPeak(e.to_string()))?;
    let width = peak.fwhm.ok_or_else(|| {
        SpectrumFitError::NoPeak(
            "S does not fall to half its maximum on both sides of the peak".into(),
        )
    })?;
    let weights = match &data.s_err {
        Some(e) => Weights::Absolute(e),
        None => Weights::Relative,
    };
    let wname = if data.s_err.is_some() {
        "S_err"
    } else {
        "relative"
    };
    let k0 = peak.x;
    let est = |r: &FitResult, i: usize| Estimate {
        value: r.params[i],
        error: r.errors[i],
    };
    match form {
        FitForm::Standard => {
            let eps0 = -(width * k0).powi(2);
            let p0 = [eps0, k0, peak.height * -eps0];
            let r = fit_curve(&StandardModel, &data.k, &data.s, weights, &p0)?;
            if r.params[0] >= 0.0 {
                return Err(SpectrumFitError::AboveOnset(r.params[0]));
            }
            Ok(SpectrumFit {
                form: "standard",
                epsilon: est(&r, 0),
                k0: Estimate {
                    value: r.params[1].abs(),
                    error: r.errors[1],
                },
                noise: est(&r, 2),
                xi0: None,
                chi2: r.chi2,
                dof: r.dof,
                reduced_chi2: r.reduced_chi2(),
                points: n,
                weights: wname,
            })
        }
        FitForm::Goldman { epsilon } => {
            if !(epsilon.is_finite() && epsilon < 0.0) {
                return Err(SpectrumFitError::Epsilon(epsilon));
            }
            let c0 = -epsilon / (width * k0).powi(2);
            let p0 = [k0, 2.0 * k0 * c0.sqrt(), peak.height * -epsilon];
            let r = fit_curve(&GoldmanModel { epsilon }, &data.k, &data.s, weights, &p0)?;
            Ok(SpectrumFit {
                form: "goldman",
                epsilon: Estimate {
                    value: epsilon,
                    error: 0.0,
                },
                k0: Estimate {
                    value: r.params[0].abs(),
                    error: r.errors[0],
                },
                noise: est(&r, 2),
                xi0: Some(Estimate {
                    value: r.params[1].abs(),
                    error: r.errors[1],
                }),
                chi2: r.chi2,
                dof: r.dof,
                reduced_chi2: r.reduced_chi2(),
                points: n,
                weights: wname,
            })
        }
    }
}

/// The modes of each shell of `data` per unit box area: its `mode_density`
/// column, or else the k-space area of the annulus between the midpoints to
/// its neighbours over `(2π)²`, `(b_out² − b_in²)/(4π)` (the innermost reaching
/// half a spacing in, the outermost half a spacing out).
fn shell_densities(data: &MeasuredSpectrum) -> Vec<f64> {
    if let Some(d) = &data.mode_density {
        return d.clone();
    }
    let k = &data.k;
    let n = k.len();
    let gap = |i: usize| if n > 1 { k[i + 1] - k[i] } else { k[0] };
    let edge = |i: usize| match i {
        0 => (k[0] - 0.5 * gap(0)).max(0.0),
        i if i == n => k[n - 1] + 0.5 * gap(n.saturating_sub(2)),
        i => 0.5 * (k[i - 1] + k[i]),
    };
    (0..n)
        .map(|i| (edge(i + 1).powi(2) - edge(i).powi(2)) / (4.0 * PI))
        .collect()
}

/// `Σ ρ_i S_i` and `Σ ρ_i² σ_i²` with `σ_i` the absolute errors of `S_i`
/// (`S_err`, or `S_i` times `relative`).
fn shell_sums(data: &MeasuredSpectrum, relative: f64) -> (f64, f64) {
    let rho = shell_densities(data);
    let mut sum = 0.0;
    let mut var = 0.0;
    for (i, (&r, &s)) in rho.iter().zip(&data.s).enumerate() {
        let e = data.s_err.as_ref().map_or(relative * s, |e| e[i]);
        sum += r * s;
        var += (r * e).powi(2);
    }
    (sum, var)
}

/// The mean square of the field behind a 2D radial spectrum,
/// `<ψ²> = ∫ d²k/(2π)² S(k) = Σ_i ρ_i S_i` over its shells, `ρ_i` the
/// shell's modes per unit box area: its `mode_density` column when there is
/// one (`shaken sh spectrum` writes the grid's own count, which makes the sum
/// the run's `<ψ²>` less its `k = 0` mode), else the continuum's count, the
/// k-space area of the annulus from the midpoint to the shell below to the
/// midpoint to the shell above over `(2π)²` (on the README's 64-point grid
/// that is 1.2% high, from the corner shells beyond the Nyquist wavenumber
/// that a square grid fills only in part). The shells in the data are all it
/// sums: give the whole spectrum, not a window around the peak.
///
/// The error treats the shells as independent, with the absolute errors
/// `S_err` or, without them, the fit's relative scatter `√(χ²/dof)` on every
/// shell.
pub fn mean_square(data: &MeasuredSpectrum, fit: &SpectrumFit) -> Estimate {
    let relative = if data.s_err.is_some() {
        0.0
    } else {
        fit.reduced_chi2.sqrt()
    };
    let (value, var) = shell_sums(data, relative);
    Estimate {
        value,
        error: var.sqrt(),
    }
}

/// Fits `form` to `data` and, given the cubic coefficient `g3` the data are
/// assumed to have, returns the bare ε with the renormalised one: in the
/// standard form `ε = ε_R + 3g3<ψ²>` (error: the two in quadrature, their
/// covariance left out; the shift's error is about 1% of the fit's here); in
/// Goldman's form the given ε is the bare one and the fit holds
/// `ε_R = ε − 3g3<ψ²>` fixed. Without `g3`, [`FitReport::epsilon_bare`] is
/// `None` and ε is only the renormalised one.
pub fn fit_report(
    data: &MeasuredSpectrum,
    form: FitForm,
    g3: Option<f64>,
) -> Result<FitReport, SpectrumFitError> {
    if let Some(g) = g3
        && !(g.is_finite() && g >= 0.0)
    {
        return Err(SpectrumFitError::G3(g));
    }
    let g = g3.unwrap_or(0.0);
    let fixed = match form {
        FitForm::Goldman { epsilon } => Some(epsilon),
        FitForm::Standard => None,
    };
    let form = match fixed {
        Some(epsilon) if epsilon.is_finite() => FitForm::Goldman {
            epsilon: epsilon - 3.0 * g * shell_sums(data, 0.0).0,
        },
        _ => form,
    };
    let fit = fit_spectrum(data, form)?;
    let mean_square = mean_square(data, &fit);
    let shift = Estimate {
        value: 3.0 * g * mean_square.value,
        error: 3.0 * g * mean_square.error,
    };
    let (renormalised, bare) = match fixed {
        None => (
            fit.epsilon,
            Estimate {
                value: fit.epsilon.value + shift.value,
                error: fit.epsilon.error.hypot(shift.error),
            },
        ),
        Some(epsilon) => (
            Estimate {
                value: fit.epsilon.value,
                error: shift.error,
            },
            Estimate {
                value: epsilon,
                error: 0.0,
            },
        ),
    };
    Ok(FitReport {
        epsilon_renormalised: renormalised,
        mean_square,
        g3,
        hartree_shift: g3.map(|_| shift),
        epsilon_bare: g3.map(|_| bare),
        fit,
    })
}

/// A fit with the one-loop shift of ε by the cubic term made explicit
/// (module docs): the `--json` output of `shaken sh fit`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    /// The fit (its keys at the top level of the JSON).
    #[serde(flatten)]
    pub fit: SpectrumFit,
    /// The ε of the linear form the data follow, renormalised by the
    /// fluctuations: the fitted ε (standard form), or the fixed one in
    /// Goldman's form (which, with `g3`, is the bare ε less the shift).
    pub epsilon_renormalised: Estimate,
    /// `<ψ²>` of the data ([`mean_square`]).
    pub mean_square: Estimate,
    /// The cubic coefficient assumed (`None`: not given, and no bare ε).
    pub g3: Option<f64>,
    /// The shift `3 g3 <ψ²>` of ε by the fluctuations, to one loop
    /// (`None` without `g3`).
    pub hartree_shift: Option<Estimate>,
    /// The bare `ε = ε_R + 3 g3 <ψ²>` (standard form; the given ε in Goldman's).
    pub epsilon_bare: Option<Estimate>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annuli_are_the_continuum_count() {
        let dk = 0.1;
        let data = MeasuredSpectrum {
            k: (1..20).map(|i| i as f64 * dk).collect(),
            s: vec![1.0; 19],
            s_err: None,
            mode_density: None,
        };
        let rho = shell_densities(&data);
        for (k, r) in data.k.iter().zip(&rho) {
            assert!((r - k * dk / (2.0 * PI)).abs() < 1e-15, "{k}: {r}");
        }
        // S = 1 everywhere: the disc out to 19.5 dk less the one of 0.5 dk, over (2π)².
        let (sum, _) = shell_sums(&data, 0.0);
        let disc = (19.5f64.powi(2) - 0.25) * dk * dk / (4.0 * PI);
        assert!((sum - disc).abs() < 1e-12, "{sum} vs {disc}");
    }

    #[test]
    fn gradients_match_finite_differences() {
        let models: [(&dyn CurveModel, [f64; 3]); 2] = [
            (&StandardModel, [-0.07, 1.1, 0.3]),
            (&GoldmanModel { epsilon: -0.05 }, [1.2, 1.7, 0.4]),
        ];
        for (m, p) in models {
            for &k in &[0.3, 1.0, 1.25, 2.0] {
                let mut g = [0.0; 3];
                m.gradient(k, &p, &mut g);
                for j in 0..3 {
                    let h = 1e-6 * p[j].abs();
                    let (mut a, mut b) = (p, p);
                    a[j] += h;
                    b[j] -= h;
                    let fd = (m.value(k, &a) - m.value(k, &b)) / (2.0 * h);
                    assert!(
                        (g[j] - fd).abs() < 1e-6 * fd.abs().max(1.0),
                        "k={k} j={j}: {} vs {fd}",
                        g[j]
                    );
                }
            }
        }
    }
}
