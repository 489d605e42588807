//! The exponential time-differencing stepper with exact Ornstein–Uhlenbeck noise.

use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use rustfft::num_complex::Complex64;

use super::SolverError;
use super::params::{Coefficients, Numerics, Scheme, ShParams};
use super::phi::phi123;
use super::{Grid, Transform};
use crate::seed::frozen::seed_mixed;

const ZERO: Complex64 = Complex64::new(0.0, 0.0);

/// Random stream used for the noise increments.
pub const NOISE_STREAM: u64 = 0;
/// Random stream used for random initial fields.
pub const INITIAL_STREAM: u64 = 1;

/// Per-mode coefficients of one step (all of length `n_modes`).
enum Stepping {
    Etd1 {
        e: Vec<f64>,
        p1: Vec<f64>,
    },
    Etdrk2 {
        e: Vec<f64>,
        p1: Vec<f64>,
        p2: Vec<f64>,
    },
    Etdrk4 {
        e: Vec<f64>,
        e2: Vec<f64>,
        q: Vec<f64>,
        f1: Vec<f64>,
        f2: Vec<f64>,
        f3: Vec<f64>,
    },
}

/// Evaluates `N̂(ψ̂)` pseudo-spectrally with preallocated buffers.
struct Nonlinear {
    g2: f64,
    g3: f64,
    gs: f64,
    /// Derivative wavenumbers (Nyquist entries set to zero), per mode.
    dkx: Vec<f64>,
    dky: Vec<f64>,
    /// 2/3-rule mask, empty when dealiasing is off.
    mask: Vec<bool>,
    psi: Vec<f64>,
    work: Vec<f64>,
    gx: Vec<f64>,
    gy: Vec<f64>,
    spec: Vec<Complex64>,
}

impl Nonlinear {
    fn new(grid: &Grid, c: &Coefficients, dealias: bool) -> Self {
        let (n, m) = (grid.n_points(), grid.n_modes());
        let mut dkx = vec![0.0; m];
        let mut dky = vec![0.0; m];
        let mut mask = Vec::new();
        for ikx in 0..grid.nkx() {
            for iy in 0..grid.ny {
                let i = grid.index(ikx, iy);
                dkx[i] = grid.derivative_kx(ikx);
                dky[i] = grid.derivative_ky(iy);
            }
        }
        if dealias {
            mask = (0..grid.nkx())
                .flat_map(|ikx| (0..grid.ny).map(move |iy| (ikx, iy)))
                .map(|(ikx, iy)| grid.inside_two_thirds(ikx, iy))
                .collect();
        }
        let square = c.gs != 0.0;
        Self {
            g2: c.g2,
            g3: c.g3,
            gs: c.gs,
            dkx,
            dky,
            mask,
            psi: vec![0.0; n],
            work: vec![0.0; n],
            gx: if square { vec![0.0; n] } else { Vec::new() },
            gy: if square { vec![0.0; n] } else { Vec::new() },
            spec: if square { vec![ZERO; m] } else { Vec::new() },
        }
    }

    fn eval(&mut self, tr: &mut Transform, u: &[Complex64], out: &mut [Complex64]) {
        tr.inverse(u, &mut self.psi);
        let (g2, g3) = (self.g2, self.g3);
        for (w, &p) in self.work.iter_mut().zip(&self.psi) {
            *w = p * p * (g2 - g3 * p);
        }
        tr.forward(&self.work, out);
        if self.gs != 0.0 {
            self.add_square_term(tr, u, out);
        }
        if !self.mask.is_empty() {
            for (o, &keep) in out.iter_mut().zip(&self.mask) {
                if !keep {
                    *o = ZERO;
                }
            }
        }
    }

    /// `out += gs · FT[∇·(|∇ψ|²∇ψ)]`, derivatives taken spectrally.
    fn add_square_term(&mut self, tr: &mut Transform, u: &[Complex64], out: &mut [Complex64]) {
        let ik = |k: f64, v: Complex64| Complex64::new(-k * v.im, k * v.re);
        for ((s, &v), &k) in self.spec.iter_mut().zip(u).zip(&self.dkx) {
            *s = ik(k, v);
        }
        tr.inverse(&self.spec, &mut self.gx);
        for ((s, &v), &k) in self.spec.iter_mut().zip(u).zip(&self.dky) {
            *s = ik(k, v);
        }
        tr.inverse(&self.spec, &mut self.gy);
        for (x, y) in self.gx.iter_mut().zip(self.gy.iter_mut()) {
            let g2 = *x * *x + *y * *y;
            *x *= g2;
            *y *= g2;
        }
        let gs = self.gs;
        tr.forward(&self.gx, &mut self.spec);
        for ((o, &s), &k) in out.iter_mut().zip(&self.spec).zip(&self.dkx) {
            *o += ik(k, s) * gs;
        }
        tr.forward(&self.gy, &mut self.spec);
        for ((o, &s), &k) in out.iter_mut().zip(&self.spec).zip(&self.dky) {
            *o += ik(k, s) * gs;
        }
    }
}

