//! The CMA-ES on the standard test functions (`fivebar cmaes-bench`): a benchmark's settings
//! and their checks, its runs (one per seed, in parallel, results in seed order) and their
//! summary, for comparison with pycma's figures.

use rayon::prelude::*;
use serde::Serialize;

use super::executor::{Executor, ExecutorConfig};
use super::instances::RunResult;
use super::params::StepSizeDamping;
use super::problem::{CmaesError, Problem, MAX_POPSIZE};
use super::solver::{SolverConfig, StopCriteria, Termination};
use super::strategy::Restarts;
use super::testfns::BenchFunction;
use crate::error::ConfigError;
use crate::stats::median;

/// Largest dimension: C has n² entries and each eigendecomposition costs O(n³).
pub const MAX_DIM: usize = 2000;
/// Largest |x0| and σ0: beyond that, squares of the test functions leave the f64 range.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// A benchmark's settings, as given (the keys of [`BenchSettings::check`]'s errors are these
/// fields' names).
#[derive(Debug, Clone, PartialEq)]
pub struct BenchSettings {
    /// Test function: sphere, ellipsoid, rosenbrock or rastrigin.
    pub function: String,
    /// Dimension n.
    pub dim: usize,
    /// Number of runs; run k uses seed `seed + k`.
    pub runs: usize,
    /// Target cost: a run succeeds when it evaluates a cost ≤ target.
    pub target: f64,
    /// Initial mean x0 = V·1 (default: the function's, [`BenchFunction::default_start`]).
    pub x0: Option<f64>,
    /// Initial step size (default: the function's).
    pub sigma0: Option<f64>,
    /// Restart strategy: none, ipop or bipop (default: ipop for rastrigin, none otherwise).
    pub restarts: Option<String>,
    /// Maximal number of restarts (ipop, bipop).
    pub max_restarts: u32,
    /// Maximal number of evaluations per run, summed over restarts.
    pub max_evals: u64,
    /// Population size λ (default 4 + ⌊3 ln n⌋).
    pub popsize: Option<usize>,
    /// Step-size damping: tutorial or pycma.
    pub damping: String,
    /// First seed.
    pub seed: u64,
}

/// A checked benchmark.
#[derive(Debug, Clone)]
pub struct Bench {
    /// The test function.
    pub function: BenchFunction,
    /// Dimension.
    pub dim: usize,
    /// Runs.
    pub runs: usize,
    /// First seed.
    pub seed: u64,
    /// Every run's configuration (its seed set per run).
    pub config: ExecutorConfig,
}

impl BenchSettings {
    /// Check the settings; the error names the offending field.
    pub fn check(&self) -> Result<Bench, ConfigError> {
        let bad = |key, value: String, problem: String| Err(ConfigError::new(key, value, problem));
        let function: BenchFunction = self
            .function
            .parse()
            .map_err(|e: String| ConfigError::new("function", "", format!(": {e}")))?;
        if !(1..=MAX_DIM).contains(&self.dim) {
            return bad(
                "dim",
                String::new(),
                format!("must be between 1 and {MAX_DIM}, got {}", self.dim),
            );
        }
        if function == BenchFunction::Rosenbrock && self.dim < 2 {
            return bad(
                "dim",
                String::new(),
                "must be at least 2 for rosenbrock".into(),
            );
        }
        if self.runs == 0 {
            return bad("runs", String::new(), "must be at least 1, got 0".into());
        }
        if !self.target.is_finite() {
            return bad(
                "target",
                String::new(),
                format!("must be finite, got {}", self.target),
            );
        }
        let (x0_default, sigma_default) = function.default_start();
        let x0 = self.x0.unwrap_or(x0_default);
        if !x0.is_finite() || x0.abs() > MAX_MAGNITUDE {
            return bad(
                "x0",
                String::new(),
                format!("must be finite and at most {MAX_MAGNITUDE:e} in magnitude, got {x0}"),
            );
        }
        let sigma0 = self.sigma0.unwrap_or(sigma_default);
        if !(sigma0 > 0.0 && sigma0 <= MAX_MAGNITUDE) {
            return bad(
                "sigma0",
                String::new(),
                format!("must be positive and at most {MAX_MAGNITUDE:e}, got {sigma0}"),
            );
        }
        if let Some(p) = self.popsize {
            if !(2..=MAX_POPSIZE).contains(&p) {
                return bad(
                    "popsize",
                    String::new(),
                    format!("must be between 2 and {MAX_POPSIZE}, got {p}"),
                );
            }
        }
        if self.max_evals == 0 {
            return bad(
                "max_evals",
                String::new(),
                "must be at least 1, got 0".into(),
            );
        }
        let default_restarts = if function == BenchFunction::Rastrigin {
            "ipop"
        } else {
            "none"
        };
        let restarts = match self.restarts.as_deref().unwrap_or(default_restarts) {
            "none" => Restarts::None,
            "ipop" => Restarts::Ipop {
                max_restarts: self.max_restarts,
            },
            "bipop" => Restarts::Bipop {
                max_restarts: self.max_restarts,
            },
            other => {
                return bad(
                    "restarts",
                    String::new(),
                    format!(": unknown strategy '{other}' (expected none, ipop or bipop)"),
                )
            }
        };
        let damping: StepSizeDamping = self
            .damping
            .parse()
            .map_err(|e: String| ConfigError::new("damping", "", format!(": {e}")))?;
        let mut solver = SolverConfig::new(vec![x0; self.dim], sigma0, self.seed);
        solver.popsize = self.popsize;
        solver.damping = damping;
        Ok(Bench {
            function,
            dim: self.dim,
            runs: self.runs,
            seed: self.seed,
            config: ExecutorConfig {
                solver,
                stop: StopCriteria {
                    target: Some(self.target),
                    max_evaluations: Some(self.max_evals),
                    ..StopCriteria::default()
                },
                restarts,
                explore_refine: None,
            },
        })
    }
}

