//! Outputs of a front run: the front re-simulated at a quarter of the time step, `front.csv`,
//! `designs/<k>.toml`, the published logs, the front and hypervolume plots and `summary.md`.

use std::fs;
use std::path::Path;

use rayon::prelude::*;

use super::checkpoint::{names, Member};
use super::config::FrontConfig;
use super::outcome::Outcome;
use crate::codesign::objectives::{hypervolume_of, point, reference_point};
use crate::codesign::problem::CodesignProblem;
use crate::codesign::sample::{sample_row, samples_header};
use crate::design::Design;
use crate::error::OutputError;
use crate::fsutil::{csv_text, write_output};
use crate::markdown::{Document, Table};
use crate::plot::{Figure, Panel, Series, Style};
use crate::run::{files, Reproduce};
use crate::sim::audit::timestep_verdict;
use crate::sim::cost::Energy;
use crate::sim::Evaluation;

/// The paper's Table I: case, |X| \[m\], E \[J\] as printed.
pub(crate) const PAPER_TABLE_I: [(&str, f64, f64); 4] = [
    ("A", 0.58, 13.18),
    ("B", 0.97, 22.72),
    ("C", 1.03, 23.0),
    ("Nominal", 0.79, 26.0),
];

pub use crate::design::PUBLISHED;

/// A published design as this run's evaluation sees it.
#[derive(Debug, Clone)]
pub struct Published {
    pub name: &'static str,
    pub eval: Evaluation,
    /// The front point (1-based `k` of front.csv) that weakly dominates it, if any.
    pub dominated_by: Option<usize>,
}

/// An archive design left out of the front, and why.
pub(crate) type Dropped = (Member, String);

/// The front as reported: the archive's members whose re-simulation at a quarter of the time
/// step agrees (under reference physics: all of them, with their check), by increasing |X|, and
/// the members dropped with the reason.
pub(crate) fn checked_front(
    cfg: &FrontConfig,
    archive: &[Member],
) -> Result<(Vec<Member>, Vec<Dropped>), OutputError> {
    let checked: Vec<Result<(Member, Option<String>), OutputError>> = archive
        .par_iter()
        .map(|m| {
            let mut m = m.clone();
            let resolved = m.sample.resolved.as_ref().ok_or_else(no_actuators)?;
            let check =
                crate::sim::timestep_check("front", resolved, &m.sample.eval.jump, cfg.physics)
                    .map_err(|e| {
                        OutputError::Model(format!(
                            "cannot re-simulate a front design at a quarter of the time step: {e}"
                        ))
                    })?;
            let why = timestep_verdict(&check);
            m.sample.eval.audit.timestep = Some(check);
            Ok((m, why))
        })
        .collect();
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    for r in checked {
        let (m, why) = r?;
        match why {
            Some(why) if cfg.physics.rejects() => dropped.push((m, why)),
            _ => kept.push(m),
        }
    }
    kept.sort_by(|a, b| {
        let d = |m: &Member| point(&m.sample, cfg.energy).map_or(f64::NAN, |p| p.0);
        d(a).total_cmp(&d(b)).then(a.id.cmp(&b.id))
    });
    Ok((kept, dropped))
}

fn no_actuators() -> OutputError {
    OutputError::Model("a front member has no resolved actuators".into())
}

/// `front.csv`: `k` (1-based, by increasing |X|) and then the columns of `samples.csv`.
pub(crate) fn front_csv(names: &[&str], front: &[Member]) -> String {
    let mut header = vec!["k".to_string()];
    header.extend(samples_header(names));
    let rows = front.iter().enumerate().map(|(k, m)| {
        let mut r = vec![(k + 1).to_string()];
        r.extend(sample_row(m.generation, m.index, 0, &m.sample));
        r
    });
    csv_text(std::iter::once(header).chain(rows))
}

