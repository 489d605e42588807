//! Drawing a [`Heatmap`]: a field as an image of cells with its axes, ticks and
//! a colour bar of its scale.
//!
//! The image size follows the field: cells are `scale` pixels, and at least
//! enough that the map's longer side is [`MIN_SIDE`] pixels, so that a small
//! field still has room for its ticks; the title wraps to the image width.

use super::layout::{LabelKind, Rect};
use super::ticks::ticks;
use super::{Canvas, Draw, Image, measure, render, title};
use plotters::prelude::*;
use std::io;
use std::path::Path;

const TITLE: u32 = 20;
const AXIS: u32 = 16;
const TICK: u32 = 14;
const MARGIN: i32 = 12;
const BAR: i32 = 18;
/// Gap between the map and the x tick labels (see the chart's).
const BELOW: i32 = 10;
/// Smallest length in pixels of the map's longer side.
pub const MIN_SIDE: u32 = 360;

/// Colour maps for [`Heatmap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColorMap {
    /// Blue–white–red, centred on zero: signed fields.
    Diverging,
    /// Dark to bright: non-negative fields such as spectra.
    Sequential,
}

/// A 2D field drawn as coloured cells, row 0 at the bottom.
#[derive(Debug, Clone)]
pub struct Heatmap {
    /// Title above the map.
    pub title: String,
    /// Values in row-major order, `nx * ny` of them.
    pub values: Vec<f64>,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Colour map.
    pub colormap: ColorMap,
    /// Pixels per cell side (at least 1; raised for small fields).
    pub scale: u32,
    /// x and y ranges the map covers (data units); `None`: cell indices.
    pub extent: Option<((f64, f64), (f64, f64))>,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// What the colours measure, written along the colour bar.
    pub value_label: String,
}

/// Where the pieces of a heat map go.
struct Geometry {
    size: (u32, u32),
    map: Rect,
    bar: Rect,
    /// Left edge of the colour bar's description.
    value_x: i32,
}

impl Heatmap {
    /// A map of `values` (`nx * ny`, row-major, row 0 at the bottom), cells of
    /// 4 pixels, axes in cell indices.
    pub fn new(
        title: impl Into<String>,
        values: Vec<f64>,
        (nx, ny): (usize, usize),
        colormap: ColorMap,
    ) -> Self {
        Self {
            title: title.into(),
            values,
            nx,
            ny,
            colormap,
            scale: 4,
            extent: None,
            x_label: "x (cells)".into(),
            y_label: "y (cells)".into(),
            value_label: String::new(),
        }
    }

    /// The map spanning `x` × `y` in data units, with its axis labels.
    pub fn with_axes(
        mut self,
        x: (f64, f64),
        y: (f64, f64),
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        self.extent = Some((x, y));
        self.x_label = x_label.into();
        self.y_label = y_label.into();
        self
    }

    /// Colour of a value given the data range.
    fn color(&self, v: f64, lo: f64, hi: f64) -> [u8; 3] {
        if !v.is_finite() {
            return [0; 3];
        }
        match self.colormap {
            ColorMap::Diverging => {
                let m = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
                let t = (v / m).clamp(-1.0, 1.0);
                let (r, g, b) = if t < 0.0 {
                    let s = 1.0 + t;
                    (0.23 + 0.77 * s, 0.30 + 0.70 * s, 0.75 + 0.25 * s)
                } else {
                    (1.0 - 0.29 * t, 1.0 - 0.85 * t, 1.0 - 0.85 * t)
                };
                [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
            }
            ColorMap::Sequential => {
                let t = if hi > lo {
                    ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let r = (255.0 * (1.5 * t).min(1.0)) as u8;
                let g = (255.0 * (1.5 * t - 0.5).clamp(0.0, 1.0)) as u8;
                let b = (255.0 * (0.4 + 0.6 * (3.0 * t - 2.0).clamp(0.0, 1.0)) * t.sqrt()) as u8;
                [r, g, b]
            }
        }
    }

    /// The colour scale's range: the data's, symmetric about 0 when diverging.
    fn value_range(&self) -> (f64, f64) {
        let finite = self.values.iter().copied().filter(|v| v.is_finite());
        let lo = finite.clone().fold(f64::INFINITY, f64::min);
        let hi = finite.fold(f64::NEG_INFINITY, f64::max);
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        match self.colormap {
            ColorMap::Diverging => {
                let m = lo.abs().max(hi.abs());
                if m > 0.0 { (-m, m) } else { (-1.0, 1.0) }
            }
            ColorMap::Sequential if hi > lo => (lo, hi),
            ColorMap::Sequential => (lo, lo + 1.0),
        }
    }

    fn axis_ranges(&self) -> ((f64, f64), (f64, f64)) {
        self.extent
            .unwrap_or(((0.0, self.nx as f64), (0.0, self.ny as f64)))
    }

    fn geometry(&self) -> Geometry {
        let s = self
            .scale
            .max(1)
            .max(MIN_SIDE.div_ceil(self.nx.max(self.ny) as u32));
        let (mw, mh) = ((self.nx as u32 * s) as i32, (self.ny as u32 * s) as i32);
        let line_h = measure("Ag", TICK).1;
        let axis_h = measure("Ag", AXIS).1;
        let (_, yr) = self.axis_ranges();
        let (lo, hi) = self.value_range();
        let widest = |r: (f64, f64)| {
            ticks(r.0, r.1, false, 8)
                .iter()
                .map(|(_, l)| measure(l, TICK).0)
                .max()
                .unwrap_or(0)
        };
        let left = MARGIN + axis_h + 8 + widest(yr) + 8;
        let bar_labels = 8 + widest((lo, hi)) + 8;
        let right = 24 + BAR + bar_labels + axis_h + MARGIN;
        let w = (left + mw + right).max(420);
        let lines = super::wrap_measured(&self.title, TITLE, w - 2 * MARGIN).len() as i32;
        let top = MARGIN + lines * (measure("Ag", TITLE).1 + 4) + 8 + line_h / 2;
        let map = Rect::at(left, top, mw, mh);
        let h = map.y1 + BELOW + line_h + 6 + axis_h + MARGIN;
        let bar = Rect::at(map.x1 + 24, map.y0, BAR, mh);
        Geometry {
            size: (w as u32, h as u32),
            map,
            bar,
            value_x: bar.x1 + bar_labels,
        }
    }

    fn check(&self) -> io::Result<()> {
        if self.values.len() != self.nx * self.ny || self.nx == 0 || self.ny == 0 {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "heat map size mismatch",
            ));
        }
        Ok(())
    }

