//! A compact reference bundle of a finished EDMD run: what the validations read
//! and what a reader looks at, a few MB at most, without the raw state.
//!
//! `shaken edmd bundle RUN_DIR --to DEST` writes into `DEST`:
//! - `scene.toml`: the scene as run;
//! - `provenance.json`: version, commit, the command that makes the run, the
//!   cycles, wall time, collisions and collisions per second (summed over the
//!   run's segments as their `run*.json` record them), and for a run started
//!   from another's state (`--initial`) that run and cycle (`initial`);
//! - `summary.json`: the pattern summary of [`super::metrics`] with the drive,
//!   the depth, the dispersion law's `λ/h`, and the layer's take-offs per cycle
//!   over the same window (from the flight records) and the period they give;
//! - `metrics.csv` and `metrics.png`: the metrics of every field over time;
//! - `spectrum.csv` and `spectrum.png`: the radial spectrum averaged over the
//!   summary's window at its phase;
//! - `pattern.png`: the last field at that phase, and its pattern component;
//! - `snapshot.npz`: the final particles, float32 `positions (N × 3)` and
//!   `diameters (N)`, with float64 `time`, `plate_z` and `cycle`.

use super::figures::{last_field_maps, metrics_figure, spectrum_figure};
use super::metrics::{FieldMetrics, Summary, summarize};
use super::pattern::{HeightFields, HeightSpectrum};
use super::run_dir::SCENE_FILE;
use super::run_dir::segments;
use super::scene::EdmdScene;
use crate::output::npy::{NpyArray, NpyData, write_npz};
use crate::output::{Csv, Provenance, Table, write_atomic};
use crate::scene::SceneFile;
use crate::shallow::analysis::law_lambda_over_h;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Cycles, wall time and collisions of a run, summed over its segments.
#[derive(Debug, Clone, Serialize)]
pub struct RunCost {
    /// Cycles run.
    pub cycles: u64,
    /// Wall seconds, summed over segments.
    pub wall_seconds: f64,
    /// Collisions, summed over segments.
    pub collisions: u64,
    /// Collisions per wall second.
    pub collisions_per_second: f64,
    /// The scene file the run was started from, as its first segment records it.
    pub scene: String,
    /// The run and cycle whose state it started from (`--initial`), as its
    /// first segment records it; `None` for a fresh layer.
    pub initial: Option<serde_json::Value>,
}

/// Reads the `run*.json` records of a run directory.
pub fn run_cost(dir: &Path) -> Result<RunCost, BoxError> {
    let parts = segments(dir, "run", "json")?;
    if parts.is_empty() {
        return Err(format!("{}: no run.json (not a run directory?)", dir.display()).into());
    }
    let (mut wall, mut coll, mut last) = (0.0, 0u64, 0u64);
    let mut scene = String::new();
    let mut initial = None;
    for (_, path) in &parts {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let num = |k: &str| {
            v.get(k)
                .and_then(serde_json::Value::as_f64)
                .ok_or_else(|| format!("{}: no number `{k}`", path.display()))
        };
        if scene.is_empty() {
            scene = v
                .get("scene")
                .and_then(serde_json::Value::as_str)
                .unwrap_or_default()
                .to_string();
            initial = v.get("initial").cloned();
        }
        wall += num("wall_seconds")?;
        coll += num("collisions")? as u64;
        last = last.max(num("next_cycle")? as u64);
    }
    Ok(RunCost {
        cycles: last,
        wall_seconds: wall,
        collisions: coll,
        collisions_per_second: coll as f64 / wall,
        scene,
        initial,
    })
}