/// `dropped.csv`: the archive designs the re-simulation check left out, by increasing |X|: the
/// columns of `samples.csv` and `timestep_reason`.
pub(crate) fn dropped_csv(names: &[&str], dropped: &[Dropped]) -> String {
    let mut header = samples_header(names);
    header.push("timestep_reason".into());
    let mut sorted: Vec<&Dropped> = dropped.iter().collect();
    sorted.sort_by(|a, b| {
        let d = |m: &Member| m.sample.eval.jump.distance_m.abs();
        d(&a.0).total_cmp(&d(&b.0)).then(a.0.id.cmp(&b.0.id))
    });
    let rows = sorted.into_iter().map(|(m, why)| {
        let mut r = sample_row(m.generation, m.index, 0, &m.sample);
        r.push(why.clone());
        r
    });
    csv_text(std::iter::once(header).chain(rows))
}

/// The design file of a front point: the plain design with the reference Stage-1 table, the
/// actuators' mass and efficiency as overrides otherwise, under a header that names the line
/// reproducing its row (`reproduce`'s).
pub(crate) fn design_file(
    cfg: &FrontConfig,
    k: usize,
    m: &Member,
    reproduce: &Reproduce,
) -> Result<String, OutputError> {
    let s = &m.sample;
    let resolved = s.resolved.as_ref().ok_or_else(no_actuators)?;
    let design = crate::codesign::setup::reproducible_design(
        &s.design,
        resolved,
        cfg.selection,
        cfg.variant,
    );
    let mut header = format!(
        "# Front point {k} of fivebar front, case {}, seed {} (generation {}, candidate {}).\n\
         # distance {:+.6} m, energy {:.6} J (electrical {:.6} J), cost {:.6} with λ1 = {}.\n",
        cfg.case,
        cfg.seed,
        m.generation,
        m.index,
        s.eval.jump.distance_m,
        s.eval.jump.energy_j,
        s.eval.jump.electrical.electrical_energy_j,
        s.eval.cost,
        cfg.lambda_distance,
    );
    if !reproduce.evaluate.is_empty() {
        let file = format!("{}/{k}.toml", names::DESIGNS);
        header.push_str(&format!(
            "# Reproduce with: {}\n",
            reproduce.evaluate(&file)
        ));
    }
    Ok(format!("{header}\n{}", design.to_toml_string()))
}

/// The published designs evaluated as this run evaluates candidates, each with the front point
/// that weakly dominates it (at least as far, at most as much energy).
pub(crate) fn published(
    problem: &CodesignProblem,
    front: &[Member],
    energy: Energy,
) -> Result<Vec<Published>, OutputError> {
    PUBLISHED
        .iter()
        .map(|(name, text)| {
            let design = Design::from_toml_str(text).map_err(|e| {
                OutputError::Model(format!("the published {name} design does not parse: {e}"))
            })?;
            let done = crate::sim::evaluate_design(
                name,
                &design,
                problem.source.as_ref(),
                &problem.scoring,
            );
            let eval = done.eval;
            // A robust front's points are perturbed statistics: not comparable with a jump.
            let robust = problem.robust.is_some();
            let dominated_by = (eval.feasible && !robust).then(|| {
                front.iter().position(|m| {
                    let f = &m.sample.eval.jump;
                    f.distance_m.abs() >= eval.jump.distance_m.abs()
                        && energy.of(f) <= energy.of(&eval.jump)
                })
            });
            Ok(Published {
                name,
                eval,
                dominated_by: dominated_by.flatten().map(|k| k + 1),
            })
        })
        .collect()
}

/// Write `designs/` whole: into a temporary directory, then swapped in.
fn write_designs(
    cfg: &FrontConfig,
    dir: &Path,
    front: &[Member],
    reproduce: &Reproduce,
) -> Result<(), OutputError> {
    let write = |path: &Path| {
        let path = path.to_path_buf();
        move |source| OutputError::Write { path, source }
    };
    let tmp = dir.join(format!(".{}.tmp-{}", names::DESIGNS, std::process::id()));
    let _ = fs::remove_dir_all(&tmp);
    fs::create_dir(&tmp).map_err(write(&tmp))?;
    for (k, m) in front.iter().enumerate() {
        let path = tmp.join(format!("{}.toml", k + 1));
        fs::write(&path, design_file(cfg, k + 1, m, reproduce)?).map_err(write(&path))?;
    }
    let target = dir.join(names::DESIGNS);
    if target.exists() {
        fs::remove_dir_all(&target).map_err(write(&target))?;
    }
    fs::rename(&tmp, &target).map_err(write(&target))
}

