//! The ball's jobs and its loop.
//!
//! [`drive`] is the loop of a single ball: from rest, a transient of
//! unrecorded flights, then one flight at a time, each shown to the
//! observers ([`super::observe`]) until a flight lands past the cycles asked
//! for. The jobs are what a scene or the command line runs: a bifurcation
//! diagram over Γ ([`BifurcationJob`]), one orbit drawn with its attractor
//! and basins ([`OrbitJob`]), the located transitions ([`TransitionsJob`])
//! and the map of orbit types over (Γ, e) ([`MapJob`]). Each job's `new` is
//! the one way in, for scenes and the command line alike: it validates what
//! the job is given, so a job that exists can run.

use super::basins::{BasinOptions, Coexistence, coexistence, coexistence_table, scan};
use super::bouncing;
use super::figures::{bifurcation_density, bifurcation_figure, count_samples, map_figure};
use super::locate::locate;
use super::map::{MAP_COLUMNS, MapOptions, category, map};
use super::observe::{FlightEvent, TrajectoryObserver};
use super::orbit::{Attractor, MAX_REST_CYCLES, SearchOptions, describe, find_attractor};
use super::params::{BallError, BallParams, check_orbit_cycles, check_restitution, check_root_tol};
use super::sim::{Ball, Outcome, Tolerances};
use super::sweep::{CSV_COLUMNS, CSV_COLUMNS_BASINS, Sample, SweepOptions, stream};
use super::transitions::{Transition, TransitionOptions, refine};
use crate::error::ParamError;
use crate::observe::{Observers, Sink};
use crate::output::{Csv, CsvFile, Progress, Provenance, RowFormatter};
use crate::scene::{BoxError, Job, RunContext, RunReport};
use std::f64::consts::TAU;
use std::path::PathBuf;

/// The files a job writes, each if a path is given; a relative path resolves
/// against the run's output directory. The bifurcation, orbit and map jobs
/// write the CSV and the figures, the transitions job the JSON and the CSV.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Files {
    /// The table.
    pub csv: Option<PathBuf>,
    /// The figure as PNG.
    pub png: Option<PathBuf>,
    /// The figure as SVG.
    pub svg: Option<PathBuf>,
    /// The transitions as JSON.
    pub json: Option<PathBuf>,
}

/// What every job takes beside its own options: the accuracy knobs, where
/// its files' provenance says they come from (`source`: the scene file or
/// the command line) and the files it writes.
#[derive(Debug, Clone, Default)]
pub struct Setup {
    /// The accuracy knobs.
    pub tol: Tolerances,
    /// The scene file or command line.
    pub source: String,
    /// The files.
    pub files: Files,
}

impl Setup {
    /// Checks the root tolerance.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_root_tol(self.tol.root)
    }
}

/// The loop: a ball with `params` starts at rest, flies `transient` flights
/// unrecorded, then flies on one flight at a time, showing each (with the
/// rest before it) to the observers that ask for events, until a flight
/// lands `cycles` cycles or more after the transient. Times in the events
/// are in cycles from the end of the transient.
pub fn drive(
    params: BallParams,
    tol: Tolerances,
    transient: usize,
    cycles: usize,
    observers: &mut Observers<Ball, FlightEvent>,
) -> Result<(), BallError> {
    let mut ball = Ball::new(params, tol)?;
    for _ in 0..transient {
        ball.next_flight()?;
    }
    let (c0, _) = ball.time();
    let to_t = |c: u64, th: f64| (c as f64 - c0 as f64) + th / TAU;
    let t_end = cycles as f64;
    let mut t_done = 0.0f64;
    while t_done < t_end {
        let (c, th) = ball.time();
        let flight = ball.next_flight()?;
        observers.event(&FlightEvent {
            rested_from: to_t(c, th),
            takeoff: to_t(flight.takeoff_cycle, flight.takeoff_theta),
            flight,
        });
        t_done = to_t(flight.landing_cycle, flight.landing_theta);
    }
    Ok(())
}

