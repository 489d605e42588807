//! Analytic dispersion of the harmonic lattice.
//!
//! With central springs along the equilibrium bonds, the dynamical matrix is
//!
//! `D(k) = (2/m) Σ_b K_b (1 − cos k·r_b) ê_b ê_bᵀ`
//!
//! summed over the four bonds a site owns (`r_b = a(1,0), a(0,1)` with `K1`,
//! `a(1,1), a(1,−1)` with `K2`). Its eigenvalues are `ω²`, `f = ω/2π`. Closed forms:
//! - \[11\], transverse: `ω² = (4K1/m) sin²(k a/(2√2))`, so
//!   `f = f_BZ |sin(k a/(2√2))|` with `f_BZ = sqrt(K1/m)/π`, independent of K2.
//! - \[11\], longitudinal: `ω² = (4K1/m) sin²(ka/(2√2)) + (4K2/m) sin²(ka/√2)`.
//! - \[10\], transverse: `ω² = (4K2/m) sin²(ka/2)` (K2 only);
//!   longitudinal: `ω² = (4(K1+K2)/m) sin²(ka/2)`.

use crate::analysis::spectrum::Fft2;
use nalgebra::{Matrix2, SymmetricEigen, Vector2};
use rustfft::num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::{PI, SQRT_2};

use super::model::BONDS;
use super::params::LatticeParams;

/// Dynamical matrix `D(k)` (units of ω²) at wavevector `k` (radians per unit length).
pub fn dynamical_matrix(p: &LatticeParams, k: [f64; 2]) -> Matrix2<f64> {
    let mut d = Matrix2::zeros();
    for (b, (off, e)) in BONDS.iter().enumerate() {
        let spring = if b < 2 { p.k1 } else { p.k2 };
        let phase = p.a * (k[0] * off[0] as f64 + k[1] * off[1] as f64);
        let e = Vector2::new(e[0], e[1]);
        d += (2.0 * spring * (1.0 - phase.cos()) / p.m) * e * e.transpose();
    }
    d
}

/// Normal modes at `k`: `(ω², polarisation)` sorted by increasing `ω²`.
pub fn modes(p: &LatticeParams, k: [f64; 2]) -> [(f64, Vector2<f64>); 2] {
    let eig = SymmetricEigen::new(dynamical_matrix(p, k));
    let (i, j) = if eig.eigenvalues[0] <= eig.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    [
        (
            eig.eigenvalues[i].max(0.0),
            eig.eigenvectors.column(i).into_owned(),
        ),
        (
            eig.eigenvalues[j].max(0.0),
            eig.eigenvectors.column(j).into_owned(),
        ),
    ]
}

/// Frequency `f = ω/2π` of the branch with polarisation closest to `pol` at `k`.
pub fn frequency_along(p: &LatticeParams, k: [f64; 2], pol: [f64; 2]) -> f64 {
    let pol = Vector2::new(pol[0], pol[1]);
    let [m0, m1] = modes(p, k);
    let pick = if m0.1.dot(&pol).abs() >= m1.1.dot(&pol).abs() {
        m0
    } else {
        m1
    };
    pick.0.sqrt() / (2.0 * PI)
}

/// A direction in the zone with its polarisation labels (written `"10"` and
/// `"11"` in outputs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Direction {
    /// Along a lattice axis, Γ → X, `|k| ≤ π/a`.
    #[serde(rename = "10")]
    D10,
    /// Along the diagonal, Γ → M, `|k| ≤ √2 π/a`.
    #[serde(rename = "11")]
    D11,
}

impl Direction {
    /// Unit vector of the direction.
    pub fn unit(self) -> [f64; 2] {
        match self {
            Direction::D10 => [1.0, 0.0],
            Direction::D11 => [1.0 / SQRT_2, 1.0 / SQRT_2],
        }
    }

    /// Transverse polarisation.
    pub fn transverse(self) -> [f64; 2] {
        match self {
            Direction::D10 => [0.0, 1.0],
            Direction::D11 => [1.0 / SQRT_2, -1.0 / SQRT_2],
        }
    }

