//! Time integration of the nonlinear model over drive cycles.

use super::scheme::{self, Field, Spectral, Workspace};
use super::{Cycle, Numerics};
use crate::seed::frozen::expanded;
use rand::RngExt;

/// A layer being driven: the field, the orbit it follows and the clock.
///
/// ```
/// use shaken::shallow::scheme::Field;
/// use shaken::shallow::sim::{Layer, add_noise};
/// use shaken::shallow::{Cycle, Numerics, ShallowParams};
///
/// let cycle = Cycle::new(&ShallowParams::default()).unwrap();
/// let mut field = Field::flat(32, 1, 8.0, 1.0);
/// add_noise(&mut field, 1e-3, 7);
/// let mass = field.mass();
/// let mut layer = Layer::new(cycle, field, Numerics::default());
/// layer.advance_period();
/// assert_eq!(layer.cycles_done, layer.cycle.period_cycles);
/// assert!((layer.field.mass() - mass).abs() < 1e-12 * mass);
/// ```
#[derive(Debug)]
pub struct Layer {
    /// The drive cycle in model units.
    pub cycle: Cycle,
    /// Thickness and momenta.
    pub field: Field,
    /// Accuracy knobs.
    pub numerics: Numerics,
    spectral: Spectral,
    ws: Workspace,
    /// Completed drive cycles.
    pub cycles_done: u64,
    /// Time steps taken.
    pub steps: u64,
    /// Smallest thickness seen after any step.
    pub min_h_seen: f64,
}

impl Layer {
    /// A layer in `field`, just after take-off.
    pub fn new(cycle: Cycle, field: Field, numerics: Numerics) -> Self {
        let spectral = Spectral::new(&field);
        let min_h_seen = field.min_h();
        Layer {
            cycle,
            field,
            numerics,
            spectral,
            ws: Workspace::default(),
            cycles_done: 0,
            steps: 0,
            min_h_seen,
        }
    }

    /// Integrate the transport for `duration` cycles, in flight (`landing`
    /// `None`) or on the plate since the landing at drive phase `landing`
    /// (Strang splitting: half viscosity and half basal friction, transport,
    /// the other halves).
    fn drift(&mut self, landing: Option<f64>, duration: f64) {
        let dt_cap = 1.0 / self.numerics.min_steps as f64;
        let n_min = (duration / dt_cap).ceil().max(1.0);
        let (mu, eps) = (self.cycle.mu, self.cycle.slip_speed);
        let mut left = duration;
        let mut taken = 0.0;
        while left > 0.0 {
            let c2 = self.cycle.sound2;
            let dt_cfl = self.field.cfl_dt(self.numerics.cfl, c2);
            let mut dt = (duration / n_min).min(dt_cfl);
            if dt >= left || left - dt < 1e-12 * duration {
                dt = left;
            }
            let nu = self.cycle.viscosity;
            let friction = landing.filter(|_| mu > 0.0).map(|t| t + taken);
            if let Some(t) = friction {
                let load = self.cycle.load_impulse(t, t + 0.5 * dt);
                scheme::coulomb(&mut self.field, mu, load, eps);
            }
            self.spectral.damp(&mut self.field, nu, 0.5 * dt);
            scheme::transport_step(&mut self.field, dt, c2, &mut self.ws);
            self.spectral.damp(&mut self.field, nu, 0.5 * dt);
            if let Some(t) = friction {
                let load = self.cycle.load_impulse(t + 0.5 * dt, t + dt);
                scheme::coulomb(&mut self.field, mu, load, eps);
            }
            self.min_h_seen = self.min_h_seen.min(self.field.min_h());
            self.steps += 1;
            taken += dt;
            left = duration - taken;
        }
    }

    /// `duration` cycles on the plate after a landing at drive phase
    /// `landing`: transport, viscosity and the basal Coulomb friction.
    pub fn advance_contact(&mut self, landing: f64, duration: f64) {
        self.drift(Some(landing), duration);
    }

    /// One period of the orbit (`cycle.period_cycles` drive cycles): flight,
    /// impact and contact of each segment, back to the first take-off phase.
    pub fn advance_period(&mut self) {
        let segments = self.cycle.segments.clone();
        let (r, k) = (self.cycle.impact_memory, self.cycle.lateral);
        for s in &segments {
            self.drift(None, s.flight);
            self.spectral.impact(&mut self.field, r, k * s.impact_speed);
            if s.contact > 0.0 {
                self.advance_contact(s.landing, s.contact);
            }
        }
        self.cycles_done += self.cycle.period_cycles;
    }
}

