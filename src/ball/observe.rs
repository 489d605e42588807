//! What a run of the ball records: observers on the shared
//! [`crate::observe::Observer`] trait.
//!
//! The ball is event-driven: its run ([`super::run::drive`]) advances it one
//! flight at a time and shows each flight, with the rest on the plate before
//! it, to the observers that ask for events ([`FlightEvent`]). Times are in
//! drive cycles from the start of the record (the end of the transient).
//! [`TrajectoryObserver`] samples the ball's and the plate's heights along
//! the way, the orbit job's CSV and figure.

use super::figures::orbit_figure;
use super::params::BallParams;
use super::sim::{Ball, Flight};
use crate::observe::{Observer, Sink};
use crate::output::Csv;
use crate::scene::BoxError;
use std::f64::consts::TAU;
use std::path::PathBuf;

/// One flight as the run shows it: when the ball came to rest on the plate
/// (the previous landing, or the start), when it took off and the flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightEvent {
    /// Time the ball has rested on the plate since, in cycles from the start
    /// of the record (equal to `takeoff` when it relaunched at once).
    pub rested_from: f64,
    /// Take-off time, in cycles from the start of the record.
    pub takeoff: f64,
    /// The flight.
    pub flight: Flight,
}

/// Rows per drive cycle of a drawn trajectory: at rest one every
/// `1/ROWS_PER_CYCLE` cycle, in flight as many per cycle of flight (at least
/// two a flight, its ends).
const ROWS_PER_CYCLE: usize = 200;

/// The ball's and the plate's heights, in units of `A`, over the first
/// `cycles` cycles of the record: about 200 rows a cycle, each `(time in
/// cycles, ball height, plate height)`; at rest the two are one. Writes the
/// CSV and the orbit figure (PNG, SVG), each if a path is given.
#[derive(Debug, Clone)]
pub struct TrajectoryObserver {
    params: BallParams,
    t_end: f64,
    rows: Vec<[f64; 3]>,
    csv: Option<PathBuf>,
    figures: [Option<PathBuf>; 2],
}

impl TrajectoryObserver {
    /// Records the first `cycles` cycles of a ball with `params`; writes the
    /// CSV to `csv` and the figure to `figures` (PNG or SVG by extension).
    pub fn new(
        params: BallParams,
        cycles: usize,
        csv: Option<PathBuf>,
        figures: [Option<PathBuf>; 2],
    ) -> Self {
        Self {
            params,
            t_end: cycles as f64,
            rows: Vec::new(),
            csv,
            figures,
        }
    }

    /// The rows recorded so far.
    pub fn rows(&self) -> &[[f64; 3]] {
        &self.rows
    }
}

impl Observer<Ball, FlightEvent> for TrajectoryObserver {
    fn wants_events(&self) -> bool {
        true
    }

    fn event(&mut self, e: &FlightEvent) {
        let f = &e.flight;
        let t_end = self.t_end;
        // Rest on the plate before this take-off.
        let mut t = e.rested_from.max(0.0);
        while t < e.takeoff && t < t_end {
            let z = (t * TAU).sin();
            self.rows.push([t, z, z]);
            t += 1.0 / ROWS_PER_CYCLE as f64;
        }
        let g = 1.0 / self.params.gamma;
        let v0 = f.takeoff_theta.cos() + f.launch_speed;
        let z0 = f.takeoff_theta.sin();
        let n = ((f.tau / TAU) * ROWS_PER_CYCLE as f64).ceil().max(2.0) as usize;
        for k in 0..=n {
            let s = f.tau * k as f64 / n as f64;
            let t = e.takeoff + s / TAU;
            if t < 0.0 || t > t_end {
                continue;
            }
            self.rows.push([
                t,
                z0 + v0 * s - 0.5 * g * s * s,
                (f.takeoff_theta + s).sin(),
            ]);
        }
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let mut files = Vec::new();
        if let Some(p) = &self.csv {
            let path = sink.dir.join(p);
            let mut csv = Csv::new(&["time_cycles", "ball_z", "plate_z"]);
            self.rows.iter().for_each(|r| csv.push(r));
            csv.write(
                &path,
                &sink.provenance("ball and plate heights in units of A"),
            )?;
            files.push(path);
        }
        let fig = orbit_figure(self.params, &self.rows);
        for p in self.figures.iter().flatten() {
            let path = sink.dir.join(p);
            fig.save(&path)?;
            files.push(path);
        }
        Ok(files)
    }
}

#[cfg(test)]
mod tests {
    use super::super::run::trajectory;
    use super::*;
    use crate::ball::Tolerances;

    #[test]
    fn the_ball_rides_the_plate_at_rest_and_flies_above_it() {
        // Γ = 4.2, e = 0: two flights and a rest on the plate every two cycles,
        // the rest about 5% of the time.
        let params = BallParams {
            gamma: 4.2,
            restitution: 0.0,
        };
        let rows = trajectory(params, Tolerances::default(), 200, 6).unwrap();
        // The record starts where the transient ends, within its first cycle.
        assert!(rows.len() > 4 * ROWS_PER_CYCLE, "{} rows", rows.len());
        assert!(
            rows.windows(2).all(|w| w[0][0] <= w[1][0] + 1e-12),
            "time goes back"
        );
        assert!(rows.iter().all(|r| (0.0..=6.0).contains(&r[0])));
        // Above the plate (to round-off), and on it at rest: about 5% of 6
        // cycles of 200 rows, and the take-offs.
        assert!(rows.iter().all(|r| r[1] >= r[2] - 1e-9));
        let resting = rows.iter().filter(|r| r[1] == r[2]).count();
        assert!((30..150).contains(&resting), "{resting} rows at rest");
    }
}
