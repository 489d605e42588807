//! Building an engine from particles: the configuration, the particles and
//! the geometry checked, every first event predicted.

use super::{Engine, Stats};
use crate::edmd::calendar::{Calendar, Tournament};
use crate::edmd::cells::{Grid, NONE};
use crate::edmd::particle::{Cold, EventKind, Held, Particle, Slot};
use crate::edmd::plate::Plate;
use crate::edmd::rules::{Restitution, Spin, dot};
use crate::edmd::scan::Batch;
use crate::edmd::{EdmdConfig, EdmdError, ParticleInit, Sides, Vertical};

impl<S: Spin> Engine<S> {
    /// Build an engine at time `t0` from particles; validates the configuration,
    /// the particles (inside the domain, no overlaps) and predicts every event.
    pub fn new(cfg: EdmdConfig, init: &[ParticleInit], t0: f64) -> Result<Self, EdmdError> {
        for (i, q) in init.iter().enumerate() {
            let ok = q.diameter.is_finite()
                && q.diameter > 0.0
                && q.r
                    .iter()
                    .chain(q.v.iter())
                    .chain(q.w.iter())
                    .all(|x| x.is_finite());
            if !ok {
                return Err(EdmdError::Particle {
                    index: i,
                    reason: "non-finite or non-positive value".into(),
                });
            }
        }
        // Radii are kept in single precision; cells must fit the rounded ones.
        let dmax = init
            .iter()
            .map(|q| 2.0 * (0.5 * q.diameter) as f32 as f64)
            .fold(0.0, f64::max);
        let mut eng = Self::with_geometry(cfg, init.len(), dmax)?;
        eng.now = t0;
        if let Vertical::Plate { amplitude, .. } = eng.cfg.vertical {
            if eng.cfg.wall_restitution == Restitution::Constant(0.0) && init.len() > 1 {
                return Err(EdmdError::Param {
                    key: "wall_restitution".into(),
                    value: "0".into(),
                    allowed: format!(
                        "e = 0 against the plate (A = {amplitude}) only for a single particle: a \
                         particle riding the plate does not fly ballistically, so pair \
                         predictions with it would be wrong"
                    ),
                });
            }
        }
        for (i, q) in init.iter().enumerate() {
            let mut r = q.r;
            for axis in 0..3 {
                if eng.grid.periodic[axis] {
                    let l = eng.grid.len[axis];
                    r[axis] = r[axis].rem_euclid(l);
                    if r[axis] >= l {
                        r[axis] = 0.0;
                    }
                }
            }
            let rad = (0.5 * q.diameter) as f32;
            eng.check_inside(i, r, rad as f64, t0)?;
            let m = (2.0 * rad as f64).powi(3);
            eng.p.push(Particle {
                r,
                v: q.v,
                t: t0,
                rad,
                tag: 0,
            });
            eng.q.push(Cold {
                m,
                count: 0,
                last: f64::NEG_INFINITY,
                s: S::from_omega(q.w),
            });
            let c = eng.coords_of(r);
            eng.grid.insert(i, c);
        }
        eng.check_overlaps()?;
        for i in 0..init.len() {
            eng.predict(i);
        }
        Ok(eng)
    }

