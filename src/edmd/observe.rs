//! The observables of an EDMD run, each an [`Observer`] of the engine built
//! only when the scene's `[observe]` table names it.
//!
//! - **Flight.** Each cycle is cut into `bins` phase bins and the plate's impulse
//!   on the layer is summed per bin. A bin is *in contact* when that impulse is at
//!   least 5% of the layer's weight times the bin's duration (the impulse that
//!   would hold the layer up), else *in flight*. The bins are read in order on the
//!   continuous time line, across cycle boundaries, by a detector that is either
//!   on the plate or flying and changes only after a run of at least
//!   `ceil(bins/50)` bins (0.02 cycles) that disagree with it, so a single
//!   near-threshold bin at the edge of a contact does not split or fake a flight.
//!   A **flight** lasts from the start of the flight run that lifts the layer off
//!   (**take-off**) to the start of the contact run that puts it back down
//!   (**landing**); its **flight time** is the difference in cycles, so flights
//!   longer than a cycle (Γ ≳ 4.5) are measured whole. `flight.csv` has one row per flight (take-off
//!   and landing cycle and phase, flight time). A flight needs a contact run
//!   before it: the bins before the run's first contact are not a flight. A flight
//!   still open when a run ends is carried in `state.bin` and completed by the
//!   resumed run, so the rows of a run and its resumes are those of one long run.
//! - **Centre of mass.** Mean centre height minus the plate height.
//! - **Height field.** Per horizontal grid cell, the highest particle top
//!   (`z + R`) above the plate; empty cells hold NaN.
//! - **Profiles.** Volume fraction and granular temperature (`m<|v - ū|²>/3` per
//!   slab) in slabs of height `dz` above the plate, averaged over cycles.
//! - **Collisions.** Pair, plate, wall and lid collisions per phase bin,
//!   summed over cycles.
//! - **Energies.** Kinetic, rotational and potential energy (relative to the
//!   plate) at phase 0 of each cycle.
//! - **Impact speeds.** Histograms of the normal impact speed of pair and
//!   plate collisions (see [`super::impacts`]), one per window of cycles:
//!   windows of `every` cycles, or log-spaced ones ending at the cycles
//!   `round(10^(j/per_decade))`, for a layer whose rates change on a log
//!   scale. `impacts.csv` has a row per window and bin (the last bin, up to
//!   `inf`, holds the impacts at `max` or faster), `impact_means.csv` a row per
//!   window: counts, exact `⟨u⟩`, `⟨u²⟩` and the dissipative count per kind.
//!   A window still open when a run stops is written as far as it went; a
//!   resumed run starts a new one, so the two files' rows add up to the
//!   windows of one long run.
//! - **Snapshots.** The whole state (positions, velocities, spins, diameters,
//!   plate) at phase 0 every `every` cycles, one NPZ each.

use super::figures::height_map;
use super::impacts::ImpactSpeeds;
use super::rules::Spin;
use super::state::{Phase, Track};
use super::{Engine, Event, EventKind, Vertical};
use crate::drive::phase_of_angle;
use crate::observe::{At, Observer, Sink};
use crate::output::Csv;
use crate::output::npy::{NpyArray, NpyData, write_npz};
use crate::scene::BoxError;
use std::path::PathBuf;

/// What the run shows its observers of each event: the event and its phase
/// in the drive cycle.
#[derive(Debug, Clone, Copy)]
pub struct PhasedEvent {
    /// The event.
    pub event: Event,
    /// Its phase in the cycle, `[0, 1)`.
    pub phase: f64,
}

/// The observers of an EDMD run of spin type `S`.
pub type EdmdObservers<S> = crate::observe::Observers<Engine<S>, PhasedEvent>;

/// Writes `csv` to `stem.csv` under `sink`, saying that it holds `what`.
fn put(sink: &Sink<'_>, stem: &str, csv: &Csv, what: &str) -> Result<Vec<PathBuf>, BoxError> {
    let path = sink.path(stem, "csv");
    csv.write(&path, &sink.provenance(what))?;
    Ok(vec![path])
}

/// The phase bin of `phase` among `bins`.
fn bin_of(phase: f64, bins: usize) -> usize {
    ((phase * bins as f64) as usize).min(bins - 1)
}

