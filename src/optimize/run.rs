//! A co-design optimisation's steps on the run layer's one driver ([`crate::run::Search`],
//! [`crate::run::Claimed::run`]): its state (new or from the checkpoint), the front phase and
//! the CMA-ES executor with one observer per record it keeps (the elite, the samples log, the
//! generations log, the checkpoint, the progress bar), the choice of the reported best, and the
//! final outputs.

use std::cell::RefCell;
use std::rc::Rc;

use indicatif::ProgressBar;

use super::checkpoint::{BestRecord, Checkpoint, FrontPhase, Optimize};
use super::config::OptimizeConfig;
use super::outcome::{Outcome, PassedOver};
use super::record::{Generation, Offset, RunRecord};
use crate::cmaes::{Executor, ExecutorState, Observer, ObserverError, Report};
use crate::cmaes::{Role, RunSummary, Termination};
use crate::codesign::problem::CodesignProblem;
use crate::codesign::sample::{samples_header, Sample};
use crate::error::OutputError;
use crate::run::{checkpoint, progress, Run, RunOptions, SearchError};

/// Columns of `generations.csv`.
pub(crate) const GENERATIONS_HEADER: [&str; 12] = [
    "generation",
    "run",
    "popsize",
    "evaluations",
    "best_cost",
    "median_cost",
    "sigma",
    "best_so_far_cost",
    "best_so_far_distance_m",
    "best_so_far_energy_j",
    "feasible",
    "elapsed_s",
];

/// What an optimisation carries into its search: the executor's state, the front phase (if
/// the run has one) and the elite so far.
pub struct Started {
    state: ExecutorState,
    front_phase: Option<FrontPhase>,
    elite: Vec<BestRecord>,
}

type Shared = Rc<RefCell<RunRecord>>;

/// The generation of `r` numbered as the run counts (after the front phase's).
fn generation<'a>(r: &'a Report<'_, Sample>, o: Offset) -> Generation<'a> {
    Generation {
        generation: r.generation + o.generations,
        run: r.run + o.runs,
        evaluations: r.evaluations + o.evaluations,
        sigma: r.sigma,
        xs: r.xs,
        costs: r.costs,
        infos: r.infos,
    }
}

/// Keeps the lowest-cost feasible samples (the first of equal costs first).
struct BestTracker(Shared);

impl Observer<Report<'_, Sample>> for BestTracker {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let mut rec = self.0.borrow_mut();
        let g = generation(r, rec.offset);
        rec.add_to_elite(&g);
        Ok(())
    }
}

/// Appends one `samples.csv` row per candidate.
struct SampleLog(Shared);

impl Observer<Report<'_, Sample>> for SampleLog {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let mut rec = self.0.borrow_mut();
        let g = generation(r, rec.offset);
        rec.log_samples(&g)?;
        Ok(())
    }
}

/// Appends one `generations.csv` row per generation.
struct GenerationLog(Shared);

impl Observer<Report<'_, Sample>> for GenerationLog {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let mut rec = self.0.borrow_mut();
        let g = generation(r, rec.offset);
        rec.log_generation(&g)?;
        Ok(())
    }
}

/// Writes `checkpoint.json` atomically after every generation.
struct CheckpointSaver<'a> {
    config: &'a OptimizeConfig,
    record: Shared,
}

impl Observer<Report<'_, Sample>> for CheckpointSaver<'_> {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let rec = self.record.borrow();
        let cp = rec.checkpoint(self.config, r.state, rec.front_phase.clone());
        checkpoint::save(&rec.run.dir, &cp)?;
        Ok(())
    }
}

/// The progress bar: generation, evaluations, best cost, distance and energy, ETA.
struct Progress {
    bar: ProgressBar,
    record: Shared,
}

impl Observer<Report<'_, Sample>> for Progress {
    fn observe(&mut self, r: &Report<'_, Sample>) -> Result<(), ObserverError> {
        let rec = self.record.borrow();
        let (bc, bd, be) = rec.best_figures();
        self.bar.set_position(r.generation + rec.offset.generations);
        self.bar.set_message(format!(
            "evals {} best cost {:.4} |x| {:.3} m E {:.2} J",
            r.evaluations + rec.offset.evaluations,
            bc,
            bd.abs(),
            be
        ));
        Ok(())
    }
}

