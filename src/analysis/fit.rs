//! Weighted nonlinear least squares (Levenberg–Marquardt) with parameter
//! uncertainties.
//!
//! Minimises `χ² = Σ_i [(f(x_i; p) − y_i)/σ_i]²` with the
//! `levenberg-marquardt` crate, then takes the covariance from the Jacobian
//! `J` of the whitened residuals at the optimum, `C = (JᵀJ)⁻¹`. With known
//! absolute errors `σ_i` that is the covariance; when only relative errors are
//! known (`σ_i = |y_i|·s` with unknown `s`), `C` is scaled by the reduced χ²
//! `χ²/(n − p)`, which estimates `s²` from the scatter of the data.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};

/// A model curve `y = f(x; p)` with its gradient in `p`.
pub trait CurveModel {
    /// Number of parameters.
    fn n_params(&self) -> usize;
    /// `f(x; p)`.
    fn value(&self, x: f64, p: &[f64]) -> f64;
    /// `∂f/∂p_j (x; p)` into `grad` (length `n_params`).
    fn gradient(&self, x: f64, p: &[f64], grad: &mut [f64]);
}

/// How the data are weighted.
#[derive(Debug, Clone, Copy)]
pub enum Weights<'a> {
    /// Known absolute standard errors of each `y`.
    Absolute(&'a [f64]),
    /// Equal relative errors of unknown size (residuals divided by `|y|`).
    Relative,
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// `x`, `y` and the errors differ in length.
    #[error("x, y and the errors must have equal lengths ({0}, {1}, {2})")]
    LengthMismatch(usize, usize, usize),
    /// Not enough points for the parameters.
    #[error("{got} points: fitting {params} parameters needs at least {need}")]
    TooFewPoints {
        /// Points given.
        got: usize,
        /// Parameters fitted.
        params: usize,
        /// Points needed.
        need: usize,
    },
    /// A data point is unusable.
    #[error("point {index}: {what}")]
    BadPoint {
        /// Index of the point.
        index: usize,
        /// What is wrong.
        what: String,
    },
    /// The minimiser stopped without converging.
    #[error("the fit did not converge: {0}")]
    NotConverged(String),
    /// The parameters are not determined by the data (singular `JᵀJ`).
    #[error("the parameters are not determined by the data (singular normal matrix)")]
    Singular,
}

/// Result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// Best-fit parameters.
    pub params: Vec<f64>,
    /// One-standard-deviation uncertainties (square roots of the covariance diagonal).
    pub errors: Vec<f64>,
    /// Parameter covariance.
    pub covariance: DMatrix<f64>,
    /// `χ²` at the optimum (of the whitened residuals).
    pub chi2: f64,
    /// Degrees of freedom `n − p`.
    pub dof: usize,
    /// Residual evaluations used by the minimiser.
    pub evaluations: usize,
}

impl FitResult {
    /// `χ²/dof`.
    pub fn reduced_chi2(&self) -> f64 {
        self.chi2 / self.dof as f64
    }
}

struct Problem<'a, M: CurveModel> {
    model: &'a M,
    x: &'a [f64],
    y: &'a [f64],
    inv_sigma: Vec<f64>,
    p: DVector<f64>,
}

