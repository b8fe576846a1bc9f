//! `front` on the run layer: how [`crate::run::Claimed`] starts, resumes and reports a run
//! ([`crate::run::Search`]). On top of the search's files: it names the checkpoint, the loop and
//! the outcome.

use std::path::Path;

use super::checkpoint::{Checkpoint, Front};
use super::config::FrontConfig;
use super::outcome::Outcome;
use super::run;

impl crate::run::Search for Front {
    type Outcome = Outcome;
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
    fn start(
        config: &FrontConfig,
        dir: &Path,
        opts: &crate::run::RunOptions,
    ) -> Result<Self::Outcome, crate::run::SearchError> {
        run::start(config, dir, opts)
    }
    fn resume(
        config: &FrontConfig,
        checkpoint: Checkpoint,
        dir: &Path,
        opts: &crate::run::RunOptions,
    ) -> Result<Self::Outcome, crate::run::SearchError> {
        run::resume(config, checkpoint, dir, opts)
    }
    fn report(o: &Self::Outcome) -> String {
        o.report()
    }
    fn interrupted(o: &Self::Outcome) -> Option<u64> {
        o.interrupted.then_some(o.generations)
    }
}
