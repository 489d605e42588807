//! Figures: line and scatter charts, density rasters and heat maps, as PNG or SVG.
//!
//! Text is drawn with DejaVu Sans embedded in the binary through plotters'
//! pure-Rust `ab_glyph` path, so no system font library is needed. Plotters is
//! used as a drawing backend only: this layer places everything itself, in
//! pixels, from the font metrics, and records what it placed in a [`Layout`]
//! that [`Figure::layout`] and [`Heatmap::layout`] return for checking.
//!
//! The placement rules keep text off the data: the title (wrapped to the image
//! width), the marker labels (in as many rows as they need) sit above the plot
//! area; tick labels, axis titles and the legend (in rows) sit below and beside
//! it; a heat map's colour bar sits to its right. Lines are clipped to the plot
//! area and dots outside it are not drawn. Logarithmic axes are drawn in
//! `log10` of the data with ticks at round values ([`ticks`]); a value ≤ 0 on a
//! log axis is drawn as an open triangle on the axis floor, and the legend says
//! so. Error bars are clipped to the plot area like lines (on a log axis a bar
//! reaching zero or below runs to the axis floor); an upper limit is a bar at its
//! value with an arrow pointing down. Rasters (heat maps, densities) are drawn as one image: blitted into a
//! PNG, embedded as a PNG in an SVG, so neither grows with the cell count.

mod chart;
mod heatmap;
pub mod layout;
pub mod ticks;

pub use heatmap::{ColorMap, Heatmap};
pub use layout::{Label, LabelKind, Layout, Rect};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::io;
use std::path::Path;
use std::sync::OnceLock;

const FONT: &str = "sans-serif";

/// Colours used in order for series without an explicit colour.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn ensure_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        // The embedded font is a valid TrueType file; a failure here would be a
        // packaging bug, and plotters then reports missing glyphs when drawing.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

fn plot_err<E: std::fmt::Debug>(e: E) -> io::Error {
    io::Error::other(format!("drawing failed: {e:?}"))
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A polyline through the points in order.
    Line,
    /// Filled dots of the given radius in pixels.
    Dots(u32),
    /// A polyline with dots at the points.
    LineDots(u32),
    /// Upper limits: each point an open arrow pointing down from its value, the
    /// bound on a quantity the data do not resolve.
    UpperLimits,
}

/// One data series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry; `None` keeps the series out of the legend.
    pub label: Option<String>,
    /// The points, in data coordinates.
    pub points: Vec<(f64, f64)>,
    /// How to draw it.
    pub style: Style,
    /// Palette index (wraps around).
    pub color: usize,
    /// Measured on the right-hand y axis ([`Figure::y2_label`]).
    pub right: bool,
    /// Vertical error bars: the half-width at each point (empty: none).
    pub y_err: Vec<f64>,
}

impl Series {
    /// A line series.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self {
            label: Some(label.into()),
            points,
            style: Style::Line,
            color,
            right: false,
            y_err: Vec::new(),
        }
    }

    /// A scatter series of dots with radius `radius` pixels.
    pub fn dots(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        color: usize,
        radius: u32,
    ) -> Self {
        Self {
            style: Style::Dots(radius),
            ..Self::line(label, points, color)
        }
    }

    /// Upper limits at `points` ([`Style::UpperLimits`]).
    pub fn upper_limits(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self {
            style: Style::UpperLimits,
            ..Self::line(label, points, color)
        }
    }

    /// Draws a vertical error bar of half-width `y_err[i]` at point `i`.
    pub fn with_y_err(mut self, y_err: Vec<f64>) -> Self {
        self.y_err = y_err;
        self
    }

    /// Keeps the series out of the legend.
    pub fn unlabelled(mut self) -> Self {
        self.label = None;
        self
    }

    /// Draws the series as line with dots.
    pub fn with_dots(mut self, radius: u32) -> Self {
        self.style = Style::LineDots(radius);
        self
    }

    /// Measures the series on the right-hand y axis.
    pub fn on_right(mut self) -> Self {
        self.right = true;
        self
    }
}

/// A vertical line on the plot, e.g. a located transition.
#[derive(Debug, Clone)]
pub struct Marker {
    /// Position on the x axis (data coordinates).
    pub x: f64,
    /// Short text written above the plot area at the line (empty: none).
    pub label: String,
    /// Palette index.
    pub color: usize,
    /// Fraction of the plot height the line spans from the bottom: 1 for a full
    /// line, a few percent for a tick.
    pub height: f64,
    /// Legend entry of the marker's kind; markers with the same text share one.
    pub legend: Option<String>,
}

