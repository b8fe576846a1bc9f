//! A front search's steps on the run layer's one driver ([`crate::run::Search`],
//! [`crate::run::Claimed::run`]): its state (new or from the checkpoint), the multi-objective
//! executor ([`crate::moo::MoExecutor`]) with one observer per record it keeps (the current
//! front, the samples log, the generations log, the checkpoint, the progress bar), and the
//! hand-over to the outputs.

use std::cell::RefCell;
use std::collections::HashSet;
use std::path::Path;
use std::rc::Rc;

use indicatif::ProgressBar;

use super::checkpoint::{Checkpoint, CheckpointRef, Front, Member};
use super::config::FrontConfig;
use super::outcome::Outcome;
use crate::codesign::objectives::{hypervolume_of, point, reference_point};
use crate::codesign::problem::CodesignProblem;
use crate::codesign::sample::{sample_row, samples_header, Sample};
use crate::moo::{
    MoExecutor, MoReport, MoSolver, MoStop, MoTermination, Observer, ObserverError, Optimizer,
};
use crate::run::{checkpoint, progress, Run, RunOptions, SearchError};
use crate::sim::cost::Energy;

/// Columns of a front run's `generations.csv`.
pub(crate) const GENERATIONS_HEADER: [&str; 7] = [
    "generation",
    "evaluations",
    "feasible",
    "front_size",
    "hypervolume",
    "best_distance_m",
    "elapsed_s",
];

/// What a front search carries into its search: the solver and the current front.
pub struct Started {
    solver: Optimizer,
    front: Vec<Member>,
}

/// What the observers of one run share: the run (its logs and times) and the current front.
struct FrontRecord {
    run: Run,
    front: Vec<Member>,
    /// The energy of the search's second objective.
    energy: Energy,
    /// Wall time over all sessions at the end of the last generation [s].
    elapsed_s: f64,
}

impl FrontRecord {
    /// The front's hypervolume [m·J] and its longest jump [m] (NaN when empty).
    fn figures(&self) -> (f64, f64) {
        let hv = hypervolume_of(self.front.iter().map(|m| &m.sample), self.energy);
        let best_distance = self
            .front
            .iter()
            .filter_map(|m| point(&m.sample, self.energy))
            .map(|p| p.0)
            .fold(f64::NAN, f64::max);
        (hv, best_distance)
    }
}

type Shared = Rc<RefCell<FrontRecord>>;
pub(crate) type Rep<'a> = MoReport<'a, Optimizer, Sample>;

/// Brings the front in line with the solver's archive after every generation.
struct FrontTracker(Shared);

impl Observer<Rep<'_>> for FrontTracker {
    fn observe(&mut self, r: &Rep<'_>) -> Result<(), ObserverError> {
        track_front(
            &mut self.0.borrow_mut().front,
            r,
            |m| m.id,
            |id, k, x, s| Member {
                id,
                generation: r.generation,
                index: k,
                x,
                sample: s.clone(),
            },
        );
        Ok(())
    }
}

/// Bring `front` in line with the solver's archive after the generation of `r`: drop the
/// members it no longer holds, add this generation's that it does (`make`: from the serial
/// number, the index in the generation, the point and the sample), and keep the archive's order
/// (by objectives, so a checkpoint does not depend on history). `id` is a member's serial
/// number.
pub(crate) fn track_front<M>(
    front: &mut Vec<M>,
    r: &Rep<'_>,
    id: impl Fn(&M) -> u64,
    make: impl Fn(u64, usize, Vec<f64>, &Sample) -> M,
) {
    let ids: HashSet<u64> = r.solver.archive().entries().iter().map(|e| e.id).collect();
    front.retain(|m| ids.contains(&id(m)));
    for (k, (x, s)) in r.xs.iter().zip(r.infos).enumerate() {
        let serial = r.first_id + k as u64;
        if ids.contains(&serial) {
            front.push(make(serial, k, x.iter().copied().collect(), s));
        }
    }
    let order: Vec<u64> = r.solver.archive().entries().iter().map(|e| e.id).collect();
    front.sort_by_key(|m| order.iter().position(|&o| o == id(m)));
}

