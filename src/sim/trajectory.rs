//! Trajectory files: one CSV row per simulation step, written from [`StepRecord`]s, and the
//! trajectory plot drawn from the same records.

use std::path::{Path, PathBuf};

use super::dc_motor::DcMotor;
use super::jump::StepRecord;
use crate::plot::PlotError;

/// CSV header of a trajectory file. `tau_*_nm` is the applied hip torque; the hip speed is the
/// one it was applied at, and current, voltage and power are what that step asked of the motor
/// (docs/motors.md); `vz_mps` is the base's vertical velocity the phase logic read.
pub const HEADER: &str = "step,time_s,x_m,z_m,hip_left_rad,knee_left_rad,hip_right_rad,knee_right_rad,tau_left_nm,tau_right_nm,phase,on_ground,energy_j,com_x_m,com_z_m,hip_speed_left_radps,hip_speed_right_radps,current_left_a,current_right_a,voltage_left_v,voltage_right_v,power_left_w,power_right_w,vz_mps";

/// The trajectory as CSV text (full-precision numbers).
pub fn to_csv(records: &[StepRecord]) -> String {
    let header = std::iter::once(HEADER.split(',').map(str::to_string).collect::<Vec<_>>());
    let rows = records.iter().map(|r| {
        vec![
            r.step.to_string(),
            r.time.to_string(),
            r.x.to_string(),
            r.z.to_string(),
            r.q[0].to_string(),
            r.q[1].to_string(),
            r.q[2].to_string(),
            r.q[3].to_string(),
            r.tau[0].to_string(),
            r.tau[1].to_string(),
            r.phase.name().to_string(),
            u8::from(r.on_ground).to_string(),
            r.energy.to_string(),
            r.frame.com[0].to_string(),
            r.frame.com[1].to_string(),
            r.hip_speed[0].to_string(),
            r.hip_speed[1].to_string(),
            r.current_a[0].to_string(),
            r.current_a[1].to_string(),
            r.voltage_v[0].to_string(),
            r.voltage_v[1].to_string(),
            (r.voltage_v[0] * r.current_a[0]).to_string(),
            (r.voltage_v[1] * r.current_a[1]).to_string(),
            r.vz.to_string(),
        ]
    });
    crate::fsutil::csv_text(header.chain(rows))
}

/// The two files [`plot`] writes for `path`: `path` with its extension (if any) replaced by
/// `.svg` and by `.png` (`jump`, `jump.svg` and `jump.png` all give `jump.svg` and `jump.png`).
pub fn plot_paths(path: &Path) -> [PathBuf; 2] {
    [path.with_extension("svg"), path.with_extension("png")]
}

/// Plot a trajectory ([`figure`]) to the SVG and PNG files of [`plot_paths`]. Both are rendered
/// before either is written.
pub fn plot(
    records: &[StepRecord],
    motors: &[DcMotor; 2],
    title: &str,
    path: &Path,
) -> Result<(), PlotError> {
    crate::plot::write_svg_and_png(&figure(records, motors, title), &path.with_extension(""))?;
    Ok(())
}

/// The trajectory figure: base x/z, hip and knee angles, hip torques, energy and phase against
/// time, like the paper's trajectory figure, and each hip's torque–speed plane with its motor's
/// envelope, `motors`.
pub fn figure(records: &[StepRecord], motors: &[DcMotor; 2], title: &str) -> crate::plot::Figure {
    use crate::plot::{Figure, Panel, Series, Style};
    let series = |label: &str, f: &dyn Fn(&StepRecord) -> f64| {
        Series::new(
            label,
            Style::Line,
            records.iter().map(|r| (r.time, f(r))).collect(),
        )
    };
    let t = "time (s)";
    let panels = vec![
        Panel::new("base position", t, "position (m)")
            .with(series("x", &|r| r.x))
            .with(series("z − z0", &|r| r.z)),
        Panel::new("hip angles", t, "angle (rad)")
            .with(series("hip left", &|r| r.q[0]))
            .with(series("hip right", &|r| r.q[2])),
        Panel::new("knee angles", t, "angle (rad)")
            .with(series("knee left", &|r| r.q[1]))
            .with(series("knee right", &|r| r.q[3])),
        Panel::new("applied hip torques", t, "torque (N·m)")
            .with(series("left", &|r| r.tau[0]))
            .with(series("right", &|r| r.tau[1])),
        Panel::new("energy so far", t, "energy (J)").with(series("E", &|r| r.energy)),
        Panel::new(
            "phase (0 ground, 1 push-off, 2 air, 3 landing) and contact",
            t,
            "code",
        )
        .with(series("phase", &|r| f64::from(r.phase.code())))
        .with(series("on ground", &|r| f64::from(u8::from(r.on_ground)))),
        torque_speed(records, &motors[0], 0, "left"),
        torque_speed(records, &motors[1], 1, "right"),
    ];
    Figure::new(title, 2, panels)
}

/// Points of each envelope curve of [`torque_speed`].
const ENVELOPE_POINTS: usize = 201;

