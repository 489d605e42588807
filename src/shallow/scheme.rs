//! Finite-volume transport of (h, h u) and the spectral operators of the model.
//!
//! Transport: the depth-averaged isothermal equations
//! `∂t h + ∇·(h u) = 0`, `∂t (h u) + ∇·(h u ⊗ u) + ∇(c² h) = 0` on a periodic grid of
//! cell averages, one cell row for 1D. Second-order MUSCL reconstruction of the
//! primitive variables (h, u) with the van Leer limiter, the Rusanov (local
//! Lax–Friedrichs) flux with the wave speed max(|u_L|, |u_R|), and Heun's
//! two-stage SSP Runge–Kutta step. Because the reconstructed interface depths
//! lie between neighbouring cell averages, every update is a convex combination
//! of non-negative depths when `dt · (max|u| + c) / dx ≤ 1/2` per direction
//! (Perthame & Shu 1996; Bouchut 2004), so h ≥ 0 and dry cells are allowed;
//! the velocity of a cell with `h ≤ DRY` is taken as zero. Mass changes only by
//! flux differences, so total mass is conserved to round-off.
//!
//! Spectral operators (the complex FFT of the shared periodic grid,
//! [`crate::analysis::grid`]): the impact kick `−K w ∇ 𝒯 h`, with
//! 𝒯 the finite-depth multiplier tanh(|k|)/|k|, and the exact decay
//! `u ← exp(−ν|k|² dt) u` of the viscosity. The basal Coulomb friction acts
//! cell by cell ([`coulomb`]).

use crate::analysis::grid::{ComplexTransform, Grid};
use rustfft::num_complex::Complex64;

/// Depth below which a cell counts as dry (velocity zero).
pub const DRY: f64 = 1e-12;

/// Periodic grid and the fields on it.
#[derive(Debug, Clone)]
pub struct Field {
    /// Cells in x.
    pub nx: usize,
    /// Cells in y (1 for a 1D layer).
    pub ny: usize,
    /// Cell size in x (units h₀).
    pub dx: f64,
    /// Cell size in y (units h₀).
    pub dy: f64,
    /// Thickness h, row-major, index `j * nx + i`.
    pub h: Vec<f64>,
    /// x-momentum h u.
    pub mx: Vec<f64>,
    /// y-momentum h v.
    pub my: Vec<f64>,
}

impl Field {
    /// A flat layer of unit depth at rest on an `nx × ny` grid of size `lx × ly`.
    pub fn flat(nx: usize, ny: usize, lx: f64, ly: f64) -> Self {
        let n = nx * ny;
        Field {
            nx,
            ny,
            dx: lx / nx as f64,
            dy: ly / ny as f64,
            h: vec![1.0; n],
            mx: vec![0.0; n],
            my: vec![0.0; n],
        }
    }

    /// Total mass, Σ h dx dy.
    pub fn mass(&self) -> f64 {
        self.h.iter().sum::<f64>() * self.dx * self.dy
    }