/// The front plot ([`front_figure`]) of `front` in `dir`, as SVG and PNG.
fn front_plot(
    cfg: &FrontConfig,
    dir: &Path,
    front: &[Member],
    published: &[Published],
) -> Result<(), OutputError> {
    let pts: Vec<(f64, f64)> = front
        .iter()
        .map(|m| {
            (
                m.sample.eval.jump.distance_m.abs(),
                cfg.energy.of(&m.sample.eval.jump),
            )
        })
        .collect();
    let hv = hypervolume_of(front.iter().map(|m| &m.sample), cfg.energy);
    let fig = front_figure(cfg, &pts, hv, published);
    crate::plot::write_svg_and_png(&fig, &dir.join(names::FRONT_PLOT))
        .map_err(OutputError::plot("the front"))?;
    Ok(())
}

/// The front, the published designs and the paper's Table I in the (|X|, E) plane: `pts` are
/// the front's (|X|, E) points, `hypervolume` its hypervolume [m·J].
pub fn front_figure(
    cfg: &FrontConfig,
    pts: &[(f64, f64)],
    hypervolume: f64,
    published: &[Published],
) -> Figure {
    let mut panel = Panel::new(
        format!(
            "{} non-dominated designs, hypervolume {:.1} m·J against ({} m, {} J)",
            pts.len(),
            hypervolume,
            reference_point(cfg.energy)[0],
            reference_point(cfg.energy)[1]
        ),
        "|X| (m)",
        match cfg.energy {
            Energy::Mechanical => "E (J)",
            Energy::Electrical => "E_el (J)",
        },
    )
    .with(Series::new("front", Style::LineAndMarkers, pts.to_vec()));
    for p in published {
        let label = if p.eval.feasible {
            format!("published {}", p.name)
        } else {
            format!("published {} (rejected: {})", p.name, short(&p.eval.reason))
        };
        if p.eval.jump.steps > 0 {
            panel = panel.with(Series::new(
                label,
                Style::Highlight,
                vec![(p.eval.jump.distance_m.abs(), cfg.energy.of(&p.eval.jump))],
            ));
        }
    }
    // The paper's Table I gives mechanical energies only.
    if cfg.energy == Energy::Mechanical {
        let paper: Vec<(f64, f64)> = PAPER_TABLE_I.iter().map(|&(_, d, e)| (d, e)).collect();
        panel = panel.with(Series::new(
            "paper Table I (A, B, C, Nominal)",
            Style::Markers,
            paper,
        ));
    }
    Figure::new(
        format!(
            "distance–energy front, case {}, seed {}, {} physics",
            cfg.case,
            cfg.seed,
            cfg.physics.name()
        ),
        1,
        vec![panel],
    )
}

fn short(reason: &str) -> String {
    reason.split(':').next().unwrap_or(reason).to_string()
}

/// The hypervolume plot ([`hypervolume_figure`]) of the run in `dir`, as SVG and PNG.
fn hypervolume_plot(cfg: &FrontConfig, dir: &Path) -> Result<(), OutputError> {
    let fig = hypervolume_figure(cfg, &dir.join(files::GENERATIONS))?;
    crate::plot::write_svg_and_png(&fig, &dir.join(names::HYPERVOLUME_PLOT))
        .map_err(OutputError::plot("the hypervolume plot"))?;
    Ok(())
}

