//! The run state file (`state.bin`): what a resumed run needs, framed so that a
//! damaged or truncated file is refused with a message that says what is wrong.
//!
//! Layout (little-endian):
//!
//! | bytes | region |
//! |---|---|
//! | 8 | magic `SHKRUN03` (the format version is its last two digits) |
//! | 8 | next cycle |
//! | 41 | the flight detector's state (phase, current run of bins) |
//! | 8 | length `L` of the engine checkpoint |
//! | `L` | the engine checkpoint ([`Engine::checkpoint`]): its header (time, counters), then one record per particle (state, spin, cell, and its scheduled event: the calendar) |
//! | 16 | the tail: CRC-32 of the run header (the 65 bytes before the engine), of the engine's header, of its particle records, and the tail magic `SHKT` |
//!
//! The engine's own header is [`ENGINE_HEADER`] bytes long; the particle records
//! follow it. Each region has its own checksum, so a flipped byte is reported as
//! damage to that region, and a file shorter than its header announces is
//! reported as truncated, with both lengths.

use super::engine::Engine;
use super::rules::Spin;
use super::{EdmdConfig, EdmdError};

/// File holding the resumable state in an output directory.
pub const STATE_FILE: &str = "state.bin";
const MAGIC: &[u8; 8] = b"SHKRUN03";
const TAIL_MAGIC: &[u8; 4] = b"SHKT";
const RUN_HEADER: usize = 8 + 8 + 41 + 8;
const TAIL: usize = 16;
/// Bytes of the engine checkpoint's header: magic, configuration hash,
/// friction flag, particle count, time, seven counters, the virial and the
/// events since the last sort.
pub const ENGINE_HEADER: usize = 8 + 8 * 13;

/// What the flight detector has settled on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Phase {
    /// No contact run seen yet.
    Unknown,
    /// On the plate.
    Contact,
    /// In flight since bin `bin` of cycle `cycle`.
    Flying { cycle: u64, bin: u64 },
}

/// The flight detector's state at a bin boundary: the settled phase and the
/// current run of bins that disagree with it (`count` bins from `bin` of `cycle`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Track {
    pub(super) phase: Phase,
    pub(super) count: u64,
    pub(super) cycle: u64,
    pub(super) bin: u64,
}

impl Track {
    pub(super) const START: Track = Track {
        phase: Phase::Unknown,
        count: 0,
        cycle: 0,
        bin: 0,
    };

    /// Bytes in the run state.
    pub(super) fn to_bytes(self) -> [u8; 41] {
        let (tag, c, k) = match self.phase {
            Phase::Unknown => (0u8, 0u64, 0u64),
            Phase::Contact => (1, 0, 0),
            Phase::Flying { cycle, bin } => (2, cycle, bin),
        };
        let mut b = [0u8; 41];
        b[0] = tag;
        for (j, x) in [c, k, self.count, self.cycle, self.bin].iter().enumerate() {
            b[1 + 8 * j..9 + 8 * j].copy_from_slice(&x.to_le_bytes());
        }
        b
    }

    /// Inverse of [`Track::to_bytes`].
    pub(super) fn from_bytes(b: &[u8]) -> Result<Track, EdmdError> {
        let bad = || EdmdError::Checkpoint("bad flight-detector state".into());
        if b.len() < 41 {
            return Err(bad());
        }
        let u = |j: usize| u64_at(b, 1 + 8 * j);
        let phase = match b[0] {
            0 => Phase::Unknown,
            1 => Phase::Contact,
            2 => Phase::Flying {
                cycle: u(0),
                bin: u(1),
            },
            _ => return Err(bad()),
        };
        Ok(Track {
            phase,
            count: u(2),
            cycle: u(3),
            bin: u(4),
        })
    }
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut x = [0u8; 8];
    x.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(x)
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    let mut x = [0u8; 4];
    x.copy_from_slice(&b[at..at + 4]);
    u32::from_le_bytes(x)
}

/// The run state as bytes: the next cycle, the flight detector and the engine.
pub(super) fn write_state<S: Spin>(eng: &Engine<S>, next_cycle: u64, track: Track) -> Vec<u8> {
    let engine = eng.checkpoint();
    let mut b = Vec::with_capacity(RUN_HEADER + engine.len() + TAIL);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&next_cycle.to_le_bytes());
    b.extend_from_slice(&track.to_bytes());
    b.extend_from_slice(&(engine.len() as u64).to_le_bytes());
    let head = ENGINE_HEADER.min(engine.len());
    let sums = [
        crc32fast::hash(&b),
        crc32fast::hash(&engine[..head]),
        crc32fast::hash(&engine[head..]),
    ];
    b.extend_from_slice(&engine);
    for s in sums {
        b.extend_from_slice(&s.to_le_bytes());
    }
    b.extend_from_slice(TAIL_MAGIC);
    b
}

