//! Final outputs of a run: published CSVs, best design files, plots and the summary. Results
//! first, pictures from results: the convergence plot is drawn from `generations.csv` as
//! written, the trajectory plot from the re-simulated best jump.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::checkpoint::{names, BestRecord};
use super::config::OptimizeConfig;
use super::outcome::Outcome;
use crate::actuators::TableRow;
use crate::codesign::problem::CodesignProblem;
use crate::codesign::variables::Case;
use crate::design::{Design, ResolvedActuator, ResolvedDesign};
use crate::error::OutputError;
use crate::fsutil::write_output;
use crate::markdown::{Document, Table};
use crate::plot::{Figure, Panel, Series, Style};
use crate::run::{files, Reproduce, RunOptions};
use crate::sim::cost::{CostWeights, Energy};
use crate::sim::dc_motor::DcMotor;
use crate::sim::jump::StepRecord;
use crate::sim::Evaluation;
use crate::stats::median;

/// `best.json`: the keys of `fivebar evaluate --json`, the design, and where it was found. Written
/// by [`write_all`], read by `fivebar report`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestFile {
    /// Figures and cost, as `evaluate --json` prints them.
    #[serde(flatten)]
    pub eval: Evaluation,
    /// The design as given to the simulation (loadable by `fivebar evaluate`).
    pub design: Design,
    /// The run's case.
    pub case: Case,
    /// The run's seed.
    pub seed: u64,
    /// Generation in which it was evaluated (1-based).
    pub generation: u64,
    /// Index in its population.
    pub index: usize,
    /// Left actuator with its Stage-1 values.
    pub left: ResolvedActuator,
    /// Right actuator with its Stage-1 values.
    pub right: ResolvedActuator,
    /// Start height after the clip \[m\].
    pub z0_m: f64,
    /// The robust figures of a `--robust` run (its cost is their statistic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::codesign::sample::RobustFigures>,
}

/// E's symbol in formulas: `E` (mechanical) or `E_el` (electrical).
pub(crate) fn energy_symbol(energy: Energy) -> &'static str {
    match energy {
        Energy::Mechanical => "E",
        Energy::Electrical => "E_el",
    }
}

/// Write every output of a finished (or interrupted) run. `opts.table` is the run's Stage-1
/// table (for the gearbox details of the summary), `opts.reproduce` what the outputs say to run
/// the best design again.
pub fn write_all(
    cfg: &OptimizeConfig,
    dir: &Path,
    problem: &CodesignProblem,
    opts: &RunOptions,
    outcome: &Outcome,
) -> Result<(), OutputError> {
    let table = &opts.table;
    convergence_plot(cfg, dir)?;
    let mut doc = Document::new();
    run_section(&mut doc, cfg, outcome, &problem.space);
    let Some(best) = &outcome.best else {
        doc.paragraph("No feasible candidate was found.");
        return write_output(&dir.join(files::SUMMARY), &doc.render());
    };
    let s = &best.sample;
    let resolved = s
        .resolved
        .as_ref()
        .ok_or_else(|| OutputError::Model("the best sample has no resolved actuators".into()))?;
    let eval = write_best(cfg, dir, problem, best, resolved, &opts.reproduce)?;
    tables(&mut doc, resolved, &eval, |m, g| {
        table.lookup(m, g).cloned()
    });
    crate::sim::summary::motors_section(&mut doc, resolved, &eval);
    crate::sim::audit::section::audit_section(&mut doc, &eval.audit, &eval.jump, cfg.physics);
    if let Some(r) = &s.robust {
        robust_section(&mut doc, r);
    }
    passed_over_section(&mut doc, outcome);
    write_output(&dir.join(files::SUMMARY), &doc.render())
}

/// The summary's opening: the run, its stop, its cost, and its search steps.
fn run_section(
    doc: &mut Document,
    cfg: &OptimizeConfig,
    outcome: &Outcome,
    space: &crate::codesign::variables::Space,
) {
    doc.heading(
        1,
        format!(
            "fivebar co-design, case {} ({}), seed {}",
            cfg.case,
            cfg.case.description(),
            cfg.seed
        ),
    );
    doc.paragraph(format!(
        "Stopped after {} generations and {} evaluations ({}), {:.1} s wall time in total. \
         Cost J = {}; bounds `{:?}`, discrete coordinates `{:?}`.",
        outcome.generations,
        outcome.evaluations,
        outcome.termination,
        outcome.total_s,
        CostWeights {
            lambda_distance: cfg.lambda_distance,
            k_distance: cfg.k_distance,
            energy: cfg.energy,
        }
        .formula(),
        cfg.bounds,
        cfg.discrete
    ));
    instances_section(doc, &outcome.instances, space);
    front_starts_section(doc, cfg, outcome);
}