/// Flight detection from the plate impulse on the continuous time line.
pub struct FlightObs {
    bins: usize,
    period: f64,
    impulse: Vec<f64>,
    /// The detector's state, carried across checkpoints in `state.bin`.
    pub(super) track: Track,
    rows: Csv,
    flights: u64,
    flight_sum: f64,
}

impl FlightObs {
    /// A detector of `bins` bins per cycle of `period`, resuming from `track`.
    pub(super) fn new(bins: usize, period: f64, track: Track) -> Self {
        FlightObs {
            bins,
            period,
            impulse: vec![0.0; bins],
            track,
            rows: Csv::new(&[
                "takeoff_cycle",
                "takeoff_phase",
                "landing_cycle",
                "landing_phase",
                "flight_cycles",
            ]),
            flights: 0,
            flight_sum: 0.0,
        }
    }

    /// Number of flights completed in this run and their mean flight time (cycles).
    fn means(&self) -> (u64, f64) {
        (self.flights, self.flight_sum / self.flights.max(1) as f64)
    }

    /// Bins a run must last to change the detector's phase.
    fn min_run(&self) -> u64 {
        (self.bins as u64).div_ceil(FLIGHT_MIN_RUN_DIV)
    }

    /// Read the bins of `cycle` in order, recording each flight that lands in it.
    fn scan(&mut self, cycle: u64, weight_per_bin: f64) {
        let nb = self.bins as u64;
        let m = self.min_run();
        for k in 0..nb {
            let contact = self.impulse[k as usize] >= 0.05 * weight_per_bin;
            let t = &mut self.track;
            let agrees = match t.phase {
                Phase::Unknown => !contact,
                Phase::Contact => contact,
                Phase::Flying { .. } => !contact,
            };
            if agrees {
                t.count = 0;
                continue;
            }
            if t.count == 0 {
                (t.cycle, t.bin) = (cycle, k);
            }
            t.count += 1;
            if t.count < m {
                continue;
            }
            t.phase = match t.phase {
                Phase::Unknown => Phase::Contact,
                Phase::Contact => Phase::Flying {
                    cycle: t.cycle,
                    bin: t.bin,
                },
                Phase::Flying { cycle: c0, bin: k0 } => {
                    let ft = ((t.cycle * nb + t.bin) - (c0 * nb + k0)) as f64 / nb as f64;
                    self.rows.push(&[
                        c0 as f64,
                        k0 as f64 / nb as f64,
                        t.cycle as f64,
                        t.bin as f64 / nb as f64,
                        ft,
                    ]);
                    self.flights += 1;
                    self.flight_sum += ft;
                    Phase::Contact
                }
            };
            t.count = 0;
        }
    }
}

/// A contact or flight run must last `bins / FLIGHT_MIN_RUN_DIV` bins (rounded
/// up), 0.02 cycles, to count.
const FLIGHT_MIN_RUN_DIV: u64 = 50;

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for FlightObs {
    /// The cycle's bins are read at its end.
    fn moments(&self, _: u64) -> Vec<f64> {
        vec![1.0]
    }

    fn sample(&mut self, eng: &Engine<S>, at: At) -> Result<(), BoxError> {
        let mass: f64 = (0..eng.len()).map(|i| eng.mass(i)).sum();
        let weight_per_bin = mass * eng.config().gravity * self.period / self.bins as f64;
        self.scan(at.interval, weight_per_bin);
        self.impulse.iter_mut().for_each(|x| *x = 0.0);
        Ok(())
    }

    fn wants_events(&self) -> bool {
        true
    }

    fn event(&mut self, e: &PhasedEvent) {
        if e.event.kind == EventKind::Plate {
            self.impulse[bin_of(e.phase, self.bins)] += e.event.outcome.map_or(0.0, |o| o.jn);
        }
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        put(
            sink,
            "flight",
            &self.rows,
            "EDMD layer flights on the continuous time line (contact: plate impulse per bin >= 5% of weight; runs of >= 0.02 cycles)",
        )
    }

    fn report(&self) -> Vec<String> {
        let (n, ft) = self.means();
        vec![format!(
            "{n} flights landed in these cycles, mean flight time {ft:.4} cycles"
        )]
    }
}

