//! Peaks of periodic height fields and their tracks from frame to frame.
//!
//! A frame is an `nx × ny` field on an `l[0] × l[1]` periodic box, row-major
//! (`y * nx + x`), cell `(i, j)` centred at `((i + ½) Δx, (j + ½) Δy)`; cells
//! without data are non-finite and stand at the field's mean.
//!
//! - **Smoothing**: a Gaussian low-pass `exp(−k² s² / 2)` in Fourier space
//!   removes the grain-scale noise of a recorded surface and keeps the
//!   long-wave modulations that carry the peaks' displacements.
//! - **Peaks**: cells of the smoothed field larger than their eight periodic
//!   neighbours and higher than `min_height` standard deviations above the
//!   mean. Each is then placed at the maximum of the continuous smoothed
//!   surface `S(p) = Σ_c f_c exp(−|p − c|²/(2s²))` (cells within 5s), found by
//!   Newton's method from the vertex of the parabolas through the top cells.
//!   The parabola alone draws positions towards the cell centres (by up to 1%
//!   of a cell for a bump two cells wide), a bias that follows the peak as it
//!   moves within a cell and so inflates its fluctuations; the continuous
//!   maximum has none. What remains is physical to the surface: a
//!   neighbour's flank tilts a peak's top towards it, by about
//!   `d exp(−d²/(2w²))` for bumps of width `w` (smoothing included) a
//!   distance `d` apart, and the shift grows as they approach, so smoothing
//!   wider than needed inflates the measured fluctuations (bumps of width
//!   a/4 under a smoothing of a/8 read 7% high in the Lindemann ratio).
//! - **Links**: every (track, peak) pair closer than `max_step` (minimum image)
//!   is a candidate; pairs are taken shortest first, each track and each peak
//!   once (greedy nearest neighbour, unambiguous while `max_step` is below
//!   half the peak spacing). A track not seen for more than `max_gap` frames
//!   ends; an unmatched peak starts a new track. Positions are unwrapped: a
//!   track that crosses a side of the box goes on continuously past it, so a
//!   track's coordinates are its true displacement.

use super::grid::mode;
use super::spectrum::Fft2;
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// A peak of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldPeak {
    /// Position in the box, `0 ≤ x < l[0]`.
    pub x: f64,
    /// Position in the box, `0 ≤ y < l[1]`.
    pub y: f64,
    /// Height of the peak's cell above the field's mean, in standard deviations.
    pub height: f64,
}

/// A periodic box of `nx × ny` cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Box sides.
    pub l: [f64; 2],
}

impl Frame {
    /// Gaussian low-pass of `field` with length `s` (`s = 0` only fills the
    /// non-finite cells with the mean).
    pub fn smooth(&self, field: &[f64], s: f64) -> Vec<f64> {
        let (nx, ny) = (self.nx, self.ny);
        assert_eq!(field.len(), nx * ny, "field size");
        let (sum, n) = field
            .iter()
            .filter(|h| h.is_finite())
            .fold((0.0, 0usize), |(a, n), h| (a + h, n + 1));
        let mean = sum / n.max(1) as f64;
        let filled = field.iter().map(|&h| if h.is_finite() { h } else { mean });
        if s <= 0.0 {
            return filled.collect();
        }
        let mut modes: Vec<Complex64> = filled.map(|h| Complex64::new(h - mean, 0.0)).collect();
        let mut fft = Fft2::new(nx, ny);
        fft.forward(&mut modes);
        let wave = |i: usize, n: usize, l: f64| TAU * mode(i, n) as f64 / l;
        for iy in 0..ny {
            let ky = wave(iy, ny, self.l[1]);
            for ix in 0..nx {
                let kx = wave(ix, nx, self.l[0]);
                let g = (-(kx * kx + ky * ky) * s * s / 2.0).exp();
                // Conjugated for the inverse transform (forward of the conjugate).
                modes[iy * nx + ix] = (modes[iy * nx + ix] * g).conj();
            }
        }
        fft.forward(&mut modes);
        let norm = (nx * ny) as f64;
        modes.iter().map(|m| mean + m.re / norm).collect()
    }

