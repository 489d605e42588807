//! The EDMD layer against the completely inelastic ball.
//!
//! The bundled reference (`models/reference/edmd-ball/`) holds, for each Γ in
//! [`GAMMAS`], the flights of a layer in a box that suppresses patterns
//! (10σ × 10σ, h = 5σ, periodic, f* = 0.4, frictional, Bizon's restitution law),
//! measured on the continuous time line as defined in [`crate::edmd::scene`]
//! (a flight runs from the start of a run of phase bins whose plate impulse is
//! below 5% of the layer's weight to the start of the next run of bins above it,
//! runs shorter than 0.02 cycles ignored, across cycle boundaries), with the
//! scene that made it and its provenance.
//!
//! The ball (Mehta & Luck 1990) is run to its attractor from rest with
//! [`find_attractor`] at the same Γ. A periodic attractor of period `P` cycles has
//! `p` flights per period; the comparison sorts the ball's `p` flights by flight
//! time, sorts the layer's flights (those taking off at cycle [`TRANSIENT`] or
//! later) by flight time too, splits them into `p` groups of equal count, and
//! compares group `k` with the ball's `k`-th shortest flight: mean take-off phase
//! (circular mean) and mean flight time, with the layer's standard deviations. It
//! also compares the flights per cycle (`p/P` for the ball; for the layer, its
//! take-offs after the first over the time they span), which tells whether
//! the layer follows the same orbit at all. An aperiodic ball is compared as one
//! group, averaged over the flights sampled. A real layer is not a point: it
//! dilates, takes off later than the ball and lands over a spread of phases, so
//! the table reports both agreement and disagreement, it does not assert one.

use crate::analysis::stats::mean_sd;
use crate::ball::orbit::SearchOptions;
use crate::ball::{Attractor, BallParams, Tolerances, find_attractor};
use crate::edmd::scene::EdmdScene;
use crate::output::{Table, write_atomic};
use crate::scene::SceneFile;
use serde::Serialize;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

/// Γ values of the bundled reference.
pub const GAMMAS: [f64; 7] = [2.0, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0];
/// Cycles dropped at the start of each reference run.
pub const TRANSIENT: usize = 10;
/// Cycles per reference run.
pub const CYCLES: u64 = 50;

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// The reference scene for one Γ.
pub fn reference_scene(gamma: f64) -> String {
    small_box_scene(
        "# Bundled EDMD reference for `shaken validate ball`: a pattern-free box.",
        gamma,
        10.0,
        CYCLES,
        2026,
        None,
    )
}

/// A pattern-free `side × side` box of a 5σ-deep frictional Bizon layer at Γ and
/// f* = 0.4, recording flights: the scene of the bundled reference and of
/// `shaken cost edmd`. `plate_tol`, if given, sets the plate root tolerance.
pub fn small_box_scene(
    header: &str,
    gamma: f64,
    side: f64,
    cycles: u64,
    seed: u64,
    plate_tol: Option<f64>,
) -> String {
    let accuracy = plate_tol.map_or(String::new(), |t| {
        format!("\n[accuracy]\nplate_tol = {t:e}\n")
    });
    format!(
        r#"{header}
model = "edmd"

[drive]
gamma = {gamma:?}
f_star = 0.4

[layer]
box = [{side:?}, {side:?}]
depth = 5.0
sides = "periodic"

[effects]
friction = {{ mu = 0.5, beta0 = 0.35 }}
restitution = {{ e0 = 0.7, law = "bizon" }}
contact_time = {{ tc = 1e-4 }}

[run]
cycles = {cycles}
seed = {seed}
{accuracy}
[observe]
flight = {{ bins = 200 }}
"#
    )
}

/// Directory of the reference run for Γ under `root`.
pub fn reference_dir(root: &Path, gamma: f64) -> PathBuf {
    root.join(format!("gamma-{gamma:.1}"))
}

