//! Means of correlated time series with honest errors.
//!
//! Successive samples of a simulation are correlated, so the naive standard
//! error `s/√N` understates the error of their mean by `√(2τ_int)`, where
//! `τ_int = ½ + Σ_{t≥1} ρ(t)` is the integrated autocorrelation time in
//! samples (ρ the normalised autocorrelation). The sum is cut at the first
//! window `W ≥ c·τ_int(W)` (Sokal's automatic window, `c` = [`WINDOW_C`]),
//! beyond which the estimate of ρ is mostly noise; `τ_int` is never taken
//! below ½ (anticorrelated samples do not make a mean more precise than
//! independent ones, and treating them so would be a bet on the estimate).

/// Sokal's window constant: the sum of ρ stops at `W ≥ c·τ_int(W)`.
pub const WINDOW_C: f64 = 5.0;

/// The mean of a time series and its error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SeriesMean {
    /// The mean.
    pub mean: f64,
    /// Its standard error, `√(var · 2τ_int / N)`.
    pub error: f64,
    /// Integrated autocorrelation time in samples (≥ ½).
    pub tau_int: f64,
    /// Samples.
    pub samples: usize,
}

/// Normalised autocorrelation `ρ(t)`, `t = 0..=max_lag`, of `x` about its mean
/// (NaN for a constant series or one shorter than two samples).
pub fn autocorrelation(x: &[f64], max_lag: usize) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![f64::NAN; max_lag + 1];
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let c0 = d.iter().map(|v| v * v).sum::<f64>() / n as f64;
    (0..=max_lag)
        .map(|t| {
            if t >= n || c0 <= 0.0 {
                return f64::NAN;
            }
            let c: f64 = d[..n - t].iter().zip(&d[t..]).map(|(a, b)| a * b).sum();
            c / n as f64 / c0
        })
        .collect()
}

/// The mean of `x` with its error from the integrated autocorrelation time.
pub fn series_mean(x: &[f64]) -> SeriesMean {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return SeriesMean {
            mean,
            error: f64::NAN,
            tau_int: f64::NAN,
            samples: n,
        };
    }
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let rho = autocorrelation(x, n / 2);
    let mut tau = 0.5;
    for (w, r) in rho.iter().enumerate().skip(1) {
        if !r.is_finite() {
            break;
        }
        tau += r;
        if w as f64 >= WINDOW_C * tau {
            break;
        }
    }
    let tau = tau.max(0.5);
    SeriesMean {
        mean,
        error: (var * 2.0 * tau / n as f64).sqrt(),
        tau_int: tau,
        samples: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;

    /// An AR(1) series `x_{n+1} = a x_n + √(1−a²) ξ` has unit variance and
    /// `τ_int = ½ (1 + a)/(1 − a)`.
    #[test]
    fn ar1_tau_and_error() {
        let a: f64 = 0.8;
        let mut rng = Pcg64::seed_from_u64(7);
        let mut gauss = || -> f64 { StandardNormal.sample(&mut rng) };
        let n = 200_000;
        let mut x = Vec::with_capacity(n);
        let mut v = 0.0;
        for _ in 0..n {
            v = a * v + (1.0 - a * a).sqrt() * gauss();
            x.push(v);
        }
        let m = series_mean(&x);
        let tau = 0.5 * (1.0 + a) / (1.0 - a);
        assert!(
            (m.tau_int - tau).abs() < 0.1 * tau,
            "τ_int {} vs {tau}",
            m.tau_int
        );
        let err = (2.0 * tau / n as f64).sqrt();
        assert!(
            (m.error - err).abs() < 0.1 * err,
            "error {} vs {err}",
            m.error
        );
        assert!(m.mean.abs() < 4.0 * err);
    }

    #[test]
    fn independent_samples_give_the_naive_error() {
        let x: Vec<f64> = (0..1000)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let m = series_mean(&x);
        assert_eq!(m.tau_int, 0.5);
        assert!((m.error - (1000.0_f64 / 999.0 / 1000.0).sqrt()).abs() < 1e-12);
    }
}
