//! Collisions: the pair, wall, lid and plate rules applied to the two bodies
//! and their states stored back.

use super::Engine;
use crate::edmd::particle::EventKind;
use crate::edmd::rules::{Body, Friction, Outcome, Restitution, Spin, collide, dot};

impl<S: Spin> Engine<S> {
    pub(super) fn body(&self, i: usize) -> Body {
        let (p, q) = (&self.p[i], &self.q[i]);
        Body {
            v: p.v,
            w: q.s.omega(),
            r: p.rad(),
            m: q.m,
        }
    }

    pub(super) fn store(&mut self, i: usize, b: &Body) {
        let now = self.now;
        let q = &mut self.q[i];
        q.s = S::from_omega(b.w);
        q.count += 1;
        q.last = now;
        let p = &mut self.p[i];
        p.v = b.v;
        p.tag = q.count as u32;
    }

    /// Collision law and friction of a collision along `n` between `a` and
    /// `b`: elastic and smooth within the TC contact time of `last`, or when
    /// the normal impact speed is below the `elastic_below` floor.
    #[inline]
    pub(super) fn law_for(
        &self,
        law: Restitution,
        last: f64,
        (n, a, b): ([f64; 3], &Body, &Body),
    ) -> (Restitution, Option<Friction>) {
        let tc = self.cfg.contact_time;
        let floor = self.cfg.elastic_below;
        let slow = || {
            let v = [b.v[0] - a.v[0], b.v[1] - a.v[1], b.v[2] - a.v[2]];
            dot(v, n).abs() < floor
        };
        if (tc > 0.0 && self.now - last < tc) || (floor > 0.0 && slow()) {
            (Restitution::Constant(1.0), None)
        } else {
            (law, self.cfg.friction)
        }
    }

    pub(super) fn pair_collision(&mut self, i: usize, j: usize) -> Outcome {
        self.sync(i);
        self.sync(j);
        let mut dr = [0.0; 3];
        for (axis, d) in dr.iter_mut().enumerate() {
            let mut x = self.p[j].r[axis] - self.p[i].r[axis];
            if self.grid.periodic[axis] {
                let l = self.grid.len[axis];
                if x > 0.5 * l {
                    x -= l;
                } else if x < -0.5 * l {
                    x += l;
                }
            }
            *d = x;
        }
        let dist = dot(dr, dr).sqrt();
        let n = [dr[0] / dist, dr[1] / dist, dr[2] / dist];
        let (mut a, mut b) = (self.body(i), self.body(j));
        let last = self.q[i].last.max(self.q[j].last);
        let (law, fr) = self.law_for(self.cfg.pair_restitution, last, (n, &a, &b));
        let o = collide::<S>(n, &mut a, &mut b, &law, fr);
        self.store(i, &a);
        self.store(j, &b);
        self.stats.pair += 1;
        self.stats.virial += dist * o.jn;
        // The partner's candidates arrive while the particle scans its own.
        self.fetch_candidates(j);
        self.fetch_guess_midway();
        self.predict(i);
        self.predict(j);
        o
    }

    pub(super) fn static_collision(&mut self, i: usize, n: [f64; 3], vwall: [f64; 3]) -> Outcome {
        let mut a = self.body(i);
        let mut b = Body {
            v: vwall,
            w: [0.0; 3],
            r: 0.0,
            m: f64::INFINITY,
        };
        let (law, fr) = self.law_for(self.cfg.wall_restitution, self.q[i].last, (n, &a, &b));
        let o = collide::<S>(n, &mut a, &mut b, &law, fr);
        self.store(i, &a);
        o
    }

    pub(super) fn plate_collision(&mut self, i: usize) -> Outcome {
        let Some(pl) = self.plate else {
            return Outcome {
                vn: 0.0,
                e: 1.0,
                beta: -1.0,
                jn: 0.0,
                slip: 0.0,
            };
        };
        self.sync(i);
        let t = self.now;
        self.place_on_plate(i, &pl);
        let vp = pl.vz(t);
        let o = self.static_collision(i, [0.0, 0.0, -1.0], [0.0, 0.0, vp]);
        self.stats.plate += 1;
        self.fetch_guess_midway();
        if o.e == 0.0 {
            // Completely inelastic: the particle takes the plate's velocity exactly.
            self.p[i].v[2] = vp;
            let g = self.cfg.gravity;
            if -g - pl.az(t) < 0.0 {
                // The plate accelerates upwards faster than -g: the particle rides it.
                self.riding[i] = true;
                let t_off = self.take_off_time(&pl, t);
                self.set_slot(i, t_off, EventKind::TakeOff, 0, 0);
            } else {
                self.predict_from(i, true);
            }
        } else {
            self.predict(i);
        }
        o
    }
}
