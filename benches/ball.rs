//! Ball speed: impacts per second at the default tolerance, the default
//! 2,000-value bifurcation diagram (sweep + transitions, no file output), and
//! the transitions of the bouncing ball (e = 0.5) over 1 < Γ < 11 at the
//! command line's default grid for e > 0 (500 points, 13 starts each).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shaken::ball::locate::locate;
use shaken::ball::sweep::{SweepOptions, bifurcation};
use shaken::ball::transitions::TransitionOptions;
use shaken::ball::{Ball, BallParams, Tolerances};
use shaken::output::Progress;
use std::hint::black_box;

fn impacts(c: &mut Criterion) {
    let n = 100_000u64;
    let mut group = c.benchmark_group("ball impacts");
    group.throughput(Throughput::Elements(n));
    for (name, gamma, e) in [
        ("rest orbit, gamma 3.0", 3.0, 0.0),
        ("relaunch orbit, gamma 3.5", 3.5, 0.0),
        ("chaotic, gamma 7.3", 7.3, 0.0),
        ("bouncing e = 0.5, gamma 2.2", 2.2, 0.5),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut ball = Ball::new(
                    BallParams {
                        gamma,
                        restitution: e,
                    },
                    Tolerances::default(),
                )
                .unwrap();
                let mut sum = 0.0;
                for _ in 0..n {
                    sum += ball.next_flight().unwrap().tau;
                }
                black_box(sum)
            })
        });
    }
    group.finish();
}

fn diagram(c: &mut Criterion) {
    let mut group = c.benchmark_group("ball diagram");
    group.sample_size(10);
    let quiet = Progress::new(0, "", true);
    group.bench_function("default 2000 values: sweep", |b| {
        b.iter(|| {
            bifurcation(&SweepOptions::default(), Tolerances::default(), &quiet)
                .unwrap()
                .len()
        })
    });
    group.bench_function("default 2000 values: transitions", |b| {
        b.iter(|| {
            locate(&TransitionOptions::default(), Tolerances::default(), &quiet)
                .unwrap()
                .len()
        })
    });
    let bouncing = TransitionOptions {
        restitution: 0.5,
        grid: TransitionOptions::default_grid(0.5),
        ..TransitionOptions::default()
    };
    group.bench_function("e = 0.5, 1 < gamma < 11: transitions", |b| {
        b.iter(|| {
            locate(&bouncing, Tolerances::default(), &quiet)
                .unwrap()
                .len()
        })
    });
    group.finish();
}

criterion_group!(benches, impacts, diagram);
criterion_main!(benches);
