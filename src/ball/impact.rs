//! The exact impact map of the bouncing ball (`0 < e < 1`), its Jacobian, the
//! periodic orbits without rest found by Newton's method, and the closed form of
//! the orbits with one impact every `n` cycles.
//!
//! **The map.** Between impacts the state is the launch phase `θ` and the launch
//! speed `w ≥ 0` relative to the plate. The flight ([`super::flight`]) lands after
//! `τ`, the first root of
//!
//! ```text
//! F(τ; θ, w) = sin θ + (cos θ + w) τ − τ²/(2Γ) − sin(θ + τ) = 0,
//! ```
//!
//! with relative impact speed `u = cos θ' − (cos θ + w − τ/Γ)`, `θ' = θ + τ`, and
//! the ball leaves again with `w' = e u`. A bounce with small `w'` on the concave
//! part of the gap starts a chattering sequence, summed in closed form by
//! [`super::sim`]; an orbit through such a rest restarts at the take-off phase
//! every period and is superstable (both multipliers 0). The orbits here are the
//! others: fixed points of the `p`-flight map with no rest.
//!
//! **Jacobian of one flight** (derived here). Implicit differentiation of
//! `F = 0`, with `∂F/∂τ = −u`, `∂F/∂θ = cos θ − τ sin θ − cos θ'`, `∂F/∂w = τ`:
//!
//! ```text
//! a = ∂τ/∂θ = (cos θ − cos θ' − τ sin θ)/u,      b = ∂τ/∂w = τ/u,
//! ∂θ'/∂θ = 1 + a,                                 ∂θ'/∂w = b,
//! ∂w'/∂θ = e [sin θ − (1 + a) sin θ' + a/Γ],      ∂w'/∂w = e [b/Γ − b sin θ' − 1].
//! ```
//!
//! Its determinant simplifies to `e w/u`, so around a periodic orbit of `p`
//! flights (where `w_k = e u_k`) the product has determinant `e^(2p)`: the two
//! Floquet multipliers satisfy `λ1 λ2 = e^(2p)`, a complex pair has modulus
//! `e^p < 1`, and stability is lost only through `λ = +1` (saddle-node) or
//! `λ = −1` (period doubling). At `e = 0, w = 0` the first row reduces to the
//! multiplier `τ (1/Γ − sin θ)/u` of [`super::orbit`].
//!
//! **Period-n orbits with one impact per n cycles** (derived here). Take
//! `τ = T = 2πn` and `θ' = θ`. `F = 0` gives the ball's launch velocity
//! `cos θ + w = T/(2Γ)`; it lands with `−T/(2Γ)` on a plate moving at `cos θ`, so
//! `u = cos θ + T/(2Γ)`. Periodicity `w = e u` gives
//!
//! ```text
//! cos θ* = nπ (1 − e) / ((1 + e) Γ),   u* = 2πn / ((1 + e) Γ),   w* = e u*,
//! ```
//!
//! which exists from `Γn = nπ (1 − e)/(1 + e)` on, born in a saddle-node pair
//! `sin θ* = ±sqrt(1 − cos² θ*)`. With `T/u* = (1 + e) Γ` the Jacobian's trace
//! is `1 + e² − (1 + e)² Γ sin θ*` and its determinant `e²`, so
//!
//! ```text
//! λ² − (1 + e² − (1 + e)² Γ sin θ*) λ + e² = 0.
//! ```
//!
//! `λ = +1` at `sin θ* = 0` (the birth); the branch `sin θ* > 0` is stable until
//! `λ = −1`, at `Γ sin θ* = 2 (1 + e²)/(1 + e)²`, i.e.
//!
//! ```text
//! Γpd(n, e)² = (nπ (1 − e)/(1 + e))² + 4 (1 + e²)² / (1 + e)⁴.
//! ```
//!
//! The orbit is physical only while its flight's first contact is the one at
//! `T`; where an earlier contact appears (a grazing, found numerically) it ends.
//! As `e → 0`: `w* → 0`, the multipliers tend to `1 − sqrt(Γ² − n²π²)` and 0,
//! `Γpd → sqrt(4 + n²π²)` (the `e = 0` period doubling), and the grazing tends
//! to the `e = 0` condition that the landing relaunches, `sin θ* = 1/Γ`, i.e.
//! `Γ = sqrt(1 + n²π²)` (the `e = 0` whole-period flight). At small `e`
//! (derived here) the launch is on the concave part, `a0 = sin θ* − 1/Γ < 0`, and
//! the gap `w τ + a0 τ²/2 + cos θ* τ³/6 + …` stays positive after launch iff
//! `a0² < (8/3) w cos θ*`; with `w* ≈ 2πne/Γ`, `cos θ* ≈ nπ/Γ` the grazing is at
//! `Γ sin θ* = 1 − 4πn sqrt(e/3)`, i.e.
//! `Γg ≈ sqrt(1 + n²π²) − 4πn sqrt(e/3)/sqrt(1 + n²π²)`: the period-n orbit
//! reaches down to the `e = 0` whole-period flight as `e^(1/2)`. Above
//! `e ≈ 0.02` (for n = 1) the orbit is physical from its birth.

