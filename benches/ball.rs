//! Ball speed: impacts per second at the default tolerance, the default
//! 2,000-value bifurcation diagram (sweep + transitions, no file output), and
//! the transitions of the bouncing ball (e = 0.5) over 1 < Γ < 11 at the
//! command line's default grid for e > 0 (500 points, 13 starts each), and
//! the high-resolution diagram command as a whole (`shaken ball bifurcation
//! --gamma-min 2 --gamma-max 10 --steps 2001 --transient 0 --impacts 2000`:
//! 4.0e6 samples streamed to the CSV and the density figure).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shaken::ball::locate::locate;
use shaken::ball::run::{BifurcationJob, Files, Setup};
use shaken::ball::sweep::{SweepOptions, bifurcation};
use shaken::ball::transitions::TransitionOptions;
use shaken::ball::{Ball, BallParams, Tolerances};
use shaken::output::Progress;
use shaken::scene::{Job, RunContext};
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

fn command(c: &mut Criterion) {
    let mut group = c.benchmark_group("ball bifurcation command");
    group.sample_size(10);
    let sweep = SweepOptions {
        gamma_min: 2.0,
        gamma_max: 10.0,
        steps: 2001,
        transient: 0,
        impacts: 2000,
        ..SweepOptions::default()
    };
    let files = Files {
        csv: Some("b.csv".into()),
        png: Some("b.png".into()),
        ..Files::default()
    };
    let setup = Setup {
        source: "benches/ball.rs".into(),
        files,
        ..Setup::default()
    };
    let job = BifurcationJob::new(sweep, setup).unwrap();
    let dir = std::env::temp_dir().join(format!("shaken-bench-ball-{}", std::process::id()));
    let ctx = RunContext {
        out_dir: dir.clone(),
        quiet: true,
    };
    group.bench_function(
        "2 < gamma < 10, 2001 values x 2000 flights: csv + png",
        |b| b.iter(|| job.run(&ctx).unwrap().files.len()),
    );
    group.finish();
    let _ = std::fs::remove_dir_all(dir);
}

criterion_group!(benches, impacts, diagram, command);
criterion_main!(benches);
