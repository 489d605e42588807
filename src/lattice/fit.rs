//! Fitting measured peak tracks: rows `time,id,x,y` (a peak's position in a frame; ids
//! follow a peak from frame to frame).
//!
//! Steps: frames from the distinct times (uniform sampling required); two rows of one id
//! in one frame are refused; ids seen in fewer than half the frames are dropped as
//! untracked; a kept id that moves more than a lattice constant from one frame to the
//! next (a misdetection or an id swap) is refused, naming it; each kept id's mean position is its
//! equilibrium site; nearest-neighbour bonds give the lattice constant and the
//! orientation (`θ = arg Σ e^{4iθ_b} / 4`), and the square check (four-fold bond order
//! `ψ4 = |<e^{4iθ_b}>|` high, above the six-fold `ψ6`, about four neighbours per site);
//! sites are indexed on the rotated grid and `a` refined by least squares; the
//! displacement field (in lattice axes; a missing row counts as zero displacement) goes
//! through the space–time spectrum of [`super::spectrum`]; `f_BZ` is fitted to the
//! \[11\] transverse peaks and `K2/K1` to the \[10\] ones; the Lindemann ratio is averaged
//! over nearest-neighbour pairs seen together.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;

use super::LatticeError;
use super::dispersion::Direction;
use super::spectrum::{MeasuredPoint, ModeRecorder, fit_dispersion, measure_groups, probe_groups};

/// One row of peak-track input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackRow {
    /// Time of the frame.
    pub time: f64,
    /// Peak identity.
    pub id: u64,
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
}

/// Parse CSV text with rows `time,id,x,y`. Blank lines, `#` comments and a header
/// line naming the columns are skipped; anything else that does not parse, and a
/// row with a non-finite time or position (leave out a peak that was not
/// detected instead), is an error naming the line.
pub fn parse_tracks(text: &str) -> Result<Vec<TrackRow>, LatticeError> {
    let mut rows = Vec::new();
    let mut header_allowed = true;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if header_allowed
            && fields
                .first()
                .is_some_and(|f| f.eq_ignore_ascii_case("time"))
        {
            if fields.len() < 4
                || !fields[1..4]
                    .iter()
                    .zip(["id", "x", "y"])
                    .all(|(f, w)| f.eq_ignore_ascii_case(w))
            {
                return Err(LatticeError::Input {
                    line: i + 1,
                    message: format!("header must be `time,id,x,y`, found `{line}`"),
                });
            }
            header_allowed = false;
            continue;
        }
        header_allowed = false;
        if fields.len() != 4 {
            return Err(LatticeError::Input {
                line: i + 1,
                message: format!("expected 4 fields time,id,x,y, found {}", fields.len()),
            });
        }
        let num = |k: usize, name: &str| -> Result<f64, LatticeError> {
            fields[k].parse::<f64>().map_err(|_| LatticeError::Input {
                line: i + 1,
                message: format!("{name} `{}` is not a number", fields[k]),
            })
        };
        let time = num(0, "time")?;
        let id = fields[1].parse::<u64>().map_err(|_| LatticeError::Input {
            line: i + 1,
            message: format!("id `{}` is not a non-negative integer", fields[1]),
        })?;
        let (x, y) = (num(2, "x")?, num(3, "y")?);
        if !time.is_finite() {
            return Err(LatticeError::Input {
                line: i + 1,
                message: format!("time `{}` is not finite", fields[0]),
            });
        }
        for (name, v, k) in [("x", x, 2), ("y", y, 3)] {
            if !v.is_finite() {
                return Err(LatticeError::Input {
                    line: i + 1,
                    message: format!(
                        "{name} `{}` is not finite: every row needs a finite position (leave out the row of a peak that was not detected)",
                        fields[k]
                    ),
                });
            }
        }
        rows.push(TrackRow { time, id, x, y });
    }
    Ok(rows)
}

