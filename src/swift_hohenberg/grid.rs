//! Periodic grid, wavenumbers and the real 2D FFT used by the solver.
//!
//! Real fields are stored row-major, `field[iy * nx + ix]`, with `x` the fast
//! axis. Spectra hold the non-negative `kx` half-plane only (the field is real,
//! so `ψ̂(−k) = ψ̂(k)*`), stored *column-major*: `spec[ikx * ny + iy]` for
//! `ikx = 0..=nx/2` and `iy = 0..ny`. That layout makes the complex transform
//! along `y` a batch of contiguous FFTs. A 1D problem is the same grid with
//! `ny = 1`.
//!
//! The transforms are unnormalised in the forward direction, like the DFT
//! `Y_k = Σ_j ψ_j e^{−i k·x_j}`, and the inverse divides by `nx·ny`, so
//! `inverse(forward(ψ)) = ψ`. The continuum transform is `ψ̂(k) = dV · Y_k`
//! with `dV` the cell area (length in 1D).

use std::f64::consts::PI;
use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::SolverError;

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
    /// A checked grid; sizes must be even (or `ny = 1`) and lengths finite and positive.
    pub fn new(nx: usize, ny: usize, lx: f64, ly: f64) -> Result<Self, SolverError> {
        if nx < 4 || !nx.is_multiple_of(2) {
            return Err(SolverError::Grid(format!(
                "nx = {nx}: need an even number of points, at least 4"
            )));
        }
        if ny != 1 && (ny < 4 || !ny.is_multiple_of(2)) {
            return Err(SolverError::Grid(format!(
                "ny = {ny}: need 1 (a 1D problem) or an even number of points, at least 4"
            )));
        }
        if !(lx.is_finite() && lx > 0.0) || (ny > 1 && !(ly.is_finite() && ly > 0.0)) {
            return Err(SolverError::Grid(format!(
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
        if iy <= self.ny / 2 {
            iy as i64
        } else {
            iy as i64 - self.ny as i64
        }
    }

    /// Wavenumber along x of column `ikx`.
    pub fn kx(&self, ikx: usize) -> f64 {
        2.0 * PI * ikx as f64 / self.lx
    }

    /// Wavenumber along y of row `iy` (0 in 1D).
    pub fn ky(&self, iy: usize) -> f64 {
        if self.is_1d() {
            0.0
        } else {
            2.0 * PI * self.my(iy) as f64 / self.ly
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

/// FFT plans and scratch for one grid: made once, no allocation per transform.
pub struct Transform {
    grid: Grid,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    fwd_y: Arc<dyn Fft<f64>>,
    inv_y: Arc<dyn Fft<f64>>,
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
        let mut cplx = FftPlanner::<f64>::new();
        let fwd_y = cplx.plan_fft_forward(grid.ny);
        let inv_y = cplx.plan_fft_inverse(grid.ny);
        let scratch_len = r2c
            .get_scratch_len()
            .max(c2r.get_scratch_len())
            .max(fwd_y.get_inplace_scratch_len())
            .max(inv_y.get_inplace_scratch_len());
        let zero = Complex64::new(0.0, 0.0);
        Self {
            grid,
            r2c,
            c2r,
            fwd_y,
            inv_y,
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
            self.fwd_y.process_with_scratch(spec, &mut self.scratch);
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
            self.inv_y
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
}