    /// The peaks of `field` smoothed over `s` and higher than `min_height`
    /// standard deviations above its mean, each at the maximum of the
    /// continuous smoothed surface (for `s > 0`).
    pub fn find(&self, field: &[f64], s: f64, min_height: f64) -> Vec<FieldPeak> {
        // Filling the empty cells with the mean keeps the mean, so the filled
        // field is smoothed as the raw one would be.
        let filled = self.smooth(field, 0.0);
        let mut peaks = self.peaks(&self.smooth(&filled, s), min_height);
        if s > 0.0 && !peaks.is_empty() {
            let mean = filled.iter().sum::<f64>() / filled.len() as f64;
            let centred: Vec<f64> = filled.iter().map(|h| h - mean).collect();
            for p in &mut peaks {
                let at = self.refine(&centred, s, [p.x, p.y]);
                (p.x, p.y) = (at[0], at[1]);
            }
        }
        peaks
    }

    /// The maximum of `S(p) = Σ_c f_c exp(−|p − c|²/(2s²))` near `start`, by
    /// Newton's method (steps at most half a cell; `start` if the surface is
    /// not concave there).
    fn refine(&self, field: &[f64], s: f64, start: [f64; 2]) -> [f64; 2] {
        let (nx, ny) = (self.nx, self.ny);
        let (dx, dy) = (self.l[0] / nx as f64, self.l[1] / ny as f64);
        let (rx, ry) = (
            (4.0 * s / dx).ceil() as isize,
            (4.0 * s / dy).ceil() as isize,
        );
        let mut p = start;
        for _ in 0..20 {
            let (ci, cj) = (
                (p[0] / dx - 0.5).round() as isize,
                (p[1] / dy - 0.5).round() as isize,
            );
            let (mut g, mut h) = ([0.0; 2], [0.0; 3]);
            for j in cj - ry..=cj + ry {
                for i in ci - rx..=ci + rx {
                    let (ux, uy) = ((i as f64 + 0.5) * dx - p[0], (j as f64 + 0.5) * dy - p[1]);
                    let r2 = (ux * ux + uy * uy) / (s * s);
                    if r2 > 25.0 {
                        continue;
                    }
                    let f = field[j.rem_euclid(ny as isize) as usize * nx
                        + i.rem_euclid(nx as isize) as usize]
                        * (-0.5 * r2).exp()
                        / (s * s);
                    g[0] += f * ux;
                    g[1] += f * uy;
                    h[0] += f * (ux * ux / (s * s) - 1.0);
                    h[1] += f * ux * uy / (s * s);
                    h[2] += f * (uy * uy / (s * s) - 1.0);
                }
            }
            let det = h[0] * h[2] - h[1] * h[1];
            if !(h[0] < 0.0 && det > 0.0) {
                return start;
            }
            let mut step = [
                -(h[2] * g[0] - h[1] * g[1]) / det,
                -(h[0] * g[1] - h[1] * g[0]) / det,
            ];
            let len = (step[0] / dx).hypot(step[1] / dy);
            if len > 0.5 {
                step = [step[0] * 0.5 / len, step[1] * 0.5 / len];
            }
            p = [p[0] + step[0], p[1] + step[1]];
            if len < 1e-9 {
                break;
            }
        }
        [p[0].rem_euclid(self.l[0]), p[1].rem_euclid(self.l[1])]
    }

    /// The peaks of a (smoothed, finite) field higher than `min_height`
    /// standard deviations above its mean, placed by the parabolas through the
    /// top cells.
    fn peaks(&self, field: &[f64], min_height: f64) -> Vec<FieldPeak> {
        let (nx, ny) = (self.nx, self.ny);
        assert_eq!(field.len(), nx * ny, "field size");
        let n = field.len() as f64;
        let mean = field.iter().sum::<f64>() / n;
        let sd = (field.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / n).sqrt();
        if sd <= 0.0 || !sd.is_finite() {
            return Vec::new();
        }
        let at = |i: isize, j: isize| {
            let i = i.rem_euclid(nx as isize) as usize;
            let j = j.rem_euclid(ny as isize) as usize;
            field[j * nx + i]
        };
        let (dx, dy) = (self.l[0] / nx as f64, self.l[1] / ny as f64);
        let vertex = |m: f64, c: f64, p: f64| {
            let curv = m - 2.0 * c + p;
            if curv < 0.0 {
                (0.5 * (m - p) / curv).clamp(-0.5, 0.5)
            } else {
                0.0
            }
        };
        let mut out = Vec::new();
        for j in 0..ny as isize {
            for i in 0..nx as isize {
                let c = at(i, j);
                let height = (c - mean) / sd;
                if height < min_height {
                    continue;
                }
                let mut top = true;
                'neighbours: for dj in -1..=1 {
                    for di in -1..=1 {
                        if (di, dj) == (0, 0) {
                            continue;
                        }
                        let v = at(i + di, j + dj);
                        // Ties go to the first cell in row-major order.
                        let earlier = dj < 0 || (dj == 0 && di < 0);
                        if v > c || (v == c && earlier) {
                            top = false;
                            break 'neighbours;
                        }
                    }
                }
                if !top {
                    continue;
                }
                let ox = vertex(at(i - 1, j), c, at(i + 1, j));
                let oy = vertex(at(i, j - 1), c, at(i, j + 1));
                out.push(FieldPeak {
                    x: ((i as f64 + 0.5 + ox) * dx).rem_euclid(self.l[0]),
                    y: ((j as f64 + 0.5 + oy) * dy).rem_euclid(self.l[1]),
                    height,
                });
            }
        }
        out
    }

    /// Minimum-image displacement from `a` to `b`.
    fn displacement(&self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        let wrap = |d: f64, l: f64| d - l * (d / l).round();
        [wrap(b[0] - a[0], self.l[0]), wrap(b[1] - a[1], self.l[1])]
    }
}

