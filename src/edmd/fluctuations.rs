//! The noisy waves of a layer below onset: the structure factor of its
//! top-surface height and the temporal correlation of its modes, with errors.
//!
//! Below the onset of patterns the surface carries transient, disordered waves
//! at the pattern's wavelength whose amplitude grows as Γ nears Γc (Goldman,
//! Swift & Swinney, PRL 92, 174302, 2004); the stochastic Swift–Hohenberg model
//! describes them. This module measures them on the height fields a run
//! records (`observe.height_field`), at one phase of the cycle, one frame per
//! cycle:
//!
//! - **The f/2 part** `S_{f/2}(k) = ⟨|ψ̂_k(n) − ψ̂_k(n + 1)|²⟩/4V` over pairs
//!   of frames one cycle apart: a wave that changes sign every cycle keeps its
//!   whole power, a motion slower than a cycle (the layer heaping on the box's
//!   scale) loses it, and white noise keeps half of its own.
//! - **The peak**: the shell of the highest `S_{f/2}` at `k_min ≤ k ≤ k_max`,
//!   by default up to [`K_MAX`] and from the second shell on: the first (one wavelength across the box) holds the
//!   layer's slow motions on the box's own scale (heaping, sloshing) in only
//!   four to eight modes.
//! - **The phase**: the recorded phase whose fields carry the most f/2 power at
//!   the peak, unless one is asked for.
//! - **Amplitudes** `ψ̂_k(n)` of `ψ = h − ⟨h⟩` at cycle `n` (empty cells at the
//!   mean), in the convention of [`crate::analysis::spectrum`]. An f/2 wave
//!   changes sign every cycle, so the raw amplitudes of the peak shell one cycle
//!   apart anticorrelate; then every amplitude is taken as `(−1)ⁿ ψ̂_k(n)` (the
//!   slowly varying envelope). `S(k)` does not see the sign.
//! - **Shells** `|k| ∈ [(i − ½)Δk, (i + ½)Δk)`, `Δk = 2π/L`, `i ≥ 1`: the mean
//!   `S` of their modes, and the correlation `C(τ) = Re⟨a(n) a*(n + τ)⟩/⟨|a|²⟩`
//!   of each mode of the half plane (the other half are their conjugates),
//!   averaged over the shell's modes, its error the standard error over them.
//!   The decay rate `r` of `C(τ) ≈ A e^{−rτ}` (per cycle) is a weighted
//!   straight-line fit of `ln C` over the lags before `C` first falls below
//!   [`DECAY_FLOOR`] or within three errors of zero; `A < 1` is the part of
//!   the power that decorrelates within a cycle (grain-scale roughness).
//! - **Rings**: the modes of one exact `|k|` (the box's lattice of wavenumbers
//!   has several per shell), the finer grid `shaken sh fit` reads.
//! - **Errors.** For Gaussian amplitudes `|ψ̂_k|²` correlates in time as
//!   `|C(τ)|²`, so the mean of `N` frames over `M` independent modes (half a
//!   group's modes) has the relative error `√(2τ_int/(N M))`, with
//!   `τ_int = ½ + Σ_{τ≥1} C(τ)²` summed over the measured lags and the fitted
//!   exponential's tail beyond them. A ring takes its shell's `τ_int`. This
//!   uses every mode's correlation rather than the short time series of one
//!   group's mean, whose own autocorrelation time a run of a few correlation
//!   times underestimates.

use super::pattern::{HeightFields, finite_mean};
use crate::analysis::fit::{FitError, fit_line};
use crate::analysis::grid::mode;
use crate::analysis::spectrum::Fft2;
use crate::output::plot::{Figure, Series};
use crate::output::{Csv, Provenance};
use crate::scene::BoxError;
use rustfft::num_complex::Complex64;
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::TAU;
use std::path::Path;

/// The decay fit stops where `C(τ)` falls below this.
pub const DECAY_FLOOR: f64 = 0.1;

