//! The figure description: a [`Figure`] is a titled grid of [`Panel`]s, each a set of
//! [`Series`] of `(x, y)` points drawn in a [`Style`] on a [`Scale`]. Plain data; rendering is in
//! `super::draw`.

use std::path::PathBuf;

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
pub(super) const TITLE_BAND_PX: u32 = 40;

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
    pub(crate) fn new(label: impl Into<String>, style: Style, points: Vec<(f64, f64)>) -> Self {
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
    /// Names on the y axis instead of numbers: each `(y, name)` labels the value `y` (a
    /// categorical axis, as a tornado chart names its bars). Empty: numbered ticks.
    pub y_names: Vec<(f64, String)>,
}

impl Panel {
    /// An empty linear panel with the given texts; add series with [`Panel::with`].
    pub(crate) fn new(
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
            y_names: Vec::new(),
        }
    }

    /// This panel with `series` appended.
    pub(crate) fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// This panel with names on its y axis ([`Panel::y_names`]).
    pub(crate) fn with_y_names(mut self, names: Vec<(f64, String)>) -> Self {
        self.y_names = names;
        self
    }

    /// This panel with the given y scale.
    pub(crate) fn with_y_scale(mut self, scale: Scale) -> Self {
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
    pub(crate) fn new(title: impl Into<String>, columns: usize, panels: Vec<Panel>) -> Self {
        Figure {
            title: title.into(),
            panels,
            columns,
            width_px: DEFAULT_WIDTH_PX,
            panel_height_px: DEFAULT_PANEL_HEIGHT_PX,
        }
    }

    /// Grid columns actually used: `columns`, but no more than there are panels.
    pub(super) fn used_columns(&self) -> usize {
        self.columns.min(self.panels.len()).max(1)
    }

    /// Number of grid rows.
    pub(super) fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.used_columns())
    }

    /// Height of the title band in pixels.
    pub(super) fn title_band_px(&self) -> u32 {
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

/// Where a panel's series are drawn: its plotting area (inside the axes), in figure pixels.
/// `left..right` and `top..bottom` are the pixel columns and rows it covers (right and bottom
/// excluded); in the SVG, the same numbers are the rectangle's edges in user units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlotArea {
    /// First pixel column.
    pub left: u32,
    /// First pixel row.
    pub top: u32,
    /// One past the last pixel column.
    pub right: u32,
    /// One past the last pixel row.
    pub bottom: u32,
}

impl PlotArea {
    /// Whether pixel `(x, y)` (column, row) lies inside.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.left..self.right).contains(&x) && (self.top..self.bottom).contains(&y)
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