/// A 2D histogram of points drawn as an image under a chart's series: each
/// cell's colour is its layer's (the layer with most counts in the cell), its
/// intensity `log(1 + n)` of the count scaled to the largest.
///
/// Points can be counted as they come without knowing their y range first: a
/// point above the range doubles it, merging rows in pairs (exact, since each
/// new row is the union of two old ones), and [`Density::crop`] drops the
/// empty rows on top at the end.
#[derive(Debug, Clone)]
pub struct Density {
    /// x range covered (data coordinates, linear).
    pub x: (f64, f64),
    /// y range covered.
    pub y: (f64, f64),
    /// Columns.
    pub nx: usize,
    /// Rows, row 0 at the bottom.
    pub ny: usize,
    /// Per layer: palette index, legend entry, counts (`nx * ny`, row-major).
    pub layers: Vec<(usize, Option<String>, Vec<u32>)>,
}

impl Density {
    /// An empty histogram with one layer per `(colour, legend)`.
    pub fn new(
        x: (f64, f64),
        y: (f64, f64),
        (nx, ny): (usize, usize),
        layers: Vec<(usize, Option<String>)>,
    ) -> Self {
        let (nx, ny) = (nx.max(1), ny.max(1));
        Self {
            x,
            y,
            nx,
            ny,
            layers: layers
                .into_iter()
                .map(|(c, l)| (c, l, vec![0; nx * ny]))
                .collect(),
        }
    }

    /// Counts the point `(x, y)` in `layer`, doubling the y range as often as
    /// it takes to hold `y`; points outside the x range, below the y range or
    /// not finite are not counted.
    pub fn add(&mut self, layer: usize, x: f64, y: f64) {
        while y.is_finite() && y > self.y.1 {
            self.double_y();
        }
        let cell = |v: f64, (lo, hi): (f64, f64), n: usize| {
            let t = (v - lo) / (hi - lo);
            (0.0..=1.0)
                .contains(&t)
                .then(|| ((t * n as f64) as usize).min(n - 1))
        };
        if let (Some(i), Some(j), Some(l)) = (
            cell(x, self.x, self.nx),
            cell(y, self.y, self.ny),
            self.layers.get_mut(layer),
        ) {
            l.2[j * self.nx + i] += 1;
        }
    }

    fn double_y(&mut self) {
        let (nx, ny) = (self.nx, self.ny);
        for (_, _, counts) in &mut self.layers {
            for j in 0..ny {
                for i in 0..nx {
                    let v = if 2 * j < ny {
                        let lower = counts[2 * j * nx + i];
                        let upper = counts.get((2 * j + 1) * nx + i).copied().unwrap_or(0);
                        lower + upper
                    } else {
                        0
                    };
                    counts[j * nx + i] = v;
                }
            }
        }
        self.y.1 = self.y.0 + 2.0 * (self.y.1 - self.y.0);
    }

    /// Drops the empty rows above the highest count (keeping at least one row).
    pub fn crop(&mut self) {
        let used = (0..self.ny)
            .rev()
            .find(|&j| {
                self.layers
                    .iter()
                    .any(|l| l.2[j * self.nx..(j + 1) * self.nx].iter().any(|&n| n > 0))
            })
            .map_or(1, |j| j + 1);
        self.y.1 = self.y.0 + (self.y.1 - self.y.0) * used as f64 / self.ny as f64;
        self.ny = used;
        for l in &mut self.layers {
            l.2.truncate(used * self.nx);
        }
    }

    /// The RGB image, top row first.
    fn rgb(&self) -> Vec<u8> {
        let max = self
            .layers
            .iter()
            .flat_map(|l| l.2.iter().copied())
            .max()
            .unwrap_or(0);
        let scale = (1.0 + max as f64).ln().max(f64::MIN_POSITIVE);
        let mut out = Vec::with_capacity(self.nx * self.ny * 3);
        for j in (0..self.ny).rev() {
            for i in 0..self.nx {
                let k = j * self.nx + i;
                let (color, n) = self
                    .layers
                    .iter()
                    .map(|l| (l.0, l.2[k]))
                    .max_by_key(|l| l.1)
                    .unwrap_or((0, 0));
                let rgb = if n == 0 {
                    [255; 3]
                } else {
                    // Single counts stay visible: intensity from 0.3 up.
                    let t = 0.3 + 0.7 * (1.0 + n as f64).ln() / scale;
                    let RGBColor(r, g, b) = PALETTE[color % PALETTE.len()];
                    // Towards black above t = 0.8 so that dense cells stand out.
                    let dark = ((t - 0.8) / 0.2).clamp(0.0, 1.0) * 0.6;
                    [r, g, b].map(|c| {
                        let v = 255.0 * (1.0 - t) + c as f64 * t;
                        (v * (1.0 - dark)) as u8
                    })
                };
                out.extend(rgb);
            }
        }
        out
    }
}

