//! The periodic spectral grid of the field models: one box, its mode numbers
//! and wavenumbers, and the two FFTs planned on it.
//!
//! Fields are stored row-major, `field[iy * nx + ix]`, with `x` the fast axis;
//! a 1D problem is the same grid with `ny = 1`. Mode numbers follow the FFT
//! order, `0, 1, …, n/2, −(n/2 − 1), …, −1` ([`mode`]), and the wavenumber of
//! mode `m` along a side of length `l` is `2π m / l` ([`Grid::kx`], [`Grid::ky`]);
//! derivatives drop the sign-less Nyquist mode of an even side
//! ([`Grid::derivative_kx`], [`Grid::derivative_ky`]).
//!
//! * [`Transform`] (Swift–Hohenberg): a real field to the non-negative `kx`
//!   half-plane of its spectrum (the field is real, so `ψ̂(−k) = ψ̂(k)*`),
//!   stored *column-major*, `spec[ikx * ny + iy]` for `ikx = 0..=nx/2` and
//!   `iy = 0..ny`, which makes the complex transform along `y` a batch of
//!   contiguous FFTs. It needs even sides ([`Grid::new`] checks them).
//! * [`ComplexTransform`] (the shallow layer): a complex field of any size
//!   transformed in place over the full plane, row-major like the field.
//!
//! Both are unnormalised in the forward direction, like the DFT
//! `Y_k = Σ_j ψ_j e^{−i k·x_j}`, and the inverse divides by `nx·ny`, so
//! `inverse(forward(ψ)) = ψ`. The continuum transform is `ψ̂(k) = dV · Y_k`
//! with `dV` the cell area (length in 1D).

use std::f64::consts::TAU;
use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

/// A grid the half-plane [`Transform`] cannot hold.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("grid: {0}")]
pub struct GridError(pub String);

/// Signed FFT mode number of index `i` on a side of `n` points:
/// `i` up to `n/2`, `i − n` above.
pub fn mode(i: usize, n: usize) -> i64 {
    if i <= n / 2 {
        i as i64
    } else {
        i as i64 - n as i64
    }
}

/// A periodic `lx × ly` box sampled on `nx × ny` points (`ny = 1`: 1D, `ly` unused).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Points along x (even, at least 4).
    pub nx: usize,
    /// Points along y (1 for a 1D problem, otherwise even and at least 4).
    pub ny: usize,
    /// Box length along x.
    pub lx: f64,
    /// Box length along y (ignored when `ny == 1`).
    pub ly: f64,
}

impl Grid {
    /// A checked grid for the half-plane [`Transform`]: sizes even and at
    /// least 4 (or `ny = 1`), lengths finite and positive. (A
    /// [`ComplexTransform`] takes any grid written out field by field.)
    pub fn new(nx: usize, ny: usize, lx: f64, ly: f64) -> Result<Self, GridError> {
        if nx < 4 || !nx.is_multiple_of(2) {
            return Err(GridError(format!(
                "nx = {nx}: need an even number of points, at least 4"
            )));
        }
        if ny != 1 && (ny < 4 || !ny.is_multiple_of(2)) {
            return Err(GridError(format!(
                "ny = {ny}: need 1 (a 1D problem) or an even number of points, at least 4"
            )));
        }
        if !(lx.is_finite() && lx > 0.0) || (ny > 1 && !(ly.is_finite() && ly > 0.0)) {
            return Err(GridError(format!(
                "box {lx} × {ly}: lengths must be finite and positive"
            )));
        }
        Ok(Self { nx, ny, lx, ly })
    }

    /// True for a 1D problem.
    pub fn is_1d(&self) -> bool {
        self.ny == 1
    }

    /// Number of stored `kx` columns, `nx/2 + 1`.
    pub fn nkx(&self) -> usize {
        self.nx / 2 + 1
    }

    /// Number of real grid points.
    pub fn n_points(&self) -> usize {
        self.nx * self.ny
    }

    /// Number of stored (half-plane) Fourier modes.
    pub fn n_modes(&self) -> usize {
        self.nkx() * self.ny
    }

    /// Grid spacing along x.
    pub fn dx(&self) -> f64 {
        self.lx / self.nx as f64
    }

    /// Grid spacing along y (1 for a 1D problem, so that `dV = dx`).
    pub fn dy(&self) -> f64 {
        if self.is_1d() {
            1.0
        } else {
            self.ly / self.ny as f64
        }
    }

    /// Cell volume `dV` (area in 2D, length in 1D).
    pub fn cell_volume(&self) -> f64 {
        self.dx() * self.dy()
    }