use super::flight::Arcs;
use super::params::BallParams;
use super::sim::{Ball, Flight, Outcome, Tolerances, advance};
use std::f64::consts::{PI, TAU};

/// A Floquet multiplier, possibly complex.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part (0 for a real multiplier).
    pub im: f64,
}

impl Multiplier {
    /// Modulus.
    pub fn norm(&self) -> f64 {
        self.re.hypot(self.im)
    }
}

impl std::fmt::Display for Multiplier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.im == 0.0 {
            write!(f, "{:.6}", self.re)
        } else {
            write!(f, "{:.6}{:+.6}i", self.re, self.im)
        }
    }
}

/// A 2 × 2 matrix, row-major.
pub type Mat2 = [[f64; 2]; 2];

/// `a · b`.
pub fn mat_mul(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// The eigenvalues of `m`, the one of largest modulus first.
pub fn eigenvalues(m: &Mat2) -> [Multiplier; 2] {
    roots(m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0])
}

/// The roots of `λ² − tr λ + det = 0`, the one of largest modulus first.
pub fn roots(tr: f64, det: f64) -> [Multiplier; 2] {
    let half = 0.5 * tr;
    let disc = half * half - det;
    if disc >= 0.0 {
        let r = disc.sqrt();
        // The larger root without cancellation, the other from the product.
        let big = if half >= 0.0 { half + r } else { half - r };
        let small = if big != 0.0 { det / big } else { 0.0 };
        [
            Multiplier { re: big, im: 0.0 },
            Multiplier { re: small, im: 0.0 },
        ]
    } else {
        let im = (-disc).sqrt();
        [
            Multiplier { re: half, im },
            Multiplier { re: half, im: -im },
        ]
    }
}

/// Jacobian of one flight of the map `(θ, w) → (θ', w' = e u)` (see the module
/// docs), from the flight's launch phase and speed, duration and impact speed.
pub fn flight_jacobian(gamma: f64, e: f64, f: &Flight) -> Mat2 {
    let (t0, tau, u) = (f.takeoff_theta, f.tau, f.impact_speed);
    let t1 = t0 + tau;
    let g = 1.0 / gamma;
    // cos θ − cos θ' = 2 sin((θ + θ')/2) sin(τ/2), exact for short flights.
    let dcos = 2.0 * (t0 + 0.5 * tau).sin() * (0.5 * tau).sin();
    let a = (dcos - tau * t0.sin()) / u;
    let b = tau / u;
    let s1 = t1.sin();
    [
        [1.0 + a, b],
        [
            e * (t0.sin() - (1.0 + a) * s1 + a * g),
            e * (b * g - b * s1 - 1.0),
        ],
    ]
}

/// Product of the flight Jacobians along `flights`, in order.
pub fn monodromy(gamma: f64, e: f64, flights: &[Flight]) -> Mat2 {
    flights.iter().fold([[1.0, 0.0], [0.0, 1.0]], |m, f| {
        mat_mul(&flight_jacobian(gamma, e, f), &m)
    })
}

/// A periodic orbit of the bouncing ball without rest.
#[derive(Debug, Clone, PartialEq)]
pub struct BouncingOrbit {
    /// The flights of one period.
    pub flights: Vec<Flight>,
    /// Period in drive cycles.
    pub period_cycles: u64,
    /// Monodromy matrix of the map of `(θ, w)` over one period.
    pub monodromy: Mat2,
    /// Its eigenvalues, largest modulus first.
    pub multipliers: [Multiplier; 2],
}

/// Runs `p` flights of the ball launched at `theta` with relative speed `w`;
/// `None` if one of them ends on the plate (stick or summed chattering).
fn run_bouncing(
    params: BallParams,
    tol: Tolerances,
    theta: f64,
    w: f64,
    p: usize,
) -> Option<Vec<Flight>> {
    let mut ball = Ball::launched(params, tol, theta, w).ok()?;
    let mut flights = Vec::with_capacity(p);
    for _ in 0..p {
        let f = ball.next_flight().ok()?;
        if f.outcome != Outcome::Relaunch {
            return None;
        }
        flights.push(f);
    }
    Some(flights)
}