/// The best sample to report: under strict physics the lowest-cost sample whose re-simulation
/// at a quarter of the time step agrees ([`crate::sim::audit::timestep_verdict`]), scanning the
/// elite in cost order; the ones passed over are returned with the reason. Under reference
/// physics the lowest-cost sample, whatever its re-simulation says. The elite of a checkpoint
/// written before it existed is its best alone.
fn checked_best(
    cfg: &OptimizeConfig,
    cp: &Checkpoint,
) -> Result<(Option<BestRecord>, Vec<PassedOver>), OutputError> {
    let elite: Vec<BestRecord> = if cp.elite.is_empty() {
        cp.best.iter().cloned().collect()
    } else {
        cp.elite.clone()
    };
    if !cfg.physics.rejects() {
        return Ok((elite.into_iter().next(), Vec::new()));
    }
    let mut passed_over = Vec::new();
    for mut rec in elite {
        let Some(resolved) = &rec.sample.resolved else {
            continue;
        };
        // A candidate confirmed during the search (`confirm_timestep`) has its check already.
        let check = match &rec.sample.eval.audit.timestep {
            Some(c) => c.clone(),
            None => {
                crate::sim::timestep_check("best", resolved, &rec.sample.eval.jump, cfg.physics)
                    .map_err(|e| {
                        OutputError::Model(format!(
                            "cannot re-simulate a best design at a quarter of the time step: {e}"
                        ))
                    })?
            }
        };
        // The check goes with the record (best.json reports it; it is not run again).
        let verdict = crate::sim::audit::timestep_verdict(&check);
        rec.sample.eval.audit.timestep = Some(check);
        match verdict {
            None => return Ok((Some(rec), passed_over)),
            Some(why) => passed_over.push((rec, why)),
        }
    }
    Ok((None, passed_over))
}

/// Run the front phase that starts a run with one, with the front's own problem (energies up to
/// its cap, no quarter-step confirmation: the reported best is checked at the end), and
/// checkpoint the hand-over so that a resume does not repeat it. False when it was interrupted.
fn front_phase_first(
    cfg: &OptimizeConfig,
    record: &Rc<RefCell<RunRecord>>,
    state: &mut ExecutorState,
    bar: &ProgressBar,
    opts: &RunOptions,
) -> Result<bool, SearchError> {
    let front_problem = cfg.front_config().setup().problem(opts.table.clone());
    let ended =
        super::front_phase::run(cfg, &front_problem, record, state, bar, opts.stop.clone())?;
    if ended {
        let rec = record.borrow();
        let cp = rec.checkpoint(cfg, state, rec.front_phase.clone());
        checkpoint::save(&rec.run.dir, &cp)?;
    }
    Ok(ended)
}

/// The front phase as the first instance of the run's summary.
fn front_phase_summary(cfg: &OptimizeConfig, p: &FrontPhase, o: Offset) -> RunSummary {
    let f = cfg.front_config();
    RunSummary {
        popsize: f.popsize,
        sigma0: f.sigma0,
        small_regime: false,
        generations: o.generations,
        evaluations: o.evaluations,
        best_f: p.best_cost,
        termination: if p.starts.is_some() {
            Termination::MaxEvaluations
        } else {
            Termination::Interrupted
        },
        role: Role::Front,
        fixed: Vec::new(),
        step: Default::default(),
    }
}

/// What the search hands to the outputs: the executor's result and the front phase.
pub struct Searched {
    result: crate::cmaes::RunResult,
    front_phase: Option<FrontPhase>,
}

