//! An evaluation in words, as `fivebar evaluate` prints it: the design as simulated, the jump,
//! the cost, the motors' electrical figures and the physics audit; and the motors' table of a
//! run's `summary.md`.

use std::fmt::Write as _;

use super::dc_motor::DcMotor;
use super::Evaluation;
use crate::design::ResolvedDesign;
use crate::markdown::{Document, Table};

/// The motors' figures of an evaluation as a Markdown section: per hip the supply, current
/// limit and no-load speed, what the jump asked (peak voltage, peak and RMS current, peak hip
/// speed, share of the push-off at the supply voltage), and the electrical energy.
pub(crate) fn motors_section(doc: &mut Document, d: &ResolvedDesign, e: &Evaluation) {
    let el = &e.jump.electrical;
    doc.heading(2, "Motors");
    let mut t = Table::new([
        "side",
        "motor",
        "supply (V)",
        "R (Ω)",
        "current limit (A)",
        "no-load hip speed (rad/s)",
        "peak voltage asked (V)",
        "peak / RMS current (A)",
        "peak hip speed (rad/s)",
        "push-off at the supply voltage",
        "reflected inertia (kg·m²)",
        "rotor energy at takeoff (J)",
    ]);
    for (k, (side, a)) in [("left", &d.left), ("right", &d.right)]
        .into_iter()
        .enumerate()
    {
        let m = DcMotor::of(a);
        t.row([
            side.to_string(),
            a.motor.to_string(),
            a.supply_voltage_v.to_string(),
            a.resistance_ohm.to_string(),
            a.current_limit_a.to_string(),
            format!("{:.1}", m.no_load_speed()),
            format!("{:.1}", el.voltage_peak_v[k]),
            format!("{:.1} / {:.1}", el.current_peak_a[k], el.current_rms_a[k]),
            format!(
                "{:.1} ({:.0} % of no-load)",
                el.hip_speed_peak_radps[k],
                100.0 * el.motor_speed_share[k]
            ),
            format!("{:.0} %", 100.0 * el.voltage_limited_share[k]),
            format!("{:.3e}", el.reflected_inertia_kgm2[k]),
            format!("{:.2}", el.rotor_energy_takeoff_j[k]),
        ]);
    }
    doc.table(t);
    doc.paragraph(format!(
        "Electrical energy of the push-off {:.2} J (copper loss {:.2} J; whole episode {:.2} J) \
         for {:.2} J of mechanical work at the hips (docs/motors.md).",
        el.electrical_energy_j, el.copper_loss_j, el.electrical_energy_total_j, e.jump.energy_j
    ));
}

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
        let el = &e.jump.electrical;
        for (k, (side, a)) in [("left", &d.left), ("right", &d.right)]
            .into_iter()
            .enumerate()
        {
            let armature = el.reflected_inertia_kgm2[k];
            let _ = if armature == 0.0 {
                writeln!(s, "{side:<8} inertia: none at the hip")
            } else {
                writeln!(
                    s,
                    "{side:<8} inertia {:.3e} kg·m² at the hip (rotor {:.3e} + gearbox {:.3e}), {:.2} J left in it at takeoff",
                    armature,
                    a.rotor_reflected_kgm2,
                    a.gearbox_reflected_kgm2,
                    el.rotor_energy_takeoff_j[k]
                )
            };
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
        let el = &j.electrical;
        let _ = writeln!(
            s,
            "motors   electrical {:.3} J (copper {:.3} J, whole episode {:.3} J)",
            el.electrical_energy_j, el.copper_loss_j, el.electrical_energy_total_j
        );
        for (k, (side, a)) in [("left", &d.left), ("right", &d.right)]
            .into_iter()
            .enumerate()
        {
            let m = DcMotor::of(a);
            let _ = writeln!(
                s,
                "  {side:<6} peak {:.1} V of {} V, {:.1} A (RMS {:.1} A of {} A), {:.1} rad/s (no-load {:.1}: {:.0} %), \
                 {:.0} % of the push-off at the supply voltage",
                el.voltage_peak_v[k],
                a.supply_voltage_v,
                el.current_peak_a[k],
                el.current_rms_a[k],
                a.current_limit_a,
                el.hip_speed_peak_radps[k],
                m.no_load_speed(),
                100.0 * el.motor_speed_share[k],
                100.0 * el.voltage_limited_share[k]
            );
        }
        s.push_str(&super::audit::section::text(&e.audit, &e.jump));
        s
    }
}