/// The centre of mass's height above the plate at `bins` phases per cycle.
pub struct ComObs {
    bins: usize,
    rows: Csv,
}

impl ComObs {
    /// Samples at `bins` phases per cycle.
    pub(super) fn new(bins: usize) -> Self {
        ComObs {
            bins,
            rows: Csv::new(&["cycle", "phase", "com_height", "plate_z"]),
        }
    }
}

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for ComObs {
    fn moments(&self, _: u64) -> Vec<f64> {
        (0..self.bins)
            .map(|k| k as f64 / self.bins as f64)
            .collect()
    }

    fn sample(&mut self, eng: &Engine<S>, at: At) -> Result<(), BoxError> {
        let t = eng.time();
        let (zp, _) = eng.plate_at(t);
        let mut m = 0.0;
        let mut mz = 0.0;
        for i in 0..eng.len() {
            let (r, _, _) = eng.state_at(i, t);
            m += eng.mass(i);
            mz += eng.mass(i) * r[2];
        }
        self.rows.push(&[
            at.interval as f64,
            at.moment as f64 / self.bins as f64,
            mz / m - zp,
            zp,
        ]);
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        put(
            sink,
            "com",
            &self.rows,
            "EDMD centre-of-mass height above the plate against phase",
        )
    }
}

/// Kinetic, rotational and potential energy at phase 0.
pub struct EnergiesObs {
    rows: Csv,
}

impl EnergiesObs {
    /// An empty record.
    pub(super) fn new() -> Self {
        EnergiesObs {
            rows: Csv::new(&["cycle", "kinetic", "rotational", "potential_above_plate"]),
        }
    }
}

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for EnergiesObs {
    fn moments(&self, _: u64) -> Vec<f64> {
        vec![0.0]
    }

    fn sample(&mut self, eng: &Engine<S>, at: At) -> Result<(), BoxError> {
        let (zp, _) = eng.plate_at(eng.time());
        let pot = eng.potential_energy()
            - zp * eng.config().gravity * (0..eng.len()).map(|i| eng.mass(i)).sum::<f64>();
        self.rows.push(&[
            at.interval as f64,
            eng.kinetic_energy(),
            eng.rotational_energy(),
            pot,
        ]);
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        put(
            sink,
            "energies",
            &self.rows,
            "EDMD energies at phase 0 (potential relative to the plate)",
        )
    }
}

/// Collisions per phase bin, by kind: pair, plate, wall, lid.
pub struct CollisionsObs {
    counts: Vec<[u64; 4]>,
}

impl CollisionsObs {
    /// `bins` phase bins per cycle.
    pub(super) fn new(bins: usize) -> Self {
        CollisionsObs {
            counts: vec![[0u64; 4]; bins],
        }
    }
}

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for CollisionsObs {
    fn wants_events(&self) -> bool {
        true
    }

    fn event(&mut self, e: &PhasedEvent) {
        let kind = match e.event.kind {
            EventKind::Pair => 0,
            EventKind::Plate => 1,
            EventKind::Wall { .. } => 2,
            EventKind::Lid => 3,
            _ => return,
        };
        let bins = self.counts.len();
        self.counts[bin_of(e.phase, bins)][kind] += 1;
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let bins = self.counts.len();
        let mut csv = Csv::new(&["phase", "pair", "plate", "wall", "lid"]);
        for (k, c) in self.counts.iter().enumerate() {
            csv.push(&[
                (k as f64 + 0.5) / bins as f64,
                c[0] as f64,
                c[1] as f64,
                c[2] as f64,
                c[3] as f64,
            ]);
        }
        put(
            sink,
            "collisions",
            &csv,
            "EDMD collisions per phase bin (bin centres), summed over cycles",
        )
    }
}

/// How the impact-speed histograms cut the run into windows of cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImpactWindows {
    /// Windows of this many cycles, ending at its multiples.
    Every(u64),
    /// Log-spaced windows ending at the cycles `round(10^(j/k))`, `k` per decade.
    PerDecade(u32),
}

impl ImpactWindows {
    /// Whether a window ends where cycle `c` begins (`c ≥ 1`).
    fn ends_at(self, c: u64) -> bool {
        match self {
            ImpactWindows::Every(n) => c.is_multiple_of(n),
            ImpactWindows::PerDecade(k) => {
                let edge = |j: i64| (10f64.powf(j as f64 / k as f64)).round() as u64;
                let j = (k as f64 * (c as f64).log10()).round() as i64;
                (j - 1..=j + 1).any(|j| j >= 0 && edge(j) == c)
            }
        }
    }
}

