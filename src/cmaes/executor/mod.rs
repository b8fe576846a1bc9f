//! The executor: owns the optimisation loop around the ask/tell solver. Each generation it asks
//! the instance under way for its points, evaluates them in parallel in population order (with
//! the problem's confirmation, if it has one), tells the solver, checks the termination
//! criteria, lets the restart strategy choose the next instance when one ends, and reports to
//! its observers; a stop flag ends it between generations. Its state ([`ExecutorState`],
//! `state.rs`) is serialisable (`serialized.rs`); the observers, and the one that checkpoints,
//! are in `observers.rs`.

mod observers;
mod serialized;
mod state;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use nalgebra::DVector;
use rayon::prelude::*;

pub use observers::{load_checkpoint, Report};
pub use state::{ExecutorConfig, ExecutorState};

use crate::cmaes::instances::RunResult;
use crate::cmaes::problem::{CmaesError, Confirmation, Labels, Problem};
use crate::cmaes::solver::Termination;
use crate::observer::{FnObserver, Observer, ObserverError};

/// The observers of an executor, each for the reports of every generation.
type Observers<'p, I> = Vec<Box<dyn for<'r> Observer<Report<'r, I>> + 'p>>;

/// Owns the loop: ask, evaluate the population in parallel (rayon, population order kept),
/// tell, observe, check termination, restart.
pub struct Executor<'p, P: Problem> {
    problem: &'p P,
    state: ExecutorState,
    observers: Observers<'p, P::Info>,
    confirmation: Option<Box<dyn Confirmation<P::Info> + 'p>>,
    labels: Option<Box<dyn Labels + 'p>>,
    stop_flag: Option<Arc<AtomicBool>>,
}

impl<'p, P: Problem> Executor<'p, P> {
    /// A new optimisation of `problem`.
    pub fn new(problem: &'p P, config: ExecutorConfig) -> Result<Self, CmaesError> {
        Ok(Self::resume(problem, ExecutorState::new(config)?))
    }

    /// Continue an optimisation from a checkpointed state.
    pub fn resume(problem: &'p P, state: ExecutorState) -> Self {
        Executor {
            problem,
            state,
            observers: Vec::new(),
            confirmation: None,
            labels: None,
            stop_flag: None,
        }
    }

    /// Add an observer.
    pub fn observer(mut self, observer: impl for<'r> Observer<Report<'r, P::Info>> + 'p) -> Self {
        self.observers.push(Box::new(observer));
        self
    }

    /// Add a closure as observer.
    pub fn observe_with(
        self,
        f: impl FnMut(&Report<'_, P::Info>) -> Result<(), ObserverError> + 'p,
    ) -> Self {
        self.observer(FnObserver(f))
    }

    /// Confirm every candidate below the best cost found before its generation with
    /// `confirmation` (see [`Confirmation`]). A resumed run needs the same confirmation to
    /// continue as the uninterrupted one would.
    pub fn confirm_with(mut self, confirmation: impl Confirmation<P::Info> + 'p) -> Self {
        self.confirmation = Some(Box::new(confirmation));
        self
    }

    /// Give the strategy the problem's labels of regions (see [`Labels`]). A resumed run needs
    /// the same labels to continue as the uninterrupted one would.
    pub fn label_with(mut self, labels: impl Labels + 'p) -> Self {
        self.labels = Some(Box::new(labels));
        self
    }

    /// A flag checked between generations; when raised the run ends with
    /// [`Termination::Interrupted`] (the state stays resumable).
    pub fn stop_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop_flag = Some(flag);
        self
    }

    /// The current state.
    pub fn state(&self) -> &ExecutorState {
        &self.state
    }

    /// Consume the executor and return its state.
    pub fn into_state(self) -> ExecutorState {
        self.state
    }

    /// Run until a global termination criterion, or until the restarts are used up.
    pub fn run(&mut self) -> Result<RunResult, CmaesError> {
        if let Some(t) = self.state.finished {
            return Ok(self.state.result(t));
        }
        loop {
            if self
                .stop_flag
                .as_ref()
                .is_some_and(|f| f.load(Ordering::SeqCst))
            {
                return Ok(self.state.result(Termination::Interrupted));
            }
            let mut xs = self.state.instance.points();
            let cut = self.state.cut_to_budget(&mut xs);
            let (costs, infos) = self.evaluate(&xs);
            let told = self.state.tell(&xs, &costs, cut)?;
            let run_termination = self.state.termination(&costs);
            if let Some(t) = run_termination {
                let labels = self.labels.as_deref();
                self.state
                    .end_instance(t, told.instance_best, &costs, labels)?;
            }
            let report = Report {
                run: told.run,
                popsize: xs.len(),
                generation: self.state.generations,
                run_generation: told.run_generation,
                evaluations: self.state.evaluations,
                xs: &xs,
                costs: &costs,
                infos: &infos,
                sigma: told.sigma,
                best: self.state.best.as_ref(),
                run_termination,
                finished: self.state.finished,
                state: &self.state,
            };
            for o in &mut self.observers {
                o.observe(&report).map_err(CmaesError::Observer)?;
            }
            if let Some(t) = self.state.finished {
                return Ok(self.state.result(t));
            }
        }
    }

