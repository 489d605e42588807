//! Invariants of the spectral machinery, checked on random inputs: the real 2D
//! transform inverts exactly, its spectrum agrees with an independent full
//! complex FFT (analysis::spectrum), and the structure factor is real,
//! non-negative and Hermitian-consistent.

use proptest::prelude::*;
use shaken::analysis::spectrum::PowerSpectrum2d;
use shaken::swift_hohenberg::observe::SpectrumAverage;
use shaken::swift_hohenberg::{Grid, Numerics, Scheme, ShParams, Solver};

fn field(nx: usize, ny: usize, seed: u64) -> Vec<f64> {
    // A cheap deterministic pseudo-random field (LCG), independent of the solver's RNG.
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..nx * ny)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn spectrum_matches_an_independent_fft(hx in 2usize..12, hy in 2usize..12, lx in 1.0f64..50.0, ly in 1.0f64..50.0, seed in any::<u64>()) {
        let (nx, ny) = (2 * hx, 2 * hy);
        let grid = Grid::new(nx, ny, lx, ly).unwrap();
        let f = field(nx, ny, seed);
        let mut s = Solver::new(grid, &ShParams::standard(-0.1), Numerics { dt: 0.1, scheme: Scheme::Etd1, dealias: false }, 0).unwrap();
        s.set_field(&f).unwrap();
        let back = s.field();
        for (a, b) in f.iter().zip(&back) {
            prop_assert!((a - b).abs() < 1e-12);
        }
        let mut avg = SpectrumAverage::new(grid);
        avg.sample(&s);
        let reference = PowerSpectrum2d::of_field(&f, nx, ny, lx, ly);
        let scale = reference.s.iter().cloned().fold(0.0, f64::max);
        // Every full-plane mode of the solver's spectrum equals the oracle's value there.
        for (kx, ky, v) in avg.full_plane() {
            prop_assert!(v >= 0.0);
            let ix = reference.kx.iter().position(|&k| (k - kx).abs() < 1e-9 || (k + kx).abs() < 1e-9 && 2 * (kx * lx / std::f64::consts::TAU).round().abs() as usize == nx);
            let iy = reference.ky.iter().position(|&k| (k - ky).abs() < 1e-9 || (k + ky).abs() < 1e-9 && 2 * (ky * ly / std::f64::consts::TAU).round().abs() as usize == ny);
            let (Some(ix), Some(iy)) = (ix, iy) else { return Err(TestCaseError::fail(format!("mode ({kx}, {ky}) not found"))) };
            let want = reference.s[iy * nx + ix];
            prop_assert!((v - want).abs() < 1e-10 * scale.max(1e-300), "({kx}, {ky}): {v} vs {want}");
        }
        // Radial averages of the two agree shell by shell.
        let a = avg.radial();
        let b = reference.radial(shaken::swift_hohenberg::observe::shell_width(&grid));
        prop_assert_eq!(a.k.len(), b.k.len());
        for i in 0..a.k.len() {
            prop_assert!((a.value[i] - b.value[i]).abs() < 1e-10 * scale);
            prop_assert!((a.weight[i] - b.weight[i]).abs() < 1e-12);
        }
    }
}