/// Regenerate the bundled reference under `root` (one directory per Γ with
/// `scene.toml` and `flight.csv`, whose header carries the provenance).
pub fn regenerate(root: &Path, quiet: bool) -> Result<Vec<PathBuf>, BoxError> {
    let mut files = Vec::new();
    for &g in &GAMMAS {
        let dir = reference_dir(root, g);
        let text = reference_scene(g);
        let f = SceneFile::from_text(&dir.join("scene.toml"), text)?;
        let sc = EdmdScene::from_file(&f)?;
        let tmp = std::env::temp_dir().join(format!("shaken-ref-{}-{g}", std::process::id()));
        sc.run_cycles(CYCLES, &tmp, None, quiet)?;
        std::fs::create_dir_all(&dir)?;
        for name in ["scene.toml", "flight.csv"] {
            let bytes = std::fs::read(tmp.join(name))?;
            let to = dir.join(name);
            write_atomic(&to, &bytes)?;
            files.push(to);
        }
        let _ = std::fs::remove_dir_all(&tmp);
    }
    Ok(files)
}

/// One row of the comparison: one of the ball's flights per period at one Γ.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Γ.
    pub gamma: f64,
    /// The ball's period in cycles (0 if its attractor is aperiodic).
    pub ball_period_cycles: u64,
    /// Rank of this flight among the ball's flights per period, by flight time
    /// (1 = shortest), and their number.
    pub rank: usize,
    /// Flights per period of the ball (groups compared at this Γ).
    pub ranks: usize,
    /// Layer flights in this group.
    pub flights: usize,
    /// Layer take-off phase, circular mean over the group.
    pub layer_takeoff: f64,
    /// Its standard deviation.
    pub layer_takeoff_sd: f64,
    /// Ball take-off phase of this flight.
    pub ball_takeoff: f64,
    /// Layer flight time (cycles), mean over the group.
    pub layer_flight: f64,
    /// Its standard deviation.
    pub layer_flight_sd: f64,
    /// Ball flight time (cycles) of this flight.
    pub ball_flight: f64,
    /// Layer flights per cycle after the transient: take-offs after the first
    /// over the cycles from the first take-off to the last.
    pub layer_flights_per_cycle: f64,
    /// Ball flights per cycle on its attractor.
    pub ball_flights_per_cycle: f64,
    /// The checks that failed, in words (empty: PASS); see [`TAKEOFF_LATER`].
    pub failures: Vec<String>,
    /// PASS or FAIL.
    pub pass: bool,
}

/// The layer may take off this much later than the ball (cycles), and
/// [`TAKEOFF_EARLIER`] earlier. A layer is not a point: it dilates in flight and
/// its bottom loses the plate after its centre of mass would, so it leaves later
/// and lands sooner. The seed's MD at Γ = 3 shows how much: take-off near phase
/// 0.15 and a flight of about 0.75 cycles, against the ball's 0.054 and 0.950,
/// that is 0.10 later and 0.20 shorter. The bounds allow twice that in the
/// direction dilation moves them, and a few standard errors the other way.
pub const TAKEOFF_LATER: f64 = 0.20;
/// See [`TAKEOFF_LATER`].
pub const TAKEOFF_EARLIER: f64 = 0.03;
/// The layer's flight may be this much shorter than the ball's (cycles).
pub const FLIGHT_SHORTER: f64 = 0.40;
/// … and this much longer.
pub const FLIGHT_LONGER: f64 = 0.05;
/// Largest difference of flights per cycle that counts as the same orbit.
pub const RATE_TOLERANCE: f64 = 0.05;

/// Share of consecutive flights on alternate sides of the median flight time
/// that shows a period-two orbit of two flights.
pub const ALTERNATION: f64 = 0.8;