/// What `lattice fit` finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    /// Lattice constant.
    pub lattice_constant: f64,
    /// Orientation of the lattice axes, degrees in (−45, 45].
    pub orientation_deg: f64,
    /// Four-fold bond order `ψ4`.
    pub psi4: f64,
    /// Six-fold bond order `ψ6`.
    pub psi6: f64,
    /// Sites used.
    pub sites: usize,
    /// Side `L` of the square block of sites used for the spectrum.
    pub block: usize,
    /// Frames.
    pub frames: usize,
    /// Frame interval.
    pub dt: f64,
    /// Ids dropped as untracked or duplicated.
    pub dropped_ids: usize,
    /// Fraction of (site, frame) slots with no row.
    pub missing_fraction: f64,
    /// Zone-edge frequency of the \[11\] transverse branch.
    pub f_bz: f64,
    /// Its standard error.
    pub f_bz_err: f64,
    /// `K2/K1` from the \[10\] branches, if available.
    pub k2_over_k1: Option<f64>,
    /// Its standard error.
    pub k2_over_k1_err: Option<f64>,
    /// Lindemann ratio over nearest-neighbour pairs.
    pub lindemann: f64,
    /// The measured branch points.
    pub points: Vec<MeasuredPoint>,
}

/// A site's rotated positions, `(frame, position)`.
type Track = Vec<(usize, [f64; 2])>;

/// Fewest sites and frames the fit accepts.
const MIN_SITES: usize = 16;

/// Smallest side of an `n × n` patch of tracks the fit accepts as square. The
/// patch is open (an experiment's field of view): `(n − 2)²` inner sites have
/// four neighbours, the `4n − 4` on its rim fewer, and the median site has
/// four only when `4n − 4 ≤ ⌊n²/2⌋`, first at `n = 7`.
pub const MIN_SIDE: usize = 7;
const MIN_FRAMES: usize = 32;

