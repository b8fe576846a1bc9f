//! An animated side view of one jump (GIF): the robot drawn from the simulated positions of its
//! parts every few milliseconds, the ground, the path of the centre of mass and, from takeoff,
//! its ballistic prediction, so that a reader sees at a glance whether a jump is physical.
//!
//! The scene is plain data ([`Scene`]); the caller builds it from its simulation records. Both
//! axes use the same scale (metres are metres in x and z), fixed over the whole animation.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::figure::PlotError;
use super::text::{system_font, TextBackend, TextMode, FAMILY};

/// One picture of the animation: positions in the side view (world x, z) \[m\].
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFrame {
    /// Simulation time \[s\].
    pub time: f64,
    /// Hips (left, right).
    pub hips: [(f64, f64); 2],
    /// Knees (left, right).
    pub knees: [(f64, f64); 2],
    /// Feet (shank tips, left, right).
    pub feet: [(f64, f64); 2],
    /// Centre of mass.
    pub com: (f64, f64),
    /// A word for the phase (`ground`, `push-off`, `air`, `landing`).
    pub phase: &'static str,
    /// Index of this frame's state in [`Scene::com_path`] (the path is drawn up to it).
    pub path_index: usize,
}

/// A whole animation.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Title drawn at the top of every frame.
    pub title: String,
    /// The frames, in time order.
    pub frames: Vec<SceneFrame>,
    /// The COM at every simulation step.
    pub com_path: Vec<(f64, f64)>,
    /// The ballistic flight of the COM from takeoff to landing (empty if the robot never left
    /// the ground), and the index in `com_path` at which it starts.
    pub ballistic: Vec<(f64, f64)>,
    /// Where `ballistic` starts in `com_path`.
    pub ballistic_from: usize,
    /// Foot radius \[m\], for the drawing.
    pub foot_radius: f64,
    /// Delay between frames \[ms\] (the time between frames, for real-time playback).
    pub delay_ms: u32,
}

/// Frame size in pixels.
const WIDTH: u32 = 720;
const HEIGHT: u32 = 400;

const LEG: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
const BODY: RGBColor = RGBColor(0x40, 0x40, 0x48);
const COM: RGBColor = RGBColor(0xd6, 0x27, 0x28);
const PREDICTION: RGBColor = RGBColor(0x2c, 0xa0, 0x2c);
const GROUND: RGBColor = RGBColor(0x8c, 0x56, 0x4b);

/// The x and z ranges (equal scale) that hold every point of the scene with a margin.
fn ranges(scene: &Scene) -> ((f64, f64), (f64, f64)) {
    let pts = scene
        .frames
        .iter()
        .flat_map(|f| f.hips.iter().chain(&f.knees).chain(&f.feet).copied())
        .chain(scene.com_path.iter().copied())
        .chain(scene.ballistic.iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite() && p.0.abs() < 1e3 && p.1.abs() < 1e3);
    let (mut x0, mut x1, mut z1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for (x, z) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        z1 = z1.max(z);
    }
    if !x0.is_finite() {
        (x0, x1) = (-0.5, 0.5);
    }
    let margin = 0.1;
    let (mut xa, mut xb) = (x0 - margin, x1 + margin);
    let (za, mut zb) = (-0.05, z1 + margin);
    // Equal scale: widen whichever range is short for the frame's aspect ratio.
    let aspect = f64::from(WIDTH) / f64::from(HEIGHT - 40);
    let (w, h) = (xb - xa, zb - za);
    if w / h < aspect {
        let extra = h * aspect - w;
        xa -= extra / 2.0;
        xb += extra / 2.0;
    } else {
        zb = za + w / aspect;
    }
    ((xa, xb), (za, zb))
}

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Render {
        format: "GIF",
        message: e.to_string(),
    }
}

