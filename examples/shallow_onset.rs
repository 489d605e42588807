//! The shallow layer: why a flat layer of grains turns into f/2 waves, and
//! at what wavelength.
//!
//! Vertically the layer moves like the completely inelastic ball: it leaves
//! the plate when the plate pulls away faster than gravity, `sin 2πφ = 1/Γ`,
//! and lands with a speed `w`. Horizontally the landing is the kick: where the
//! layer is thicker, the arrested vertical momentum is pushed sideways
//! towards the thin places, `u ← K w tanh(k) a` for a surface ripple
//! `1 + a cos kx`; in flight and on the plate the flow then carries material
//! and is damped by viscosity `ν` (and by friction with the plate). Over one
//! cycle a ripple is multiplied by a Floquet multiplier `μ(k)`; with no
//! friction, no granular pressure and the flow stopped at each landing it is
//!
//! `μ(k) = 1 − K w k tanh(k) (1 − e^{−νk²})/(νk²)`  (k in units of 1/h),
//!
//! and the flat layer is unstable where `μ < −1`: the kick overshoots, so the
//! ripple inverts every cycle and grows, a standing wave at half the drive
//! frequency. Part 1 checks the library's multiplier against this formula.
//! Part 2 traces the neutral curve Γc(k) of the calibrated model (friction
//! μ = 0.5) at one f*, its minimum (the onset Γc and the critical
//! wavelength), and the fastest-growing wavelength above onset against
//! Umbanhowar & Swinney's law `λ/h = 1 + 1.1 f*^−1.32`.
//!
//! What a student should see: the onset near Γ = 2.4 with λ/h ≈ 5 (the law
//! gives 4.7 at f* = 0.4), and the wavelength growing with Γ. The model's
//! wavelengths are known to be somewhat too long (`src/shallow/mod.rs`).
//!
//! To explore: change `F_STAR` (lower f* means a deeper layer or slower
//! drive, and longer waves), set `mu: 0.0` (smooth grains start earlier), or
//! `viscosity` (long waves win when it is large).
//!
//! `cargo run --release --example shallow_onset` (add `-- --quick` for fewer
//! points on the curve).

use shaken::shallow::analysis::{K_MAX, law_lambda_over_h, neutral};
use shaken::shallow::linear::{most_unstable, onset};
use shaken::shallow::{Cycle, ShallowParams};
use std::f64::consts::TAU;

/// The dimensionless frequency f* = f sqrt(h/g) of the example.
const F_STAR: f64 = 0.4;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let quick = std::env::args().any(|a| a == "--quick");

    // Part 1: the frictionless, pressureless layer at Γ = 3 (one flight and a
    // short rest on the plate per cycle), against the closed form.
    let bare = ShallowParams {
        gamma: 3.0,
        f_star: F_STAR,
        mu: 0.0,
        temperature: 0.0,
        impact_memory: 0.0,
        ..ShallowParams::default()
    };
    let cycle = Cycle::new(&bare)?;
    let s = cycle.segments[0];
    println!(
        "Γ = {}: take-off at phase {:.6} (arcsin(1/Γ)/2π = {:.6}), flight {:.4} cycles, impact speed w = {:.4} h f",
        bare.gamma,
        cycle.takeoff,
        (1.0 / bare.gamma).asin() / TAU,
        s.flight,
        s.impact_speed
    );
    let (kick, nu) = (cycle.lateral * s.impact_speed, cycle.viscosity);
    let closed = |k: f64| 1.0 - kick * k * k.tanh() * (1.0 - (-nu * k * k).exp()) / (nu * k * k);
    println!("{:>6} {:>12} {:>12}", "k h", "mu(k)", "closed form");
    let mut worst: f64 = 0.0;
    for k in [0.25, 0.5, 1.0, 1.5, 2.0, 3.0] {
        let m = cycle.multiplier(k);
        worst = worst.max((m.re - closed(k)).abs() + m.im.abs());
        println!("{k:>6} {:>12.8} {:>12.8}", m.re, closed(k));
    }
    println!("largest |mu - closed form| = {worst:.1e}");

    // Part 2: the calibrated model with friction.
    let base = ShallowParams {
        f_star: F_STAR,
        ..ShallowParams::default()
    };
    let points = if quick { 8 } else { 24 };
    let curve = neutral(&base, 2.4, points)?;
    println!("neutral curve at f* = {F_STAR}, mu = {}:", base.mu);
    println!("{:>8} {:>8} {:>10}", "k h", "λ/h", "Γc(k)");
    for pt in &curve {
        let g = pt.gamma_c.map_or("none".to_string(), |g| format!("{g:.4}"));
        println!("{:>8.3} {:>8.3} {:>10}", pt.k, TAU / pt.k, g);
    }
    let on = onset(&base, K_MAX, 0.02)?.ok_or("no onset below Γ = 3.7")?;
    println!(
        "onset Γc = {:.4}, λc/h = {:.4} ({}); law λ/h = {:.4}",
        on.gamma_c,
        TAU / on.k_c,
        if on.subharmonic { "f/2" } else { "harmonic" },
        law_lambda_over_h(F_STAR)
    );
    let gammas: &[f64] = if quick { &[3.0] } else { &[2.6, 3.0, 3.4] };
    for &gamma in gammas {
        let (k, m) = most_unstable(&Cycle::new(&ShallowParams { gamma, ..base })?, K_MAX);
        println!(
            "Γ = {gamma}: fastest λ/h = {:.4}, growth {:.4} per cycle",
            TAU / k,
            m.growth_rate()
        );
    }
    Ok(())
}