    /// Domain volume `V = lx·ly` (or `lx` in 1D).
    pub fn volume(&self) -> f64 {
        self.cell_volume() * self.n_points() as f64
    }

    /// Signed integer mode number along y for row `iy`.
    pub fn my(&self, iy: usize) -> i64 {
        mode(iy, self.ny)
    }

    /// Wavenumber along x of column `ix` (`0..nx`, FFT order; the half-plane
    /// columns `0..=nx/2` are the non-negative ones).
    pub fn kx(&self, ix: usize) -> f64 {
        TAU * mode(ix, self.nx) as f64 / self.lx
    }

    /// Wavenumber along y of row `iy` (0 in 1D).
    pub fn ky(&self, iy: usize) -> f64 {
        if self.is_1d() {
            0.0
        } else {
            TAU * self.my(iy) as f64 / self.ly
        }
    }

    /// [`Grid::kx`] for a derivative: zero on the Nyquist column of an even
    /// side, whose mode has no sign.
    pub fn derivative_kx(&self, ix: usize) -> f64 {
        if 2 * ix == self.nx { 0.0 } else { self.kx(ix) }
    }

    /// [`Grid::ky`] for a derivative: zero on the Nyquist row of an even side.
    pub fn derivative_ky(&self, iy: usize) -> f64 {
        if self.ny > 1 && 2 * iy == self.ny {
            0.0
        } else {
            self.ky(iy)
        }
    }

    /// Index of mode `(ikx, iy)` in a spectrum.
    pub fn index(&self, ikx: usize, iy: usize) -> usize {
        ikx * self.ny + iy
    }

    /// How many modes of the full plane the stored mode `(ikx, ·)` stands for:
    /// 1 on the self-conjugate columns `kx = 0` and `kx = Nyquist`, 2 elsewhere.
    pub fn multiplicity(&self, ikx: usize) -> f64 {
        if ikx == 0 || 2 * ikx == self.nx {
            1.0
        } else {
            2.0
        }
    }

    /// `(kx, ky, multiplicity)` of every stored mode, in spectrum order.
    pub fn modes(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        (0..self.nkx())
            .flat_map(move |ikx| (0..self.ny).map(move |iy| (ikx, iy)))
            .map(|(ikx, iy)| (self.kx(ikx), self.ky(iy), self.multiplicity(ikx)))
    }

    /// Enforces the symmetry of a real field's spectrum on the self-conjugate
    /// columns `kx = 0` and `kx = Nyquist`: `Y(·, −ky) = Y(·, ky)*`, real at
    /// `ky = 0` and `ky = Nyquist`. A floating-point FFT leaves ~1e-16 of
    /// antisymmetric part there; it is invisible to the inverse transform, so the
    /// nonlinear term cannot saturate it and an unstable mode would grow it
    /// without bound.
    pub fn make_hermitian(&self, spec: &mut [Complex64]) {
        let ny = self.ny;
        let last = self.nkx() - 1;
        for col in [0, last] {
            let c = &mut spec[col * ny..(col + 1) * ny];
            c[0].im = 0.0;
            if ny > 1 {
                c[ny / 2].im = 0.0;
                for iy in 1..ny / 2 {
                    let m = 0.5 * (c[iy] + c[ny - iy].conj());
                    c[iy] = m;
                    c[ny - iy] = m.conj();
                }
            }
        }
    }

    /// Whether mode `(ikx, iy)` survives the 2/3 rule (`|m| ≤ n/3` on each axis).
    pub fn inside_two_thirds(&self, ikx: usize, iy: usize) -> bool {
        let okx = 3 * ikx <= self.nx;
        let oky = self.is_1d() || 3 * self.my(iy).unsigned_abs() as usize <= self.ny;
        okx && oky
    }
}

