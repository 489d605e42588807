//! Work-precision of the EDMD layer: the statistical errors of the layer's mean
//! flight time and of its height-field structure factor against wall time, as the
//! number of cycles averaged and the box size grow, and the effect of the plate
//! root finder's tolerance.
//!
//! Scene: Γ = 3, f* = 0.4, h = 5σ, periodic, frictional, Bizon's law (the
//! reference box of `shaken validate ball`). Every run records the flights and,
//! at phase 0 of every cycle (the layer resting on the plate), the top-surface
//! height field on cells of 1σ × 1σ (see [`crate::edmd::scene`]). Samples and
//! flights before cycle [`TRANSIENT`] are dropped. Errors:
//! - flight time, `cycles` and `box`: the standard error `sd/√n` of the mean
//!   flight time over the flights that take off from cycle [`TRANSIENT`] on;
//! - structure factor, `cycles` and `box`: for each of the `n` height fields `h_c`
//!   (an empty cell takes the mean of the others), `δh = h_c − mean(h_c)` and
//!   `S_c(k) = |δĥ(k)|²/V` in the convention of [`crate::analysis::spectrum`],
//!   averaged over shells of width `2π/L`. With `S̄(k)` the mean over the samples
//!   and `SE(k) = sd_c(S_c(k))/√n`, the error is the relative standard error
//!   averaged over the shells of the band [`K_BAND`],
//!   `ε = ⟨SE(k)/S̄(k)⟩_{1 ≤ kσ ≤ 3}`: wavelengths from 2.1σ (above the 2σ
//!   Nyquist length of the grid) to 2πσ, shells present in every box of the
//!   sweep. For independent samples of a Gaussian field a shell of `m` modes
//!   (`m/2` independent, `ĥ(−k)` being the conjugate of `ĥ(k)`) has
//!   `SE/S̄ = √(2/(m n))`, so `ε` falls as `1/√n` with the cycles and, since
//!   `m ∝ kL`, roughly as `1/√L` with the box side;
//! - `plate_tol`: `|mean(tol) - mean(1e-15)|` of the mean flight time with the
//!   same seed. Trajectories are chaotic, so any change of the root tolerance
//!   decorrelates them within a few cycles: this difference is bounded below by
//!   the statistical error and shows where the tolerance stops mattering, not a
//!   convergence order.
//!
//! Both errors of a run come from the same run and carry its wall time.

use super::Point;
use crate::edmd::pattern::{HeightFields, HeightSpectrum};
use crate::edmd::scene::EdmdScene;
use crate::output::{Progress, Table};
use crate::scene::SceneFile;
use crate::validate::ball::small_box_scene;
use std::path::Path;
use std::time::Instant;

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Number of runs the sweep makes (for a progress bar).
pub const RUNS: u64 = 4 + 3 + 4;

/// Cycles dropped at the start of every run (settling from the initial lattice).
pub const TRANSIENT: u64 = 5;

/// Band of wavenumbers `[k_lo, k_hi]` (units of 1/σ) over which the relative
/// error of the structure factor is averaged.
pub const K_BAND: (f64, f64) = (1.0, 3.0);

fn scene(l: f64, cycles: u64, tol: f64) -> String {
    let mut s = small_box_scene("# shaken cost edmd", 3.0, l, cycles, 5, Some(tol));
    s.push_str("height_field = { phases = [0.0], cell = 1.0 }\n");
    s
}

/// What one run of the sweep measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunErrors {
    /// Mean flight time (cycles).
    pub flight: f64,
    /// Standard error of the mean flight time (cycles).
    pub flight_se: f64,
    /// Band-averaged relative standard error `ε` of the height-field structure
    /// factor (NaN with fewer than two samples).
    pub spectrum: f64,
    /// Wall time of the run (s).
    pub seconds: f64,
}

/// Band-averaged relative standard error `ε` (see the module docs) of the
/// radially averaged structure factor of `n` height fields, each `nx × ny`
/// row-major (`iy * nx + ix`) on an `lx × ly` box, stored one after another in
/// `fields`. NaN with fewer than two fields or no shell in [`K_BAND`].
pub fn spectrum_error(fields: &[f64], nx: usize, ny: usize, lx: f64, ly: f64) -> f64 {
    let fields: Vec<&[f64]> = fields.chunks_exact((nx * ny).max(1)).collect();
    if fields.len() < 2 {
        return f64::NAN;
    }
    let sp = HeightSpectrum::of_fields(&fields, nx, ny, [lx, ly]);
    let rel: Vec<f64> = (0..sp.k.len())
        .filter(|&b| (K_BAND.0..=K_BAND.1).contains(&sp.k[b]))
        .map(|b| sp.s_err[b] / sp.s[b])
        .collect();
    if rel.is_empty() {
        return f64::NAN;
    }
    rel.iter().sum::<f64>() / rel.len() as f64
}