    /// Smallest thickness.
    pub fn min_h(&self) -> f64 {
        self.h.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Largest thickness.
    pub fn max_h(&self) -> f64 {
        self.h.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// Root-mean-square of the thickness deviation h − 1 from the rest depth.
    pub fn deviation_rms(&self) -> f64 {
        (self.h.iter().map(|h| (h - 1.0) * (h - 1.0)).sum::<f64>() / self.h.len() as f64).sqrt()
    }

    /// Velocity of cell `c` (zero if dry).
    fn vel(&self, c: usize) -> (f64, f64) {
        let h = self.h[c];
        if h > DRY {
            (self.mx[c] / h, self.my[c] / h)
        } else {
            (0.0, 0.0)
        }
    }

    /// Largest |u| and |v| over the grid.
    pub fn max_speed(&self) -> (f64, f64) {
        let mut s = (0.0f64, 0.0f64);
        for c in 0..self.h.len() {
            let (u, v) = self.vel(c);
            s = (s.0.max(u.abs()), s.1.max(v.abs()));
        }
        s
    }

    /// Largest stable step for the transport at Courant number `cfl` (≤ 1/2)
    /// with squared sound speed `c2`.
    pub fn cfl_dt(&self, cfl: f64, c2: f64) -> f64 {
        let (su, sv) = self.max_speed();
        let c = c2.sqrt();
        let rate = (su + c) / self.dx + if self.ny > 1 { (sv + c) / self.dy } else { 0.0 };
        if rate > 0.0 {
            cfl / rate
        } else {
            f64::INFINITY
        }
    }
}

/// TVB constant M (units of the reconstructed variable per h₀²): one-sided
/// differences both below M dx² are left unlimited, so smooth extrema keep
/// second order (Shu 1987).
pub const TVB_M: f64 = 2.0;

/// Slope from the one-sided differences `a`, `b`: the central difference if
/// both are below `tol` (TVB), otherwise the monotonised-central limiter.
fn limited(a: f64, b: f64, tol: f64) -> f64 {
    if a.abs() <= tol && b.abs() <= tol {
        0.5 * (a + b)
    } else if a * b > 0.0 {
        let c = 0.5 * (a + b);
        c.signum() * c.abs().min(2.0 * a.abs()).min(2.0 * b.abs())
    } else {
        0.0
    }
}

/// Rusanov flux of the isothermal system (pressure c² h) in the direction whose
/// normal velocity is `un`, for left/right primitive states (h, un, ut).
fn rusanov(l: (f64, f64, f64), r: (f64, f64, f64), c2: f64) -> (f64, f64, f64) {
    let (hl, ul, tl) = l;
    let (hr, ur, tr) = r;
    let s = ul.abs().max(ur.abs()) + c2.sqrt();
    let fl = (hl * ul, hl * ul * ul + c2 * hl, hl * ul * tl);
    let fr = (hr * ur, hr * ur * ur + c2 * hr, hr * ur * tr);
    (
        0.5 * (fl.0 + fr.0) - 0.5 * s * (hr - hl),
        0.5 * (fl.1 + fr.1) - 0.5 * s * (hr * ur - hl * ul),
        0.5 * (fl.2 + fr.2) - 0.5 * s * (hr * tr - hl * tl),
    )
}

/// Flux divergence of the transport, written into `dh`, `dmx`, `dmy`
/// (the time derivatives of the cell averages).
fn rhs(f: &Field, c2: f64, dh: &mut [f64], dmx: &mut [f64], dmy: &mut [f64]) {
    let (nx, ny) = (f.nx, f.ny);
    dh.iter_mut().for_each(|x| *x = 0.0);
    dmx.iter_mut().for_each(|x| *x = 0.0);
    dmy.iter_mut().for_each(|x| *x = 0.0);
    // Primitive variables, once per cell.
    let prim: Vec<[f64; 3]> = (0..f.h.len())
        .map(|c| {
            let (u, v) = f.vel(c);
            [f.h[c], u, v]
        })
        .collect();
    // Per line: the cells' primitive states in line order (normal velocity
    // second), their limited slopes, then one Rusanov flux per interface.
    let mut q: Vec<[f64; 3]> = Vec::new();
    let mut slope: Vec<[f64; 3]> = Vec::new();
    let mut sweep = |along_x: bool| {
        let (n_line, n_cells, d) = if along_x {
            (ny, nx, f.dx)
        } else {
            (nx, ny, f.dy)
        };
        let tol = TVB_M * d * d;
        let idx = |line: usize, s: usize| {
            if along_x {
                line * nx + s
            } else {
                s * nx + line
            }
        };
        q.resize(n_cells, [0.0; 3]);
        slope.resize(n_cells, [0.0; 3]);
        for line in 0..n_line {
            for (s, qs) in q.iter_mut().enumerate() {
                let p = prim[idx(line, s)];
                *qs = if along_x { p } else { [p[0], p[2], p[1]] };
            }
            for s in 0..n_cells {
                let (qa, qb, qc) = (q[(s + n_cells - 1) % n_cells], q[s], q[(s + 1) % n_cells]);
                let mut sl = [0.0; 3];
                for v in 0..3 {
                    sl[v] = limited(qb[v] - qa[v], qc[v] - qb[v], tol);
                }
                // The depth slope is capped at 2h so both faces stay ≥ 0 (a
                // Runge–Kutta stage can leave a dry cell at −1e-19 by round-off:
                // its faces are then dry too).
                let cap = 2.0 * qb[0].max(0.0);
                sl[0] = sl[0].clamp(-cap, cap);
                slope[s] = sl;
            }
            for s in 0..n_cells {
                // Interface between cell s and s + 1.
                let t = (s + 1) % n_cells;
                let (qa, sa, qb, sb) = (q[s], slope[s], q[t], slope[t]);
                let left = (
                    qa[0] + 0.5 * sa[0],
                    qa[1] + 0.5 * sa[1],
                    qa[2] + 0.5 * sa[2],
                );
                let right = (
                    qb[0] - 0.5 * sb[0],
                    qb[1] - 0.5 * sb[1],
                    qb[2] - 0.5 * sb[2],
                );
                let (fh, fn_, ft) = rusanov(left, right, c2);
                let (fmx, fmy) = if along_x { (fn_, ft) } else { (ft, fn_) };
                let (a, b) = (idx(line, s), idx(line, t));
                dh[a] -= fh / d;
                dh[b] += fh / d;
                dmx[a] -= fmx / d;
                dmx[b] += fmx / d;
                dmy[a] -= fmy / d;
                dmy[b] += fmy / d;
            }
        }
    };
    sweep(true);
    if ny > 1 {
        sweep(false);
    }
}

/// Regularised Coulomb friction of the plate on each cell over a step that
/// carries the normal load impulse `load` per unit mass (∫(g + z̈_p) dt):
/// du/dt = −μ N u / sqrt(|u|² + ε²), advanced with |u| frozen in the
/// denominator, u ← u exp(−μ load / sqrt(|u|² + ε²)). Exact for |u| ≪ ε (a
/// linear drag), first order in the step for sliding (|u| ≫ ε, a constant
/// deceleration μN); it never reverses the flow.
pub fn coulomb(f: &mut Field, mu: f64, load: f64, eps: f64) {
    for c in 0..f.h.len() {
        let (u, v) = f.vel(c);
        let factor = (-mu * load / (u * u + v * v + eps * eps).sqrt()).exp();
        f.mx[c] *= factor;
        f.my[c] *= factor;
    }
}

/// Scratch space for the transport step.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    k1: [Vec<f64>; 3],
    k2: [Vec<f64>; 3],
    stage: Option<Field>,
}

/// Advance the transport by `dt` with Heun's SSP-RK2 step; `c2` is the
/// squared sound speed of the layer's pressure c² h (0: pressureless).
pub fn transport_step(f: &mut Field, dt: f64, c2: f64, ws: &mut Workspace) {
    let n = f.h.len();
    for v in ws.k1.iter_mut().chain(ws.k2.iter_mut()) {
        v.resize(n, 0.0);
    }
    let [a, b, c] = &mut ws.k1;
    rhs(f, c2, a, b, c);
    let stage = ws.stage.get_or_insert_with(|| f.clone());
    stage.clone_from(f);
    for i in 0..n {
        stage.h[i] += dt * ws.k1[0][i];
        stage.mx[i] += dt * ws.k1[1][i];
        stage.my[i] += dt * ws.k1[2][i];
    }
    let [a, b, c] = &mut ws.k2;
    rhs(stage, c2, a, b, c);
    for i in 0..n {
        f.h[i] = 0.5 * (f.h[i] + stage.h[i] + dt * ws.k2[0][i]);
        f.mx[i] = 0.5 * (f.mx[i] + stage.mx[i] + dt * ws.k2[1][i]);
        f.my[i] = 0.5 * (f.my[i] + stage.my[i] + dt * ws.k2[2][i]);
    }
}

/// The spectral operators of the model on the shared periodic grid
/// ([`crate::analysis::grid`]): its complex FFT and the wavenumbers.
pub struct Spectral {
    tr: ComplexTransform,
    kx: Vec<f64>,
    ky: Vec<f64>,
    kx2: Vec<f64>,
    ky2: Vec<f64>,
}

impl std::fmt::Debug for Spectral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let g = self.tr.grid();
        write!(f, "Spectral({} x {})", g.nx, g.ny)
    }
}