/// A forward and an inverse complex FFT of one length, planned together.
struct Plans {
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl Plans {
    fn new(planner: &mut FftPlanner<f64>, n: usize) -> Self {
        Self {
            forward: planner.plan_fft_forward(n),
            inverse: planner.plan_fft_inverse(n),
        }
    }
}

/// FFT plans and scratch for one grid: made once, no allocation per transform.
pub struct Transform {
    grid: Grid,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    y: Plans,
    rows: Vec<Complex64>,
    cols: Vec<Complex64>,
    line: Vec<f64>,
    scratch: Vec<Complex64>,
}

const LENGTHS: &str = "FFT buffer lengths are fixed when the plan is made";

impl Transform {
    /// Plans the transforms for `grid`.
    pub fn new(grid: Grid) -> Self {
        let mut real = RealFftPlanner::<f64>::new();
        let r2c = real.plan_fft_forward(grid.nx);
        let c2r = real.plan_fft_inverse(grid.nx);
        let y = Plans::new(&mut FftPlanner::<f64>::new(), grid.ny);
        let scratch_len = r2c
            .get_scratch_len()
            .max(c2r.get_scratch_len())
            .max(y.forward.get_inplace_scratch_len())
            .max(y.inverse.get_inplace_scratch_len());
        let zero = Complex64::new(0.0, 0.0);
        Self {
            grid,
            r2c,
            c2r,
            y,
            rows: vec![zero; grid.n_modes()],
            cols: vec![zero; grid.n_modes()],
            line: vec![0.0; grid.nx],
            scratch: vec![zero; scratch_len],
        }
    }

    /// The grid this transform was planned for.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Forward DFT of a real field into the half-plane spectrum layout.
    pub fn forward(&mut self, field: &[f64], spec: &mut [Complex64]) {
        let (nx, ny, nkx) = (self.grid.nx, self.grid.ny, self.grid.nkx());
        assert_eq!(field.len(), nx * ny, "field length");
        assert_eq!(spec.len(), nkx * ny, "spectrum length");
        for iy in 0..ny {
            self.line.copy_from_slice(&field[iy * nx..(iy + 1) * nx]);
            self.r2c
                .process_with_scratch(
                    &mut self.line,
                    &mut self.rows[iy * nkx..(iy + 1) * nkx],
                    &mut self.scratch,
                )
                .expect(LENGTHS);
        }
        transpose(&self.rows, spec, ny, nkx);
        if ny > 1 {
            self.y.forward.process_with_scratch(spec, &mut self.scratch);
        }
        self.grid.make_hermitian(spec);
    }

    /// Inverse transform, normalised so that `inverse(forward(ψ)) = ψ`.
    pub fn inverse(&mut self, spec: &[Complex64], field: &mut [f64]) {
        let (nx, ny, nkx) = (self.grid.nx, self.grid.ny, self.grid.nkx());
        assert_eq!(field.len(), nx * ny, "field length");
        assert_eq!(spec.len(), nkx * ny, "spectrum length");
        self.cols.copy_from_slice(spec);
        if ny > 1 {
            self.y
                .inverse
                .process_with_scratch(&mut self.cols, &mut self.scratch);
        }
        transpose(&self.cols, &mut self.rows, nkx, ny);
        let scale = 1.0 / (nx * ny) as f64;
        for iy in 0..ny {
            let row = &mut self.rows[iy * nkx..(iy + 1) * nkx];
            // The kx = 0 and Nyquist entries of a real row are real; round-off
            // from the y transform leaves ~1e-16 imaginary parts there.
            row[0].im = 0.0;
            row[nkx - 1].im = 0.0;
            let out = &mut field[iy * nx..(iy + 1) * nx];
            self.c2r
                .process_with_scratch(row, out, &mut self.scratch)
                .expect(LENGTHS);
            for v in out.iter_mut() {
                *v *= scale;
            }
        }
    }
}

/// Complex FFT plans of one grid and the buffer they work on, in place over
/// the full plane (row-major, `buf[iy * nx + ix]`): rows along x, then
/// columns along y.
pub struct ComplexTransform {
    grid: Grid,
    x: Plans,
    y: Plans,
    buf: Vec<Complex64>,
    col: Vec<Complex64>,
}

impl ComplexTransform {
    /// Plans the transforms for `grid` (any `nx`, `ny` ≥ 1).
    pub fn new(grid: Grid) -> Self {
        let mut planner = FftPlanner::new();
        let zero = Complex64::new(0.0, 0.0);
        Self {
            grid,
            x: Plans::new(&mut planner, grid.nx),
            y: Plans::new(&mut planner, grid.ny),
            buf: vec![zero; grid.n_points()],
            col: vec![zero; grid.ny],
        }
    }

    /// The grid this transform was planned for.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The buffer, a field before [`ComplexTransform::forward`] and its
    /// spectrum after (in FFT order on both axes).
    pub fn buffer(&self) -> &[Complex64] {
        &self.buf
    }

    /// The buffer, to fill or to change.
    pub fn buffer_mut(&mut self) -> &mut [Complex64] {
        &mut self.buf
    }

