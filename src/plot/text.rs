//! Text for the plots: the system font PNG text is set in, the width table SVG text is laid out
//! with, and a drawing-backend wrapper that decides how the animation's text is drawn.
//!
//! Plotters measures text (to place tick labels, captions and so on) through a registered
//! font, even for SVG output, which itself only writes `<text>` elements. The figures' SVG
//! backend measures with [`approx_text_width`] instead, so that an SVG is byte-identical on
//! every machine and never needs a font file; their PNG is that SVG rasterised with the
//! system font. The animation draws on plotters' bitmap backend through [`TextBackend`], with
//! the system font, or without text when there is none.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// Environment variable naming a TTF/OTF file to use for PNG text instead of the system search.
pub const FONT_ENV: &str = "FIVEBAR_FONT";

/// Regular sans-serif fonts searched, in this order, after [`FONT_ENV`]. The first is Debian's
/// `fonts-dejavu-core` (installed by `scripts/ensure-deps`); the others are the same font on
/// Fedora, Arch and other common layouts, then Liberation Sans.
const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/local/share/fonts/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
];

/// The font family name used by the plots; the loaded font is registered under it.
pub(super) const FAMILY: &str = "sans-serif";

/// The font file used for PNG text, loading and registering it with plotters on first call.
///
/// Looks at `$FIVEBAR_FONT` first, then a few standard paths of DejaVu Sans (Debian package
/// `fonts-dejavu-core`) and Liberation Sans; the first file that reads and parses as a font
/// wins. If a bold sibling (`DejaVuSans-Bold.ttf`, `LiberationSans-Bold.ttf`) exists next to
/// it, it is used for titles. `None` means PNGs are written without any text (SVGs are not
/// affected: they never need a font file). The font bytes are loaded once per process and kept
/// for its lifetime (plotters requires `'static` font data).
pub fn system_font() -> Option<&'static Path> {
    static FONT: OnceLock<Option<PathBuf>> = OnceLock::new();
    FONT.get_or_init(|| {
        let from_env = std::env::var_os(FONT_ENV).map(PathBuf::from);
        from_env
            .into_iter()
            .chain(FONT_CANDIDATES.iter().map(PathBuf::from))
            .find(|p| register(p, FontStyle::Normal))
            .inspect(|regular| {
                if let Some(bold) = bold_sibling(regular) {
                    register(&bold, FontStyle::Bold);
                }
            })
    })
    .as_deref()
}

/// Read `path` and register it as [`FAMILY`] in `style`; false if unreadable or not a font.
fn register(path: &Path, style: FontStyle) -> bool {
    let Ok(bytes) = std::fs::read(path) else {
        return false;
    };
    // Plotters keeps `'static` font data; a file that fails to parse leaks its bytes, once.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    register_font(FAMILY, style, bytes).is_ok()
}

/// `Foo.ttf` / `Foo-Regular.ttf` -> `Foo-Bold.ttf` in the same directory, if it exists.
pub(super) fn bold_sibling(regular: &Path) -> Option<PathBuf> {
    let stem = regular.file_stem()?.to_str()?;
    let base = stem.strip_suffix("-Regular").unwrap_or(stem);
    let bold = regular.with_file_name(format!("{base}-Bold.ttf"));
    bold.is_file().then_some(bold)
}

/// How a [`TextBackend`] measures and draws text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum TextMode {
    /// Measure with the registered font and let the inner backend draw (a system font exists).
    Font,
    /// Measure with [`approx_text_width`] and draw no text at all (no system font).
    Hidden,
}

/// Width in pixels of `text` at plotters font size `size` (plotters' "size" is 1.24 em; the
/// SVG backend writes `font-size = size / 1.24`). Per-character widths follow DejaVu Sans,
/// which is wider than most sans-serif fonts, so labels laid out with it do not overlap.
pub(super) fn approx_text_width(text: &str, size: f64) -> f64 {
    let em = size / 1.24;
    let ems: f64 = text
        .chars()
        .map(|c| match c {
            'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '!' | '\'' | '|' => 0.29,
            'f' | 't' | 'r' | ' ' | '(' | ')' | '[' | ']' | '-' | '/' => 0.40,
            'm' | 'w' | 'M' | 'W' => 0.98,
            'A'..='Z' => 0.74,
            _ => 0.64,
        })
        .sum();
    ems * em
}

/// A drawing backend that forwards everything to `inner` except text, which follows `mode`.
pub(super) struct TextBackend<B> {
    inner: B,
    mode: TextMode,
}

impl<B> TextBackend<B> {
    pub(super) fn new(inner: B, mode: TextMode) -> Self {
        TextBackend { inner, mode }
    }
}

impl<B: DrawingBackend> DrawingBackend for TextBackend<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        match self.mode {
            TextMode::Font => self.inner.draw_text(text, style, pos),
            TextMode::Hidden => Ok(()),
        }
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        match self.mode {
            TextMode::Font => self.inner.estimate_text_size(text, style),
            TextMode::Hidden => Ok((
                approx_text_width(text, style.size()).ceil() as u32,
                (style.size() / 1.24).ceil() as u32,
            )),
        }
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn approx_width_scales_with_size_and_length() {
        let w = approx_text_width("gear ratio", 15.0);
        assert!((approx_text_width("gear ratio", 30.0) - 2.0 * w).abs() < 1e-9);
        assert!(approx_text_width("gear ratio gear ratio", 15.0) > 2.0 * w);
        assert_eq!(approx_text_width("", 15.0), 0.0);
        // "W" is wider than "i".
        assert!(approx_text_width("W", 15.0) > 3.0 * approx_text_width("i", 15.0));
    }

    #[test]
    fn bold_sibling_names() {
        let dir = tempfile::tempdir().unwrap();
        let reg = dir.path().join("Foo-Regular.ttf");
        assert_eq!(bold_sibling(&reg), None);
        std::fs::write(dir.path().join("Foo-Bold.ttf"), b"").unwrap();
        assert_eq!(bold_sibling(&reg), Some(dir.path().join("Foo-Bold.ttf")));
    }

    #[test]
    fn a_file_that_is_not_a_font_is_rejected() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.ttf");
        std::fs::write(&p, b"not a font").unwrap();
        assert!(!register(&p, FontStyle::Normal));
        assert!(!register(
            &dir.path().join("missing.ttf"),
            FontStyle::Normal
        ));
    }
}
