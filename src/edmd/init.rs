//! Initial configurations: lattices with random velocities.

use super::ParticleInit;
use crate::seed::frozen::stream_in_state;
use rand_distr::{Distribution, StandardNormal, Uniform};

/// Stream of the velocity generator (the seed picks the sequence, this the task).
const STREAM_VELOCITIES: u64 = 0x5eed_0001;
/// Stream of the diameter generator.
const STREAM_DIAMETERS: u64 = 0x5eed_0002;

/// `n` unit spheres on a simple cubic lattice filling the box `[0,l]³`
/// (`k³ ≥ n` sites, the first `n` used), velocities Maxwellian with temperature
/// `temperature` (`m<v²>/3`), total momentum removed and the temperature rescaled
/// to be exact.
pub fn cubic_gas(n: usize, l: f64, temperature: f64, seed: u64) -> Vec<ParticleInit> {
    let k = (n as f64).cbrt().ceil() as usize;
    let a = l / k as f64;
    let mut rng = stream_in_state(seed, STREAM_VELOCITIES);
    let mut out = Vec::with_capacity(n);
    'fill: for iz in 0..k {
        for iy in 0..k {
            for ix in 0..k {
                if out.len() == n {
                    break 'fill;
                }
                let r = [
                    (ix as f64 + 0.5) * a,
                    (iy as f64 + 0.5) * a,
                    (iz as f64 + 0.5) * a,
                ];
                let v = [
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                ];
                out.push(ParticleInit {
                    r,
                    v,
                    w: [0.0; 3],
                    diameter: 1.0,
                });
            }
        }
    }
    set_temperature(&mut out, temperature);
    out
}

/// Remove the mean velocity and rescale to temperature `t` (unit masses).
pub fn set_temperature(ps: &mut [ParticleInit], t: f64) {
    let n = ps.len() as f64;
    let mut mean = [0.0; 3];
    for p in ps.iter() {
        for c in 0..3 {
            mean[c] += p.v[c] / n;
        }
    }
    let mut sum = 0.0;
    for p in ps.iter_mut() {
        for c in 0..3 {
            p.v[c] -= mean[c];
            sum += p.v[c] * p.v[c];
        }
    }
    let now = sum / (3.0 * n);
    if now > 0.0 {
        let f = (t / now).sqrt();
        for p in ps.iter_mut() {
            for c in 0..3 {
                p.v[c] *= f;
            }
        }
    }
}

/// `n` spheres for a layer in an `lx × ly` box above the plate's highest point
/// `z_floor`: a square lattice of spacing `spacing` stacked upwards, diameters
/// uniform in `[1 - poly, 1 + poly]` (exactly 1 when `poly = 0`), velocities
/// Maxwellian with temperature `temperature` and no mean. Walled boxes keep half a
/// spacing from the walls.
pub fn layer(
    n: usize,
    size: [f64; 2],
    z_floor: f64,
    spacing: f64,
    poly: f64,
    temperature: f64,
    seed: u64,
) -> Vec<ParticleInit> {
    let nx = ((size[0] / spacing).floor() as usize).max(1);
    let ny = ((size[1] / spacing).floor() as usize).max(1);
    let ax = size[0] / nx as f64;
    let ay = size[1] / ny as f64;
    let mut rng = stream_in_state(seed, STREAM_VELOCITIES);
    let mut drng = stream_in_state(seed, STREAM_DIAMETERS);
    let dist = Uniform::new_inclusive(1.0 - poly, 1.0 + poly).ok();
    let mut out = Vec::with_capacity(n);
    let mut k = 0usize;
    while out.len() < n {
        let layer = k / (nx * ny);
        let rem = k % (nx * ny);
        let (ix, iy) = (rem % nx, rem / nx);
        let d = match (&dist, poly > 0.0) {
            (Some(u), true) => u.sample(&mut drng),
            _ => 1.0,
        };
        out.push(ParticleInit {
            r: [
                (ix as f64 + 0.5) * ax,
                (iy as f64 + 0.5) * ay,
                z_floor + 0.5 * spacing + layer as f64 * spacing,
            ],
            v: [
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            ],
            w: [0.0; 3],
            diameter: d,
        });
        k += 1;
    }
    set_temperature(&mut out, temperature);
    out
}
