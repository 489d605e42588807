//! A small layer of grains on a vibrating plate, simulated grain by grain,
//! against the completely inelastic ball at the same Γ.
//!
//! The plate moves as `z_p = A sin ωt`, `Γ = Aω²/g`. A single ball that sticks
//! to the plate leaves it when the plate decelerates faster than gravity,
//! at the phase `φ = arcsin(1/Γ)/2π` of the cycle, then flies freely until
//! it meets the plate again. A real layer is a gas of inelastic, frictional
//! spheres that dilates and compacts, so it leaves a little later and
//! lands a little earlier than the ball. The example measures the force of
//! the plate on the layer through the cycle (the sum of the impulses of the
//! plate collisions in each phase bin) and reads off take-off and landing
//! where that force falls below and rises above 5% of the layer's weight.
//!
//! Two balances hold exactly and are printed as checks:
//! - **momentum**: the layer comes back to the same height every cycle, so
//!   the plate's mean force over whole cycles is the weight, `<F>/Mg = 1`
//!   (up to the change of the layer's momentum between the first and last
//!   cycle, divided by the time recorded);
//! - **energy**: `E_end − E_start = W − D`, the work `W = Σ J_n V_p` the
//!   plate does at its collisions (impulse times the plate's velocity) minus
//!   the energy `D` the collisions dissipate, each one
//!   `½ m* (1 − e²) v_n² + ½ m* K/(1+K) (1 − β²) |v_s|²` (normal restitution
//!   `e`, tangential `β`, `K = 2/5` for a solid sphere, `m*` the reduced
//!   mass: ½ for two grains of mass 1, 1 against the plate).
//!
//! What a student should see: a force that vanishes for most of the cycle (the
//! layer is in the air) and peaks at several times the weight at the landing;
//! take-off and flight near the ball's at Γ = 3 but shifted (the layer leaves
//! about 0.07 cycles later and flies about 0.17 shorter; `shaken validate
//! ball` has the careful comparison); the two balances closing; and the work
//! the plate does each cycle dissipated in the same cycle, so that the energy
//! of the layer stays steady.
//!
//! To explore: change `GAMMA` (at Γ = 2 the layer follows the ball closely;
//! above 3.72 the ball's orbit doubles its period), drop `friction` from the
//! scene (smooth spheres: then `β = −1`), make the layer deeper (`depth`).
//!
//! `cargo run --release --example edmd_layer` (add `-- --quick` for a smaller
//! box and fewer cycles).

use shaken::ball::orbit::SearchOptions;
use shaken::ball::{Attractor, BallParams, Tolerances, find_attractor};
use shaken::edmd::rules::K_SPHERE;
use shaken::edmd::scene::EdmdScene;
use shaken::edmd::{EventKind, Omega};
use shaken::scene::SceneFile;
use std::f64::consts::TAU;
use std::path::Path;

