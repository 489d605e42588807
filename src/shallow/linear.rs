//! Floquet analysis of the model linearised about the flat layer.
//!
//! A mode `h = 1 + a(t) cos(k·x)`, `u = b(t) k̂ sin(k·x)` obeys, in model units
//! (length h₀, time 1/f, so g = 1/f*²),
//!
//! ```text
//! flight  (T_f cycles):  a' = −k b,  b' = c² k a − ν k² b
//! impact  (landing):     b ← r b + K w tanh(k) a
//! contact (T_c cycles):  a' = −k b,  b' = c² k a − (μ N(t)/ε + ν k²) b
//! ```
//!
//! for each flight of the inelastic ball's orbit in turn (T_c = 0 when the
//! layer leaves again at once), N(t) = g(1 − Γ sin 2πt) the normal load on the
//! plate and ε the slip speed below which the Coulomb friction is
//! regularised (its slope at u = 0 is μN/ε).
//!
//! The flight has constant coefficients and is integrated exactly (2 × 2
//! matrix exponential); so is the contact without friction, and with friction
//! in pieces of constant drag. The product of the three maps
//! is the monodromy matrix over one period P of the orbit; its eigenvalue of
//! largest modulus is the Floquet multiplier μ(k), the growth per cycle is
//! ln|μ|/P, and μ < −1 is the period-doubling instability (f/2 for P = 1).

use super::{Cycle, ShallowError};

/// A 2 × 2 real matrix, row major.
pub type Mat2 = [[f64; 2]; 2];

fn mul(a: &Mat2, b: &Mat2) -> Mat2 {
    let mut c = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

/// Floquet multiplier of one mode: the dominant eigenvalue of the monodromy
/// over one period of the layer's orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part (zero for a real multiplier).
    pub im: f64,
    /// Period of the orbit it spans, in drive cycles.
    pub period: u64,
}

impl Multiplier {
    /// Modulus |μ|.
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }
    /// Growth rate per drive cycle, ln|μ| / period.
    pub fn growth_rate(&self) -> f64 {
        self.modulus().ln() / self.period as f64
    }
    /// True for a real negative multiplier: the mode changes sign every period
    /// of the orbit, a standing wave at f/(2 × period) (f/2 on period-1 orbits).
    pub fn is_subharmonic(&self) -> bool {
        self.im == 0.0 && self.re < 0.0
    }
    /// Period of the standing wave in drive cycles: twice the orbit's period for
    /// a negative multiplier, the orbit's period for a positive one, `None` for
    /// a complex pair (no standing wave locked to the drive).
    pub fn pattern_period(&self) -> Option<u64> {
        if self.im != 0.0 {
            None
        } else if self.re < 0.0 {
            Some(2 * self.period)
        } else {
            Some(self.period)
        }
    }
}

/// A pattern period for messages: `2 cycles (f/2)`, `1 cycle (f)`, or that a
/// complex multiplier locks no standing wave to the drive.
pub fn describe_pattern_period(period: Option<u64>) -> String {
    match period {
        Some(1) => "1 cycle (f)".to_string(),
        Some(p) => format!("{p} cycles (f/{p})"),
        None => "none (complex multiplier: no standing wave locked to the drive)".to_string(),
    }
}

fn dominant(m: &Mat2) -> Multiplier {
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        let (l1, l2) = (0.5 * tr + s, 0.5 * tr - s);
        let re = if l1.abs() >= l2.abs() { l1 } else { l2 };
        Multiplier {
            re,
            im: 0.0,
            period: 1,
        }
    } else {
        Multiplier {
            re: 0.5 * tr,
            im: (-disc).sqrt(),
            period: 1,
        }
    }
}

impl Cycle {
    /// Map of an impact at speed `w` on (a, b).
    pub fn impact_map(&self, k: f64, w: f64) -> Mat2 {
        [
            [1.0, 0.0],
            [self.lateral * w * k.tanh(), self.impact_memory],
        ]
    }

    /// Exact map on (a, b) of a stretch of duration `t` with squared sound
    /// speed `c2` and velocity decay `rate`: a' = −k b, b' = c² k a − rate · b,
    /// i.e. exp(A t) with A = [[0, −k], [c²k, −rate]], from
    /// exp(At) = e^{−rate t/2} [C I + S (A + rate/2 I)], C = cosh qt, S = sinh(qt)/q,
    /// q² = rate²/4 − c²k² (cos and sin for q² < 0).
    pub fn drift_map(k: f64, c2: f64, rate: f64, t: f64) -> Mat2 {
        let q2 = 0.25 * rate * rate - c2 * k * k;
        let (cc, ss) = if q2 > 1e-12 {
            let q = q2.sqrt();
            // cosh and sinh scaled by e^{−qt} to avoid overflow for large rate·t.
            let em = (-2.0 * q * t).exp();
            (0.5 * (1.0 + em), 0.5 * (1.0 - em) / q)
        } else if q2 < -1e-12 {
            let q = (-q2).sqrt();
            ((q * t).cos(), (q * t).sin() / q)
        } else {
            (1.0, t)
        };
        let scale = if q2 > 1e-12 {
            (-(0.5 * rate - q2.sqrt()) * t).exp()
        } else {
            (-0.5 * rate * t).exp()
        };
        let h = 0.5 * rate;
        [
            [scale * (cc + ss * h), -scale * ss * k],
            [scale * ss * c2 * k, scale * (cc + ss * (h - rate))],
        ]
    }