/// What to measure; `None` takes the default named.
#[derive(Debug, Clone, PartialEq)]
pub struct FluctuationOptions {
    /// Phase of the fields (default: the phase with the most power at the peak).
    pub phase: Option<f64>,
    /// First cycle used (default: after the first fifth of the recorded cycles).
    pub from_cycle: Option<f64>,
    /// Longest lag of the autocorrelation, cycles (at most half the frames).
    pub max_lag: usize,
    /// Least wavenumber of the peak, 1/σ (default: 1.5 Δk, from the second shell).
    pub k_min: Option<f64>,
    /// Largest wavenumber of the peak, 1/σ (default [`K_MAX`]).
    pub k_max: Option<f64>,
}

/// The peak is sought at `k ≤ 1/σ` by default (wavelengths of 2π σ and more):
/// the patterns of vibrated layers are longer than the layer is deep, several
/// grain diameters, and the grain-scale roughness of the surface is no wave.
pub const K_MAX: f64 = 1.0;

impl Default for FluctuationOptions {
    fn default() -> Self {
        Self {
            phase: None,
            from_cycle: None,
            max_lag: 20,
            k_min: None,
            k_max: None,
        }
    }
}

/// The fitted decay of a shell's modes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Decay {
    /// Decay rate, per cycle.
    pub rate: f64,
    /// Its standard error.
    pub error: f64,
    /// `C` extrapolated to lag 0.
    pub amplitude: f64,
    /// Lags fitted (1 ..= this).
    pub lags: usize,
}

/// The power of a group of modes (a shell or a ring).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Power {
    /// Mean `|k|` of its modes, 1/σ.
    pub k: f64,
    /// `S`, σ⁴.
    pub s: f64,
    /// Standard error of `S`.
    pub s_err: f64,
    /// `S_{f/2}`, the power of the waves that change sign from cycle to cycle, σ⁴.
    pub s_half: f64,
    /// Its standard error.
    pub s_half_err: f64,
    /// Modes (full plane).
    pub modes: usize,
}

impl Power {
    /// The power of `modes` modes at `k` with the standard errors of `S` over
    /// `frames` fields and of `S_{f/2}` over `pairs` pairs of consecutive ones:
    /// `S sqrt(2 τ_int / (N M))` with `M` the independent modes (a mode and
    /// its mirror are one).
    fn with_errors(
        k: f64,
        s: f64,
        s_half: f64,
        modes: usize,
        tau_int: f64,
        frames: f64,
        pairs: f64,
    ) -> Self {
        let m_ind = (modes as f64 / 2.0).max(1.0);
        Power {
            k,
            s,
            s_err: s * (2.0 * tau_int / (frames * m_ind)).sqrt(),
            s_half,
            s_half_err: s_half * (2.0 * tau_int / (pairs * m_ind)).sqrt(),
            modes,
        }
    }

    /// `k,S,S_err,S_half,S_half_err,modes`.
    fn row(&self) -> [f64; 6] {
        [
            self.k,
            self.s,
            self.s_err,
            self.s_half,
            self.s_half_err,
            self.modes as f64,
        ]
    }
}

/// The columns of [`Power::row`].
const POWER_COLUMNS: [&str; 6] = ["k", "S", "S_err", "S_half", "S_half_err", "modes"];

/// One shell of width `Δk`.
#[derive(Debug, Clone, Serialize)]
pub struct Shell {
    /// Its power (errors with its own `τ_int`).
    #[serde(flatten)]
    pub power: Power,
    /// Integrated autocorrelation time of `|ψ̂_k|²`, cycles.
    pub tau_int: f64,
    /// `C(τ)`, `τ = 0 ..= max_lag` cycles.
    pub c: Vec<f64>,
    /// Standard error of `C(τ)` over the shell's modes.
    pub c_err: Vec<f64>,
    /// The fitted decay, if resolved.
    pub decay: Option<Decay>,
}

/// The modes of one exact `|k|`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Ring {
    /// Its power (errors with its shell's `τ_int`).
    #[serde(flatten)]
    pub power: Power,
    /// Index of its shell.
    pub shell: usize,
}