    /// Forward DFT of the buffer, in place.
    pub fn forward(&mut self) {
        for row in self.buf.chunks_mut(self.grid.nx) {
            self.x.forward.process(row);
        }
        if self.grid.ny > 1 {
            self.columns(true);
        }
    }

    /// Inverse DFT of the buffer, in place, normalised so that
    /// `inverse(forward(ψ)) = ψ`.
    pub fn inverse(&mut self) {
        if self.grid.ny > 1 {
            self.columns(false);
        }
        for row in self.buf.chunks_mut(self.grid.nx) {
            self.x.inverse.process(row);
        }
        let scale = 1.0 / (self.grid.nx * self.grid.ny) as f64;
        self.buf.iter_mut().for_each(|z| *z *= scale);
    }

    fn columns(&mut self, forward: bool) {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        for i in 0..nx {
            for j in 0..ny {
                self.col[j] = self.buf[j * nx + i];
            }
            if forward {
                self.y.forward.process(&mut self.col)
            } else {
                self.y.inverse.process(&mut self.col)
            }
            for j in 0..ny {
                self.buf[j * nx + i] = self.col[j];
            }
        }
    }
}

/// `dst[c * rows + r] = src[r * cols + c]` for a `rows × cols` matrix, in
/// square tiles so both sides stay in cache on large grids.
fn transpose(src: &[Complex64], dst: &mut [Complex64], rows: usize, cols: usize) {
    const TILE: usize = 16;
    for r0 in (0..rows).step_by(TILE) {
        let r1 = (r0 + TILE).min(rows);
        for c0 in (0..cols).step_by(TILE) {
            let c1 = (c0 + TILE).min(cols);
            for r in r0..r1 {
                for c in c0..c1 {
                    dst[c * rows + r] = src[r * cols + c];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_single_mode() {
        for &(nx, ny) in &[(8usize, 1usize), (8, 6), (16, 12)] {
            let grid = Grid::new(nx, ny, 3.0, 2.0).unwrap();
            let mut tr = Transform::new(grid);
            // cos(kx x + ky y) with mode (2, -1) puts nx*ny/2 at (2,-1) only.
            let (ikx, my) = (2usize, if ny > 1 { -1i64 } else { 0 });
            let iy = if my < 0 { (ny as i64 + my) as usize } else { 0 };
            let mut f = vec![0.0; nx * ny];
            for y in 0..ny {
                for x in 0..nx {
                    let ph =
                        grid.kx(ikx) * x as f64 * grid.dx() + grid.ky(iy) * y as f64 * grid.dy();
                    f[y * nx + x] = ph.cos();
                }
            }
            let mut s = vec![Complex64::new(0.0, 0.0); grid.n_modes()];
            tr.forward(&f, &mut s);
            for (m, v) in s.iter().enumerate() {
                let want = if m == grid.index(ikx, iy) {
                    (nx * ny) as f64 / 2.0
                } else {
                    0.0
                };
                assert!(
                    (v.re - want).abs() < 1e-9 && v.im.abs() < 1e-9,
                    "mode {m}: {v}"
                );
            }
            let mut back = vec![0.0; nx * ny];
            tr.inverse(&s, &mut back);
            for (a, b) in f.iter().zip(&back) {
                assert!((a - b).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn the_complex_transform_agrees_with_the_half_plane_one_and_inverts() {
        // Odd sizes too: the complex transform takes any grid.
        for &(nx, ny) in &[(8usize, 1usize), (8, 6), (9, 5)] {
            let grid = Grid {
                nx,
                ny,
                lx: 3.0,
                ly: 2.0,
            };
            let f: Vec<f64> = (0..nx * ny).map(|i| ((i * 7) % 11) as f64 - 5.0).collect();
            let mut c = ComplexTransform::new(grid);
            for (z, &v) in c.buffer_mut().iter_mut().zip(&f) {
                *z = Complex64::new(v, 0.0);
            }
            c.forward();
            if nx % 2 == 0 && (ny == 1 || ny % 2 == 0) {
                let mut half = vec![Complex64::new(0.0, 0.0); grid.n_modes()];
                Transform::new(grid).forward(&f, &mut half);
                for ikx in 0..grid.nkx() {
                    for iy in 0..ny {
                        let d = half[grid.index(ikx, iy)] - c.buffer()[iy * nx + ikx];
                        assert!(d.norm() < 1e-9, "({ikx}, {iy}): {d}");
                    }
                }
            }
            c.inverse();
            for (z, &v) in c.buffer().iter().zip(&f) {
                assert!((z.re - v).abs() < 1e-12 && z.im.abs() < 1e-12);
            }
        }
    }
}
