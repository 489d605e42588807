//! Checkpoints: the complete engine state as little-endian bytes.
//!
//! Everything that influences later events is stored bit for bit — particle
//! clocks, positions, velocities, spins, counters, predicted and held events, each
//! particle's cell and the statistics — so that a resumed run makes exactly the
//! same events as an uninterrupted one. The tournament tree is a pure function of
//! the leaf times, and the cells' membership records of the particles' cells
//! (no result depends on the order a cell holds its members in), so both are
//! rebuilt. The configuration is not stored:
//! the caller rebuilds it from the scene, and a checksum of its debug text guards
//! against resuming under another configuration.

use super::calendar::{Calendar, Tournament};
use super::engine::{Engine, Stats};
use super::particle::{Cold, EventKind, Held, Particle, Slot};
use super::rules::Spin;
use super::{EdmdConfig, EdmdError};

const MAGIC: &[u8; 8] = b"SHKEDMD4";

struct Writer(Vec<u8>);

impl Writer {
    fn f(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], EdmdError> {
        let end = self.at + n;
        if end > self.b.len() {
            return Err(EdmdError::Checkpoint("truncated file".into()));
        }
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u(&mut self) -> Result<u64, EdmdError> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }
    fn f(&mut self) -> Result<f64, EdmdError> {
        Ok(f64::from_bits(self.u()?))
    }
}

fn kind_code(k: EventKind) -> u64 {
    match k {
        EventKind::None => 0,
        EventKind::Pair => 1,
        EventKind::Plate => 2,
        EventKind::Lid => 3,
        EventKind::Wall { axis, side } => 16 + 2 * axis as u64 + side as u64,
        EventKind::Cell { axis, dir } => 32 + 2 * axis as u64 + dir as u64,
        EventKind::TakeOff => 4,
    }
}

fn kind_of(c: u64) -> Result<EventKind, EdmdError> {
    Ok(match c {
        0 => EventKind::None,
        1 => EventKind::Pair,
        2 => EventKind::Plate,
        3 => EventKind::Lid,
        4 => EventKind::TakeOff,
        16..=19 => EventKind::Wall {
            axis: ((c - 16) / 2) as u8,
            side: ((c - 16) % 2) as u8,
        },
        32..=37 => EventKind::Cell {
            axis: ((c - 32) / 2) as u8,
            dir: ((c - 32) % 2) as u8,
        },
        _ => return Err(EdmdError::Checkpoint(format!("bad event code {c}"))),
    })
}

