//! The geometry a figure was drawn with, for checking it.
//!
//! Drawing a chart or a heat map fills a [`Layout`]: the plot area, the box of
//! every text label as the font metrics give it, the pixel of every data point
//! drawn, and the boxes of the other furniture (legend swatches, colour bar,
//! rasters). [`Layout::problems`] lists what a reader would see as a defect: a
//! point outside the plot area, a label off the image, on the plot area or on
//! another label, a raster spilling out of its area.

/// A pixel rectangle, `x0 ≤ x < x1`, `y0 ≤ y < y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    /// Left edge.
    pub x0: i32,
    /// Top edge.
    pub y0: i32,
    /// Right edge (exclusive).
    pub x1: i32,
    /// Bottom edge (exclusive).
    pub y1: i32,
}

impl Rect {
    /// The rectangle at `(x, y)` of size `w × h`.
    pub fn at(x: i32, y: i32, w: i32, h: i32) -> Self {
        Self {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        }
    }

    /// Width.
    pub fn w(&self) -> i32 {
        self.x1 - self.x0
    }

    /// Height.
    pub fn h(&self) -> i32 {
        self.y1 - self.y0
    }

    /// True when the two share a pixel.
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// True when `o` lies wholly inside.
    pub fn contains(&self, o: &Rect) -> bool {
        o.x0 >= self.x0 && o.x1 <= self.x1 && o.y0 >= self.y0 && o.y1 <= self.y1
    }

    /// True when the pixel `(x, y)` is inside.
    pub fn holds(&self, (x, y): (i32, i32)) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }
}

/// What a label is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LabelKind {
    /// The figure's title.
    Title,
    /// An axis or colour-bar description.
    AxisTitle,
    /// A tick value.
    Tick,
    /// A legend entry.
    Legend,
    /// The text of a vertical marker.
    Marker,
}

/// One text label as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The text.
    pub text: String,
    /// Its box.
    pub rect: Rect,
    /// What it is.
    pub kind: LabelKind,
}

/// Everything a figure drew, in pixels of its image.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Layout {
    /// Image width and height.
    pub size: (u32, u32),
    /// The plot areas (one for a chart or a heat map; the colour bar is not one).
    pub plots: Vec<Rect>,
    /// Every label.
    pub labels: Vec<Label>,
    /// The pixel of every data point drawn (line vertices and dots).
    pub points: Vec<(i32, i32)>,
    /// Rasters (heat-map cells, densities), each with the plot area it belongs in.
    pub rasters: Vec<(Rect, Rect)>,
    /// Other boxes that must stay off the plot areas and the labels: legend
    /// swatches, the colour bar.
    pub furniture: Vec<Rect>,
}

impl Layout {
    /// Records a label.
    pub fn label(&mut self, text: &str, rect: Rect, kind: LabelKind) {
        self.labels.push(Label {
            text: text.to_string(),
            rect,
            kind,
        });
    }

    /// What is wrong with the layout, one line each; empty when nothing is.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let image = Rect::at(0, 0, self.size.0 as i32, self.size.1 as i32);
        for &p in &self.points {
            if !self.plots.iter().any(|r| r.holds(p)) {
                out.push(format!("data point {p:?} outside the plot area"));
            }
        }
        for (r, area) in &self.rasters {
            if !area.contains(r) {
                out.push(format!("raster {r:?} outside its plot area {area:?}"));
            }
        }
        for (i, l) in self.labels.iter().enumerate() {
            if !image.contains(&l.rect) {
                out.push(format!(
                    "label {:?} at {:?} cut off by the image edge",
                    l.text, l.rect
                ));
            }
            if let Some(p) = self.plots.iter().find(|p| p.overlaps(&l.rect)) {
                out.push(format!(
                    "label {:?} at {:?} on the plot area {p:?}",
                    l.text, l.rect
                ));
            }
            for m in &self.labels[i + 1..] {
                if l.rect.overlaps(&m.rect) {
                    out.push(format!(
                        "labels {:?} at {:?} and {:?} at {:?} overlap",
                        l.text, l.rect, m.text, m.rect
                    ));
                }
            }
            if let Some(f) = self.furniture.iter().find(|f| f.overlaps(&l.rect)) {
                out.push(format!("label {:?} at {:?} on {f:?}", l.text, l.rect));
            }
        }
        for f in &self.furniture {
            if let Some(p) = self.plots.iter().find(|p| p.overlaps(f)) {
                out.push(format!("box {f:?} on the plot area {p:?}"));
            }
        }
        out
    }
}