/// The best design's files: `best.toml`, `best.json`, its trajectory (CSV, plot, animation) and
/// its model (`best.xml`, `best.mjb`). The best jump is simulated once more for its trajectory,
/// and must give the recorded figures. Returns its evaluation with the quarter-step check.
fn write_best(
    cfg: &OptimizeConfig,
    dir: &Path,
    problem: &CodesignProblem,
    best: &BestRecord,
    resolved: &ResolvedDesign,
    reproduce: &Reproduce,
) -> Result<Evaluation, OutputError> {
    let s = &best.sample;
    // best.toml: with the reference table the plain design reproduces the run; with other
    // Stage-1 rules the actuator values are written as overrides.
    let design = crate::codesign::setup::reproducible_design(
        &s.design,
        resolved,
        cfg.selection,
        cfg.variant,
    );
    // The cost depends on λ1: name it, and the line that gives this cost again (evaluate's own
    // default λ1 may differ from the run's).
    let mut header = format!(
        "# Best design of fivebar optimize, case {}, seed {}: generation {}, candidate {}.\n\
         # distance {:+.6} m, energy {:.6} J (electrical {:.6} J), cost {:.6} with λ1 = {} \
         (J = λ1·(−{}·|X|) + (1 − λ1)·{}).\n",
        cfg.case,
        cfg.seed,
        best.generation,
        best.index,
        s.eval.jump.distance_m,
        s.eval.jump.energy_j,
        s.eval.jump.electrical.electrical_energy_j,
        s.eval.cost,
        cfg.lambda_distance,
        cfg.k_distance,
        energy_symbol(cfg.energy),
    );
    if !reproduce.evaluate.is_empty() {
        header.push_str(&format!(
            "# Reproduce in this directory with: {}\n",
            reproduce.evaluate(names::BEST_TOML)
        ));
    }
    header.push('\n');
    write_output(
        &dir.join(names::BEST_TOML),
        &(header + &design.to_toml_string()),
    )?;
    // The best jump again, once, with its trajectory; it must reproduce the recorded figures.
    let mut trace = Vec::new();
    let again = crate::sim::evaluate("best", resolved, &problem.scoring, Some(&mut trace));
    let mut eval = s.eval.clone();
    let check = eval.audit.timestep.take();
    // A robust run's cost is its statistic; the unperturbed model gives the rest.
    let mut expect = eval.clone();
    if let Some(r) = &s.robust {
        expect.cost = r.unperturbed_cost;
    }
    if again != expect {
        return Err(OutputError::Model(format!(
            "re-simulating the best design gave different figures ({again:?} vs {expect:?})"
        )));
    }
    // Every search's best is checked by the re-simulation at a quarter of the time step (under
    // strict physics it was already, when it was chosen).
    eval.audit.timestep = Some(match check {
        Some(c) => c,
        None => crate::sim::timestep_check("best", resolved, &s.eval.jump, cfg.physics).map_err(
            |e| {
                OutputError::Model(format!(
                    "cannot re-simulate the best design at a quarter of the time step: {e}"
                ))
            },
        )?,
    });
    let json = BestFile {
        eval: eval.clone(),
        design: s.design.clone(),
        case: cfg.case,
        seed: cfg.seed,
        generation: best.generation,
        index: best.index,
        left: resolved.left.clone(),
        right: resolved.right.clone(),
        z0_m: resolved.z0,
        robust: s.robust,
    };
    write_output(
        &dir.join(names::BEST_JSON),
        &(serde_json::to_string_pretty(&json)
            .map_err(|e| OutputError::Model(format!("cannot serialise best.json: {e}")))?
            + "\n"),
    )?;
    write_trajectory(cfg, dir, &trace, resolved)?;
    crate::sim::built::write_model_files("best", resolved, &cfg.physics.variation(), dir)?;
    Ok(eval)
}

/// The best jump's trajectory: `best_trajectory.csv`, its plot and its animation.
fn write_trajectory(
    cfg: &OptimizeConfig,
    dir: &Path,
    trace: &[StepRecord],
    resolved: &ResolvedDesign,
) -> Result<(), OutputError> {
    write_output(
        &dir.join(names::BEST_TRAJECTORY),
        &crate::sim::trajectory::to_csv(trace),
    )?;
    let title = format!("best jump, case {}", cfg.case);
    crate::sim::trajectory::plot(
        trace,
        &[DcMotor::of(&resolved.left), DcMotor::of(&resolved.right)],
        &title,
        &dir.join("trajectory.svg"),
    )
    .map_err(OutputError::plot("the trajectory"))?;
    crate::sim::trajectory::animate(trace, &title, &dir.join(names::BEST_JUMP_GIF))
        .map_err(OutputError::plot("the animation"))
}

