//! Exact free flights of a ball over the plate `z_p = sin θ` (units: length `A`,
//! angle `θ = ωt`, so gravity is `1/Γ`).
//!
//! A flight launched at phase `θ0` with velocity `w` relative to the plate has the
//! gap
//!
//! ```text
//! G(τ) = w τ − τ²/(2Γ) + 2 sin θ0 sin²(τ/2) + cos θ0 (τ − sin τ),
//! G''(τ) = sin(θ0 + τ) − 1/Γ,
//! ```
//!
//! written so that nothing cancels for short flights. `G''` changes sign only
//! where `sin θ = 1/Γ`, at `θa = arcsin(1/Γ)` and `θb = π − θa` (mod 2π): the gap
//! is convex on `(θa, θb)` and concave elsewhere. On each such arc `G'` is
//! monotone, so the first contact on an arc is bracketed exactly:
//!
//! - concave arc with `G(s) ≥ 0`: a root exists iff `G(e) ≤ 0`, and it is unique
//!   after the arc's maximum;
//! - convex arc: if `G'(s) ≥ 0` there is none; otherwise either `G(e) ≤ 0` (one
//!   root), or the minimum `m` (where `G' = 0`) decides: a root in `[s, m]` iff
//!   `G(m) ≤ 0`. A grazing contact is the case `G(m) = 0` and is never stepped over.
//!
//! On a monotone bracket Newton's method started on the correct side converges
//! monotonically (from the left on a convex arc, from the right on a concave
//! one); a bisection guard keeps it inside the bracket and bisects only when a
//! step leaves it. The work per flight is bounded by the number of arcs it spans.

use std::f64::consts::{PI, TAU};

/// `τ − sin τ` without cancellation for small `τ` (`sin_t` is `sin τ`, used only
/// where the direct difference is accurate).
fn tau_minus_sin(t: f64, sin_t: f64) -> f64 {
    if t.abs() < 1.0 {
        // Σ (−1)^(k+1) τ^(2k+1)/(2k+1)!, k = 1..8: the first omitted term is below
        // 1e-17 of the sum for |τ| < 1.
        const INV_FACT: [f64; 8] = [
            1.0 / 6.0,
            1.0 / 120.0,
            1.0 / 5040.0,
            1.0 / 362_880.0,
            1.0 / 39_916_800.0,
            1.0 / 6_227_020_800.0,
            1.0 / 1_307_674_368_000.0,
            1.0 / 355_687_428_096_000.0,
        ];
        let t2 = t * t;
        let poly = INV_FACT.iter().rev().fold(0.0, |acc, &c| c - t2 * acc);
        t * t2 * poly
    } else {
        t - sin_t
    }
}

/// The gap between ball and plate during one flight.
#[derive(Debug, Clone, Copy)]
pub struct Gap {
    /// Launch phase in radians, in `[0, 2π)`.
    pub theta0: f64,
    /// Launch velocity relative to the plate (units `Aω`), `≥ 0`.
    pub w: f64,
    /// `1/Γ`: gravity in these units.
    pub inv_gamma: f64,
    sin0: f64,
    cos0: f64,
}

impl Gap {
    /// The gap of a flight launched at `theta0` with relative velocity `w`.
    pub fn new(theta0: f64, w: f64, gamma: f64) -> Self {
        let (sin0, cos0) = theta0.sin_cos();
        Self {
            theta0,
            w,
            inv_gamma: 1.0 / gamma,
            sin0,
            cos0,
        }
    }

    /// `G(τ)`.
    pub fn value(&self, t: f64) -> f64 {
        let (sh, ch) = (0.5 * t).sin_cos();
        self.w * t - 0.5 * self.inv_gamma * t * t
            + 2.0 * self.sin0 * sh * sh
            + self.cos0 * tau_minus_sin(t, 2.0 * sh * ch)
    }

    /// `G'(τ)`: ball velocity minus plate velocity.
    pub fn slope(&self, t: f64) -> f64 {
        let s = (0.5 * t).sin();
        self.w - self.inv_gamma * t + self.sin0 * t.sin() + 2.0 * self.cos0 * s * s
    }

