//! Scenes and runs of the EDMD model.
//!
//! ```toml
//! model = "edmd"
//!
//! [drive]
//! gamma = 3.0                  # Γ = Aω²/g (0: still plate)
//! f_star = 0.44                # f* = f sqrt(h/g)
//!
//! [layer]
//! box = [100.0, 100.0]         # Lx, Ly in σ
//! depth = 5.42                 # h/σ at rest (or `particles = 60000`)
//! sides = "periodic"           # or "walls"
//! # lid = 53.0                 # stationary lid at this height (σ)
//!
//! [effects]                    # each absent effect is off and costs nothing
//! friction = { mu = 0.5, beta0 = 0.35 }          # Walton's rule, β0 > 0 rough
//! restitution = { e0 = 0.7, law = "bizon" }      # or law = "constant"; absent: e = 1
//! polydispersity = { width = 0.01 }              # diameters uniform in 1 ± width
//! contact_time = { tc = 1e-4 }                   # TC model, bounds rates at rest
//!
//! [run]
//! cycles = 300
//! seed = 7
//!
//! [accuracy]
//! plate_tol = 1e-12            # relative time tolerance of the plate root finder
//!
//! [observe]                    # recorded only when asked
//! flight = { bins = 200 }      # flights: take-off, landing, flight time
//! com = { bins = 50 }          # centre-of-mass height above the plate vs phase
//! collisions = { bins = 100 }  # collisions per phase bin: pair, plate, wall, lid
//! energies = true              # kinetic, rotational, potential at phase 0
//! profiles = { phases = [0.0, 0.5], dz = 0.5 }   # φ(z), T(z) above the plate
//! height_field = { phases = [0.0], cell = 1.0 }  # top surface per grid cell
//! snapshots = { every = 100 }  # NPZ of the full state at phase 0
//! ```
//!
//! # Observables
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

use super::init::layer;
use super::pattern::height_map;
use super::rules::{Friction, Omega, Restitution, Spin};
pub use super::run_dir::SCENE_FILE;
use super::state::{Phase, STATE_FILE, Track, read_state, write_state};
use super::{Config, EdmdError, Engine, EventKind, ParticleInit, Sides, Vertical};
use crate::drive::{Drive, layer_depth, particles_for_depth, phase_of_angle};
use crate::error::{ParamError, require, require_memory, require_within, short};
use crate::output::npy::{NpyArray, NpyData, write_npz};
use crate::output::{Csv, Progress, Provenance, interrupt, write_atomic};
use crate::scene::{Job, ModelEntry, RunContext, RunReport, SceneError, SceneFile};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The EDMD entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "edmd",
    about: "event-driven MD of inelastic (rough) hard spheres on a vibrating plate",
    effects: &["friction", "restitution", "polydispersity", "contact_time"],
    build,
};

