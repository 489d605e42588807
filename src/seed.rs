//! Random streams: how a run's seed becomes its generators.
//!
//! Every stochastic run takes a `u64` seed, records it in its outputs and
//! draws from PCG-64 (`rand_pcg::Pcg64`, the 128-bit LCG with the XSL-RR
//! output; O'Neill 2014). Each task of a run that draws on its own (a bath,
//! an initial field, the k-th of a set of parallel runs) takes its own
//! stream, a small number the model names, and gets its generator from
//! [`rng`]`(seed, stream)`: the seed fills the high word of the 128-bit
//! state, a fixed constant the low word, and the stream selects the PCG
//! increment, so every (seed, stream) pair is its own sequence and the same
//! pair gives the same numbers on every platform. A new model uses [`rng`]
//! and nothing else.
//!
//! | model | stream | draws |
//! |---|---|---|
//! | lattice | 0 | Maxwell velocities, then the BAOAB bath |
//! | lattice (`cost`) | k | the k-th run of a work-precision sweep |
//!
//! # Frozen derivations
//!
//! Three models drew their generators another way before this module. All
//! three draw from the same generator type; only the way the seed and the
//! stream become the 128-bit state and increment differs, and no one
//! function of (seed, stream) gives all four, because the seed enters each
//! differently: alone in the high word ([`rng`]), also mixed into the low
//! word, with the stream beside it in the low word, or expanded by a second
//! generator. On [`rng`] each would draw other numbers, and numbers the
//! crate is checked by would change, so each keeps its derivation, byte for
//! byte, in [`frozen`]:
//!
//! | model | derivation | streams | what would change |
//! |---|---|---|---|
//! | Swift–Hohenberg | [`frozen::seed_mixed`] | noise 0, initial field 1 | `tests/sh_patterns.rs` (the stripes of seed 1) |
//! | EDMD | [`frozen::stream_in_state`] | velocities `0x5eed_0001`, diameters `0x5eed_0002` | the 804,235 collisions of the ball-check run, the bench layer's 11,299,951, `tests/edmd_validation.rs` (the settling layer) |
//! | shallow layer | [`frozen::expanded`] | one seed a run; point k of a sweep: seed + k | every noisy layer (no test pins it) |
//!
//! [`frozen::expanded`] also draws the random launches of `shaken cost ball`
//! and the data of a few tests. What each change was measured to do is in
//! `docs/seeding.md`; a test here pins the first draws of each derivation.
//!
//! # References
//! - M. E. O'Neill, *PCG: A family of simple fast space-efficient
//!   statistically good algorithms for random number generation*, HMC-CS-2014-0905 (2014).

use rand_pcg::Pcg64;

/// Low word of the state under [`rng`] (PCG's default state constant).
const STATE_LOW: u128 = 0x853c_49e6_748f_ea9b;

/// The generator of stream `stream` of a run seeded `seed`: PCG-64 with the
/// seed in the high word of the state and the stream as its increment.
/// Distinct streams are independent sequences.
///
/// ```
/// use rand::RngExt;
/// let a: f64 = shaken::seed::rng(7, 0).random();
/// let b: f64 = shaken::seed::rng(7, 1).random();
/// assert_ne!(a, b);
/// assert_eq!(a, shaken::seed::rng(7, 0).random::<f64>());
/// ```
pub fn rng(seed: u64, stream: u64) -> Pcg64 {
    Pcg64::new((u128::from(seed) << 64) | STATE_LOW, u128::from(stream))
}

/// The derivations of the models that drew before [`rng`] existed, kept
/// byte for byte (see the module docs for what each guards). New code does
/// not use them.
pub mod frozen {
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// Swift–Hohenberg (noise: stream 0, random initial field: stream 1):
    /// as [`super::rng`], but the seed is also spread over the state's low
    /// word (SplitMix-style constants).
    pub fn seed_mixed(seed: u64, stream: u64) -> Pcg64 {
        let state = (u128::from(seed) << 64)
            | u128::from(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03);
        Pcg64::new(state, u128::from(stream))
    }

    /// Event-driven MD (velocities: stream `0x5eed_0001`, diameters:
    /// `0x5eed_0002`): the stream in the state's low word, one fixed
    /// increment for all.
    pub fn stream_in_state(seed: u64, stream: u64) -> Pcg64 {
        Pcg64::new(
            (u128::from(seed) << 64) | u128::from(stream),
            0xa02b_dbf7_bb3c_0a7a_c28f_a16a_64ab_f96d_u128 | 1,
        )
    }

    /// The shallow layer's initial noise (one seed per run; the k-th point
    /// of a hysteresis sweep takes `seed + k`), the random launches of
    /// `shaken cost ball` and some tests' data: `rand`'s own
    /// `seed_from_u64`, which expands the seed into state and increment with
    /// a PCG-32.
    pub fn expanded(seed: u64) -> Pcg64 {
        Pcg64::seed_from_u64(seed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    fn first(mut g: Pcg64) -> [u64; 2] {
        [g.next_u64(), g.next_u64()]
    }

    /// The first draws of each derivation, as each model has always drawn
    /// them (its outputs before this module and after are the same bytes):
    /// a change here changes every run of that model.
    #[test]
    fn every_derivation_draws_what_it_always_drew() {
        assert_eq!(
            first(rng(2003, 0)),
            [0xcbf0_4557_37ed_6f96, 0xeedf_1520_1e2c_8bbe]
        );
        assert_eq!(
            first(frozen::seed_mixed(1, 0)),
            [0x7dba_1fec_3c7c_e05c, 0xd1e7_96d0_2036_a146]
        );
        assert_eq!(
            first(frozen::stream_in_state(11, 0x5eed_0001)),
            [0xac6e_11f5_bcee_de5f, 0x341c_268a_d191_1a65]
        );
        assert_eq!(
            first(frozen::expanded(7)),
            [0x0021_3964_d113_e80f, 0x3b38_6b74_5518_224d]
        );
    }

    #[test]
    fn streams_and_seeds_give_distinct_sequences() {
        let draws: Vec<[u64; 2]> = [(1, 0), (1, 1), (2, 0), (2, 1), (0, 0)]
            .into_iter()
            .map(|(seed, stream)| first(rng(seed, stream)))
            .collect();
        for (i, a) in draws.iter().enumerate() {
            for b in &draws[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}