    /// `G(τ)` and `G'(τ)` sharing the trigonometry.
    fn value_slope(&self, t: f64) -> (f64, f64) {
        let (sh, ch) = (0.5 * t).sin_cos();
        let s2 = sh * sh;
        let sin_t = 2.0 * sh * ch;
        let v = self.w * t - 0.5 * self.inv_gamma * t * t
            + 2.0 * self.sin0 * s2
            + self.cos0 * tau_minus_sin(t, sin_t);
        let d = self.w - self.inv_gamma * t + self.sin0 * sin_t + 2.0 * self.cos0 * s2;
        (v, d)
    }

    /// Height of the ball above the plate's mid-point, `z_b(τ)`, in units of `A`.
    pub fn height(&self, t: f64) -> f64 {
        self.sin0 + (self.w + self.cos0) * t - 0.5 * self.inv_gamma * t * t
    }

    /// `G''(τ)`: relative acceleration.
    pub fn curvature(&self, t: f64) -> f64 {
        (self.theta0 + t).sin() - self.inv_gamma
    }
}

/// A located contact: flight duration and the speed of impact relative to the plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Flight duration `τ` in radians.
    pub tau: f64,
    /// Relative impact speed `−G'(τ) ≥ 0` in units of `Aω`.
    pub speed: f64,
    /// Newton and bisection iterations spent.
    pub iterations: u32,
}

/// Why no contact was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlightError {
    /// The flight spans more arcs than any flight launched this way can (a
    /// non-finite input or an absurd Γ).
    Unbounded,
}

/// Take-off and curvature-change phases for a given Γ > 1.
#[derive(Debug, Clone, Copy)]
pub struct Arcs {
    /// `θa = arcsin(1/Γ)`: take-off phase; the gap turns convex.
    pub theta_a: f64,
    /// `θb = π − θa`: the gap turns concave.
    pub theta_b: f64,
}

impl Arcs {
    /// The arc boundaries for `gamma > 1`.
    pub fn new(gamma: f64) -> Self {
        let theta_a = (1.0 / gamma).asin();
        Self {
            theta_a,
            theta_b: PI - theta_a,
        }
    }

    /// True if the gap is strictly convex at phase `theta` (in `[0, 2π)`), i.e. the
    /// plate's downward acceleration exceeds gravity.
    pub fn convex_at(&self, theta: f64) -> bool {
        theta > self.theta_a && theta < self.theta_b
    }

    /// Offset from `theta` (in `[0, 2π)`) to the next arc boundary strictly after
    /// it, and whether the arc that starts at `theta` is convex.
    fn next_boundary(&self, theta: f64) -> (f64, bool) {
        if theta < self.theta_a {
            (self.theta_a - theta, false)
        } else if theta < self.theta_b {
            (self.theta_b - theta, true)
        } else {
            (self.theta_a + TAU - theta, false)
        }
    }

    /// Length of a whole convex arc (`θa` to `θb`) or concave one (`θb` to
    /// `θa + 2π`).
    fn length(&self, convex: bool) -> f64 {
        if convex {
            self.theta_b - self.theta_a
        } else {
            self.theta_a + TAU - self.theta_b
        }
    }

    /// Offset from `theta` to the next take-off phase `θa` at or after it.
    pub fn to_takeoff(&self, theta: f64) -> f64 {
        if theta <= self.theta_a {
            self.theta_a - theta
        } else {
            self.theta_a + TAU - theta
        }
    }
}

const MAX_ITER: u32 = 200;