/// A robust run's cost: its statistic over the perturbed models, and the unperturbed cost.
fn robust_section(doc: &mut Document, r: &crate::codesign::sample::RobustFigures) {
    doc.heading(2, "Robust cost");
    doc.paragraph(format!(
        "The cost {:.4} is the {} of the cost over {} perturbed models (the \
         uncertainties of `fivebar robustness`, drawn anew each generation); the unperturbed \
         model costs {:.4}. Over the perturbations of its generation: cost P10/P50/P90 \
         {:.4} / {:.4} / {:.4}, |X| P10 {:.3} m and P50 {:.3} m, energy P50 {}, physical \
         jumps in {:.0} %. Measure it on fresh perturbations with `fivebar robustness best.toml`.",
        r.cost,
        match r.stat {
            crate::codesign::sample::RobustStat::Mean => "mean",
            crate::codesign::sample::RobustStat::P10 => "90th percentile (the worst 10 %)",
        },
        r.samples,
        r.unperturbed_cost,
        r.cost_p10,
        r.cost_p50,
        r.cost_p90,
        r.distance_p10_m,
        r.distance_p50_m,
        r.energy_p50_j
            .map_or("– (no physical jump)".to_string(), |e| format!(
                "{e:.2} J"
            )),
        100.0 * r.physical_share
    ));
}

/// The lower-cost designs the quarter-step re-simulation passed over, with the reason.
fn passed_over_section(doc: &mut Document, outcome: &Outcome) {
    if outcome.passed_over.is_empty() {
        return;
    }
    doc.paragraph(format!(
        "{} lower-cost design(s) were passed over because their re-simulation at a quarter of the \
         time step disagrees:",
        outcome.passed_over.len()
    ));
    doc.bullets(
        outcome
            .passed_over
            .iter()
            .map(|(r, why)| {
                let e = &r.sample.eval;
                format!(
                    "generation {}, candidate {}: {:+.3} m, {:.2} J, cost {:.4}: {why}",
                    r.generation, r.index, e.jump.distance_m, e.jump.energy_j, e.cost
                )
            })
            .collect(),
    );
}

/// The CMA-ES instances of a run with restarts: the spread of their best costs (best, median,
/// worst) and a row per instance. Nothing for a single instance.
fn instances_section(
    doc: &mut Document,
    runs: &[crate::cmaes::RunSummary],
    space: &crate::codesign::variables::Space,
) {
    use crate::cmaes::{Role, Step};
    if runs.len() < 2 {
        return;
    }
    let mut best: Vec<f64> = runs.iter().filter_map(|r| r.best_f).collect();
    best.sort_by(f64::total_cmp);
    doc.heading(2, "Instances");
    if let (Some(lo), Some(mid), Some(hi)) = (best.first(), median(&best), best.last()) {
        doc.paragraph(format!(
            "{} {}. Their lowest costs: best {lo:.4}, median {mid:.4}, worst {hi:.4} (each \
             step's lowest cost, before the quarter-step re-simulation that picks the reported \
             design).",
            runs.len(),
            if runs.iter().all(|r| r.role == Role::Restart) {
                "CMA-ES instances (the first run and its restarts)"
            } else {
                "search steps (a front phase where configured, explore instances from x0, then \
                 refinements: scans of each side's motor and gear ratio, and local CMA-ES \
                 instances with the actuators held: a cycle's own (refine), a ladder's rungs \
                 (rung) and, once, the draws from random legs and controllers (draw))"
            }
        ));
    }
    let mut t = Table::new([
        "instance",
        "regime",
        "λ",
        "σ0",
        "generations",
        "evaluations",
        "lowest cost",
        "stopped by",
    ]);
    for (k, r) in runs.iter().enumerate() {
        let regime = match r.role {
            Role::Front => "front (MO-CMA-ES)".to_string(),
            Role::Explore => "explore".to_string(),
            Role::Scan => "scan".to_string(),
            Role::Refine => {
                let step = match r.step {
                    Step::Local => "refine",
                    Step::Rung => "rung",
                    Step::Draw => "draw",
                };
                if r.fixed.is_empty() {
                    step.to_string()
                } else {
                    format!("{step} ({})", space.describe_fixed(&r.fixed))
                }
            }
            Role::Restart if r.small_regime => "small".to_string(),
            Role::Restart => "large".to_string(),
        };
        t.row([
            (k + 1).to_string(),
            regime,
            r.popsize.to_string(),
            format!("{:.3}", r.sigma0),
            r.generations.to_string(),
            r.evaluations.to_string(),
            r.best_f.map_or("–".to_string(), |f| format!("{f:.4}")),
            r.termination.to_string(),
        ]);
    }
    doc.table(t);
}