impl Field {
    /// The periodic grid the field lives on (side lengths `nx·dx`, `ny·dy`).
    pub fn grid(&self) -> Grid {
        Grid {
            nx: self.nx,
            ny: self.ny,
            lx: self.dx * self.nx as f64,
            ly: self.dy * self.ny as f64,
        }
    }
}

impl Spectral {
    /// Plans for the grid of `f`: wavenumbers for derivatives (the sign-less
    /// Nyquist mode of an even side gets zero) and their squares for the
    /// Laplacian (Nyquist kept).
    pub fn new(f: &Field) -> Self {
        let g = f.grid();
        Spectral {
            tr: ComplexTransform::new(g),
            kx: (0..g.nx).map(|i| g.derivative_kx(i)).collect(),
            ky: (0..g.ny).map(|j| g.derivative_ky(j)).collect(),
            kx2: (0..g.nx).map(|i| g.kx(i) * g.kx(i)).collect(),
            ky2: (0..g.ny).map(|j| g.ky(j) * g.ky(j)).collect(),
        }
    }

    /// Velocity kick of the impact: with G = ∇𝒯(h − ⟨h⟩), 𝒯 the multiplier
    /// tanh(|k|)/|k| (|k| in units 1/h₀), u ← r u − s G / sqrt(1 + |G|²):
    /// linear in G for small slopes, bounded by `s` for steep ones.
    pub fn impact(&mut self, f: &mut Field, r: f64, s: f64) {
        let n = f.h.len();
        let mean = f.h.iter().sum::<f64>() / n as f64;
        for (z, &h) in self.tr.buffer_mut().iter_mut().zip(&f.h) {
            *z = Complex64::new(h - mean, 0.0);
        }
        self.tr.forward();
        let spec = self.tr.buffer().to_vec();
        let (nx, ny) = (f.nx, f.ny);
        let mut grad = [vec![0.0; n], vec![0.0; n]];
        let comps = if ny > 1 { 2 } else { 1 };
        for (comp, g) in grad.iter_mut().enumerate().take(comps) {
            let buf = self.tr.buffer_mut();
            for j in 0..ny {
                for i in 0..nx {
                    let (kx, ky) = (self.kx[i], self.ky[j]);
                    let kk = kx.hypot(ky);
                    let t = if kk > 0.0 { kk.tanh() / kk } else { 0.0 };
                    let kc = if comp == 0 { kx } else { ky };
                    // ∂ → i k.
                    buf[j * nx + i] = spec[j * nx + i] * Complex64::new(0.0, kc * t);
                }
            }
            self.tr.inverse();
            for (gc, z) in g.iter_mut().zip(self.tr.buffer()) {
                *gc = z.re;
            }
        }
        let [grad_x, grad_y] = &grad;
        for (c, (&gx, &gy)) in grad_x.iter().zip(grad_y).enumerate() {
            let bound = 1.0 / (1.0 + gx * gx + gy * gy).sqrt();
            let h = f.h[c];
            let (u, v) = f.vel(c);
            f.mx[c] = h * (r * u - s * gx * bound);
            f.my[c] = h * (r * v - s * gy * bound);
        }
    }