/// Root of a decreasing `G` on `[lo, hi]` with `G(lo) ≥ 0 ≥ G(hi)` by Newton's
/// method from `start` (`lo` on a convex arc, any point with `G ≤ 0` on a concave
/// one, where the iteration is then monotone), guarded by bisection. An exact
/// zero is returned at once, and a Newton step onto an end of the bracket is
/// taken (once converged, `x − G/G'` often rounds onto the last point evaluated
/// on the other side): only a step out of the bracket, or a vanishing slope at a
/// tangency, bisects. The tolerance is relative for flights shorter than one
/// radian, so chattering bounces are resolved however short; iteration stops
/// early once Newton steps stop shrinking (the rounding floor of `G`).
fn newton_bracketed(
    gap: &Gap,
    mut lo: f64,
    mut hi: f64,
    start: f64,
    tol: f64,
    iters: &mut u32,
) -> f64 {
    let mut x = start;
    let mut last_newton = f64::INFINITY;
    let mut count = 0;
    loop {
        *iters += 1;
        count += 1;
        let (f, d) = gap.value_slope(x);
        if f == 0.0 {
            return x;
        }
        if f > 0.0 {
            lo = lo.max(x);
        } else {
            hi = hi.min(x);
        }
        let newton = if d < 0.0 { x - f / d } else { f64::NAN };
        let inside = newton >= lo && newton <= hi;
        let next = if inside { newton } else { 0.5 * (lo + hi) };
        let step = (next - x).abs();
        x = next;
        let scaled = tol * x.abs().min(1.0);
        let stalled = inside && count > 4 && step >= last_newton;
        if step <= scaled || hi - lo <= scaled || stalled || count >= MAX_ITER {
            return x;
        }
        if inside {
            last_newton = step;
        }
    }
}

/// Zero of the increasing `G'` on `[lo, hi]` (a convex arc's minimum), by
/// Newton guarded by bisection in the same way as [`newton_bracketed`].
fn minimum_on_convex_arc(gap: &Gap, mut lo: f64, mut hi: f64, tol: f64, iters: &mut u32) -> f64 {
    let mut x = 0.5 * (lo + hi);
    loop {
        *iters += 1;
        let d = gap.slope(x);
        if d == 0.0 {
            return x;
        }
        if d < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let c = gap.curvature(x);
        let mut next = if c > 0.0 { x - d / c } else { f64::NAN };
        if !(next >= lo && next <= hi) {
            next = 0.5 * (lo + hi);
        }
        let step = (next - x).abs();
        x = next;
        if step <= tol || hi - lo <= tol || *iters >= MAX_ITER {
            return x;
        }
    }
}

/// The first contact after launch of the flight `gap` (launched with `G(0) = 0`),
/// located to `tol` radians.
pub fn first_contact(gap: &Gap, arcs: &Arcs, tol: f64) -> Result<Contact, FlightError> {
    let (first, mut convex) = arcs.next_boundary(gap.theta0);
    let mut s = 0.0;
    let mut e = first;
    let mut iters = 0u32;
    // A flight launched with |w| ≤ 1 + Γ-bounded speed cannot span more arcs than this.
    let max_arcs = 8 + (4.0 * (gap.w.abs() + 2.0) / gap.inv_gamma / PI) as usize;
    for _ in 0..max_arcs {
        if e.partial_cmp(&s) != Some(std::cmp::Ordering::Greater) || !e.is_finite() {
            return Err(FlightError::Unbounded);
        }
        // The plate never rises above z = 1 and the ball's height is a downward
        // parabola, so an arc over which the ball stays above 1 holds no contact.
        let root = if gap.height(s) > 1.0 && gap.height(e) > 1.0 {
            None
        } else {
            arc_contact(gap, s, e, convex, tol, &mut iters)
        };
        if let Some(tau) = root {
            let speed = (-gap.slope(tau)).max(0.0);
            return Ok(Contact {
                tau,
                speed,
                iterations: iters,
            });
        }
        s = e;
        e = s + arcs.length(!convex);
        convex = !convex;
    }
    Err(FlightError::Unbounded)
}