/// Normal impact speeds of pair and plate collisions, a histogram per window.
pub struct ImpactsObs {
    windows: ImpactWindows,
    period: f64,
    open: ImpactSpeeds,
    /// The open window's first cycle and the cycle after the last one done.
    from: u64,
    done: u64,
    closed: Vec<(u64, u64, ImpactSpeeds)>,
}

impl ImpactsObs {
    /// `bins` bins on `[0, max)` per kind, windows as `windows`, for a run of
    /// drive period `period` starting at cycle `start`.
    pub(super) fn new(
        bins: usize,
        max: f64,
        windows: ImpactWindows,
        period: f64,
        start: u64,
    ) -> Self {
        ImpactsObs {
            windows,
            period,
            open: ImpactSpeeds::new(bins, max),
            from: start,
            done: start,
            closed: Vec::new(),
        }
    }

    /// The closed windows and the open one if it has any cycles.
    fn all(&self) -> impl Iterator<Item = (u64, u64, &ImpactSpeeds)> {
        let open = (self.done > self.from).then_some((self.from, self.done, &self.open));
        self.closed.iter().map(|(a, b, s)| (*a, *b, s)).chain(open)
    }
}

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for ImpactsObs {
    /// Each cycle's end, where a window may close.
    fn moments(&self, _: u64) -> Vec<f64> {
        vec![1.0]
    }

    fn sample(&mut self, _: &Engine<S>, at: At) -> Result<(), BoxError> {
        self.done = at.interval + 1;
        if self.windows.ends_at(self.done) {
            let full = self.open.clone();
            self.open.clear();
            self.closed.push((self.from, self.done, full));
            self.from = self.done;
        }
        Ok(())
    }

    fn wants_events(&self) -> bool {
        true
    }

    fn event(&mut self, e: &PhasedEvent) {
        self.open.record(&e.event);
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let mut hist = Csv::new(&[
            "cycle_from",
            "cycle_to",
            "speed_lo",
            "speed_hi",
            "pair",
            "plate",
        ]);
        let mut means = Csv::new(&[
            "cycle_from",
            "cycle_to",
            "time_from",
            "time_to",
            "pair",
            "pair_mean_speed",
            "pair_mean_square_speed",
            "pair_dissipative",
            "plate",
            "plate_mean_speed",
            "plate_mean_square_speed",
            "plate_dissipative",
        ]);
        for (a, b, s) in self.all() {
            let (c0, c1) = (a as f64, b as f64);
            let w = s.pair.width();
            let bins = s.pair.counts().iter().zip(s.plate.counts()).enumerate();
            for (k, (&p, &q)) in bins {
                hist.push(&[c0, c1, k as f64 * w, (k + 1) as f64 * w, p as f64, q as f64]);
            }
            let top = s.pair.counts().len() as f64 * w;
            hist.push(&[
                c0,
                c1,
                top,
                f64::INFINITY,
                s.pair.overflow() as f64,
                s.plate.overflow() as f64,
            ]);
            let kind = |h: &super::impacts::SpeedHistogram| {
                [
                    h.count() as f64,
                    h.mean(),
                    h.mean_square(),
                    h.dissipative() as f64,
                ]
            };
            let mut row = vec![c0, c1, c0 * self.period, c1 * self.period];
            row.extend(kind(&s.pair));
            row.extend(kind(&s.plate));
            means.push(&row);
        }
        let mut files = put(
            sink,
            "impacts",
            &hist,
            "EDMD normal impact speeds (sqrt(g sigma)) of pair and plate collisions per window of cycles: counts per bin",
        )?;
        files.extend(put(
            sink,
            "impact_means",
            &means,
            "EDMD normal impact speeds per window of cycles: counts, mean and mean square speed, dissipative impacts",
        )?);
        Ok(files)
    }

    fn report(&self) -> Vec<String> {
        let Some((a, b, s)) = self.all().last() else {
            return Vec::new();
        };
        vec![format!(
            "impact speeds, cycles {a}..{b}: {} pair impacts, <u> = {:.4e}, T = <u^2>/4 = {:.4e}; {} plate impacts, <u> = {:.4e}, T = <u^2>/2 = {:.4e}",
            s.pair.count(),
            s.pair.mean(),
            s.pair.temperature(EventKind::Pair),
            s.plate.count(),
            s.plate.mean(),
            s.plate.temperature(EventKind::Plate),
        )]
    }
}