type BoxError = Box<dyn std::error::Error + Send + Sync>;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneSpec {
    #[serde(rename = "model")]
    _model: String,
    drive: DriveSpec,
    layer: LayerSpec,
    #[serde(default)]
    effects: EffectsSpec,
    run: RunSpec,
    #[serde(default)]
    accuracy: AccuracySpec,
    #[serde(default)]
    observe: ObserveSpec,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveSpec {
    gamma: f64,
    f_star: f64,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum SidesSpec {
    Periodic,
    Walls,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayerSpec {
    #[serde(rename = "box")]
    size: [f64; 2],
    depth: Option<f64>,
    particles: Option<usize>,
    sides: SidesSpec,
    lid: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsSpec {
    friction: Option<FrictionSpec>,
    restitution: Option<RestitutionSpec>,
    polydispersity: Option<PolySpec>,
    contact_time: Option<ContactSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrictionSpec {
    mu: f64,
    beta0: f64,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum LawSpec {
    Constant,
    Bizon,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RestitutionSpec {
    e0: f64,
    law: LawSpec,
    v0: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolySpec {
    width: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ContactSpec {
    tc: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunSpec {
    cycles: u64,
    seed: u64,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AccuracySpec {
    plate_tol: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObserveSpec {
    flight: Option<BinsSpec>,
    com: Option<BinsSpec>,
    collisions: Option<BinsSpec>,
    #[serde(default)]
    energies: bool,
    profiles: Option<ProfileSpec>,
    height_field: Option<FieldSpec>,
    snapshots: Option<SnapSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct BinsSpec {
    bins: usize,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProfileSpec {
    phases: Vec<f64>,
    dz: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FieldSpec {
    phases: Vec<f64>,
    cell: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SnapSpec {
    every: u64,
}

/// Default relative tolerance of the plate root finder.
pub const DEFAULT_PLATE_TOL: f64 = 1e-12;

/// How a run checkpoints and reports.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Hide the progress bar.
    pub quiet: bool,
    /// Wall time between checkpoints. A checkpoint is taken at the end of the
    /// first cycle after the interval has passed, and at the end of the run:
    /// `state.bin` and every output recorded so far, each written atomically.
    pub checkpoint_every: Duration,
    /// Particles to start a fresh run from instead of the scene's initial
    /// layer (the end of another run, for sweeps that continue in Γ).
    pub initial: Option<Vec<ParticleInit>>,
}

/// Wall time between checkpoints unless told otherwise.
pub const DEFAULT_CHECKPOINT: Duration = Duration::from_secs(300);

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            quiet: false,
            checkpoint_every: DEFAULT_CHECKPOINT,
            initial: None,
        }
    }
}

/// The particles of a saved run state.
#[derive(Debug, Clone)]
pub struct SavedState {
    /// The cycle the state resumes at.
    pub next_cycle: u64,
    /// Engine time of the state.
    pub time: f64,
    /// Plate height then.
    pub plate_z: f64,
    /// Collisions made since the run's start.
    pub collisions: u64,
    /// Centres, in the particles' original order.
    pub positions: Vec<[f64; 3]>,
    /// Velocities, in the same order.
    pub velocities: Vec<[f64; 3]>,
    /// Angular velocities (zero for smooth spheres), in the same order.
    pub spins: Vec<[f64; 3]>,
    /// Diameters, in the same order.
    pub diameters: Vec<f64>,
}

impl SavedState {
    /// The particles as an initial condition for another run.
    pub fn particles(&self) -> Vec<ParticleInit> {
        (0..self.diameters.len())
            .map(|k| ParticleInit {
                r: self.positions[k],
                v: self.velocities[k],
                w: self.spins[k],
                diameter: self.diameters[k],
            })
            .collect()
    }
}

/// A validated EDMD scene.
#[derive(Debug, Clone)]
pub struct EdmdScene {
    spec: SceneSpec,
    /// Scene text (saved beside the outputs for resuming).
    pub text: String,
    /// Scene file name.
    pub source: String,
    /// Engine configuration.
    pub config: Config,
    /// Number of particles.
    pub particles: usize,
    /// Depth at rest, h/σ.
    pub depth: f64,
    /// Drive period in engine time units.
    pub period: f64,
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    Ok(Box::new(EdmdScene::from_file(file)?))
}

fn p(file: &SceneFile, e: ParamError) -> SceneError {
    file.param_error(e)
}

impl EdmdScene {
    /// Parse and validate a scene.
    pub fn from_file(file: &SceneFile) -> Result<Self, SceneError> {
        let spec: SceneSpec = file.parse()?;
        let d = &spec.drive;
        let drive = Drive::new(d.gamma, d.f_star).map_err(|e| p(file, e))?;
        require_within(
            "drive.gamma",
            d.gamma,
            0.0,
            100.0,
            " (plate accelerations of vibrated layers are a few g)",
        )
        .map_err(|e| p(file, e))?;
        require_within(
            "drive.f_star",
            d.f_star,
            0.01,
            10.0,
            " (f* = f sqrt(h/g) of vibrated layers is of order one)",
        )
        .map_err(|e| p(file, e))?;
        let l = &spec.layer;
        for (k, &x) in l.size.iter().enumerate() {
            require(
                &format!("layer.box[{k}]"),
                x,
                "3 ≤ L ≤ 10000 (σ)",
                (3.0..=1e4).contains(&x),
            )
            .map_err(|e| p(file, e))?;
        }
        let (n, depth) = match (l.depth, l.particles) {
            (Some(h), None) => {
                require("layer.depth", h, "0 < h ≤ 1000 (σ)", h > 0.0 && h <= 1e3)
                    .map_err(|e| p(file, e))?;
                (particles_for_depth(h, l.size[0], l.size[1]), h)
            }
            (None, Some(n)) => (n, layer_depth(n, l.size[0], l.size[1])),
            _ => {
                return Err(p(
                    file,
                    ParamError::Inconsistent(
                        "give exactly one of `layer.depth` and `layer.particles`".into(),
                    ),
                ));
            }
        };
        if n == 0 || n > 20_000_000 {
            return Err(p(
                file,
                ParamError::OutOfRange {
                    key: "layer.particles".into(),
                    value: n.to_string(),
                    allowed: "1 ≤ N ≤ 20000000".into(),
                },
            ));
        }
        let omega = drive.omega_grain_units(depth);
        let amplitude = drive.amplitude_grain_units(depth);
        let e = &spec.effects;
        let law = match &e.restitution {
            None => Restitution::Constant(1.0),
            Some(r) => {
                require(
                    "effects.restitution.e0",
                    r.e0,
                    "0 ≤ e0 ≤ 1",
                    (0.0..=1.0).contains(&r.e0),
                )
                .map_err(|x| p(file, x))?;
                match r.law {
                    LawSpec::Constant => {
                        if r.v0.is_some() {
                            return Err(p(
                                file,
                                ParamError::Inconsistent(
                                    "`effects.restitution.v0` belongs to law = \"bizon\"".into(),
                                ),
                            ));
                        }
                        Restitution::Constant(r.e0)
                    }
                    LawSpec::Bizon => {
                        let v0 = r.v0.unwrap_or(1.0);
                        require(
                            "effects.restitution.v0",
                            v0,
                            "v0 > 0 (units of sqrt(gσ))",
                            v0 > 0.0 && v0.is_finite(),
                        )
                        .map_err(|x| p(file, x))?;
                        Restitution::Bizon { e0: r.e0, v0 }
                    }
                }
            }
        };
        if let Restitution::Constant(c) = law {
            if c < 1.0 {
                return Err(p(
                    file,
                    ParamError::OutOfRange {
                        key: "effects.restitution.law".into(),
                        value: format!("\"constant\" with e0 = {c}"),
                        allowed: "law = \"bizon\" for e0 < 1: a constant e < 1 under gravity \
                                  ends in inelastic collapse"
                            .into(),
                    },
                ));
            }
        }
        let friction = match &e.friction {
            None => None,
            Some(f) => {
                require(
                    "effects.friction.mu",
                    f.mu,
                    "0 ≤ μ ≤ 10",
                    (0.0..=10.0).contains(&f.mu),
                )
                .map_err(|x| p(file, x))?;
                require(
                    "effects.friction.beta0",
                    f.beta0,
                    "-1 ≤ β0 ≤ 1 (+1 perfectly rough)",
                    (-1.0..=1.0).contains(&f.beta0),
                )
                .map_err(|x| p(file, x))?;
                Some(Friction {
                    mu: f.mu,
                    beta0: f.beta0,
                })
            }
        };
        if let Some(pd) = &e.polydispersity {
            require(
                "effects.polydispersity.width",
                pd.width,
                "0 ≤ width ≤ 0.2",
                (0.0..=0.2).contains(&pd.width),
            )
            .map_err(|x| p(file, x))?;
        }
        let contact_time = match &e.contact_time {
            None => 0.0,
            Some(c) => {
                require(
                    "effects.contact_time.tc",
                    c.tc,
                    "0 < tc ≤ 0.1 (units of sqrt(σ/g))",
                    c.tc > 0.0 && c.tc <= 0.1,
                )
                .map_err(|x| p(file, x))?;
                c.tc
            }
        };
        let plate_tol = spec.accuracy.plate_tol.unwrap_or(DEFAULT_PLATE_TOL);
        require(
            "accuracy.plate_tol",
            plate_tol,
            "1e-16 ≤ plate_tol ≤ 1e-4",
            (1e-16..=1e-4).contains(&plate_tol),
        )
        .map_err(|x| p(file, x))?;
        if let Some(h) = l.lid {
            let need = amplitude + 2.0 * depth + 2.0;
            require(
                "layer.lid",
                h,
                &format!("lid ≥ A + 2h + 2 = {need:.3} σ"),
                h >= need && h.is_finite(),
            )
            .map_err(|x| p(file, x))?;
        }
        let run = &spec.run;
        if run.cycles == 0 {
            return Err(p(
                file,
                ParamError::OutOfRange {
                    key: "run.cycles".into(),
                    value: "0".into(),
                    allowed: "≥ 1".into(),
                },
            ));
        }
        let o = &spec.observe;
        for (key, b) in [
            ("observe.flight.bins", &o.flight),
            ("observe.com.bins", &o.com),
            ("observe.collisions.bins", &o.collisions),
        ] {
            if let Some(b) = b {
                if !(2..=100_000).contains(&b.bins) {
                    return Err(p(
                        file,
                        ParamError::OutOfRange {
                            key: key.into(),
                            value: b.bins.to_string(),
                            allowed: "2 ≤ bins ≤ 100000".into(),
                        },
                    ));
                }
            }
        }
        let phases_ok = |key: &str, ph: &[f64]| -> Result<(), SceneError> {
            for &x in ph {
                require(key, x, "0 ≤ phase < 1 (cycles)", (0.0..1.0).contains(&x))
                    .map_err(|e| p(file, e))?;
            }
            Ok(())
        };
        if let Some(pr) = &o.profiles {
            phases_ok("observe.profiles.phases", &pr.phases)?;
            require(
                "observe.profiles.dz",
                pr.dz,
                "0.05 ≤ dz ≤ 10",
                (0.05..=10.0).contains(&pr.dz),
            )
            .map_err(|x| p(file, x))?;
        }
        if let Some(hf) = &o.height_field {
            phases_ok("observe.height_field.phases", &hf.phases)?;
            require(
                "observe.height_field.cell",
                hf.cell,
                "0.25 ≤ cell ≤ box",
                hf.cell >= 0.25 && hf.cell <= l.size[0].min(l.size[1]),
            )
            .map_err(|x| p(file, x))?;
        }
        if let Some(s) = &o.snapshots {
            if s.every == 0 {
                return Err(p(
                    file,
                    ParamError::OutOfRange {
                        key: "observe.snapshots.every".into(),
                        value: "0".into(),
                        allowed: "≥ 1 (cycles)".into(),
                    },
                ));
            }
        }
        let config = Config {
            size: l.size,
            sides: match l.sides {
                SidesSpec::Periodic => Sides::Periodic,
                SidesSpec::Walls => Sides::Walls,
            },
            vertical: Vertical::Plate {
                amplitude,
                omega: if amplitude > 0.0 { omega } else { 0.0 },
                lid: l.lid,
                cell_top: 2.0 * depth + 2.0 * amplitude + 4.0,
            },
            gravity: 1.0,
            pair_restitution: law,
            wall_restitution: law,
            friction,
            plate_tol,
            contact_time,
        };
        config.validate().map_err(|x| {
            p(
                file,
                ParamError::Inconsistent(format!("engine configuration: {x}")),
            )
        })?;
        // What the run will hold: the engine's cell grid (cells of at least one
        // diameter up to the lid, or the cell top above the plate's lowest
        // point), its per-particle records (13 MB for 60,000 grains, see
        // `crate::memory`), and every height field the observer keeps.
        let top = l.lid.unwrap_or(2.0 * depth + 2.0 * amplitude + 4.0);
        let cells = l.size[0].floor() * l.size[1].floor() * (top + amplitude).ceil().max(1.0);
        let fields = o.height_field.as_ref().map_or(0.0, |h| {
            let per = (l.size[0] / h.cell).floor().max(1.0) * (l.size[1] / h.cell).floor().max(1.0);
            per * h.phases.len() as f64 * run.cycles as f64
        });
        require_memory(
            &format!(
                "an EDMD run of {n} particles in {cells:.2e} cells ({:.0} sigma high){}",
                top + amplitude,
                if fields > 0.0 {
                    format!(" keeping {} height-field values", short(fields))
                } else {
                    String::new()
                }
            ),
            cells * 20.0 + n as f64 * 220.0 + fields * 8.0,
            "lower gamma or raise f_star (the plate amplitude A = gamma/omega^2 sets the grid's height), use a smaller box or fewer particles, or record fewer height fields",
        )
        .map_err(|x| p(file, x))?;
        Ok(EdmdScene {
            text: file.text.clone(),
            source: file.file(),
            config,
            particles: n,
            depth,
            period: drive.period_grain_units(depth),
            spec,
        })
    }

    /// Cycles the scene asks for.
    pub fn cycles(&self) -> u64 {
        self.spec.run.cycles
    }

    /// The drive `(Γ, f*)`.
    pub fn drive(&self) -> (f64, f64) {
        (self.spec.drive.gamma, self.spec.drive.f_star)
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.spec.run.seed
    }

    /// Initial particles: a square lattice above the plate's highest point with
    /// Maxwellian velocities of temperature 1 (`g σ`).
    pub fn initial_particles(&self) -> Vec<ParticleInit> {
        let poly = self
            .spec
            .effects
            .polydispersity
            .as_ref()
            .map_or(0.0, |p| p.width);
        let a = match self.config.vertical {
            Vertical::Plate { amplitude, .. } => amplitude,
            Vertical::Periodic { .. } => 0.0,
        };
        layer(
            self.particles,
            self.config.size,
            a,
            1.05 * (1.0 + poly),
            poly,
            1.0,
            self.seed(),
        )
    }

    /// Run `cycles` cycles into `out`, fresh or resumed from a `state.bin` in
    /// `resume`, with the default checkpoint interval. Returns the report lines
    /// and files.
    pub fn run_cycles(
        &self,
        cycles: u64,
        out: &Path,
        resume: Option<&Path>,
        quiet: bool,
    ) -> Result<RunReport, BoxError> {
        let opts = RunOptions {
            quiet,
            ..RunOptions::default()
        };
        self.run_with(cycles, out, resume, &opts)
    }

    /// Run `cycles` cycles into `out` as [`EdmdScene::run_cycles`] does, with
    /// the checkpoint interval of `opts`.
    pub fn run_with(
        &self,
        cycles: u64,
        out: &Path,
        resume: Option<&Path>,
        opts: &RunOptions,
    ) -> Result<RunReport, BoxError> {
        if self.config.friction.is_some() {
            self.run_typed::<Omega>(cycles, out, resume, opts)
        } else {
            self.run_typed::<()>(cycles, out, resume, opts)
        }
    }

    /// The particles of the run state in `dir` (a `state.bin` written under
    /// this scene), in their original order.
    pub fn saved_state(&self, dir: &Path) -> Result<SavedState, BoxError> {
        if self.config.friction.is_some() {
            self.saved_typed::<Omega>(dir)
        } else {
            self.saved_typed::<()>(dir)
        }
    }

    /// The engine, next cycle and flight detector of the `state.bin` in `dir`;
    /// errors name the file.
    fn load_state<S: Spin>(&self, dir: &Path) -> Result<(Engine<S>, u64, Track), BoxError> {
        let path = dir.join(STATE_FILE);
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(read_state::<S>(self.config, &bytes).map_err(|e| format!("{}: {e}", path.display()))?)
    }

    fn saved_typed<S: Spin>(&self, dir: &Path) -> Result<SavedState, BoxError> {
        let (eng, next_cycle, _) = self.load_state::<S>(dir)?;
        let n = eng.len();
        let t = eng.time();
        let mut positions = vec![[0.0; 3]; n];
        let mut velocities = vec![[0.0; 3]; n];
        let mut spins = vec![[0.0; 3]; n];
        let mut diameters = vec![0.0; n];
        for i in 0..n {
            let k = eng.id(i);
            (positions[k], velocities[k], spins[k]) = eng.state_at(i, t);
            diameters[k] = eng.diameter(i);
        }
        Ok(SavedState {
            next_cycle,
            time: t,
            plate_z: eng.plate_at(t).0,
            collisions: eng.stats().collisions(),
            positions,
            velocities,
            spins,
            diameters,
        })
    }

    /// Build a fresh engine for the scene.
    pub fn engine<S: Spin>(&self) -> Result<Engine<S>, EdmdError> {
        Engine::<S>::new(self.config, &self.initial_particles(), 0.0)
    }

    fn run_typed<S: Spin>(
        &self,
        cycles: u64,
        out: &Path,
        resume: Option<&Path>,
        opts: &RunOptions,
    ) -> Result<RunReport, BoxError> {
        let (mut eng, start, track) = match resume {
            None => {
                let eng = match &opts.initial {
                    Some(p) if p.len() != self.particles => {
                        return Err(format!(
                            "the initial state has {} particles, the scene {}",
                            p.len(),
                            self.particles
                        )
                        .into());
                    }
                    Some(p) => Engine::<S>::new(self.config, p, 0.0)?,
                    None => self.engine::<S>()?,
                };
                (eng, 0u64, Track::START)
            }
            Some(dir) => self.load_state::<S>(dir)?,
        };
        std::fs::create_dir_all(out)?;
        let mut files = Vec::new();
        if resume.is_none() {
            let f = out.join(SCENE_FILE);
            write_atomic(&f, self.text.as_bytes())?;
            files.push(f);
        }
        let mut obs = Observers::new(self, track);
        let progress = Progress::new(cycles, "edmd cycles", opts.quiet);
        let clock = Instant::now();
        let c0 = eng.stats().collisions();
        let end = start + cycles;
        let suffix = if start == 0 {
            String::new()
        } else {
            format!("-from-{start:06}")
        };
        // Everything this segment has recorded, and the state to go on from, as
        // of the end of `cycle - 1`.
        let save = |obs: &Observers,
                    eng: &Engine<S>,
                    cycle: u64,
                    files: &mut Vec<PathBuf>|
         -> Result<(), BoxError> {
            let wall = clock.elapsed().as_secs_f64();
            let prov = Provenance::new("EDMD run", self.source.clone())
                .seed(self.seed())
                .with("particles", self.particles)
                .with("cycles", format!("{start}..{cycle}"))
                .with("wall_seconds", format!("{wall:.3}"));
            obs.write(out, &suffix, &prov, files)?;
            let log = out.join(format!("run{suffix}.json"));
            let record = serde_json::json!({
                "version": env!("CARGO_PKG_VERSION"),
                "scene": self.source,
                "particles": self.particles,
                "start_cycle": start,
                "next_cycle": cycle,
                "wall_seconds": wall,
                "collisions": eng.stats().collisions() - c0,
                "collisions_total": eng.stats().collisions(),
            });
            write_atomic(&log, format!("{record:#}\n").as_bytes())?;
            files.push(log);
            let state = out.join(STATE_FILE);
            let track = obs.flight.as_ref().map_or(Track::START, |f| f.track);
            write_atomic(&state, &write_state(eng, cycle, track))?;
            files.push(state);
            Ok(())
        };
        let mut saved = Instant::now();
        for c in start..end {
            obs.cycle(self, &mut eng, c, out, &mut files)?;
            progress.inc(1);
            let rate = (eng.stats().collisions() - c0) as f64 / clock.elapsed().as_secs_f64();
            progress.set_message(format!("{rate:.2e} coll/s"));
            let stop = interrupt::requested();
            if c + 1 < end && (stop || saved.elapsed() >= opts.checkpoint_every) {
                save(&obs, &eng, c + 1, &mut files)?;
                saved = Instant::now();
                if stop {
                    progress.finish();
                    return Err(format!(
                        "interrupted: state and outputs written after cycle {} of {end}; \
                         resume with `shaken edmd run --resume {}`",
                        c + 1,
                        out.display()
                    )
                    .into());
                }
            }
        }
        progress.finish();
        let wall = clock.elapsed().as_secs_f64();
        save(&obs, &eng, end, &mut files)?;
        let mut seen = std::collections::HashSet::new();
        files.retain(|f| seen.insert(f.clone()));
        let coll = eng.stats().collisions() - c0;
        let mut lines = vec![
            format!(
                "{} particles, cycles {start}..{end}, {coll} collisions in {wall:.2} s ({:.3e} collisions/s)",
                self.particles,
                coll as f64 / wall
            ),
            format!(
                "{:.1} collisions per particle per cycle; so far {} cell crossings, {} stale events",
                coll as f64 / (self.particles as f64 * cycles as f64),
                eng.stats().cell,
                eng.stats().stale
            ),
        ];
        if let Some(f) = &obs.flight {
            let (n, ft) = f.means();
            lines.push(format!(
                "{n} flights landed in these cycles, mean flight time {ft:.4} cycles"
            ));
        }
        Ok(RunReport { lines, files })
    }
}

impl Job for EdmdScene {
    fn summary(&self) -> String {
        format!(
            "edmd: {} particles in {} × {} σ (h = {:.3} σ), {} cycles of period {:.4} √(σ/g), friction {}, seed {}",
            self.particles,
            self.config.size[0],
            self.config.size[1],
            self.depth,
            self.cycles(),
            self.period,
            if self.config.friction.is_some() {
                "on"
            } else {
                "off"
            },
            self.seed()
        )
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        self.run_cycles(self.cycles(), &ctx.out_dir, None, ctx.quiet)
    }
}

/// Flight detection from the plate impulse on the continuous time line.
struct FlightObs {
    bins: usize,
    impulse: Vec<f64>,
    track: Track,
    rows: Csv,
    flights: u64,
    flight_sum: f64,
}

impl FlightObs {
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

struct Observers {
    flight: Option<FlightObs>,
    com: Option<(usize, Csv)>,
    collisions: Option<(usize, Vec<[u64; 4]>)>,
    energies: Option<Csv>,
    profiles: Option<(Vec<f64>, f64, Vec<Vec<Slab>>)>,
    field: Option<FieldObs>,
    snapshots: Option<u64>,
    particles: usize,
    area: f64,
}

/// Sums over one height slab: `[Σ volume, Σ m, Σ m vz, Σ m v², count]`.
type Slab = [f64; 5];

struct FieldObs {
    phases: Vec<f64>,
    nx: usize,
    ny: usize,
    cell: [f64; 2],
    data: Vec<f64>,
    cycles: Vec<f64>,
    at_phase: Vec<f64>,
}

/// Samples wanted within a cycle: (phase, what).
#[derive(Clone, Copy, PartialEq)]
enum Sample {
    Com(usize),
    Profile(usize),
    Field(usize),
    Energies,
    Snapshot,
}

impl Observers {
    fn new(sc: &EdmdScene, track: Track) -> Self {
        let o = &sc.spec.observe;
        Observers {
            flight: o.flight.as_ref().map(|f| FlightObs {
                bins: f.bins,
                impulse: vec![0.0; f.bins],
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
            }),
            com: o.com.as_ref().map(|c| {
                (
                    c.bins,
                    Csv::new(&["cycle", "phase", "com_height", "plate_z"]),
                )
            }),
            collisions: o
                .collisions
                .as_ref()
                .map(|c| (c.bins, vec![[0u64; 4]; c.bins])),
            energies: o
                .energies
                .then(|| Csv::new(&["cycle", "kinetic", "rotational", "potential_above_plate"])),
            profiles: o.profiles.as_ref().map(|pr| {
                let nz = ((4.0 * sc.depth + 20.0) / pr.dz).ceil() as usize;
                (
                    pr.phases.clone(),
                    pr.dz,
                    vec![vec![[0.0; 5]; nz]; pr.phases.len()],
                )
            }),
            field: o.height_field.as_ref().map(|h| {
                let nx = (sc.config.size[0] / h.cell).floor().max(1.0) as usize;
                let ny = (sc.config.size[1] / h.cell).floor().max(1.0) as usize;
                FieldObs {
                    phases: h.phases.clone(),
                    nx,
                    ny,
                    cell: [sc.config.size[0] / nx as f64, sc.config.size[1] / ny as f64],
                    data: Vec::new(),
                    cycles: Vec::new(),
                    at_phase: Vec::new(),
                }
            }),
            snapshots: o.snapshots.as_ref().map(|s| s.every),
            particles: sc.particles,
            area: sc.config.size[0] * sc.config.size[1],
        }
    }

    fn samples(&self, cycle: u64) -> Vec<(f64, Sample)> {
        let mut s = Vec::new();
        if let Some((bins, _)) = &self.com {
            for k in 0..*bins {
                s.push((k as f64 / *bins as f64, Sample::Com(k)));
            }
        }
        if let Some((ph, _, _)) = &self.profiles {
            for (k, &x) in ph.iter().enumerate() {
                s.push((x, Sample::Profile(k)));
            }
        }
        if let Some(f) = &self.field {
            for (k, &x) in f.phases.iter().enumerate() {
                s.push((x, Sample::Field(k)));
            }
        }
        if self.energies.is_some() {
            s.push((0.0, Sample::Energies));
        }
        if let Some(every) = self.snapshots {
            if cycle.is_multiple_of(every) {
                s.push((0.0, Sample::Snapshot));
            }
        }
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
        s
    }

    fn cycle<S: Spin>(
        &mut self,
        sc: &EdmdScene,
        eng: &mut Engine<S>,
        cycle: u64,
        out: &Path,
        files: &mut Vec<PathBuf>,
    ) -> Result<(), BoxError> {
        let period = sc.period;
        let t0 = cycle as f64 * period;
        let omega = match sc.config.vertical {
            Vertical::Plate { omega, .. } => omega,
            Vertical::Periodic { .. } => 0.0,
        };
        let phase_of = |t: f64| {
            if omega > 0.0 {
                phase_of_angle(omega * t)
            } else {
                ((t - t0) / period).clamp(0.0, 1.0 - f64::EPSILON)
            }
        };
        if let Some(f) = &mut self.flight {
            f.impulse.iter_mut().for_each(|x| *x = 0.0);
        }
        let samples = self.samples(cycle);
        let mut targets: Vec<(f64, Option<Sample>)> = samples
            .iter()
            .map(|&(ph, s)| (t0 + ph * period, Some(s)))
            .collect();
        targets.push((t0 + period, None));
        for (t, sample) in targets {
            {
                let flight = &mut self.flight;
                let coll = &mut self.collisions;
                let need = flight.is_some() || coll.is_some();
                if need {
                    eng.run_until(t, |_, ev| {
                        let ph = phase_of(ev.t);
                        if let Some(f) = flight.as_mut() {
                            if ev.kind == EventKind::Plate {
                                let k = ((ph * f.bins as f64) as usize).min(f.bins - 1);
                                f.impulse[k] += ev.outcome.map_or(0.0, |o| o.jn);
                            }
                        }
                        if let Some((bins, counts)) = coll.as_mut() {
                            let kind = match ev.kind {
                                EventKind::Pair => 0,
                                EventKind::Plate => 1,
                                EventKind::Wall { .. } => 2,
                                EventKind::Lid => 3,
                                _ => return,
                            };
                            let k = ((ph * *bins as f64) as usize).min(*bins - 1);
                            counts[k][kind] += 1;
                        }
                    });
                } else {
                    eng.run_until(t, |_, _| {});
                }
            }
            if let Some(s) = sample {
                self.sample(eng, s, cycle, out, files)?;
            }
        }
        if let Some(f) = &mut self.flight {
            let mass: f64 = (0..eng.len()).map(|i| eng.mass(i)).sum();
            let weight_per_bin = mass * eng.config().gravity * period / f.bins as f64;
            f.scan(cycle, weight_per_bin);
        }
        Ok(())
    }

    fn sample<S: Spin>(
        &mut self,
        eng: &Engine<S>,
        s: Sample,
        cycle: u64,
        out: &Path,
        files: &mut Vec<PathBuf>,
    ) -> Result<(), BoxError> {
        let t = eng.time();
        let (zp, _) = eng.plate_at(t);
        let n = eng.len();
        match s {
            Sample::Com(k) => {
                if let Some((bins, csv)) = &mut self.com {
                    let mut m = 0.0;
                    let mut mz = 0.0;
                    for i in 0..n {
                        let (r, _, _) = eng.state_at(i, t);
                        m += eng.mass(i);
                        mz += eng.mass(i) * r[2];
                    }
                    csv.push(&[cycle as f64, k as f64 / *bins as f64, mz / m - zp, zp]);
                }
            }
            Sample::Energies => {
                if let Some(csv) = &mut self.energies {
                    let pot = eng.potential_energy()
                        - zp * eng.config().gravity * (0..n).map(|i| eng.mass(i)).sum::<f64>();
                    csv.push(&[
                        cycle as f64,
                        eng.kinetic_energy(),
                        eng.rotational_energy(),
                        pot,
                    ]);
                }
            }
            Sample::Profile(k) => {
                if let Some((_, dz, acc)) = &mut self.profiles {
                    let bins = &mut acc[k];
                    let nz = bins.len();
                    for i in 0..n {
                        let (r, v, _) = eng.state_at(i, t);
                        let h = r[2] - zp;
                        let b = ((h / *dz).floor().max(0.0) as usize).min(nz - 1);
                        let d = eng.diameter(i);
                        // [Σ volume, Σ m, Σ m vz, Σ m v², count]
                        bins[b][0] += std::f64::consts::PI * d * d * d / 6.0;
                        bins[b][1] += eng.mass(i);
                        bins[b][2] += eng.mass(i) * v[2];
                        bins[b][3] += eng.mass(i) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                        bins[b][4] += 1.0;
                    }
                }
            }
            Sample::Field(k) => {
                if let Some(f) = &mut self.field {
                    let mut grid = vec![f64::NAN; f.nx * f.ny];
                    for i in 0..n {
                        let (r, _, _) = eng.state_at(i, t);
                        let ix = ((r[0] / f.cell[0]).floor().max(0.0) as usize).min(f.nx - 1);
                        let iy = ((r[1] / f.cell[1]).floor().max(0.0) as usize).min(f.ny - 1);
                        let top = r[2] + 0.5 * eng.diameter(i) - zp;
                        let g = &mut grid[iy * f.nx + ix];
                        if g.is_nan() || top > *g {
                            *g = top;
                        }
                    }
                    f.data.extend_from_slice(&grid);
                    f.cycles.push(cycle as f64);
                    f.at_phase.push(f.phases[k]);
                }
            }
            Sample::Snapshot => {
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
                let path = out.join(format!("snapshot-{cycle:06}.npz"));
                write_npz(
                    &path,
                    &[
                        NpyArray {
                            name: "positions",
                            shape: &[n, 3],
                            data: NpyData::F64(&pos),
                        },
                        NpyArray {
                            name: "velocities",
                            shape: &[n, 3],
                            data: NpyData::F64(&vel),
                        },
                        NpyArray {
                            name: "angular_velocities",
                            shape: &[n, 3],
                            data: NpyData::F64(&ang),
                        },
                        NpyArray {
                            name: "diameters",
                            shape: &[n],
                            data: NpyData::F64(&dia),
                        },
                        NpyArray {
                            name: "time",
                            shape: &[],
                            data: NpyData::F64(&scalars[0..1]),
                        },
                        NpyArray {
                            name: "phase",
                            shape: &[],
                            data: NpyData::F64(&scalars[1..2]),
                        },
                        NpyArray {
                            name: "plate_z",
                            shape: &[],
                            data: NpyData::F64(&scalars[2..3]),
                        },
                        NpyArray {
                            name: "plate_vz",
                            shape: &[],
                            data: NpyData::F64(&scalars[3..4]),
                        },
                    ],
                )?;
                files.push(path);
            }
        }
        Ok(())
    }

    fn write(
        &self,
        out: &Path,
        suffix: &str,
        prov: &Provenance,
        files: &mut Vec<PathBuf>,
    ) -> Result<(), BoxError> {
        let mut put = |name: &str, csv: &Csv, what: &str| -> Result<(), BoxError> {
            let path = out.join(format!("{name}{suffix}.csv"));
            let mut pr = prov.clone();
            pr.what = what.to_string();
            csv.write(&path, &pr)?;
            files.push(path);
            Ok(())
        };
        if let Some(f) = &self.flight {
            put(
                "flight",
                &f.rows,
                "EDMD layer flights on the continuous time line (contact: plate impulse per bin >= 5% of weight; runs of >= 0.02 cycles)",
            )?;
        }
        if let Some((_, csv)) = &self.com {
            put(
                "com",
                csv,
                "EDMD centre-of-mass height above the plate against phase",
            )?;
        }
        if let Some(csv) = &self.energies {
            put(
                "energies",
                csv,
                "EDMD energies at phase 0 (potential relative to the plate)",
            )?;
        }
        if let Some((bins, counts)) = &self.collisions {
            let mut csv = Csv::new(&["phase", "pair", "plate", "wall", "lid"]);
            for (k, c) in counts.iter().enumerate() {
                csv.push(&[
                    (k as f64 + 0.5) / *bins as f64,
                    c[0] as f64,
                    c[1] as f64,
                    c[2] as f64,
                    c[3] as f64,
                ]);
            }
            put(
                "collisions",
                &csv,
                "EDMD collisions per phase bin (bin centres), summed over cycles",
            )?;
        }
        if let Some((phases, dz, acc)) = &self.profiles {
            let mut csv = Csv::new(&["phase", "height", "volume_fraction", "temperature", "count"]);
            for (k, bins) in acc.iter().enumerate() {
                let samples = bins.iter().map(|b| b[4]).sum::<f64>() / self.particles as f64;
                for (b, s) in bins.iter().enumerate() {
                    if s[4] == 0.0 {
                        continue;
                    }
                    // T = <m|v - ū|²>/3 with ū = (0, 0, mean vz) by the symmetry of
                    // the box: Σ m|v - ū|² = Σ m v² - (Σ m vz)²/Σ m.
                    let temp = (s[3] - s[2] * s[2] / s[1]) / (3.0 * s[4]);
                    csv.push(&[
                        phases[k],
                        (b as f64 + 0.5) * dz,
                        s[0] / (samples * dz * self.area),
                        temp,
                        s[4] / samples,
                    ]);
                }
            }
            put(
                "profiles",
                &csv,
                "EDMD volume fraction and temperature against height above the plate",
            )?;
        }
        if let Some(f) = &self.field {
            let path = out.join(format!("height_field{suffix}.npz"));
            let k = f.cycles.len();
            write_npz(
                &path,
                &[
                    NpyArray {
                        name: "height",
                        shape: &[k, f.ny, f.nx],
                        data: NpyData::F64(&f.data),
                    },
                    NpyArray {
                        name: "cycle",
                        shape: &[k],
                        data: NpyData::F64(&f.cycles),
                    },
                    NpyArray {
                        name: "phase",
                        shape: &[k],
                        data: NpyData::F64(&f.at_phase),
                    },
                    NpyArray {
                        name: "cell",
                        shape: &[2],
                        data: NpyData::F64(&f.cell),
                    },
                ],
            )?;
            files.push(path);
            for &phase in &f.phases {
                if let Some(path) = f.picture(out, suffix, phase)? {
                    files.push(path);
                }
            }
        }
        Ok(())
    }
}

impl FieldObs {
    /// The last recorded field at `phase` as a PNG map of the height relative to
    /// its mean (`None` if the run recorded none at that phase).
    fn picture(&self, out: &Path, suffix: &str, phase: f64) -> Result<Option<PathBuf>, BoxError> {
        let cells = self.nx * self.ny;
        let Some(last) = self.at_phase.iter().rposition(|&q| q == phase) else {
            return Ok(None);
        };
        let field = &self.data[last * cells..(last + 1) * cells];
        let path = out.join(format!("height_field{suffix}-phase{phase:.2}.png"));
        let title = format!(
            "top surface - its mean, cycle {}, phase {phase:.2}",
            self.cycles[last]
        );
        height_map(field, self.nx, self.ny, title).save(&path)?;
        Ok(Some(path))
    }
}

#[cfg(test)]
mod tests {
    use super::{Csv, FlightObs, Phase, Track};

    /// A detector with `bins` bins per cycle fed one cycle of contact flags.
    fn detector(bins: usize) -> FlightObs {
        FlightObs {
            bins,
            impulse: vec![0.0; bins],
            track: Track::START,
            rows: Csv::new(&["a", "b", "c", "d", "e"]),
            flights: 0,
            flight_sum: 0.0,
        }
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