/// Hypervolume and front size by evaluations, read back from a front run's published
/// `generations.csv` at `path`.
pub fn hypervolume_figure(cfg: &FrontConfig, path: &Path) -> Result<Figure, OutputError> {
    let mut reader = ::csv::Reader::from_path(path).map_err(|e| OutputError::read(path, e))?;
    let mut hv = Vec::new();
    let mut size = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| OutputError::read(path, e))?;
        let n = |i: usize| rec[i].parse::<f64>().unwrap_or(f64::NAN);
        hv.push((n(1), n(4)));
        size.push((n(1), n(3)));
    }
    Ok(Figure::new(
        format!("front search, case {}, seed {}", cfg.case, cfg.seed),
        1,
        vec![
            Panel::new(
                format!(
                    "hypervolume of the archive against ({} m, {} J)",
                    reference_point(cfg.energy)[0],
                    reference_point(cfg.energy)[1]
                ),
                "evaluations",
                "HV (m·J)",
            )
            .with(Series::new("hypervolume", Style::Highlight, hv)),
            Panel::new("", "evaluations", "front size").with(Series::new(
                "non-dominated designs",
                Style::Line,
                size,
            )),
        ],
    ))
}

/// Write every output of a finished (or interrupted) run. Returns the reported front's size, its
/// hypervolume [m·J] and the number of archive designs the re-simulation check left out.
pub fn write_all(
    cfg: &FrontConfig,
    dir: &Path,
    problem: &CodesignProblem,
    reproduce: &Reproduce,
    outcome: &Outcome,
) -> Result<(usize, f64, usize), OutputError> {
    let (front, dropped) = checked_front(cfg, &outcome.archive)?;
    let vars = problem.space.names();
    write_output(&dir.join(names::FRONT_CSV), &front_csv(&vars, &front))?;
    write_output(&dir.join(names::DROPPED_CSV), &dropped_csv(&vars, &dropped))?;
    write_designs(cfg, dir, &front, reproduce)?;
    let published = published(problem, &front, cfg.energy)?;
    front_plot(cfg, dir, &front, &published)?;
    hypervolume_plot(cfg, dir)?;
    let summary = summary(cfg, reproduce, outcome, &front, &dropped, &published);
    write_output(&dir.join(files::SUMMARY), &summary)?;
    Ok((
        front.len(),
        hypervolume_of(front.iter().map(|m| &m.sample), cfg.energy),
        dropped.len(),
    ))
}