/// The minima of the gap on the convex arcs of a flight up to its contact at
/// `tau`, the contact's own arc included (its minimum, if it has one, then
/// lies past the contact, where `G < 0`): (arc number from launch, `m`,
/// `G(m)`), with `m` located to `tol`. A minimum's `G(m)` is a smooth function
/// of the launch and of Γ; a grazing is where it crosses zero.
pub fn convex_minima(gap: &Gap, arcs: &Arcs, tau: f64, tol: f64) -> Vec<(usize, f64, f64)> {
    let (first, mut convex) = arcs.next_boundary(gap.theta0);
    let (mut s, mut e) = (0.0, first);
    let mut out = Vec::new();
    for arc in 0.. {
        if s > tau || e.partial_cmp(&s) != Some(std::cmp::Ordering::Greater) {
            break;
        }
        let ds = if s == 0.0 { gap.w } else { gap.slope(s) };
        if convex && ds < 0.0 && gap.slope(e) > 0.0 {
            let m = minimum_on_convex_arc(gap, s, e, tol, &mut 0);
            out.push((arc, m, gap.value(m)));
        }
        s = e;
        e = s + arcs.length(!convex);
        convex = !convex;
    }
    out
}

/// The first contact on the arc `[s, e]` of fixed curvature sign, if any.
fn arc_contact(gap: &Gap, s: f64, e: f64, convex: bool, tol: f64, iters: &mut u32) -> Option<f64> {
    if convex {
        let ds = if s == 0.0 { gap.w } else { gap.slope(s) };
        if ds >= 0.0 {
            None
        } else if gap.value(e) <= 0.0 {
            Some(newton_bracketed(gap, s, e, s, tol, iters))
        } else if gap.slope(e) <= 0.0 {
            None
        } else {
            let m = minimum_on_convex_arc(gap, s, e, tol.min(1e-10), iters);
            (gap.value(m) <= 0.0).then(|| newton_bracketed(gap, s, m, s, tol, iters))
        }
    } else if gap.value(e) <= 0.0 {
        // Concave and positive at `s` (or a bounce's launch point): the one root
        // after the arc's maximum, reached monotonically from the right. A
        // bounce's own contact follows after about 2w/|G''(0)|: start Newton just
        // beyond it rather than at the far end of the arc.
        let mut start = e;
        let c0 = gap.curvature(0.0);
        if s == 0.0 && c0 < 0.0 {
            let guess = 3.0 * gap.w / -c0;
            if guess < e && gap.value(guess) <= 0.0 {
                start = guess;
            }
        }
        Some(newton_bracketed(gap, s, e, start, tol, iters))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tau_minus_sin_is_accurate_where_the_direct_form_cancels() {
        // Reference values computed with 40-digit arithmetic.
        let cases = [
            (0.3, 0.004_479_793_338_660_424_5),
            (0.2499, 0.002_592_933_224_506_445),
            (0.1, 0.000_166_583_353_171_847_7),
            (1e-3, 1.666_666_583_333_335_5e-10),
            (0.9, 0.116_673_090_372_516_16),
        ];
        for (t, exact) in cases {
            let rel = (tau_minus_sin(t, t.sin()) - exact).abs() / exact;
            assert!(rel < 4e-15, "t = {t}: relative error {rel}");
        }
    }

    #[test]
    fn gap_derivatives_are_consistent() {
        let gap = Gap::new(1.1, 0.3, 3.3);
        let h = 1e-5;
        for &t in &[0.1, 1.0, 4.0, 9.0] {
            let fd = (gap.value(t + h) - gap.value(t - h)) / (2.0 * h);
            assert!((fd - gap.slope(t)).abs() < 1e-9);
            let fd2 = (gap.slope(t + h) - gap.slope(t - h)) / (2.0 * h);
            assert!((fd2 - gap.curvature(t)).abs() < 1e-9);
        }
    }

    #[test]
    fn landing_satisfies_the_gap_equation() {
        let gamma = 3.0;
        let arcs = Arcs::new(gamma);
        let gap = Gap::new(arcs.theta_a, 0.0, gamma);
        let c = first_contact(&gap, &arcs, 1e-14).unwrap();
        // Absolute positions: ball and plate meet.
        let t0 = arcs.theta_a;
        let ball = t0.sin() + t0.cos() * c.tau - c.tau * c.tau / (2.0 * gamma);
        assert!((ball - (t0 + c.tau).sin()).abs() < 1e-13);
        assert!(c.tau > 0.0 && c.tau < TAU && c.speed > 0.0);
    }
}
