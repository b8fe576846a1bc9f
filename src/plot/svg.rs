//! The SVG document of a figure, with each panel's drawing clipped to its plotting area.
//!
//! Plotters' backends cannot clip: a thick line, a marker or a legend near an axis crosses it.
//! SVG can, so [`SvgDocument`] owns the document and lets the drawing open a group clipped to
//! a rectangle ([`ClipTo`]) and close it ([`EndClip`]) between elements. Every element itself
//! is still written by plotters' SVG backend (one short-lived backend per element), so an
//! element reads exactly as plotters writes it. Text is measured with the built-in width table
//! ([`approx_text_width`]): an SVG never needs a font file and is identical on every machine.

use std::fmt::Write as _;

use plotters::element::{Drawable, PointCollection};
use plotters::prelude::SVGBackend;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

use super::text::approx_text_width;

/// A drawing backend that writes an SVG document into a string, with clipped groups.
pub(super) struct SvgDocument<'a> {
    out: &'a mut String,
    size: (u32, u32),
    /// The `<svg …>` line plotters opens every document with.
    head: String,
    /// Clip paths written so far (their ids are `plot-1`, `plot-2`, …).
    clips: usize,
    /// Whether a clipped group is open.
    clipped: bool,
    /// Whether the document is complete.
    finished: bool,
}

/// The line plotters closes every document with.
const TAIL: &str = "</svg>\n";

impl<'a> SvgDocument<'a> {
    /// A document of `size` pixels, appended to `out`.
    pub(super) fn new(out: &'a mut String, size: (u32, u32)) -> Self {
        let mut empty = String::new();
        drop(SVGBackend::with_string(&mut empty, size));
        let head = empty.strip_suffix(TAIL).unwrap_or(&empty).to_string();
        out.push_str(&head);
        SvgDocument {
            out,
            size,
            head,
            clips: 0,
            clipped: false,
            finished: false,
        }
    }

    /// Append what `draw` writes on a fresh plotters SVG backend, without its document tags.
    fn element(
        &mut self,
        draw: impl FnOnce(&mut SVGBackend<'_>) -> Result<(), DrawingErrorKind<std::io::Error>>,
    ) -> Result<(), DrawingErrorKind<std::io::Error>> {
        let mut text = String::new();
        {
            let mut backend = SVGBackend::with_string(&mut text, self.size);
            draw(&mut backend)?;
            backend.present()?;
        }
        let body = text.strip_prefix(self.head.as_str()).unwrap_or(&text);
        self.out.push_str(body.strip_suffix(TAIL).unwrap_or(body));
        Ok(())
    }

    /// Open a group clipped to the rectangle from `upper_left` to `bottom_right` (closing any
    /// group still open).
    fn begin_clip(&mut self, upper_left: BackendCoord, bottom_right: BackendCoord) {
        self.end_clip();
        self.clips += 1;
        let id = format!("plot-{}", self.clips);
        let (x, y) = upper_left;
        let (w, h) = (bottom_right.0 - x, bottom_right.1 - y);
        let _ = write!(
            self.out,
            "<defs>\n<clipPath id=\"{id}\">\n<rect x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\"/>\n</clipPath>\n</defs>\n<g clip-path=\"url(#{id})\">\n"
        );
        self.clipped = true;
    }

    /// Close the clipped group, if one is open.
    fn end_clip(&mut self) {
        if std::mem::take(&mut self.clipped) {
            self.out.push_str("</g>\n");
        }
    }
}

impl Drop for SvgDocument<'_> {
    fn drop(&mut self) {
        let _ = self.present();
    }
}

impl DrawingBackend for SvgDocument<'_> {
    type ErrorType = std::io::Error;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if !std::mem::replace(&mut self.finished, true) {
            self.end_clip();
            self.out.push_str(TAIL);
        }
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.draw_pixel(point, color))
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.draw_line(from, to, style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.draw_rect(upper_left, bottom_right, style, fill))
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.draw_path(path, style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.draw_circle(center, radius, style, fill))
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.fill_polygon(vert, style))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.draw_text(text, style, pos))
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        Ok((
            approx_text_width(text, style.size()).ceil() as u32,
            (style.size() / 1.24).ceil() as u32,
        ))
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.element(|b| b.blit_bitmap(pos, size, src))
    }
}

