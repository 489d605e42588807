//! Drawing a [`Figure`]: the axis ranges, where each piece goes, the series.
//!
//! Horizontally: margin, y-axis title, y tick labels, plot area, and on the
//! right either the second axis's tick labels and title or a margin. From the
//! top: the title in lines, the marker labels in rows (each label in the first
//! row where it fits, as close to its line as the image edges allow), the plot
//! area, the x tick labels, the x-axis title and the legend in rows. Tick
//! counts shrink until neighbouring labels keep apart.

use super::layout::{LabelKind, Rect};
use super::ticks::ticks;
use super::{Canvas, Density, Draw, Figure, Image, PALETTE, Style, plot_err, title};
use plotters::prelude::*;
use std::io;

const TITLE: u32 = 22;
const AXIS: u32 = 17;
const TICK: u32 = 14;
const LEGEND: u32 = 14;
const MARK: u32 = 13;
const MARGIN: i32 = 12;
const GRID: RGBColor = RGBColor(232, 232, 232);
/// Gap between the plot area and the x tick labels: below the half height of
/// the lowest y tick label, so that the two never meet at the corner.
const BELOW: i32 = 10;

/// Maps axis coordinates `lo..hi` onto pixels `a..b`.
#[derive(Clone, Copy)]
struct Scale {
    lo: f64,
    hi: f64,
    a: f64,
    b: f64,
}

impl Scale {
    fn px(&self, v: f64) -> f64 {
        self.a + (v - self.lo) / (self.hi - self.lo) * (self.b - self.a)
    }
}

/// How a legend entry's swatch is drawn.
#[derive(Clone, Copy)]
enum Swatch {
    Line(usize, u32),
    Dot(usize, u32),
    /// An upper limit, in black: the entry names the kind of mark, the
    /// colour of each mark its curve's.
    Limit,
    Tick(usize),
    Square(usize),
    Floor,
}

/// `v` on an axis: `log10` on a log axis (`None` for `v ≤ 0`), `None` if not finite.
fn coord(v: f64, log: bool) -> Option<f64> {
    let t = if log {
        (v > 0.0).then(|| v.log10())?
    } else {
        v
    };
    t.is_finite().then_some(t)
}

/// The axis range of `vals` (axis coordinates), or `fixed` (data coordinates).
fn fit(vals: impl Iterator<Item = f64>, log: bool, fixed: Option<(f64, f64)>) -> (f64, f64) {
    if let Some((a, b)) = fixed {
        if let (Some(a), Some(b)) = (coord(a, log), coord(b, log)) {
            return (a, b);
        }
    }
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.04 * (hi - lo) } else { 0.5 };
    (lo - pad, hi + pad)
}

/// Clips the segment `p`–`q` to `r` (Liang–Barsky).
fn clip(p: (f64, f64), q: (f64, f64), r: [f64; 4]) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (den, num) in [
        (-dx, p.0 - r[0]),
        (dx, r[2] - p.0),
        (-dy, p.1 - r[1]),
        (dy, r[3] - p.1),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((
        (p.0 + t0 * dx, p.1 + t0 * dy),
        (p.0 + t1 * dx, p.1 + t1 * dy),
    ))
}

impl Figure {
    fn has_right(&self) -> bool {
        self.series.iter().any(|s| s.right)
    }

    /// Axis ranges of x, the left and the right y axis.
    fn ranges(&self) -> [(f64, f64); 3] {
        let pts = |right: bool| {
            self.series
                .iter()
                .filter(move |s| s.right == right)
                .flat_map(|s| s.points.iter())
        };
        let xs = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .chain(self.markers.iter().map(|m| m.x))
            .chain(self.density.iter().flat_map(|d| [d.x.0, d.x.1]));
        let ys = self
            .series
            .iter()
            .filter(|s| !s.right)
            .flat_map(|s| {
                s.points.iter().enumerate().flat_map(|(i, p)| {
                    let e = s.y_err.get(i).copied().unwrap_or(0.0);
                    [p.1, p.1 - e, p.1 + e]
                })
            })
            .chain(self.density.iter().flat_map(|d| [d.y.0, d.y.1]));
        [
            fit(
                xs.filter_map(|v| coord(v, self.x_log)),
                self.x_log,
                self.x_range,
            ),
            fit(
                ys.filter_map(|v| coord(v, self.y_log)),
                self.y_log,
                self.y_range,
            ),
            fit(pts(true).filter_map(|p| coord(p.1, false)), false, None),
        ]
    }