    /// Engine with its grid and boundaries for `n` particles of largest diameter
    /// `dmax`, but no particles yet.
    pub(crate) fn with_geometry(cfg: EdmdConfig, n: usize, dmax: f64) -> Result<Self, EdmdError> {
        cfg.validate()?;
        if S::ROUGH != cfg.friction.is_some() {
            return Err(EdmdError::Internal(
                "engine spin type does not match the friction setting".into(),
            ));
        }
        if n == 0 {
            return Err(EdmdError::Param {
                key: "particles".into(),
                value: "0".into(),
                allowed: "at least one particle".into(),
            });
        }
        if n >= NONE as usize {
            return Err(EdmdError::Param {
                key: "particles".into(),
                value: n.to_string(),
                allowed: format!("fewer than {}", NONE),
            });
        }
        let rmax = 0.5 * dmax;
        let [lx, ly] = cfg.size;
        let periodic_side = cfg.sides == Sides::Periodic;
        let mut nc = [
            (lx / dmax).floor() as usize,
            (ly / dmax).floor() as usize,
            1,
        ];
        let mut w = [lx / nc[0].max(1) as f64, ly / nc[1].max(1) as f64, dmax];
        let mut lo = [0.0, 0.0, 0.0];
        let mut periodic = [periodic_side, periodic_side, false];
        let mut len = [lx, ly, 0.0];
        let (plate, lid) = match cfg.vertical {
            Vertical::Periodic { height } => {
                nc[2] = (height / dmax).floor() as usize;
                w[2] = height / nc[2].max(1) as f64;
                periodic[2] = true;
                len[2] = height;
                (None, None)
            }
            Vertical::Plate {
                amplitude,
                omega,
                lid,
                cell_top,
            } => {
                lo[2] = -amplitude;
                let top = match lid {
                    Some(h) => h,
                    None => cell_top,
                };
                nc[2] = (((top + amplitude) / dmax).ceil() as usize).max(1);
                (Some(Plate { amplitude, omega }), lid)
            }
        };
        for axis in 0..3 {
            let need = if periodic[axis] { 3 } else { 1 };
            if nc[axis] < need {
                let key = ["layer.box[0]", "layer.box[1]", "layer.height"][axis];
                return Err(EdmdError::Param {
                    key: key.into(),
                    value: format!("{}", [lx, ly, len[2]][axis]),
                    allowed: format!(
                        "at least {} largest diameters ({}) along a {} axis",
                        need,
                        need as f64 * dmax,
                        if periodic[axis] { "periodic" } else { "walled" }
                    ),
                });
            }
        }
        let grid = Grid::new(nc, w, lo, periodic, len, n);
        let (plate_layers, lid_layer) = match (plate, lid) {
            (Some(pl), l) => {
                let pk = ((2.0 * pl.amplitude + rmax) / dmax).ceil() as u32;
                // Layer k reaches up to (k+1) h_z - A; it can touch the lid when that
                // exceeds H - R_max. One layer of margin against rounding.
                let lk = match l {
                    Some(h) => (((h - rmax + pl.amplitude) / dmax).floor().max(0.0) as u32)
                        .saturating_sub(1),
                    None => u32::MAX,
                };
                (pk.max(1), lk.min(nc[2] as u32 - 1))
            }
            _ => (0, u32::MAX),
        };
        Ok(Engine {
            cal: Tournament::new(n),
            grid,
            slot: vec![
                Slot {
                    kind: EventKind::None,
                    partner: 0,
                    pcount: 0
                };
                n
            ],
            held: vec![Held::NONE; n],
            p: Vec::with_capacity(n),
            q: Vec::with_capacity(n),
            now: 0.0,
            stats: Stats::default(),
            riding: vec![false; n],
            id: (0..n as u32).collect(),
            since_sort: 0,
            plate,
            lid,
            plate_layers,
            lid_layer,
            walls: !periodic_side,
            rmax,
            plate_now: (f64::NAN, 0.0, 0.0),
            batch: Batch::new(),
            guess: usize::MAX,
            cfg,
        })
    }

    pub(super) fn check_inside(
        &self,
        i: usize,
        r: [f64; 3],
        rad: f64,
        t: f64,
    ) -> Result<(), EdmdError> {
        let bad = |why: String| {
            Err(EdmdError::Particle {
                index: i,
                reason: why,
            })
        };
        if self.walls {
            for axis in 0..2 {
                let l = self.cfg.size[axis];
                if r[axis] < rad || r[axis] > l - rad {
                    return bad(format!("outside the walls along axis {axis}"));
                }
            }
        }
        if let Some(pl) = self.plate {
            if r[2] - rad < pl.z(t) {
                return bad(format!(
                    "below the plate (bottom at {}, plate at {})",
                    r[2] - rad,
                    pl.z(t)
                ));
            }
        }
        if let Some(h) = self.lid {
            if r[2] + rad > h {
                return bad(format!("above the lid at {h}"));
            }
        }
        Ok(())
    }

    pub(super) fn check_overlaps(&self) -> Result<(), EdmdError> {
        for i in 0..self.p.len() {
            let mut err = None;
            self.for_neighbours(i, |j, dr, _| {
                if j > i {
                    let s = self.p[i].rad() + self.p[j].rad();
                    let d2 = dot(dr, dr);
                    if d2 < s * s * (1.0 - 1e-12) && err.is_none() {
                        err = Some((j, d2.sqrt()));
                    }
                }
            });
            if let Some((j, d)) = err {
                return Err(EdmdError::Overlap { i, j, distance: d });
            }
        }
        Ok(())
    }
}
