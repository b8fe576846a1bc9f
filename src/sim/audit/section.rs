//! The one printer of an audit: its figures with their labels, units and digits (from the
//! checks), the quarter-step re-simulation and the verdict, as terminal lines (`fivebar
//! evaluate`) and as the Markdown section of every run's `summary.md`.

use std::fmt::Write as _;

use super::check::Figure;
use super::{verdict, Audit, Physics, TimestepCheck};
use crate::markdown::{Document, Table};
use crate::sim::jump::Jump;

/// A figure's value with its check's digits, or `–` when it does not exist.
pub(crate) fn value(f: &Figure) -> String {
    match f.value {
        Some(v) => format!("{v:.*}", f.check.digits()),
        None => "–".into(),
    }
}

/// The re-simulation in words.
fn timestep_sentence(c: &TimestepCheck) -> String {
    format!(
        "At a quarter of the time step (control held over {} substeps) the jump is {:+.4} m on {:.3} J ({:+.4} m, {:+.3} J).",
        crate::sim::TIMESTEP_AUDIT_SUBSTEPS,
        c.distance_m,
        c.energy_j,
        c.distance_change_m,
        c.energy_change_j
    )
}

/// The audit of a jump as terminal lines: the figures, the re-simulation if there is one, and
/// the verdict of strict physics.
pub(crate) fn text(a: &Audit, jump: &Jump) -> String {
    let figures: Vec<String> = a
        .figures
        .iter()
        .map(|f| format!("{} {} {}", f.check.label(), value(f), f.check.unit()))
        .collect();
    let mut s = format!("audit    {}\n", figures.join(", "));
    if let Some(c) = &a.timestep {
        let _ = writeln!(s, "timestep {}", timestep_sentence(c));
    }
    match verdict(a, jump) {
        None => s.push_str("physics  the audit passes\n"),
        Some(why) => {
            let _ = writeln!(s, "physics  the audit fails: {why}");
        }
    }
    s
}

/// The physics audit of a run's best design as a Markdown section: a table of its figures, the
/// re-simulation at a quarter of the time step, and the verdict under `physics`.
pub(crate) fn audit_section(doc: &mut Document, a: &Audit, jump: &Jump, physics: Physics) {
    doc.heading(2, "Physics audit");
    let mut t = Table::new(
        a.figures
            .iter()
            .map(|f| format!("{} ({})", f.check.label(), f.check.unit())),
    );
    t.row(a.figures.iter().map(value));
    doc.table(t);
    if let Some(c) = &a.timestep {
        doc.paragraph(timestep_sentence(c));
    }
    let mode = physics.name();
    doc.paragraph(match verdict(a, jump) {
        None => format!("The audit passes ({mode} physics): the jump is physical."),
        Some(why) => format!("**The audit fails** ({mode} physics): {why}."),
    });
}
