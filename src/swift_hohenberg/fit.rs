//! Fitting the linear Swift–Hohenberg structure factor to a measured,
//! radially averaged spectrum.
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
}

impl MeasuredSpectrum {
    /// Reads a `k,S[,S_err]` CSV file (see [`MeasuredSpectrum::from_table`]).
    pub fn read(path: &Path) -> Result<Self, SpectrumFitError> {
        Self::from_table(&Table::read(path)?)
    }

    /// Takes the columns `k`, `S` and optionally `S_err` of a table (any order,
    /// other columns ignored). Rows with `k = 0` (the mean mode) are dropped and
    /// rows are sorted by `k`.
    pub fn from_table(table: &Table) -> Result<Self, SpectrumFitError> {
        let col = |name: &'static str| table.columns.iter().position(|n| n == name);
        let missing = |name| SpectrumFitError::MissingColumn(name, table.columns.clone());
        let ik = col("k").ok_or_else(|| missing("k"))?;
        let is = col("S").ok_or_else(|| missing("S"))?;
        let ie = col("S_err");
        let mut rows: Vec<(f64, f64, f64)> = Vec::new();
        for (i, r) in table.rows.iter().enumerate() {
            let row = i + 1;
            let (k, s) = (r[ik], r[is]);
            let e = ie.map_or(1.0, |j| r[j]);
            if !(k.is_finite() && s.is_finite() && e.is_finite()) {
                return Err(SpectrumFitError::BadRow {
                    row,
                    what: format!("k = {k}, S = {s}, S_err = {e}: values must be finite"),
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
                rows.push((k, s, e));
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Self {
            k: rows.iter().map(|r| r.0).collect(),
            s: rows.iter().map(|r| r.1).collect(),
            s_err: ie.map(|_| rows.iter().map(|r| r.2).collect()),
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

#[cfg(test)]
mod tests {
    use super::*;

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