/// The torque–speed plane of hip `side`: the torque the motor `m` can give at each hip speed
/// (the voltage envelope at the supply, the current limit, and the two together), and the jump's
/// path of (speed, applied torque).
fn torque_speed(
    records: &[StepRecord],
    m: &DcMotor,
    side: usize,
    name: &str,
) -> crate::plot::Panel {
    use crate::plot::{Panel, Series, Style};
    let path: Vec<(f64, f64)> = records
        .iter()
        .map(|r| (r.hip_speed[side], r.tau[side]))
        .collect();
    let w_path = path.iter().fold(0.0_f64, |a, p| a.max(p.0.abs()));
    let t_path = path.iter().fold(0.0_f64, |a, p| a.max(p.1.abs()));
    let w_max = 1.1 * w_path.max(m.no_load_speed());
    let speeds: Vec<f64> = (0..ENVELOPE_POINTS)
        .map(|k| -w_max + 2.0 * w_max * k as f64 / (ENVELOPE_POINTS - 1) as f64)
        .collect();
    // The curves are clipped to a band around the path, so that the stall torque (tens of times
    // the current limit) does not flatten the picture.
    let t_cap = 1.5 * t_path.max(m.hip_torque(m.kt * m.current_limit_a, 1.0));
    // Upper and lower bound as one series, split by a gap (a non-finite point).
    let bounds = |f: &dyn Fn(f64, f64) -> f64| -> Vec<(f64, f64)> {
        let one = |sign: f64| {
            speeds
                .iter()
                .map(move |&w| (w, f(w, sign).clamp(-t_cap, t_cap)))
        };
        one(1.0)
            .chain(std::iter::once((f64::NAN, f64::NAN)))
            .chain(one(-1.0))
            .collect()
    };
    let imax = m.kt * m.current_limit_a;
    let voltage = |w: f64, sign: f64| {
        let (lo, hi) = m.voltage_window(w);
        m.hip_torque(if sign > 0.0 { hi } else { lo }, w)
    };
    Panel::new(
        format!(
            "{name} hip: torque–speed ({} V, {} A)",
            m.supply_v, m.current_limit_a
        ),
        "hip speed (rad/s)",
        "applied torque (N·m)",
    )
    .with(Series::new(
        "voltage envelope",
        Style::Line,
        bounds(&voltage),
    ))
    .with(Series::new(
        "current limit",
        Style::Line,
        bounds(&|w, sign| m.hip_torque(sign * imax, w)),
    ))
    .with(Series::new("jump", Style::Highlight, path))
}

/// Simulation steps between two pictures of [`animate`] (20 ms at the 1 ms step: real time at
/// GIF's 2-centisecond delay).
pub(crate) const ANIMATION_STRIDE: usize = 20;

/// The side-view scene of a jump from its records (the first record, read before any forward
/// pass, holds no positions and is left out).
pub(crate) fn scene(records: &[StepRecord], title: &str) -> crate::plot::animation::Scene {
    use super::jump::Phase;
    use crate::plot::animation::{Scene, SceneFrame};
    let recs: Vec<&StepRecord> = records.iter().filter(|r| r.step > 1).collect();
    let p = |v: [f64; 2]| (v[0], v[1]);
    let com_path: Vec<(f64, f64)> = recs.iter().map(|r| p(r.frame.com)).collect();
    // The ballistic flight from takeoff: COM position and (central-difference) velocity at the
    // first air record, up to the landing record.
    let takeoff = recs.iter().position(|r| r.phase == Phase::Air);
    let mut ballistic = Vec::new();
    if let Some(k) = takeoff.filter(|&k| k > 0 && k + 1 < recs.len()) {
        let (a, b) = (recs[k - 1], recs[k + 1]);
        let dt = b.time - a.time;
        let v = (
            (b.frame.com[0] - a.frame.com[0]) / dt,
            (b.frame.com[1] - a.frame.com[1]) / dt,
        );
        let c0 = recs[k].frame.com;
        let end = recs[k..]
            .iter()
            .position(|r| r.phase != Phase::Air)
            .map_or(recs.len(), |j| k + j + 1)
            .min(recs.len());
        for r in &recs[k..end] {
            let s = r.time - recs[k].time;
            let z = c0[1] + v.1 * s + 0.5 * crate::sim::audit::GRAVITY_Z * s * s;
            if z < 0.0 {
                break; // a COM below the floor: the ballistic flight has landed
            }
            ballistic.push((c0[0] + v.0 * s, z));
        }
    }
    let frames = recs
        .iter()
        .enumerate()
        .filter(|(i, _)| i % ANIMATION_STRIDE == 0 || *i + 1 == recs.len())
        .map(|(i, r)| SceneFrame {
            time: r.time,
            hips: r.frame.hips.map(p),
            knees: r.frame.knees.map(p),
            feet: r.frame.tips.map(p),
            com: p(r.frame.com),
            phase: match r.phase {
                Phase::Ground => "ground",
                Phase::GroundContact => "push-off",
                Phase::Air => "air",
                Phase::Landing => "landing",
            },
            path_index: i,
        })
        .collect();
    let dt_ms = match (recs.first(), recs.get(1)) {
        (Some(a), Some(b)) => ((b.time - a.time) * 1e3 * ANIMATION_STRIDE as f64).round() as u32,
        _ => 20,
    };
    Scene {
        title: title.to_string(),
        frames,
        com_path,
        ballistic,
        ballistic_from: takeoff.unwrap_or(0),
        foot_radius: crate::mjcf::five_bar::FOOT_RADIUS,
        delay_ms: dt_ms,
    }
}

/// Write the animated side view of a jump to `path` (GIF).
pub fn animate(records: &[StepRecord], title: &str, path: &Path) -> Result<(), PlotError> {
    crate::plot::animation::write_gif(&scene(records, title), path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_paths_replace_the_extension() {
        for p in ["out/jump", "out/jump.svg", "out/jump.png"] {
            assert_eq!(
                plot_paths(Path::new(p)),
                [PathBuf::from("out/jump.svg"), PathBuf::from("out/jump.png")],
                "{p}"
            );
        }
        assert_eq!(
            plot_paths(Path::new("a.v2.svg"))[0],
            PathBuf::from("a.v2.svg")
        );
    }
}
