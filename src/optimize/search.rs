//! `optimize` on the run layer: how [`crate::run::Claimed`] starts, resumes and reports a run
//! ([`crate::run::Search`]). On top of the search's files: it names the checkpoint, the loop and
//! the outcome.

use super::checkpoint::{Checkpoint, Optimize};
use super::config::OptimizeConfig;
use super::outcome::Outcome;
use super::run;

impl crate::run::Search for Optimize {
    type Outcome = Outcome;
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
    fn start(
        config: &OptimizeConfig,
        dir: &std::path::Path,
        opts: &crate::run::RunOptions,
    ) -> Result<Self::Outcome, crate::run::SearchError> {
        run::start(config, dir, opts)
    }
    fn resume(
        config: &OptimizeConfig,
        checkpoint: Checkpoint,
        dir: &std::path::Path,
        opts: &crate::run::RunOptions,
    ) -> Result<Self::Outcome, crate::run::SearchError> {
        run::resume(config, checkpoint, dir, opts)
    }
    fn report(o: &Self::Outcome) -> String {
        o.report()
    }
    fn interrupted(o: &Self::Outcome) -> Option<u64> {
        (o.termination == crate::cmaes::Termination::Interrupted).then_some(o.generations)
    }
}