/// Newton's method on the `p`-flight impact map for an orbit of `p` flights and
/// `period_cycles` cycles without rest, from the guess `(theta, w)`; `None` if it
/// does not converge to such an orbit.
pub fn bouncing_orbit(
    params: BallParams,
    tol: Tolerances,
    (mut theta, mut w): (f64, f64),
    p: usize,
    period_cycles: u64,
) -> Option<BouncingOrbit> {
    let e = params.restitution;
    for _ in 0..60 {
        let flights = run_bouncing(params, tol, theta, w, p)?;
        let total: f64 = flights.iter().map(|f| f.tau).sum();
        let r_theta = total - TAU * period_cycles as f64;
        let r_w = e * flights[p - 1].impact_speed - w;
        let m = monodromy(params.gamma, e, &flights);
        if r_theta.abs() < 1e-13 && r_w.abs() < 1e-13 * w.max(1.0) {
            return Some(BouncingOrbit {
                flights,
                period_cycles,
                monodromy: m,
                multipliers: eigenvalues(&m),
            });
        }
        // (M − I) δ = −r.
        let (a, b, c, d) = (m[0][0] - 1.0, m[0][1], m[1][0], m[1][1] - 1.0);
        let det = a * d - b * c;
        if det.abs() < 1e-300 || !det.is_finite() {
            return None;
        }
        let dt = (-r_theta * d + b * r_w) / det;
        let dw = (c * r_theta - a * r_w) / det;
        // Damped: a step never moves the phase by more than half a radian.
        let scale = (0.5 / dt.abs().max(1e-300)).min(1.0);
        let (_, th) = advance(0, theta, scale * dt);
        theta = th;
        w = (w + scale * dw).max(0.0);
    }
    None
}

/// The closed-form period-`n` orbit with one impact per `n` cycles on its stable
/// branch (`sin θ* ≥ 0`), if `Γ ≥ nπ(1 − e)/(1 + e)`: launch phase, launch speed,
/// impact speed and the two multipliers. It says nothing about an earlier contact
/// during the flight (see [`first_contact_is_the_periodic_one`]).
pub fn period_n_closed_form(n: u32, e: f64, gamma: f64) -> Option<PeriodN> {
    let n = f64::from(n);
    let c = n * PI * (1.0 - e) / ((1.0 + e) * gamma);
    if !(0.0..=1.0).contains(&c.abs()) {
        return None;
    }
    let s = (1.0 - c * c).sqrt();
    let u = TAU * n / ((1.0 + e) * gamma);
    let tr = 1.0 + e * e - (1.0 + e) * (1.0 + e) * gamma * s;
    Some(PeriodN {
        theta: c.acos(),
        w: e * u,
        u,
        multipliers: roots(tr, e * e),
    })
}

/// The closed-form period-`n` orbit of [`period_n_closed_form`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodN {
    /// Launch phase `θ* = arccos(nπ(1 − e)/((1 + e)Γ))`, in `[0, π/2]`.
    pub theta: f64,
    /// Launch speed relative to the plate, `e u*`.
    pub w: f64,
    /// Impact speed relative to the plate, `2πn/((1 + e)Γ)`.
    pub u: f64,
    /// The two multipliers, largest modulus first.
    pub multipliers: [Multiplier; 2],
}

/// The Γ of the saddle-node birth of the period-`n` orbit, `nπ(1 − e)/(1 + e)`.
pub fn period_n_birth(n: u32, e: f64) -> f64 {
    f64::from(n) * PI * (1.0 - e) / (1.0 + e)
}

/// The Γ where the period-`n` orbit doubles,
/// `sqrt((nπ(1 − e)/(1 + e))² + 4(1 + e²)²/(1 + e)⁴)`.
pub fn period_n_doubling(n: u32, e: f64) -> f64 {
    let b = period_n_birth(n, e);
    let k = 2.0 * (1.0 + e * e) / ((1.0 + e) * (1.0 + e));
    (b * b + k * k).sqrt()
}

/// True if the flight launched at `theta` with speed `w` first meets the plate
/// after `n` whole periods (within `1e-9` rad), i.e. the closed-form orbit is the
/// one the ball follows.
pub fn first_contact_is_the_periodic_one(n: u32, gamma: f64, theta: f64, w: f64) -> bool {
    let gap = super::flight::Gap::new(theta, w, gamma);
    super::flight::first_contact(&gap, &Arcs::new(gamma), 1e-14)
        .is_ok_and(|c| (c.tau - TAU * f64::from(n)).abs() < 1e-9)
}
