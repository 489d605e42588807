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
//! rest = { elastic_below = 0.05 }                # impacts slower than this (√(gσ)) elastic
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
//! impacts = { bins = 100, max = 1.0, every = 10 }  # normal impact speeds per window
//!                              # (or per_decade = 5: log-spaced windows)
//! ```
//!
//! Each observable is described with its observer in [`super::observe`]; the
//! run itself (checkpoints, resumes, the report) is in [`super::run`].

use super::init::layer;
use super::observe::{
    CollisionsObs, ComObs, EdmdObservers, EnergiesObs, FieldObs, FlightObs, ImpactWindows,
    ImpactsObs, PhasedEvent, ProfilesObs, SnapshotsObs,
};
use super::rules::{Friction, Restitution, Spin};
use super::state::Track;
use super::{EdmdConfig, EdmdError, Engine, ParticleInit, Sides, Vertical};
use crate::drive::{Drive, layer_depth, particles_for_depth};
use crate::error::{ParamError, require, require_memory, require_within, short};
use crate::observe::Observer;
use crate::scene::{Job, ModelEntry, SceneError, SceneFile};
use serde::Deserialize;
use std::path::Path;

/// The EDMD entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "edmd",
    about: "event-driven MD of inelastic (rough) hard spheres on a vibrating plate",
    effects: &[
        "friction",
        "restitution",
        "polydispersity",
        "contact_time",
        "rest",
    ],
    example: include_str!("../../models/edmd-ball-check.toml"),
    build,
};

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
    rest: Option<RestSpec>,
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
struct RestSpec {
    elastic_below: f64,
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
    impacts: Option<ImpactsSpec>,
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

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImpactsSpec {
    bins: usize,
    max: f64,
    every: Option<u64>,
    per_decade: Option<u32>,
}

/// Default relative tolerance of the plate root finder.
pub const DEFAULT_PLATE_TOL: f64 = 1e-12;

/// A validated EDMD scene.
#[derive(Debug, Clone)]
pub struct EdmdScene {
    spec: SceneSpec,
    /// Scene text (saved beside the outputs for resuming).
    pub text: String,
    /// Scene file name.
    pub source: String,
    /// Engine configuration.
    pub config: EdmdConfig,
    /// Number of particles.
    pub particles: usize,
    /// Depth at rest, h/σ.
    pub depth: f64,
    /// Drive period in engine time units.
    pub period: f64,
    /// The impact-speed histograms asked for: bins, top speed, windows.
    impacts: Option<(usize, f64, ImpactWindows)>,
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    Ok(Box::new(EdmdScene::from_file(file)?))
}

fn p(file: &SceneFile, e: ParamError) -> SceneError {
    file.param_error(e)
}

/// An effect's value that is off (0) when the effect is absent and otherwise
/// lies in `(0, max]`; the error names the key, its last part, the range and
/// `unit`.
fn positive_up_to(
    file: &SceneFile,
    key: &str,
    value: Option<f64>,
    max: f64,
    unit: &str,
) -> Result<f64, SceneError> {
    let Some(v) = value else { return Ok(0.0) };
    let name = key.rsplit('.').next().unwrap_or(key);
    require(
        key,
        v,
        &format!("0 < {name} ≤ {max} ({unit})"),
        v > 0.0 && v <= max,
    )
    .map_err(|x| p(file, x))?;
    Ok(v)
}

impl EdmdScene {
    /// Parse and validate a scene.
    ///
    /// A 6σ × 6σ layer of rough grains at Γ = 3 for two cycles, its flights
    /// recorded:
    ///
    /// ```
    /// use shaken::edmd::scene::EdmdScene;
    /// use shaken::scene::SceneFile;
    /// use std::path::Path;
    ///
    /// let text = r#"
    /// model = "edmd"
    /// [drive]
    /// gamma = 3.0
    /// f_star = 0.4
    /// [layer]
    /// box = [6.0, 6.0]
    /// depth = 3.0
    /// sides = "periodic"
    /// [effects]
    /// friction = { mu = 0.5, beta0 = 0.35 }
    /// restitution = { e0 = 0.7, law = "bizon" }
    /// contact_time = { tc = 1e-4 }
    /// [run]
    /// cycles = 2
    /// seed = 1
    /// [observe]
    /// flight = { bins = 100 }
    /// "#;
    /// let file = SceneFile::from_text(Path::new("doc.toml"), text.to_string())?;
    /// let scene = EdmdScene::from_file(&file)?;
    /// assert_eq!(scene.particles, 120);
    /// let out = std::env::temp_dir().join(format!("shaken-doc-edmd-{}", std::process::id()));
    /// let report = scene.run_cycles(scene.cycles(), &out, None, true)?;
    /// assert!(out.join("flight.csv").is_file() && out.join("state.bin").is_file());
    /// assert!(report.lines[0].starts_with("120 particles, cycles 0..2"));
    /// # std::fs::remove_dir_all(&out)?;
    /// # Ok::<(), Box<dyn std::error::Error + Send + Sync>>(())
    /// ```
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
        // Checked with the rest of the engine's configuration below.
        let friction = e.friction.as_ref().map(|f| Friction {
            mu: f.mu,
            beta0: f.beta0,
        });
        if let Some(pd) = &e.polydispersity {
            require(
                "effects.polydispersity.width",
                pd.width,
                "0 ≤ width ≤ 0.2",
                (0.0..=0.2).contains(&pd.width),
            )
            .map_err(|x| p(file, x))?;
        }
        let contact_time = positive_up_to(
            file,
            "effects.contact_time.tc",
            e.contact_time.as_ref().map(|c| c.tc),
            0.1,
            "units of sqrt(σ/g)",
        )?;
        let elastic_below = positive_up_to(
            file,
            "effects.rest.elastic_below",
            e.rest.as_ref().map(|r| r.elastic_below),
            1.0,
            "normal impact speed, units of sqrt(gσ)",
        )?;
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
        let impact_windows = match &o.impacts {
            None => None,
            Some(im) => {
                if !(2..=100_000).contains(&im.bins) {
                    return Err(p(
                        file,
                        ParamError::OutOfRange {
                            key: "observe.impacts.bins".into(),
                            value: im.bins.to_string(),
                            allowed: "2 ≤ bins ≤ 100000".into(),
                        },
                    ));
                }
                require(
                    "observe.impacts.max",
                    im.max,
                    "0 < max ≤ 100 (normal impact speed, units of sqrt(gσ))",
                    im.max > 0.0 && im.max <= 100.0,
                )
                .map_err(|x| p(file, x))?;
                let w = match (im.every, im.per_decade) {
                    (Some(n), None) if n >= 1 => ImpactWindows::Every(n),
                    (None, Some(k)) if (1..=100).contains(&k) => ImpactWindows::PerDecade(k),
                    (Some(n), None) => {
                        return Err(p(
                            file,
                            ParamError::OutOfRange {
                                key: "observe.impacts.every".into(),
                                value: n.to_string(),
                                allowed: "≥ 1 (cycles)".into(),
                            },
                        ));
                    }
                    (None, Some(k)) => {
                        return Err(p(
                            file,
                            ParamError::OutOfRange {
                                key: "observe.impacts.per_decade".into(),
                                value: k.to_string(),
                                allowed: "1 ≤ per_decade ≤ 100 (windows per decade of cycles)"
                                    .into(),
                            },
                        ));
                    }
                    _ => {
                        return Err(p(
                            file,
                            ParamError::Inconsistent(
                                "give exactly one of `observe.impacts.every` and \
                                 `observe.impacts.per_decade`"
                                    .into(),
                            ),
                        ));
                    }
                };
                Some((im.bins, im.max, w))
            }
        };
        let config = EdmdConfig {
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
            elastic_below,
        };
        config.validate().map_err(|x| {
            p(
                file,
                match x {
                    EdmdError::Param {
                        key,
                        value,
                        allowed,
                    } => ParamError::OutOfRange {
                        key,
                        value,
                        allowed,
                    },
                    other => ParamError::Inconsistent(format!("engine configuration: {other}")),
                },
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
        // Impact histograms: two counts per bin per window, and the window's
        // rows when written (about 60 bytes a bin).
        let impacts = impact_windows.map_or(0.0, |(bins, _, w)| {
            let windows = match w {
                ImpactWindows::Every(n) => run.cycles.div_ceil(n) as f64,
                ImpactWindows::PerDecade(k) => k as f64 * (run.cycles as f64).log10() + 2.0,
            };
            windows * (bins as f64 + 1.0) * (16.0 + 60.0)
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
            cells * 20.0 + n as f64 * 220.0 + fields * 8.0 + impacts,
            "lower gamma or raise f_star (the plate amplitude A = gamma/omega^2 sets the grid's height), use a smaller box or fewer particles, or record fewer height fields or impact windows",
        )
        .map_err(|x| p(file, x))?;
        Ok(EdmdScene {
            text: file.text.clone(),
            source: file.file(),
            config,
            particles: n,
            depth,
            period: drive.period_grain_units(depth),
            impacts: impact_windows,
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

    /// The relative width of the diameters' distribution (0: equal spheres).
    pub fn polydispersity(&self) -> f64 {
        self.spec
            .effects
            .polydispersity
            .as_ref()
            .map_or(0.0, |p| p.width)
    }

    /// Initial particles: a square lattice above the plate's highest point with
    /// Maxwellian velocities of temperature 1 (`g σ`).
    pub fn initial_particles(&self) -> Vec<ParticleInit> {
        let poly = self.polydispersity();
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

    /// The observers the scene's `[observe]` table asks for, and no other:
    /// the flight detector resumes from `track`, snapshots go to `out`, the
    /// impact windows start at cycle `start`.
    pub(super) fn observers<S: Spin>(
        &self,
        track: Track,
        out: &Path,
        start: u64,
    ) -> EdmdObservers<S> {
        type Boxed<S> = Box<dyn Observer<Engine<S>, PhasedEvent>>;
        fn boxed<S: Spin, T: Observer<Engine<S>, PhasedEvent>>(o: T) -> Boxed<S> {
            Box::new(o)
        }
        let o = &self.spec.observe;
        let mut obs = EdmdObservers::<S>::default();
        obs.add(
            o.flight
                .as_ref()
                .map(|f| boxed(FlightObs::new(f.bins, self.period, track))),
        );
        obs.add(o.com.as_ref().map(|c| boxed(ComObs::new(c.bins))));
        obs.add(o.energies.then(|| boxed(EnergiesObs::new())));
        obs.add(
            o.collisions
                .as_ref()
                .map(|c| boxed(CollisionsObs::new(c.bins))),
        );
        obs.add(o.profiles.as_ref().map(|pr| {
            boxed(ProfilesObs::new(
                pr.phases.clone(),
                pr.dz,
                4.0 * self.depth + 20.0,
                self.particles,
                self.config.size[0] * self.config.size[1],
            ))
        }));
        obs.add(
            o.height_field
                .as_ref()
                .map(|h| boxed(FieldObs::new(h.phases.clone(), h.cell, self.config.size))),
        );
        obs.add(
            o.snapshots
                .as_ref()
                .map(|sn| boxed(SnapshotsObs::new(sn.every, out.to_path_buf()))),
        );
        obs.add(
            self.impacts
                .map(|(bins, max, w)| boxed(ImpactsObs::new(bins, max, w, self.period, start))),
        );
        obs
    }
}