/// Sums over one height slab: `[Σ volume, Σ m, Σ m vz, Σ m v², count]`.
type Slab = [f64; 5];

/// Volume fraction and temperature in slabs above the plate, at chosen phases.
pub struct ProfilesObs {
    phases: Vec<f64>,
    dz: f64,
    slabs: Vec<Vec<Slab>>,
    particles: usize,
    area: f64,
}

impl ProfilesObs {
    /// Slabs of height `dz` up to `height`, at `phases`, of a layer of
    /// `particles` on a plate of `area`.
    pub(super) fn new(phases: Vec<f64>, dz: f64, height: f64, particles: usize, area: f64) -> Self {
        let nz = (height / dz).ceil() as usize;
        ProfilesObs {
            slabs: vec![vec![[0.0; 5]; nz]; phases.len()],
            phases,
            dz,
            particles,
            area,
        }
    }
}

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for ProfilesObs {
    fn moments(&self, _: u64) -> Vec<f64> {
        self.phases.clone()
    }

    fn sample(&mut self, eng: &Engine<S>, at: At) -> Result<(), BoxError> {
        let t = eng.time();
        let (zp, _) = eng.plate_at(t);
        let bins = &mut self.slabs[at.moment];
        let nz = bins.len();
        for i in 0..eng.len() {
            let (r, v, _) = eng.state_at(i, t);
            let h = r[2] - zp;
            let b = ((h / self.dz).floor().max(0.0) as usize).min(nz - 1);
            let d = eng.diameter(i);
            bins[b][0] += std::f64::consts::PI * d * d * d / 6.0;
            bins[b][1] += eng.mass(i);
            bins[b][2] += eng.mass(i) * v[2];
            bins[b][3] += eng.mass(i) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            bins[b][4] += 1.0;
        }
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let mut csv = Csv::new(&["phase", "height", "volume_fraction", "temperature", "count"]);
        for (k, bins) in self.slabs.iter().enumerate() {
            let samples = bins.iter().map(|b| b[4]).sum::<f64>() / self.particles as f64;
            for (b, s) in bins.iter().enumerate() {
                if s[4] == 0.0 {
                    continue;
                }
                // T = <m|v - ū|²>/3 with ū = (0, 0, mean vz) by the symmetry of
                // the box: Σ m|v - ū|² = Σ m v² - (Σ m vz)²/Σ m.
                let temp = (s[3] - s[2] * s[2] / s[1]) / (3.0 * s[4]);
                csv.push(&[
                    self.phases[k],
                    (b as f64 + 0.5) * self.dz,
                    s[0] / (samples * self.dz * self.area),
                    temp,
                    s[4] / samples,
                ]);
            }
        }
        put(
            sink,
            "profiles",
            &csv,
            "EDMD volume fraction and temperature against height above the plate",
        )
    }
}

/// The top surface's height above the plate per grid cell, at chosen phases.
pub struct FieldObs {
    phases: Vec<f64>,
    nx: usize,
    ny: usize,
    cell: [f64; 2],
    data: Vec<f64>,
    cycles: Vec<f64>,
    at_phase: Vec<f64>,
}

impl FieldObs {
    /// Cells of about `cell` σ over a box of `size`, at `phases`.
    pub(super) fn new(phases: Vec<f64>, cell: f64, size: [f64; 2]) -> Self {
        let nx = (size[0] / cell).floor().max(1.0) as usize;
        let ny = (size[1] / cell).floor().max(1.0) as usize;
        FieldObs {
            phases,
            nx,
            ny,
            cell: [size[0] / nx as f64, size[1] / ny as f64],
            data: Vec::new(),
            cycles: Vec::new(),
            at_phase: Vec::new(),
        }
    }