/// A chart with any number of series.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Right-hand y-axis label: the axis is drawn when a series is on it.
    pub y2_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// Fixed x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// The data.
    pub series: Vec<Series>,
    /// A density raster drawn under the series.
    pub density: Option<Density>,
    /// Vertical markers.
    pub markers: Vec<Marker>,
    /// Size in pixels.
    pub size: (u32, u32),
}

impl Figure {
    /// An empty 1000 × 650 chart.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            y2_label: String::new(),
            x_log: false,
            y_log: false,
            x_range: None,
            y_range: None,
            series: Vec::new(),
            density: None,
            markers: Vec::new(),
            size: (1000, 650),
        }
    }

    /// Log–log axes (the work-precision layout).
    pub fn log_log(mut self) -> Self {
        self.x_log = true;
        self.y_log = true;
        self
    }

    /// Adds a series.
    pub fn push(&mut self, series: Series) {
        self.series.push(series);
    }

    /// Writes the chart to `path`: SVG if it ends in `.svg`, otherwise PNG. The file
    /// is drawn into memory and written atomically.
    pub fn save(&self, path: &Path) -> io::Result<()> {
        render(path, self.size, self).map(drop)
    }

    /// Draws the chart (as a PNG, in memory) and returns where everything went.
    pub fn layout(&self) -> io::Result<Layout> {
        draw_bitmap(self.size, self).map(|(_, l)| l)
    }
}

/// A figure of either kind, for a function that draws a chart or a map
/// depending on its input.
#[derive(Debug, Clone)]
pub enum Plot {
    /// A chart.
    Chart(Figure),
    /// A heat map.
    Map(Heatmap),
}

impl Plot {
    /// Writes the figure to `path` (PNG or SVG by extension), atomically.
    pub fn save(&self, path: &Path) -> io::Result<()> {
        match self {
            Plot::Chart(f) => f.save(path),
            Plot::Map(m) => m.save(path),
        }
    }

    /// The layout, as [`Figure::layout`] and [`Heatmap::layout`].
    pub fn layout(&self) -> io::Result<Layout> {
        match self {
            Plot::Chart(f) => f.layout(),
            Plot::Map(m) => m.layout(),
        }
    }
}

/// An RGB image to place at a rectangle, scaled to it without smoothing.
struct Image {
    rect: Rect,
    w: u32,
    h: u32,
    rgb: Vec<u8>,
}

impl Image {
    /// The image resampled (nearest cell) to its rectangle's pixel size.
    fn resampled(&self) -> Vec<u8> {
        let (rw, rh) = (self.rect.w().max(1) as usize, self.rect.h().max(1) as usize);
        let mut out = Vec::with_capacity(rw * rh * 3);
        for y in 0..rh {
            let sy = y * self.h as usize / rh;
            for x in 0..rw {
                let sx = x * self.w as usize / rw;
                let k = 3 * (sy * self.w as usize + sx);
                out.extend_from_slice(&self.rgb[k..k + 3]);
            }
        }
        out
    }
}

/// A drawing area with the layout it records: every drawing call of the charts
/// and maps goes through here, so what is recorded is what is drawn.
struct Canvas<'a, DB: DrawingBackend> {
    root: &'a DrawingArea<DB, Shift>,
    layout: Layout,
    /// Images kept for embedding (SVG); `None` blits them at once (bitmap).
    deferred: Option<Vec<Image>>,
}

