//! The sinusoidal plate and exact first-contact prediction.
//!
//! The plate is at `z_p(t) = A sin(ωt)`. A sphere of radius `R` in free flight
//! from `(t0, z0, vz)` has the gap
//!
//! `h(t) = z0 + vz (t - t0) - ½ g (t - t0)² - R - A sin(ωt)`,
//! `h'(t) = vz - g (t - t0) - Aω cos(ωt)`,
//! `h''(t) = -g + Aω² sin(ωt)`.
//!
//! `h''` changes sign only where `sin(ωt) = g/(Aω²) = 1/Γ`. Between two such
//! instants `h` is convex or concave, so `h'` is monotone and `h` has at most
//! one decreasing branch on which it can meet zero. The predictor walks these
//! intervals forward from the present; on each it locates the extremum of `h`
//! (the zero of the monotone `h'`) by safeguarded Newton, and if `h` changes
//! sign on the decreasing branch it brackets the root and refines it by
//! safeguarded Newton (bisection whenever a Newton step leaves the bracket).
//! A contact is therefore never missed — a grazing touch is an extremum with
//! `h ≤ 0`, caught by the bracket — and never predicted in the past: every
//! returned time lies in the searched interval, which starts now.

/// A plate moving as `z_p(t) = A sin(ωt)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plate {
    /// Amplitude `A` (σ).
    pub amplitude: f64,
    /// Angular frequency `ω` (units of `sqrt(g/σ)`).
    pub omega: f64,
}

impl Plate {
    /// Plate height at time `t`.
    #[inline]
    pub fn z(&self, t: f64) -> f64 {
        self.amplitude * (self.omega * t).sin()
    }

    /// Plate velocity at time `t`.
    #[inline]
    pub fn vz(&self, t: f64) -> f64 {
        self.amplitude * self.omega * (self.omega * t).cos()
    }

    /// Plate acceleration at time `t`.
    #[inline]
    pub fn az(&self, t: f64) -> f64 {
        -self.amplitude * self.omega * self.omega * (self.omega * t).sin()
    }

    /// Period `2π/ω` (infinite for a still plate).
    pub fn period(&self) -> f64 {
        if self.amplitude == 0.0 || self.omega == 0.0 {
            f64::INFINITY
        } else {
            std::f64::consts::TAU / self.omega
        }
    }
}

/// Free flight of a sphere relative to the plate.
#[derive(Clone, Copy, Debug)]
pub struct Flight {
    /// Particle clock.
    pub t0: f64,
    /// Height of the centre at `t0`.
    pub z0: f64,
    /// Vertical velocity at `t0`.
    pub vz: f64,
    /// Radius.
    pub r: f64,
    /// Gravity (downwards, ≥ 0).
    pub g: f64,
}

impl Flight {
    /// Gap `h(t)` between the sphere's bottom and the plate.
    #[inline]
    pub fn gap(&self, p: &Plate, t: f64) -> f64 {
        let s = t - self.t0;
        (self.z0 - self.r) + s * (self.vz - 0.5 * self.g * s) - p.z(t)
    }

    /// `h'(t)`.
    #[inline]
    pub fn gap_rate(&self, p: &Plate, t: f64) -> f64 {
        self.vz - self.g * (t - self.t0) - p.vz(t)
    }

    /// `h''(t)`.
    #[inline]
    pub fn gap_curvature(&self, p: &Plate, t: f64) -> f64 {
        -self.g - p.az(t)
    }
}

/// Largest number of curvature intervals searched when no bound is given.
const MAX_INTERVALS: usize = 1 << 20;

/// Safeguarded Newton for a monotone `f` on `[lo, hi]` with `f(lo)` and `f(hi)` of
/// opposite signs (or zero). `decreasing` gives the direction. Returns a point at
/// which `f ≤ 0` for a decreasing `f` (≥ 0 for increasing) within `tol` of the root.
fn monotone_root(
    f: impl Fn(f64) -> f64,
    df: impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    decreasing: bool,
    tol: f64,
) -> f64 {
    // Orientation: g(x) = f(x) for increasing, -f(x) for decreasing, so that
    // g(lo) ≤ 0 ≤ g(hi); return a point with g ≥ 0 (f ≤ 0 when decreasing).
    let sgn = if decreasing { -1.0 } else { 1.0 };
    let g = |x: f64| sgn * f(x);
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let gx = g(x);
        if gx == 0.0 {
            return x;
        }
        if gx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let d = sgn * df(x);
        let newton = if d > 0.0 { x - gx / d } else { f64::NAN };
        // Accept the Newton step only inside the open bracket; bisect otherwise.
        x = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if x <= lo || x >= hi {
            break;
        }
    }
    hi
}

