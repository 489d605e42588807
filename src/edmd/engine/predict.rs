//! Prediction: a particle's neighbourhood scanned for its earliest pair
//! collision, the plate, walls, lid and cell faces searched, and its slot in the
//! calendar set.

use super::{Engine, advance};
use crate::edmd::calendar::Calendar;
use crate::edmd::particle::{EventKind, Held, Slot};
use crate::edmd::plate::{Flight, Plate, ascending_root, descending_root, next_contact};
use crate::edmd::rules::Spin;
use crate::edmd::scan::Probe;

impl<S: Spin> Engine<S> {
    pub(super) fn coords_of(&self, r: [f64; 3]) -> [u32; 3] {
        [
            self.grid.coord_of(0, r[0]),
            self.grid.coord_of(1, r[1]),
            self.grid.coord_of(2, r[2]),
        ]
    }

    /// Visit every particle `j` in the 27 cells around `i` with the displacement
    /// `r_j - r_i` and relative velocity at the present time.
    #[inline(always)]
    pub(super) fn for_neighbours(&self, i: usize, f: impl FnMut(usize, [f64; 3], [f64; 3])) {
        let mut cells = [(0, 0); 27];
        let m = self.grid.around(self.grid.coord[i], &mut cells);
        self.for_cells(i, cells[..m].iter().copied(), f);
    }

    /// Visit every particle `j ≠ i` in `cells` with the displacement `r_j - r_i`
    /// and relative velocity at the present time.
    #[inline(always)]
    pub(super) fn for_cells(
        &self,
        i: usize,
        cells: impl IntoIterator<Item = (u32, u8)>,
        mut f: impl FnMut(usize, [f64; 3], [f64; 3]),
    ) {
        let g = self.cfg.gravity;
        let now = self.now;
        let pi = &self.p[i];
        let (mut ri, mut vi) = (pi.r, pi.v);
        advance(&mut ri, &mut vi, now - pi.t, g);
        for (k, code) in cells {
            let s = self.grid.shifts[code as usize];
            self.grid.for_members(k as usize, |j| {
                let ju = j as usize;
                if ju != i {
                    let pj = &self.p[ju];
                    let dt = now - pj.t;
                    let dr = [
                        pj.r[0] + pj.v[0] * dt + s[0] - ri[0],
                        pj.r[1] + pj.v[1] * dt + s[1] - ri[1],
                        pj.r[2] + dt * (pj.v[2] - 0.5 * g * dt) + s[2] - ri[2],
                    ];
                    let dv = [pj.v[0] - vi[0], pj.v[1] - vi[1], pj.v[2] - g * dt - vi[2]];
                    f(ju, dr, dv);
                }
            });
        }
    }

    /// Advance particle `i`'s clock to the present.
    #[inline]
    pub(super) fn sync(&mut self, i: usize) {
        let g = self.cfg.gravity;
        let now = self.now;
        let p = &mut self.p[i];
        let dt = now - p.t;
        advance(&mut p.r, &mut p.v, dt, g);
        p.t = now;
    }

    pub(super) fn set_slot(
        &mut self,
        i: usize,
        t: f64,
        kind: EventKind,
        partner: u32,
        pcount: u32,
    ) {
        self.slot[i] = Slot {
            kind,
            partner,
            pcount,
        };
        self.cal.set(i, t);
    }

    /// Predict particle `i`'s earliest event from the present.
    pub(super) fn predict(&mut self, i: usize) {
        self.predict_from(i, false);
    }

    /// `separating`: the particle has just left the plate with `h = h' = 0`
    /// analytically (completely inelastic landing or take-off).
    pub(super) fn predict_from(&mut self, i: usize, separating: bool) {
        self.sync(i);
        let c = self.grid.coord[i];
        self.held[i] = match self.grid.interior(c) {
            // The common case straight from the offset table.
            Some(k) => {
                let probe = self.probe(i);
                let cells = self.grid.interior_cells(k);
                let found = self
                    .batch
                    .scan_kept(i as u32, &self.p, &self.grid, &probe, cells);
                self.held_of(found, Held::NONE)
            }
            None => {
                let mut cells = [(0, 0); 27];
                let m = self.grid.block(c, [-1; 3], [1; 3], &mut cells);
                self.earliest_pair_in(i, &cells[..m], Held::NONE)
            }
        };
        self.schedule(i, separating);
    }

    /// Particle `i` (synced) as the probe of a neighbour scan.
    #[inline(always)]
    pub(super) fn probe(&self, i: usize) -> Probe {
        let pi = &self.p[i];
        Probe {
            r: pi.r,
            v: pi.v,
            rad: pi.rad(),
            now: self.now,
            g: self.cfg.gravity,
        }
    }

    /// The held pair for a scan's result: the contact found, or `held` if
    /// none was earlier.
    #[inline(always)]
    pub(super) fn held_of(&self, found: Option<(f64, u32)>, held: Held) -> Held {
        match found {
            Some((t, j)) => Held {
                t,
                partner: j,
                pcount: self.p[j as usize].tag,
            },
            None => held,
        }
    }

    /// The earliest collision of particle `i` (synced) with a particle in
    /// `cells` (from [`Grid::block`]), or `held` if that is earlier. The
    /// result bounds every pair in `cells`.
    pub(super) fn earliest_pair_in(&mut self, i: usize, cells: &[(u32, u8)], held: Held) -> Held {
        let probe = self.probe(i);
        let cells = cells.iter().copied();
        let found = if cells.clone().all(|(_, code)| code == 13) {
            self.batch
                .scan::<false>(&self.p, &self.grid, &probe, cells, held.t)
        } else {
            self.batch
                .scan::<true>(&self.p, &self.grid, &probe, cells, held.t)
        };
        self.held_of(found, held)
    }

