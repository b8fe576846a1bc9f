//! The serialised form of [`ExecutorState`]: one object whose fields, in this order, are the
//! ones checkpoints have always held. The instance under way, the totals and the restart
//! strategy's state are spread over them as they were when one loop held every strategy: the
//! ledger of none, IPOP and BIPOP after the instance's index, explore-refine's state at the end
//! (each at its starting values under the other strategies). A state read back and written
//! again gives the same bytes, and checkpoints written before a field existed still load.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::state::{ExecutorConfig, ExecutorState};
use crate::cmaes::instances::{Instance, Role, RunSummary};
use crate::cmaes::solver::{Best, CmaEs, Termination};
use crate::cmaes::strategy::{ExploreRefineRun, Ledger, Refinement, StrategyState};

/// The fields of a state, borrowed for writing.
#[derive(Serialize)]
struct Written<'a> {
    config: &'a ExecutorConfig,
    solver: &'a CmaEs,
    run_index: u32,
    small_regime: bool,
    large_popsize: usize,
    large_doublings: u32,
    evals_large: u64,
    evals_small: u64,
    last_large_evals: u64,
    run_budget: Option<u64>,
    rng: &'a ChaCha8Rng,
    evaluations: u64,
    generations: u64,
    best: Option<&'a Best>,
    runs: &'a [RunSummary],
    finished: Option<Termination>,
    role: Role,
    fixed: &'a [(usize, f64)],
    archive: &'a [Best],
    refine_queue: &'a [Best],
    refinement: Option<&'a Refinement>,
    scan: &'a [Vec<f64>],
    starts: &'a [Best],
    first_round: bool,
    round_results: &'a [Best],
    refined_labels: &'a [Vec<i64>],
    drawn: bool,
}

/// The fields of a state, as read (with the defaults of the fields added after the first).
#[derive(Deserialize)]
struct Read {
    config: ExecutorConfig,
    solver: CmaEs,
    run_index: u32,
    small_regime: bool,
    large_popsize: usize,
    large_doublings: u32,
    evals_large: u64,
    evals_small: u64,
    last_large_evals: u64,
    run_budget: Option<u64>,
    rng: ChaCha8Rng,
    evaluations: u64,
    generations: u64,
    best: Option<Best>,
    runs: Vec<RunSummary>,
    finished: Option<Termination>,
    #[serde(default)]
    role: Role,
    #[serde(default)]
    fixed: Vec<(usize, f64)>,
    #[serde(default)]
    archive: Vec<Best>,
    #[serde(default)]
    refine_queue: Vec<Best>,
    #[serde(default)]
    refinement: Option<Refinement>,
    #[serde(default)]
    scan: Vec<Vec<f64>>,
    #[serde(default)]
    starts: Vec<Best>,
    #[serde(default)]
    first_round: bool,
    #[serde(default)]
    round_results: Vec<Best>,
    #[serde(default)]
    refined_labels: Vec<Vec<i64>>,
    #[serde(default)]
    drawn: bool,
}

impl Serialize for ExecutorState {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // The parts of the strategies that are not this run's, at their starting values.
        let unused_ledger = Ledger::new(self.config.solver.resolved_popsize());
        let ledger = self.strategy.ledger().unwrap_or(&unused_ledger);
        let er = self.strategy.explore_refine();
        let inst = &self.instance;
        Written {
            config: &self.config,
            solver: &inst.solver,
            run_index: self.run_index,
            small_regime: ledger.small_regime,
            large_popsize: ledger.large_popsize,
            large_doublings: ledger.large_doublings,
            evals_large: ledger.evals_large,
            evals_small: ledger.evals_small,
            last_large_evals: ledger.last_large_evals,
            run_budget: inst.budget,
            rng: &self.rng,
            evaluations: self.evaluations,
            generations: self.generations,
            best: self.best.as_ref(),
            runs: &self.runs,
            finished: self.finished,
            role: inst.role,
            fixed: &inst.fixed,
            archive: er.map_or(&[], |er| &er.archive),
            refine_queue: er.map_or(&[], |er| &er.refine_queue),
            refinement: er.and_then(|er| er.refinement.as_ref()),
            scan: &inst.scan,
            starts: er.map_or(&[], |er| &er.starts),
            first_round: er.is_some_and(|er| er.first_round),
            round_results: er.map_or(&[], |er| &er.round_results),
            refined_labels: er.map_or(&[], |er| &er.refined_labels),
            drawn: er.is_some_and(|er| er.drawn),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for ExecutorState {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let r = Read::deserialize(deserializer)?;
        let ledger = Ledger {
            small_regime: r.small_regime,
            large_popsize: r.large_popsize,
            large_doublings: r.large_doublings,
            evals_large: r.evals_large,
            evals_small: r.evals_small,
            last_large_evals: r.last_large_evals,
        };
        let run = |params| ExploreRefineRun {
            params,
            archive: r.archive,
            refine_queue: r.refine_queue,
            refinement: r.refinement,
            starts: r.starts,
            first_round: r.first_round,
            round_results: r.round_results,
            refined_labels: r.refined_labels,
            drawn: r.drawn,
        };
        let strategy = StrategyState::restore(
            r.config.restarts,
            r.config.explore_refine.as_ref(),
            ledger,
            run,
        )
        .map_err(serde::de::Error::custom)?;
        Ok(ExecutorState {
            config: r.config,
            instance: Instance {
                solver: r.solver,
                role: r.role,
                fixed: r.fixed,
                scan: r.scan,
                budget: r.run_budget,
            },
            run_index: r.run_index,
            rng: r.rng,
            evaluations: r.evaluations,
            generations: r.generations,
            best: r.best,
            runs: r.runs,
            finished: r.finished,
            strategy,
        })
    }
}

#[cfg(test)]
mod tests {
    use serde::de::{Deserializer, IgnoredAny, MapAccess, Visitor};