/// Predict the first time `t ≥ flight.t0` at which the sphere meets the plate while
/// approaching it (`h = 0`, `h' ≤ 0`), or `None` if none occurs before `bound`.
///
/// `rel_tol` is the relative tolerance on the returned time (absolute tolerance
/// `rel_tol · max(1, |t|)`). The start `flight.t0` must be the present.
pub fn next_contact(p: &Plate, fl: &Flight, bound: f64, rel_tol: f64) -> Option<f64> {
    search(p, fl, bound, rel_tol, false)
}

/// As [`next_contact`], for a sphere that has just left the plate with
/// `h = h' = 0` (a completely inelastic landing where the plate's acceleration is
/// below `-g`, or a take-off at `sin(ωt) = 1/Γ`). If the present interval is
/// convex, `h > 0` on all of it analytically, so it is skipped rather than
/// trusting the sign of a rounding-level `h'`.
pub fn next_contact_after_separation(
    p: &Plate,
    fl: &Flight,
    bound: f64,
    rel_tol: f64,
) -> Option<f64> {
    search(p, fl, bound, rel_tol, true)
}

fn search(p: &Plate, fl: &Flight, bound: f64, rel_tol: f64, separating: bool) -> Option<f64> {
    let t_start = fl.t0;
    if p.amplitude == 0.0 || p.omega == 0.0 {
        return still_contact(p, fl, bound);
    }
    // Inflection phases: sin(θ) = s* with s* = g/(Aω²).
    let s_star = fl.g / (p.amplitude * p.omega * p.omega);
    let mut marks: [f64; 2] = [std::f64::consts::FRAC_PI_2, 1.5 * std::f64::consts::PI];
    if s_star < 1.0 {
        let th = s_star.asin();
        marks = [th, std::f64::consts::PI - th];
    }
    let w = p.omega;
    let tau = std::f64::consts::TAU;
    let theta0 = w * t_start;
    let k0 = (theta0 / tau).floor();
    // Candidate breakpoints in absolute time: (k + m/2π) periods.
    let mut idx = 0usize; // which mark
    let mut k = k0;
    let bp = |k: f64, m: usize| (k * tau + marks[m]) / w;
    // Find first breakpoint strictly after t_start.
    let mut next = bp(k, 0);
    while next <= t_start {
        idx += 1;
        if idx == 2 {
            idx = 0;
            k += 1.0;
        }
        next = bp(k, idx);
    }
    let mut a = t_start;
    for n in 0..MAX_INTERVALS {
        if a > bound {
            return None;
        }
        // Beyond `bound` nothing is wanted: search the interval only up to it, so
        // that a gap still open there ends the search without refining anything.
        let b = if bound > a { next.min(bound) } else { next };
        let skip = separating && n == 0 && fl.gap_curvature(p, 0.5 * (a + b)) > 0.0;
        if !skip {
            if let Some(t) = contact_in(p, fl, a, b, rel_tol) {
                return if t <= bound { Some(t) } else { None };
            }
        }
        a = next;
        idx += 1;
        if idx == 2 {
            idx = 0;
            k += 1.0;
        }
        next = bp(k, idx);
        if next <= a {
            // Guard against a breakpoint that rounds onto the previous one.
            next = a + 1e-9 * p.period();
        }
    }
    None
}