    /// `|k|` at the zone boundary along this direction.
    pub fn k_edge(self, a: f64) -> f64 {
        match self {
            Direction::D10 => PI / a,
            Direction::D11 => SQRT_2 * PI / a,
        }
    }

    /// Short label, `"10"` or `"11"`.
    pub fn label(self) -> &'static str {
        match self {
            Direction::D10 => "10",
            Direction::D11 => "11",
        }
    }

    /// The shape function `s(k)` whose amplitude the transverse branch follows:
    /// `f_T = A |s(k)|` with `A = f_BZ` along \[11\] and `A = sqrt(K2/m)/π` along \[10\].
    pub fn shape(self, k: f64, a: f64) -> f64 {
        match self {
            Direction::D10 => (0.5 * k * a).sin().abs(),
            Direction::D11 => (k * a / (2.0 * SQRT_2)).sin().abs(),
        }
    }
}

/// One row of a dispersion table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BranchPoint {
    /// Position along the path (`|k|` for a straight segment, arc length for the zone path).
    pub s: f64,
    /// Wavevector.
    pub k: [f64; 2],
    /// Transverse (or lower) branch frequency.
    pub f_t: f64,
    /// Longitudinal (or upper) branch frequency.
    pub f_l: f64,
}

/// The two branches along `dir` from Γ to the zone edge, `points ≥ 2` samples.
pub fn branch(p: &LatticeParams, dir: Direction, points: usize) -> Vec<BranchPoint> {
    let u = dir.unit();
    let t = dir.transverse();
    let edge = dir.k_edge(p.a);
    (0..points)
        .map(|i| {
            let kk = edge * i as f64 / (points.max(2) - 1) as f64;
            let k = [kk * u[0], kk * u[1]];
            BranchPoint {
                s: kk,
                k,
                f_t: frequency_along(p, k, t),
                f_l: frequency_along(p, k, u),
            }
        })
        .collect()
}

/// Both branches (lower, upper) along the closed zone path Γ → X → M → Γ, `points`
/// samples per segment; `s` is the arc length in k.
pub fn zone_path(p: &LatticeParams, points: usize) -> Vec<BranchPoint> {
    let q = PI / p.a;
    let corners = [[0.0, 0.0], [q, 0.0], [q, q], [0.0, 0.0]];
    let mut out = Vec::new();
    let mut s0 = 0.0;
    for w in corners.windows(2) {
        let (k0, k1) = (w[0], w[1]);
        let len = ((k1[0] - k0[0]).powi(2) + (k1[1] - k0[1]).powi(2)).sqrt();
        let count = points.max(2);
        let start = usize::from(!out.is_empty());
        for i in start..count {
            let x = i as f64 / (count - 1) as f64;
            let k = [k0[0] + x * (k1[0] - k0[0]), k0[1] + x * (k1[1] - k0[1])];
            let [lo, hi] = modes(p, k);
            out.push(BranchPoint {
                s: s0 + x * len,
                k,
                f_t: lo.0.sqrt() / (2.0 * PI),
                f_l: hi.0.sqrt() / (2.0 * PI),
            });
        }
        s0 += len;
    }
    out
}

/// The nonzero wavevectors `k = 2π j/(n a)` of the periodic `n × n` lattice with
/// their grid indices `j`, row by row (`jy` outer, `jx` inner).
fn allowed_wavevectors(p: &LatticeParams) -> impl Iterator<Item = ([usize; 2], [f64; 2])> + '_ {
    let n = p.n;
    (0..n)
        .flat_map(move |jy| (0..n).map(move |jx| [jx, jy]))
        .skip(1)
        .map(move |[jx, jy]| {
            let k = [
                2.0 * PI * jx as f64 / (n as f64 * p.a),
                2.0 * PI * jy as f64 / (n as f64 * p.a),
            ];
            ([jx, jy], k)
        })
}