/// The checks of one row: the same orbit (flights per cycle, and for two
/// flights per period their alternation, see [`ALTERNATION`]), take-off and
/// flight time within the bounds of [`TAKEOFF_LATER`].
fn verdict(r: &Row, alternation: Option<f64>) -> Vec<String> {
    let mut f = Vec::new();
    let same_rate = (r.layer_flights_per_cycle - r.ball_flights_per_cycle).abs() <= RATE_TOLERANCE;
    if !same_rate {
        f.push(format!(
            "{:.2} flights per cycle, ball {:.2}",
            r.layer_flights_per_cycle, r.ball_flights_per_cycle
        ));
    }
    if let Some(a) = alternation {
        // Two flights per period: in time order, consecutive flights of the
        // layer must fall on alternate sides of its median flight time (a
        // period-one layer's noise does so half of the time).
        let alternates = a >= ALTERNATION;
        if !alternates {
            f.push(format!(
                "{:.0}% of consecutive flights alternate long and short (needed {:.0}%)",
                100.0 * a,
                100.0 * ALTERNATION
            ));
        }
    }
    let dt = (r.layer_takeoff - r.ball_takeoff + 0.5).rem_euclid(1.0) - 0.5;
    if !(-TAKEOFF_EARLIER..=TAKEOFF_LATER).contains(&dt) {
        f.push(format!(
            "take-off {dt:+.3} cycles from the ball's (allowed {:+.2}..{:+.2})",
            -TAKEOFF_EARLIER, TAKEOFF_LATER
        ));
    }
    let df = r.layer_flight - r.ball_flight;
    if !(-FLIGHT_SHORTER..=FLIGHT_LONGER).contains(&df) {
        f.push(format!(
            "flight {df:+.3} cycles from the ball's (allowed {:+.2}..{:+.2})",
            -FLIGHT_SHORTER, FLIGHT_LONGER
        ));
    }
    f
}

/// Circular mean of phases in cycles, in `[0, 1)`, and the standard deviation
/// of the wrapped deviations from it.
fn phase_mean_sd(x: &[f64]) -> (f64, f64) {
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (s, c) = x.iter().fold((0.0, 0.0), |(s, c), &p| {
        (s + (TAU * p).sin(), c + (TAU * p).cos())
    });
    let m = (s.atan2(c) / TAU).rem_euclid(1.0);
    let d: Vec<f64> = x
        .iter()
        .map(|&p| (p - m + 0.5).rem_euclid(1.0) - 0.5)
        .collect();
    let (_, sd) = mean_sd(&d);
    (m, sd)
}

/// The ball's attractor as the comparison sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct BallFlights {
    /// Period in cycles (0 if aperiodic).
    pub period_cycles: u64,
    /// Flights per cycle.
    pub per_cycle: f64,
    /// The flights of one period as (take-off phase, flight time in cycles),
    /// sorted by flight time. An aperiodic attractor gives one entry, the mean
    /// over its sampled flights (and `per_cycle` their number per cycle spanned).
    pub flights: Vec<(f64, f64)>,
}

/// The ball's attractor at Γ, from rest ([`find_attractor`]).
pub fn ball_flights(gamma: f64) -> Result<BallFlights, BoxError> {
    let params = BallParams {
        gamma,
        restitution: 0.0,
    };
    let att = find_attractor(params, Tolerances::default(), SearchOptions::default())?;
    let (period, rate, mut fl): (u64, f64, Vec<(f64, f64)>) = match att {
        Attractor::Periodic(o) => (
            o.period_cycles,
            o.flights.len() as f64 / o.period_cycles as f64,
            o.flights
                .iter()
                .map(|f| (f.takeoff_theta / TAU, f.periods()))
                .collect(),
        ),
        Attractor::Aperiodic(f) => {
            let to: Vec<f64> = f.iter().map(|x| x.takeoff_theta / TAU).collect();
            let ft: Vec<f64> = f.iter().map(|x| x.periods()).collect();
            let at = |c: u64, th: f64| c as f64 + th / TAU;
            let span = match (f.first(), f.last()) {
                (Some(a), Some(b)) => {
                    at(b.landing_cycle, b.landing_theta) - at(a.takeoff_cycle, a.takeoff_theta)
                }
                _ => f64::NAN,
            };
            (
                0,
                f.len() as f64 / span,
                vec![(phase_mean_sd(&to).0, mean_sd(&ft).0)],
            )
        }
    };
    fl.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok(BallFlights {
        period_cycles: period,
        per_cycle: rate,
        flights: fl,
    })
}