/// Contact on one interval `[a, b]` of fixed curvature sign.
fn contact_in(p: &Plate, fl: &Flight, a: f64, b: f64, rel_tol: f64) -> Option<f64> {
    let tol = rel_tol * a.abs().max(1.0);
    let h = |t: f64| fl.gap(p, t);
    let dh = |t: f64| fl.gap_rate(p, t);
    let ddh = |t: f64| fl.gap_curvature(p, t);
    let convex = ddh(0.5 * (a + b)) > 0.0;
    let dha = dh(a);
    let dhb = dh(b);
    // Decreasing branch [lo, hi] of h on [a, b].
    let (lo, hi) = if convex {
        // h' increasing: decreasing branch is [a, tm].
        if dha >= 0.0 {
            return None;
        }
        let tm = if dhb <= 0.0 {
            b
        } else {
            monotone_root(dh, ddh, a, b, false, tol)
        };
        (a, tm)
    } else {
        // h' decreasing: decreasing branch is [tm, b].
        if dhb >= 0.0 {
            return None;
        }
        let tm = if dha <= 0.0 {
            a
        } else {
            monotone_root(dh, ddh, a, b, true, tol)
        };
        (tm, b)
    };
    let hlo = h(lo);
    if hlo <= 0.0 {
        // Touching (or a rounding-level overlap) at the start of a decreasing branch.
        return Some(lo);
    }
    if h(hi) > 0.0 {
        return None;
    }
    Some(monotone_root(h, dh, lo, hi, true, tol))
}

/// Still plate (`A = 0`): the gap is a parabola.
fn still_contact(p: &Plate, fl: &Flight, bound: f64) -> Option<f64> {
    let d = fl.z0 - fl.r - p.z(fl.t0);
    let vz = fl.vz;
    let g = fl.g;
    let s = if g > 0.0 {
        descending_root(d, vz, g)
    } else if vz < 0.0 {
        (d / -vz).max(0.0)
    } else {
        return None;
    };
    let t = fl.t0 + s;
    if t <= bound { Some(t) } else { None }
}

/// Later root `s ≥ 0` of `d + vz s - ½ g s² = 0` (`g > 0`): the time at which a
/// height excess `d` over a level vanishes on the way down. Stable in both signs of
/// `vz`; if the level is not reached (rounding), the apex time.
#[inline]
pub fn descending_root(d: f64, vz: f64, g: f64) -> f64 {
    let disc = vz * vz + 2.0 * g * d;
    if disc < 0.0 {
        return vz.max(0.0) / g;
    }
    let sq = disc.sqrt();
    let s = if vz >= 0.0 {
        (vz + sq) / g
    } else {
        2.0 * d / (sq - vz)
    };
    s.max(0.0)
}

/// Earlier root `s ≥ 0` of `vz s - ½ g s² = u` for a level `u` above (`u > 0`):
/// the time at which the particle rises through it, if it does.
#[inline]
pub fn ascending_root(u: f64, vz: f64, g: f64) -> Option<f64> {
    if vz <= 0.0 {
        return None;
    }
    if u <= 0.0 {
        return Some(0.0);
    }
    if g == 0.0 {
        return Some(u / vz);
    }
    let disc = vz * vz - 2.0 * g * u;
    if disc < 0.0 {
        return None;
    }
    Some(2.0 * u / (vz + disc.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_the_parabola() {
        // d = 1, vz = 0, g = 2: s = 1
        assert!((descending_root(1.0, 0.0, 2.0) - 1.0).abs() < 1e-15);
        // starting on the level, rising at 1 with g = 1: back after 2
        assert!((descending_root(0.0, 1.0, 1.0) - 2.0).abs() < 1e-15);
        assert!(ascending_root(1.0, 1.0, 1.0).is_none());
        assert!((ascending_root(0.5, 1.0, 1.0).unwrap() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn grazing_contact_is_found() {
        // Particle sits at rest relative to the plate's lowest point, where the
        // gap is a local minimum; shift it so the minimum is just below zero.
        let p = Plate {
            amplitude: 1.0,
            omega: 2.0,
        };
        let t_low = 0.75 * p.period();
        // h(t) near t_low for a particle at rest with g = 0 at height z0: minimum at t_low.
        let r = 0.5;
        let z0 = -1.0 + r - 1e-13;
        let fl = Flight {
            t0: t_low - 0.3,
            z0,
            vz: 0.0,
            r,
            g: 0.0,
        };
        let t = next_contact(&p, &fl, f64::INFINITY, 1e-14).expect("grazing contact missed");
        assert!(t >= fl.t0 && t <= t_low + 1e-6);
        assert!(fl.gap(&p, t) <= 0.0);
    }
}
