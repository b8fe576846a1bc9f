//! Plots (SVG and PNG) drawn from result data the caller already has (read back from the CSV or
//! JSON it wrote): this module only draws, it never computes physics.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each a set of [`Series`] of `(x, y)` points. The same
//! figure description renders to SVG ([`write_svg`]) and PNG ([`write_png`]), or both
//! ([`write_svg_and_png`]). Rendering happens in memory; files are written atomically.
//!
//! Drawing rules:
//! - Axis ranges come from the data (all series of the panel) with a small margin. Points with
//!   a non-finite coordinate, or beyond ±1e300, are skipped and break a line into pieces; on a
//!   [`Scale::Log`] axis so are points with `y <= 0`. A panel without any drawable point gets
//!   the range 0..1 (1..10 on a log axis) and a "no data" note; a constant series gets a range
//!   around its value.
//! - Panels of one figure that have the same non-empty `x_label` share their x range.
//! - Series colours come from a fixed palette of nine colours, by series index in the panel
//!   (the tenth series reuses the first colour). Series are drawn in order, so put a
//!   [`Style::Highlight`] series last to draw it on top.
//! - A panel with more than one series gets a legend (series with an empty label are left out
//!   of it), placed in the corner of the plot that covers the fewest data points.
//! - Text: SVG files never need a font (text is measured with a built-in width table and left
//!   to the viewer's sans-serif font). PNG text uses the font found by [`system_font`]; if none
//!   is found the PNG is still written, without any text.

mod text;

pub use text::{system_font, FONT_ENV};

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use text::{TextBackend, TextMode, FAMILY};

/// Default [`Figure::width_px`].
pub const DEFAULT_WIDTH_PX: u32 = 1000;
/// Default [`Figure::panel_height_px`].
pub const DEFAULT_PANEL_HEIGHT_PX: u32 = 320;
/// Smallest accepted [`Figure::width_px`] / `columns` (one panel's width), in pixels.
pub const MIN_PANEL_WIDTH_PX: u32 = 160;
/// Smallest accepted [`Figure::panel_height_px`], in pixels.
pub const MIN_PANEL_HEIGHT_PX: u32 = 120;
/// Largest accepted figure, in pixels (width × height), so the PNG buffer stays below 150 MB.
pub const MAX_FIGURE_PIXELS: u64 = 50_000_000;

/// Height of the figure title band, in pixels (only when the title is not empty).
const TITLE_BAND_PX: u32 = 40;
/// Height of the x tick labels and x axis label below a plot, in pixels.
const X_LABEL_AREA_PX: u32 = 48;
/// Values beyond this magnitude are treated like infinities (their ranges would overflow).
const MAX_ABS_VALUE: f64 = 1e300;

/// The series colours, in order (the "tab10" colours without the grey, which the grid uses).
const PALETTE: [RGBColor; 9] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
];

// Text sizes in plotters units (1.24 em, so 16 is a 12.9 px font).
const TITLE_SIZE: f64 = 24.0;
const CAPTION_SIZE: f64 = 19.0;
const DESC_SIZE: f64 = 17.0;
const TICK_SIZE: f64 = 15.0;
const LEGEND_SIZE: f64 = 15.0;

/// One curve or point set of a [`Panel`].
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (left out of the legend when empty).
    pub label: String,
    /// The data, `(x, y)` in the units named by the panel's axis labels.
    pub points: Vec<(f64, f64)>,
    /// How the points are drawn.
    pub style: Style,
}

impl Series {
    /// A series from a label, a style and points.
    pub fn new(label: impl Into<String>, style: Style, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style,
        }
    }
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A 2 px line through the points (an isolated point is drawn as a small dot).
    #[default]
    Line,
    /// A filled 3 px-radius circle at each point, no line.
    Markers,
    /// Both a line and markers.
    LineAndMarkers,
    /// The "selected" curve: a 4 px line (an isolated point is drawn as a big dot).
    Highlight,
}

/// The scale of a panel's y axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Linear.
    #[default]
    Linear,
    /// Base-10 logarithmic; points with `y <= 0` are skipped.
    Log,
}

/// One set of axes in a [`Figure`].
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Caption above the axes (none when empty).
    pub title: String,
    /// X axis label, with unit, e.g. `"time (s)"`.
    pub x_label: String,
    /// Y axis label, with unit, e.g. `"base height z (m)"`.
    pub y_label: String,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// Y axis scale.
    pub y_scale: Scale,
}

impl Panel {
    /// An empty linear panel with the given texts; add series with [`Panel::with`].
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            y_scale: Scale::Linear,
        }
    }

    /// This panel with `series` appended.
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// This panel with the given y scale.
    pub fn with_y_scale(mut self, scale: Scale) -> Self {
        self.y_scale = scale;
        self
    }
}

/// A figure: a title above a grid of panels, filled row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above all panels (no title band when empty).
    pub title: String,
    /// The panels, laid out row by row.
    pub panels: Vec<Panel>,
    /// Number of grid columns (at least 1; more columns than panels are not kept empty).
    pub columns: usize,
    /// Total width in pixels (SVG user units), at least [`MIN_PANEL_WIDTH_PX`] per column.
    pub width_px: u32,
    /// Height of one grid row in pixels, at least [`MIN_PANEL_HEIGHT_PX`]. The figure is
    /// `rows * panel_height_px` high, plus 40 px when it has a title.
    pub panel_height_px: u32,
}

impl Figure {
    /// A figure of [`DEFAULT_WIDTH_PX`] with rows of [`DEFAULT_PANEL_HEIGHT_PX`].
    pub fn new(title: impl Into<String>, columns: usize, panels: Vec<Panel>) -> Self {
        Figure {
            title: title.into(),
            panels,
            columns,
            width_px: DEFAULT_WIDTH_PX,
            panel_height_px: DEFAULT_PANEL_HEIGHT_PX,
        }
    }