/// The reference's `flight.csv` files, compiled into the binary so that
/// `shaken validate ball` works from any directory. Same order as [`GAMMAS`].
const BUNDLED: [(f64, &str); 7] = [
    (
        2.0,
        include_str!("../../models/reference/edmd-ball/gamma-2.0/flight.csv"),
    ),
    (
        3.0,
        include_str!("../../models/reference/edmd-ball/gamma-3.0/flight.csv"),
    ),
    (
        3.5,
        include_str!("../../models/reference/edmd-ball/gamma-3.5/flight.csv"),
    ),
    (
        4.0,
        include_str!("../../models/reference/edmd-ball/gamma-4.0/flight.csv"),
    ),
    (
        4.5,
        include_str!("../../models/reference/edmd-ball/gamma-4.5/flight.csv"),
    ),
    (
        5.0,
        include_str!("../../models/reference/edmd-ball/gamma-5.0/flight.csv"),
    ),
    (
        6.0,
        include_str!("../../models/reference/edmd-ball/gamma-6.0/flight.csv"),
    ),
];

/// Compare a reference with the ball: the one under `root`, or with `None` the
/// bundled one.
pub fn compare(root: Option<&Path>) -> Result<Vec<Row>, BoxError> {
    let mut rows = Vec::new();
    for (i, &g) in GAMMAS.iter().enumerate() {
        let (path, t) = match root {
            Some(root) => {
                let path = reference_dir(root, g).join("flight.csv");
                let t = Table::read(&path)?;
                (path, t)
            }
            None => {
                let text = BUNDLED[i].1;
                let path = reference_dir(Path::new("(bundled) models/reference/edmd-ball"), g)
                    .join("flight.csv");
                let t = Table::parse(text, &path.display().to_string())?;
                (path, t)
            }
        };
        let col = |name: &str| {
            t.column(name)
                .ok_or_else(|| format!("{}: no column `{name}`", path.display()))
        };
        let (cc, ct, cf) = (
            col("takeoff_cycle")?,
            col("takeoff_phase")?,
            col("flight_cycles")?,
        );
        // (take-off phase, flight time, take-off time in cycles)
        let mut layer: Vec<(f64, f64, f64)> = t
            .rows
            .iter()
            .filter(|r| r[cc] >= TRANSIENT as f64)
            .map(|r| (r[ct], r[cf], r[cc] + r[ct]))
            .collect();
        layer.sort_by(|a, b| a.1.total_cmp(&b.1));
        let BallFlights {
            period_cycles: period,
            per_cycle: ball_rate,
            flights: ball,
        } = ball_flights(g)?;
        let p = ball.len();
        // Flights per cycle: take-offs after the first, over the time they span.
        let starts: Vec<f64> = layer.iter().map(|x| x.2).collect();
        let (first, last) = starts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let layer_rate = if layer.len() >= 2 {
            (layer.len() as f64 - 1.0) / (last - first)
        } else {
            f64::NAN
        };
        let n = layer.len();
        let alternation = (p == 2 && n >= 3).then(|| {
            let median = layer[n / 2].1;
            let mut by_time = layer.clone();
            by_time.sort_by(|a, b| a.2.total_cmp(&b.2));
            let flips = by_time
                .windows(2)
                .filter(|w| (w[0].1 > median) != (w[1].1 > median))
                .count();
            flips as f64 / (n - 1) as f64
        });
        for (k, &(bt, bf)) in ball.iter().enumerate() {
            let group = &layer[k * n / p..(k + 1) * n / p];
            let to: Vec<f64> = group.iter().map(|x| x.0).collect();
            let ft: Vec<f64> = group.iter().map(|x| x.1).collect();
            let (lt, lts) = phase_mean_sd(&to);
            let (lf, lfs) = mean_sd(&ft);
            rows.push(Row {
                gamma: g,
                ball_period_cycles: period,
                rank: k + 1,
                ranks: p,
                flights: group.len(),
                layer_takeoff: lt,
                layer_takeoff_sd: lts,
                ball_takeoff: bt,
                layer_flight: lf,
                layer_flight_sd: lfs,
                ball_flight: bf,
                layer_flights_per_cycle: layer_rate,
                ball_flights_per_cycle: ball_rate,
                failures: Vec::new(),
                pass: false,
            });
            let row = rows.last_mut().expect("just pushed");
            row.failures = verdict(row, alternation);
            row.pass = row.failures.is_empty();
        }
    }
    Ok(rows)
}

/// Γ values of the layer's period-doubling sweep: 3.50, 3.55, …, 4.30.
pub fn doubling_gammas() -> Vec<f64> {
    (0..=16).map(|j| 3.5 + 0.05 * j as f64).collect()
}