/// What a bundle's `summary.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BundleSummary {
    /// Γ.
    pub gamma: f64,
    /// f*.
    pub f_star: f64,
    /// Depth at rest, h/σ.
    pub depth: f64,
    /// Box sides, σ.
    pub box_size: [f64; 2],
    /// Particles.
    pub particles: usize,
    /// Measured `λ/h`.
    pub lambda_over_h: f64,
    /// The box's resolution of `λ/h` (half a shell either side).
    pub lambda_over_h_range: [f64; 2],
    /// `1 + 1.1 f*^-1.32`.
    pub law_lambda_over_h: f64,
    /// Layer take-offs per cycle over the summary's window (from the flight
    /// records; `None` if the run recorded no flights there).
    pub flights_per_cycle: Option<f64>,
    /// The layer's period in cycles, `1 / flights_per_cycle` rounded (the
    /// motion of the layer as a whole; a flat layer has no pattern period).
    pub layer_period: Option<u32>,
    /// The pattern summary.
    pub pattern: Summary,
}

/// Take-offs per cycle from cycle `from` on: the take-offs after the first over
/// the cycles they span.
fn flights_per_cycle(dir: &Path, from: f64) -> Result<Option<f64>, BoxError> {
    let mut takeoffs = Vec::new();
    for (start, path) in segments(dir, "flight", "csv")? {
        let t = Table::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let (Some(c), Some(p)) = (t.column("takeoff_cycle"), t.column("takeoff_phase")) else {
            return Err(format!("{}: no take-off columns", path.display()).into());
        };
        // A later segment replaces what an earlier one recorded from its start.
        takeoffs.retain(|&x: &f64| x < start as f64);
        takeoffs.extend(t.rows.iter().map(|r| r[c] + r[p]));
    }
    takeoffs.retain(|&x| x >= from);
    Ok(match takeoffs[..] {
        [first, .., last] if last > first => Some((takeoffs.len() - 1) as f64 / (last - first)),
        _ => None,
    })
}

fn metrics_table(all: &[FieldMetrics]) -> Csv {
    let mut csv = Csv::new(&[
        "cycle",
        "phase",
        "rms",
        "k",
        "peak_over_mean",
        "Q2",
        "Q4",
        "Q6",
    ]);
    for m in all {
        csv.push(&[
            m.cycle,
            m.phase,
            m.rms,
            m.k,
            m.peak_over_mean,
            m.q[0],
            m.q[1],
            m.q[2],
        ]);
    }
    csv
}

