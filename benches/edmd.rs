//! EDMD speed: collisions per second (throughput = collisions), and the two
//! event calendars on the same update pattern.

use criterion::{BatchSize, Bencher, Criterion, Throughput, criterion_group, criterion_main};
use rand::RngExt;
use shaken::edmd::bench::elastic_gas_engine;
use shaken::edmd::calendar::{Calendar, IndexedHeap, Tournament};
use shaken::edmd::scene::EdmdScene;
use shaken::edmd::{Engine, Omega, Spin};
use shaken::scene::SceneFile;
use shaken::seed::frozen::stream_in_state;
use std::hint::black_box;
use std::path::Path;

/// As in the `shaken` binary, which these benches stand for.
#[global_allocator]
static ALLOC: shaken::memory::HugePages = shaken::memory::HugePages;

const BATCH: u64 = 200_000;

/// Times `BATCH` collisions from a copy of `engine`.
fn collisions_batch<S: Spin>(b: &mut Bencher, engine: &Engine<S>) {
    b.iter_batched(
        || engine.clone(),
        |mut e| {
            let c0 = e.stats().collisions();
            while e.stats().collisions() < c0 + BATCH {
                e.step();
            }
            black_box(e.time())
        },
        BatchSize::LargeInput,
    )
}

/// Times one drive period from a copy of `engine`.
fn one_cycle<S: Spin>(b: &mut Bencher, engine: &Engine<S>, period: f64) {
    b.iter_batched(
        || engine.clone(),
        |mut e| {
            let t = e.time() + period;
            e.run_until(t, |_, _| {});
            black_box(e.stats().collisions())
        },
        BatchSize::LargeInput,
    )
}

fn gas(c: &mut Criterion) {
    let n = 32_000usize;
    let mut e = elastic_gas_engine(n, 0.30, 1).expect("engine");
    while e.stats().pair < 10 * n as u64 {
        e.step();
    }
    let mut g = c.benchmark_group("edmd");
    g.sample_size(10);
    g.throughput(Throughput::Elements(BATCH));
    g.bench_function("elastic_gas_32000_phi0.30", |b| collisions_batch(b, &e));
    // A settled Bizon case b layer in a 30σ × 30σ box (settled once, untimed).
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/edmd-bizon-b.toml"
    ))
    .expect("scene")
    .replace("box = [100.0, 100.0]", "box = [30.0, 30.0]")
    .replace("particles = 60000", "depth = 5.42");
    let file = SceneFile::from_text(Path::new("bizon-b-30"), text).expect("toml");
    let sc = EdmdScene::from_file(&file).expect("scene");
    let mut layer = sc.engine::<Omega>().expect("engine");
    layer.run_until(6.0 * sc.period, |_, _| {});
    g.bench_function("bizon_b_30x30_settled", |b| collisions_batch(b, &layer));
    g.finish();

    // What friction costs: one drive cycle of the same settled layer with the rough
    // rule (angular state carried) and without it (`Engine<()>`, no angular state).
    let mut g = c.benchmark_group("edmd effect cost");
    g.sample_size(10);
    let smooth_text = file
        .text
        .replace("friction = { mu = 0.5, beta0 = 0.35 }\n", "");
    let smooth_file =
        SceneFile::from_text(Path::new("bizon-b-30-smooth"), smooth_text).expect("toml");
    let smooth_sc = EdmdScene::from_file(&smooth_file).expect("scene");
    assert!(
        smooth_sc.config.friction.is_none(),
        "the smooth variant still has friction"
    );
    let mut smooth = smooth_sc.engine::<()>().expect("engine");
    smooth.run_until(6.0 * smooth_sc.period, |_, _| {});
    let period = sc.period;
    g.bench_function("one cycle, frictional (rough rule)", |b| {
        one_cycle(b, &layer, period)
    });
    g.bench_function("one cycle, frictionless (smooth rule)", |b| {
        one_cycle(b, &smooth, period)
    });
    g.finish();
}

fn run_calendar<C: Calendar>(n: usize, ops: &[(usize, f64)]) -> f64 {
    let mut cal = C::new(n);
    for i in 0..n {
        cal.set(i, i as f64 / n as f64);
    }
    for &(i, dt) in ops {
        // Advance the earliest particle, then move a random one: the engine's pattern.
        let (w, t) = cal.min();
        cal.set(w, t + dt);
        cal.set(i, t + 0.5 * dt);
    }
    cal.min().1
}

fn calendars(c: &mut Criterion) {
    let n = 60_000;
    let mut rng = stream_in_state(3, 3);
    let ops: Vec<(usize, f64)> = (0..1_000_000)
        .map(|_| (rng.random_range(0..n), rng.random::<f64>()))
        .collect();
    let mut g = c.benchmark_group("calendar");
    g.throughput(Throughput::Elements(ops.len() as u64));
    g.sample_size(10);
    g.bench_function("tournament_60000", |b| {
        b.iter(|| black_box(run_calendar::<Tournament>(n, &ops)))
    });
    g.bench_function("indexed_heap_60000", |b| {
        b.iter(|| black_box(run_calendar::<IndexedHeap>(n, &ops)))
    });
    g.finish();
}

criterion_group!(benches, gas, calendars);
criterion_main!(benches);
