//! Speed measurements: collisions per second on the standard cases.

use super::init::cubic_gas;
use super::rules::Omega;
use super::scene::EdmdScene;
use super::{EdmdConfig, EdmdError, Engine, Restitution, Sides, Vertical};
use serde::Serialize;
use std::f64::consts::PI;
use std::time::Instant;

/// One benchmark result.
#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    /// Case name.
    pub case: String,
    /// Number of particles.
    pub particles: usize,
    /// Collisions timed (pair, plate, wall, lid).
    pub collisions: u64,
    /// All events processed in the timed part (including cell crossings and stale ones).
    pub events: u64,
    /// Wall time of the timed part.
    pub seconds: f64,
    /// `collisions / seconds`.
    pub collisions_per_second: f64,
    /// CPU time of the timed part on this thread (Linux `/proc`; `None` elsewhere).
    /// On a shared machine this, not the wall time, measures the engine.
    pub cpu_seconds: Option<f64>,
    /// `collisions / cpu_seconds`.
    pub collisions_per_cpu_second: Option<f64>,
    /// Collisions per particle per drive cycle (vibrated cases only).
    pub collisions_per_particle_per_cycle: Option<f64>,
}

/// CPU time of the calling thread in seconds, from `/proc/thread-self/stat`
/// (user + system, in clock ticks of 1/100 s).
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let after = &text[text.rfind(')')? + 1..];
    let f: Vec<&str> = after.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn cpu_since(start: Option<f64>) -> Option<f64> {
    Some(thread_cpu_seconds()? - start?)
}

/// Elastic smooth spheres in a periodic cube at volume fraction `phi`, started
/// from a simple cubic lattice with temperature 1; `warm` collisions untimed,
/// then `timed` collisions timed.
pub fn elastic_gas(
    n: usize,
    phi: f64,
    warm: u64,
    timed: u64,
    seed: u64,
) -> Result<BenchResult, EdmdError> {
    let mut e = elastic_gas_engine(n, phi, seed)?;
    let mut events = 0u64;
    while e.stats().pair < warm {
        e.step();
    }
    let c0 = e.stats().collisions();
    let cpu0 = thread_cpu_seconds();
    let clock = Instant::now();
    while e.stats().collisions() < c0 + timed {
        e.step();
        events += 1;
    }
    let seconds = clock.elapsed().as_secs_f64();
    let cpu = cpu_since(cpu0);
    let collisions = e.stats().collisions() - c0;
    Ok(BenchResult {
        case: format!("elastic-gas-phi{phi}"),
        particles: n,
        collisions,
        events,
        seconds,
        collisions_per_second: collisions as f64 / seconds,
        cpu_seconds: cpu,
        collisions_per_cpu_second: cpu.map(|c| collisions as f64 / c),
        collisions_per_particle_per_cycle: None,
    })
}

/// A smooth elastic gas of `n` unit spheres at volume fraction `phi`, without
/// gravity, in a periodic cube, started from a lattice (the benchmark's case i).
pub fn elastic_gas_engine(n: usize, phi: f64, seed: u64) -> Result<Engine<()>, EdmdError> {
    let l = (n as f64 * PI / 6.0 / phi).cbrt();
    let cfg = EdmdConfig {
        size: [l, l],
        sides: Sides::Periodic,
        vertical: Vertical::Periodic { height: l },
        gravity: 0.0,
        pair_restitution: Restitution::Constant(1.0),
        wall_restitution: Restitution::Constant(1.0),
        friction: None,
        plate_tol: 1e-12,
        contact_time: 0.0,
        elastic_below: 0.0,
    };
    Engine::<()>::new(cfg, &cubic_gas(n, l, 1.0, seed), 0.0)
}

fn timed_cycles<S: super::Spin>(
    mut e: Engine<S>,
    period: f64,
    settle: u64,
    timed: u64,
) -> (u64, u64, f64, Option<f64>, usize) {
    e.run_until(settle as f64 * period, |_, _| {});
    let c0 = e.stats().collisions();
    let cpu0 = thread_cpu_seconds();
    let clock = Instant::now();
    let mut k = 0u64;
    e.run_until((settle + timed) as f64 * period, |_, _| k += 1);
    let seconds = clock.elapsed().as_secs_f64();
    (
        e.stats().collisions() - c0,
        k,
        seconds,
        cpu_since(cpu0),
        e.len(),
    )
}

/// A vibrated scene: `settle` cycles untimed, then `timed` cycles timed.
pub fn vibrated(
    name: &str,
    scene: &EdmdScene,
    settle: u64,
    timed: u64,
) -> Result<BenchResult, EdmdError> {
    let (collisions, events, seconds, cpu, n) = if scene.config.friction.is_some() {
        timed_cycles(scene.engine::<Omega>()?, scene.period, settle, timed)
    } else {
        timed_cycles(scene.engine::<()>()?, scene.period, settle, timed)
    };
    Ok(BenchResult {
        case: name.to_string(),
        particles: n,
        collisions,
        events,
        seconds,
        collisions_per_second: collisions as f64 / seconds,
        cpu_seconds: cpu,
        collisions_per_cpu_second: cpu.map(|c| collisions as f64 / c),
        collisions_per_particle_per_cycle: Some(collisions as f64 / (n as f64 * timed as f64)),
    })
}