/// `summary.md`: the run, its front, the designs the re-simulation check left out, about ten
/// designs along the front and the published designs against it.
fn summary(
    cfg: &FrontConfig,
    reproduce: &Reproduce,
    o: &Outcome,
    front: &[Member],
    dropped: &[Dropped],
    published: &[Published],
) -> String {
    let mut doc = Document::new();
    doc.heading(
        1,
        format!(
            "fivebar front, case {} ({}), seed {}",
            cfg.case,
            cfg.case.description(),
            cfg.seed
        ),
    );
    let again = if reproduce.run.is_empty() {
        String::new()
    } else {
        format!(" The same run again: `{}`.", reproduce.run)
    };
    doc.paragraph(format!(
        "{} after {} generations and {} evaluations, {:.1} s wall time in total. Algorithm `{:?}`, \
         population {}, σ0 {}, bounds `{:?}`, discrete coordinates `{:?}`, {:?} physics.{again}",
        if o.interrupted {
            "Interrupted"
        } else {
            "Finished"
        },
        o.generations,
        o.evaluations,
        o.total_s,
        cfg.algorithm,
        cfg.popsize,
        cfg.sigma0,
        cfg.bounds,
        cfg.discrete,
        cfg.physics,
    ));
    doc.paragraph(format!(
        "**{} non-dominated designs**, hypervolume **{:.2} m·J** against (|X|, E) = ({} m, {} J) \
         (the archive before the re-simulation check: {} designs, {:.2} m·J). Every design in \
         `front.csv` passes the physics audit of `{}` physics and its re-simulation at a quarter \
         of the time step agrees; `designs/<k>.toml` reproduces row k with the line in its \
         header. The cost column is J at λ1 = {}. Energies up to {} J were searched \
         (`max_energy_j`).",
        front.len(),
        hypervolume_of(front.iter().map(|m| &m.sample), cfg.energy),
        reference_point(cfg.energy)[0],
        reference_point(cfg.energy)[1],
        o.archive.len(),
        hypervolume_of(o.archive.iter().map(|m| &m.sample), cfg.energy),
        cfg.physics.name(),
        cfg.lambda_distance,
        cfg.max_energy_j
    ));
    if cfg.robust_samples > 0 {
        doc.paragraph(format!(
            "**Robust front** (`robust_samples = {}`): each design was evaluated on {} perturbed models \
             (the uncertainties of `fivebar robustness`, common to a generation, new each \
             generation) and searched by the P10 of |X| (a sample without a physical jump counting \
             0 m) and the P50 of the energy over them: columns `robust_distance_p10_m` and \
             `robust_energy_p50_j` of `front.csv`, which the hypervolume counts. The tables below \
             show the unperturbed jumps. Measure a design on fresh perturbations with `fivebar \
             robustness designs/<k>.toml`.",
            cfg.robust_samples, cfg.robust_samples
        ));
    }
    dropped_section(&mut doc, dropped);
    doc.heading(2, "Along the front");
    doc.paragraph(
        "E_el is the electrical energy the motors draw over the push-off, V_peak the \
         highest voltage each hip asked for (a searched design runs its motors at the rated \
         voltage of `models/motors.toml`; docs/motors.md), J each hip's reflected inertia, E_rot \
         the energy left in both hips' rotors and gears at takeoff, ω/ω₀ each hip's peak speed \
         against its no-load speed.",
    );
    doc.table(along_the_front(front));
    doc.heading(2, "The published designs");
    doc.paragraph("Evaluated as this run evaluates candidates (`models/designs`):");
    doc.table(published_table(cfg, front, published));
    doc.paragraph(
        "The paper's Table I (A 0.58 m / 13.18 J, B 0.97 m / 22.72 J, C 1.03 m / 23.0 J, Nominal \
         0.79 m / 26.0 J) is marked in `front.svg` as printed; its parameter rows do not jump \
         under the published controller (stage2-jump.md §9.3), so they are not evaluated.",
    );
    doc.paragraph(
        "Files: `front.csv`, `designs/`, `dropped.csv`, `samples.csv` (every evaluation), \
         `generations.csv` (hypervolume by evaluations), `front.svg/png`, `hypervolume.svg/png`, \
         `config.toml`, `checkpoint.json`.",
    );
    doc.render()
}

/// The archive designs the re-simulation check left out: a count, and the ten shortest jumps.
fn dropped_section(doc: &mut Document, dropped: &[Dropped]) {
    if dropped.is_empty() {
        return;
    }
    doc.paragraph(format!(
        "{} archive designs were left out because their re-simulation at a quarter of the \
         time step disagrees (all of them in `{}`, with the reason){}:",
        dropped.len(),
        names::DROPPED_CSV,
        if dropped.len() > 10 {
            "; the ten shortest jumps"
        } else {
            ""
        }
    ));
    let mut shortest: Vec<&Dropped> = dropped.iter().collect();
    shortest.sort_by(|a, b| {
        let d = |m: &Member| m.sample.eval.jump.distance_m.abs();
        d(&a.0).total_cmp(&d(&b.0)).then(a.0.id.cmp(&b.0.id))
    });
    doc.bullets(
        shortest
            .into_iter()
            .take(10)
            .map(|(m, why)| {
                let j = &m.sample.eval.jump;
                format!(
                    "generation {}, candidate {}: {:+.3} m, {:.2} J: {why}",
                    m.generation, m.index, j.distance_m, j.energy_j
                )
            })
            .collect(),
    );
}