struct Function(BenchFunction);

impl Problem for Function {
    type Info = ();
    fn evaluate(&self, x: &[f64], _generation: u64) -> (f64, ()) {
        (self.0.eval(x), ())
    }
}

/// The summary of a benchmark (its JSON form).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub function: String,
    pub dim: usize,
    pub runs: usize,
    /// Median evaluations over the successful runs (None if none succeeded).
    pub median_evaluations: Option<f64>,
    pub successes: usize,
    pub median_best: f64,
}

/// The runs of a benchmark and their summary.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// One result per seed, in seed order.
    pub results: Vec<RunResult>,
    /// The best value of each run.
    pub bests: Vec<f64>,
    /// The summary.
    pub summary: Summary,
}

/// Run the benchmark: its seeds in parallel (in the current rayon pool), results in seed order.
pub fn run(bench: &Bench) -> Result<Outcome, CmaesError> {
    let problem = Function(bench.function);
    let results: Vec<RunResult> = (0..bench.runs as u64)
        .into_par_iter()
        .map(|k| {
            let mut cfg = bench.config.clone();
            cfg.solver.seed = bench.seed + k;
            Executor::new(&problem, cfg)?.run()
        })
        .collect::<Result<_, _>>()?;
    let success: Vec<f64> = results
        .iter()
        .filter(|r| r.termination == Termination::TargetReached)
        .map(|r| r.evaluations as f64)
        .collect();
    let bests: Vec<f64> = results
        .iter()
        .map(|r| r.best.as_ref().map_or(f64::INFINITY, |b| b.f))
        .collect();
    let summary = Summary {
        function: bench.function.name().to_string(),
        dim: bench.dim,
        runs: bench.runs,
        median_evaluations: median(&success),
        successes: success.len(),
        median_best: median(&bests).unwrap_or(f64::INFINITY),
    };
    Ok(Outcome {
        results,
        bests,
        summary,
    })
}

/// The runs and their summary in words, as `fivebar cmaes-bench` prints them.
pub fn text(bench: &Bench, results: &[RunResult], bests: &[f64], summary: &Summary) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "{} dim {}: {} runs (seeds {}..{}), restarts {:?}\n",
        summary.function,
        summary.dim,
        summary.runs,
        bench.seed,
        bench.seed + bench.runs as u64 - 1,
        bench.config.restarts
    );
    for (k, r) in results.iter().enumerate() {
        let _ = writeln!(
            s,
            "  seed {:>4}: {:>8} evaluations, best {:.3e}, {} run(s), {}",
            bench.seed + k as u64,
            r.evaluations,
            bests[k],
            r.runs.len(),
            r.termination
        );
        if r.runs.len() > 1 {
            let parts: Vec<String> = r
                .runs
                .iter()
                .map(|s| {
                    format!(
                        "λ={} {} evals {:.3e} ({})",
                        s.popsize,
                        s.evaluations,
                        s.best_f.unwrap_or(f64::INFINITY),
                        s.termination
                    )
                })
                .collect();
            let _ = writeln!(s, "             {}", parts.join(", "));
        }
    }
    let _ = match summary.median_evaluations {
        Some(m) => writeln!(s, "median evaluations to target: {m}"),
        None => writeln!(s, "median evaluations to target: none reached the target"),
    };
    let _ = writeln!(s, "successes: {}/{}", summary.successes, summary.runs);
    let _ = writeln!(s, "median best value: {:.3e}", summary.median_best);
    s
}
