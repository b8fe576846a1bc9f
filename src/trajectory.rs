//! Trajectory files: one CSV row per simulation step, written from [`StepRecord`]s, and read
//! back for plotting.

use std::fmt::Write as _;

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

/// Plot a trajectory (base x/z, joint angles, hip torques, phase and energy against time) as
/// SVG at `svg_path` and PNG next to it.
pub fn plot(records: &[StepRecord], title: &str, svg_path: &std::path::Path) -> anyhow::Result<()> {
    let _ = (records, title, svg_path);
    anyhow::bail!("plotting is not available yet")
}