/// Appends one `samples.csv` row per candidate.
struct SampleLog(Shared);

impl Observer<Rep<'_>> for SampleLog {
    fn observe(&mut self, r: &Rep<'_>) -> Result<(), ObserverError> {
        let rows = r
            .infos
            .iter()
            .enumerate()
            .map(|(i, s)| sample_row(r.generation, i, 0, s));
        self.0.borrow_mut().run.samples.append_rows(rows)?;
        Ok(())
    }
}

/// Appends one `generations.csv` row per generation.
struct GenerationLog(Shared);

impl Observer<Rep<'_>> for GenerationLog {
    fn observe(&mut self, r: &Rep<'_>) -> Result<(), ObserverError> {
        let mut rec = self.0.borrow_mut();
        let elapsed = rec.run.elapsed_s();
        rec.elapsed_s = elapsed;
        let (hv, best_distance) = rec.figures();
        let row = [
            r.generation.to_string(),
            r.solver.evaluations().to_string(),
            r.infos
                .iter()
                .filter(|s| s.eval.feasible)
                .count()
                .to_string(),
            rec.front.len().to_string(),
            hv.to_string(),
            best_distance.to_string(),
            format!("{elapsed:.3}"),
        ];
        rec.run.generations.append_rows([row])?;
        Ok(())
    }
}

/// Writes `checkpoint.json` atomically after every generation.
struct CheckpointSaver<'a> {
    config: &'a FrontConfig,
    record: Shared,
}

impl Observer<Rep<'_>> for CheckpointSaver<'_> {
    fn observe(&mut self, r: &Rep<'_>) -> Result<(), ObserverError> {
        let rec = self.record.borrow();
        let [samples_bytes, generations_bytes] = rec.run.log_bytes();
        let cp = CheckpointRef {
            config: self.config,
            solver: r.solver,
            front: &rec.front,
            samples_bytes,
            generations_bytes,
            elapsed_s: rec.elapsed_s,
            complete: false,
        };
        checkpoint::save(&rec.run.dir, &cp)?;
        Ok(())
    }
}

/// The progress bar: evaluations, the front's size, hypervolume and longest jump, ETA.
struct Progress {
    bar: ProgressBar,
    record: Shared,
}

impl Observer<Rep<'_>> for Progress {
    fn observe(&mut self, r: &Rep<'_>) -> Result<(), ObserverError> {
        let rec = self.record.borrow();
        let (hv, best_distance) = rec.figures();
        self.bar.set_position(r.solver.evaluations());
        self.bar.set_message(format!(
            "front {} HV {:.1} m·J (ref {} m, {} J) max |X| {:.3} m",
            rec.front.len(),
            hv,
            reference_point(rec.energy)[0],
            reference_point(rec.energy)[1],
            best_distance
        ));
        Ok(())
    }
}

/// What the search hands to the outputs: the solver where it stopped, the front, and why.
pub struct Searched {
    stop: MoStop,
    solver: Optimizer,
    front: Vec<Member>,
    /// Wall time over all sessions at the end of the last generation [s].
    elapsed_s: f64,
}