    /// Grid columns actually used: `columns`, but no more than there are panels.
    fn used_columns(&self) -> usize {
        self.columns.min(self.panels.len()).max(1)
    }

    /// Number of grid rows.
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.used_columns())
    }

    /// Height of the title band in pixels.
    fn title_band_px(&self) -> u32 {
        if self.title.is_empty() {
            0
        } else {
            TITLE_BAND_PX
        }
    }

    /// Total size in pixels, `(width, height)`, after [`Figure::validate`].
    pub fn size_px(&self) -> (u32, u32) {
        let rows = u32::try_from(self.rows()).unwrap_or(u32::MAX);
        let height = rows
            .saturating_mul(self.panel_height_px)
            .saturating_add(self.title_band_px());
        (self.width_px, height)
    }

    /// Check that the figure can be drawn: at least one panel, `columns >= 1`, panels at least
    /// [`MIN_PANEL_WIDTH_PX`] × [`MIN_PANEL_HEIGHT_PX`], at most [`MAX_FIGURE_PIXELS`] in all.
    pub fn validate(&self) -> Result<(), PlotError> {
        let bad = |msg: String| Err(PlotError::InvalidFigure(msg));
        if self.panels.is_empty() {
            return bad(format!("figure {:?} has no panels", self.title));
        }
        if self.columns == 0 {
            return bad(format!("figure {:?} has 0 columns", self.title));
        }
        let cols = self.used_columns() as u64;
        if u64::from(self.width_px) < cols * u64::from(MIN_PANEL_WIDTH_PX) {
            return bad(format!(
                "figure {:?}: width {} px is less than {} px per column for {cols} columns",
                self.title, self.width_px, MIN_PANEL_WIDTH_PX
            ));
        }
        if self.panel_height_px < MIN_PANEL_HEIGHT_PX {
            return bad(format!(
                "figure {:?}: panel height {} px is less than {} px",
                self.title, self.panel_height_px, MIN_PANEL_HEIGHT_PX
            ));
        }
        let rows = self.rows() as u64;
        let pixels = u64::from(self.width_px)
            * (rows * u64::from(self.panel_height_px) + u64::from(self.title_band_px()));
        if pixels > MAX_FIGURE_PIXELS {
            return bad(format!(
                "figure {:?}: {pixels} pixels is more than the limit of {MAX_FIGURE_PIXELS}",
                self.title
            ));
        }
        Ok(())
    }
}

/// Errors of this module.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure description cannot be drawn (no panels, zero columns, bad size).
    #[error("invalid figure: {0}")]
    InvalidFigure(String),
    /// Plotters failed while drawing.
    #[error("drawing the {format} figure failed: {message}")]
    Render {
        /// `"SVG"` or `"PNG"`.
        format: &'static str,
        /// Plotters' error text.
        message: String,
    },
    /// The rendered pixels could not be encoded as PNG.
    #[error("encoding the PNG failed: {0}")]
    Encode(String),
    /// The output file could not be written.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The file that was being written.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// Render `fig` as an SVG document (text only: needs no font file, identical on every machine).
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    fig.validate()?;
    let size = fig.size_px();
    let mut out = String::new();
    {
        let backend = TextBackend::new(SVGBackend::with_string(&mut out, size), TextMode::Approx);
        let root = backend.into_drawing_area();
        draw_figure(fig, &root).map_err(|message| PlotError::Render {
            format: "SVG",
            message,
        })?;
        root.present().map_err(|e| PlotError::Render {
            format: "SVG",
            message: e.to_string(),
        })?;
    }
    Ok(out)
}

/// Render `fig` as PNG file bytes (8-bit RGB), with text if [`system_font`] finds a font and
/// without any text otherwise.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    let mode = if system_font().is_some() {
        TextMode::Font
    } else {
        TextMode::Hidden
    };
    render_png_with(fig, mode)
}

/// [`render_png`] with an explicit text mode (tests use [`TextMode::Hidden`]).
fn render_png_with(fig: &Figure, mode: TextMode) -> Result<Vec<u8>, PlotError> {
    fig.validate()?;
    let (w, h) = fig.size_px();
    // Bounded by MAX_FIGURE_PIXELS, checked in validate().
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let backend = TextBackend::new(BitMapBackend::with_buffer(&mut rgb, (w, h)), mode);
        let root = backend.into_drawing_area();
        draw_figure(fig, &root).map_err(|message| PlotError::Render {
            format: "PNG",
            message,
        })?;
        root.present().map_err(|e| PlotError::Render {
            format: "PNG",
            message: e.to_string(),
        })?;
    }
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        &rgb,
        w,
        h,
        image::ColorType::Rgb8,
    )
    .map_err(|e| PlotError::Encode(e.to_string()))?;
    Ok(png)
}

/// Write `fig` as an SVG file at `path` (atomically: the file is complete or untouched).
pub fn write_svg(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let svg = render_svg(fig)?;
    write(path, svg.as_bytes())
}

/// Write `fig` as a PNG file at `path` (atomically). Without a system font the PNG has no text.
pub fn write_png(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let png = render_png(fig)?;
    write(path, &png)
}

