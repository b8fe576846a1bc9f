//! Drawing a prepared figure as an SVG document: the title band, the panel grid, axes, series
//! and legends, each panel's series and legend clipped to its plotting area.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::figure::{Figure, Panel, PlotArea, Scale, Series, Style, TITLE_BAND_PX};
use super::scale::{
    display_point, linear_ticks, log_ticks, prepare, Axis, PreparedPanel, Segments, Tick,
};
use super::svg::{ClipTo, EndClip, SvgDocument};
use super::text::FAMILY;

/// Height of the x tick labels and x axis label below a plot, in pixels.
const X_LABEL_AREA_PX: u32 = 48;

/// The series colours, in order (the "tab10" colours without the grey, which the grid uses).
pub(super) const PALETTE: [RGBColor; 9] = [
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

fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Draw the whole figure on `root`; returns each panel's plotting area, in panel order.
pub(super) fn draw_figure(
    fig: &Figure,
    root: &DrawingArea<SvgDocument<'_>, Shift>,
) -> Result<Vec<PlotArea>, String> {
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
    let mut areas = Vec::with_capacity(prepared.len());
    for (i, ((p, ticks), cell)) in prepared.iter().zip(y_ticks).zip(cells.iter()).enumerate() {
        areas.push(draw_panel(
            p,
            ticks,
            label_area[i % label_area.len()],
            cell,
        )?);
    }
    Ok(areas)
}

/// Height of a panel's plotting area in a cell `cell_h` pixels high, approximately.
fn plot_height(panel: &Panel, cell_h: u32) -> u32 {
    let caption_px = if panel.title.is_empty() { 8 } else { 30 };
    cell_h.saturating_sub(caption_px + X_LABEL_AREA_PX + 10)
}

/// Y ticks of a prepared panel: its names where it has them ([`Panel::y_names`], those in
/// range), or labels at least 45 px apart (28 px for decades on a log axis, which look
/// sparser).
fn y_ticks_for(p: &PreparedPanel<'_>, cell_h: u32) -> Vec<Tick> {
    if !p.panel.y_names.is_empty() {
        return p
            .panel
            .y_names
            .iter()
            .filter_map(|(y, name)| {
                let (_, at) = display_point(0.0, *y, p.panel.y_scale)?;
                p.y_range.contains(&at).then(|| Tick {
                    at,
                    label: name.clone(),
                })
            })
            .collect();
    }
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
/// width in pixels; returns its plotting area. Everything inside the plotting area (series,
/// legend, "no data") is clipped to it: a line's width, a marker's radius or a legend taller
/// than the plot would otherwise cross the axes into the next panel.
fn draw_panel(
    p: &PreparedPanel<'_>,
    y_ticks: Vec<Tick>,
    y_label_area: u32,
    area: &DrawingArea<SvgDocument<'_>, Shift>,
) -> Result<PlotArea, String> {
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

    let plot = chart.plotting_area().strip_coord_spec();
    let (w, h) = plot.dim_in_pixel();
    plot.draw(&ClipTo([(0, 0), (w as i32, h as i32)]))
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

    if !p.has_data {
        let grey = BLACK.mix(0.5);
        let style = font(LEGEND_SIZE)
            .color(&grey)
            .pos(Pos::new(HPos::Center, VPos::Center));
        plot.draw(&Text::new("no data", (w as i32 / 2, h as i32 / 2), style))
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
        draw_legend(&plot, panel, &p.segments, &pixels)?;
    }
    plot.draw(&EndClip).map_err(err)?;
    let (x, y) = plot.get_pixel_range();
    let px = |v: i32| u32::try_from(v).unwrap_or(0);
    Ok(PlotArea {
        left: px(x.start),
        top: px(y.start),
        right: px(x.end),
        bottom: px(y.end),
    })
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