/// Runs the sweep's scene in an `l × l` box for `cycles` cycles with plate root
/// tolerance `tol` and measures both errors.
pub fn run(l: f64, cycles: u64, tol: f64) -> Result<RunErrors, BoxError> {
    let f = SceneFile::from_text(Path::new("cost-edmd"), scene(l, cycles, tol))?;
    let sc = EdmdScene::from_file(&f)?;
    let dir = std::env::temp_dir().join(format!(
        "shaken-cost-edmd-{}-{l}-{cycles}-{tol:e}",
        std::process::id()
    ));
    let clock = Instant::now();
    let ran = sc.run_cycles(cycles, &dir, None, true);
    let seconds = clock.elapsed().as_secs_f64();
    let read = ran.and_then(|_| {
        let flights = Table::read(&dir.join("flight.csv"))?;
        let fields = HeightFields::read(&dir.join("height_field.npz"))?;
        Ok((flights, fields))
    });
    let _ = std::fs::remove_dir_all(&dir);
    let (t, hf) = read?;
    let c = t.column("flight_cycles").ok_or("no flight_cycles column")?;
    let tc = t.column("takeoff_cycle").ok_or("no takeoff_cycle column")?;
    let x: Vec<f64> = t
        .rows
        .iter()
        .filter(|r| r[tc] >= TRANSIENT as f64)
        .map(|r| r[c])
        .filter(|v| v.is_finite())
        .collect();
    let n = x.len().max(2) as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    let kept: Vec<f64> = (0..hf.cycle.len())
        .filter(|&s| hf.cycle[s] >= TRANSIENT as f64)
        .flat_map(|s| hf.field(s).iter().copied())
        .collect();
    Ok(RunErrors {
        flight: m,
        flight_se: (var / n).sqrt(),
        spectrum: spectrum_error(&kept, hf.nx, hf.ny, hf.l[0], hf.l[1]),
        seconds,
    })
}

/// The sweep: one flight-time point per run, and one structure-factor point for
/// each run of the cycles and box curves.
pub fn sweep(progress: &Progress) -> Result<Vec<Point>, BoxError> {
    let mut pts = Vec::new();
    let mut push = |curve: &str, setting: f64, error: f64, seconds: f64| {
        pts.push(Point {
            curve: curve.into(),
            setting,
            error,
            seconds,
        })
    };
    for cycles in [10u64, 20, 40, 80] {
        let r = run(10.0, cycles, 1e-12)?;
        push(
            "flight: cycles (10σ box)",
            cycles as f64,
            r.flight_se,
            r.seconds,
        );
        push(
            "S(k): cycles (10σ box)",
            cycles as f64,
            r.spectrum,
            r.seconds,
        );
        progress.inc(1);
    }
    for l in [5.0, 7.0, 14.0] {
        let r = run(l, 30, 1e-12)?;
        push("flight: box side (30 cycles)", l, r.flight_se, r.seconds);
        push("S(k): box side (30 cycles)", l, r.spectrum, r.seconds);
        progress.inc(1);
    }
    let reference = run(7.0, 30, 1e-15)?;
    progress.inc(1);
    for tol in [1e-5, 1e-8, 1e-11] {
        let r = run(7.0, 30, tol)?;
        push(
            "flight: plate_tol (7σ box, 30 cycles)",
            tol,
            (r.flight - reference.flight).abs(),
            r.seconds,
        );
        progress.inc(1);
    }
    Ok(pts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::spectrum::PowerSpectrum2d;
    use rand_distr::{Distribution, StandardNormal};
    use std::f64::consts::TAU;

    #[test]
    fn the_sweep_scene_is_a_valid_edmd_scene() {
        let f = SceneFile::from_text(Path::new("cost-edmd"), scene(7.0, 10, 1e-10)).unwrap();
        let sc = EdmdScene::from_file(&f).unwrap();
        assert_eq!(sc.cycles(), 10);
        assert!(sc.config.friction.is_some());
        assert!(sc.text.contains("height_field"));
    }

    #[test]
    fn spectrum_error_of_white_noise_matches_the_mode_count() {
        // Oracle: for white Gaussian noise a shell of m full-plane modes has
        // SE/S̄ = sqrt(2/(m n)) over n samples. Tolerance 12%: the estimate of
        // each shell's sd from n = 64 samples scatters by about 9%, the average
        // over the band's five shells by about 4%; counting all m modes as
        // independent would be off by 41%.
        let (nx, ny, l, n) = (16, 16, 16.0, 64);
        let mut rng = crate::seed::frozen::stream_in_state(3, 1);
        let fields: Vec<f64> = (0..nx * ny * n)
            .map(|_| StandardNormal.sample(&mut rng))
            .collect();
        let eps = spectrum_error(&fields, nx, ny, l, l);
        let r = PowerSpectrum2d::of_field(&fields[..nx * ny], nx, ny, l, l).radial(TAU / l);
        let expect: Vec<f64> =
            r.k.iter()
                .zip(&r.weight)
                .filter(|&(&k, _)| (K_BAND.0..=K_BAND.1).contains(&k))
                .map(|(_, &m)| (2.0 / (m * n as f64)).sqrt())
                .collect();
        assert_eq!(expect.len(), 5);
        let expect = expect.iter().sum::<f64>() / expect.len() as f64;
        assert!(
            (eps / expect - 1.0).abs() < 0.12,
            "ε = {eps}, expected {expect}"
        );
        // Four times the samples halve it. Tolerance 20% on the ratio: the estimate
        // from a quarter of the samples (16) scatters by about 8% on its own.
        let quarter = spectrum_error(&fields[..nx * ny * n / 4], nx, ny, l, l);
        println!(
            "white noise: ε = {eps:.4} (expected {expect:.4}), a quarter of the samples {quarter:.4}"
        );
        assert!(
            (eps / quarter / 0.5 - 1.0).abs() < 0.2,
            "{eps} vs {quarter}"
        );
        assert!(spectrum_error(&fields[..nx * ny], nx, ny, l, l).is_nan());
    }
}