/// The measured fluctuations of one run.
#[derive(Debug, Clone, Serialize)]
pub struct Fluctuations {
    /// Phase of the fields used.
    pub phase: f64,
    /// Every recorded phase and its mean `S_{f/2}` at its peak shell.
    pub phase_power: Vec<(f64, f64)>,
    /// First cycle used.
    pub from_cycle: f64,
    /// Frames (cycles) used.
    pub frames: usize,
    /// Box sides, σ.
    pub l: [f64; 2],
    /// Shell width `2π/L`, `L` the longer side.
    pub dk: f64,
    /// Shells `i = 1, 2, …` (index `i − 1`); empty shells have no modes.
    pub shells: Vec<Shell>,
    /// Rings in order of `|k|`.
    pub rings: Vec<Ring>,
    /// Index of the peak shell.
    pub peak: usize,
    /// Correlation of raw peak amplitudes one cycle apart (−1: an f/2 wave).
    pub raw_lag1: f64,
    /// Whether the amplitudes were taken as `(−1)ⁿ ψ̂` (f/2 waves).
    pub alternating: bool,
}

/// Which shell and ring each FFT mode belongs to.
struct Groups {
    /// `(shell, ring)` of each FFT mode (`None` for k = 0).
    of_mode: Vec<Option<(usize, usize)>>,
    shell_k: Vec<f64>,
    shell_modes: Vec<usize>,
    ring_k: Vec<f64>,
    ring_modes: Vec<usize>,
    ring_shell: Vec<usize>,
}

impl Groups {
    fn new(nx: usize, ny: usize, l: [f64; 2]) -> Self {
        let dk = TAU / l[0].max(l[1]);
        let k_of = |j: usize| {
            let kx = TAU * mode(j % nx, nx) as f64 / l[0];
            let ky = TAU * mode(j / nx, ny) as f64 / l[1];
            kx.hypot(ky)
        };
        // Rings keyed by |k|² in units of Δk², to a millionth.
        let key = |k: f64| ((k / dk).powi(2) * 1e6).round() as i64;
        let mut rings: BTreeMap<i64, (f64, usize)> = BTreeMap::new();
        for j in 0..nx * ny {
            let k = k_of(j);
            if (k / dk).round() >= 1.0 {
                rings.entry(key(k)).or_insert((k, 0)).1 += 1;
            }
        }
        let ring_index: BTreeMap<i64, usize> =
            rings.keys().enumerate().map(|(i, &q)| (q, i)).collect();
        let ring_k: Vec<f64> = rings.values().map(|v| v.0).collect();
        let ring_modes: Vec<usize> = rings.values().map(|v| v.1).collect();
        let ring_shell: Vec<usize> = ring_k
            .iter()
            .map(|k| (k / dk).round() as usize - 1)
            .collect();
        let shells = ring_shell.last().map_or(0, |s| s + 1);
        let (mut shell_k, mut shell_modes) = (vec![0.0; shells], vec![0; shells]);
        for ((&k, &m), &sh) in ring_k.iter().zip(&ring_modes).zip(&ring_shell) {
            shell_k[sh] += k * m as f64;
            shell_modes[sh] += m;
        }
        for (i, (k, &m)) in shell_k.iter_mut().zip(&shell_modes).enumerate() {
            *k = if m > 0 {
                *k / m as f64
            } else {
                (i + 1) as f64 * dk
            };
        }
        let of_mode = (0..nx * ny)
            .map(|j| {
                let k = k_of(j);
                let r = *ring_index.get(&key(k))?;
                Some((ring_shell[r], r))
            })
            .collect();
        Self {
            of_mode,
            shell_k,
            shell_modes,
            ring_k,
            ring_modes,
            ring_shell,
        }
    }
}

/// The FFT of a field with its mean removed, non-finite cells at the mean.
fn transform(field: &[f64], fft: &mut Fft2) -> Vec<Complex64> {
    let mean = finite_mean(field);
    let mut m: Vec<Complex64> = field
        .iter()
        .map(|&h| Complex64::new(if h.is_finite() { h - mean } else { 0.0 }, 0.0))
        .collect();
    fft.forward(&mut m);
    m
}