/// Add zero-mean uniform noise of amplitude `amp` to the thickness (mass is
/// unchanged up to round-off); `seed` selects the PCG-64 stream.
pub fn add_noise(field: &mut Field, amp: f64, seed: u64) {
    let mut rng = expanded(seed);
    let noise: Vec<f64> = (0..field.h.len())
        .map(|_| amp * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    let mean = noise.iter().sum::<f64>() / noise.len() as f64;
    for (h, z) in field.h.iter_mut().zip(&noise) {
        *h += z - mean;
    }
}

/// Cosine and sine coefficients of mode number `m` along x (averaged over y).
pub fn mode_x(field: &Field, m: usize) -> (f64, f64) {
    let (mut c, mut s) = (0.0, 0.0);
    let n = field.h.len() as f64;
    for j in 0..field.ny {
        for i in 0..field.nx {
            let x = std::f64::consts::TAU * m as f64 * (i as f64 + 0.5) / field.nx as f64;
            let d = field.h[j * field.nx + i] - 1.0;
            c += d * x.cos();
            s += d * x.sin();
        }
    }
    (2.0 * c / n, 2.0 * s / n)
}

/// Power of h − ⟨h⟩ binned into shells of integer mode number |m| = 0, 1, …,
/// nx/2 (square boxes in 2D); shell m has wavenumber 2π m / Lx.
pub fn shell_power(field: &Field) -> Vec<f64> {
    let mut sp = Spectral::new(field);
    let power = sp.power(field);
    let mut shells = vec![0.0; field.nx / 2 + 1];
    let signed = |i: usize, n: usize| {
        if i <= n / 2 {
            i as f64
        } else {
            i as f64 - n as f64
        }
    };
    for j in 0..field.ny {
        for i in 0..field.nx {
            let m = signed(i, field.nx).hypot(signed(j, field.ny)).round() as usize;
            if m < shells.len() {
                shells[m] += power[j * field.nx + i];
            }
        }
    }
    shells
}

/// Wavelength (units h₀) of the strongest Fourier shell of h − ⟨h⟩.
pub fn dominant_wavelength(field: &Field) -> f64 {
    let shells = shell_power(field);
    let best = shells
        .iter()
        .enumerate()
        .skip(1)
        .fold(
            (1, f64::NEG_INFINITY),
            |b, (m, &p)| if p > b.1 { (m, p) } else { b },
        );
    field.dx * field.nx as f64 / best.0 as f64
}

/// Wavenumber of fastest growth measured from two snapshots one cycle apart:
/// the per-shell amplitude ratio sqrt(P₁/P₀), maximised and refined by a
/// parabola through the best shell and its neighbours. Shells holding less
/// than 10⁻⁸ of the strongest one's power are at round-off and are skipped.
/// Returns (k, ratio at the best shell).
pub fn growth_peak(before: &Field, after: &Field) -> (f64, f64) {
    let (p0, p1) = (shell_power(before), shell_power(after));
    let floor = 1e-8 * p1.iter().skip(1).copied().fold(0.0, f64::max);
    let g: Vec<f64> = p0
        .iter()
        .zip(&p1)
        .map(|(&a, &b)| {
            if a > 0.0 && b > floor {
                (b / a).sqrt().ln()
            } else {
                f64::NEG_INFINITY
            }
        })
        .collect();
    let m = (1..g.len() - 1)
        .max_by(|&a, &b| g[a].total_cmp(&g[b]))
        .unwrap_or(1);
    let dk = std::f64::consts::TAU / (before.dx * before.nx as f64);
    let (gm, g0, gp) = (g[m - 1], g[m], g[m + 1]);
    let shift = if gm.is_finite() && gp.is_finite() && gm + gp - 2.0 * g0 < 0.0 {
        0.5 * (gm - gp) / (gm + gp - 2.0 * g0)
    } else {
        0.0
    };
    ((m as f64 + shift) * dk, g0.exp())
}

/// Correlation coefficient of two thickness deviations: −1 for a pattern that
/// inverts from one cycle to the next (an f/2 standing wave).
pub fn correlation(a: &Field, b: &Field) -> f64 {
    let (ma, mb) = (
        a.h.iter().sum::<f64>() / a.h.len() as f64,
        b.h.iter().sum::<f64>() / b.h.len() as f64,
    );
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.h.iter().zip(&b.h) {
        let (dx, dy) = (x - ma, y - mb);
        ab += dx * dy;
        aa += dx * dx;
        bb += dy * dy;
    }
    ab / (aa * bb).sqrt()
}