    /// Schedule particle `i`'s (synced) earliest event: its held pair or a cell
    /// crossing, wall, lid or plate contact, whichever comes first.
    pub(super) fn schedule(&mut self, i: usize, separating: bool) {
        let now = self.now;
        let g = self.cfg.gravity;
        let pi = self.p[i];
        let c = self.grid.coord[i];
        let h = self.held[i];
        let mut best = h.t;
        let mut kind = if h.t < f64::INFINITY {
            EventKind::Pair
        } else {
            EventKind::None
        };
        let (partner, pcount) = (h.partner, h.pcount);
        // Cell crossings, horizontal.
        for axis in 0..2 {
            let v = pi.v[axis];
            let (n, w) = (self.grid.n[axis] as u32, self.grid.w[axis]);
            let per = self.grid.periodic[axis];
            if v > 0.0 && (per || c[axis] + 1 < n) {
                let s = (((c[axis] + 1) as f64 * w - pi.r[axis]) / v).max(0.0);
                if now + s < best {
                    best = now + s;
                    kind = EventKind::Cell {
                        axis: axis as u8,
                        dir: 1,
                    };
                }
            } else if v < 0.0 && (per || c[axis] > 0) {
                let s = ((c[axis] as f64 * w - pi.r[axis]) / v).max(0.0);
                if now + s < best {
                    best = now + s;
                    kind = EventKind::Cell {
                        axis: axis as u8,
                        dir: 0,
                    };
                }
            }
        }
        // Cell crossings, vertical.
        {
            let (n, w, lo) = (self.grid.n[2] as u32, self.grid.w[2], self.grid.lo[2]);
            let per = self.grid.periodic[2];
            let vz = pi.v[2];
            if per || c[2] + 1 < n {
                let zu = lo + (c[2] + 1) as f64 * w;
                if let Some(s) = ascending_root(zu - pi.r[2], vz, g) {
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Cell { axis: 2, dir: 1 };
                    }
                }
            }
            if per || c[2] > 0 {
                let zl = lo + c[2] as f64 * w;
                let s = if g > 0.0 {
                    Some(descending_root(pi.r[2] - zl, vz, g))
                } else if vz < 0.0 {
                    Some(((zl - pi.r[2]) / vz).max(0.0))
                } else {
                    None
                };
                if let Some(s) = s {
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Cell { axis: 2, dir: 0 };
                    }
                }
            }
        }
        // Side walls.
        if self.walls {
            for axis in 0..2 {
                let v = pi.v[axis];
                if v < 0.0 && c[axis] == 0 {
                    let s = ((pi.r[axis] - pi.rad()) / -v).max(0.0);
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Wall {
                            axis: axis as u8,
                            side: 0,
                        };
                    }
                } else if v > 0.0 && c[axis] + 1 == self.grid.n[axis] as u32 {
                    let l = self.cfg.size[axis];
                    let s = ((l - pi.rad() - pi.r[axis]) / v).max(0.0);
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Wall {
                            axis: axis as u8,
                            side: 1,
                        };
                    }
                }
            }
        }
        // Lid.
        if let Some(h) = self.lid {
            if c[2] >= self.lid_layer {
                if let Some(s) = ascending_root(h - pi.rad() - pi.r[2], pi.v[2], g) {
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Lid;
                    }
                }
            }
        }
        // Plate (last: its search stops at the best time so far).
        if let Some(pl) = self.plate {
            if c[2] < self.plate_layers {
                let fl = Flight {
                    t0: now,
                    z0: pi.r[2],
                    vz: pi.v[2],
                    r: pi.rad(),
                    g,
                };
                // Rigorous skips. Without trigonometry: the bottom's path is a
                // concave parabola, lowest at an end of [now, best], and the plate
                // never rises above A.
                let dt = best - now;
                let bottom = |s: f64| pi.r[2] - pi.rad() + s * (pi.v[2] - 0.5 * g * s);
                let clear = bottom(0.0).min(bottom(dt)) > pl.amplitude + 1e-9;
                // Or: the plate's path lies below its tangent now plus ½Aω²s², so
                // the gap is above a concave parabola in s, lowest at an end of
                // [0, dt]. In settled Bizon b this skips half of the searches
                // the test above leaves (0.195 of 0.40 per collision), and half
                // of those still made find a contact (0.105).
                let clear = clear || {
                    let (zp, vp) = self.plate_now(&pl);
                    let gap = fl.z0 - fl.r - zp;
                    let curv = g + pl.amplitude * pl.omega * pl.omega;
                    gap.min(gap + dt * ((pi.v[2] - vp) - 0.5 * curv * dt)) > 1e-9
                };
                if !separating && clear {
                    self.set_slot(i, best, kind, partner, pcount);
                    return;
                }
                let t = if separating {
                    crate::edmd::plate::next_contact_after_separation(
                        &pl,
                        &fl,
                        best,
                        self.cfg.plate_tol,
                    )
                } else {
                    next_contact(&pl, &fl, best, self.cfg.plate_tol)
                };
                if let Some(t) = t {
                    if t < best {
                        best = t;
                        kind = EventKind::Plate;
                    }
                }
            }
        }
        self.set_slot(i, best, kind, partner, pcount);
    }

    /// Plate height and velocity at the present, computed once per event time.
    #[inline]
    pub(super) fn plate_now(&mut self, pl: &Plate) -> (f64, f64) {
        if self.plate_now.0 != self.now {
            self.plate_now = (self.now, pl.z(self.now), pl.vz(self.now));
        }
        (self.plate_now.1, self.plate_now.2)
    }
}