    use crate::cmaes::test_runs::{config, interrupted_at, Fun};
    use crate::cmaes::testfns::BenchFunction;
    use crate::cmaes::{
        Discrete, DiscreteMode, ExecutorConfig, ExecutorState, ExploreRefine, Restarts, Schedule,
    };

    /// The fields of a checkpoint's state, in the order every version has written them.
    const FIELDS: [&str; 27] = [
        "config",
        "solver",
        "run_index",
        "small_regime",
        "large_popsize",
        "large_doublings",
        "evals_large",
        "evals_small",
        "last_large_evals",
        "run_budget",
        "rng",
        "evaluations",
        "generations",
        "best",
        "runs",
        "finished",
        "role",
        "fixed",
        "archive",
        "refine_queue",
        "refinement",
        "scan",
        "starts",
        "first_round",
        "round_results",
        "refined_labels",
        "drawn",
    ];

    /// The keys of a JSON object, in their order.
    fn keys(json: &str) -> Vec<String> {
        struct Keys;
        impl<'de> Visitor<'de> for Keys {
            type Value = Vec<String>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Vec<String>, A::Error> {
                let mut out = Vec::new();
                while let Some(k) = map.next_key::<String>()? {
                    map.next_value::<IgnoredAny>()?;
                    out.push(k);
                }
                Ok(out)
            }
        }
        let mut de = serde_json::Deserializer::from_str(json);
        de.deserialize_map(Keys).unwrap()
    }

    /// Explore-refine on a 3-dimensional Rastrigin whose last coordinate is on a grid.
    fn explore_refine() -> ExecutorConfig {
        let mut cfg = config(vec![1.0; 3], 1.0, 3);
        cfg.solver.bounds = Some((vec![-5.0; 3], vec![5.0; 3]));
        cfg.solver.discrete = vec![Discrete::grid(2, -4.0, 1.0, 9)];
        cfg.solver.discrete_mode = DiscreteMode::Margin { alpha: None };
        cfg.stop.max_evaluations = Some(3000);
        cfg.restarts = Restarts::ExploreRefine;
        cfg.explore_refine = Some(ExploreRefine {
            explore_share: 0.2,
            explore_tol: 0.05,
            explore_random: true,
            refine_starts: 2,
            refine_sigma: 0.1,
            refine_tol: 1e-3,
            refine_evals: 300,
            refine_fixed: vec![2],
            scan_groups: vec![vec![2]],
            scan_coarse: None,
            schedule: Schedule::Halving,
            ladder: None,
            draws: None,
        });
        cfg
    }

    /// The configurations of every strategy.
    fn every_strategy() -> Vec<ExecutorConfig> {
        let mut out = Vec::new();
        for restarts in [
            Restarts::None,
            Restarts::Ipop { max_restarts: 3 },
            Restarts::Bipop { max_restarts: 5 },
        ] {
            let mut cfg = config(vec![3.0; 3], 2.0, 5);
            cfg.stop.max_evaluations = Some(4000);
            cfg.stop.target = None;
            cfg.restarts = restarts;
            out.push(cfg);
        }
        out.push(explore_refine());
        out
    }

    #[test]
    fn every_strategy_writes_the_fields_in_their_order_and_reads_back_to_the_same_bytes() {
        let p = Fun(BenchFunction::Rastrigin);
        for cfg in every_strategy() {
            let fresh = crate::cmaes::Executor::new(&p, cfg.clone())
                .unwrap()
                .into_state();
            for cut in [40, 120, 250] {
                let (_, _, state) = interrupted_at(&p, cfg.clone(), cut);
                for s in [&fresh, &state] {
                    let json = serde_json::to_string(s).unwrap();
                    assert_eq!(keys(&json), FIELDS, "{:?}", cfg.restarts);
                    let back: ExecutorState = serde_json::from_str(&json).unwrap();
                    back.check().unwrap();
                    assert_eq!(serde_json::to_string(&back).unwrap(), json);
                }
            }
        }
    }

    #[test]
    fn the_fields_of_the_other_strategies_are_at_their_starting_values() {
        let p = Fun(BenchFunction::Rastrigin);
        let (_, _, state) = interrupted_at(&p, explore_refine(), 250);
        let v = serde_json::to_value(&state).unwrap();
        // λ = 4 + ⌊3 ln 3⌋ = 7: the ledger of a run that never restarted by population size.
        assert!(v["archive"].as_array().is_some_and(|a| !a.is_empty()));
        assert_eq!(
            (
                &v["small_regime"],
                &v["large_popsize"],
                &v["large_doublings"],
                &v["evals_large"],
                &v["evals_small"],
                &v["last_large_evals"]
            ),
            (
                &false.into(),
                &7.into(),
                &0.into(),
                &0.into(),
                &0.into(),
                &0.into()
            )
        );
        let mut cfg = config(vec![3.0; 3], 2.0, 5);
        cfg.restarts = Restarts::Ipop { max_restarts: 3 };
        cfg.stop.target = None;
        let (_, _, state) = interrupted_at(&p, cfg, 250);
        let v = serde_json::to_value(&state).unwrap();
        assert!(v["large_doublings"].as_u64().is_some_and(|d| d > 0));
        for k in [
            "archive",
            "refine_queue",
            "scan",
            "starts",
            "round_results",
            "refined_labels",
        ] {
            assert_eq!(v[k], serde_json::json!([]), "{k}");
        }
        assert!(v["refinement"].is_null());
        assert_eq!(
            (&v["first_round"], &v["drawn"]),
            (&false.into(), &false.into())
        );
    }
}