/// Per ring, the mean `S` over the frames and `S_{f/2}` over the pairs of
/// frames one cycle apart, and the number of such pairs.
fn ring_power(
    frames: &BTreeMap<i64, Vec<Complex64>>,
    groups: &Groups,
    norm: f64,
) -> (Vec<f64>, Vec<f64>, usize) {
    let n = groups.ring_k.len();
    let (mut sum, mut half, mut pairs) = (vec![0.0; n], vec![0.0; n], 0usize);
    for (c, m) in frames {
        let next = frames.get(&(c + 1));
        pairs += usize::from(next.is_some());
        for (j, a) in m.iter().enumerate() {
            if let Some((_, r)) = groups.of_mode[j] {
                sum[r] += norm * a.norm_sqr();
                if let Some(b) = next {
                    half[r] += 0.25 * norm * (a - b[j]).norm_sqr();
                }
            }
        }
    }
    let frames = frames.len().max(1) as f64;
    let per = |v: Vec<f64>, count: f64| -> Vec<f64> {
        v.iter()
            .zip(&groups.ring_modes)
            .map(|(x, &m)| x / (m as f64 * count.max(1.0)))
            .collect()
    };
    (per(sum, frames), per(half, pairs as f64), pairs)
}

/// Mean `C(τ)` over `modes` of the frames `frames` (transforms keyed by
/// cycle), amplitudes multiplied by `sign^n`, with its standard error over the
/// modes.
fn correlation(
    frames: &BTreeMap<i64, Vec<Complex64>>,
    modes: &[usize],
    lag: usize,
    sign: f64,
) -> (f64, f64) {
    let per_mode: Vec<f64> = modes
        .iter()
        .filter_map(|&j| {
            let (mut num, mut den) = (0.0, 0.0);
            for (c, m) in frames {
                let Some(later) = frames.get(&(c + lag as i64)) else {
                    continue;
                };
                let (a, b) = (m[j], later[j]);
                num += (a * b.conj()).re;
                den += 0.5 * (a.norm_sqr() + b.norm_sqr());
            }
            (den > 0.0).then(|| sign.powi(lag as i32) * num / den)
        })
        .collect();
    let n = per_mode.len() as f64;
    let mean = per_mode.iter().sum::<f64>() / n;
    let var = per_mode.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

impl Fluctuations {
    /// Measures the fluctuations of `fields`.
    pub fn of_fields(fields: &HeightFields, opts: &FluctuationOptions) -> Result<Self, BoxError> {
        let name = fields.name();
        let (nx, ny, l) = (fields.nx, fields.ny, fields.l);
        let samples = fields.cycle.len();
        let (first, last) = (fields.cycle[0], fields.cycle[samples - 1]);
        let from = opts
            .from_cycle
            .unwrap_or_else(|| (first + (last - first) / 5.0).ceil());
        if opts.max_lag == 0 {
            return Err("the longest lag must be at least 1 cycle".into());
        }
        let mut phases: Vec<f64> = fields.phase.clone();
        phases.sort_by(f64::total_cmp);
        phases.dedup();
        if let Some(p) = opts.phase
            && !phases.iter().any(|q| (q - p).abs() < 1e-9)
        {
            return Err(
                format!("{name}: no field recorded at phase {p}; recorded: {phases:?}").into(),
            );
        }
        let groups = Groups::new(nx, ny, l);
        let n_shells = groups.shell_k.len();
        let dv = (l[0] / nx as f64) * (l[1] / ny as f64);
        let norm = dv * dv / (l[0] * l[1]);
        let mut fft = Fft2::new(nx, ny);
        let at_phase = |p: f64| -> Vec<usize> {
            (0..samples)
                .filter(|&s| (fields.phase[s] - p).abs() < 1e-9 && fields.cycle[s] >= from)
                .collect()
        };
        let transforms = |chosen: &[usize], fft: &mut Fft2| -> BTreeMap<i64, Vec<Complex64>> {
            chosen
                .iter()
                .map(|&s| {
                    (
                        fields.cycle[s].round() as i64,
                        transform(fields.field(s), fft),
                    )
                })
                .collect()
        };
        let to_shells = |ring: &[f64]| -> Vec<f64> {
            let mut shell = vec![0.0; n_shells];
            for ((s, &m), &sh) in ring.iter().zip(&groups.ring_modes).zip(&groups.ring_shell) {
                shell[sh] += s * m as f64;
            }
            for (s, &m) in shell.iter_mut().zip(&groups.shell_modes) {
                *s /= m.max(1) as f64;
            }
            shell
        };
        let k_min = opts.k_min.unwrap_or(1.5 * TAU / l[0].max(l[1]));
        let k_max = opts.k_max.unwrap_or(K_MAX);
        let inside = |k: f64| k >= k_min && k <= k_max;
        if !(k_min.is_finite() && k_max.is_finite() && groups.shell_k.iter().any(|&k| inside(k))) {
            return Err(format!(
                "no shell of the box lies in the peak's window {k_min} ≤ k ≤ {k_max} (the \
                 shells run from {:.4} to {:.4}/σ)",
                groups.shell_k.first().copied().unwrap_or(0.0),
                groups.shell_k.last().copied().unwrap_or(0.0)
            )
            .into());
        }
        let peak_of = |s: &[f64]| -> usize {
            (0..s.len())
                .filter(|&b| groups.shell_modes[b] > 0 && inside(groups.shell_k[b]))
                .max_by(|&a, &b| s[a].total_cmp(&s[b]))
                .unwrap_or(0)
        };
        // Every phase's transforms and ring powers, once: the phase is chosen on
        // them and the chosen one's are kept.
        let mut per_phase: Vec<_> = phases
            .iter()
            .map(|&p| {
                let frames = transforms(&at_phase(p), &mut fft);
                let power = ring_power(&frames, &groups, norm);
                (p, frames, power)
            })
            .collect();
        let phase_power: Vec<(f64, f64)> = per_phase
            .iter()
            .map(|(p, _, power)| {
                let half = to_shells(&power.1);
                (*p, half[peak_of(&half)])
            })
            .collect();
        let phase = opts.phase.unwrap_or_else(|| {
            phase_power
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(phases[0], |p| p.0)
        });
        let at = per_phase
            .iter()
            .position(|(p, _, _)| (p - phase).abs() < 1e-9)
            .unwrap_or(0);
        let (_, frames, (ring_s, ring_half, pairs)) = per_phase.swap_remove(at);
        if frames.len() < 4 {
            return Err(format!(
                "{name}: {} fields at phase {phase} from cycle {from} on (the last is at \
                 cycle {last}); the correlations need at least 4",
                frames.len()
            )
            .into());
        }
        let n_frames = frames.len() as f64;
        let max_lag = opts.max_lag.min(frames.len() / 2);
        if pairs < 2 {
            return Err(format!(
                "{name}: fewer than two pairs of fields one cycle apart at phase {phase}"
            )
            .into());
        }
        let pairs = pairs as f64;
        let (shell_s, shell_half) = (to_shells(&ring_s), to_shells(&ring_half));
        let peak = peak_of(&shell_half);
        // Half-plane modes of each shell: one of each conjugate pair.
        let mut half: Vec<Vec<usize>> = vec![Vec::new(); n_shells];
        for j in 0..nx * ny {
            let (mx, my) = (mode(j % nx, nx), mode(j / nx, ny));
            if let Some((sh, _)) = groups.of_mode[j]
                && (my > 0 || (my == 0 && mx > 0))
            {
                half[sh].push(j);
            }
        }
        let raw_lag1 = correlation(&frames, &half[peak], 1, 1.0).0;
        let alternating = raw_lag1 < 0.0;
        let sign = if alternating { -1.0 } else { 1.0 };
        let shells: Vec<Shell> = (0..n_shells)
            .map(|b| {
                let modes = groups.shell_modes[b];
                let (c, c_err): (Vec<f64>, Vec<f64>) = if half[b].len() >= 2 {
                    (0..=max_lag)
                        .map(|lag| correlation(&frames, &half[b], lag, sign))
                        .unzip()
                } else {
                    (vec![f64::NAN; max_lag + 1], vec![f64::NAN; max_lag + 1])
                };
                let decay = fit_decay(&c, &c_err).ok().flatten();
                let tau_int = tau_int(&c, decay);
                Shell {
                    power: Power::with_errors(
                        groups.shell_k[b],
                        shell_s[b],
                        shell_half[b],
                        modes,
                        tau_int,
                        n_frames,
                        pairs,
                    ),
                    tau_int,
                    c,
                    c_err,
                    decay,
                }
            })
            .collect();
        let rings = (0..groups.ring_k.len())
            .map(|r| {
                let shell = groups.ring_shell[r];
                Ring {
                    power: Power::with_errors(
                        groups.ring_k[r],
                        ring_s[r],
                        ring_half[r],
                        groups.ring_modes[r],
                        shells[shell].tau_int,
                        n_frames,
                        pairs,
                    ),
                    shell,
                }
            })
            .collect();
        Ok(Self {
            phase,
            phase_power,
            from_cycle: from,
            frames: frames.len(),
            l,
            dk: TAU / l[0].max(l[1]),
            shells,
            rings,
            peak,
            raw_lag1,
            alternating,
        })
    }

    /// The peak shell.
    pub fn peak_shell(&self) -> &Shell {
        &self.shells[self.peak]
    }

    /// Relative statistical error of `S` at the peak shell.
    pub fn peak_relative_error(&self) -> f64 {
        let p = self.peak_shell().power;
        p.s_err / p.s
    }

    /// The rings as rows `k,S,S_err,S_half,S_half_err,modes` (`shaken sh fit`
    /// reads `k,S,S_err`).
    pub fn rings_csv(&self) -> Csv {
        let mut csv = Csv::new(&POWER_COLUMNS);
        for r in &self.rings {
            csv.push(&r.power.row());
        }
        csv
    }

    /// The shells as rows `k,S,S_err,S_half,S_half_err,modes,tau_int,rate,rate_err`
    /// (decay rate per cycle, NaN where unresolved).
    pub fn shells_csv(&self) -> Csv {
        let columns: Vec<&str> = POWER_COLUMNS
            .iter()
            .copied()
            .chain(["tau_int", "rate", "rate_err"])
            .collect();
        let mut csv = Csv::new(&columns);
        for s in self.shells.iter().filter(|s| s.power.modes > 0) {
            let (r, e) = s.decay.map_or((f64::NAN, f64::NAN), |d| (d.rate, d.error));
            let mut row = s.power.row().to_vec();
            row.extend([s.tau_int, r, e]);
            csv.push(&row);
        }
        csv
    }

    /// The peak shell's autocorrelation as rows `lag,C,C_err` (lag in cycles).
    pub fn autocorrelation_csv(&self) -> Csv {
        let p = self.peak_shell();
        let mut csv = Csv::new(&["lag", "C", "C_err"]);
        for (t, (c, e)) in p.c.iter().zip(&p.c_err).enumerate() {
            csv.push(&[t as f64, *c, *e]);
        }
        csv
    }

    /// Writes `fluctuations.csv` (rings), `shells.csv` and `autocorrelation.csv`
    /// into `dir`.
    pub fn write(&self, dir: &Path, prov: Provenance) -> std::io::Result<()> {
        let prov = prov
            .with("phase", self.phase)
            .with("from cycle", self.from_cycle)
            .with("frames", self.frames)
            .with(
                "amplitudes",
                if self.alternating {
                    "(-1)^n psi_k(n): f/2 waves"
                } else {
                    "psi_k(n)"
                },
            )
            .with(
                "peak shell k",
                format!("{:.5} 1/σ", self.peak_shell().power.k),
            );
        self.rings_csv()
            .write(&dir.join("fluctuations.csv"), &prov)?;
        self.shells_csv().write(&dir.join("shells.csv"), &prov)?;
        self.autocorrelation_csv()
            .write(&dir.join("autocorrelation.csv"), &prov)
    }

    /// `S(k)` of the rings and the shells with their error bars, log axes.
    pub fn spectrum_figure(&self, title: String) -> Figure {
        let mut fig = Figure::new(title, "k (1/σ)", "S(k) (σ⁴)");
        fig.y_log = true;
        let (k, s, e): (Vec<f64>, Vec<f64>, Vec<f64>) = self
            .rings
            .iter()
            .map(|r| r.power)
            .filter(|r| r.s > 0.0)
            .map(|r| (r.k, r.s, r.s_err))
            .fold((vec![], vec![], vec![]), |mut acc, (k, s, e)| {
                acc.0.push(k);
                acc.1.push(s);
                acc.2.push(e);
                acc
            });
        fig.push(Series::dots(
            "S, rings (one |k| each)",
            k.iter().copied().zip(s.iter().copied()).collect(),
            0,
            3,
        ));
        push_error_bars(&mut fig, &k, &s, &e, 0);
        let half: Vec<(f64, f64)> = self
            .rings
            .iter()
            .map(|r| r.power)
            .filter(|r| r.s_half > 0.0)
            .map(|r| (r.k, r.s_half))
            .collect();
        fig.push(Series::dots("S_f/2, rings", half, 2, 3));
        let shells: Vec<(f64, f64)> = self
            .shells
            .iter()
            .map(|s| s.power)
            .filter(|s| s.modes > 0 && s.s > 0.0)
            .map(|s| (s.k, s.s))
            .collect();
        fig.push(Series::line("shells of width 2π/L", shells, 1));
        fig
    }

    /// The peak shell's `C(τ)` with its error bars and the fitted decay.
    pub fn autocorrelation_figure(&self, title: String) -> Figure {
        let p = self.peak_shell();
        let mut fig = Figure::new(title, "lag τ (cycles)", "C(τ)");
        let lags: Vec<f64> = (0..p.c.len()).map(|t| t as f64).collect();
        let pts = lags.iter().zip(&p.c).map(|(&t, &c)| (t, c)).collect();
        fig.push(Series::line("C(τ) of the peak shell", pts, 0).with_dots(3));
        push_error_bars(&mut fig, &lags, &p.c, &p.c_err, 0);
        if let Some(d) = p.decay {
            let fit = lags
                .iter()
                .map(|&t| (t, d.amplitude * (-d.rate * t).exp()))
                .collect();
            fig.push(Series::line(
                format!("{:.3} e^(−{:.4} τ)", d.amplitude, d.rate),
                fit,
                1,
            ));
        }
        fig
    }
}

/// `½ + Σ_{τ≥1} C(τ)²` over the measured lags, plus the tail of the fitted
/// exponential beyond them.
fn tau_int(c: &[f64], decay: Option<Decay>) -> f64 {
    let measured: f64 = c
        .iter()
        .skip(1)
        .filter(|v| v.is_finite())
        .map(|v| v * v)
        .sum();
    let tail = decay.map_or(0.0, |d| {
        let q = (-2.0 * d.rate).exp();
        if d.rate > 0.0 {
            d.amplitude.powi(2) * q.powi(c.len() as i32) / (1.0 - q)
        } else {
            0.0
        }
    });
    0.5 + measured + tail
}

/// Vertical bars `y ± err` at `x` (lower ends clipped for log axes).
pub fn push_error_bars(fig: &mut Figure, x: &[f64], y: &[f64], err: &[f64], color: usize) {
    for ((&x, &y), &e) in x.iter().zip(y).zip(err) {
        if !(e.is_finite() && y.is_finite()) {
            continue;
        }
        let lo = if fig.y_log {
            (y - e).max(y * 1e-3)
        } else {
            y - e
        };
        fig.push(Series::line("", vec![(x, lo), (x, y + e)], color).unlabelled());
    }
}

/// `ln C(τ) = ln A − rτ` over `τ = 1 ..` while `C` stays above
/// [`DECAY_FLOOR`] and three errors; `Ok(None)` when fewer than two lags qualify.
fn fit_decay(c: &[f64], err: &[f64]) -> Result<Option<Decay>, FitError> {
    let lags: Vec<usize> = (1..c.len())
        .take_while(|&t| c[t] > DECAY_FLOOR && c[t] > 3.0 * err[t])
        .collect();
    if lags.len() < 2 {
        return Ok(None);
    }
    let x: Vec<f64> = lags.iter().map(|&t| t as f64).collect();
    let y: Vec<f64> = lags.iter().map(|&t| c[t].ln()).collect();
    let w: Vec<f64> = lags.iter().map(|&t| err[t] / c[t]).collect();
    let line = fit_line(&x, &y, Some(&w))?;
    Ok(Some(Decay {
        rate: -line.slope,
        error: line.slope_err,
        amplitude: line.intercept.exp(),
        lags: lags.len(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, StandardNormal};

    /// Fields of standing waves on every mode of the shell |k| = 4Δk whose
    /// amplitudes are AR(1) processes with factor `a` and flip sign every
    /// cycle: `C(τ) = a^τ`, rate `−ln a`.
    #[test]
    fn alternating_wave_decays_at_its_rate() {
        let (n, lx) = (32usize, 32.0);
        let dk = TAU / lx;
        let waves: Vec<(f64, f64)> = (-5i32..=5)
            .flat_map(|mx| (0i32..=5).map(move |my| (mx, my)))
            .filter(|&(mx, my)| my > 0 || mx > 0)
            .filter(|&(mx, my)| (f64::from(mx * mx + my * my).sqrt()).round() == 4.0)
            .map(|(mx, my)| (dk * f64::from(mx), dk * f64::from(my)))
            .collect();
        let a: f64 = 0.7;
        let mut rng = crate::seed::rng(3, 0);
        let mut amp = vec![[0.0f64; 2]; waves.len()];
        let (mut height, mut cycle, mut phase) = (Vec::new(), Vec::new(), Vec::new());
        for c in 0..2000 {
            for v in amp.iter_mut().flatten() {
                let z: f64 = StandardNormal.sample(&mut rng);
                *v = a * *v + (1.0 - a * a).sqrt() * z;
            }
            let sign = if c % 2 == 0 { 1.0 } else { -1.0 };
            for iy in 0..n {
                for ix in 0..n {
                    let (x, y) = (ix as f64 * lx / n as f64, iy as f64 * lx / n as f64);
                    let h: f64 = waves
                        .iter()
                        .zip(&amp)
                        .map(|(&(kx, ky), [p, q])| {
                            let th = kx * x + ky * y;
                            p * th.cos() + q * th.sin()
                        })
                        .sum();
                    height.push(5.0 + sign * h);
                }
            }
            cycle.push(c as f64);
            phase.push(0.0);
        }
        let fields = HeightFields::from_parts(n, n, [lx, lx], height, cycle, phase);
        let f = Fluctuations::of_fields(&fields, &FluctuationOptions::default()).unwrap();
        // The shell of |k| = 4Δk (shell i holds |k| ∈ [(i − ½)Δk, (i + ½)Δk), i ≥ 1).
        assert_eq!(f.peak, 3);
        assert!(
            f.alternating && f.raw_lag1 < -0.6,
            "raw lag 1 {}",
            f.raw_lag1
        );
        let shell = f.peak_shell();
        let (p, d) = (shell.power, shell.decay.expect("a resolved decay"));
        assert!(
            (d.rate + a.ln()).abs() < 4.0 * d.error + 0.02,
            "{d:?} vs {}",
            -a.ln()
        );
        assert!((d.amplitude - 1.0).abs() < 0.1);
        // Power: ψ = A cos + B sin with ⟨A²⟩ = ⟨B²⟩ = 1 puts ⟨|ψ̂|²⟩/V = V/2
        // on each of ±k, every mode of the shell.
        assert_eq!(p.modes, 2 * waves.len());
        let expect = lx * lx / 2.0;
        assert!(
            (p.s - expect).abs() < 4.0 * p.s_err,
            "S {} ± {} vs {expect}",
            p.s,
            p.s_err
        );
        // |ψ̂|² of a Gaussian AR(1) amplitude correlates as a^{2τ}, so
        // τ_int = ½ (1 + a²)/(1 − a²).
        let tau = 0.5 * (1.0 + a * a) / (1.0 - a * a);
        assert!(
            (shell.tau_int - tau).abs() < 0.1 * tau,
            "τ_int {} vs {tau}",
            shell.tau_int
        );
        // The shell's rings (|m|² = 13, 16, 17, 18, 20) share its power.
        let rings: Vec<&Ring> = f.rings.iter().filter(|r| r.shell == 3).collect();
        assert!(rings.len() >= 3);
        for r in rings {
            assert!(
                (r.power.s - expect).abs() < 4.0 * r.power.s_err,
                "ring {r:?} vs {expect}"
            );
        }
        // Shells without waves hold nothing.
        assert!(f.shells[1].power.s < 1e-20 * expect);
    }
}