    /// The last recorded field at `phase` as a PNG map of the height relative to
    /// its mean (`None` if the run recorded none at that phase).
    fn picture(&self, sink: &Sink<'_>, phase: f64) -> Result<Option<PathBuf>, BoxError> {
        let cells = self.nx * self.ny;
        let Some(last) = self.at_phase.iter().rposition(|&q| q == phase) else {
            return Ok(None);
        };
        let field = &self.data[last * cells..(last + 1) * cells];
        let path = sink
            .dir
            .join(format!("height_field{}-phase{phase:.2}.png", sink.suffix));
        let title = format!(
            "top surface - its mean, cycle {}, phase {phase:.2}",
            self.cycles[last]
        );
        let l = [self.cell[0] * self.nx as f64, self.cell[1] * self.ny as f64];
        height_map(field, (self.nx, self.ny), l, title).save(&path)?;
        Ok(Some(path))
    }
}

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for FieldObs {
    fn moments(&self, _: u64) -> Vec<f64> {
        self.phases.clone()
    }

    fn sample(&mut self, eng: &Engine<S>, at: At) -> Result<(), BoxError> {
        let t = eng.time();
        let (zp, _) = eng.plate_at(t);
        let mut grid = vec![f64::NAN; self.nx * self.ny];
        for i in 0..eng.len() {
            let (r, _, _) = eng.state_at(i, t);
            let ix = ((r[0] / self.cell[0]).floor().max(0.0) as usize).min(self.nx - 1);
            let iy = ((r[1] / self.cell[1]).floor().max(0.0) as usize).min(self.ny - 1);
            let top = r[2] + 0.5 * eng.diameter(i) - zp;
            let g = &mut grid[iy * self.nx + ix];
            if g.is_nan() || top > *g {
                *g = top;
            }
        }
        self.data.extend_from_slice(&grid);
        self.cycles.push(at.interval as f64);
        self.at_phase.push(self.phases[at.moment]);
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let path = sink.path("height_field", "npz");
        let k = self.cycles.len();
        write_npz(
            &path,
            &[
                NpyArray {
                    name: "height",
                    shape: &[k, self.ny, self.nx],
                    data: NpyData::F64(&self.data),
                },
                NpyArray {
                    name: "cycle",
                    shape: &[k],
                    data: NpyData::F64(&self.cycles),
                },
                NpyArray {
                    name: "phase",
                    shape: &[k],
                    data: NpyData::F64(&self.at_phase),
                },
                NpyArray {
                    name: "cell",
                    shape: &[2],
                    data: NpyData::F64(&self.cell),
                },
            ],
        )?;
        let mut files = vec![path];
        for &phase in &self.phases {
            files.extend(self.picture(sink, phase)?);
        }
        Ok(files)
    }
}

/// The whole state at phase 0 every `every` cycles, one NPZ each, written
/// when taken.
pub struct SnapshotsObs {
    every: u64,
    dir: PathBuf,
    written: Vec<PathBuf>,
}

impl SnapshotsObs {
    /// Every `every` cycles, into `dir`.
    pub(super) fn new(every: u64, dir: PathBuf) -> Self {
        SnapshotsObs {
            every,
            dir,
            written: Vec::new(),
        }
    }
}

impl<S: Spin> Observer<Engine<S>, PhasedEvent> for SnapshotsObs {
    fn moments(&self, cycle: u64) -> Vec<f64> {
        if cycle.is_multiple_of(self.every) {
            vec![0.0]
        } else {
            Vec::new()
        }
    }