    fn legend(&self, floor: bool) -> Vec<(String, Swatch)> {
        let mut out: Vec<(String, Swatch)> = Vec::new();
        for s in &self.series {
            if let Some(l) = &s.label {
                let sw = match s.style {
                    Style::Line => Swatch::Line(s.color, 0),
                    Style::LineDots(r) => Swatch::Line(s.color, r),
                    Style::Dots(r) => Swatch::Dot(s.color, r.max(3)),
                    Style::UpperLimits => Swatch::Limit,
                };
                let side = if s.right && self.has_right() {
                    " (right axis)"
                } else {
                    ""
                };
                out.push((format!("{l}{side}"), sw));
            }
        }
        if let Some(d) = &self.density {
            for (c, l, counts) in &d.layers {
                if let (Some(l), true) = (l, counts.iter().any(|&n| n > 0)) {
                    out.push((l.clone(), Swatch::Square(*c)));
                }
            }
        }
        for m in &self.markers {
            if let Some(l) = &m.legend {
                if !out.iter().any(|(t, _)| t == l) {
                    out.push((l.clone(), Swatch::Tick(m.color)));
                }
            }
        }
        if floor {
            out.push(("value ≤ 0, drawn at the axis floor".into(), Swatch::Floor));
        }
        out
    }

    /// True when a point of a series has a value a log axis cannot show.
    fn has_floor_points(&self) -> bool {
        self.series.iter().any(|s| {
            s.points.iter().any(|&(x, y)| {
                (self.x_log && x <= 0.0 && y.is_finite())
                    || (self.y_log && !s.right && y <= 0.0 && x.is_finite())
            })
        })
    }
}

/// Tick labels along an axis from `ticks`, placed by `place` (label size →
/// box), thinned until neighbours keep `gap` pixels apart.
fn fitted_ticks(
    c: &Canvas<'_, impl DrawingBackend>,
    (lo, hi, log): (f64, f64, bool),
    max: usize,
    gap: i32,
    place: impl Fn(f64, (i32, i32)) -> Rect,
) -> Vec<(f64, String, Rect)> {
    let mut n = max.max(2);
    loop {
        let t: Vec<(f64, String, Rect)> = ticks(lo, hi, log, n)
            .into_iter()
            .map(|(v, l)| {
                let r = place(v, c.measure(&l, TICK));
                (v, l, r)
            })
            .collect();
        let apart = t.windows(2).all(|w| {
            let (a, b) = (w[0].2, w[1].2);
            let grown = Rect {
                x0: a.x0 - gap,
                y0: a.y0 - gap,
                x1: a.x1 + gap,
                y1: a.y1 + gap,
            };
            !grown.overlaps(&b)
        });
        if apart || n <= 2 {
            return t;
        }
        n -= 1;
    }
}

