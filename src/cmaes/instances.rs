//! The instances of a run: the one under way ([`Instance`]), the one a restart strategy starts
//! next ([`Next`]), what is recorded of each once it ends ([`RunSummary`], with its [`Role`]
//! and [`Step`]), and the result of the whole run ([`RunResult`]). Below both the executor and
//! the strategies, which share these types.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::solver::{Best, CmaEs, Termination};

/// What an instance is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Role {
    /// The first run or a restart of none/IPOP/BIPOP (runs written before roles existed).
    #[default]
    Restart,
    /// An exploration instance of [`crate::cmaes::Restarts::ExploreRefine`].
    Explore,
    /// A refinement instance of [`crate::cmaes::Restarts::ExploreRefine`].
    Refine,
    /// A scan of one group of discrete coordinates
    /// ([`crate::cmaes::ExploreRefine::scan_groups`]): a single generation of every combination
    /// of their levels.
    Scan,
    /// Another search run by the caller before this one, whose best points were added as
    /// starts ([`crate::cmaes::ExecutorState::add_starts`]); the executor never runs one itself.
    Front,
}

/// Which local CMA-ES of a refinement ([`Role::Refine`]) an instance was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Step {
    /// A cycle's own local CMA-ES from its incumbent (and every instance of another role).
    #[default]
    Local,
    /// A rung of a ladder ([`crate::cmaes::Ladder`]).
    Rung,
    /// A draw ([`crate::cmaes::Draws`]).
    Draw,
}

/// Summary of one CMA-ES instance (the first run or a restart).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Population size λ.
    pub popsize: usize,
    /// Initial step size.
    pub sigma0: f64,
    /// Whether this was a BIPOP small-population run.
    pub small_regime: bool,
    /// Generations of this instance.
    pub generations: u64,
    /// Evaluations of this instance.
    pub evaluations: u64,
    /// Best finite cost of this instance.
    pub best_f: Option<f64>,
    /// Why it stopped.
    pub termination: Termination,
    /// What it was for.
    #[serde(default)]
    pub role: Role,
    /// The coordinates it held fixed, with their values.
    #[serde(default)]
    pub fixed: Vec<(usize, f64)>,
    /// Which local CMA-ES of a refinement it was (absent in runs written before it existed:
    /// a cycle's own).
    #[serde(default)]
    pub step: Step,
}

/// Result of an optimisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Why it ended.
    pub termination: Termination,
    /// Best point over all instances (None if no cost was finite).
    pub best: Option<Best>,
    /// Total evaluations.
    pub evaluations: u64,
    /// Total generations.
    pub generations: u64,
    /// Summaries of all instances (the last one included).
    pub runs: Vec<RunSummary>,
}

/// The instance under way: a CMA-ES instance over the coordinates it does not hold fixed, or a
/// scan (one generation of given points, without a solver).
#[derive(Debug, Clone)]
pub(crate) struct Instance {
    /// The CMA-ES instance (while a scan runs: the last one, untouched).
    pub(crate) solver: CmaEs,
    /// What it is for.
    pub(crate) role: Role,
    /// The coordinates it holds fixed (index in x, value), ascending: its solver searches the
    /// others.
    pub(crate) fixed: Vec<(usize, f64)>,
    /// The points of a scan (when the role is [`Role::Scan`]).
    pub(crate) scan: Vec<Vec<f64>>,
    /// Its evaluation allowance, if it has one ([`Termination::RunBudget`]).
    pub(crate) budget: Option<u64>,
}

/// The instance a restart strategy starts after one ended.
#[derive(Debug)]
pub(crate) enum Next {
    /// A CMA-ES instance: its solver (over the coordinates not in `fixed`), what it is for, the
    /// coordinates it holds fixed (ascending) and its evaluation allowance.
    Solver {
        solver: Box<CmaEs>,
        role: Role,
        fixed: Vec<(usize, f64)>,
        budget: Option<u64>,
    },
    /// A scan: one generation of these points (the last solver is kept, untouched).
    Scan(Vec<Vec<f64>>),
}

impl Instance {
    /// A CMA-ES instance of the whole space, without an allowance.
    pub(crate) fn first(solver: CmaEs, role: Role) -> Self {
        Instance {
            solver,
            role,
            fixed: Vec::new(),
            scan: Vec::new(),
            budget: None,
        }
    }

    /// Whether this instance is a scan.
    pub(crate) fn scanning(&self) -> bool {
        self.role == Role::Scan
    }

    /// Start `next` in place of this instance.
    pub(crate) fn begin(&mut self, next: Next) {
        match next {
            Next::Solver {
                solver,
                role,
                fixed,
                budget,
            } => {
                self.solver = *solver;
                self.role = role;
                self.fixed = fixed;
                self.scan.clear();
                self.budget = budget;
            }
            Next::Scan(points) => {
                self.scan = points;
                self.role = Role::Scan;
                self.fixed.clear();
                self.budget = None;
            }
        }
    }

    /// The point of the whole space for a point `y` of the solver: the fixed coordinates
    /// inserted.
    pub(crate) fn expand(&self, y: &[f64]) -> DVector<f64> {
        let n = y.len() + self.fixed.len();
        let mut out = Vec::with_capacity(n);
        let (mut k, mut f) = (0, 0);
        for i in 0..n {
            if f < self.fixed.len() && self.fixed[f].0 == i {
                out.push(self.fixed[f].1);
                f += 1;
            } else {
                out.push(y[k]);
                k += 1;
            }
        }
        DVector::from_vec(out)
    }

    /// The points of the next generation, in the whole space: the scan's, or a population
    /// asked from the solver.
    pub(crate) fn points(&mut self) -> Vec<DVector<f64>> {
        if self.scanning() {
            return self
                .scan
                .iter()
                .map(|x| DVector::from_column_slice(x))
                .collect();
        }
        let asked = self.solver.ask();
        if self.fixed.is_empty() {
            asked
        } else {
            asked.iter().map(|y| self.expand(y.as_slice())).collect()
        }
    }

    /// The best point of this instance so far, in the whole space: for a scan the first
    /// lowest finite cost of its one generation (`xs`, `costs`), otherwise the solver's.
    pub(crate) fn best(&self, xs: &[DVector<f64>], costs: &[f64]) -> Option<Best> {
        if self.scanning() {
            return costs
                .iter()
                .enumerate()
                .filter(|(_, f)| f.is_finite())
                .min_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, &f)| Best {
                    x: xs[i].iter().copied().collect(),
                    f,
                });
        }
        self.solver.best().map(|b| Best {
            x: self.expand(&b.x).iter().copied().collect(),
            f: b.f,
        })
    }

    /// Its summary, as it ends with `termination` and best cost `best_f`; `small_regime` and
    /// `step` are its strategy's labels.
    pub(crate) fn summary(
        &self,
        termination: Termination,
        best_f: Option<f64>,
        small_regime: bool,
        step: Step,
    ) -> RunSummary {
        let s = &self.solver;
        // A scan is one generation of its points, without a solver.
        let (popsize, sigma0, generations, evaluations) = if self.scanning() {
            (self.scan.len(), 0.0, 1, self.scan.len() as u64)
        } else {
            (s.popsize(), s.sigma0(), s.generation(), s.evaluations())
        };
        RunSummary {
            popsize,
            sigma0,
            small_regime,
            generations,
            evaluations,
            best_f,
            termination,
            role: self.role,
            fixed: self.fixed.clone(),
            step,
        }
    }
}