/// A position of a tracked peak in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// The track's identity.
    pub id: u64,
    /// Unwrapped position.
    pub x: f64,
    /// Unwrapped position.
    pub y: f64,
}

#[derive(Debug, Clone)]
struct Track {
    id: u64,
    at: [f64; 2],
    last_frame: usize,
}

/// Links the peaks of successive frames into tracks.
#[derive(Debug, Clone)]
pub struct Tracker {
    frame: Frame,
    max_step: f64,
    max_gap: usize,
    tracks: Vec<Track>,
    next_id: u64,
    frames: usize,
}

impl Tracker {
    /// A tracker on `frame`'s box that links peaks closer than `max_step` and
    /// lets a track miss up to `max_gap` frames.
    pub fn new(frame: Frame, max_step: f64, max_gap: usize) -> Self {
        Self {
            frame,
            max_step,
            max_gap,
            tracks: Vec::new(),
            next_id: 0,
            frames: 0,
        }
    }

    /// Number of tracks started so far.
    pub fn tracks_started(&self) -> u64 {
        self.next_id
    }

    /// Links the peaks of the next frame and returns their tracked positions,
    /// in the order of `peaks`.
    pub fn push(&mut self, peaks: &[FieldPeak]) -> Vec<TrackPoint> {
        let now = self.frames;
        self.frames += 1;
        let max_gap = self.max_gap;
        self.tracks.retain(|t| now - t.last_frame <= max_gap + 1);
        let mut pairs = Vec::new();
        for (ti, t) in self.tracks.iter().enumerate() {
            for (pi, p) in peaks.iter().enumerate() {
                let d = self.frame.displacement(t.at, [p.x, p.y]);
                let r = d[0].hypot(d[1]);
                if r < self.max_step {
                    pairs.push((r, ti, pi, d));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut track_used = vec![false; self.tracks.len()];
        let mut out: Vec<Option<TrackPoint>> = vec![None; peaks.len()];
        for (_, ti, pi, d) in pairs {
            if track_used[ti] || out[pi].is_some() {
                continue;
            }
            track_used[ti] = true;
            let t = &mut self.tracks[ti];
            t.at = [t.at[0] + d[0], t.at[1] + d[1]];
            t.last_frame = now;
            out[pi] = Some(TrackPoint {
                id: t.id,
                x: t.at[0],
                y: t.at[1],
            });
        }
        out.iter()
            .zip(peaks)
            .map(|(o, p)| {
                o.unwrap_or_else(|| {
                    let id = self.next_id;
                    self.next_id += 1;
                    self.tracks.push(Track {
                        id,
                        at: [p.x, p.y],
                        last_frame: now,
                    });
                    TrackPoint { id, x: p.x, y: p.y }
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A periodic sum of Gaussian bumps of width `w` at `centres`.
    fn bumps(frame: &Frame, centres: &[[f64; 2]], w: f64) -> Vec<f64> {
        let (dx, dy) = (frame.l[0] / frame.nx as f64, frame.l[1] / frame.ny as f64);
        let mut f = vec![0.0; frame.nx * frame.ny];
        for j in 0..frame.ny {
            for i in 0..frame.nx {
                let p = [(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dy];
                f[j * frame.nx + i] = centres
                    .iter()
                    .map(|c| {
                        let d = frame.displacement(*c, p);
                        (-(d[0] * d[0] + d[1] * d[1]) / (2.0 * w * w)).exp()
                    })
                    .sum();
            }
        }
        f
    }

    #[test]
    fn a_smooth_bump_is_found_to_a_small_fraction_of_a_cell() {
        let frame = Frame {
            nx: 40,
            ny: 30,
            l: [40.0, 30.0],
        };
        for c in [[10.3, 7.8], [25.71, 20.02], [0.2, 29.9]] {
            let f = bumps(&frame, &[c], 2.5);
            // The parabolas through the top cells, within a few % of a cell,
            let p = frame.peaks(&f, 1.0);
            assert_eq!(p.len(), 1, "{c:?}: {p:?}");
            let d = frame.displacement(c, [p[0].x, p[0].y]);
            assert!(d[0].hypot(d[1]) < 0.03, "{c:?}: found {p:?}");
            // and the maximum of the smoothed surface, to 1e-3 of a cell.
            let p = frame.find(&f, 1.0, 1.0);
            assert_eq!(p.len(), 1, "{c:?}: {p:?}");
            let d = frame.displacement(c, [p[0].x, p[0].y]);
            assert!(d[0].hypot(d[1]) < 1e-3, "{c:?}: found {p:?}");
        }
    }

    #[test]
    fn smoothing_keeps_a_wide_bump_and_removes_cell_noise() {
        let frame = Frame {
            nx: 64,
            ny: 64,
            l: [64.0, 64.0],
        };
        let mut f = bumps(&frame, &[[20.4, 40.6]], 4.0);
        // Noise at the grid scale (uniform in ±0.3, from a multiplicative
        // hash of the cell index), and a missing cell.
        for (k, v) in f.iter_mut().enumerate() {
            let u = (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40;
            *v += 0.6 * (u as f64 / (1u64 << 24) as f64 - 0.5);
        }
        f[5] = f64::NAN;
        assert!(frame.peaks(&frame.smooth(&f, 0.0), 1.0).len() > 1);
        let p = frame.find(&f, 1.5, 1.0);
        assert_eq!(p.len(), 1, "{p:?}");
        // The noise itself moves the top: by about 0.2 cells here (rms noise
        // 0.17 of the bump's height per cell).
        assert!((p[0].x - 20.4).hypot(p[0].y - 40.6) < 0.4, "{p:?}");
    }

    #[test]
    fn tracks_keep_their_ids_across_the_box_sides_and_through_gaps() {
        let frame = Frame {
            nx: 50,
            ny: 50,
            l: [50.0, 50.0],
        };
        let mut tracker = Tracker::new(frame, 5.0, 1);
        let start = [[45.0, 10.0], [10.0, 30.0]];
        let mut ids = Vec::new();
        for n in 0..30 {
            // The first peak drifts +x by 0.6 per frame and crosses x = 50;
            // the second is missed in frame 10.
            let a = [(start[0][0] + 0.6 * n as f64) % 50.0, start[0][1]];
            let b = start[1];
            let centres: Vec<[f64; 2]> = if n == 10 { vec![a] } else { vec![a, b] };
            let f = bumps(&frame, &centres, 2.5);
            let pts = tracker.push(&frame.find(&f, 1.0, 1.0));
            let pa = pts.iter().find(|p| (p.y - 10.0).abs() < 1.0).expect("a");
            assert!((pa.x - (45.0 + 0.6 * n as f64)).abs() < 0.05, "{n}: {pa:?}");
            ids.push(pa.id);
            if n != 10 {
                let pb = pts.iter().find(|p| (p.y - 30.0).abs() < 1.0).expect("b");
                assert_eq!(pb.id, if pa.id == 0 { 1 } else { 0 }, "{n}: {pts:?}");
            }
        }
        assert!(ids.iter().all(|&i| i == ids[0]), "{ids:?}");
        assert_eq!(tracker.tracks_started(), 2);
    }

    #[test]
    fn a_track_gone_longer_than_the_gap_ends() {
        let frame = Frame {
            nx: 30,
            ny: 30,
            l: [30.0, 30.0],
        };
        let mut tracker = Tracker::new(frame, 4.0, 1);
        let f = bumps(&frame, &[[15.0, 15.0]], 2.0);
        let empty = vec![0.0; 900];
        let first = tracker.push(&frame.find(&f, 1.0, 1.0))[0].id;
        tracker.push(&frame.find(&empty, 1.0, 1.0));
        tracker.push(&frame.find(&empty, 1.0, 1.0));
        let later = tracker.push(&frame.find(&f, 1.0, 1.0))[0].id;
        assert_ne!(first, later);
    }
}