/// The plate's acceleration.
const GAMMA: f64 = 3.0;
/// Phase bins per cycle.
const BINS: usize = 50;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let quick = std::env::args().any(|a| a == "--quick");
    // A box small enough for no pattern to form: the layer moves as a whole.
    let (side, depth, transient, cycles) = if quick {
        (6.0, 3.0, 2, 4)
    } else {
        (10.0, 5.0, 5, 30)
    };
    // Bizon et al.'s grains: friction μ = 0.5 with β0 = 0.35, restitution
    // e = 0.7 above the speed sqrt(gσ) and tending to 1 below it.
    let text = format!(
        r#"model = "edmd"
[drive]
gamma = {GAMMA:?}
f_star = 0.4
[layer]
box = [{side:?}, {side:?}]
depth = {depth:?}
sides = "periodic"
[effects]
friction = {{ mu = 0.5, beta0 = 0.35 }}
restitution = {{ e0 = 0.7, law = "bizon" }}
contact_time = {{ tc = 1e-4 }}
[run]
cycles = {cycles}
seed = 1
"#
    );
    let scene = EdmdScene::from_file(&SceneFile::from_text(Path::new("example.toml"), text)?)?;
    // Rough spheres carry their spin: the engine's `Omega` state.
    let mut eng = scene.engine::<Omega>()?;
    let period = scene.period;
    // Grains of diameter 1 have mass 1 in engine units (σ = m = g = 1).
    let weight = scene.particles as f64 * scene.config.gravity;
    println!(
        "{} grains, {side} x {side} box, depth {depth}, Γ = {GAMMA}, f* = 0.4, period {period:.4} sqrt(σ/g)",
        scene.particles
    );

    eng.run_until(transient as f64 * period, |_, _| {});
    let energy = |e: &shaken::edmd::Engine<Omega>| {
        e.kinetic_energy() + e.rotational_energy() + e.potential_energy()
    };
    let e_start = energy(&eng);
    let p_start = eng.momentum()[2];
    let c_start = eng.stats().collisions();
    let mut impulse = [0.0; BINS];
    let (mut work, mut dissipated) = (0.0, 0.0);
    let t_end = (transient + cycles) as f64 * period;
    eng.run_until(t_end, |eng, ev| {
        let Some(o) = ev.outcome else { return };
        let mstar = match ev.kind {
            EventKind::Pair => 0.5,
            _ => 1.0,
        };
        dissipated += 0.5 * mstar * (1.0 - o.e * o.e) * o.vn * o.vn;
        if o.beta > -1.0 {
            dissipated += 0.5 * mstar * K_SPHERE / (1.0 + K_SPHERE)
                * (1.0 - o.beta * o.beta)
                * o.slip
                * o.slip;
        }
        if ev.kind == EventKind::Plate {
            work += o.jn * eng.plate_at(ev.t).1;
            let phase = (ev.t / period).rem_euclid(1.0);
            impulse[((phase * BINS as f64) as usize).min(BINS - 1)] += o.jn;
        }
    });
    let e_end = energy(&eng);
    let p_end = eng.momentum()[2];

    // The ball at the same Γ, for comparison: its take-off and landing phases.
    let ball = match find_attractor(
        BallParams {
            gamma: GAMMA,
            restitution: 0.0,
        },
        Tolerances::default(),
        SearchOptions::default(),
    )? {
        Attractor::Periodic(o) => o.flights[0],
        Attractor::Aperiodic(_) => return Err("the ball is chaotic at this Γ".into()),
    };
    let (ball_off, ball_on) = (ball.takeoff_theta / TAU, ball.landing_theta / TAU);
    let ball_flying =
        |phase: f64| (phase - ball_off).rem_euclid(1.0) < (ball_on - ball_off).rem_euclid(1.0);

    // Mean plate force per phase bin, in units of the weight; runs of bins
    // without any plate collision are printed as one row.
    let per_bin = weight * period * cycles as f64 / BINS as f64;
    let force: Vec<f64> = impulse.iter().map(|j| j / per_bin).collect();
    println!("plate force / weight through the cycle (mean of {cycles} cycles):");
    println!("{:>12} {:>8}  ball", "phase", "F/Mg");
    let mut k = 0;
    while k < BINS {
        let phase = k as f64 / BINS as f64;
        let ball = if ball_flying(phase) {
            "flying"
        } else {
            "on the plate"
        };
        if force[k] == 0.0 {
            let end = (k..BINS).find(|&j| force[j] > 0.0).unwrap_or(BINS);
            let last = (end - 1) as f64 / BINS as f64;
            println!("{:>12} {:>8}  {ball}", format!("{phase:.2}..{last:.2}"), 0);
            k = end;
        } else {
            println!("{phase:>12.2} {:>8.3}  {ball}", force[k]);
            k += 2;
        }
    }
    let mean = force.iter().sum::<f64>() / BINS as f64;
    println!(
        "mean F/Mg = {mean:.4} (momentum balance: 1 + Δp/(Mg t) = {:.4})",
        1.0 + (p_end - p_start) / (weight * period * cycles as f64)
    );
    // Take-off: the first bin after the force's peak where it falls below 5%
    // of the weight; landing: the next bin where it rises above.
    let peak = (0..BINS)
        .max_by(|&a, &b| force[a].total_cmp(&force[b]))
        .unwrap_or(0);
    let off = (1..BINS)
        .map(|d| (peak + d) % BINS)
        .find(|&k| force[k] < 0.05);
    let on = off.and_then(|k0| {
        (1..BINS)
            .map(|d| (k0 + d) % BINS)
            .find(|&k| force[k] >= 0.05)
    });
    println!(
        "ball: take-off {ball_off:.4} (arcsin(1/Γ)/2π = {:.4}), flight {:.4} cycles, landing {ball_on:.4}",
        (1.0 / GAMMA).asin() / TAU,
        ball.periods()
    );
    if let (Some(k0), Some(k1)) = (off, on) {
        let flight = ((k1 as f64 - k0 as f64) / BINS as f64).rem_euclid(1.0);
        println!(
            "layer: take-off {:.2}, flight {flight:.2} cycles (bins of {:.2})",
            k0 as f64 / BINS as f64,
            1.0 / BINS as f64
        );
    } else {
        println!("layer: no flight found (the force never falls below 5% of the weight)");
    }
    println!(
        "energy: E_end - E_start = {:.6e}, W - D = {:.6e} (W = {work:.6e}, D = {dissipated:.6e}); residual {:.1e} of W",
        e_end - e_start,
        work - dissipated,
        (e_end - e_start - work + dissipated) / work
    );
    let per = scene.particles as f64 * cycles as f64;
    println!(
        "per grain and cycle: plate work {:.4}, dissipated {:.4} (m g σ); {:.0} collisions",
        work / per,
        dissipated / per,
        (eng.stats().collisions() - c_start) as f64 / per
    );
    Ok(())
}