impl<DB: DrawingBackend> Canvas<'_, DB> {
    fn style(size: u32, color: RGBColor, rotated: bool) -> TextStyle<'static> {
        let font = (FONT, size).into_font();
        TextStyle {
            font: if rotated {
                font.transform(FontTransform::Rotate270)
            } else {
                font
            },
            color: color.to_backend_color(),
            pos: Pos::new(HPos::Center, VPos::Center),
        }
    }

    /// Width and height of `text` at `size` points.
    fn measure(&self, text: &str, size: u32) -> (i32, i32) {
        measure(text, size)
    }

    /// Draws `text` centred in `rect` (read bottom to top when `rotated`) and
    /// records it.
    fn text(
        &mut self,
        text: &str,
        rect: Rect,
        size: u32,
        color: RGBColor,
        kind: LabelKind,
        rotated: bool,
    ) -> io::Result<()> {
        let centre = ((rect.x0 + rect.x1) / 2, (rect.y0 + rect.y1) / 2);
        self.root
            .draw(&Text::new(
                text.to_string(),
                centre,
                Self::style(size, color, rotated),
            ))
            .map_err(plot_err)?;
        self.layout.label(text, rect, kind);
        Ok(())
    }

    /// Draws `text` with its top-left corner at `(x, y)`; returns its box.
    fn text_at(
        &mut self,
        text: &str,
        (x, y): (i32, i32),
        size: u32,
        color: RGBColor,
        kind: LabelKind,
    ) -> io::Result<Rect> {
        let (w, h) = self.measure(text, size);
        let rect = Rect::at(x, y, w, h);
        self.text(text, rect, size, color, kind, false)?;
        Ok(rect)
    }

    fn draw<E>(&self, element: &E) -> io::Result<()>
    where
        for<'b> &'b E: plotters::element::PointCollection<'b, (i32, i32)>,
        E: plotters::element::Drawable<DB>,
    {
        self.root.draw(element).map_err(plot_err)
    }

    /// Places an image in `rect` inside the plot area `area`.
    fn image(&mut self, image: Image, area: Rect) -> io::Result<()> {
        self.layout.rasters.push((image.rect, area));
        match &mut self.deferred {
            Some(list) => list.push(image),
            None => {
                let pixels = image.resampled();
                let (w, h) = (image.rect.w() as u32, image.rect.h() as u32);
                if let Some(el) = BitMapElement::<_>::with_owned_buffer(
                    (image.rect.x0, image.rect.y0),
                    (w, h),
                    pixels,
                ) {
                    self.root.draw(&el).map_err(plot_err)?;
                }
            }
        }
        Ok(())
    }
}

/// Width and height of `text` at `size` points, from the font metrics.
fn measure(text: &str, size: u32) -> (i32, i32) {
    ensure_font();
    (FONT, size)
        .into_font()
        .box_size(text)
        .map_or((0, 0), |(w, h)| (w as i32, h as i32))
}

/// Words of `text` in lines no wider than `width` at `size` points.
fn wrap_measured(text: &str, size: u32, width: i32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if measure(&format!("{line} {word}"), size).0 <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// Draws the title's lines centred from `top` inside `width`; returns the
/// bottom of the last line.
fn title<DB: DrawingBackend>(
    c: &mut Canvas<'_, DB>,
    text: &str,
    size: u32,
    (left, width): (i32, i32),
    top: i32,
) -> io::Result<i32> {
    let mut y = top;
    for line in wrap_measured(text, size, width) {
        let (w, h) = c.measure(&line, size);
        let x = (left + (width - w) / 2).max(0);
        c.text(
            &line,
            Rect::at(x, y, w, h),
            size,
            BLACK,
            LabelKind::Title,
            false,
        )?;
        y += h + 4;
    }
    Ok(y)
}

/// Something drawn onto any plotters backend through a [`Canvas`].
trait Draw {
    fn draw<DB: DrawingBackend>(&self, canvas: &mut Canvas<'_, DB>) -> io::Result<()>;
}

fn draw_bitmap<D: Draw>((w, h): (u32, u32), item: &D) -> io::Result<(Vec<u8>, Layout)> {
    ensure_font();
    let mut pixels = vec![0u8; (w * h * 3) as usize];
    let layout = {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        let mut canvas = start(&root, (w, h))?;
        item.draw(&mut canvas)?;
        root.present().map_err(plot_err)?;
        canvas.layout
    };
    Ok((pixels, layout))
}

fn start<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    size: (u32, u32),
) -> io::Result<Canvas<'_, DB>> {
    root.fill(&WHITE).map_err(plot_err)?;
    Ok(Canvas {
        root,
        layout: Layout {
            size,
            ..Layout::default()
        },
        deferred: None,
    })
}

