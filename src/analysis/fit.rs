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
}