/// The sampled trajectory over `cycles` cycles after `transient` flights:
/// (time in cycles, ball height, plate height) in units of A, as
/// [`TrajectoryObserver`] records it.
pub fn trajectory(
    params: BallParams,
    tol: Tolerances,
    transient: usize,
    cycles: usize,
) -> Result<Vec<[f64; 3]>, BallError> {
    let mut observers = Observers::default();
    observers.add(Some(Box::new(TrajectoryObserver::new(
        params,
        cycles,
        None,
        [None, None],
    ))));
    drive(params, tol, transient, cycles, &mut observers)?;
    Ok(observers
        .find::<TrajectoryObserver>()
        .map_or_else(Vec::new, |o| o.rows().to_vec()))
}

/// A bifurcation diagram with its transitions marked.
#[derive(Debug, Clone)]
pub struct BifurcationJob {
    sweep: SweepOptions,
    setup: Setup,
}

impl BifurcationJob {
    /// Checks the sweep, then the setup.
    pub fn new(sweep: SweepOptions, setup: Setup) -> Result<Self, ParamError> {
        sweep.validate()?;
        setup.validate()?;
        Ok(Self { sweep, setup })
    }
}

impl Job for BifurcationJob {
    fn summary(&self) -> String {
        format!(
            "ball bifurcation diagram: gamma {}..{} ({} values), e = {}, {} flights recorded after {}",
            self.sweep.gamma_min,
            self.sweep.gamma_max,
            self.sweep.steps,
            self.sweep.restitution,
            self.sweep.impacts,
            self.sweep.transient
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        let f = &self.setup.files;
        crate::scene::given(&[&f.csv, &f.png, &f.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let progress = Progress::new(self.sweep.steps as u64, "bifurcation", ctx.quiet);
        let basins = self.sweep.basins.is_some();
        let mut report = RunReport::default();
        // The samples go to the CSV and the figure's density Γ by Γ; their
        // rows are rendered in parallel with the simulation.
        let mut csv = match &self.setup.files.csv {
            Some(p) => {
                let path = ctx.path(p);
                let prov = Provenance::new(
                    "ball bifurcation diagram: phases in cycles, velocities in units of A*omega",
                    &self.setup.source,
                )
                .with("restitution", self.sweep.restitution)
                .with("transient_flights", self.sweep.transient)
                .with("root_tol", self.setup.tol.root);
                let columns: &[&str] = if basins {
                    &CSV_COLUMNS_BASINS
                } else {
                    &CSV_COLUMNS
                };
                let file = CsvFile::create(&path, columns, &prov)?;
                report.files.push(path);
                Some(file)
            }
            None => None,
        };
        let writing = csv.is_some();
        let rows = |samples: &[Sample]| {
            let mut out = Vec::new();
            if writing {
                let mut format = RowFormatter::default();
                for s in samples {
                    if basins {
                        format.push(&mut out, &s.row_basins());
                    } else {
                        format.push(&mut out, &s.row());
                    }
                }
            }
            out
        };
        let mut density = bifurcation_density(&self.sweep);
        let mut count = 0;
        let (gammas, attractors) = stream(
            &self.sweep,
            self.setup.tol,
            &progress,
            rows,
            |samples, text: Vec<u8>| {
                if let Some(f) = &mut csv {
                    f.append(&text)?;
                }
                count_samples(&mut density, &samples);
                count += samples.len();
                Ok::<(), BoxError>(())
            },
        )?;
        progress.finish();
        if let Some(f) = csv {
            f.finish()?;
        }
        // For e = 0 the same runs classify the attractors, and the transitions
        // between them are refined from there.
        let precision = TransitionOptions::default().precision;
        let transitions = refine(
            &gammas,
            &attractors,
            precision,
            self.setup.tol,
            self.sweep.search(),
        );
        report.lines.push(format!(
            "{count} samples at {} values of gamma",
            self.sweep.steps
        ));
        report.number("samples", count as f64);
        report.number("transitions", transitions.len() as f64);
        let fig = bifurcation_figure(density, &transitions, &self.sweep);
        ctx.save_figure(
            &fig,
            [&self.setup.files.png, &self.setup.files.svg],
            &mut report.files,
        )?;
        for t in &transitions {
            report
                .lines
                .push(format!("  {:<20} gamma = {:.10}", t.kind, t.gamma));
        }
        Ok(report)
    }
}

/// Ball and plate trajectories over a few cycles after the transient, and
/// the attractor (and, if asked for, every attractor of a basin scan).
#[derive(Debug, Clone)]
pub struct OrbitJob {
    params: BallParams,
    cycles: usize,
    basins: Option<BasinOptions>,
    setup: Setup,
}

impl OrbitJob {
    /// Checks the parameters, the cycles drawn, the basin scan (`None`: no
    /// scan), then the setup.
    pub fn new(
        params: BallParams,
        cycles: usize,
        basins: Option<BasinOptions>,
        setup: Setup,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        check_orbit_cycles(cycles)?;
        if let Some(b) = &basins {
            b.validate()?;
        }
        setup.validate()?;
        Ok(Self {
            params,
            cycles,
            basins,
            setup,
        })
    }
}

impl Job for OrbitJob {
    fn summary(&self) -> String {
        format!(
            "ball orbit at gamma = {}, e = {}, {} cycles drawn",
            self.params.gamma, self.params.restitution, self.cycles
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        let f = &self.setup.files;
        crate::scene::given(&[&f.csv, &f.png, &f.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let attractor = find_attractor(self.params, self.setup.tol, SearchOptions::default())?;
        let mut report = RunReport {
            numbers: orbit_numbers(&attractor),
            ..RunReport::default()
        };
        report.lines.push(orbit_summary(&attractor));
        if let Some(b) = &self.basins {
            let found = scan(self.params, self.setup.tol, SearchOptions::default(), b)?;
            report.lines.push(format!(
                "attractors from rest and {} launches (basin fraction: attractor):",
                b.runs() - 1
            ));
            for basin in &found {
                report.lines.push(format!(
                    "  {:.3}: {}",
                    basin.fraction,
                    orbit_summary(&basin.attractor)
                ));
            }
        }
        let f = &self.setup.files;
        if f.csv.is_none() && f.png.is_none() && f.svg.is_none() {
            return Ok(report);
        }
        let mut observers = Observers::default();
        observers.add(Some(Box::new(TrajectoryObserver::new(
            self.params,
            self.cycles,
            f.csv.clone(),
            [f.png.clone(), f.svg.clone()],
        ))));
        drive(
            self.params,
            self.setup.tol,
            SearchOptions::default().transient,
            self.cycles,
            &mut observers,
        )?;
        let provenance = Provenance::new("", &self.setup.source).with("gamma", self.params.gamma);
        report.files = observers.write(&Sink {
            dir: &ctx.out_dir,
            suffix: "",
            provenance: &provenance,
        })?;
        Ok(report)
    }
}

/// An attractor as [`RunReport::numbers`]: whether it is periodic, and if so
/// its period, flights, whether it rests on the plate and its largest
/// multiplier modulus (where defined).
fn orbit_numbers(a: &Attractor) -> Vec<(String, f64)> {
    let mut n = vec![("periodic".to_string(), 0.0)];
    if let Attractor::Periodic(o) = a {
        n[0].1 = 1.0;
        n.push(("period_cycles".into(), o.period_cycles as f64));
        n.push(("flights".into(), o.flights.len() as f64));
        n.push(("rests".into(), f64::from(u8::from(o.rests()))));
        let modulus = o
            .multiplier
            .map(f64::abs)
            .or(o.floquet.map(|m| m[0].norm()));
        n.extend(modulus.map(|m| ("multiplier_modulus".to_string(), m)));
    }
    n
}

/// One line describing an attractor: period, flights, rest and multiplier.
pub fn orbit_summary(a: &Attractor) -> String {
    match a {
        // A bouncing ball that still comes to rest (after a complete
        // chattering) but more than `MAX_REST_CYCLES` apart: chaotic flights
        // between the rests, whose length follows the last bits of Γ.
        Attractor::Aperiodic(f)
            if f.iter()
                .any(|f| matches!(f.outcome, Outcome::Chatter { .. })) =>
        {
            format!(
                "aperiodic: chaotic flights between rests on the plate more than \
                 {MAX_REST_CYCLES} cycles apart (so long a return to rest changes with the \
                 last bits of gamma)"
            )
        }
        Attractor::Aperiodic(f) => format!(
            "no period up to {} flights (chaotic or very long cycle)",
            f.len() / 2 - 1
        ),
        Attractor::Periodic(o) if o.floquet.is_some() => {
            let shown: Vec<String> = o
                .flights
                .iter()
                .take(8)
                .map(|f| format!("{:.6}", f.periods()))
                .collect();
            let more = o.flights.len().saturating_sub(8);
            let more = if more > 0 {
                format!(", … {more} more")
            } else {
                String::new()
            };
            let m = o.floquet.unwrap_or_default();
            format!(
                "{}: {} of [{}{}] drive periods, rest on plate: {}, multipliers: {}, {} (largest modulus {:.6})",
                describe(a),
                flights(o.flights.len()),
                shown.join(", "),
                more,
                if o.rests() {
                    "yes (complete chattering)"
                } else {
                    "no"
                },
                m[0],
                m[1],
                m[0].norm()
            )
        }
        Attractor::Periodic(o) => {
            let times: Vec<String> = o
                .flights
                .iter()
                .map(|f| format!("{:.6}", f.periods()))
                .collect();
            let m = o
                .multiplier
                .map_or("undefined".to_string(), |m| format!("{m:.6}"));
            format!(
                "{}: {} of [{}] drive periods, rest on plate: {}, multiplier: {}",
                describe(a),
                flights(o.flights.len()),
                times.join(", "),
                if o.rests() { "yes" } else { "no" },
                m
            )
        }
    }
}

/// `1 flight`, `2 flights`.
fn flights(n: usize) -> String {
    format!("{n} flight{}", if n == 1 { "" } else { "s" })
}

/// Located transitions written as JSON and/or CSV.
#[derive(Debug, Clone)]
pub struct TransitionsJob {
    opts: TransitionOptions,
    coexistence: bool,
    setup: Setup,
}

/// Located transitions and, if asked for, the coexistence ranges.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TransitionsReport {
    /// The transitions, sorted by Γ.
    pub transitions: Vec<Transition>,
    /// Γ ranges of the grid where two or more attractors were found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coexistence: Option<Vec<Coexistence>>,
}

impl TransitionsReport {
    /// JSON: the array of transitions alone, or with a basin scan an object
    /// `{transitions, coexistence}`.
    pub fn to_json(&self) -> serde_json::Result<String> {
        if self.coexistence.is_some() {
            serde_json::to_string_pretty(self)
        } else {
            serde_json::to_string_pretty(&self.transitions)
        }
    }

    /// The readable table, then the coexistence ranges if scanned.
    pub fn lines(&self) -> Vec<String> {
        let mut lines = transitions_table(&self.transitions);
        if let Some(c) = &self.coexistence {
            lines.extend(coexistence_table(c));
        }
        lines
    }
}

impl TransitionsJob {
    /// Checks the restitution, the range and grid, then the setup;
    /// `coexistence` adds the Γ ranges where attractors coexist (a basin
    /// scan).
    pub fn new(
        opts: TransitionOptions,
        coexistence: bool,
        setup: Setup,
    ) -> Result<Self, ParamError> {
        check_restitution(opts.restitution)?;
        opts.validate()?;
        setup.validate()?;
        Ok(Self {
            opts,
            coexistence,
            setup,
        })
    }

    /// Locates the transitions (and the coexistence ranges if asked for).
    pub fn locate(&self, quiet: bool) -> Result<TransitionsReport, BallError> {
        let progress = Progress::new(self.opts.grid as u64, "transitions", quiet);
        if self.opts.restitution > 0.0 {
            let found = bouncing::locate(&self.opts, self.setup.tol, &progress)?;
            progress.finish();
            return Ok(TransitionsReport {
                coexistence: self
                    .coexistence
                    .then(|| coexistence(&found.gammas, &found.scans)),
                transitions: found.transitions,
            });
        }
        let transitions = locate(&self.opts, self.setup.tol, &progress);
        progress.finish();
        let transitions = transitions?;
        let coexistence = if self.coexistence {
            let progress = Progress::new(self.opts.grid as u64, "basins", quiet);
            let (gammas, scans) = bouncing::scan_grid(&self.opts, self.setup.tol, &progress)?;
            progress.finish();
            Some(coexistence(&gammas, &scans))
        } else {
            None
        };
        Ok(TransitionsReport {
            transitions,
            coexistence,
        })
    }
}

impl Job for TransitionsJob {
    fn summary(&self) -> String {
        format!(
            "ball transitions for gamma in {}..{}{}",
            self.opts.gamma_min,
            self.opts.gamma_max,
            if self.opts.restitution > 0.0 {
                format!(", e = {}", self.opts.restitution)
            } else {
                String::new()
            }
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.setup.files.json, &self.setup.files.csv])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let all = self.locate(ctx.quiet)?;
        let mut report = RunReport::default();
        report.lines.extend(all.lines());
        report.number("transitions", all.transitions.len() as f64);
        if let Some(p) = &self.setup.files.json {
            let path = ctx.path(p);
            crate::output::write_atomic(&path, all.to_json()?.as_bytes())?;
            report.files.push(path);
        }
        let found = all.transitions;
        if let Some(p) = &self.setup.files.csv {
            let path = ctx.path(p);
            let mut csv = Csv::new(&["kind", "gamma", "below", "above"]);
            for t in &found {
                csv.push_fields(&[
                    t.kind.to_string(),
                    format!("{}", t.gamma),
                    t.below.clone(),
                    t.above.clone(),
                ]);
            }
            csv.write(
                &path,
                &Provenance::new(
                    format!("ball transitions (e = {})", self.opts.restitution),
                    &self.setup.source,
                ),
            )?;
            report.files.push(path);
        }
        Ok(report)
    }
}

/// A readable table of transitions.
pub fn transitions_table(found: &[Transition]) -> Vec<String> {
    let mut lines = vec![format!(
        "{:<20} {:>16}  {:<22} {:<22}",
        "kind", "gamma", "below", "above"
    )];
    for t in found {
        lines.push(format!(
            "{:<20} {:>16.10}  {:<22} {:<22}",
            t.kind, t.gamma, t.below, t.above
        ));
    }
    lines
}

/// The map of orbit types over (Γ, e): CSV and figure.
#[derive(Debug, Clone)]
pub struct MapJob {
    opts: MapOptions,
    setup: Setup,
}

impl MapJob {
    /// Checks the grid, then the setup.
    pub fn new(opts: MapOptions, setup: Setup) -> Result<Self, ParamError> {
        opts.validate()?;
        setup.validate()?;
        Ok(Self { opts, setup })
    }
}

impl Job for MapJob {
    fn summary(&self) -> String {
        let o = &self.opts;
        format!(
            "ball orbit-type map: gamma {}..{} ({} values) × e {}..{} ({} values), from rest",
            o.gamma_min, o.gamma_max, o.gamma_steps, o.e_min, o.e_max, o.e_steps
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        let f = &self.setup.files;
        crate::scene::given(&[&f.csv, &f.png, &f.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let total = (self.opts.gamma_steps * self.opts.e_steps) as u64;
        let progress = Progress::new(total, "map", ctx.quiet);
        let cells = map(&self.opts, self.setup.tol, &progress)?;
        progress.finish();
        let mut report = RunReport::default();
        report.number("grid_points", cells.len() as f64);
        report.lines.push(format!(
            "{} grid points; share of the map by category:",
            cells.len()
        ));
        let mut counts: Vec<(usize, String, usize)> = Vec::new();
        for c in &cells {
            let (idx, label) = category(c);
            match counts.iter_mut().find(|(i, _, _)| *i == idx) {
                Some((_, _, n)) => *n += 1,
                None => counts.push((idx, label, 1)),
            }
        }
        counts.sort_by_key(|(i, _, _)| *i);
        for (_, label, n) in counts {
            report.lines.push(format!(
                "  {:<26} {:>5.1}%",
                label,
                100.0 * n as f64 / cells.len() as f64
            ));
        }
        if let Some(p) = &self.setup.files.csv {
            let path = ctx.path(p);
            let mut csv = Csv::new(&MAP_COLUMNS);
            for c in &cells {
                csv.push_fields(&[
                    format!("{}", c.gamma),
                    format!("{}", c.restitution),
                    c.kind.clone(),
                    c.flights.to_string(),
                    c.period_cycles.to_string(),
                    c.rests.to_string(),
                ]);
            }
            let prov = Provenance::new(
                "ball attractor from rest over (gamma, restitution)",
                &self.setup.source,
            )
            .with("root_tol", self.setup.tol.root);
            csv.write(&path, &prov)?;
            report.files.push(path);
        }
        let fig = map_figure(&cells, &self.opts);
        ctx.save_figure(
            &fig,
            [&self.setup.files.png, &self.setup.files.svg],
            &mut report.files,
        )?;
        Ok(report)
    }
}
