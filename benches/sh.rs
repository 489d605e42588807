//! Steps per second of the Swift–Hohenberg solver, single thread: ETDRK2 with
//! the cubic nonlinearity at 128², 256² and 512², once below onset with noise
//! (ε = −0.05, F = 0.01) and once above onset without noise (ε = 0.3, a growing
//! pattern). A deterministic run below onset is not benchmarked: its field decays
//! into subnormal floats, which are slow on x86 and measure nothing useful.
//! Criterion reports the throughput in elements/s = steps/s.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use shaken::swift_hohenberg::{Grid, Numerics, Scheme, ShParams, Solver};

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("sh_etdrk2_step");
    group.throughput(Throughput::Elements(1));
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(4));
    for n in [128usize, 256, 512] {
        for (epsilon, noise) in [(-0.05, 0.01), (0.3, 0.0)] {
            let mut p = ShParams::standard(epsilon);
            p.noise = noise;
            let l = (n / 4) as f64 * 2.0 * PI;
            let grid = Grid::new(n, n, l, l).expect("grid");
            let num = Numerics {
                dt: 0.5,
                scheme: Scheme::Etdrk2,
                dealias: false,
            };
            let mut s = Solver::new(grid, &p, num, 1).expect("solver");
            s.set_random_field(0.1, 1);
            let name = if noise > 0.0 {
                "noisy_preonset"
            } else {
                "deterministic_pattern"
            };
            group.bench_with_input(BenchmarkId::new(name, format!("{n}x{n}")), &n, |b, _| {
                b.iter(|| {
                    s.step();
                    black_box(s.spectrum()[1]);
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