/// Draw one frame.
fn draw_frame<DB: DrawingBackend>(
    scene: &Scene,
    f: &SceneFrame,
    (xr, zr): ((f64, f64), (f64, f64)),
    root: &DrawingArea<DB, Shift>,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(err)?;
    let (top, plot) = root.split_vertically(40);
    let style = (FAMILY, 18.0)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    top.draw(&Text::new(
        format!("{}   t = {:.3} s   {}", scene.title, f.time, f.phase),
        (10, 20),
        style,
    ))
    .map_err(err)?;
    let mut chart = ChartBuilder::on(&plot)
        .margin(4)
        .build_cartesian_2d(xr.0..xr.1, zr.0..zr.1)
        .map_err(err)?;
    // Ground (the floor plane is z = 0).
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(xr.0, 0.0), (xr.1, 0.0)],
            GROUND.stroke_width(3),
        )))
        .map_err(err)?;
    // COM path so far, and the ballistic prediction from takeoff.
    if !scene.ballistic.is_empty() && f.path_index >= scene.ballistic_from {
        chart
            .draw_series(
                scene
                    .ballistic
                    .iter()
                    .step_by(4)
                    .map(|&p| Circle::new(p, 1, PREDICTION.filled())),
            )
            .map_err(err)?;
    }
    let upto = (f.path_index + 1).min(scene.com_path.len());
    if upto > 1 {
        chart
            .draw_series(std::iter::once(PathElement::new(
                scene.com_path[..upto].to_vec(),
                COM.stroke_width(2),
            )))
            .map_err(err)?;
    }
    // The robot: torso between the hips, thighs, shanks, feet, COM.
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![f.hips[0], f.hips[1]],
            BODY.stroke_width(8),
        )))
        .map_err(err)?;
    for s in 0..2 {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![f.hips[s], f.knees[s], f.feet[s]],
                LEG.stroke_width(4),
            )))
            .map_err(err)?;
    }
    let px_per_m = f64::from(WIDTH) / (xr.1 - xr.0);
    let foot_px = ((scene.foot_radius * px_per_m).round() as i32).max(2);
    chart
        .draw_series(
            f.feet
                .iter()
                .map(|&p| Circle::new(p, foot_px, BODY.filled())),
        )
        .map_err(err)?;
    chart
        .draw_series(f.hips.iter().map(|&p| Circle::new(p, 4, WHITE.filled())))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Circle::new(f.com, 5, COM.filled())))
        .map_err(err)?;
    // Legend.
    let small = (FAMILY, 14.0).into_font();
    let legend = [
        ("centre of mass", COM),
        ("ballistic flight from takeoff", PREDICTION),
    ];
    for (k, (label, c)) in legend.iter().enumerate() {
        let y = 12 + 18 * k as i32;
        plot.draw(&Rectangle::new(
            [(WIDTH as i32 - 250, y - 2), (WIDTH as i32 - 230, y + 2)],
            c.filled(),
        ))
        .map_err(err)?;
        plot.draw(&Text::new(
            *label,
            (WIDTH as i32 - 224, y),
            small.color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// Render every frame and write the GIF to `path` (atomically), looping forever.
pub(crate) fn write_gif(scene: &Scene, path: &Path) -> Result<(), PlotError> {
    if scene.frames.is_empty() {
        return Err(PlotError::InvalidFigure(format!(
            "animation {:?} has no frames",
            scene.title
        )));
    }
    let mode = if system_font().is_some() {
        TextMode::Font
    } else {
        TextMode::Hidden
    };
    let r = ranges(scene);
    let encode = |e: gif::EncodingError| PlotError::Encode(e.to_string());
    let mut bytes = Vec::new();
    {
        let (w, h) = (WIDTH as u16, HEIGHT as u16);
        let mut enc = gif::Encoder::new(&mut bytes, w, h, &[]).map_err(encode)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(encode)?;
        // GIF delays are in hundredths of a second.
        let delay = (f64::from(scene.delay_ms.max(20)) / 10.0).round() as u16;
        for f in &scene.frames {
            let mut rgb = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
            {
                let backend =
                    TextBackend::new(BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT)), mode);
                let root = backend.into_drawing_area();
                draw_frame(scene, f, r, &root)?;
                root.present().map_err(|e| PlotError::Render {
                    format: "GIF",
                    message: e.to_string(),
                })?;
            }
            let (palette, pixels) = palette_of(&rgb);
            let mut frame = gif::Frame::from_palette_pixels(w, h, pixels, palette, None);
            frame.delay = delay;
            enc.write_frame(&frame).map_err(encode)?;
        }
    }
    crate::fsutil::write_atomic(path, &bytes).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// A frame's palette (RGB triples, at most 256) and its pixels as indices into it. A drawing of
/// flat colours has few colours but for the anti-aliased edges of its text and lines: the 256
/// most frequent colours are kept exactly (every colour, if there are no more), and each rarer
/// one, a blend at an edge, takes the nearest of them. A general quantiser (NeuQuant) would
/// shift the flat colours too, at fifty times the cost.
fn palette_of(rgb: &[u8]) -> (Vec<u8>, Vec<u8>) {
    let key = |p: &[u8]| u32::from(p[0]) << 16 | u32::from(p[1]) << 8 | u32::from(p[2]);
    // Counted by runs: a drawing's pixels come in long runs of one colour, and a hash per run
    // rather than per pixel is most of the speed.
    let mut counts: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
    let mut run: Option<(u32, usize)> = None;
    for c in rgb.chunks_exact(3).map(key) {
        match &mut run {
            Some((k, n)) if *k == c => *n += 1,
            _ => {
                if let Some((k, n)) = run.replace((c, 1)) {
                    *counts.entry(k).or_default() += n;
                }
            }
        }
    }
    if let Some((k, n)) = run {
        *counts.entry(k).or_default() += n;
    }
    let mut colours: Vec<(usize, u32)> = counts.iter().map(|(&c, &n)| (n, c)).collect();
    // The most frequent first; ties in colour order, so that the palette is deterministic.
    colours.sort_unstable_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let kept: Vec<u32> = colours.iter().take(256).map(|&(_, c)| c).collect();
    let channels = |c: u32| {
        [
            (c >> 16) as i32,
            ((c >> 8) & 0xff) as i32,
            (c & 0xff) as i32,
        ]
    };
    let nearest = |c: u32| -> u8 {
        let x = channels(c);
        let mut best = (i32::MAX, 0u8);
        for (k, &p) in kept.iter().enumerate() {
            let y = channels(p);
            let d = (0..3).map(|i| (x[i] - y[i]).pow(2)).sum::<i32>();
            if d < best.0 {
                best = (d, k as u8);
            }
        }
        best.1
    };
    let index: std::collections::HashMap<u32, u8> = colours
        .iter()
        .enumerate()
        .map(|(k, &(_, c))| (c, if k < 256 { k as u8 } else { nearest(c) }))
        .collect();
    let mut last = (u32::MAX, 0u8);
    let pixels = rgb
        .chunks_exact(3)
        .map(|p| {
            let c = key(p);
            if c != last.0 {
                last = (c, index[&c]);
            }
            last.1
        })
        .collect();
    let palette = kept
        .iter()
        .flat_map(|&c| channels(c).map(|v| v as u8))
        .collect();
    (palette, pixels)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Up to 256 colours, a frame is stored exactly; beyond, the 256 most frequent colours
    /// stay exact and each rarer one takes the nearest of them.
    #[test]
    fn a_frames_palette_keeps_its_frequent_colours_exactly() {
        let rgb_of = |palette: &[u8], pixels: &[u8]| -> Vec<u8> {
            pixels
                .iter()
                .flat_map(|&k| palette[3 * k as usize..3 * k as usize + 3].to_vec())
                .collect()
        };
        let few: Vec<u8> = (0..1000)
            .flat_map(|k| [[255u8, 255, 255], [200, 30, 40], [0, 0, 0]][k % 3])
            .collect();
        let (palette, pixels) = palette_of(&few);
        assert_eq!(palette.len(), 9);
        assert!(rgb_of(&palette, &pixels) == few);

        // 300 colours: grey g (g < 256) twice each, and 44 once each with a blue of 1.
        let mut many: Vec<u8> = (0..256u32)
            .flat_map(|g| [g as u8, g as u8, g as u8, g as u8, g as u8, g as u8])
            .collect();
        many.extend((0..44u8).flat_map(|g| [g, g, 1 + g]));
        let (palette, pixels) = palette_of(&many);
        assert_eq!(palette.len(), 768);
        let back = rgb_of(&palette, &pixels);
        assert!(back[..1536] == many[..1536], "a frequent colour changed");
        for (a, b) in back[1536..].chunks(3).zip(many[1536..].chunks(3)) {
            // (g, g, g + 1) is nearest to (g, g, g): one unit of blue off.
            assert_eq!([a[0], a[1], a[2] + 1], [b[0], b[1], b[2]]);
        }
    }
}