/// The front phase's hand-over: the starts it gave the refinement. Nothing without a front
/// phase.
fn front_starts_section(doc: &mut Document, cfg: &OptimizeConfig, outcome: &Outcome) {
    if outcome.front_starts.is_empty() {
        return;
    }
    doc.heading(2, "Front phase");
    doc.paragraph(format!(
        "The first {} evaluations searched the distance–energy front (step 1: \
         the default `fivebar front` of this case and seed, MO-CMA-ES μ = λ = 20). Its best points \
         by this run's cost, one per motor pair and gear-ratio third, joined the best explore \
         results as starts of the refinement ({} schedule, {} scans):",
        cfg.front_evaluations(),
        crate::codesign::setup::value_name(&cfg.schedule),
        crate::codesign::setup::value_name(&cfg.scan),
    ));
    let mut t = Table::new([
        "start",
        "generation, candidate",
        "cost",
        "X (m)",
        "E (J)",
        "design",
    ]);
    for (k, st) in outcome.front_starts.iter().enumerate() {
        t.row([
            (k + 1).to_string(),
            format!("{}, {}", st.generation, st.index),
            format!("{:.4}", st.cost),
            format!("{:+.3}", st.distance_m),
            format!("{:.2}", st.energy_j),
            st.design.to_string(),
        ]);
    }
    doc.table(t);
}

/// The best design in the layout of the paper's Tables I and II.
pub(crate) fn tables(
    doc: &mut Document,
    d: &ResolvedDesign,
    e: &Evaluation,
    row: impl Fn(crate::motors::Motor, f64) -> Option<TableRow>,
) {
    let l = &d.design.legs;
    let c = &d.design.controller;
    doc.heading(2, "Design (Table I layout)");
    // The controller's columns come from its parameters (the paper's: K, C, T, l0, α0).
    let mut head: Vec<String> = [
        "l1 (m)",
        "l2 (m)",
        "l3 (m)",
        "z0 (m)",
        "M_l / M_r",
        "g_l / g_r",
    ]
    .map(String::from)
    .into();
    head.extend(c.iter().map(|(p, _)| p.table_head.to_string()));
    head.extend(["X (m)".to_string(), "E (J)".to_string()]);
    let mut design = Table::new(head);
    let mut cells = vec![
        format!("{:.3}", l.l1),
        format!("{:.3}", l.l2),
        format!("{:.3}", l.l3),
        format!("{:.3}", d.z0),
        format!("{} / {}", d.left.motor, d.right.motor),
        format!("{:.1} / {:.1}", d.left.gear_ratio, d.right.gear_ratio),
    ];
    cells.extend(c.iter().map(|(p, v)| format!("{v:.*}", p.digits)));
    cells.push(format!("{:.3}", e.jump.distance_m.abs()));
    cells.push(format!("{:.2}", e.jump.energy_j));
    design.row(cells);
    doc.table(design);
    doc.paragraph(format!(
        "Signed distance {:+.6} m, energy {:.6} J, apex height {:.4} m, cost {:.6}; {} steps \
         (start {}, takeoff {}, landing {}, done {}).",
        e.jump.distance_m,
        e.jump.energy_j,
        e.jump.height_m,
        e.cost,
        e.jump.steps,
        e.jump.start_step,
        e.jump.takeoff_step,
        e.jump.landing_step,
        e.jump.done_step
    ));
    doc.heading(2, "Actuators (Table II layout)");
    let mut actuators = Table::new([
        "side",
        "motor",
        "gear ratio",
        "gearbox",
        "mass (kg)",
        "η",
        "torque limit (N·m)",
        "teeth",
        "module (mm)",
        "planets",
    ]);
    for (side, a) in [("left", &d.left), ("right", &d.right)] {
        let (teeth, module, planets) = match row(a.motor, a.gear_ratio) {
            Some(r) => {
                let mut t = vec![r.ns.to_string(), r.np.to_string()];
                t.extend(r.np_small.map(|v| v.to_string()));
                t.push(r.nr.to_string());
                t.extend(r.nr_small.map(|v| v.to_string()));
                (
                    format!("[{}] ({})", t.join(", "), r.gearbox.teeth_names()),
                    format!("{}", (r.module_mm * 10.0).round() / 10.0),
                    r.num_planets.to_string(),
                )
            }
            None => ("–".into(), "–".into(), "–".into()),
        };
        actuators.row([
            side.to_string(),
            a.motor.to_string(),
            format!("{:.2}", a.gear_ratio),
            a.gearbox.to_string(),
            format!("{:.3}", a.mass_kg),
            format!("{:.3}", a.efficiency),
            format!("{:.3}", a.ctrl_limit()),
            teeth,
            module,
            planets,
        ]);
    }
    doc.table(actuators);
    doc.paragraph("Torque limit = η · T_cont · g (the applied-torque bound).");
}