    /// Exact map of a flight of `t` cycles on (a, b).
    pub fn flight_map(&self, k: f64, t: f64) -> Mat2 {
        Self::drift_map(k, self.sound2, self.viscosity * k * k, t)
    }

    /// Map of `t` cycles on the plate from the landing at drive phase
    /// `landing`, on (a, b): the linearised Coulomb drag μ(g + z̈_p)/ε varies
    /// with the plate's acceleration, so the stretch is cut into
    /// [`CONTACT_STEPS`] pieces, each exact with its load averaged exactly
    /// ([`Cycle::coulomb_rate`]); without friction one exact map.
    pub fn contact_map(&self, k: f64, landing: f64, t: f64) -> Mat2 {
        let nu = self.viscosity * k * k;
        if self.mu == 0.0 || t <= 0.0 {
            return Self::drift_map(k, self.sound2, nu, t);
        }
        let dt = t / CONTACT_STEPS as f64;
        let mut m = [[1.0, 0.0], [0.0, 1.0]];
        for i in 0..CONTACT_STEPS {
            let t0 = landing + i as f64 * dt;
            let rate = self.coulomb_rate(t0, t0 + dt) + nu;
            m = mul(&Self::drift_map(k, self.sound2, rate, dt), &m);
        }
        m
    }

    /// Monodromy over one period of the orbit, starting at the first take-off:
    /// flight, impact and contact of each segment in turn.
    pub fn monodromy(&self, k: f64) -> Mat2 {
        let mut m = [[1.0, 0.0], [0.0, 1.0]];
        for s in &self.segments {
            m = mul(&self.flight_map(k, s.flight), &m);
            m = mul(&self.impact_map(k, s.impact_speed), &m);
            m = mul(&self.contact_map(k, s.landing, s.contact), &m);
        }
        m
    }

    /// Dominant Floquet multiplier of wavenumber `k` (units 1/h₀) over one
    /// period of the orbit.
    pub fn multiplier(&self, k: f64) -> Multiplier {
        let mut m = dominant(&self.monodromy(k));
        m.period = self.period_cycles;
        m
    }
}

/// Pieces of a contact stretch in [`Cycle::contact_map`] with friction.
pub const CONTACT_STEPS: usize = 32;

