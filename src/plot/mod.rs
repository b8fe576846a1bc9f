//! Plots (SVG and PNG) drawn from result data the caller already has (read back from the CSV or
//! JSON it wrote): this module only draws, it never computes physics.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each a set of [`Series`] of `(x, y)` points. A figure
//! is drawn once, as an SVG document ([`render_svg`]); its PNG ([`render_png`]) is that document
//! rasterised, so that both files show the same picture. [`write_svg`], [`write_png`] and
//! [`write_svg_and_png`] write them; rendering happens in memory, files are written atomically.
//!
//! Drawing rules:
//! - Axis ranges come from the data (all series of the panel) with a small margin. Points with
//!   a non-finite coordinate, or beyond ±1e300, are skipped and break a line into pieces; on a
//!   [`Scale::Log`] axis so are points with `y <= 0`. A panel without any drawable point gets
//!   the range 0..1 (1..10 on a log axis) and a "no data" note; a constant series gets a range
//!   around its value.
//! - Panels of one figure that have the same non-empty `x_label` share their x range.
//! - Every series, and the legend, is clipped to its panel's plotting area ([`layout`] gives
//!   the areas): nothing a panel draws reaches into the axes or another panel.
//! - Series colours come from a fixed palette of nine colours ([`series_color`]), by series
//!   index in the panel (the tenth series reuses the first colour). Series are drawn in order,
//!   so put a [`Style::Highlight`] series last to draw it on top.
//! - A panel with more than one series gets a legend (series with an empty label are left out
//!   of it), placed in the corner of the plot that covers the fewest data points.
//! - Text: SVG files never need a font (text is measured with a built-in width table and left
//!   to the viewer's sans-serif font). PNG text is set in the font found by [`system_font`];
//!   if none is found the PNG is still written, without any text.

pub mod animation;
mod draw;
pub mod figure;
mod raster;
mod scale;
mod svg;
mod text;

pub use figure::{
    Figure, Panel, PlotArea, PlotError, Scale, Series, Style, DEFAULT_PANEL_HEIGHT_PX,
    DEFAULT_WIDTH_PX, MAX_FIGURE_PIXELS, MIN_PANEL_HEIGHT_PX, MIN_PANEL_WIDTH_PX,
};
pub use text::{system_font, FONT_ENV};

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use draw::draw_figure;
use svg::SvgDocument;

/// Render `fig` as an SVG document (text only: needs no font file, identical on every machine).
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    Ok(render_svg_and_layout(fig)?.0)
}

/// Each panel's plotting area in `fig`'s pixels, in panel order: where its series belong. The
/// areas are the ones the drawing lays out (the figure is drawn to find them), so that a reader
/// of the pictures can check them against the same rectangles.
pub fn layout(fig: &Figure) -> Result<Vec<PlotArea>, PlotError> {
    Ok(render_svg_and_layout(fig)?.1)
}

/// The SVG document of `fig` and its panels' plotting areas.
fn render_svg_and_layout(fig: &Figure) -> Result<(String, Vec<PlotArea>), PlotError> {
    fig.validate()?;
    let mut out = String::new();
    let areas;
    {
        let root = SvgDocument::new(&mut out, fig.size_px()).into_drawing_area();
        areas = draw_figure(fig, &root).map_err(|message| PlotError::Render {
            format: "SVG",
            message,
        })?;
        root.present().map_err(|e| PlotError::Render {
            format: "SVG",
            message: e.to_string(),
        })?;
    }
    Ok((out, areas))
}

/// The colour of the `index`-th series of a panel (`[r, g, b]`): the palette repeats after nine.
pub fn series_color(index: usize) -> [u8; 3] {
    let c = draw::PALETTE[index % draw::PALETTE.len()];
    [c.0, c.1, c.2]
}

/// Render `fig` as PNG file bytes (8-bit RGB): its SVG document rasterised, with text if
/// [`system_font`] finds a font and without any text otherwise.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    png_of(fig, &render_svg(fig)?, system_font().is_some())
}