    /// Writes the map as PNG or SVG (by extension), atomically.
    pub fn save(&self, path: &Path) -> io::Result<()> {
        self.check()?;
        render(path, self.geometry().size, self).map(drop)
    }

    /// Draws the map (as a PNG, in memory) and returns where everything went.
    pub fn layout(&self) -> io::Result<super::Layout> {
        self.check()?;
        super::draw_bitmap(self.geometry().size, self).map(|(_, l)| l)
    }
}

impl Draw for Heatmap {
    fn draw<DB: DrawingBackend>(&self, c: &mut Canvas<'_, DB>) -> io::Result<()> {
        let g = self.geometry();
        let (map, bar) = (g.map, g.bar);
        let w = g.size.0 as i32;
        title(c, &self.title, TITLE, (MARGIN, w - 2 * MARGIN), MARGIN)?;
        let (lo, hi) = self.value_range();
        let mut rgb = Vec::with_capacity(self.values.len() * 3);
        for j in (0..self.ny).rev() {
            for i in 0..self.nx {
                rgb.extend(self.color(self.values[j * self.nx + i], lo, hi));
            }
        }
        c.image(
            Image {
                rect: map,
                w: self.nx as u32,
                h: self.ny as u32,
                rgb,
            },
            map,
        )?;
        let steps = 256;
        let bar_rgb = (0..steps)
            .rev()
            .flat_map(|k| self.color(lo + (hi - lo) * k as f64 / (steps - 1) as f64, lo, hi))
            .collect();
        c.image(
            Image {
                rect: bar,
                w: 1,
                h: steps as u32,
                rgb: bar_rgb,
            },
            bar,
        )?;
        c.layout.plots.push(map);
        c.layout.furniture.push(bar);
        for r in [map, bar] {
            c.draw(&Rectangle::new([(r.x0, r.y0), (r.x1, r.y1)], BLACK))?;
        }
        let (xr, yr) = self.axis_ranges();
        let px = |v: f64| map.x0 as f64 + (v - xr.0) / (xr.1 - xr.0) * (map.w() - 1) as f64;
        let py = |v: f64, r: (f64, f64), a: Rect| {
            (a.y1 - 1) as f64 - (v - r.0) / (r.1 - r.0) * (a.h() - 1) as f64
        };
        let x_count = ((map.w() / 70) as usize).clamp(2, 8);
        let y_count = ((map.h() / 40) as usize).clamp(2, 8);
        let mut last_right = i32::MIN;
        for (v, l) in ticks(xr.0, xr.1, false, x_count) {
            let x = px(v) as i32;
            let (tw, th) = c.measure(&l, TICK);
            let r = Rect::at(x - tw / 2, map.y1 + BELOW, tw, th);
            if r.x0 < last_right + 6 {
                continue;
            }
            last_right = r.x1;
            c.draw(&PathElement::new([(x, map.y1), (x, map.y1 + 4)], BLACK))?;
            c.text(&l, r, TICK, BLACK, LabelKind::Tick, false)?;
        }
        for (area, range, x_side) in [(map, yr, -1), (bar, (lo, hi), 1)] {
            let count = if x_side < 0 { y_count } else { y_count.min(6) };
            for (v, l) in ticks(range.0, range.1, false, count) {
                let y = py(v, range, area) as i32;
                let (tw, th) = c.measure(&l, TICK);
                let (x, r) = if x_side < 0 {
                    (area.x0, Rect::at(area.x0 - 8 - tw, y - th / 2, tw, th))
                } else {
                    (area.x1, Rect::at(area.x1 + 8, y - th / 2, tw, th))
                };
                c.draw(&PathElement::new([(x, y), (x + 4 * x_side, y)], BLACK))?;
                c.text(&l, r, TICK, BLACK, LabelKind::Tick, false)?;
            }
        }
        let line_h = c.measure("Ag", TICK).1;
        let (tw, th) = c.measure(&self.x_label, AXIS);
        let r = Rect::at(
            (map.x0 + map.x1 - tw) / 2,
            map.y1 + BELOW + line_h + 4,
            tw,
            th,
        );
        c.text(&self.x_label, r, AXIS, BLACK, LabelKind::AxisTitle, false)?;
        let (tw, th) = c.measure(&self.y_label, AXIS);
        let r = Rect::at(MARGIN, (map.y0 + map.y1 - tw) / 2, th, tw);
        c.text(&self.y_label, r, AXIS, BLACK, LabelKind::AxisTitle, true)?;
        if !self.value_label.is_empty() {
            let (tw, th) = c.measure(&self.value_label, AXIS);
            let r = Rect::at(g.value_x, (bar.y0 + bar.y1 - tw) / 2, th, tw);
            c.text(
                &self.value_label,
                r,
                AXIS,
                BLACK,
                LabelKind::AxisTitle,
                true,
            )?;
        }
        Ok(())
    }
}