/// Draws `item` into memory at `(w, h)` pixels and writes it atomically to `path`:
/// SVG if the path ends in `.svg`, otherwise PNG.
fn render<D: Draw>(path: &Path, (w, h): (u32, u32), item: &D) -> io::Result<Layout> {
    ensure_font();
    if is_svg(path) {
        let mut text = String::new();
        let (layout, images) = {
            let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
            let mut canvas = start(&root, (w, h))?;
            canvas.deferred = Some(Vec::new());
            item.draw(&mut canvas)?;
            root.present().map_err(plot_err)?;
            (canvas.layout, canvas.deferred.unwrap_or_default())
        };
        let text = embed_images(text, &images)?;
        super::write_atomic(path, text.as_bytes())?;
        Ok(layout)
    } else {
        let (pixels, layout) = draw_bitmap((w, h), item)?;
        super::write_atomic(path, &png_bytes(&pixels, w, h)?)?;
        Ok(layout)
    }
}

/// Puts the images into the SVG right after its background, so that they lie
/// under everything else as they do in a bitmap.
fn embed_images(svg: String, images: &[Image]) -> io::Result<String> {
    if images.is_empty() {
        return Ok(svg);
    }
    let mut tags = String::new();
    for im in images {
        let png = png_bytes(&im.rgb, im.w, im.h)?;
        tags.push_str(&format!(
            "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" \
             style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>\n",
            im.rect.x0,
            im.rect.y0,
            im.rect.w(),
            im.rect.h(),
            base64(&png)
        ));
    }
    // The first element is the white background `fill` drew.
    let at = svg
        .find("<rect")
        .and_then(|i| svg[i..].find("/>").map(|j| i + j + 2))
        .unwrap_or(svg.len());
    Ok(format!("{}\n{}{}", &svg[..at], tags, &svg[at..]))
}

fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn is_svg(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
}

fn png_bytes(rgb: &[u8], w: u32, h: u32) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Best);
        encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = encoder.write_header().map_err(plot_err)?;
        writer.write_image_data(rgb).map_err(plot_err)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_and_svg_are_written_with_text() {
        let dir = std::env::temp_dir().join(format!("shaken-plot-{}", std::process::id()));
        let mut fig = Figure::new("test", "x", "y").log_log();
        fig.push(Series::line("a", vec![(1.0, 1.0), (10.0, 100.0)], 0).with_dots(3));
        fig.markers.push(Marker {
            x: 3.0,
            label: "m".into(),
            color: 1,
            height: 1.0,
            legend: None,
        });
        fig.save(&dir.join("f.png")).unwrap();
        fig.save(&dir.join("f.svg")).unwrap();
        let png = std::fs::read(dir.join("f.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(dir.join("f.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("<text") && svg.contains("test"));
        let map = Heatmap::new(
            "field",
            vec![-1.0, 0.0, 0.5, 1.0],
            (2, 2),
            ColorMap::Diverging,
        );
        map.save(&dir.join("m.png")).unwrap();
        map.save(&dir.join("m.svg")).unwrap();
        let svg = std::fs::read_to_string(dir.join("m.svg")).unwrap();
        assert!(svg.contains("data:image/png;base64,"));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn base64_pads() {
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
    }

    #[test]
    fn density_counts_into_cells() {
        let mut d = Density::new((0.0, 1.0), (0.0, 1.0), (2, 2), vec![(0, None)]);
        d.add(0, 0.1, 0.9);
        d.add(0, 1.0, 0.0);
        d.add(0, 2.0, 0.0);
        assert_eq!(d.layers[0].2, [0, 1, 1, 0]);
        assert_eq!(d.rgb().len(), 12);
        // Growing: 3.5 doubles [0, 1] twice; the rows merge in pairs.
        d.add(0, 0.9, 3.5);
        assert_eq!(d.y, (0.0, 4.0));
        assert_eq!(d.layers[0].2, [1, 1, 0, 1]);
        d.crop();
        assert_eq!((d.ny, d.y), (2, (0.0, 4.0)));
        let mut e = Density::new((0.0, 1.0), (0.0, 8.0), (1, 4), vec![(0, None)]);
        e.add(0, 0.5, 1.0);
        e.crop();
        assert_eq!((e.ny, e.y, e.layers[0].2.clone()), (1, (0.0, 2.0), vec![1]));
    }
}
