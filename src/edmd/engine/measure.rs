//! Measurement: read-only views of the state (positions at any time,
//! energies, momentum, separations) and the counters.

use super::{Contact, Engine, Stats, advance};
use crate::edmd::EdmdConfig;
use crate::edmd::plate::Plate;
use crate::edmd::rules::{Friction, K_SPHERE, Restitution, Spin, dot};

impl<S: Spin> Engine<S> {
    /// Original index (position in the list given to [`Engine::new`]) of the
    /// particle now in slot `i`. Slots are renumbered in cell order from time to
    /// time for speed; outputs that name particles use this index.
    pub fn id(&self, i: usize) -> usize {
        self.id[i] as usize
    }

    /// Slot of the particle with original index `id` (O(N)).
    pub fn slot_of(&self, id: usize) -> Option<usize> {
        self.id.iter().position(|&x| x as usize == id)
    }

    // ----- observation (never changes the state) -----

    /// Present time.
    pub fn time(&self) -> f64 {
        self.now
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// Whether there are no particles (never true for a built engine).
    pub fn is_empty(&self) -> bool {
        self.p.is_empty()
    }

    /// Event counts and sums so far.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The configuration.
    pub fn config(&self) -> &EdmdConfig {
        &self.cfg
    }

    /// Diameter of particle `i`.
    pub fn diameter(&self, i: usize) -> f64 {
        2.0 * self.p[i].rad()
    }

    /// Mass of particle `i` (`d³` in units of the mass of a unit sphere).
    pub fn mass(&self, i: usize) -> f64 {
        self.q[i].m
    }

    /// Collisions particle `i` has taken part in.
    pub fn collision_count(&self, i: usize) -> u64 {
        self.q[i].count
    }

    /// Position, velocity and angular velocity of particle `i` at time `t ≥` its clock.
    pub fn state_at(&self, i: usize, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let p = &self.p[i];
        if self.riding[i] {
            if let Some(pl) = self.plate {
                let dt = t - p.t;
                return (
                    [
                        p.r[0] + p.v[0] * dt,
                        p.r[1] + p.v[1] * dt,
                        pl.z(t) + p.rad(),
                    ],
                    [p.v[0], p.v[1], pl.vz(t)],
                    self.q[i].s.omega(),
                );
            }
        }
        let (mut r, mut v) = (p.r, p.v);
        advance(&mut r, &mut v, t - p.t, self.cfg.gravity);
        (r, v, self.q[i].s.omega())
    }

    /// Plate height and velocity at time `t` (zeros without a plate).
    pub fn plate_at(&self, t: f64) -> (f64, f64) {
        match self.plate {
            Some(pl) => (pl.z(t), pl.vz(t)),
            None => (0.0, 0.0),
        }
    }

    /// The plate, if any.
    pub fn plate(&self) -> Option<Plate> {
        self.plate
    }

    /// Translational kinetic energy at the present.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                let (_, v, _) = self.state_at(i, self.now);
                0.5 * self.q[i].m * dot(v, v)
            })
            .sum()
    }

    /// Rotational kinetic energy (`I = K m R²`).
    pub fn rotational_energy(&self) -> f64 {
        if !S::ROUGH {
            return 0.0;
        }
        self.p
            .iter()
            .zip(&self.q)
            .map(|(p, q)| {
                let w = q.s.omega();
                0.5 * K_SPHERE * q.m * p.rad() * p.rad() * dot(w, w)
            })
            .sum()
    }

    /// Gravitational potential energy `Σ m g z` at the present.
    pub fn potential_energy(&self) -> f64 {
        let g = self.cfg.gravity;
        if g == 0.0 {
            return 0.0;
        }
        (0..self.len())
            .map(|i| self.q[i].m * g * self.state_at(i, self.now).0[2])
            .sum()
    }

    /// Total linear momentum at the present.
    pub fn momentum(&self) -> [f64; 3] {
        let mut m = [0.0; 3];
        for i in 0..self.len() {
            let (_, v, _) = self.state_at(i, self.now);
            for c in 0..3 {
                m[c] += self.q[i].m * v[c];
            }
        }
        m
    }

    /// Smallest `|r_ij| / (R_i + R_j) - 1` over neighbouring pairs (overlap if < 0).
    pub fn min_separation(&self) -> f64 {
        let mut worst = f64::INFINITY;
        for i in 0..self.len() {
            self.for_neighbours(i, |j, dr, _| {
                let s = self.p[i].rad() + self.p[j].rad();
                worst = worst.min(dot(dr, dr).sqrt() / s - 1.0);
            });
        }
        worst
    }

    /// How deep particle `i` reaches into its neighbours and the boundaries at
    /// the present, in σ: the largest of `R_i + R_j − |r_ij|` over the
    /// particles `j` in its 27 cells, `R_i − (z_i − z_plate)`, the same against
    /// the side walls and the lid. Negative when it touches nothing (then its
    /// least clearance); at a contact rounding leaves about `1e-15` either
    /// way. Returns the depth and what it is measured against.
    pub fn deepest_overlap(&self, i: usize) -> (f64, Contact) {
        let (r, _, _) = self.state_at(i, self.now);
        let rad = self.p[i].rad();
        let mut worst = (f64::NEG_INFINITY, Contact::Pair);
        let mut consider = |depth: f64, what: Contact| {
            if depth > worst.0 {
                worst = (depth, what);
            }
        };
        self.for_neighbours(i, |j, dr, _| {
            consider(rad + self.p[j].rad() - dot(dr, dr).sqrt(), Contact::Pair);
        });
        if let Some(pl) = self.plate {
            consider(rad - (r[2] - pl.z(self.now)), Contact::Plate);
        }
        if self.walls {
            for (axis, &l) in self.cfg.size.iter().enumerate() {
                consider(rad - r[axis], Contact::Wall);
                consider(rad - (l - r[axis]), Contact::Wall);
            }
        }
        if let Some(h) = self.lid {
            consider(rad - (h - r[2]), Contact::Lid);
        }
        worst
    }

    /// Largest particle radius.
    pub fn max_radius(&self) -> f64 {
        self.rmax
    }

    /// The friction setting.
    pub fn friction(&self) -> Option<Friction> {
        self.cfg.friction
    }

    /// Restitution law for pairs.
    pub fn pair_law(&self) -> Restitution {
        self.cfg.pair_restitution
    }
}