impl crate::run::Search for Optimize {
    type Outcome = Outcome;
    type Problem = CodesignProblem;
    type State = Started;
    type Searched = Searched;
    const GENERATIONS_HEADER: &'static [&'static str] = &GENERATIONS_HEADER;
    fn default_name(config: &OptimizeConfig) -> String {
        format!("{}-{}", config.case, config.seed)
    }
    fn rules(config: &OptimizeConfig) -> (crate::actuators::Selection, crate::actuators::Variant) {
        (config.selection, config.variant)
    }
    fn banner(cfg: &OptimizeConfig, dir: &std::path::Path) -> String {
        format!(
            "fivebar optimize: case {} ({}), seed {}, λ = {}, σ0 = {}, at most {} generations, discrete: {:?}, restarts: {:?} → {}",
            cfg.case,
            cfg.case.description(),
            cfg.seed,
            cfg.popsize,
            cfg.sigma0,
            cfg.max_generations,
            cfg.discrete,
            cfg.restarts,
            dir.display()
        )
    }
    fn problem(config: &OptimizeConfig, opts: &RunOptions) -> CodesignProblem {
        config.problem(opts.table.clone())
    }
    fn samples_header(problem: &CodesignProblem) -> Vec<String> {
        samples_header(&problem.space.names())
    }
    /// The state of a new run of `cfg`: the executor at its start and, with a front share, the
    /// front phase's solver.
    fn fresh(cfg: &OptimizeConfig, problem: &CodesignProblem) -> Result<Started, SearchError> {
        let state = Executor::new(problem, cfg.executor_config())
            .map_err(|e| SearchError::Solver(Box::new(e)))?
            .into_state();
        let front_phase = if cfg.front_evaluations() > 0 {
            Some(FrontPhase {
                solver: Some(
                    cfg.front_config()
                        .solver()
                        .map_err(|e| SearchError::Solver(Box::new(e)))?,
                ),
                generations: 0,
                evaluations: 0,
                front: Vec::new(),
                starts: None,
                best_cost: None,
            })
        } else {
            None
        };
        Ok(Started {
            state,
            front_phase,
            elite: Vec::new(),
        })
    }
    /// The state a checkpoint holds.
    fn restored(cp: Checkpoint) -> Started {
        Started {
            state: cp.state,
            front_phase: cp.front_phase,
            elite: cp.elite,
        }
    }
    /// The progress bar: generations, the front phase's first.
    fn progress(cfg: &OptimizeConfig, s: &Started, quiet: bool) -> ProgressBar {
        let done = s.state.generations() + Offset::of(s.front_phase.as_ref()).generations;
        progress::bar(
            format!("case {}", cfg.case),
            "gen",
            cfg.max_generations,
            done,
            quiet,
        )
    }
    /// Run the front phase (if the run has one and it has not ended), then the executor, with the
    /// run's observers; on the run's thread pool, where the executors evaluate in parallel and the
    /// observers and what they share live on the thread that runs the loop.
    fn search(
        cfg: &OptimizeConfig,
        run: Run,
        problem: &CodesignProblem,
        started: Started,
        bar: &ProgressBar,
        opts: &RunOptions,
    ) -> Result<(Run, Searched), SearchError> {
        let Started {
            mut state,
            front_phase,
            elite,
        } = started;
        let elapsed_before = run.elapsed_before;
        let record: Rc<RefCell<RunRecord>> = Rc::new(RefCell::new(RunRecord {
            run,
            elite,
            elapsed_s: elapsed_before,
            front_phase,
            offset: Offset::default(),
        }));
        let in_front = record
            .borrow()
            .front_phase
            .as_ref()
            .is_some_and(|p| p.starts.is_none());
        if in_front && !front_phase_first(cfg, &record, &mut state, bar, opts)? {
            let rec = Rc::try_unwrap(record)
                .ok()
                .expect("the phase's observer is dropped with its executor")
                .into_inner();
            let result = crate::cmaes::RunResult {
                termination: Termination::Interrupted,
                best: None,
                evaluations: 0,
                generations: 0,
                runs: Vec::new(),
            };
            let searched = Searched {
                result,
                front_phase: rec.front_phase,
            };
            return Ok((rec.run, searched));
        }
        {
            let mut rec = record.borrow_mut();
            rec.offset = Offset::of(rec.front_phase.as_ref());
        }
        let mut executor = crate::codesign::search_hooks::executor(problem, state)
            // In this order: the logs and the checkpoint see this generation's best.
            .observer(BestTracker(record.clone()))
            .observer(SampleLog(record.clone()))
            .observer(GenerationLog(record.clone()))
            .observer(CheckpointSaver {
                config: cfg,
                record: record.clone(),
            })
            .observer(Progress {
                bar: bar.clone(),
                record: record.clone(),
            })
            .stop_flag(opts.stop.clone());
        let result = executor
            .run()
            .map_err(|e| SearchError::Solver(Box::new(e)))?;
        drop(executor);
        let rec = Rc::try_unwrap(record)
            .ok()
            .expect("the observers are dropped with the executor")
            .into_inner();
        let searched = Searched {
            result,
            front_phase: rec.front_phase,
        };
        Ok((rec.run, searched))
    }
    /// The outcome, its outputs and, unless interrupted, the final checkpoint; the reported best
    /// checked at a quarter of the time step (`checked_best`).
    fn conclude(
        cfg: &OptimizeConfig,
        run: &Run,
        problem: &CodesignProblem,
        searched: Searched,
        opts: &RunOptions,
    ) -> Result<(Outcome, bool), SearchError> {
        let Searched {
            result,
            front_phase,
        } = searched;
        let cp: Checkpoint = checkpoint::load(&run.dir)?;
        let (best, passed_over) = checked_best(cfg, &cp)?;
        let wall = run.wall_s();
        let o = Offset::of(front_phase.as_ref());
        // The front phase is the run's first step, before the optimiser's instances.
        let mut instances: Vec<RunSummary> = front_phase
            .iter()
            .map(|p| front_phase_summary(cfg, p, o))
            .collect();
        instances.extend(result.runs);
        let outcome = Outcome {
            dir: run.dir.clone(),
            termination: result.termination,
            evaluations: result.evaluations + o.evaluations,
            generations: result.generations + o.generations,
            instances,
            front_starts: front_phase.and_then(|p| p.starts).unwrap_or_default(),
            best,
            passed_over,
            wall_s: wall,
            total_s: run.elapsed_before + wall,
        };
        super::outputs::write_all(cfg, &run.dir, problem, opts, &outcome)?;
        let complete = result.termination != Termination::Interrupted;
        if complete {
            checkpoint::save(
                &run.dir,
                &Checkpoint {
                    complete: true,
                    ..cp
                },
            )?;
        }
        Ok((outcome, complete))
    }
    fn report(o: &Self::Outcome) -> String {
        o.report()
    }
    fn interrupted(o: &Self::Outcome) -> Option<u64> {
        (o.termination == crate::cmaes::Termination::Interrupted).then_some(o.generations)
    }
}