impl Draw for Figure {
    fn draw<DB: DrawingBackend>(&self, c: &mut Canvas<'_, DB>) -> io::Result<()> {
        let (w, h) = (self.size.0 as i32, self.size.1 as i32);
        let [xr, yr, y2r] = self.ranges();
        let right = self.has_right();
        let floor = self.has_floor_points();
        let line_h = c.measure("Ag", TICK).1;
        let axis_h = c.measure("Ag", AXIS).1;
        // Widths first: the left tick labels at a provisional tick count.
        let y_max = ((h - 220) / 45).clamp(3, 10) as usize;
        let widest = |r: (f64, f64), log: bool| {
            ticks(r.0, r.1, log, y_max)
                .iter()
                .map(|(_, l)| c.measure(l, TICK).0)
                .max()
                .unwrap_or(0)
        };
        let left = MARGIN + axis_h + 8 + widest(yr, self.y_log) + 8;
        let plot_right = if right {
            w - (MARGIN + axis_h + 8 + widest(y2r, false) + 8)
        } else {
            w - MARGIN - 36
        };
        // The legend in rows under everything.
        let entries = self.legend(floor);
        let mut legend: Vec<(i32, i32, &str, Swatch)> = Vec::new();
        let (mut lx, mut rows) = (left, 0);
        for (text, sw) in &entries {
            let ew = 28 + c.measure(text, LEGEND).0;
            if lx > left && lx + ew > w - MARGIN {
                lx = left;
                rows += 1;
            }
            legend.push((lx, rows, text, *sw));
            lx += ew + 20;
        }
        let legend_h = if entries.is_empty() {
            0
        } else {
            (rows + 1) * (line_h + 6) + 6
        };
        // Top to bottom.
        let top = title(c, &self.title, TITLE, (MARGIN, w - 2 * MARGIN), MARGIN)? + 4;
        let xs = Scale {
            lo: xr.0,
            hi: xr.1,
            a: left as f64,
            b: plot_right as f64,
        };
        let mut rows_used: Vec<Vec<(i32, i32)>> = Vec::new();
        let mut marks: Vec<(usize, i32, Rect)> = Vec::new();
        for (i, m) in self.markers.iter().enumerate() {
            let Some(x) = coord(m.x, self.x_log).filter(|v| *v >= xr.0 && *v <= xr.1) else {
                continue;
            };
            if m.label.is_empty() {
                continue;
            }
            let (tw, th) = c.measure(&m.label, MARK);
            let x0 = (xs.px(x) as i32 - tw / 2).clamp(MARGIN, w - MARGIN - tw);
            let row = rows_used
                .iter()
                .position(|r| r.iter().all(|&(a, b)| x0 + tw + 8 <= a || b + 8 <= x0))
                .unwrap_or_else(|| {
                    rows_used.push(Vec::new());
                    rows_used.len() - 1
                });
            rows_used[row].push((x0, x0 + tw));
            marks.push((i, row as i32, Rect::at(x0, 0, tw, th)));
        }
        let mark_h = c.measure("Ag", MARK).1 + 3;
        let plot_top = top + rows_used.len() as i32 * mark_h + 10;
        let plot_bottom = h - MARGIN - legend_h - axis_h - 6 - line_h - BELOW;
        let plot = Rect {
            x0: left,
            y0: plot_top,
            x1: plot_right,
            y1: plot_bottom,
        };
        c.layout.plots.push(plot);
        let ys = Scale {
            lo: yr.0,
            hi: yr.1,
            a: (plot.y1 - 1) as f64,
            b: plot.y0 as f64,
        };
        let y2s = Scale {
            lo: y2r.0,
            hi: y2r.1,
            ..ys
        };
        for (i, row, r) in marks {
            let m = &self.markers[i];
            let y = plot.y0 - 6 - (row + 1) * mark_h;
            let rect = Rect::at(r.x0, y, r.w(), r.h());
            let color = PALETTE[m.color % PALETTE.len()];
            c.text(&m.label, rect, MARK, color, LabelKind::Marker, false)?;
        }
        // Ticks, grid and axis titles.
        let x_ticks = fitted_ticks(
            c,
            (xr.0, xr.1, self.x_log),
            ((plot.w() / 80) as usize).clamp(2, 12),
            6,
            |v, (tw, th)| {
                let x = (xs.px(v) as i32 - tw / 2).clamp(0, w - tw);
                Rect::at(x, plot.y1 + BELOW, tw, th)
            },
        );
        let y_count = ((plot.h() / 40) as usize).clamp(2, 10);
        let y_ticks = fitted_ticks(c, (yr.0, yr.1, self.y_log), y_count, 2, |v, (tw, th)| {
            Rect::at(plot.x0 - 8 - tw, ys.px(v) as i32 - th / 2, tw, th)
        });
        let y2_ticks = if right {
            fitted_ticks(c, (y2r.0, y2r.1, false), y_count, 2, |v, (tw, th)| {
                Rect::at(plot.x1 + 8, y2s.px(v) as i32 - th / 2, tw, th)
            })
        } else {
            Vec::new()
        };
        for (v, _, _) in &x_ticks {
            let x = xs.px(*v) as i32;
            c.draw(&PathElement::new([(x, plot.y0), (x, plot.y1)], GRID))?;
        }
        for (v, _, _) in &y_ticks {
            let y = ys.px(*v) as i32;
            c.draw(&PathElement::new([(plot.x0, y), (plot.x1, y)], GRID))?;
        }
        if let Some(d) = &self.density {
            density(c, d, plot, &xs, &ys)?;
        }
        for (v, l, r) in &x_ticks {
            let x = xs.px(*v) as i32;
            c.draw(&PathElement::new([(x, plot.y1), (x, plot.y1 + 4)], BLACK))?;
            c.text(l, *r, TICK, BLACK, LabelKind::Tick, false)?;
        }
        for (ticks, scale, side) in [(&y_ticks, &ys, -1), (&y2_ticks, &y2s, 1)] {
            for (v, l, r) in ticks {
                let y = scale.px(*v) as i32;
                let x = if side < 0 { plot.x0 } else { plot.x1 };
                c.draw(&PathElement::new([(x, y), (x + 4 * side, y)], BLACK))?;
                c.text(l, *r, TICK, BLACK, LabelKind::Tick, false)?;
            }
        }
        let (tw, th) = c.measure(&self.x_label, AXIS);
        let x_title = Rect::at(
            ((plot.x0 + plot.x1 - tw) / 2).max(0),
            plot.y1 + BELOW + line_h + 4,
            tw,
            th,
        );
        c.text(
            &self.x_label,
            x_title,
            AXIS,
            BLACK,
            LabelKind::AxisTitle,
            false,
        )?;
        let mut side_titles = vec![(&self.y_label, MARGIN)];
        if right {
            side_titles.push((&self.y2_label, w - MARGIN - axis_h));
        }
        for (text, x) in side_titles {
            let (tw, th) = c.measure(text, AXIS);
            let rect = Rect::at(x, (plot.y0 + plot.y1 - tw) / 2, th, tw);
            c.text(text, rect, AXIS, BLACK, LabelKind::AxisTitle, true)?;
        }
        // Markers, then the data.
        for m in &self.markers {
            let Some(x) = coord(m.x, self.x_log).filter(|v| *v >= xr.0 && *v <= xr.1) else {
                continue;
            };
            let px = xs.px(x) as i32;
            let top = plot.y1 - 1 - ((plot.h() - 1) as f64 * m.height.clamp(0.0, 1.0)) as i32;
            let color = PALETTE[m.color % PALETTE.len()].mix(0.7);
            c.draw(&PathElement::new([(px, plot.y1 - 1), (px, top)], color))?;
        }
        let bounds = [
            plot.x0 as f64,
            plot.y0 as f64,
            (plot.x1 - 1) as f64,
            (plot.y1 - 1) as f64,
        ];
        for s in &self.series {
            let color = PALETTE[s.color % PALETTE.len()];
            let yscale = if s.right { &y2s } else { &ys };
            let ylog = self.y_log && !s.right;
            let px = |p: &(f64, f64)| {
                Some((xs.px(coord(p.0, self.x_log)?), yscale.px(coord(p.1, ylog)?)))
            };
            let (line, radius) = match s.style {
                Style::Line => (true, 0),
                Style::UpperLimits => (false, 0),
                Style::Dots(r) => (false, r),
                Style::LineDots(r) => (true, r),
            };
            for (p, &e) in s.points.iter().zip(&s.y_err) {
                let (Some(x), Some(hi)) = (coord(p.0, self.x_log), coord(p.1 + e, ylog)) else {
                    continue;
                };
                let lo = coord(p.1 - e, ylog).map_or(bounds[3], |v| yscale.px(v));
                let (x, hi) = (xs.px(x), yscale.px(hi));
                if let Some((a, b)) = clip((x, lo), (x, hi), bounds) {
                    let (a, b) = (round(a), round(b));
                    c.draw(&PathElement::new([a, b], color.stroke_width(1)))?;
                    for end in [a, b] {
                        c.draw(&PathElement::new(
                            [(end.0 - 3, end.1), (end.0 + 3, end.1)],
                            color.stroke_width(1),
                        ))?;
                    }
                    c.layout.points.extend([a, b]);
                }
            }
            if line {
                let mut path: Vec<(i32, i32)> = Vec::new();
                let mut prev: Option<(f64, f64)> = None;
                for p in &s.points {
                    let q = px(p);
                    if let (Some(a), Some(b)) = (prev, q) {
                        match clip(a, b, bounds) {
                            Some((a2, b2)) => {
                                let (ia, ib) = (round(a2), round(b2));
                                if path.last() != Some(&ia) {
                                    flush(c, &mut path, color)?;
                                    path.push(ia);
                                }
                                path.push(ib);
                            }
                            None => flush(c, &mut path, color)?,
                        }
                    } else {
                        flush(c, &mut path, color)?;
                    }
                    prev = q;
                }
                flush(c, &mut path, color)?;
            }
            for p in &s.points {
                let floor_x = self.x_log && p.0 <= 0.0;
                let floor_y = ylog && p.1 <= 0.0;
                if floor_x || floor_y {
                    let x = if floor_x {
                        Some(bounds[0] + 5.0)
                    } else {
                        coord(p.0, self.x_log).map(|v| xs.px(v))
                    };
                    let y = if floor_y {
                        Some(bounds[3] - 5.0)
                    } else {
                        coord(p.1, ylog).map(|v| yscale.px(v))
                    };
                    if let (Some(x), Some(y)) = (x, y) {
                        let q = round((x, y));
                        if plot.holds(q) {
                            triangle(c, q, color)?;
                            c.layout.points.push(q);
                        }
                    }
                    continue;
                }
                if s.style == Style::UpperLimits {
                    if let Some(q) = px(p).map(round).filter(|q| plot.holds(*q)) {
                        let down = (plot.y1 - 2 - q.1).clamp(0, 16);
                        arrow(c, q, down, color)?;
                        c.layout.points.extend([q, (q.0, q.1 + down)]);
                    }
                    continue;
                }
                if radius == 0 {
                    continue;
                }
                if let Some(q) = px(p).map(round).filter(|q| plot.holds(*q)) {
                    c.draw(&Circle::new(q, radius, color.filled()))?;
                    c.layout.points.push(q);
                }
            }
        }
        c.draw(&Rectangle::new(
            [(plot.x0, plot.y0), (plot.x1, plot.y1)],
            BLACK.stroke_width(1),
        ))?;
        // The legend.
        let legend_top = x_title.y1 + 8;
        for (x, row, text, sw) in legend {
            let y = legend_top + row * (line_h + 6);
            let swatch = Rect::at(x, y, 22, line_h);
            let (cx, cy) = (x + 11, y + line_h / 2);
            match sw {
                Swatch::Line(k, r) => {
                    let color = PALETTE[k % PALETTE.len()];
                    c.draw(&PathElement::new(
                        [(x, cy), (x + 22, cy)],
                        color.stroke_width(2),
                    ))?;
                    if r > 0 {
                        c.draw(&Circle::new((cx, cy), r.min(5), color.filled()))?;
                    }
                }
                Swatch::Dot(k, r) => c.draw(&Circle::new(
                    (cx, cy),
                    r.min(6),
                    PALETTE[k % PALETTE.len()].filled(),
                ))?,
                Swatch::Limit => arrow(c, (cx, y + 1), line_h - 2, BLACK)?,
                Swatch::Tick(k) => {
                    let color = PALETTE[k % PALETTE.len()];
                    c.draw(&PathElement::new(
                        [(cx, y), (cx, y + line_h)],
                        color.stroke_width(2),
                    ))?
                }
                Swatch::Square(k) => c.draw(&Rectangle::new(
                    [(x + 4, y + 2), (x + 18, y + line_h - 2)],
                    PALETTE[k % PALETTE.len()].filled(),
                ))?,
                Swatch::Floor => triangle(c, (cx, cy), BLACK)?,
            }
            c.layout.furniture.push(swatch);
            c.text_at(text, (x + 28, y), LEGEND, BLACK, LabelKind::Legend)?;
        }
        Ok(())
    }
}

