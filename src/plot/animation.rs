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
    let mut bytes = Vec::new();
    {
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(&mut bytes, 10);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| PlotError::Encode(e.to_string()))?;
        let delay = image::Delay::from_numer_denom_ms(scene.delay_ms.max(20), 1);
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
            let rgba: Vec<u8> = rgb
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect();
            let img = image::RgbaImage::from_raw(WIDTH, HEIGHT, rgba)
                .expect("the buffer has WIDTH·HEIGHT pixels");
            enc.encode_frame(image::Frame::from_parts(img, 0, 0, delay))
                .map_err(|e| PlotError::Encode(e.to_string()))?;
        }
    }
    crate::fsutil::write_atomic(path, &bytes).map_err(|source| PlotError::Write {
        path: path.to_path_buf(),
        source,
    })
}