/// Writes the bundle of the run in `dir` to `dest` (module docs); `commit`
/// names the source the binary was built from, `from_cycle` the start of the
/// summary's window; `tables_only` leaves out the figures and the snapshot (for
/// sweeps of many runs). Returns the summary and the files written.
pub fn bundle(
    dir: &Path,
    dest: &Path,
    commit: Option<&str>,
    from_cycle: Option<f64>,
    tables_only: bool,
) -> Result<(BundleSummary, RunCost, Vec<PathBuf>), BoxError> {
    let scene_path = dir.join(SCENE_FILE);
    let file = SceneFile::read(&scene_path)?;
    let sc = EdmdScene::from_file(&file)?;
    let fields = HeightFields::read_run(dir)?;
    let (summary, all) = summarize(&fields, from_cycle)?;
    let cost = run_cost(dir)?;
    let state = sc.saved_state(dir)?;
    std::fs::create_dir_all(dest).map_err(|e| format!("{}: {e}", dest.display()))?;
    let mut files = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), BoxError> {
        let p = dest.join(name);
        write_atomic(&p, bytes)?;
        files.push(p);
        Ok(())
    };
    put(SCENE_FILE, sc.text.as_bytes())?;
    let (gamma, f_star) = sc.drive();
    let h = sc.depth;
    let d = summary.dominant;
    let rate = flights_per_cycle(dir, summary.from_cycle)?;
    let out = BundleSummary {
        gamma,
        f_star,
        depth: h,
        box_size: sc.config.size,
        particles: sc.particles,
        lambda_over_h: d.lambda / h,
        lambda_over_h_range: [d.lambda_range[0] / h, d.lambda_range[1] / h],
        law_lambda_over_h: law_lambda_over_h(f_star),
        flights_per_cycle: rate,
        layer_period: rate.filter(|r| *r > 0.0).map(|r| (1.0 / r).round() as u32),
        pattern: summary.clone(),
    };
    put(
        "summary.json",
        format!("{:#}\n", serde_json::to_value(&out)?).as_bytes(),
    )?;
    // The scene the run was started from (the copy in the run directory has a
    // path of the machine that ran it).
    let source = cost.scene.clone();
    let from = cost
        .initial
        .as_ref()
        .and_then(|i| i.get("run")?.as_str())
        .map_or(String::new(), |r| format!(" --initial {r}"));
    let mut prov = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "commit": commit,
        "command": format!("shaken edmd run {source}{from} --out RUN_DIR, then shaken edmd bundle RUN_DIR"),
        "seed": sc.seed(),
        "cycles": cost.cycles,
        "state_cycle": state.next_cycle,
        "wall_seconds": cost.wall_seconds,
        "collisions": cost.collisions,
        "collisions_per_second": cost.collisions_per_second,
        "collisions_per_particle_per_cycle":
            cost.collisions as f64 / (sc.particles as f64 * cost.cycles as f64),
    });
    if let Some(i) = &cost.initial {
        prov["initial"] = i.clone();
    }
    put("provenance.json", format!("{prov:#}\n").as_bytes())?;
    let p = Provenance::new(
        "EDMD pattern metrics of every recorded field",
        source.clone(),
    )
    .seed(sc.seed())
    .with("band", format!("{:.4}..{:.4}", d.band[0], d.band[1]));
    put("metrics.csv", metrics_table(&all).render(&p).as_bytes())?;
    let chosen: Vec<usize> = (0..fields.cycle.len())
        .filter(|&s| fields.phase[s] == summary.phase && fields.cycle[s] >= summary.from_cycle)
        .collect();
    let window: Vec<&[f64]> = chosen.iter().map(|&s| fields.field(s)).collect();
    let sp = HeightSpectrum::of_fields(&window, fields.nx, fields.ny, fields.l);
    let spectrum = dest.join("spectrum.csv");
    sp.write(
        &spectrum,
        Provenance::new(
            "EDMD radial height spectrum over the summary's window",
            source,
        )
        .seed(sc.seed())
        .with("phase", summary.phase)
        .with("from_cycle", summary.from_cycle),
    )?;
    files.push(spectrum);
    if tables_only {
        return Ok((out, cost, files));
    }
    let fig = spectrum_figure(
        &sp,
        &d,
        format!(
            "height spectrum, {} fields at phase {:.2}",
            sp.samples, summary.phase
        ),
    );
    let png = dest.join("spectrum.png");
    fig.save(&png)?;
    files.push(png);
    let png = dest.join("metrics.png");
    metrics_figure(&all, &summary).save(&png)?;
    files.push(png);
    let last = *chosen.last().ok_or("no field in the window")?;
    let one = HeightFields::from_parts(
        fields.nx,
        fields.ny,
        fields.l,
        fields.field(last).to_vec(),
        vec![fields.cycle[last]],
        vec![fields.phase[last]],
    );
    let [raw, part] = last_field_maps(&one, d.band);
    for (name, map) in [("height.png", raw), ("pattern.png", part)] {
        let p = dest.join(name);
        map.save(&p)?;
        files.push(p);
    }
    let pos: Vec<f32> = state
        .positions
        .iter()
        .flatten()
        .map(|&x| x as f32)
        .collect();
    let dia: Vec<f32> = state.diameters.iter().map(|&x| x as f32).collect();
    let n = dia.len();
    let snap = dest.join("snapshot.npz");
    write_npz(
        &snap,
        &[
            NpyArray {
                name: "positions",
                shape: &[n, 3],
                data: NpyData::F32(&pos),
            },
            NpyArray {
                name: "diameters",
                shape: &[n],
                data: NpyData::F32(&dia),
            },
            NpyArray {
                name: "time",
                shape: &[],
                data: NpyData::F64(&[state.time]),
            },
            NpyArray {
                name: "plate_z",
                shape: &[],
                data: NpyData::F64(&[state.plate_z]),
            },
            NpyArray {
                name: "cycle",
                shape: &[],
                data: NpyData::F64(&[state.next_cycle as f64]),
            },
        ],
    )?;
    files.push(snap);
    Ok((out, cost, files))
}
