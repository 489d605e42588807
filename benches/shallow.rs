//! Shallow-layer speed: transport steps (1D and 2D cell updates per second),
//! one saturated 2D drive cycle, and the Floquet onset search.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shaken::shallow::Numerics;
use shaken::shallow::scheme::{self, Field, Workspace};
use shaken::shallow::sim::{self, Layer};
use shaken::shallow::{Cycle, ShallowParams, analysis, linear};
use std::hint::black_box;

fn transport(c: &mut Criterion) {
    let mut group = c.benchmark_group("shallow transport step");
    for (name, nx, ny) in [("1D 4096 cells", 4096, 1), ("2D 128x128", 128, 128)] {
        let mut f = Field::flat(nx, ny, 40.0, 40.0);
        sim::add_noise(&mut f, 0.1, 1);
        for (m, h) in f.mx.iter_mut().zip(&f.h) {
            *m = 0.3 * (h - 1.0);
        }
        let mut ws = Workspace::default();
        group.throughput(Throughput::Elements((nx * ny) as u64));
        group.bench_function(name, |b| {
            b.iter(|| {
                scheme::transport_step(&mut f, 1e-3, 0.05, &mut ws);
                black_box(f.h[0])
            })
        });
    }
    group.finish();
}

fn drive_cycle(c: &mut Criterion) {
    // A saturated 2D pattern (peaks ~3 h), so the CFL bound sets the steps.
    let cycle = Cycle::new(&ShallowParams::default()).unwrap();
    let mut f = Field::flat(64, 64, 24.0, 24.0);
    sim::add_noise(&mut f, 1e-2, 5);
    let mut layer = Layer::new(cycle, f, Numerics::default());
    for _ in 0..25 {
        layer.advance_period();
    }
    let mut group = c.benchmark_group("shallow drive cycle");
    group.sample_size(10);
    group.bench_function("2D 64x64 saturated", |b| {
        b.iter(|| {
            layer.advance_period();
            black_box(layer.field.h[0])
        })
    });
    group.finish();
}

fn floquet(c: &mut Criterion) {
    let p = ShallowParams::default();
    let mut group = c.benchmark_group("shallow floquet");
    group.bench_function("multiplier, one k", |b| {
        let cycle = Cycle::new(&p).unwrap();
        b.iter(|| black_box(cycle.multiplier(black_box(1.5))))
    });
    group.sample_size(10);
    group.bench_function("onset search at f* = 0.44", |b| {
        b.iter(|| black_box(linear::onset(&p, analysis::K_MAX, analysis::D_GAMMA).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, transport, drive_cycle, floquet);
criterion_main!(benches);