/// Wavenumber of largest |μ| on [10⁻³ k_max, k_max], found on a grid of 300
/// logarithmically spaced wavenumbers (long waves matter at small f*) and refined
/// by golden-section search between the grid neighbours; returns (k, μ).
pub fn most_unstable(cycle: &Cycle, k_max: f64) -> (f64, Multiplier) {
    let n = 300;
    let k_min = 1e-3 * k_max;
    let ratio = (k_max / k_min).powf(1.0 / (n - 1) as f64);
    let f = |k: f64| cycle.multiplier(k).modulus();
    let ks: Vec<f64> = (0..n).map(|i| k_min * ratio.powi(i as i32)).collect();
    let mut best = (0, f64::NEG_INFINITY);
    for (i, &k) in ks.iter().enumerate() {
        let m = f(k);
        if m > best.1 {
            best = (i, m);
        }
    }
    let (mut lo, mut hi) = (ks[best.0.saturating_sub(1)], ks[(best.0 + 1).min(n - 1)]);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (x1, x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if f(x1) > f(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let k = 0.5 * (lo + hi);
    (k, cycle.multiplier(k))
}

/// One point of the neutral curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeutralPoint {
    /// Wavenumber (units 1/h₀).
    pub k: f64,
    /// Smallest Γ at which the mode is marginal (|μ| = 1), if any below Γ_max.
    pub gamma_c: Option<f64>,
    /// True if the marginal multiplier is −1 (f/2 instability).
    pub subharmonic: bool,
}

/// The layer's cycle at each Γ of a scan grid: `GAMMA_MIN`, then steps of
/// `d_gamma` up to `GAMMA_MAX`. Built once and shared by every wavenumber.
pub fn gamma_grid(base: &super::ShallowParams, d_gamma: f64) -> Result<Vec<Cycle>, ShallowError> {
    crate::error::require(
        "d_gamma",
        d_gamma,
        "0 < d_gamma <= 0.5",
        d_gamma > 0.0 && d_gamma <= 0.5,
    )?;
    let n = ((GAMMA_MAX - GAMMA_MIN) / d_gamma).ceil() as usize;
    (0..=n)
        .map(|i| {
            let gamma = (GAMMA_MIN + d_gamma * i as f64).min(GAMMA_MAX);
            Cycle::new(&super::ShallowParams { gamma, ..*base })
        })
        .collect()
}

/// First crossing of `excess(Γ) = 0` from below on the grid, refined by
/// bisection to 1e−9 in Γ; `None` if `excess` stays ≤ 0.
fn first_crossing(
    base: &super::ShallowParams,
    grid: &[Cycle],
    excess: impl Fn(&Cycle) -> f64,
) -> Result<Option<f64>, ShallowError> {
    let Some(first) = grid.first() else {
        return Ok(None);
    };
    if excess(first) > 0.0 {
        return Err(ShallowError::UnstableAtStart {
            k: f64::NAN,
            gamma: first.gamma,
        });
    }
    for w in grid.windows(2) {
        if excess(&w[1]) > 0.0 {
            let (mut lo, mut hi) = (w[0].gamma, w[1].gamma);
            while hi - lo > 1e-9 {
                let mid = 0.5 * (lo + hi);
                if excess(&Cycle::new(&super::ShallowParams {
                    gamma: mid,
                    ..*base
                })?) > 0.0
                {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Ok(Some(hi));
        }
    }
    Ok(None)
}

/// Smallest Γ ≤ [`GAMMA_MAX`] at which mode `k` is unstable, on a precomputed
/// [`gamma_grid`].
pub fn neutral_gamma(
    base: &super::ShallowParams,
    grid: &[Cycle],
    k: f64,
) -> Result<NeutralPoint, ShallowError> {
    let gamma_c =
        first_crossing(base, grid, |c| c.multiplier(k).modulus() - 1.0).map_err(|e| match e {
            ShallowError::UnstableAtStart { gamma, .. } => {
                ShallowError::UnstableAtStart { k, gamma }
            }
            other => other,
        })?;
    let subharmonic = match gamma_c {
        Some(g) => Cycle::new(&super::ShallowParams { gamma: g, ..*base })?
            .multiplier(k)
            .is_subharmonic(),
        None => false,
    };
    Ok(NeutralPoint {
        k,
        gamma_c,
        subharmonic,
    })
}

/// Largest Γ of neutral-curve scans: below the ball's first period doubling
/// (Γ ≈ 3.72), so that the scanned orbits are period 1.
pub const GAMMA_MAX: f64 = 3.7;

/// Smallest Γ the neutral-curve scan starts from.
pub const GAMMA_MIN: f64 = 1.0 + 1e-6;

/// The neutral curve Γc(k) on the wavenumbers `ks`, in parallel.
pub fn neutral_curve(
    base: &super::ShallowParams,
    ks: &[f64],
    d_gamma: f64,
) -> Result<Vec<NeutralPoint>, ShallowError> {
    use rayon::prelude::*;
    let grid = gamma_grid(base, d_gamma)?;
    ks.par_iter()
        .map(|&k| neutral_gamma(base, &grid, k))
        .collect()
}

/// Onset of the instability: the minimum of the neutral curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Onset {
    /// Critical wavenumber (units 1/h₀).
    pub k_c: f64,
    /// Critical Γ.
    pub gamma_c: f64,
    /// True if the critical multiplier is −1 (f/2).
    pub subharmonic: bool,
}

/// The minimum of Γc(k) over (0, `k_max`]: the first Γ at which the fastest
/// mode ([`most_unstable`]) has |μ| = 1, found on a Γ grid of step `d_gamma`
/// and bisected; k_c is the fastest mode there. `None` if no mode becomes
/// unstable below [`GAMMA_MAX`].
pub fn onset(
    base: &super::ShallowParams,
    k_max: f64,
    d_gamma: f64,
) -> Result<Option<Onset>, ShallowError> {
    let grid = gamma_grid(base, d_gamma)?;
    let Some(gamma_c) = first_crossing(base, &grid, |c| most_unstable(c, k_max).1.modulus() - 1.0)?
    else {
        return Ok(None);
    };
    let (k_c, m) = most_unstable(
        &Cycle::new(&super::ShallowParams {
            gamma: gamma_c,
            ..*base
        })?,
        k_max,
    );
    Ok(Some(Onset {
        k_c,
        gamma_c,
        subharmonic: m.is_subharmonic(),
    }))
}
