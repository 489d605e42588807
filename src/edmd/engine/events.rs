//! The calendar loop: the earliest event taken, stale events re-predicted,
//! and the records of the likely next event fetched while this one is done.

use super::{Engine, SORT_EVERY, prefetch};
use crate::edmd::calendar::Calendar;
use crate::edmd::particle::{Event, EventKind};
use crate::edmd::rules::Spin;

impl<S: Spin> Engine<S> {
    /// Start fetching the records the event after this one will most likely
    /// read, the calendar's runner-up's, so that they arrive while this event
    /// is processed. `partner`: the pair event's other particle (`usize::MAX`
    /// if none or not known yet), which is passed over: it is often the
    /// runner-up (it may hold the same collision), and is re-predicted.
    #[inline]
    pub(super) fn prefetch_next(&mut self, partner: usize) {
        let r = self.cal.runner_up(partner);
        self.guess = r;
        prefetch(&self.p[r]);
        prefetch(&self.q[r]);
        prefetch(&self.slot[r]);
        prefetch(&self.held[r]);
        prefetch(&self.grid.coord[r]);
        self.cal.path(r).for_each(prefetch);
    }

    /// Time of the next event (`+∞` if none).
    pub fn next_time(&self) -> f64 {
        self.cal.min().1
    }

    /// Process the next event; returns it, or `None` for a stale event (the
    /// particle was re-predicted) or when nothing is scheduled.
    pub fn step(&mut self) -> Option<Event> {
        let ev = self.step_inner();
        self.warm_next();
        ev
    }

    /// Start fetching the cell records the next event's full scan will list
    /// (the calendar's minimum is known once this event is done); the event
    /// then lists its candidates from them at its start, without waiting, and
    /// fetches their records while it computes the collision. If the next
    /// event is the one guessed at this event's start, its cell records were
    /// asked for midway (`fetch_guess_midway`) and its candidates' records are
    /// fetched now, with a pair event's partner's cell records (its cell
    /// coordinate was asked for midway too); so are a pair event's partner's
    /// records. A cell crossing scans other cells, so nothing is done for one.
    pub(super) fn warm_next(&mut self) {
        let n = self.cal.min().0;
        let slot = self.slot[n];
        if matches!(slot.kind, EventKind::Cell { .. }) {
            return;
        }
        if slot.kind == EventKind::Pair {
            // The partner's records, read first thing by the collision.
            let j = slot.partner as usize;
            prefetch(&self.p[j]);
            prefetch(&self.q[j]);
            if n == self.guess {
                self.fetch_rows(j);
            }
        }
        if n == self.guess {
            self.fetch_candidates(n);
            return;
        }
        self.fetch_rows(n);
    }

    /// Start fetching the records of the candidates of particle `i`'s full
    /// scan (interior cells only: the common case).
    #[inline(always)]
    pub(super) fn fetch_candidates(&mut self, i: usize) {
        if let Some(k) = self.grid.interior(self.grid.coord[i]) {
            let cells = self.grid.interior_cells(k);
            for &j in self.batch.keep(i as u32, &self.grid, cells) {
                prefetch(&self.p[j as usize]);
            }
        }
    }

    /// Start fetching the cell records of particle `i`'s full scan (interior
    /// cells only; its cell coordinate should be at hand).
    #[inline(always)]
    pub(super) fn fetch_rows(&self, i: usize) {
        if let Some(k) = self.grid.interior(self.grid.coord[i]) {
            for (a, b) in self.grid.rows(k) {
                prefetch(a);
                prefetch(b);
            }
        }
    }

    /// Midway through an event, start fetching for the likely next event's
    /// particle its cell records (its cell, asked for at this event's start,
    /// has arrived by now) and the times its calendar update will compare
    /// with (the nodes of its path, asked for then too); and, for a pair
    /// event, its partner's cell coordinate.
    #[inline(always)]
    pub(super) fn fetch_guess_midway(&self) {
        let r = self.guess;
        if r < self.p.len() {
            self.cal.rivals(r).for_each(prefetch);
            self.fetch_rows(r);
            let slot = self.slot[r];
            if slot.kind == EventKind::Pair {
                prefetch(&self.grid.coord[slot.partner as usize]);
            }
        }
    }