/// The framing of a state file checked: its next cycle, flight detector and the
/// engine checkpoint's bytes.
fn frame(bytes: &[u8]) -> Result<(u64, Track, &[u8]), EdmdError> {
    let bad = |m: String| EdmdError::Checkpoint(m);
    if bytes.len() < 8 || bytes[..7] != MAGIC[..7] {
        return Err(bad("not an EDMD run state".into()));
    }
    if &bytes[..8] != MAGIC {
        return Err(bad(format!(
            "format {} is from another version of shaken (this one reads {}); rerun from the scene",
            String::from_utf8_lossy(&bytes[..8]),
            String::from_utf8_lossy(MAGIC)
        )));
    }
    if bytes.len() < RUN_HEADER {
        return Err(bad(format!(
            "truncated: {} bytes, shorter than the {RUN_HEADER}-byte run header",
            bytes.len()
        )));
    }
    let len = u64_at(bytes, RUN_HEADER - 8);
    let expected = (RUN_HEADER as u64)
        .checked_add(len)
        .and_then(|x| x.checked_add(TAIL as u64));
    match expected {
        Some(e) if e == bytes.len() as u64 => {}
        Some(e) if e > bytes.len() as u64 => {
            return Err(bad(format!(
                "truncated: {} bytes of the {e} its header announces \
                 (or the header's length field is damaged)",
                bytes.len()
            )));
        }
        _ => {
            return Err(bad(format!(
                "the run header is damaged or the file has trailing bytes ({} bytes; the \
                 header announces an engine of {len} bytes)",
                bytes.len()
            )));
        }
    }
    let tail = bytes.len() - TAIL;
    if &bytes[tail + 12..] != TAIL_MAGIC {
        return Err(bad("the tail is damaged (no end marker)".into()));
    }
    let engine = &bytes[RUN_HEADER..tail];
    let head = ENGINE_HEADER.min(engine.len());
    let regions = [
        ("run header (cycle, flight detector)", &bytes[..RUN_HEADER]),
        ("engine header (time, counters)", &engine[..head]),
        (
            "particle records (positions, velocities, spins, cells, scheduled events)",
            &engine[head..],
        ),
    ];
    for (k, (name, region)) in regions.iter().enumerate() {
        if crc32fast::hash(region) != u32_at(bytes, tail + 4 * k) {
            return Err(bad(format!(
                "the {name} fails its checksum: the file is damaged"
            )));
        }
    }
    let track = Track::from_bytes(&bytes[16..57])?;
    Ok((u64_at(bytes, 8), track, engine))
}

/// The next cycle a state file resumes at, after checking its framing.
pub fn next_cycle(bytes: &[u8]) -> Result<u64, EdmdError> {
    frame(bytes).map(|(c, _, _)| c)
}

/// Inverse of [`write_state`].
pub(super) fn read_state<S: Spin>(
    cfg: EdmdConfig,
    bytes: &[u8],
) -> Result<(Engine<S>, u64, Track), EdmdError> {
    let (cycle, track, engine) = frame(bytes)?;
    Ok((Engine::restore(cfg, engine)?, cycle, track))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::edmd::bench::elastic_gas_engine;

    #[test]
    fn each_region_of_a_state_file_is_checked() {
        let mut e = elastic_gas_engine(64, 0.3, 3).unwrap();
        for _ in 0..500 {
            e.step();
        }
        let cfg = *e.config();
        let track = Track {
            phase: Phase::Flying { cycle: 3, bin: 7 },
            count: 2,
            cycle: 4,
            bin: 1,
        };
        let bytes = write_state(&e, 5, track);
        let (back, c, t) = read_state::<()>(cfg, &bytes).unwrap();
        assert_eq!((c, t), (5, track));
        assert_eq!(back.checkpoint(), e.checkpoint());
        let engine_at = RUN_HEADER;
        let cases = [
            (20, "run header"),
            (engine_at + 40, "engine header"),
            (engine_at + ENGINE_HEADER + 10, "particle records"),
            (bytes.len() - 200, "particle records"),
            (bytes.len() - 10, "fails its checksum"),
            (bytes.len() - 2, "tail"),
        ];
        for (at, what) in cases {
            let mut bad = bytes.clone();
            bad[at] ^= 0x10;
            let err = read_state::<()>(cfg, &bad).unwrap_err().to_string();
            assert!(err.contains(what), "byte {at}: {err}");
        }
        for keep in [10, 60, RUN_HEADER + 100, bytes.len() - 1] {
            let err = read_state::<()>(cfg, &bytes[..keep])
                .unwrap_err()
                .to_string();
            assert!(err.contains("truncated"), "{keep} bytes: {err}");
        }
        let mut old = bytes.clone();
        old[7] = b'2';
        let err = read_state::<()>(cfg, &old).unwrap_err().to_string();
        assert!(err.contains("another version"), "{err}");
    }
}