/// The layer's period-doubling order parameter at one Γ.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DoublingPoint {
    /// Γ.
    pub gamma: f64,
    /// Flights after the transient.
    pub flights: usize,
    /// `|mean of even − mean of odd|` of the flight times in time order, cycles:
    /// the gap between the two flights of a period-two orbit, near zero (noise)
    /// for a period-one orbit.
    pub gap: f64,
    /// Its standard error, from the spread of each parity's flight times.
    pub gap_err: f64,
}

/// The gap of [`DoublingPoint`] from flight times in time order.
fn doubling_point(gamma: f64, flights: &[f64]) -> DoublingPoint {
    let even: Vec<f64> = flights.iter().step_by(2).copied().collect();
    let odd: Vec<f64> = flights.iter().skip(1).step_by(2).copied().collect();
    let ((me, se), (mo, so)) = (mean_sd(&even), mean_sd(&odd));
    DoublingPoint {
        gamma,
        flights: flights.len(),
        gap: (me - mo).abs(),
        gap_err: (se * se / even.len() as f64 + so * so / odd.len() as f64).sqrt(),
    }
}

/// Runs the sweep of [`doubling_gammas`] (the reference box of
/// [`reference_scene`]) and writes `doubling.csv` under `root`.
pub fn regenerate_doubling(root: &Path, quiet: bool) -> Result<PathBuf, BoxError> {
    let mut csv = crate::output::Csv::new(&["gamma", "flights", "gap", "gap_err"]);
    for g in doubling_gammas() {
        let f = SceneFile::from_text(Path::new("doubling.toml"), reference_scene(g))?;
        let sc = EdmdScene::from_file(&f)?;
        let tmp = std::env::temp_dir().join(format!("shaken-pd-{}-{g:.2}", std::process::id()));
        sc.run_cycles(CYCLES, &tmp, None, quiet)?;
        let t = Table::read(&tmp.join("flight.csv"))?;
        let (cc, cf) = (
            t.column("takeoff_cycle").ok_or("no takeoff_cycle")?,
            t.column("flight_cycles").ok_or("no flight_cycles")?,
        );
        let flights: Vec<f64> = t
            .rows
            .iter()
            .filter(|r| r[cc] >= TRANSIENT as f64)
            .map(|r| r[cf])
            .collect();
        let p = doubling_point(g, &flights);
        csv.push(&[p.gamma, p.flights as f64, p.gap, p.gap_err]);
        let _ = std::fs::remove_dir_all(&tmp);
    }
    std::fs::create_dir_all(root)?;
    let path = root.join("doubling.csv");
    let prov = crate::output::Provenance::new(
        "EDMD layer's period-doubling sweep: gap between consecutive flights (even minus odd)",
        "shaken validate ball --regenerate",
    )
    .with(
        "scene",
        "reference_scene(gamma): 10x10 box, h = 5, f* = 0.4",
    )
    .with("cycles", CYCLES)
    .with("transient", TRANSIENT);
    csv.write(&path, &prov)?;
    Ok(path)
}

/// The layer's period-doubling Γ read off the sweep, beside the ball's.
#[derive(Debug, Clone, Serialize)]
pub struct Doubling {
    /// The sweep.
    pub points: Vec<DoublingPoint>,
    /// `Γ_pd` where `gap² = a (Γ − Γ_pd)` fitted to the points whose gap is at
    /// least [`DOUBLING_GAP`] vanishes (a supercritical doubling's square-root law).
    pub gamma_pd: f64,
    /// Its standard error from the fit.
    pub gamma_pd_err: f64,
    /// The largest Γ of the sweep with a gap below [`DOUBLING_GAP`].
    pub last_single: f64,
    /// The ball's period doubling, `sqrt(4 + π²)`.
    pub ball_gamma_pd: f64,
}

/// Gap (cycles) above which a point counts as period two in the fit.
pub const DOUBLING_GAP: f64 = 0.05;

/// The bundled sweep (`models/reference/edmd-ball/doubling.csv`).
const BUNDLED_DOUBLING: &str = include_str!("../../models/reference/edmd-ball/doubling.csv");