    pub(super) fn step_inner(&mut self) -> Option<Event> {
        self.since_sort += 1;
        if self.since_sort >= SORT_EVERY * self.p.len() as u64 {
            self.sort_by_cell();
        }
        let (i, t) = self.cal.min();
        if !t.is_finite() {
            return None;
        }
        self.now = t;
        let fetched_ahead = self.guess == i;
        // The slot was fetched with the guess; otherwise it is not waited for.
        let partner = if fetched_ahead && self.slot[i].kind == EventKind::Pair {
            self.slot[i].partner as usize
        } else {
            usize::MAX
        };
        self.prefetch_next(partner);
        let slot = self.slot[i];
        // The candidates of the particle's full scan, whose cells were
        // fetched one event ahead (`warm_next`), unless their records were too.
        if !matches!(slot.kind, EventKind::Cell { .. }) && !fetched_ahead {
            self.fetch_candidates(i);
        }
        if slot.kind == EventKind::Pair {
            // The partner's held pair and cell, read by its scan below; its
            // flight and cold record were asked for one event ahead
            // (`warm_next`).
            let j = slot.partner as usize;
            prefetch(&self.held[j]);
            prefetch(&self.grid.coord[j]);
        }
        match slot.kind {
            EventKind::None => {
                self.predict(i);
                None
            }
            EventKind::Pair => {
                let j = slot.partner as usize;
                if self.p[j].tag != slot.pcount {
                    self.stats.stale += 1;
                    self.fetch_guess_midway();
                    self.predict(i);
                    return None;
                }
                let o = self.pair_collision(i, j);
                Some(Event {
                    t,
                    kind: EventKind::Pair,
                    i,
                    j,
                    outcome: Some(o),
                })
            }
            EventKind::Cell { axis, dir } => {
                self.cross(i, axis as usize, dir);
                Some(Event {
                    t,
                    kind: slot.kind,
                    i,
                    j: i,
                    outcome: None,
                })
            }
            EventKind::Plate => {
                let o = self.plate_collision(i);
                Some(Event {
                    t,
                    kind: EventKind::Plate,
                    i,
                    j: i,
                    outcome: Some(o),
                })
            }
            EventKind::Wall { axis, side } => {
                self.sync(i);
                let mut n = [0.0; 3];
                n[axis as usize] = if side == 0 { -1.0 } else { 1.0 };
                let o = self.static_collision(i, n, [0.0; 3]);
                self.stats.wall += 1;
                self.predict(i);
                Some(Event {
                    t,
                    kind: slot.kind,
                    i,
                    j: i,
                    outcome: Some(o),
                })
            }
            EventKind::Lid => {
                self.sync(i);
                let o = self.static_collision(i, [0.0, 0.0, 1.0], [0.0; 3]);
                self.stats.lid += 1;
                self.predict(i);
                Some(Event {
                    t,
                    kind: EventKind::Lid,
                    i,
                    j: i,
                    outcome: Some(o),
                })
            }
            EventKind::TakeOff => {
                self.take_off(i);
                Some(Event {
                    t,
                    kind: EventKind::TakeOff,
                    i,
                    j: i,
                    outcome: None,
                })
            }
        }
    }

    /// Process every event up to and including time `t_end`, then set the clock to
    /// `t_end`. Calls `on_event` for each processed event.
    pub fn run_until(&mut self, t_end: f64, mut on_event: impl FnMut(&Self, &Event)) {
        while self.cal.min().1 <= t_end {
            if let Some(ev) = self.step() {
                on_event(self, &ev);
            }
        }
        if t_end > self.now {
            self.now = t_end;
        }
    }
}