/// Lindemann ratio of the harmonic lattice at fluctuation level `temperature`, from the
/// exact sum over the `n × n` allowed wavevectors:
///
/// `γ = (T / (2 n² a²)) Σ_{k≠0} Σ_{d∈{x̂,ŷ}} 2(1 − cos k·d a) tr[(m D(k))⁻¹]`.
///
/// Returns `None` when a mode that contributes has zero frequency (`K2 = 0`).
pub fn lindemann_analytic(p: &LatticeParams, temperature: f64) -> Option<f64> {
    let n = p.n;
    let mut sum = 0.0;
    for (_, k) in allowed_wavevectors(p) {
        let weight = 2.0 * (1.0 - (k[0] * p.a).cos()) + 2.0 * (1.0 - (k[1] * p.a).cos());
        let phi = dynamical_matrix(p, k) * p.m;
        let inv = phi.try_inverse()?;
        let tr = inv.trace();
        if !tr.is_finite() {
            return None;
        }
        sum += weight * tr;
    }
    Some(temperature * sum / (2.0 * (n * n) as f64 * p.a * p.a))
}

/// Energy in one normal mode of the harmonic lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModeEnergy {
    /// Grid indices of `k = 2π j/(n a)`.
    pub j: [usize; 2],
    /// Branch (0 lower, 1 upper).
    pub branch: usize,
    /// `ω²`.
    pub omega2: f64,
    /// `m ω² |ê·u_k|²` (averages to T in equilibrium).
    pub potential: f64,
    /// `m |ê·v_k|²` (averages to T in equilibrium).
    pub kinetic: f64,
}

/// A mode on the grid: `(grid index, j, branch, ω², polarisation)`.
type GridMode = (usize, [usize; 2], usize, f64, Vector2<f64>);

/// Projects lattice states onto the harmonic normal modes,
/// `u_k = n⁻¹ Σ_R u_R e^{−ik·R}`; modes and the FFT plan are computed once.
pub struct ModeProjector {
    n: usize,
    m: f64,
    fft: Fft2,
    /// Every mode except those at k = 0.
    modes: Vec<GridMode>,
}

impl ModeProjector {
    /// Prepare the projection for lattices with parameters `p`.
    pub fn new(p: &LatticeParams) -> Self {
        let n = p.n;
        let mut list = Vec::with_capacity(2 * n * n);
        for ([jx, jy], k) in allowed_wavevectors(p) {
            for (branch, (omega2, e)) in modes(p, k).into_iter().enumerate() {
                list.push((jy * n + jx, [jx, jy], branch, omega2, e));
            }
        }
        Self {
            n,
            m: p.m,
            fft: Fft2::new(n, n),
            modes: list,
        }
    }

    fn transform(&mut self, field: &[[f64; 2]]) -> (Vec<Complex64>, Vec<Complex64>) {
        let mut gx: Vec<Complex64> = field.iter().map(|u| Complex64::new(u[0], 0.0)).collect();
        let mut gy: Vec<Complex64> = field.iter().map(|u| Complex64::new(u[1], 0.0)).collect();
        self.fft.forward(&mut gx);
        self.fft.forward(&mut gy);
        (gx, gy)
    }

    /// Energy in every mode (except `k = 0`) of `lattice`, which must have the
    /// parameters the projector was built with.
    pub fn energies(&mut self, lattice: &super::Lattice) -> Vec<ModeEnergy> {
        let (ux, uy) = self.transform(lattice.displacements());
        let (vx, vy) = self.transform(lattice.velocities());
        let norm = 1.0 / (self.n * self.n) as f64;
        self.modes
            .iter()
            .map(|&(i, j, branch, omega2, e)| {
                let u = ux[i] * e[0] + uy[i] * e[1];
                let v = vx[i] * e[0] + vy[i] * e[1];
                ModeEnergy {
                    j,
                    branch,
                    omega2,
                    potential: self.m * omega2 * u.norm_sqr() * norm,
                    kinetic: self.m * v.norm_sqr() * norm,
                }
            })
            .collect()
    }
}
