//! Steps per second of the oscillon lattice on a 64 × 64 lattice: velocity Verlet
//! (harmonic and anharmonic) and BAOAB Langevin.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shaken::lattice::{Langevin, Lattice, LatticeParams, Modulation};
use shaken::seed::rng;
use std::hint::black_box;

const STEPS: u64 = 100;

fn params(beta: Option<f64>, modulation: Option<Modulation>) -> LatticeParams {
    LatticeParams {
        n: 64,
        a: 1.0,
        m: 1.0,
        k1: 1.0,
        k2: 0.5,
        beta,
        modulation,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("lattice_64x64");
    g.throughput(Throughput::Elements(STEPS));
    let bath = Langevin {
        gamma: 0.1,
        temperature: 0.01,
    };
    let cases = [
        ("verlet_harmonic", params(None, None), false),
        ("verlet_anharmonic", params(Some(1.0), None), false),
        (
            "verlet_modulated",
            params(
                None,
                Some(Modulation {
                    amplitude: 0.1,
                    frequency: 0.2,
                }),
            ),
            false,
        ),
        ("baoab_harmonic", params(None, None), true),
    ];
    for (name, p, langevin) in cases {
        let mut l = Lattice::new(p);
        let mut r = rng(1, 0);
        l.randomize_velocities(bath.temperature, &mut r);
        g.bench_function(name, |b| {
            b.iter(|| {
                for _ in 0..STEPS {
                    if langevin {
                        l.baoab_step(0.05, &bath, &mut r);
                    } else {
                        l.verlet_step(0.05);
                    }
                }
                black_box(l.time())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