/// FNV-1a hash of the configuration's debug text.
fn config_hash(cfg: &EdmdConfig) -> u64 {
    // The text is hashed under the name the configuration had when the
    // format was set (`Config`), so that the files written since then load.
    // `elastic_below`, added later, is hashed only when on, so the files of
    // runs without it written before then load too.
    let mut text = format!("{cfg:?}");
    if cfg.elastic_below == 0.0 {
        text = text.replace(", elastic_below: 0.0", "");
    }
    let fields = text.strip_prefix("EdmdConfig").unwrap_or(&text);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in "Config".bytes().chain(fields.bytes()) {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

impl<S: Spin> Engine<S> {
    /// The complete state as bytes (see the module docs).
    pub fn checkpoint(&self) -> Vec<u8> {
        let n = self.p.len();
        let mut w = Writer(Vec::with_capacity(64 + n * 200));
        w.0.extend_from_slice(MAGIC);
        w.u(config_hash(&self.cfg));
        w.u(S::ROUGH as u64);
        w.u(n as u64);
        w.f(self.now);
        let s = &self.stats;
        for x in [s.pair, s.plate, s.wall, s.lid, s.cell, s.stale, s.takeoff] {
            w.u(x);
        }
        w.f(s.virial);
        w.u(self.since_sort);
        for (i, (p, q)) in self.p.iter().zip(&self.q).enumerate() {
            for x in p.r.iter().chain(p.v.iter()).chain(q.s.omega().iter()) {
                w.f(*x);
            }
            w.f(p.t);
            w.f(p.rad());
            w.f(q.m);
            w.u(q.count);
            w.f(q.last);
            w.u(self.riding[i] as u64);
            let sl = self.slot[i];
            w.u(kind_code(sl.kind));
            w.u(sl.partner as u64);
            w.u(sl.pcount as u64);
            w.f(self.cal.time(i));
            let h = self.held[i];
            w.f(h.t);
            w.u(h.partner as u64);
            w.u(h.pcount as u64);
            let c = self.grid.coord[i];
            w.u(c[0] as u64 | (c[1] as u64) << 21 | (c[2] as u64) << 42);
            w.u(self.id[i] as u64);
        }
        w.0
    }

    /// Rebuild an engine from [`Engine::checkpoint`] bytes under the same
    /// configuration.
    pub fn restore(cfg: EdmdConfig, bytes: &[u8]) -> Result<Self, EdmdError> {
        let bad = |m: &str| EdmdError::Checkpoint(m.to_string());
        let mut r = Reader { b: bytes, at: 0 };
        let magic = r.take(8)?;
        if magic != MAGIC {
            return Err(if magic.starts_with(&MAGIC[..7]) {
                bad(&format!(
                    "format {} is from another version of shaken (this one reads {}); \
                     rerun from the scene",
                    String::from_utf8_lossy(magic),
                    String::from_utf8_lossy(MAGIC)
                ))
            } else {
                bad("not an EDMD checkpoint")
            });
        }
        if r.u()? != config_hash(&cfg) {
            return Err(bad("written under a different configuration"));
        }
        if r.u()? != S::ROUGH as u64 {
            return Err(bad("friction setting differs"));
        }
        let n = r.u()? as usize;
        if n == 0 || n > bytes.len() / 100 {
            return Err(bad("bad particle count"));
        }
        let now = r.f()?;
        let st = Stats {
            pair: r.u()?,
            plate: r.u()?,
            wall: r.u()?,
            lid: r.u()?,
            cell: r.u()?,
            stale: r.u()?,
            takeoff: r.u()?,
            virial: r.f()?,
        };
        let since_sort = r.u()?;
        let mut p = Vec::with_capacity(n);
        let mut cold = Vec::with_capacity(n);
        let mut ids = Vec::with_capacity(n);
        let mut riding = Vec::with_capacity(n);
        let mut slot = Vec::with_capacity(n);
        let mut times = Vec::with_capacity(n);
        let mut held = Vec::with_capacity(n);
        let mut coord = Vec::with_capacity(n);
        for _ in 0..n {
            let mut a = [0.0; 9];
            for x in a.iter_mut() {
                *x = r.f()?;
            }
            let t = r.f()?;
            let rad = r.f()?;
            if rad as f32 as f64 != rad {
                return Err(bad(&format!(
                    "radius {rad} is not in single precision, as this version keeps radii \
                     (written by an older version?); rerun from the scene"
                )));
            }
            let m = r.f()?;
            let count = r.u()?;
            let last = r.f()?;
            riding.push(r.u()? != 0);
            let kind = kind_of(r.u()?)?;
            let partner = r.u()? as u32;
            let pcount = r.u()? as u32;
            slot.push(Slot {
                kind,
                partner,
                pcount,
            });
            times.push(r.f()?);
            held.push(Held {
                t: r.f()?,
                partner: r.u()? as u32,
                pcount: r.u()? as u32,
            });
            let c = r.u()?;
            let mask = (1u64 << 21) - 1;
            coord.push([
                (c & mask) as u32,
                ((c >> 21) & mask) as u32,
                ((c >> 42) & mask) as u32,
            ]);
            ids.push(r.u()? as u32);
            p.push(Particle {
                r: [a[0], a[1], a[2]],
                v: [a[3], a[4], a[5]],
                t,
                rad: rad as f32,
                tag: count as u32,
            });
            cold.push(Cold {
                m,
                count,
                last,
                s: S::from_omega([a[6], a[7], a[8]]),
            });
        }
        if r.at != bytes.len() {
            return Err(bad("trailing bytes"));
        }
        let dmax = p.iter().map(|q| 2.0 * q.rad()).fold(0.0, f64::max);
        let mut eng = Engine::<S>::with_geometry(cfg, n, dmax)?;
        let index_ok = |j: u32| (j as usize) < n;
        let cell_ok = coord
            .iter()
            .all(|c| c.iter().zip(eng.grid.n).all(|(&k, n)| (k as usize) < n));
        let indices_ok = cell_ok
            && ids.iter().all(|&j| index_ok(j))
            && slot
                .iter()
                .all(|s| s.kind != EventKind::Pair || index_ok(s.partner))
            && held
                .iter()
                .all(|h| h.t == f64::INFINITY || index_ok(h.partner));
        if !indices_ok {
            return Err(bad("a particle or cell index is out of range"));
        }
        let cal = Tournament::from_times(&times);
        eng.grid.rebuild(&coord);
        eng.p = p;
        eng.q = cold;
        eng.riding = riding;
        eng.slot = slot;
        eng.held = held;
        eng.cal = cal;
        eng.now = now;
        eng.stats = st;
        eng.id = ids;
        eng.since_sort = since_sort;
        Ok(eng)
    }
}

#[cfg(test)]
mod tests {
    use crate::edmd::bench::elastic_gas_engine;

    #[test]
    fn restore_round_trips_and_refuses_other_versions_and_bad_indices() {
        let mut e = elastic_gas_engine(64, 0.3, 3).unwrap();
        for _ in 0..2000 {
            e.step();
        }
        let cfg = *e.config();
        let bytes = e.checkpoint();
        let mut back = super::Engine::<()>::restore(cfg, &bytes).unwrap();
        assert_eq!(back.checkpoint(), bytes);
        // The restored cells hold their members in another order (rebuilt in
        // index order, not in the order they came and went), and the two runs
        // still make the same events.
        assert_ne!(back.grid.cells, e.grid.cells);
        for _ in 0..5000 {
            e.step();
            back.step();
        }
        assert_eq!(back.checkpoint(), e.checkpoint());
        let bytes = e.checkpoint();
        let mut old = bytes.clone();
        old[7] = b'3';
        let err = super::Engine::<()>::restore(cfg, &old)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("SHKEDMD3") && err.contains("another version"),
            "{err}"
        );
        // The first particle's original index (after 8 magic bytes, 3 header
        // words, the time, 8 statistics, since_sort, 9 + 5 state words, riding,
        // the slot's 3 words, its time, the held pair's 3 words and the cell).
        let at = 8 + 8 * (3 + 1 + 8 + 1 + 9 + 5 + 1 + 3 + 1 + 3 + 1);
        let mut bad = bytes.clone();
        bad[at..at + 8].copy_from_slice(&1000u64.to_le_bytes());
        let err = super::Engine::<()>::restore(cfg, &bad)
            .unwrap_err()
            .to_string();
        assert!(err.contains("out of range"), "{err}");
        assert!(super::Engine::<()>::restore(cfg, &bad).is_err());
        // The first particle's radius (after the header, its 9 state words and
        // its clock): one that single precision cannot hold is refused.
        let at = 8 + 8 * (3 + 1 + 8 + 1 + 9 + 1);
        assert_eq!(bytes[at..at + 8], 0.5f64.to_le_bytes());
        let mut fine = bytes.clone();
        fine[at..at + 8].copy_from_slice(&(0.5 + 1e-12f64).to_le_bytes());
        let err = super::Engine::<()>::restore(cfg, &fine)
            .unwrap_err()
            .to_string();
        assert!(err.contains("single precision"), "{err}");
        assert!(super::Engine::<()>::restore(cfg, &bytes[..bytes.len() - 3]).is_err());
    }
}