    /// The costs and information of the points `xs`, evaluated in parallel in population
    /// order as candidates of the next generation; with a confirmation, the candidates below
    /// the best cost found before this generation (fixed for the whole generation, so the
    /// result does not depend on the order of evaluation) are confirmed, in parallel too.
    fn evaluate(&self, xs: &[DVector<f64>]) -> (Vec<f64>, Vec<P::Info>) {
        let problem = self.problem;
        let generation = self.state.generations + 1;
        let evaluated: Vec<(f64, P::Info)> = xs
            .par_iter()
            .map(|x| problem.evaluate(x.as_slice(), generation))
            .collect();
        let evaluated = match &self.confirmation {
            Some(c) => {
                let bar = self.state.best.as_ref().map_or(f64::INFINITY, |b| b.f);
                evaluated
                    .into_par_iter()
                    .zip(xs.par_iter())
                    .map(|((f, info), x)| {
                        if f < bar {
                            c.confirm(x.as_slice(), f, info)
                        } else {
                            (f, info)
                        }
                    })
                    .collect()
            }
            None => evaluated,
        };
        evaluated.into_iter().unzip()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::*;
    use crate::cmaes::test_runs::{config, trace, Fun};
    use crate::cmaes::testfns::BenchFunction;
    use crate::cmaes::{Discrete, DiscreteMode};

    #[test]
    fn same_seed_same_sequence_on_one_and_two_threads() {
        let p = Fun(BenchFunction::Rosenbrock);
        let cfg = config(vec![0.1; 6], 0.5, 42);
        let (a, ra) = trace(&p, cfg.clone(), 1);
        let (b, rb) = trace(&p, cfg.clone(), 1);
        let (c, rc) = trace(&p, cfg.clone(), 2);
        assert!(a.len() > 50);
        assert_eq!(a, b);
        assert_eq!(a, c);
        assert_eq!(ra, rb);
        assert_eq!(ra, rc);
        assert_eq!(ra.termination, Termination::TargetReached);
        // A different seed gives a different sequence.
        let (d, _) = trace(&p, config(vec![0.1; 6], 0.5, 43), 2);
        assert_ne!(a, d);
    }

    #[test]
    fn interrupted_before_start_and_finished_state_returns_at_once() {
        let p = Fun(BenchFunction::Sphere);
        let stop = Arc::new(AtomicBool::new(true));
        let r = Executor::new(&p, config(vec![1.0; 2], 1.0, 0))
            .unwrap()
            .stop_flag(stop)
            .run()
            .unwrap();
        assert_eq!(r.termination, Termination::Interrupted);
        assert_eq!(r.evaluations, 0);
        let mut ex = Executor::new(&p, config(vec![1.0; 2], 1.0, 0)).unwrap();
        let r1 = ex.run().unwrap();
        let r2 = ex.run().unwrap();
        assert_eq!(r1, r2);
    }

    #[test]
    fn distinct_termination_reasons() {
        let p = Fun(BenchFunction::Sphere);
        // Max iterations.
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.max_generations = Some(5);
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(
            (r.termination, r.generations),
            (Termination::MaxIterations, 5)
        );
        // Max evaluations (checked after the generation that crosses the limit).
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.max_evaluations = Some(50);
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::MaxEvaluations);
        assert_eq!(r.evaluations, 56); // λ = 8, ⌈50/8⌉ = 7 generations
                                       // Without a target, the sphere ends on a precision criterion.
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.target = None;
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert!(
            matches!(r.termination, Termination::TolFun | Termination::TolX),
            "{:?}",
            r.termination
        );
        // TolX with a loose tolerance.
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.target = None;
        cfg.stop.tol_x = 1e-3;
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::TolX);
        // Condition number with a tiny limit on an ill-conditioned function.
        let pe = Fun(BenchFunction::Ellipsoid);
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.tol_condition = 1e3;
        let r = Executor::new(&pe, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::ConditionNumber);
        // Stagnation on a function that is pure noise: costs never improve.
        struct Noise;
        impl Problem for Noise {
            type Info = ();
            fn evaluate(&self, x: &[f64], _generation: u64) -> (f64, ()) {
                let h = x.iter().fold(0u64, |a, v| a.rotate_left(7) ^ v.to_bits());
                ((h % 1000) as f64, ())
            }
        }
        let mut cfg = config(vec![0.0; 2], 1.0, 1);
        cfg.stop.target = None;
        let r = Executor::new(&Noise, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::Stagnation);
        // n = 2, λ = 6: more than 100 entries of every 5th generation are needed first.
        assert!(r.generations >= 505, "{}", r.generations);
    }

    /// Scaled sphere Σ_{i<5} 1e4 x_i² + Σ_{i≥5} x_i²: the continuous half dominates the
    /// ranking, so σ shrinks before the integer half has reached 0 — the situation where plain
    /// rounding freezes the integer coordinates on a plateau.
    struct MixedSphere;
    impl Problem for MixedSphere {
        type Info = ();
        fn evaluate(&self, x: &[f64], _generation: u64) -> (f64, ()) {
            let f = x
                .iter()
                .enumerate()
                .map(|(i, v)| if i < 5 { 1e4 * v * v } else { v * v })
                .sum();
            (f, ())
        }
    }

    #[test]
    fn mixed_integer_sphere_converges_with_margin_and_stalls_without() {
        // 10-D, coordinates 5..9 on the integer grid −10..=10 starting at 2, the others at 3;
        // the optimum needs every integer coordinate at exactly 0.
        let n = 10;
        let run = |mode: DiscreteMode, seed: u64| {
            let mut x0 = vec![3.0; n];
            x0[5..].iter_mut().for_each(|v| *v = 2.0);
            let mut cfg = config(x0, 1.0, seed);
            cfg.solver.discrete = (5..n).map(|i| Discrete::grid(i, -10.0, 1.0, 21)).collect();
            cfg.solver.discrete_mode = mode;
            cfg.stop.target = Some(1e-10);
            cfg.stop.max_evaluations = Some(20_000);
            let r = Executor::new(&MixedSphere, cfg)
                .unwrap()
                .observe_with(|rep| {
                    // Every evaluated point has its integer coordinates on the grid.
                    assert!(rep
                        .xs
                        .iter()
                        .all(|x| x.iter().skip(5).all(|v| v.fract() == 0.0)));
                    Ok(())
                })
                .run()
                .unwrap();
            r.termination == Termination::TargetReached
        };
        let margin = (0..10)
            .filter(|&s| run(DiscreteMode::Margin { alpha: None }, s))
            .count();
        let plain = (0..10).filter(|&s| run(DiscreteMode::Round, s)).count();
        // Measured: margin 10/10, plain rounding 0/10.
        assert_eq!(margin, 10, "margin successes");
        assert!(
            plain <= 3,
            "plain rounding succeeded {plain}/10: expected it to stall"
        );
    }

    #[test]
    fn observer_errors_abort_the_run() {
        let p = Fun(BenchFunction::Sphere);
        let calls = Mutex::new(0);
        let r = Executor::new(&p, config(vec![1.0; 2], 1.0, 0))
            .unwrap()
            .observe_with(|_| {
                *calls.lock().unwrap() += 1;
                Err("disk full".into())
            })
            .run();
        assert!(matches!(r, Err(CmaesError::Observer(_))));
        assert_eq!(*calls.lock().unwrap(), 1);
    }

    /// A confirmation that adds 1 to every cost it looks at and counts its calls.
    struct AddOne(Mutex<Vec<(u64, f64)>>);
    impl Confirmation<usize> for AddOne {
        fn confirm(&self, x: &[f64], cost: f64, info: usize) -> (f64, usize) {
            let bits = x.iter().fold(0u64, |a, v| a.rotate_left(7) ^ v.to_bits());
            self.0.lock().unwrap().push((bits, cost));
            (cost + 1.0, info)
        }
    }

    #[test]
    fn a_confirmation_sees_exactly_the_candidates_below_the_best_before_their_generation() {
        let p = Fun(BenchFunction::Sphere);
        let mut cfg = config(vec![1.0; 3], 0.5, 4);
        cfg.stop.max_generations = Some(20);
        let confirm = AddOne(Mutex::new(Vec::new()));
        let mut expected = Vec::new();
        let mut bar = f64::INFINITY;
        let r = Executor::new(&p, cfg)
            .unwrap()
            .confirm_with(&confirm)
            .observe_with(|rep| {
                // The reported costs are the confirmed ones (the raw cost plus 1) below the bar
                // of the best cost before this generation, the raw ones above it.
                for (x, &c) in rep.xs.iter().zip(rep.costs) {
                    let raw = BenchFunction::Sphere.eval(x.as_slice());
                    if raw < bar {
                        assert_eq!(c, raw + 1.0);
                        expected.push(raw);
                    } else {
                        assert_eq!(c, raw);
                    }
                }
                bar = rep.best.map_or(f64::INFINITY, |b| b.f);
                Ok(())
            })
            .run()
            .unwrap();
        assert_eq!(r.generations, 20);
        let mut seen: Vec<f64> = confirm.0.lock().unwrap().iter().map(|c| c.1).collect();
        seen.sort_by(f64::total_cmp);
        expected.sort_by(f64::total_cmp);
        assert_eq!(seen, expected);
        assert!(!seen.is_empty());
    }
}