fn round(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// Draws and records a polyline, then empties it.
fn flush<DB: DrawingBackend>(
    c: &mut Canvas<'_, DB>,
    path: &mut Vec<(i32, i32)>,
    color: RGBColor,
) -> io::Result<()> {
    if path.len() > 1 {
        c.draw(&PathElement::new(path.clone(), color.stroke_width(2)))?;
        c.layout.points.extend(path.iter().copied());
    }
    path.clear();
    Ok(())
}

/// An open triangle pointing down at `p`: a value drawn at the axis floor.
fn triangle<DB: DrawingBackend>(
    c: &mut Canvas<'_, DB>,
    (x, y): (i32, i32),
    color: RGBColor,
) -> io::Result<()> {
    let pts = vec![(x - 5, y - 4), (x + 5, y - 4), (x, y + 4), (x - 5, y - 4)];
    c.draw(&PathElement::new(pts, color.stroke_width(2)))
}

/// An upper limit at `(x, y)`: a bar there and an arrow `down` pixels long
/// pointing down from it.
fn arrow<DB: DrawingBackend>(
    c: &mut Canvas<'_, DB>,
    (x, y): (i32, i32),
    down: i32,
    color: RGBColor,
) -> io::Result<()> {
    let stroke = color.stroke_width(2);
    let tip = y + down;
    c.draw(&PathElement::new([(x - 6, y), (x + 6, y)], stroke))?;
    c.draw(&PathElement::new([(x, y), (x, tip)], stroke))?;
    let head = down.min(5);
    c.draw(&PathElement::new(
        [(x - head, tip - head), (x, tip), (x + head, tip - head)],
        stroke,
    ))
}

/// The density raster in the part of the plot area its ranges cover.
fn density<DB: DrawingBackend>(
    c: &mut Canvas<'_, DB>,
    d: &Density,
    plot: Rect,
    xs: &Scale,
    ys: &Scale,
) -> io::Result<()> {
    let (x0, x1) = (xs.px(d.x.0).round() as i32, xs.px(d.x.1).round() as i32);
    let (y1, y0) = (ys.px(d.y.0).round() as i32, ys.px(d.y.1).round() as i32);
    let rect = Rect {
        x0: x0.max(plot.x0),
        y0: y0.max(plot.y0),
        x1: (x1 + 1).min(plot.x1),
        y1: (y1 + 1).min(plot.y1),
    };
    if rect.w() <= 0 || rect.h() <= 0 {
        return Err(plot_err("density outside the axis ranges"));
    }
    c.image(
        Image {
            rect,
            w: d.nx as u32,
            h: d.ny as u32,
            rgb: d.rgb(),
        },
        plot,
    )
}