/// About ten rows spread over the front, its two ends included.
fn along_the_front(front: &[Member]) -> Table {
    let params = crate::controller::default_controller().params();
    let mut head: Vec<String> = [
        "k",
        "\\|X\\| (m)",
        "E (J)",
        "E_el (J)",
        "V_peak l / r (V)",
        "J l / r (kg·m²)",
        "E_rot (J)",
        "ω/ω₀ l / r",
        "height (m)",
        "l1",
        "l2",
        "l3",
        "z0",
        "motors",
        "g_l / g_r",
    ]
    .map(String::from)
    .into();
    head.extend(params.iter().map(|p| p.symbol.to_string()));
    head.push("cost".into());
    let mut table = Table::new(head);
    let n = front.len();
    let picks: Vec<usize> = if n <= 12 {
        (0..n).collect()
    } else {
        let mut v: Vec<usize> = (0..10).map(|i| i * (n - 1) / 9).collect();
        v.dedup();
        v
    };
    for k in picks {
        let m = &front[k];
        let e = &m.sample.eval;
        let el = &e.jump.electrical;
        let d = &m.sample.design;
        let l = &d.legs;
        let mut row = vec![
            format!("{}", k + 1),
            format!("{:.3}", e.jump.distance_m.abs()),
            format!("{:.2}", e.jump.energy_j),
            format!("{:.2}", el.electrical_energy_j),
            format!("{:.1} / {:.1}", el.voltage_peak_v[0], el.voltage_peak_v[1]),
            format!(
                "{:.2e} / {:.2e}",
                el.reflected_inertia_kgm2[0], el.reflected_inertia_kgm2[1]
            ),
            format!("{:.2}", el.rotor_energy_takeoff_j.iter().sum::<f64>()),
            format!(
                "{:.2} / {:.2}",
                el.motor_speed_share[0], el.motor_speed_share[1]
            ),
            format!("{:.3}", e.jump.height_m),
            format!("{:.3}", l.l1),
            format!("{:.3}", l.l2),
            format!("{:.3}", l.l3),
            format!("{:.3}", l.z0),
            format!("{}/{}", d.actuator.left.motor, d.actuator.right.motor),
            format!(
                "{:.1} / {:.1}",
                d.actuator.left.gear_ratio, d.actuator.right.gear_ratio
            ),
        ];
        row.extend(params.iter().map(|p| match d.controller.get(p.key) {
            Some(v) => format!("{v:.*}", p.digits),
            None => "–".to_string(),
        }));
        row.push(format!("{:.4}", e.cost));
        table.row(row);
    }
    table
}

/// Each published design as this run evaluates it, and the front design that matches or
/// dominates it.
fn published_table(cfg: &FrontConfig, front: &[Member], published: &[Published]) -> Table {
    let mut table = Table::new([
        "design",
        "\\|X\\| (m)",
        "E (J)",
        "E_el (J)",
        "physics audit",
        "on the front",
    ]);
    for p in published {
        let j = &p.eval.jump;
        let verdict = if p.eval.feasible {
            "passes".to_string()
        } else {
            p.eval.reason.clone()
        };
        let on_front = match (p.eval.feasible, p.dominated_by) {
            (false, _) => "–".to_string(),
            (true, Some(k)) => {
                let f = &front[k - 1].sample.eval.jump;
                format!(
                    "matched or dominated by k = {k} ({:.3} m, {:.2} J{})",
                    f.distance_m.abs(),
                    cfg.energy.of(f),
                    match cfg.energy {
                        Energy::Mechanical => "",
                        Energy::Electrical => " electrical",
                    }
                )
            }
            (true, None) => "**not dominated by the front**".to_string(),
        };
        table.row([
            p.name.to_string(),
            format!("{:.3}", j.distance_m.abs()),
            format!("{:.2}", j.energy_j),
            format!("{:.2}", j.electrical.electrical_energy_j),
            verdict,
            on_front,
        ]);
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_published_designs_parse() {
        for (name, text) in PUBLISHED {
            Design::from_toml_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}