/// Median over points of the distance to the nearest other point.
fn median_nearest(points: &[[f64; 2]]) -> f64 {
    let mut nearest: Vec<f64> = (0..points.len())
        .map(|i| {
            (0..points.len())
                .filter(|&j| j != i)
                .map(|j| (points[i][0] - points[j][0]).hypot(points[i][1] - points[j][1]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    nearest.sort_by(f64::total_cmp);
    nearest[nearest.len() / 2]
}

/// Refuses a track that moves more than a lattice constant from one frame to
/// the next: a peak oscillates about its site by a small fraction of `a`, so
/// such a jump is a misdetection or two ids swapped, and one of them would
/// dominate the mean site, the spectrum and the Lindemann ratio. The lattice
/// constant here is the median nearest-neighbour distance of the ids' median
/// positions, which a few bad rows do not move. The earliest jump is named.
pub(super) fn check_jumps(
    tracks: &BTreeMap<u64, Vec<(usize, f64, f64)>>,
    time_of: &BTreeMap<usize, f64>,
) -> Result<(), LatticeError> {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let centres: Vec<[f64; 2]> = tracks
        .values()
        .map(|v| {
            [
                median(v.iter().map(|p| p.1).collect()),
                median(v.iter().map(|p| p.2).collect()),
            ]
        })
        .collect();
    let a = median_nearest(&centres);
    let mut jumps = tracks.iter().flat_map(|(id, v)| {
        v.windows(2)
            .filter(|w| w[1].0 == w[0].0 + 1)
            .map(move |w| (w[0].0, *id, (w[1].1 - w[0].1).hypot(w[1].2 - w[0].2)))
            .filter(|j| j.2 > a || j.2.is_nan())
    });
    let Some(first) = jumps.next() else {
        return Ok(());
    };
    let (count, (frame, id, d)) = jumps.fold((1usize, first), |(n, best), j| {
        (
            n + 1,
            if (j.0, j.1) < (best.0, best.1) {
                j
            } else {
                best
            },
        )
    });
    let more = match count {
        1 => String::new(),
        2 => " (and 1 more such jump)".to_string(),
        n => format!(" (and {} more such jumps)", n - 1),
    };
    Err(LatticeError::Fit(format!(
        "id {id} moves {d:.4} between its rows at time {} and {}, more than the lattice constant ({a:.4}){more}: a peak moves far less than that from one frame to the next, so the row is a misdetection or two ids are swapped; fix or remove it",
        time_of[&frame],
        time_of[&(frame + 1)],
    )))
}

/// Peak tracks by frame: the uniform frame grid and each id's rows.
pub struct TrackSet {
    /// Frames on the grid `t0 + i·dt`.
    pub frames: usize,
    /// Frame interval (the median gap between distinct times).
    pub dt: f64,
    /// The time of each frame as the input writes it, for messages.
    pub time_of: BTreeMap<usize, f64>,
    /// Each id's `(frame, x, y)`, by frame.
    pub tracks: BTreeMap<u64, Vec<(usize, f64, f64)>>,
    /// Ids in the input.
    pub total_ids: usize,
}

impl TrackSet {
    /// Frames from the distinct times (uniform sampling required, at least
    /// `MIN_FRAMES` of them) and the rows of each id, one per frame.
    pub fn from_rows(rows: &[TrackRow]) -> Result<Self, LatticeError> {
        let mut times: Vec<f64> = rows.iter().map(|r| r.time).collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        if times.len() < MIN_FRAMES {
            return Err(LatticeError::Fit(format!(
                "need at least {MIN_FRAMES} frames, found {}",
                times.len()
            )));
        }
        let mut gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        gaps.sort_by(f64::total_cmp);
        let dt = gaps[gaps.len() / 2];
        let t0 = times[0];
        let frame_of = |t: f64| -> Result<usize, LatticeError> {
            let x = (t - t0) / dt;
            if (x - x.round()).abs() > 0.25 {
                return Err(LatticeError::Fit(format!(
                    "frame times are not uniformly sampled: time {t} is off the grid t0 + i·{dt}"
                )));
            }
            Ok(x.round() as usize)
        };
        let frames = frame_of(times[times.len() - 1])? + 1;
        let time_of = times
            .iter()
            .map(|&t| Ok((frame_of(t)?, t)))
            .collect::<Result<BTreeMap<usize, f64>, LatticeError>>()?;
        let mut tracks: BTreeMap<u64, Vec<(usize, f64, f64)>> = BTreeMap::new();
        for r in rows {
            tracks
                .entry(r.id)
                .or_default()
                .push((frame_of(r.time)?, r.x, r.y));
        }
        for (id, track) in &mut tracks {
            track.sort_by_key(|p| p.0);
            if let Some(w) = track.windows(2).find(|w| w[0].0 == w[1].0) {
                return Err(LatticeError::Fit(format!(
                    "id {id} has two rows at time {}: a peak has one position per frame; remove the duplicate",
                    time_of[&w[0].0]
                )));
            }
        }
        let total_ids = tracks.len();
        Ok(Self {
            frames,
            dt,
            time_of,
            tracks,
            total_ids,
        })
    }
}

/// Analyse peak tracks (see the module docs).
pub fn fit_tracks(rows: &[TrackRow]) -> Result<FitReport, LatticeError> {
    let TrackSet {
        frames,
        dt,
        time_of,
        mut tracks,
        total_ids,
    } = TrackSet::from_rows(rows)?;
    tracks.retain(|_, v| 2 * v.len() >= frames);
    if tracks.len() < MIN_SITES {
        return Err(LatticeError::NotSquare(format!(
            "only {} of {total_ids} ids are tracked in at least half of the {frames} frames; need {MIN_SITES}",
            tracks.len()
        )));
    }
    check_jumps(&tracks, &time_of)?;
    let ids: Vec<u64> = tracks.keys().copied().collect();
    let means: Vec<[f64; 2]> = ids
        .iter()
        .map(|id| {
            let v = &tracks[id];
            let c = v.len() as f64;
            [
                v.iter().map(|p| p.1).sum::<f64>() / c,
                v.iter().map(|p| p.2).sum::<f64>() / c,
            ]
        })
        .collect();

    // Nearest-neighbour distance, bonds, orientation, square check.
    let count = means.len();
    let dist2 = |i: usize, j: usize| {
        (means[i][0] - means[j][0]).powi(2) + (means[i][1] - means[j][1]).powi(2)
    };
    let mut nearest: Vec<f64> = (0..count)
        .map(|i| {
            (0..count)
                .filter(|&j| j != i)
                .map(|j| dist2(i, j))
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .collect();
    nearest.sort_by(f64::total_cmp);
    let a0 = nearest[count / 2];
    if a0 <= 0.0 {
        return Err(LatticeError::NotSquare(
            "several ids share one mean position".into(),
        ));
    }
    let (mut z4, mut z6, mut bonds) = ([0.0; 2], [0.0; 2], 0usize);
    let mut neighbours = vec![0usize; count];
    for i in 0..count {
        for j in (i + 1)..count {
            let d = dist2(i, j).sqrt();
            if d < 1.2 * a0 {
                let th = (means[j][1] - means[i][1]).atan2(means[j][0] - means[i][0]);
                z4[0] += (4.0 * th).cos();
                z4[1] += (4.0 * th).sin();
                z6[0] += (6.0 * th).cos();
                z6[1] += (6.0 * th).sin();
                bonds += 1;
                neighbours[i] += 1;
                neighbours[j] += 1;
            }
        }
    }
    let psi4 = z4[0].hypot(z4[1]) / bonds as f64;
    let psi6 = z6[0].hypot(z6[1]) / bonds as f64;
    let mut sorted_nb = neighbours.clone();
    sorted_nb.sort_unstable();
    let median_nb = sorted_nb[count / 2];
    if psi4 < 0.6 || psi4 <= psi6 || median_nb != 4 {
        return Err(LatticeError::NotSquare(format!(
            "four-fold bond order psi4 = {psi4:.3}, six-fold psi6 = {psi6:.3}, median neighbours \
             within 1.2 a = {median_nb} (a square lattice has psi4 > 0.6 > psi6 and 4 neighbours)"
        )));
    }
    let theta = 0.25 * z4[1].atan2(z4[0]);
    let (c, s) = (theta.cos(), theta.sin());
    let rotate = |p: [f64; 2]| [c * p[0] + s * p[1], -s * p[0] + c * p[1]];
    let rotated: Vec<[f64; 2]> = means.iter().map(|&p| rotate(p)).collect();

    // Index on the grid: origin from the circular mean of the fractional parts.
    let origin = |k: usize| -> f64 {
        let (cs, sn) = rotated.iter().fold((0.0, 0.0), |(cs, sn), p| {
            let ph = 2.0 * PI * p[k] / a0;
            (cs + ph.cos(), sn + ph.sin())
        });
        a0 * sn.atan2(cs) / (2.0 * PI)
    };
    let (ox, oy) = (origin(0), origin(1));
    let mut cells: BTreeMap<(i64, i64), usize> = BTreeMap::new();
    let mut misplaced = 0;
    for (k, p) in rotated.iter().enumerate() {
        let (fx, fy) = ((p[0] - ox) / a0, (p[1] - oy) / a0);
        let (ix, iy) = (fx.round(), fy.round());
        if (fx - ix).abs() > 0.3 || (fy - iy).abs() > 0.3 {
            misplaced += 1;
            continue;
        }
        let key = (ix as i64, iy as i64);
        match cells.get(&key) {
            Some(&other) if tracks[&ids[other]].len() >= tracks[&ids[k]].len() => {}
            _ => {
                cells.insert(key, k);
            }
        }
    }
    if 10 * misplaced > count {
        return Err(LatticeError::NotSquare(format!(
            "{misplaced} of {count} sites are more than 0.3 a from the fitted square grid"
        )));
    }
    // Refine a and the origin: x = ox + a i, y = oy + a j (joint least squares).
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for (&(i, j), &k) in &cells {
        for (row, val) in [
            (Vector3::new(i as f64, 1.0, 0.0), rotated[k][0]),
            (Vector3::new(j as f64, 0.0, 1.0), rotated[k][1]),
        ] {
            ata += row * row.transpose();
            atb += row * val;
        }
    }
    let a = ata
        .try_inverse()
        .map(|inv| (inv * atb)[0])
        .ok_or_else(|| LatticeError::NotSquare("sites do not span two dimensions".into()))?;

    // Square block for the spectrum.
    let imin = cells.keys().map(|k| k.0).min().unwrap_or(0);
    let jmin = cells.keys().map(|k| k.1).min().unwrap_or(0);
    let imax = cells.keys().map(|k| k.0).max().unwrap_or(0);
    let jmax = cells.keys().map(|k| k.1).max().unwrap_or(0);
    let l = ((imax - imin + 1).min(jmax - jmin + 1)) as usize;
    if l < 4 {
        return Err(LatticeError::NotSquare(format!(
            "the sites span only {l} lattice constants in one direction; need 4"
        )));
    }

    // Rotated tracks of the indexed sites; the drift of the whole pattern (the k = 0
    // mode, free in a periodic lattice, a slow slide in an experiment) is estimated per
    // frame and removed, and the sites re-estimated without it.
    let keyed: Vec<((i64, i64), Track)> = cells
        .iter()
        .map(|(&key, &k)| {
            (
                key,
                tracks[&ids[k]]
                    .iter()
                    .map(|&(fr, x, y)| (fr, rotate([x, y])))
                    .collect(),
            )
        })
        .collect();
    let mut drift = vec![[0.0; 2]; frames];
    let mut sites: Vec<[f64; 2]> = cells.values().map(|&k| rotated[k]).collect();
    let site_of = |track: &[(usize, [f64; 2])], drift: &[[f64; 2]]| -> [f64; 2] {
        let c = track.len() as f64;
        let sx = track
            .iter()
            .map(|(fr, p)| p[0] - drift[*fr][0])
            .sum::<f64>();
        let sy = track
            .iter()
            .map(|(fr, p)| p[1] - drift[*fr][1])
            .sum::<f64>();
        [sx / c, sy / c]
    };
    for _ in 0..3 {
        let mut sum = vec![[0.0; 2]; frames];
        let mut seen = vec![0usize; frames];
        for ((_, track), site) in keyed.iter().zip(&sites) {
            for (fr, p) in track {
                sum[*fr][0] += p[0] - site[0];
                sum[*fr][1] += p[1] - site[1];
                seen[*fr] += 1;
            }
        }
        for ((d, s), c) in drift.iter_mut().zip(&sum).zip(&seen) {
            let c = (*c).max(1) as f64;
            *d = [s[0] / c, s[1] / c];
        }
        sites = keyed
            .iter()
            .map(|(_, track)| site_of(track, &drift))
            .collect();
    }
    let displacement = |fr: usize, p: [f64; 2], site: [f64; 2]| {
        [p[0] - drift[fr][0] - site[0], p[1] - drift[fr][1] - site[1]]
    };

    // Displacement fields (lattice axes), missing slots zero.
    let mut field = vec![vec![[0.0; 2]; l * l]; frames];
    let mut filled = 0usize;
    for ((key, track), site) in keyed.iter().zip(&sites) {
        let (bx, by) = ((key.0 - imin) as usize, (key.1 - jmin) as usize);
        if bx >= l || by >= l {
            continue;
        }
        let slot = by * l + bx;
        for &(fr, p) in track {
            field[fr][slot] = displacement(fr, p, *site);
            filled += 1;
        }
    }
    let missing_fraction = 1.0 - filled as f64 / (frames * l * l) as f64;

    let groups: Vec<_> = [Direction::D10, Direction::D11]
        .into_iter()
        .flat_map(|d| probe_groups(d, l))
        .collect();
    let mut recorder = ModeRecorder::new(
        l,
        groups
            .iter()
            .flat_map(|g| g.probes.iter().copied())
            .collect(),
    );
    for f in &field {
        recorder.record(f);
    }
    let points = measure_groups(&groups, recorder.series(), l, a, dt);
    let fit = fit_dispersion(&points, a)?;

    // Lindemann over nearest-neighbour pairs seen together (whole site set).
    let mut by_frame: Vec<BTreeMap<(i64, i64), [f64; 2]>> = vec![BTreeMap::new(); frames];
    for ((key, track), site) in keyed.iter().zip(&sites) {
        for &(fr, p) in track {
            by_frame[fr].insert(*key, displacement(fr, p, *site));
        }
    }
    let mut sum = 0.0;
    let mut pairs = 0usize;
    for f in &by_frame {
        for (&(i, j), u) in f {
            for nb in [(i + 1, j), (i, j + 1)] {
                if let Some(w) = f.get(&nb) {
                    sum += (u[0] - w[0]).powi(2) + (u[1] - w[1]).powi(2);
                    pairs += 1;
                }
            }
        }
    }
    if pairs == 0 {
        return Err(LatticeError::NotSquare(
            "no nearest-neighbour pair is ever seen together".into(),
        ));
    }

    Ok(FitReport {
        lattice_constant: a,
        orientation_deg: theta.to_degrees(),
        psi4,
        psi6,
        sites: cells.len(),
        block: l,
        frames,
        dt,
        dropped_ids: total_ids - cells.len(),
        missing_fraction,
        f_bz: fit.f_bz.value,
        f_bz_err: fit.f_bz.err,
        k2_over_k1: fit.k2_over_k1.map(|r| r.0),
        k2_over_k1_err: fit.k2_over_k1.map(|r| r.1),
        lindemann: sum / pairs as f64 / (a * a),
        points,
    })
}