    /// Exact decay of the velocity by the viscosity `nu` over `dt`:
    /// û ← exp(−ν|k|² dt) û, then h u from the new u.
    pub fn damp(&mut self, f: &mut Field, nu: f64, dt: f64) {
        let n = f.h.len();
        for comp in 0..2 {
            if comp == 1 && f.ny == 1 && f.my.iter().all(|&m| m == 0.0) {
                continue;
            }
            let buf = self.tr.buffer_mut();
            for (c, z) in buf.iter_mut().enumerate().take(n) {
                let (u, v) = f.vel(c);
                *z = Complex64::new(if comp == 0 { u } else { v }, 0.0);
            }
            self.tr.forward();
            let buf = self.tr.buffer_mut();
            for j in 0..f.ny {
                for i in 0..f.nx {
                    let k2 = self.kx2[i] + self.ky2[j];
                    buf[j * f.nx + i] *= (-nu * k2 * dt).exp();
                }
            }
            self.tr.inverse();
            for c in 0..n {
                let m = f.h[c] * self.tr.buffer()[c].re;
                if comp == 0 { f.mx[c] = m } else { f.my[c] = m }
            }
        }
    }

    /// Power spectrum |ĥ|² of h − ⟨h⟩ in FFT order (row-major like the grid).
    pub fn power(&mut self, f: &Field) -> Vec<f64> {
        let mean = f.h.iter().sum::<f64>() / f.h.len() as f64;
        for (z, &h) in self.tr.buffer_mut().iter_mut().zip(&f.h) {
            *z = Complex64::new(h - mean, 0.0);
        }
        self.tr.forward();
        self.tr.buffer().iter().map(|z| z.norm_sqr()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn impact_kick_is_the_finite_depth_pressure_impulse() {
        // h = 1 + a cos kx: u = s a tanh(k) sin kx, to first order in a (the
        // bound G/sqrt(1 + G²) changes it by O(a³)).
        for &(m, lx) in &[(1usize, 6.0), (3, 10.0)] {
            let n = 64;
            let mut f = Field::flat(n, 1, lx, 1.0);
            let k = TAU * m as f64 / lx;
            let a = 1e-6;
            for i in 0..n {
                f.h[i] += a * (k * (i as f64 + 0.5) * f.dx).cos();
            }
            let mut sp = Spectral::new(&f);
            sp.impact(&mut f, 0.0, 2.0);
            for i in 0..n {
                let x = (i as f64 + 0.5) * f.dx;
                let want = 2.0 * a * k.tanh() * (k * x).sin();
                let got = f.mx[i] / f.h[i];
                assert!((got - want).abs() < 1e-9 * a, "{got} vs {want}");
            }
        }
    }

    #[test]
    fn damping_is_the_exact_exponential_of_each_mode() {
        let n = 32;
        let mut f = Field::flat(n, 1, TAU, 1.0);
        for i in 0..n {
            f.mx[i] = (3.0 * (i as f64 + 0.5) * f.dx).sin();
        }
        let before = f.mx.clone();
        let mut sp = Spectral::new(&f);
        sp.damp(&mut f, 0.1, 0.3);
        let factor = (-(0.1 * 9.0) * 0.3f64).exp();
        for (a, b) in f.mx.iter().zip(&before) {
            assert!((a - factor * b).abs() < 1e-13);
        }
    }
}