impl crate::run::Search for Front {
    type Outcome = Outcome;
    type Problem = CodesignProblem;
    type State = Started;
    type Searched = Searched;
    const GENERATIONS_HEADER: &'static [&'static str] = &GENERATIONS_HEADER;
    fn default_name(config: &FrontConfig) -> String {
        format!("front-{}-{}", config.case, config.seed)
    }
    fn rules(config: &FrontConfig) -> (crate::actuators::Selection, crate::actuators::Variant) {
        (config.selection, config.variant)
    }
    fn banner(cfg: &FrontConfig, dir: &Path) -> String {
        format!(
            "fivebar front: case {} ({}), seed {}, {:?} with population {}, at most {} evaluations → {}",
            cfg.case,
            cfg.case.description(),
            cfg.seed,
            cfg.algorithm,
            cfg.popsize,
            cfg.max_evaluations,
            dir.display()
        )
    }
    fn problem(config: &FrontConfig, opts: &RunOptions) -> CodesignProblem {
        config.setup().problem(opts.table.clone())
    }
    fn samples_header(problem: &CodesignProblem) -> Vec<String> {
        samples_header(&problem.space.names())
    }
    /// The state of a new run of `cfg`: its solver at its start.
    fn fresh(cfg: &FrontConfig, _problem: &CodesignProblem) -> Result<Started, SearchError> {
        let solver = cfg.solver().map_err(|e| SearchError::Solver(Box::new(e)))?;
        Ok(Started {
            solver,
            front: Vec::new(),
        })
    }
    /// The state a checkpoint holds.
    fn restored(cp: Checkpoint) -> Started {
        Started {
            solver: cp.solver,
            front: cp.front,
        }
    }
    /// The progress bar: evaluations.
    fn progress(cfg: &FrontConfig, s: &Started, quiet: bool) -> ProgressBar {
        progress::bar(
            format!("front, case {}", cfg.case),
            "evals",
            cfg.max_evaluations,
            s.solver.evaluations(),
            quiet,
        )
    }
    /// Run the solver with the run's observers, on the run's thread pool (the observers and what
    /// they share live on the thread that runs the loop).
    fn search(
        cfg: &FrontConfig,
        run: Run,
        problem: &CodesignProblem,
        started: Started,
        bar: &ProgressBar,
        opts: &RunOptions,
    ) -> Result<(Run, Searched), SearchError> {
        let Started { solver, front } = started;
        let elapsed_before = run.elapsed_before;
        let record: Shared = Rc::new(RefCell::new(FrontRecord {
            run,
            front,
            energy: cfg.energy,
            elapsed_s: elapsed_before,
        }));
        let mut ex = MoExecutor::new(
            solver,
            problem,
            MoTermination::evaluations(cfg.max_evaluations),
        )
        // In this order: the logs and the checkpoint see this generation's front.
        .observer(FrontTracker(record.clone()))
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
        let stop = ex.run().map_err(|e| SearchError::Solver(Box::new(e)))?;
        let solver = ex.into_solver();
        let FrontRecord {
            run,
            front,
            elapsed_s,
            ..
        } = Rc::try_unwrap(record)
            .ok()
            .expect("the observers are dropped with the executor")
            .into_inner();
        let searched = Searched {
            stop,
            solver,
            front,
            elapsed_s,
        };
        Ok((run, searched))
    }
    /// The outcome, its outputs and, unless interrupted, the final checkpoint.
    fn conclude(
        cfg: &FrontConfig,
        run: &Run,
        problem: &CodesignProblem,
        searched: Searched,
        opts: &RunOptions,
    ) -> Result<(Outcome, bool), SearchError> {
        let Searched {
            stop,
            solver,
            front,
            elapsed_s,
        } = searched;
        let interrupted = stop == MoStop::Interrupted;
        let wall = run.wall_s();
        let mut outcome = Outcome {
            dir: run.dir.clone(),
            interrupted,
            evaluations: solver.evaluations(),
            generations: solver.generation(),
            archive: front.clone(),
            wall_s: wall,
            total_s: run.elapsed_before + wall,
            front_size: 0,
            hypervolume: 0.0,
            dropped: 0,
            energy: cfg.energy,
        };
        let (size, hv, dropped) =
            super::outputs::write_all(cfg, &run.dir, problem, &opts.reproduce, &outcome)?;
        outcome.front_size = size;
        outcome.hypervolume = hv;
        outcome.dropped = dropped;
        if !interrupted {
            let [samples_bytes, generations_bytes] = run.log_bytes();
            checkpoint::save(
                &run.dir,
                &CheckpointRef {
                    config: cfg,
                    solver: &solver,
                    front: &front,
                    samples_bytes,
                    generations_bytes,
                    elapsed_s,
                    complete: true,
                },
            )?;
        }
        Ok((outcome, !interrupted))
    }
    fn report(o: &Self::Outcome) -> String {
        o.report()
    }
    fn interrupted(o: &Self::Outcome) -> Option<u64> {
        o.interrupted.then_some(o.generations)
    }
}
