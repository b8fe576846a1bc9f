//! An evaluation in words, as `fivebar evaluate` prints it: the design as simulated, the jump,
//! the cost and the physics audit.

use std::fmt::Write as _;

use super::Evaluation;
use crate::design::ResolvedDesign;

impl Evaluation {
    /// The evaluation of the design `d` (named `name`) in a few lines.
    pub fn summary(&self, name: &str, d: &ResolvedDesign) -> String {
        let e = self;
        let mut s = String::new();
        let l = &d.design.legs;
        let c = &d.design.controller;
        let _ = writeln!(s, "design   {name}");
        let _ = writeln!(
            s,
            "legs     l1 {:.4} m  l2 {:.4} m  l3 {:.4} m  z0 {:.4} m (clipped from {})",
            l.l1, l.l2, l.l3, d.z0, l.z0
        );
        let params: Vec<String> = c.iter().map(|(p, v)| format!("{} {v}", p.key)).collect();
        let _ = writeln!(s, "control  {} ({})", params.join("  "), c.kind.name());
        for (side, a) in [("left", &d.left), ("right", &d.right)] {
            let _ = writeln!(
                s,
                "{side:<8} {} @ {} ({}): mass {:.3} kg, efficiency {:.3}, torque limit {:.3} N·m (applied ≤ {:.3})",
                a.motor,
                a.gear_ratio,
                a.gearbox,
                a.mass_kg,
                a.efficiency,
                a.torque_limit_nm,
                a.ctrl_limit()
            );
        }
        let j = &e.jump;
        if e.feasible {
            let _ = writeln!(
                s,
                "jump     distance {:+.6} m  energy {:.6} J  height {:.6} m",
                j.distance_m, j.energy_j, j.height_m
            );
        } else {
            let _ = writeln!(s, "jump     INFEASIBLE: {}", e.reason);
        }
        let _ = writeln!(
            s,
            "steps    {} (start {}, takeoff {}, landing {}, done {})",
            j.steps, j.start_step, j.takeoff_step, j.landing_step, j.done_step
        );
        let _ = writeln!(s, "cost     {:.6}", e.cost);
        s.push_str(&super::audit::report::text(&e.audit, &e.jump));
        s
    }
}