/// The period-doubling sweep under `root`, or with `None` the bundled one.
pub fn doubling_of(root: Option<&Path>) -> Result<Doubling, BoxError> {
    match root {
        Some(root) => {
            let path = root.join("doubling.csv");
            let text =
                std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            doubling(&text, &path.display().to_string())
        }
        None => doubling(
            BUNDLED_DOUBLING,
            "(bundled) models/reference/edmd-ball/doubling.csv",
        ),
    }
}

/// Reads a sweep as [`regenerate_doubling`] writes it and fits `Γ_pd`.
pub fn doubling(text: &str, name: &str) -> Result<Doubling, BoxError> {
    let t = Table::parse(text, name)?;
    let col = |c: &str| {
        t.column(c)
            .ok_or_else(|| format!("{name}: no column `{c}`"))
    };
    let (cg, cn, cp, ce) = (col("gamma")?, col("flights")?, col("gap")?, col("gap_err")?);
    let points: Vec<DoublingPoint> = t
        .rows
        .iter()
        .map(|r| DoublingPoint {
            gamma: r[cg],
            flights: r[cn] as usize,
            gap: r[cp],
            gap_err: r[ce],
        })
        .collect();
    let above: Vec<&DoublingPoint> = points.iter().filter(|p| p.gap >= DOUBLING_GAP).collect();
    let last_single = points
        .iter()
        .filter(|p| p.gap < DOUBLING_GAP)
        .map(|p| p.gamma)
        .fold(f64::NAN, f64::max);
    if above.len() < 3 {
        return Err(format!(
            "{name}: {} points with a gap of {DOUBLING_GAP} cycles or more; the fit needs 3",
            above.len()
        )
        .into());
    }
    // Least squares of y = gap² against x = Γ: y = a x + b, Γ_pd = −b/a.
    let n = above.len() as f64;
    let (sx, sy) = above
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p.gamma, y + p.gap * p.gap));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = above.iter().map(|p| (p.gamma - mx).powi(2)).sum();
    let sxy: f64 = above
        .iter()
        .map(|p| (p.gamma - mx) * (p.gap * p.gap - my))
        .sum();
    let a = sxy / sxx;
    let b = my - a * mx;
    let resid: f64 = above
        .iter()
        .map(|p| (p.gap * p.gap - a * p.gamma - b).powi(2))
        .sum::<f64>()
        / (n - 2.0);
    // Γ_pd = mx − my/a; its variance from those of my and a (independent).
    let var_a = resid / sxx;
    let var_my = resid / n;
    let gamma_pd = mx - my / a;
    let err = (var_my / (a * a) + (my * my / a.powi(4)) * var_a).sqrt();
    Ok(Doubling {
        points,
        gamma_pd,
        gamma_pd_err: err,
        last_single,
        ball_gamma_pd: (4.0 + std::f64::consts::PI.powi(2)).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_scenes_are_what_the_generator_writes() {
        let text = include_str!("../../models/reference/edmd-ball/gamma-2.0/scene.toml");
        assert_eq!(reference_scene(2.0), text);
    }

    #[test]
    fn a_square_root_gap_gives_its_doubling_gamma_back() {
        let mut csv = crate::output::Csv::new(&["gamma", "flights", "gap", "gap_err"]);
        for g in doubling_gammas() {
            let gap = if g > 3.8 {
                (0.4 * (g - 3.8)).sqrt()
            } else {
                0.01
            };
            csv.push(&[g, 40.0, gap, 0.005]);
        }
        let text = csv.render(&crate::output::Provenance::new("test", "test"));
        let d = doubling(&text, "test").unwrap();
        assert!((d.gamma_pd - 3.8).abs() < 1e-9, "{}", d.gamma_pd);
        assert!(d.gamma_pd_err < 1e-6);
        assert!((d.last_single - 3.8).abs() < 1e-9);
        let alt = doubling_point(4.0, &[1.0, 0.5, 1.02, 0.49, 0.98, 0.51]);
        assert!(
            (alt.gap - 0.5).abs() < 1e-9 && alt.gap_err < 0.02,
            "{alt:?}"
        );
    }

    #[test]
    fn bundled_reference_is_in_the_order_of_gammas() {
        let bundled: Vec<f64> = BUNDLED.iter().map(|b| b.0).collect();
        assert_eq!(bundled, GAMMAS.to_vec());
    }
}
