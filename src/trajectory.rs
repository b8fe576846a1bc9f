//! Trajectory files: one CSV row per simulation step, written from [`StepRecord`]s, and read
//! back for plotting.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::episode::StepRecord;

/// CSV header of a trajectory file.
pub const HEADER: &str = "step,time_s,x_m,z_m,hip_left_rad,knee_left_rad,hip_right_rad,knee_right_rad,tau_left_nm,tau_right_nm,phase,on_ground,energy_j";

/// The trajectory as CSV text (full-precision numbers).
pub fn to_csv(records: &[StepRecord]) -> String {
    let mut s = String::with_capacity(160 * (records.len() + 1));
    s.push_str(HEADER);
    s.push('\n');
    for r in records {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.step,
            r.time,
            r.x,
            r.z,
            r.q[0],
            r.q[1],
            r.q[2],
            r.q[3],
            r.tau[0],
            r.tau[1],
            r.phase.name(),
            u8::from(r.on_ground),
            r.energy
        );
    }
    s
}

/// The two files [`plot`] writes for `path`: `path` with its extension (if any) replaced by
/// `.svg` and by `.png` (`jump`, `jump.svg` and `jump.png` all give `jump.svg` and `jump.png`).
pub fn plot_paths(path: &Path) -> [PathBuf; 2] {
    [path.with_extension("svg"), path.with_extension("png")]
}

/// Plot a trajectory (base x/z, hip and knee angles, hip torques, energy and phase against
/// time, like the paper's trajectory figure) to the SVG and PNG files of [`plot_paths`]. Both
/// are rendered before either is written.
pub fn plot(records: &[StepRecord], title: &str, path: &Path) -> anyhow::Result<()> {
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
    ];
    let fig = Figure::new(title, 2, panels);
    crate::plot::write_svg_and_png(&fig, &path.with_extension(""))?;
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