/// Writes `<stem>.svg` and `<stem>.png`, returns both paths (SVG first). Both are rendered
/// before either is written; `stem` keeps any dots it has (`fig.v2` gives `fig.v2.svg`).
pub fn write_svg_and_png(fig: &Figure, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    let svg = render_svg(fig)?;
    let png = render_png(fig)?;
    let with_ext = |ext: &str| {
        let mut name = stem.as_os_str().to_owned();
        name.push(ext);
        PathBuf::from(name)
    };
    let paths = [with_ext(".svg"), with_ext(".png")];
    write(&paths[0], svg.as_bytes())?;
    write(&paths[1], &png)?;
    Ok(paths)
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    crate::fsutil::write_atomic(path, bytes).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

// ---------------------------------------------------------------------------------------------
// Data preparation: drawable points, ranges, ticks.

/// Runs of drawable points of one series, in display coordinates.
type Segments = Vec<Vec<(f64, f64)>>;

/// The drawable pieces of a series in display coordinates (y is log10(y) on a log axis): runs
/// of consecutive valid points, split at every skipped point.
fn segments(series: &Series, scale: Scale) -> Segments {
    let mut out: Segments = Vec::new();
    let mut current = Vec::new();
    for &(x, y) in &series.points {
        match display_point(x, y, scale) {
            Some(p) => current.push(p),
            None if !current.is_empty() => out.push(std::mem::take(&mut current)),
            None => {}
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// `(x, y)` in display coordinates, or `None` if it cannot be drawn on this scale.
fn display_point(x: f64, y: f64, scale: Scale) -> Option<(f64, f64)> {
    let ok = |v: f64| v.is_finite() && v.abs() <= MAX_ABS_VALUE;
    if !ok(x) || !ok(y) {
        return None;
    }
    match scale {
        Scale::Linear => Some((x, y)),
        Scale::Log if y > 0.0 => Some((x, y.log10())),
        Scale::Log => None,
    }
}

/// Min and max of `values`, or `None` when empty.
fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values.into_iter().fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// The axis range for a data extent: `margin` (fraction of the span) added on both sides; a
/// (near-)constant extent is widened around its value, a missing one becomes 0..1. For a log
/// axis the extent is in decades and a constant one is widened by half a decade.
fn padded_range(ext: Option<(f64, f64)>, margin: f64, log: bool) -> Range<f64> {
    let Some((lo, hi)) = ext else {
        return 0.0..1.0;
    };
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()) || span <= f64::MIN_POSITIVE {
        let mid = 0.5 * (lo + hi);
        let half = if log {
            0.5
        } else if mid == 0.0 {
            1.0
        } else {
            0.1 * mid.abs()
        };
        return (mid - half)..(mid + half);
    }
    (lo - margin * span)..(hi + margin * span)
}

/// A tick: position in display coordinates and its label.
#[derive(Debug, Clone, PartialEq)]
struct Tick {
    at: f64,
    label: String,
}

/// The 1, 2 or 5 times a power of ten nearest to `raw` on a log scale (`raw` must be positive
/// and finite).
fn nice_step(raw: f64) -> f64 {
    let base = 10f64.powf(raw.log10().floor());
    let m = raw / base;
    // Geometric midpoints between 1, 2, 5 and 10.
    let n = if m < 2f64.sqrt() {
        1.0
    } else if m < 10f64.sqrt() {
        2.0
    } else if m < 50f64.sqrt() {
        5.0
    } else {
        10.0
    };
    n * base
}

/// Multiples of a nice step inside `range`, about `target` of them, and the step.
fn linear_tick_values(range: &Range<f64>, target: usize) -> (Vec<f64>, f64) {
    let step = nice_step((range.end - range.start) / target.max(1) as f64);
    if !(step.is_finite() && step > 0.0) {
        return (Vec::new(), 1.0); // a range of subnormal width: no ticks rather than garbage
    }
    let first = (range.start / step).ceil() as i64;
    let last = (range.end / step).floor() as i64;
    let values = (first..=last.min(first.saturating_add(50)))
        .map(|k| k as f64 * step)
        .collect();
    (values, step)
}

/// Label for tick value `v` on an axis of tick step `step` whose largest magnitude is `mag`:
/// fixed-point with as many decimals as the step needs, or scientific for very large or very
/// small magnitudes.
fn format_tick(v: f64, step: f64, mag: f64) -> String {
    let sci = !(1e-3..1e5).contains(&mag);
    if v.abs() < 1e-9 * step {
        if sci {
            return "0".into(); // not "0e0"
        }
        let decimals = (-step.log10() - 1e-9).ceil().clamp(0.0, 12.0) as usize;
        return format!("{:.decimals$}", 0.0); // not "-0.0"
    }
    if sci {
        let digits = (mag.log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
        return format!("{v:.digits$e}");
    }
    let decimals = (-step.log10() - 1e-9).ceil().clamp(0.0, 12.0) as usize;
    format!("{v:.decimals$}")
}

/// Ticks for a linear axis.
fn linear_ticks(range: &Range<f64>, target: usize) -> Vec<Tick> {
    let (values, step) = linear_tick_values(range, target);
    let mag = range.start.abs().max(range.end.abs());
    values
        .into_iter()
        .map(|at| Tick {
            at,
            label: format_tick(at, step, mag),
        })
        .collect()
}

/// Ticks for a log axis whose `range` is in decades: at powers of ten (every k-th decade when
/// there are many), or, when fewer than two powers of ten are in range, at nice linear values.
fn log_ticks(range: &Range<f64>, target: usize) -> Vec<Tick> {
    let first = range.start.ceil() as i64;
    let last = range.end.floor() as i64;
    if last > first {
        let count = (last - first + 1) as f64;
        let every = nice_step((count / target.max(1) as f64).max(1.0)).round() as i64;
        return (first..=last)
            .filter(|e| e.rem_euclid(every.max(1)) == 0)
            .map(|e| Tick {
                at: e as f64,
                label: if (-3..=4).contains(&e) {
                    format!("{:.*}", (-e).max(0) as usize, 10f64.powi(e as i32))
                } else {
                    format!("1e{e}")
                },
            })
            .collect();
    }
    let linear = 10f64.powf(range.start)..10f64.powf(range.end);
    let (values, step) = linear_tick_values(&linear, (target / 2).max(2));
    let mag = linear.end;
    values
        .into_iter()
        .filter(|&v| v > 0.0)
        .map(|v| Tick {
            at: v.log10(),
            label: format_tick(v, step, mag),
        })
        .collect()
}

/// A linear plotters coordinate with our own ticks (no light grid lines).
#[derive(Debug, Clone)]
struct Axis {
    range: Range<f64>,
    ticks: Vec<Tick>,
}

impl Axis {
    fn label(&self, v: f64) -> String {
        self.ticks
            .iter()
            .min_by(|a, b| (a.at - v).abs().total_cmp(&(b.at - v).abs()))
            .map(|t| t.label.clone())
            .unwrap_or_default()
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let t = (value - self.range.start) / (self.range.end - self.range.start);
        let px = f64::from(limit.0) + t * f64::from(limit.1 - limit.0);
        px.round() as i32 // saturating; NaN maps to 0
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.iter().map(|t| t.at).collect()
        }
    }

    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

/// Everything needed to draw one panel, computed before drawing.
struct PreparedPanel<'a> {
    panel: &'a Panel,
    /// Per series: its drawable segments in display coordinates.
    segments: Vec<Segments>,
    x_range: Range<f64>,
    y_range: Range<f64>,
    has_data: bool,
}

/// Drawable segments and axis ranges of every panel, with shared x ranges for panels that have
/// the same non-empty x label.
fn prepare(fig: &Figure) -> Vec<PreparedPanel<'_>> {
    let segs: Vec<Vec<Segments>> = fig
        .panels
        .iter()
        .map(|p| p.series.iter().map(|s| segments(s, p.y_scale)).collect())
        .collect();
    let points = |i: usize| segs[i].iter().flatten().flatten().copied();
    let x_ext: Vec<Option<(f64, f64)>> = (0..fig.panels.len())
        .map(|i| extent(points(i).map(|p| p.0)))
        .collect();
    let shared_x_ext = |i: usize| {
        let label = &fig.panels[i].x_label;
        if label.is_empty() {
            return x_ext[i];
        }
        let group = (0..fig.panels.len()).filter(|&j| &fig.panels[j].x_label == label);
        extent(group.filter_map(|j| x_ext[j]).flat_map(|(lo, hi)| [lo, hi]))
    };
    fig.panels
        .iter()
        .enumerate()
        .map(|(i, panel)| {
            let log = panel.y_scale == Scale::Log;
            let y_ext = extent(points(i).map(|p| p.1));
            PreparedPanel {
                panel,
                x_range: padded_range(shared_x_ext(i), 0.02, false),
                y_range: padded_range(y_ext, 0.06, log),
                has_data: y_ext.is_some(),
                segments: segs[i].clone(),
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Drawing.

fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Draw the whole figure on `root`.
fn draw_figure<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    let grid_area = if fig.title.is_empty() {
        root.clone()
    } else {
        let (band, rest) = root.split_vertically(TITLE_BAND_PX);
        let (w, h) = band.dim_in_pixel();
        let style = (FAMILY, TITLE_SIZE, FontStyle::Bold)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        band.draw(&Text::new(
            fig.title.clone(),
            (w as i32 / 2, h as i32 / 2),
            style,
        ))
        .map_err(err)?;
        rest
    };
    let cells = grid_area.split_evenly((fig.rows(), fig.used_columns()));
    let prepared = prepare(fig);
    let cell_h = cells.first().map_or(0, |c| c.dim_in_pixel().1);
    // The y label area of a panel fits its widest tick label and the rotated axis label; all
    // panels of a grid column get the widest, so that stacked plots line up.
    let tick_font = font(TICK_SIZE);
    let mut y_ticks = Vec::with_capacity(prepared.len());
    let mut label_area = vec![0u32; fig.used_columns()];
    for (i, p) in prepared.iter().enumerate() {
        let ticks = y_ticks_for(p, cell_h);
        let mut w = 0;
        for t in &ticks {
            w = w.max(
                root.estimate_text_size(&t.label, &tick_font)
                    .map_err(err)?
                    .0,
            );
        }
        w += 16 + if p.panel.y_label.is_empty() { 0 } else { 26 };
        let col = i % label_area.len();
        label_area[col] = label_area[col].max(w);
        y_ticks.push(ticks);
    }
    for (i, ((p, ticks), cell)) in prepared.iter().zip(y_ticks).zip(cells.iter()).enumerate() {
        draw_panel(p, ticks, label_area[i % label_area.len()], cell)?;
    }
    Ok(())
}

/// Height of a panel's plotting area in a cell `cell_h` pixels high, approximately.
fn plot_height(panel: &Panel, cell_h: u32) -> u32 {
    let caption_px = if panel.title.is_empty() { 8 } else { 30 };
    cell_h.saturating_sub(caption_px + X_LABEL_AREA_PX + 10)
}

/// Y ticks of a prepared panel: labels at least 45 px apart (28 px for decades on a log
/// axis, which look sparser).
fn y_ticks_for(p: &PreparedPanel<'_>, cell_h: u32) -> Vec<Tick> {
    let plot_h = plot_height(p.panel, cell_h);
    match p.panel.y_scale {
        Scale::Linear => linear_ticks(&p.y_range, (plot_h / 45).clamp(2, 8) as usize),
        Scale::Log => log_ticks(&p.y_range, (plot_h / 28).clamp(2, 12) as usize),
    }
}

/// Line width and marker sizes of a [`Style`], in pixels.
struct Look {
    /// Line width, if the style draws lines.
    line_w: Option<u32>,
    /// Marker radius, if the style draws a marker at every point.
    marker_r: Option<u32>,
    /// Radius of the dot drawn for an isolated point when the style has no markers.
    lone_r: u32,
}

impl Look {
    fn of(style: Style) -> Look {
        let (line_w, marker_r, lone_r) = match style {
            Style::Line => (Some(2), None, 3),
            Style::Markers => (None, Some(3), 3),
            Style::LineAndMarkers => (Some(2), Some(3), 3),
            Style::Highlight => (Some(4), None, 6),
        };
        Look {
            line_w,
            marker_r,
            lone_r,
        }
    }
}

/// Draw one panel (axes, series, legend) in `area`, with the given y ticks and y label area
/// width in pixels.
fn draw_panel<DB: DrawingBackend>(
    p: &PreparedPanel<'_>,
    y_ticks: Vec<Tick>,
    y_label_area: u32,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let panel = p.panel;
    let plot_w = area.dim_in_pixel().0.saturating_sub(y_label_area + 20);
    let x_target = (plot_w / 80).clamp(2, 12) as usize;
    let x_axis = Axis {
        range: p.x_range.clone(),
        ticks: linear_ticks(&p.x_range, x_target),
    };
    let y_axis = Axis {
        range: p.y_range.clone(),
        ticks: y_ticks,
    };

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(if panel.title.is_empty() { 8 } else { 4 })
        .margin_right(16)
        .margin_left(4)
        .margin_bottom(4)
        .x_label_area_size(X_LABEL_AREA_PX)
        .y_label_area_size(y_label_area);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, font(CAPTION_SIZE));
    }
    let mut chart = builder
        .build_cartesian_2d(x_axis.clone(), y_axis.clone())
        .map_err(err)?;
    let x_fmt = |v: &f64| x_axis.label(*v);
    let y_fmt = |v: &f64| y_axis.label(*v);
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(DESC_SIZE))
        .bold_line_style(BLACK.mix(0.12))
        .axis_style(BLACK.mix(0.8))
        .draw()
        .map_err(err)?;

    for (i, (series, segs)) in panel.series.iter().zip(&p.segments).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let Look {
            line_w,
            marker_r,
            lone_r,
        } = Look::of(series.style);
        if let Some(w) = line_w {
            let lines = segs.iter().filter(|s| s.len() > 1);
            chart
                .draw_series(lines.map(|s| PathElement::new(s.clone(), color.stroke_width(w))))
                .map_err(err)?;
        }
        let dots = segs
            .iter()
            .flatten()
            .filter_map(|&pt| marker_r.map(|r| (pt, r)));
        let lone = segs
            .iter()
            .filter(|s| s.len() == 1 && marker_r.is_none())
            .map(|s| (s[0], lone_r));
        chart
            .draw_series(
                dots.chain(lone)
                    .map(|(pt, r)| Circle::new(pt, r, color.filled())),
            )
            .map_err(err)?;
    }

    let plot = chart.plotting_area();
    if !p.has_data {
        let (w, h) = plot.dim_in_pixel();
        let grey = BLACK.mix(0.5);
        let style = font(LEGEND_SIZE)
            .color(&grey)
            .pos(Pos::new(HPos::Center, VPos::Center));
        plot.strip_coord_spec()
            .draw(&Text::new("no data", (w as i32 / 2, h as i32 / 2), style))
            .map_err(err)?;
    }
    if panel.series.len() > 1 {
        let base = plot.get_base_pixel();
        let pixels: Vec<(i32, i32)> = p
            .segments
            .iter()
            .flatten()
            .flat_map(|seg| sample_segment(seg))
            .map(|pt| {
                let (x, y) = chart.backend_coord(&pt);
                (x - base.0, y - base.1)
            })
            .collect();
        draw_legend(&plot.strip_coord_spec(), panel, &p.segments, &pixels)?;
    }
    Ok(())
}

/// The points of a segment plus 8 evenly spaced points inside each of its pieces, so that the
/// legend placement sees lines and not only their vertices.
fn sample_segment(seg: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(seg.len() * 9);
    for (i, &a) in seg.iter().enumerate() {
        out.push(a);
        if let Some(&b) = seg.get(i + 1) {
            for k in 1..9 {
                let t = f64::from(k) / 9.0;
                out.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            }
        }
    }
    out
}

/// Draw the legend of `panel` on the plotting area `plot` (pixel coordinates), in the corner
/// holding the fewest of `pixels` (top right, top left, bottom right, bottom left on ties).
fn draw_legend<DB: DrawingBackend>(
    plot: &DrawingArea<DB, Shift>,
    panel: &Panel,
    segments: &[Segments],
    pixels: &[(i32, i32)],
) -> Result<(), String> {
    let entries: Vec<(usize, &Series)> = panel
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    let style = font(LEGEND_SIZE);
    let mut text_w = 0;
    for (_, s) in &entries {
        text_w = text_w.max(plot.estimate_text_size(&s.label, &style).map_err(err)?.0 as i32);
    }
    const PAD: i32 = 6;
    const ROW: i32 = 20;
    const SAMPLE: i32 = 26;
    const INSET: i32 = 8;
    let box_w = PAD + SAMPLE + 6 + text_w + PAD;
    let box_h = 2 * PAD + ROW * entries.len() as i32;
    let (w, h) = plot.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let left = INSET;
    let right = (w - INSET - box_w).max(INSET);
    let top = INSET;
    let bottom = (h - INSET - box_h).max(INSET);
    let corners = [(right, top), (left, top), (right, bottom), (left, bottom)];
    let covered = |&(x0, y0): &(i32, i32)| {
        pixels
            .iter()
            .filter(|&&(x, y)| x >= x0 && x <= x0 + box_w && y >= y0 && y <= y0 + box_h)
            .count()
    };
    // min_by_key returns the first of equal minima, keeping the preference order.
    let (x0, y0) = corners
        .iter()
        .copied()
        .min_by_key(covered)
        .unwrap_or(corners[0]);

    plot.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        WHITE.mix(0.85).filled(),
    ))
    .map_err(err)?;
    plot.draw(&Rectangle::new(
        [(x0, y0), (x0 + box_w, y0 + box_h)],
        BLACK.mix(0.3).stroke_width(1),
    ))
    .map_err(err)?;
    for (row, (i, s)) in entries.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let cy = y0 + PAD + ROW * row as i32 + ROW / 2;
        let sx = x0 + PAD;
        let look = Look::of(s.style);
        // A line series that is only isolated points shows as a dot, like in the plot.
        let only_dots = look.marker_r.is_none() && segments[*i].iter().all(|seg| seg.len() == 1);
        let line_w = look.line_w.filter(|_| !only_dots);
        let dot_r = look.marker_r.or(only_dots.then_some(look.lone_r));
        // Line samples are filled rectangles, so the only polylines in an SVG are data lines.
        if let Some(lw) = line_w {
            let lw = lw as i32;
            plot.draw(&Rectangle::new(
                [(sx, cy - lw / 2), (sx + SAMPLE, cy - lw / 2 + lw)],
                color.filled(),
            ))
            .map_err(err)?;
        }
        if let Some(r) = dot_r {
            plot.draw(&Circle::new((sx + SAMPLE / 2, cy), r, color.filled()))
                .map_err(err)?;
        }
        plot.draw(&Text::new(
            s.label.clone(),
            (sx + SAMPLE + 6, cy),
            style.pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize, f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let x = i as f64 / (n - 1) as f64;
                (x, f(x))
            })
            .collect()
    }

    fn svg_color(c: RGBColor) -> String {
        format!("stroke=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2)
    }

    /// The SVG lines (plotters writes one element per line) that are polylines of colour `c`.
    fn polylines(svg: &str, c: RGBColor) -> Vec<&str> {
        let stroke = svg_color(c);
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&stroke))
            .collect()
    }

    fn points_in(polyline: &str) -> usize {
        let start = polyline.find("points=\"").unwrap() + 8;
        let end = start + polyline[start..].find('"').unwrap();
        polyline[start..end].split_whitespace().count()
    }

    fn three_series_figure() -> Figure {
        let panel = Panel::new("Actuator mass", "gear ratio (-)", "mass (kg)")
            .with(Series::new(
                "single stage",
                Style::Line,
                ramp(20, |x| 1.0 + x),
            ))
            .with(Series::new(
                "two stage",
                Style::LineAndMarkers,
                ramp(7, |x| 2.0 - x),
            ))
            .with(Series::new(
                "measured",
                Style::Markers,
                ramp(5, |x| 1.5 + 0.1 * x),
            ))
            .with(Series::new(
                "selected",
                Style::Highlight,
                ramp(10, |x| 1.2 + x * x),
            ));
        Figure::new("Stage 1 actuators", 1, vec![panel])
    }

    #[test]
    fn svg_has_title_legend_labels_and_one_polyline_per_line_series() {
        let svg = render_svg(&three_series_figure()).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..50]);
        for text in [
            "Stage 1 actuators",
            "Actuator mass",
            "gear ratio (-)",
            "mass (kg)",
            "single stage",
            "two stage",
            "measured",
            "selected",
        ] {
            assert!(
                svg.contains(&format!(">\n{text}\n</text>")),
                "missing {text:?}"
            );
        }
        // Line, LineAndMarkers and Highlight: one polyline each, through all their points.
        for (i, n) in [(0, 20), (1, 7), (3, 10)] {
            let lines = polylines(&svg, PALETTE[i]);
            assert_eq!(lines.len(), 1, "series {i}: {lines:?}");
            assert_eq!(points_in(lines[0]), n, "series {i}");
        }
        // Markers only: no polyline, one circle per point (the legend adds one more).
        assert!(polylines(&svg, PALETTE[2]).is_empty());
        let fill = format!("fill=\"#{:02X}{:02X}{:02X}\"", 0x2c, 0xa0, 0x2c);
        let circles = svg
            .lines()
            .filter(|l| l.starts_with("<circle") && l.contains(&fill))
            .count();
        assert_eq!(circles, 5 + 1);
        // Highlight is drawn thicker than Line.
        assert!(polylines(&svg, PALETTE[0])[0].contains("stroke-width=\"2\""));
        assert!(polylines(&svg, PALETTE[3])[0].contains("stroke-width=\"4\""));
        // Deterministic.
        assert_eq!(svg, render_svg(&three_series_figure()).unwrap());
    }

    #[test]
    fn a_single_series_gets_no_legend() {
        let panel = Panel::new("", "t (s)", "z (m)").with(Series::new(
            "base height",
            Style::Line,
            ramp(3, |x| x),
        ));
        let svg = render_svg(&Figure::new("", 1, vec![panel])).unwrap();
        assert!(!svg.contains("base height"));
        assert!(svg.contains("z (m)"));
    }

    /// Width and height from the IHDR chunk, after checking the PNG signature.
    fn png_size(png: &[u8]) -> (u32, u32) {
        assert!(png.len() > 33, "too short: {} bytes", png.len());
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&png[8..16], b"\x00\x00\x00\x0dIHDR");
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        assert_eq!(png[24], 8, "bit depth");
        assert_eq!(png[25], 2, "colour type RGB");
        (be(&png[16..20]), be(&png[20..24]))
    }

    #[test]
    fn png_is_valid_and_of_the_requested_size() {
        let mut fig = three_series_figure();
        fig.panels.push(fig.panels[0].clone());
        fig.panels.push(fig.panels[0].clone());
        fig.columns = 2;
        fig.width_px = 900;
        fig.panel_height_px = 250;
        // 3 panels in 2 columns: 2 rows, plus the 40 px title band.
        assert_eq!(fig.size_px(), (900, 2 * 250 + 40));
        let png = render_png(&fig).unwrap();
        assert_eq!(png_size(&png), (900, 540));
        let hidden = render_png_with(&fig, TextMode::Hidden).unwrap();
        assert_eq!(png_size(&hidden), (900, 540));
    }

    #[test]
    fn png_text_uses_the_system_font_and_is_left_out_without_one() {
        assert!(
            system_font().is_some(),
            "no font found: install fonts-dejavu-core (scripts/ensure-deps) or set {FONT_ENV}"
        );
        let fig = three_series_figure();
        let with_text = render_png_with(&fig, TextMode::Font).unwrap();
        let without = render_png_with(&fig, TextMode::Hidden).unwrap();
        let pixels = |png: &[u8]| image::load_from_memory(png).unwrap().to_rgb8();
        let (a, b) = (pixels(&with_text), pixels(&without));
        assert_eq!(a.dimensions(), b.dimensions());
        let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
        // The text covers thousands of pixels; everything else is identical.
        assert!(differing > 2000, "only {differing} pixels differ");
        // The title band holds nothing but text: blank without a font.
        assert!((0..TITLE_BAND_PX).all(|y| (0..b.width()).all(|x| b[(x, y)].0 == [255; 3])));
        assert!((0..TITLE_BAND_PX).any(|y| (0..a.width()).any(|x| a[(x, y)].0 != [255; 3])));
    }

    #[test]
    fn nan_inf_empty_and_constant_series_do_not_panic() {
        let nan = f64::NAN;
        let panels = vec![
            Panel::new("gaps", "t (s)", "q (rad)")
                .with(Series::new(
                    "a",
                    Style::Line,
                    vec![(0.0, 1.0), (1.0, nan), (2.0, 3.0), (3.0, 4.0), (nan, 5.0)],
                ))
                .with(Series::new("empty", Style::LineAndMarkers, vec![]))
                .with(Series::new(
                    "inf",
                    Style::Markers,
                    vec![(f64::INFINITY, 1.0), (1.0, f64::NEG_INFINITY), (1.0, 1e301)],
                )),
            Panel::new("no series", "t (s)", "y"),
            Panel::new("constant", "x", "y").with(Series::new(
                "c",
                Style::Highlight,
                vec![(1.0, 2.0); 4],
            )),
            Panel::new("subnormal", "", "").with(Series::new(
                "s",
                Style::Line,
                vec![(0.0, 1e-320), (1e-320, 2e-320)],
            )),
            Panel::new("one point", "", "")
                .with(Series::new("p", Style::Line, vec![(0.0, 0.0)]))
                .with_y_scale(Scale::Log),
        ];
        let fig = Figure::new("degenerate", 2, panels);
        let svg = render_svg(&fig).unwrap();
        let lines = polylines(&svg, PALETTE[0]);
        // "a" (2 points), "constant" (4) and "subnormal" (2); the lone point of "a" is a dot.
        assert_eq!(lines.len(), 3);
        assert_eq!(lines.iter().map(|l| points_in(l)).sum::<usize>(), 2 + 4 + 2);
        let dots = svg
            .lines()
            .filter(|l| l.starts_with("<circle") && l.contains("fill=\"#1F77B4\""))
            .collect::<Vec<_>>();
        assert_eq!(dots.len(), 1, "{dots:?}");
        assert!(dots[0].contains("r=\"3\""), "{}", dots[0]);
        assert_eq!(
            svg.matches(">\nno data\n<").count(),
            2,
            "no series, and y = 0 on log"
        );
        png_size(&render_png(&fig).unwrap());

        let prepared = prepare(&fig);
        // x range of "gaps" from finite points 0..3, shared with "no series" (same x label).
        let r = &prepared[0].x_range;
        assert!(
            (r.start - -0.06).abs() < 1e-12 && (r.end - 3.06).abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(prepared[1].x_range, prepared[0].x_range);
        assert_eq!(prepared[1].y_range, 0.0..1.0);
        // A constant series gets ±10 % of its value.
        let r = &prepared[2].y_range;
        assert!(
            (r.start - 1.8).abs() < 1e-12 && (r.end - 2.2).abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(prepared[2].x_range, 0.9..1.1);
    }

    #[test]
    fn log_scale_drops_non_positive_points() {
        let s = Series::new(
            "cost",
            Style::Line,
            vec![
                (0.0, 10.0),
                (1.0, 100.0),
                (2.0, -5.0),
                (3.0, 0.0),
                (4.0, 1000.0),
            ],
        );
        let segs = segments(&s, Scale::Log);
        assert_eq!(segs.len(), 2);
        assert_eq!(segs[0].len(), 2);
        assert!((segs[0][1].1 - 2.0).abs() < 1e-12);
        assert_eq!(segs[1].len(), 1);
        assert!((segs[1][0].1 - 3.0).abs() < 1e-12);
        // Linear keeps all five.
        assert_eq!(segments(&s, Scale::Linear), vec![s.points.clone()]);

        let panel = Panel::new("convergence", "evaluations (-)", "cost (-)")
            .with(s)
            .with_y_scale(Scale::Log);
        let fig = Figure::new("", 1, vec![panel]);
        let prepared = prepare(&fig);
        // 1..3 decades plus 6 % margin.
        let r = &prepared[0].y_range;
        assert!(
            (r.start - 0.88).abs() < 1e-12 && (r.end - 3.12).abs() < 1e-12,
            "{r:?}"
        );
        let svg = render_svg(&fig).unwrap();
        let lines = polylines(&svg, PALETTE[0]);
        assert_eq!(lines.len(), 1);
        assert_eq!(points_in(lines[0]), 2);
        for label in ["10", "100", "1000"] {
            assert!(
                svg.contains(&format!(">\n{label}\n</text>")),
                "tick {label}"
            );
        }
    }

    #[test]
    fn ticks_are_nice_and_labelled_by_their_step() {
        let labels = |t: Vec<Tick>| t.into_iter().map(|t| t.label).collect::<Vec<_>>();
        assert_eq!(
            labels(linear_ticks(&(-0.05..1.05), 5)),
            ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]
        );
        assert_eq!(
            labels(linear_ticks(&(-12.0..37.0), 5)),
            ["-10", "0", "10", "20", "30"]
        );
        assert_eq!(
            labels(linear_ticks(&(0.0..3e6), 3)),
            ["0", "1e6", "2e6", "3e6"]
        );
        assert_eq!(
            labels(linear_ticks(&(1.0e-4..3.1e-4), 2)),
            ["1e-4", "2e-4", "3e-4"]
        );
        assert_eq!(
            labels(linear_ticks(&(0.0..2.1e-4), 4)),
            ["0", "5.0e-5", "1.0e-4", "1.5e-4", "2.0e-4"]
        );
        assert_eq!(
            labels(log_ticks(&(-3.2..2.1), 8)),
            ["0.001", "0.01", "0.1", "1", "10", "100"]
        );
        assert_eq!(
            labels(log_ticks(&(-30.0..30.0), 6)),
            ["1e-30", "1e-20", "1e-10", "1", "1e10", "1e20", "1e30"]
        );
        // Less than a decade: linear values on the log axis.
        let t = log_ticks(&(2f64.log10()..9f64.log10()), 6);
        assert_eq!(labels(t.clone()), ["2", "4", "6", "8"]);
        assert!((t[1].at - 4f64.log10()).abs() < 1e-12);
        assert_eq!(nice_step(0.3), 0.2);
        assert_eq!(nice_step(0.4), 0.5);
        assert_eq!(nice_step(7.0), 5.0);
        assert_eq!(nice_step(8.0), 10.0);
        assert_eq!(nice_step(2.0), 2.0);
    }

    #[test]
    fn invalid_figures_are_errors() {
        let ok = three_series_figure();
        let check = |f: Figure, needle: &str| match render_svg(&f) {
            Err(PlotError::InvalidFigure(m)) => assert!(m.contains(needle), "{m}"),
            other => panic!("expected InvalidFigure({needle}), got {other:?}"),
        };
        check(
            Figure {
                panels: vec![],
                ..ok.clone()
            },
            "no panels",
        );
        check(
            Figure {
                columns: 0,
                ..ok.clone()
            },
            "0 columns",
        );
        check(
            Figure {
                width_px: 100,
                ..ok.clone()
            },
            "per column",
        );
        check(
            Figure {
                panel_height_px: 50,
                ..ok.clone()
            },
            "panel height",
        );
        check(
            Figure {
                width_px: 20_000,
                panel_height_px: 20_000,
                ..ok.clone()
            },
            "limit",
        );
        assert!(matches!(
            render_png(&Figure { columns: 0, ..ok }),
            Err(PlotError::InvalidFigure(_))
        ));
    }

    #[test]
    fn write_svg_and_png_writes_both_files_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("fig.v2");
        let fig = three_series_figure();
        let [svg, png] = write_svg_and_png(&fig, &stem).unwrap();
        assert_eq!(svg, dir.path().join("fig.v2.svg"));
        assert_eq!(png, dir.path().join("fig.v2.png"));
        assert_eq!(
            std::fs::read_to_string(&svg).unwrap(),
            render_svg(&fig).unwrap()
        );
        assert_eq!(png_size(&std::fs::read(&png).unwrap()), fig.size_px());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            2,
            "no temp files left"
        );

        let missing = dir.path().join("no/such/dir/fig");
        match write_svg_and_png(&fig, &missing) {
            Err(e @ PlotError::Write { .. }) => {
                assert!(e.to_string().contains("no/such/dir/fig.svg"), "{e}")
            }
            other => panic!("expected a write error, got {other:?}"),
        }
        assert!(write_png(&fig, &dir.path().join("no/such.png")).is_err());
    }

    #[test]
    fn legend_avoids_the_corner_with_data() {
        // A curve hugging the top right: the legend goes top left.
        let panel = Panel::new("", "x", "y")
            .with(Series::new("a", Style::Line, ramp(50, |x| x.powi(8))))
            .with(Series::new("b", Style::Line, ramp(50, |x| x.powi(9))));
        let svg = render_svg(&Figure::new("", 1, vec![panel])).unwrap();
        let legend = svg
            .lines()
            .find(|l| l.starts_with("<rect") && l.contains("opacity=\"0.85\""))
            .expect("legend box");
        let x: i32 = legend
            .split("x=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(x < DEFAULT_WIDTH_PX as i32 / 2, "{legend}");
    }

    #[test]
    fn stacked_panels_sharing_an_x_label_line_up() {
        let top = Panel::new("", "time (s)", "energy (J)").with(Series::new(
            "E",
            Style::Line,
            ramp(11, |x| 12345.0 * x),
        ));
        let bottom = Panel::new("", "time (s)", "phase (-)").with(Series::new(
            "phase",
            Style::Line,
            vec![(0.2, 0.0), (0.5, 1.0)],
        ));
        let svg = render_svg(&Figure::new("", 1, vec![top, bottom])).unwrap();
        // Vertical grid lines (one per x tick) sit at the same pixels in both panels.
        let mut xs = std::collections::BTreeMap::<String, usize>::new();
        for l in svg
            .lines()
            .filter(|l| l.starts_with("<line") && l.contains("opacity=\"0.12\""))
        {
            let attr = |name: &str| {
                l.split(&format!(" {name}=\""))
                    .nth(1)
                    .unwrap()
                    .split('"')
                    .next()
                    .unwrap()
                    .to_string()
            };
            if attr("x1") == attr("x2") {
                *xs.entry(attr("x1")).or_default() += 1;
            }
        }
        assert!(xs.len() >= 4, "{xs:?}");
        assert!(xs.values().all(|&n| n == 2), "{xs:?}");
    }
}