    fn sample(&mut self, eng: &Engine<S>, at: At) -> Result<(), BoxError> {
        let t = eng.time();
        let n = eng.len();
        // Particles in their original order (the engine renumbers slots).
        let mut pos = vec![0.0; 3 * n];
        let mut vel = vec![0.0; 3 * n];
        let mut ang = vec![0.0; 3 * n];
        let mut dia = vec![0.0; n];
        for i in 0..n {
            let k = eng.id(i);
            let (r, v, w) = eng.state_at(i, t);
            pos[3 * k..3 * k + 3].copy_from_slice(&r);
            vel[3 * k..3 * k + 3].copy_from_slice(&v);
            ang[3 * k..3 * k + 3].copy_from_slice(&w);
            dia[k] = eng.diameter(i);
        }
        let (zp, vp) = eng.plate_at(t);
        let omega = match eng.config().vertical {
            Vertical::Plate { omega, .. } => omega,
            Vertical::Periodic { .. } => 0.0,
        };
        let scalars = [t, phase_of_angle(omega * t), zp, vp];
        let path = self.dir.join(format!("snapshot-{:06}.npz", at.interval));
        let rows = [n, 3];
        let vector = |name, data| NpyArray {
            name,
            shape: &rows,
            data: NpyData::F64(data),
        };
        let scalar = |name, k: usize| NpyArray {
            name,
            shape: &[],
            data: NpyData::F64(&scalars[k..k + 1]),
        };
        write_npz(
            &path,
            &[
                vector("positions", &pos),
                vector("velocities", &vel),
                vector("angular_velocities", &ang),
                NpyArray {
                    name: "diameters",
                    shape: &[n],
                    data: NpyData::F64(&dia),
                },
                scalar("time", 0),
                scalar("phase", 1),
                scalar("plate_z", 2),
                scalar("plate_vz", 3),
            ],
        )?;
        self.written.push(path);
        Ok(())
    }

    fn write(&self, _: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        Ok(self.written.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::{FlightObs, ImpactWindows, Phase, Track};

    #[test]
    fn impact_windows_end_at_multiples_or_log_spaced_cycles() {
        let ends = |w: ImpactWindows| (1..=120).filter(|&c| w.ends_at(c)).collect::<Vec<u64>>();
        assert_eq!(ends(ImpactWindows::Every(40)), [40, 80, 120]);
        assert_eq!(ends(ImpactWindows::PerDecade(1)), [1, 10, 100]);
        // round(10^(j/5)): 1, 1.58, 2.51, 3.98, 6.31, 10, 15.8, 25.1, 39.8, 63.1, 100.
        assert_eq!(
            ends(ImpactWindows::PerDecade(5)),
            [1, 2, 3, 4, 6, 10, 16, 25, 40, 63, 100]
        );
        // Edges that round to the same cycle are one edge.
        assert_eq!(
            ends(ImpactWindows::PerDecade(20)),
            [
                1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 14, 16, 18, 20, 22, 25, 28, 32, 35, 40, 45,
                50, 56, 63, 71, 79, 89, 100, 112
            ]
        );
    }

    /// A detector with `bins` bins per cycle fed one cycle of contact flags.
    fn detector(bins: usize) -> FlightObs {
        FlightObs::new(bins, 1.0, Track::START)
    }

    fn feed(f: &mut FlightObs, cycle: u64, contact: impl Fn(usize) -> bool) {
        for k in 0..f.bins {
            f.impulse[k] = if contact(k) { 1.0 } else { 0.0 };
        }
        f.scan(cycle, 10.0);
    }

    #[test]
    fn flights_longer_than_a_cycle_are_measured_whole() {
        // 100 bins (runs of 2 bins count). Contact in bins 0..10 of cycle 0, then
        // flight until bin 40 of cycle 1: one flight of 1.30 cycles. Contact to
        // bin 60, flight to bin 90 of cycle 1: 0.30 cycles.
        let mut f = detector(100);
        feed(&mut f, 0, |k| k < 10);
        assert_eq!(f.flights, 0);
        assert_eq!(f.track.phase, Phase::Flying { cycle: 0, bin: 10 });
        feed(&mut f, 1, |k| (40..60).contains(&k) || k >= 90);
        assert_eq!(f.flights, 2);
        assert!((f.flight_sum - 1.6).abs() < 1e-12, "{}", f.flight_sum);
        assert_eq!(f.track.phase, Phase::Contact);
    }

    #[test]
    fn single_bin_flicker_neither_splits_nor_fakes_a_flight() {
        // A lone contact bin in flight and a lone flight bin in contact change
        // nothing; bins before the first contact run are not a flight.
        let mut f = detector(100);
        feed(&mut f, 0, |k| {
            ((5..30).contains(&k) && k != 20) || k == 50 || k >= 70
        });
        assert_eq!(f.flights, 1);
        assert!((f.flight_sum - 0.40).abs() < 1e-12, "{}", f.flight_sum);
        // A state written and read back is the same state.
        let t = Track::from_bytes(&f.track.to_bytes()).expect("round trip");
        assert_eq!(t, f.track);
    }
}