/// State and stepper of one stochastic Swift–Hohenberg run.
///
/// The state is the DFT `Y_k` of the field (see [`Transform`]); one call of
/// [`Solver::step`] advances it by `dt` with the chosen ETD scheme and then adds
/// the exact Ornstein–Uhlenbeck noise increment of every mode.
pub struct Solver {
    grid: Grid,
    coeff: Coefficients,
    numerics: Numerics,
    tr: Transform,
    rates: Vec<f64>,
    stepping: Stepping,
    /// Standard deviation of the noise increment of each mode (empty: no noise).
    noise_sd: Vec<f64>,
    rng: Pcg64,
    nl: Option<Nonlinear>,
    state: Vec<Complex64>,
    /// Stage buffers: N(u), N(a), N(b), N(c), a, b, c (as many as the scheme needs).
    stage: Vec<Vec<Complex64>>,
    time: f64,
    steps: u64,
}

impl Solver {
    /// A solver at ψ = 0, `t = 0`. `seed` drives the noise (stream [`NOISE_STREAM`]).
    pub fn new(
        grid: Grid,
        params: &ShParams,
        numerics: Numerics,
        seed: u64,
    ) -> Result<Self, SolverError> {
        let coeff = params.coefficients()?;
        numerics.validate()?;
        let h = numerics.dt;
        let rates: Vec<f64> = grid
            .modes()
            .map(|(kx, ky, _)| coeff.growth_rate(kx * kx + ky * ky))
            .collect();
        let map = |f: &dyn Fn(f64) -> f64| rates.iter().map(|&l| f(l)).collect::<Vec<f64>>();
        let stepping = match numerics.scheme {
            Scheme::Etd1 => Stepping::Etd1 {
                e: map(&|l| (l * h).exp()),
                p1: map(&|l| h * phi123(l * h)[0]),
            },
            Scheme::Etdrk2 => Stepping::Etdrk2 {
                e: map(&|l| (l * h).exp()),
                p1: map(&|l| h * phi123(l * h)[0]),
                p2: map(&|l| h * phi123(l * h)[1]),
            },
            Scheme::Etdrk4 => Stepping::Etdrk4 {
                e: map(&|l| (l * h).exp()),
                e2: map(&|l| (0.5 * l * h).exp()),
                q: map(&|l| 0.5 * h * phi123(0.5 * l * h)[0]),
                f1: map(&|l| {
                    let p = phi123(l * h);
                    h * (p[0] - 3.0 * p[1] + 4.0 * p[2])
                }),
                f2: map(&|l| {
                    let p = phi123(l * h);
                    h * (p[1] - 2.0 * p[2])
                }),
                f3: map(&|l| {
                    let p = phi123(l * h);
                    h * (4.0 * p[2] - p[1])
                }),
            },
        };
        // Exact OU increment: Var(ψ̂) = 2dV ∫0^h e^{2Ls} ds = dV·expm1(2Lh)/L, and
        // Y = ψ̂/dV, so Var(Y) = d·V·expm1(2Lh)/(L·dV²).
        let noise_sd = if coeff.d > 0.0 {
            let scale = coeff.d * grid.volume() / (grid.cell_volume() * grid.cell_volume());
            map(&|l| {
                let q = if l == 0.0 {
                    2.0 * h
                } else {
                    (2.0 * l * h).exp_m1() / l
                };
                (scale * q).sqrt()
            })
        } else {
            Vec::new()
        };
        let nl = if coeff.is_linear() {
            None
        } else {
            Some(Nonlinear::new(&grid, &coeff, numerics.dealias))
        };
        let n_stage = match (nl.is_some(), numerics.scheme) {
            (false, _) => 0,
            (true, Scheme::Etd1) => 1,
            (true, Scheme::Etdrk2) => 3,
            (true, Scheme::Etdrk4) => 7,
        };
        let m = grid.n_modes();
        Ok(Self {
            grid,
            coeff,
            numerics,
            tr: Transform::new(grid),
            rates,
            stepping,
            noise_sd,
            rng: seed_mixed(seed, NOISE_STREAM),
            nl,
            state: vec![ZERO; m],
            stage: vec![vec![ZERO; m]; n_stage],
            time: 0.0,
            steps: 0,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The integrated coefficients.
    pub fn coefficients(&self) -> &Coefficients {
        &self.coeff
    }

    /// The numerical settings.
    pub fn numerics(&self) -> &Numerics {
        &self.numerics
    }

    /// Linear growth rate of every stored mode.
    pub fn growth_rates(&self) -> &[f64] {
        &self.rates
    }

    /// Largest time step forward Euler could take on this grid, `2/max|L(k)|`:
    /// the explicit stability limit the exponential schemes do not have.
    pub fn explicit_dt_limit(&self) -> f64 {
        2.0 / self.rates.iter().fold(0.0f64, |a, &l| a.max(l.abs()))
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The spectral state `Y_k` (half-plane layout of [`Transform`]).
    pub fn spectrum(&self) -> &[Complex64] {
        &self.state
    }

    /// Replaces the spectral state; its length must be `grid.n_modes()`.
    pub fn set_spectrum(&mut self, spec: &[Complex64]) -> Result<(), SolverError> {
        if spec.len() != self.state.len() {
            return Err(SolverError::Shape {
                got: spec.len(),
                want: self.state.len(),
            });
        }
        self.state.copy_from_slice(spec);
        self.grid.make_hermitian(&mut self.state);
        Ok(())
    }

    /// Sets the real field (row-major, `nx·ny` values).
    pub fn set_field(&mut self, field: &[f64]) -> Result<(), SolverError> {
        if field.len() != self.grid.n_points() {
            return Err(SolverError::Shape {
                got: field.len(),
                want: self.grid.n_points(),
            });
        }
        self.tr.forward(field, &mut self.state);
        Ok(())
    }

    /// Sets a white-noise field of standard deviation `amplitude` drawn from
    /// stream [`INITIAL_STREAM`] of `seed`.
    pub fn set_random_field(&mut self, amplitude: f64, seed: u64) {
        let mut rng = seed_mixed(seed, INITIAL_STREAM);
        let field: Vec<f64> = (0..self.grid.n_points())
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                amplitude * z
            })
            .collect();
        self.tr.forward(&field, &mut self.state);
    }

    /// Writes the real field into `out` (`nx·ny` values).
    pub fn field_into(&mut self, out: &mut [f64]) {
        self.tr.inverse(&self.state, out);
    }

    /// The real field as a new vector.
    pub fn field(&mut self) -> Vec<f64> {
        let mut out = vec![0.0; self.grid.n_points()];
        self.field_into(&mut out);
        out
    }

    /// Root-mean-square of ψ over the box (Parseval, no transform needed).
    pub fn rms(&self) -> f64 {
        let g = &self.grid;
        let mut sum = 0.0;
        for ikx in 0..g.nkx() {
            let w = g.multiplicity(ikx);
            for v in &self.state[ikx * g.ny..(ikx + 1) * g.ny] {
                sum += w * v.norm_sqr();
            }
        }
        let n = g.n_points() as f64;
        (sum / (n * n)).sqrt()
    }

    /// Structure factor of the current state per stored mode,
    /// `S_k = |ψ̂(k)|²/V = |Y_k|² dV²/V`, added to `acc`.
    pub fn add_structure_factor(&self, acc: &mut [f64]) {
        let g = &self.grid;
        let f = g.cell_volume() * g.cell_volume() / g.volume();
        for (a, v) in acc.iter_mut().zip(&self.state) {
            *a += f * v.norm_sqr();
        }
    }

    /// Number of nonlinear evaluations per step: the states the scheme
    /// evaluates `N` on (`u` and, for ETDRK2, `a`; for ETDRK4, `a`, `b`, `c`).
    pub(crate) fn stage_count(&self) -> usize {
        match self.stepping {
            Stepping::Etd1 { .. } => 1,
            Stepping::Etdrk2 { .. } => 2,
            Stepping::Etdrk4 { .. } => 4,
        }
    }

    /// One step of stored mode `i` with the nonlinear term replaced by a
    /// linear one, `N(x) = gains[s]·x` on the `s`-th state the scheme
    /// evaluates it on (zero outside the 2/3 rule when dealiasing): the
    /// deterministic step is then `u → m·u`. Returns `m` and writes each
    /// stage's state as a multiple of `u` into `stages` (`stages[0] = 1`);
    /// both have [`Solver::stage_count`] entries. A linear solver ignores
    /// `gains`.
    pub(crate) fn linearised_step(&self, i: usize, gains: &[f64], stages: &mut [f64]) -> f64 {
        let on = self
            .nl
            .as_ref()
            .is_some_and(|nl| nl.mask.is_empty() || nl.mask[i]);
        let g = |s: usize| if on { gains[s] } else { 0.0 };
        stages[0] = 1.0;
        match &self.stepping {
            Stepping::Etd1 { e, p1 } => e[i] + g(0) * p1[i],
            Stepping::Etdrk2 { e, p1, p2 } => {
                let a = e[i] + g(0) * p1[i];
                stages[1] = a;
                a + (g(1) * a - g(0)) * p2[i]
            }
            Stepping::Etdrk4 {
                e,
                e2: half,
                q,
                f1,
                f2,
                f3,
            } => {
                let a = half[i] + g(0) * q[i];
                let b = half[i] + g(1) * a * q[i];
                let c = a * half[i] + (2.0 * g(2) * b - g(0)) * q[i];
                stages[1..4].copy_from_slice(&[a, b, c]);
                e[i] + g(0) * f1[i] + 2.0 * (g(1) * a + g(2) * b) * f2[i] + g(3) * c * f3[i]
            }
        }
    }

    /// Variance of the noise increment of each stored mode in units of the
    /// structure factor, `<|ΔY_k|²>·dV²/V` (empty without noise).
    pub(crate) fn noise_variances(&self) -> Vec<f64> {
        let g = &self.grid;
        let f = g.cell_volume() * g.cell_volume() / g.volume();
        self.noise_sd.iter().map(|sd| f * sd * sd).collect()
    }

    /// Advances by `n` steps.
    pub fn run(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// One step of length `dt`.
    pub fn step(&mut self) {
        match self.nl.as_mut() {
            None => {
                let e = match &self.stepping {
                    Stepping::Etd1 { e, .. }
                    | Stepping::Etdrk2 { e, .. }
                    | Stepping::Etdrk4 { e, .. } => e,
                };
                for (u, &e) in self.state.iter_mut().zip(e) {
                    *u *= e;
                }
            }
            Some(nl) => {
                let u = &mut self.state;
                let tr = &mut self.tr;
                match &self.stepping {
                    Stepping::Etd1 { e, p1 } => {
                        let nu = &mut self.stage[0];
                        nl.eval(tr, u, nu);
                        for i in 0..u.len() {
                            u[i] = u[i] * e[i] + nu[i] * p1[i];
                        }
                    }
                    Stepping::Etdrk2 { e, p1, p2 } => {
                        let [nu, na, a] = &mut self.stage[..] else {
                            unreachable!("three stages")
                        };
                        nl.eval(tr, u, nu);
                        for i in 0..u.len() {
                            a[i] = u[i] * e[i] + nu[i] * p1[i];
                        }
                        nl.eval(tr, a, na);
                        for i in 0..u.len() {
                            u[i] = a[i] + (na[i] - nu[i]) * p2[i];
                        }
                    }
                    Stepping::Etdrk4 {
                        e,
                        e2,
                        q,
                        f1,
                        f2,
                        f3,
                    } => {
                        let [nu, na, nb, nc, a, b, c] = &mut self.stage[..] else {
                            unreachable!("seven stages")
                        };
                        nl.eval(tr, u, nu);
                        for i in 0..u.len() {
                            a[i] = u[i] * e2[i] + nu[i] * q[i];
                        }
                        nl.eval(tr, a, na);
                        for i in 0..u.len() {
                            b[i] = u[i] * e2[i] + na[i] * q[i];
                        }
                        nl.eval(tr, b, nb);
                        for i in 0..u.len() {
                            c[i] = a[i] * e2[i] + (nb[i] * 2.0 - nu[i]) * q[i];
                        }
                        nl.eval(tr, c, nc);
                        for i in 0..u.len() {
                            u[i] = u[i] * e[i]
                                + nu[i] * f1[i]
                                + (na[i] + nb[i]) * (2.0 * f2[i])
                                + nc[i] * f3[i];
                        }
                    }
                }
            }
        }
        if !self.noise_sd.is_empty() {
            self.add_noise();
        }
        self.steps += 1;
        self.time = self.steps as f64 * self.numerics.dt;
    }

    /// Adds the OU increment: complex modes get `sd/√2·(ζ1 + iζ2)`, the
    /// self-conjugate (real) modes `sd·ζ`, and the pairs `(0, ±ky)`,
    /// `(Nyquist, ±ky)` are drawn once and kept conjugate so that the field stays real.
    fn add_noise(&mut self) {
        let g = self.grid;
        let ny = g.ny;
        let rng = &mut self.rng;
        let mut z = || -> f64 { StandardNormal.sample(rng) };
        for ikx in 0..g.nkx() {
            let col = ikx * ny;
            if g.multiplicity(ikx) == 2.0 {
                for i in col..col + ny {
                    let s = self.noise_sd[i] * std::f64::consts::FRAC_1_SQRT_2;
                    self.state[i] += Complex64::new(s * z(), s * z());
                }
            } else {
                self.state[col].re += self.noise_sd[col] * z();
                if ny > 1 {
                    let half = ny / 2;
                    self.state[col + half].re += self.noise_sd[col + half] * z();
                    for iy in 1..half {
                        let s = self.noise_sd[col + iy] * std::f64::consts::FRAC_1_SQRT_2;
                        let w = Complex64::new(s * z(), s * z());
                        self.state[col + iy] += w;
                        self.state[col + ny - iy] += w.conj();
                    }
                }
            }
        }
    }
}