/// The convergence plot of the run in `dir` ([`convergence_figure`]), as SVG and PNG.
fn convergence_plot(cfg: &OptimizeConfig, dir: &Path) -> Result<(), OutputError> {
    let fig = convergence_figure(cfg.case, cfg.seed, &dir.join(files::GENERATIONS))?;
    crate::plot::write_svg_and_png(&fig, &dir.join("convergence"))
        .map_err(OutputError::plot("the convergence plot"))?;
    Ok(())
}

/// Best and median cost against evaluations, read back from a run's `generations.csv` at
/// `path` (the run searched `case` from `seed`). The cost panel shows each curve's distance
/// above the run's final best cost on a log axis, so that the early generations (often 100×
/// worse) do not flatten the end of the run.
pub fn convergence_figure(case: Case, seed: u64, path: &Path) -> Result<Figure, OutputError> {
    let mut reader = ::csv::Reader::from_path(path).map_err(|e| OutputError::read(path, e))?;
    let header = reader
        .headers()
        .map_err(|e| OutputError::read(path, e))?
        .clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| OutputError::read(path, format!("no column {name}")))
    };
    let (c_evals, c_best, c_median, c_so_far, c_dist, c_energy) = (
        col("evaluations")?,
        col("best_cost")?,
        col("median_cost")?,
        col("best_so_far_cost")?,
        col("best_so_far_distance_m")?,
        col("best_so_far_energy_j")?,
    );
    let mut rows: Vec<[f64; 6]> = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| OutputError::read(path, e))?;
        let num = |c: usize| rec[c].parse::<f64>().unwrap_or(f64::NAN);
        rows.push([c_evals, c_best, c_median, c_so_far, c_dist, c_energy].map(num));
    }
    // Infeasible candidates cost 1e6; leave them out of the picture.
    let keep = |v: f64| v.is_finite() && v < crate::sim::cost::INFEASIBLE_COST;
    let final_best = rows
        .iter()
        .map(|r| r[3])
        .filter(|v| keep(*v))
        .fold(f64::INFINITY, f64::min);
    // Gaps are drawn from 1e-4 of the cost's scale up; the best-so-far curve reaches that floor
    // where it meets the final best.
    let floor = 1e-4 * final_best.abs().max(1.0);
    let gap = |v: f64| (v - final_best).max(floor);
    let series = |c: usize, f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| keep(r[c]))
            .map(|r| (r[0], f(r[c])))
            .collect()
    };
    let panel = Panel::new(
        format!("cost above the final best {final_best:.4} (infeasible candidates left out)"),
        "evaluations",
        "cost − final best",
    )
    .with_y_scale(crate::plot::Scale::Log)
    // Drawn in this order so that the best-so-far curve is on top.
    .with(Series::new(
        "generation median",
        Style::Line,
        series(2, &gap),
    ))
    .with(Series::new(
        "generation best",
        Style::Markers,
        series(1, &gap),
    ))
    .with(Series::new(
        "best so far",
        Style::Highlight,
        series(3, &gap),
    ));
    let best_distance = series(4, &|v: f64| v.abs());
    let best_energy = series(5, &|v: f64| v);
    let jump = Panel::new("the best design so far", "evaluations", "|X| (m)").with(Series::new(
        "|X|",
        Style::Highlight,
        best_distance,
    ));
    let energy = Panel::new("", "evaluations", "E (J)").with(Series::new(
        "E",
        Style::Highlight,
        best_energy,
    ));
    Ok(Figure::new(
        format!("convergence, case {case}, seed {seed}"),
        1,
        vec![panel, jump, energy],
    ))
}