/// The PNG file bytes of `fig`, whose SVG document is `svg`; `text` false leaves text out
/// (tests compare the two).
fn png_of(fig: &Figure, svg: &str, text: bool) -> Result<Vec<u8>, PlotError> {
    let (w, h) = fig.size_px();
    // Bounded by MAX_FIGURE_PIXELS, checked in validate().
    let rgb = raster::rasterise(svg, (w, h), text)?;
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

/// Writes `<stem>.svg` and `<stem>.png` (the same picture), returns both paths (SVG first).
/// Both are rendered before either is written; `stem` keeps any dots it has (`fig.v2` gives
/// `fig.v2.svg`).
pub fn write_svg_and_png(fig: &Figure, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    let svg = render_svg(fig)?;
    let png = png_of(fig, &svg, system_font().is_some())?;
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

#[cfg(test)]
mod tests {
    use super::draw::PALETTE;
    use super::figure::TITLE_BAND_PX;
    use super::scale::*;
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
        let hidden = png_of(&fig, &render_svg(&fig).unwrap(), false).unwrap();
        assert_eq!(png_size(&hidden), (900, 540));
    }

    #[test]
    fn png_text_uses_the_system_font_and_is_left_out_without_one() {
        assert!(
            system_font().is_some(),
            "no font found: install fonts-dejavu-core (scripts/ensure-deps) or set {FONT_ENV}"
        );
        let fig = three_series_figure();
        let with_text = png_of(&fig, &render_svg(&fig).unwrap(), true).unwrap();
        let without = png_of(&fig, &render_svg(&fig).unwrap(), false).unwrap();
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

    /// Pixels of `png` that are not grey (a series colour or a blend of one with white) and lie
    /// outside every area of `areas`.
    fn coloured_outside(png: &[u8], areas: &[PlotArea]) -> usize {
        let img = image::load_from_memory(png).unwrap().to_rgb8();
        img.enumerate_pixels()
            .filter(|(_, _, p)| {
                let [r, g, b] = p.0.map(i32::from);
                r.max(g).max(b) - r.min(g).min(b) > 16
            })
            .filter(|(x, y, _)| !areas.iter().any(|a| a.contains(*x, *y)))
            .count()
    }

    #[test]
    fn series_markers_and_legends_are_clipped_to_the_plotting_area() {
        // Narrow panels: the 2 % x margin is about 2 px, less than a big dot's 6 px radius, so
        // the corner dots and the markers at the ends of the range reach over the axes; the
        // 12-entry legend is taller than the plot.
        let corners = vec![(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];
        let dots = Panel::new("", "x", "y")
            .with(Series::new("", Style::Highlight, vec![(0.0, 0.0)]))
            .with(Series::new("", Style::Highlight, vec![(1.0, 1.0)]))
            .with(Series::new("", Style::Markers, corners.clone()));
        let legend = (0..12).fold(Panel::new("", "x", "y"), |p, i| {
            p.with(Series::new(
                format!("series {i}"),
                Style::LineAndMarkers,
                corners.clone(),
            ))
        });
        let mut fig = Figure::new("", 4, vec![dots.clone(), legend, dots.clone(), dots]);
        fig.width_px = 4 * MIN_PANEL_WIDTH_PX;
        fig.panel_height_px = MIN_PANEL_HEIGHT_PX;
        let svg = render_svg(&fig).unwrap();
        let areas = layout(&fig).unwrap();
        assert_eq!(areas.len(), 4);
        // One clip path per panel, its rectangle the panel's plotting area.
        for (k, a) in areas.iter().enumerate() {
            let rect = format!(
                "<clipPath id=\"plot-{}\">\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>",
                k + 1,
                a.left,
                a.top,
                a.right - a.left,
                a.bottom - a.top
            );
            assert!(svg.contains(&rect), "panel {k}: no {rect}");
        }
        assert_eq!(svg.matches("<g clip-path=").count(), 4);
        assert_eq!(svg.matches("</g>").count(), 4);
        // Every series element is inside a clipped group.
        let mut open = false;
        for l in svg.lines() {
            if l.starts_with("<g clip-path=") {
                open = true;
            } else if l == "</g>" {
                open = false;
            } else if (l.starts_with("<circle") || l.starts_with("<polyline"))
                && !l.contains("stroke=\"#000000\"")
            {
                // A series' line or marker (the axes are black polylines).
                assert!(open, "unclipped: {l}");
            }
        }
        let png = render_png(&fig).unwrap();
        assert_eq!(coloured_outside(&png, &areas), 0);
        // The unclipped drawing does reach out of the plotting areas: the check can fail.
        let unclipped: String = svg
            .lines()
            .filter(|l| !l.starts_with("<g clip-path=") && *l != "</g>")
            .map(|l| format!("{l}\n"))
            .collect();
        let leaked = png_of(&fig, &unclipped, false).unwrap();
        assert!(coloured_outside(&leaked, &areas) > 50);
    }

    #[test]
    fn named_y_ticks_replace_the_numbers() {
        let bars = [("mass", 0.5), ("friction", -0.25), ("delay", 0.125)];
        // A name out of the y range is left out.
        let names = bars
            .iter()
            .enumerate()
            .map(|(k, (n, _))| ((3 - k) as f64, n.to_string()))
            .chain([(9.0, "far".to_string())])
            .collect();
        let panel = bars
            .iter()
            .enumerate()
            .fold(Panel::new("", "coefficient", "input"), |p, (k, (_, v))| {
                let y = (3 - k) as f64;
                p.with(Series::new("", Style::Highlight, vec![(0.0, y), (*v, y)]))
            })
            .with_y_names(names);
        let svg = render_svg(&Figure::new("", 1, vec![panel])).unwrap();
        for name in ["mass", "friction", "delay"] {
            assert_eq!(
                svg.matches(&format!(">\n{name}\n</text>")).count(),
                1,
                "{name}"
            );
        }
        assert!(!svg.contains(">\nfar\n<"));
        // No numbered y tick (1, 2 or 3), no legend box.
        for number in ["1", "2", "3", "1.0", "2.0", "3.0"] {
            assert!(!svg.contains(&format!(">\n{number}\n</text>")), "{number}");
        }
        assert!(!svg.contains("opacity=\"0.85\""));
        // The y label area widens for the longest name: the plot starts further right.
        let numbered = Panel::new("", "coefficient", "input").with(Series::new(
            "",
            Style::Highlight,
            vec![(0.0, 1.0), (0.5, 3.0)],
        ));
        let named = numbered
            .clone()
            .with_y_names(vec![(2.0, "a much longer name".into())]);
        let left = |p: Panel| layout(&Figure::new("", 1, vec![p])).unwrap()[0].left;
        assert!(left(named) > left(numbered) + 60);
    }
}