impl<M: CurveModel> LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, M> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, p: &DVector<f64>) {
        self.p.copy_from(p);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let p = self.p.as_slice();
        let r = DVector::from_iterator(
            self.x.len(),
            self.x
                .iter()
                .zip(self.y)
                .zip(&self.inv_sigma)
                .map(|((&x, &y), &w)| (self.model.value(x, p) - y) * w),
        );
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.model.n_params();
        let p = self.p.as_slice();
        let mut j = DMatrix::zeros(self.x.len(), n);
        let mut g = vec![0.0; n];
        for (i, (&x, &w)) in self.x.iter().zip(&self.inv_sigma).enumerate() {
            self.model.gradient(x, p, &mut g);
            for (c, gv) in g.iter().enumerate() {
                j[(i, c)] = gv * w;
            }
        }
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// Fits `model` to `(x, y)` from the start `p0`.
pub fn fit_curve<M: CurveModel>(
    model: &M,
    x: &[f64],
    y: &[f64],
    weights: Weights<'_>,
    p0: &[f64],
) -> Result<FitResult, FitError> {
    let np = model.n_params();
    let sig_len = match weights {
        Weights::Absolute(s) => s.len(),
        Weights::Relative => y.len(),
    };
    if x.len() != y.len() || sig_len != y.len() || p0.len() != np {
        return Err(FitError::LengthMismatch(x.len(), y.len(), sig_len));
    }
    if x.len() <= np {
        return Err(FitError::TooFewPoints {
            got: x.len(),
            params: np,
            need: np + 1,
        });
    }
    let mut inv_sigma = Vec::with_capacity(y.len());
    for (i, (&xv, &yv)) in x.iter().zip(y).enumerate() {
        if !xv.is_finite() || !yv.is_finite() {
            return Err(FitError::BadPoint {
                index: i,
                what: format!("({xv}, {yv}) is not finite"),
            });
        }
        let s = match weights {
            Weights::Absolute(s) => s[i],
            Weights::Relative => yv.abs(),
        };
        if !(s.is_finite() && s > 0.0) {
            return Err(FitError::BadPoint {
                index: i,
                what: format!("error {s} must be finite and > 0"),
            });
        }
        inv_sigma.push(1.0 / s);
    }
    let problem = Problem {
        model,
        x,
        y,
        inv_sigma,
        p: DVector::from_column_slice(p0),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(400)
        .minimize(problem);
    if !report.termination.was_successful() {
        return Err(FitError::NotConverged(termination(&report.termination)));
    }
    let (Some(r), Some(j)) = (problem.residuals(), problem.jacobian()) else {
        return Err(FitError::NotConverged(
            "non-finite residuals at the optimum".into(),
        ));
    };
    let chi2 = r.norm_squared();
    let dof = x.len() - np;
    let mut cov = (j.transpose() * &j)
        .try_inverse()
        .ok_or(FitError::Singular)?;
    if matches!(weights, Weights::Relative) {
        cov *= chi2 / dof as f64;
    }
    let errors: Vec<f64> = cov.diagonal().iter().map(|v| v.max(0.0).sqrt()).collect();
    if errors.iter().any(|e| !e.is_finite()) {
        return Err(FitError::Singular);
    }
    Ok(FitResult {
        params: problem.p.as_slice().to_vec(),
        errors,
        covariance: cov,
        chi2,
        dof,
        evaluations: report.number_of_evaluations,
    })
}

/// Why the minimiser stopped, in words.
fn termination(t: &levenberg_marquardt::TerminationReason) -> String {
    use levenberg_marquardt::TerminationReason as T;
    match t {
        T::User(what) | T::Numerical(what) => {
            format!("the model or its Jacobian became non-finite ({what})")
        }
        T::LostPatience => "too many function evaluations without converging".into(),
        T::NoImprovementPossible(what) => {
            format!("no further improvement possible at machine precision ({what})")
        }
        T::NoParameters => "no parameters to fit".into(),
        T::NoResiduals => "no data points".into(),
        T::WrongDimensions(what) => format!("inconsistent sizes ({what})"),
        T::ResidualsZero | T::Orthogonal | T::Converged { .. } => "converged".into(),
    }
}

/// A straight line `y = intercept + slope·x` fitted by weighted least squares.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Line {
    /// Slope.
    pub slope: f64,
    /// Its standard error.
    pub slope_err: f64,
    /// Intercept at `x = 0`.
    pub intercept: f64,
    /// Its standard error.
    pub intercept_err: f64,
    /// Covariance of slope and intercept.
    pub covariance: f64,
    /// `χ²` of the residuals (weighted by the errors given, else by their scatter).
    pub chi2: f64,
    /// Degrees of freedom `n − 2`.
    pub dof: usize,
}

impl Line {
    /// Where the line crosses `y = 0`, with its standard error from the
    /// covariance of the two parameters.
    pub fn root(&self) -> (f64, f64) {
        let x0 = -self.intercept / self.slope;
        // x0 = −a/b: ∂x0/∂a = −1/b, ∂x0/∂b = a/b².
        let (da, db) = (
            -1.0 / self.slope,
            self.intercept / (self.slope * self.slope),
        );
        let var = da * da * self.intercept_err.powi(2)
            + db * db * self.slope_err.powi(2)
            + 2.0 * da * db * self.covariance;
        (x0, var.max(0.0).sqrt())
    }
}

/// Fits `y = a + b x`. With `sigma` (absolute errors of `y`) the parameter
/// errors are those errors propagated; without, every point gets the error
/// that makes `χ²/dof = 1`. Needs two distinct `x` (three without `sigma`).
pub fn fit_line(x: &[f64], y: &[f64], sigma: Option<&[f64]>) -> Result<Line, FitError> {
    let n = x.len();
    let ns = sigma.map_or(n, <[f64]>::len);
    if y.len() != n || ns != n {
        return Err(FitError::LengthMismatch(n, y.len(), ns));
    }
    let need = if sigma.is_some() { 2 } else { 3 };
    if n < need {
        return Err(FitError::TooFewPoints {
            got: n,
            params: 2,
            need,
        });
    }
    let w: Vec<f64> = match sigma {
        Some(s) => {
            if let Some(i) = s.iter().position(|e| !(e.is_finite() && *e > 0.0)) {
                return Err(FitError::BadPoint {
                    index: i,
                    what: format!("error {} is not a positive number", s[i]),
                });
            }
            s.iter().map(|e| 1.0 / (e * e)).collect()
        }
        None => vec![1.0; n],
    };
    if let Some(i) = (0..n).position(|i| !(x[i].is_finite() && y[i].is_finite())) {
        return Err(FitError::BadPoint {
            index: i,
            what: format!("({}, {}) is not finite", x[i], y[i]),
        });
    }
    let sw: f64 = w.iter().sum();
    let sx: f64 = w.iter().zip(x).map(|(w, x)| w * x).sum();
    let sy: f64 = w.iter().zip(y).map(|(w, y)| w * y).sum();
    let sxx: f64 = w.iter().zip(x).map(|(w, x)| w * x * x).sum();
    let sxy: f64 = w.iter().zip(x).zip(y).map(|((w, x), y)| w * x * y).sum();
    let det = sw * sxx - sx * sx;
    if det.is_nan() || det <= 1e-300 * sw * sxx.max(1e-300) {
        return Err(FitError::Singular);
    }
    let slope = (sw * sxy - sx * sy) / det;
    let intercept = (sxx * sy - sx * sxy) / det;
    let chi2: f64 = (0..n)
        .map(|i| w[i] * (y[i] - intercept - slope * x[i]).powi(2))
        .sum();
    let dof = n - 2;
    let scale = if sigma.is_some() {
        1.0
    } else {
        chi2 / dof as f64
    };
    Ok(Line {
        slope,
        slope_err: (scale * sw / det).sqrt(),
        intercept,
        intercept_err: (scale * sxx / det).sqrt(),
        covariance: -scale * sx / det,
        chi2,
        dof,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y = a·exp(−b x).
    struct Decay;
    impl CurveModel for Decay {
        fn n_params(&self) -> usize {
            2
        }
        fn value(&self, x: f64, p: &[f64]) -> f64 {
            p[0] * (-p[1] * x).exp()
        }
        fn gradient(&self, x: f64, p: &[f64], g: &mut [f64]) {
            let e = (-p[1] * x).exp();
            g[0] = e;
            g[1] = -p[0] * x * e;
        }
    }

    /// Straight line: the covariance has a closed form to check against.
    struct Line;
    impl CurveModel for Line {
        fn n_params(&self) -> usize {
            2
        }
        fn value(&self, x: f64, p: &[f64]) -> f64 {
            p[0] + p[1] * x
        }
        fn gradient(&self, x: f64, _p: &[f64], g: &mut [f64]) {
            g[0] = 1.0;
            g[1] = x;
        }
    }

    #[test]
    fn recovers_exact_parameters() {
        let x: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = x.iter().map(|&v| 2.5 * (-1.3 * v).exp()).collect();
        let sig = vec![0.01; x.len()];
        let f = fit_curve(&Decay, &x, &y, Weights::Absolute(&sig), &[1.0, 0.5]).unwrap();
        assert!(
            (f.params[0] - 2.5).abs() < 1e-8 && (f.params[1] - 1.3).abs() < 1e-8,
            "{f:?}"
        );
        assert!(f.chi2 < 1e-12);
    }

    #[test]
    fn line_covariance_matches_closed_form() {
        // For y = a + b x with equal σ: Var(b) = σ²/Σ(x − x̄)², Var(a) = σ² Σx²/(n Σ(x − x̄)²).
        let x: Vec<f64> = (0..11).map(f64::from).collect();
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| 1.0 + 2.0 * v + if i % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let sig = vec![0.2; x.len()];
        let f = fit_curve(&Line, &x, &y, Weights::Absolute(&sig), &[0.0, 0.0]).unwrap();
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let sxx: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
        let sx2: f64 = x.iter().map(|v| v * v).sum();
        assert!((f.errors[1] - 0.2 / sxx.sqrt()).abs() < 1e-10);
        assert!((f.errors[0] - 0.2 * (sx2 / (n * sxx)).sqrt()).abs() < 1e-10);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let e = fit_curve(
            &Line,
            &[0.0, 1.0],
            &[0.0, 1.0],
            Weights::Relative,
            &[0.0, 0.0],
        );
        assert!(matches!(e, Err(FitError::TooFewPoints { got: 2, .. })));
        let e = fit_curve(
            &Line,
            &[0.0, 1.0, 2.0],
            &[1.0, f64::NAN, 1.0],
            Weights::Relative,
            &[0.0, 0.0],
        );
        assert!(matches!(e, Err(FitError::BadPoint { index: 1, .. })));
        let e = fit_curve(
            &Line,
            &[0.0, 1.0, 2.0],
            &[0.0, 1.0, 1.0],
            Weights::Relative,
            &[0.0, 0.0],
        );
        assert!(matches!(e, Err(FitError::BadPoint { index: 0, .. })));
    }

    /// Exact data on a line, and the root's error against a Monte Carlo-free
    /// closed form: with errors σ at x = ±1 the root of y = 1 + 2x is −½.
    #[test]
    fn line_through_points() {
        let x = [-1.0, 0.0, 1.0, 2.0];
        let y: Vec<f64> = x.iter().map(|x| 1.0 + 2.0 * x).collect();
        let l = fit_line(&x, &y, Some(&[0.1; 4])).unwrap();
        assert!((l.slope - 2.0).abs() < 1e-12 && (l.intercept - 1.0).abs() < 1e-12);
        assert!(l.chi2 < 1e-20 && l.dof == 2);
        // Four equal weights 100 at x̄ = ½: var(b) = 1/(100 Σ(x − x̄)²) = 1/500.
        assert!((l.slope_err - (1.0f64 / 500.0).sqrt()).abs() < 1e-12);
        let (x0, e0) = l.root();
        assert!((x0 + 0.5).abs() < 1e-12 && e0 > 0.0);
        assert!(fit_line(&[1.0, 1.0], &[0.0, 1.0], Some(&[1.0, 1.0])).is_err());
    }
}