/// Drawn on a drawing area: opens a group clipped to the rectangle between its two corners
/// (in the area's coordinates); everything drawn until [`EndClip`] is cut at its edges.
pub(super) struct ClipTo(pub(super) [BackendCoord; 2]);

/// Drawn on a drawing area: closes the group [`ClipTo`] opened.
pub(super) struct EndClip;

impl<'b> PointCollection<'b, BackendCoord> for &'b ClipTo {
    type Point = &'b BackendCoord;
    type IntoIter = &'b [BackendCoord];
    fn point_iter(self) -> Self::IntoIter {
        &self.0
    }
}

impl Drawable<SvgDocument<'_>> for ClipTo {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut SvgDocument<'_>,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<std::io::Error>> {
        if let (Some(a), Some(b)) = (pos.next(), pos.next()) {
            backend.begin_clip(a, b);
        }
        Ok(())
    }
}

impl<'b> PointCollection<'b, BackendCoord> for &'b EndClip {
    type Point = &'b BackendCoord;
    type IntoIter = [&'b BackendCoord; 0];
    fn point_iter(self) -> Self::IntoIter {
        []
    }
}

impl Drawable<SvgDocument<'_>> for EndClip {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        _: I,
        backend: &mut SvgDocument<'_>,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<std::io::Error>> {
        backend.end_clip();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};

    use super::{ClipTo, EndClip, SvgDocument, TAIL};

    /// A few elements of every kind the figures use, drawn on `area`.
    fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>) {
        area.fill(&WHITE).unwrap();
        area.draw(&PathElement::new(
            vec![(1, 2), (30, 40), (50, 10)],
            ShapeStyle::from(&RED).stroke_width(3),
        ))
        .unwrap();
        area.draw(&Circle::new((20, 20), 4, BLUE.filled())).unwrap();
        area.draw(&Rectangle::new([(5, 5), (25, 15)], BLACK.mix(0.3)))
            .unwrap();
        let style = ("sans-serif", 15.0)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new("a < b & c", (10, 30), style)).unwrap();
    }

    #[test]
    fn elements_read_as_plotters_writes_them_and_clipping_adds_only_the_group() {
        let size = (80, 60);
        let mut plain = String::new();
        {
            let area = SVGBackend::with_string(&mut plain, size).into_drawing_area();
            draw(&area);
            area.present().unwrap();
        }
        let mut ours = String::new();
        {
            let area = SvgDocument::new(&mut ours, size).into_drawing_area();
            draw(&area);
            area.present().unwrap();
        }
        assert_eq!(ours, plain);

        let mut clipped = String::new();
        {
            let area = SvgDocument::new(&mut clipped, size).into_drawing_area();
            let (_, inner) = area.split_horizontally(10);
            inner.draw(&ClipTo([(0, 5), (40, 45)])).unwrap();
            draw(&area);
            inner.draw(&EndClip).unwrap();
            // A second group, left open: closed with the document.
            inner.draw(&ClipTo([(0, 0), (1, 1)])).unwrap();
            area.present().unwrap();
        }
        let group = "<defs>\n<clipPath id=\"plot-1\">\n\
                     <rect x=\"10\" y=\"5\" width=\"40\" height=\"40\"/>\n\
                     </clipPath>\n</defs>\n<g clip-path=\"url(#plot-1)\">\n";
        let head_len = plain.find('\n').unwrap() + 1;
        let body = &plain[head_len..plain.len() - TAIL.len()];
        let second = "<defs>\n<clipPath id=\"plot-2\">\n\
                      <rect x=\"10\" y=\"0\" width=\"1\" height=\"1\"/>\n\
                      </clipPath>\n</defs>\n<g clip-path=\"url(#plot-2)\">\n</g>\n";
        let expected = format!("{}{group}{body}</g>\n{second}{TAIL}", &plain[..head_len]);
        assert_eq!(clipped, expected);
    }
}
