//! The starts of the refinement and their queue: the points from elsewhere, the best explore
//! results when the exploration ends, the results a ladder's rungs propose, and the next start
//! taken from the queue.

use super::settings::Schedule;
use super::state_machine::ExploreRefineRun;
use crate::cmaes::instances::{Next, Role, RunSummary};
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::Best;
use crate::cmaes::strategy::restart_strategy::Context;

impl ExploreRefineRun {
    /// Add points known from elsewhere (with their costs on this problem, in a space of
    /// dimension `n`) as starts; only while the exploration lasts (`role`, `runs`: the current
    /// instance's role and the finished instances).
    pub(crate) fn add_starts(
        &mut self,
        n: usize,
        role: Role,
        runs: &[RunSummary],
        starts: Vec<Best>,
    ) -> Result<(), CmaesError> {
        if role != Role::Explore || runs.iter().any(|r| r.role != Role::Explore) {
            return Err(CmaesError::Config(
                "starts can only be added while the exploration lasts".into(),
            ));
        }
        if let Some(b) = starts.iter().find(|b| b.x.len() != n || !b.f.is_finite()) {
            return Err(CmaesError::Config(format!(
                "a start of dimension {} with cost {} (the problem has dimension {n})",
                b.x.len(),
                b.f
            )));
        }
        self.starts.extend(starts);
        Ok(())
    }

    /// The end of the exploration: the best explore results of distinct labels, and the starts
    /// from elsewhere with them, ranked together (a stable sort: the explore results first
    /// among equal costs), one per label, are queued; the first is refined.
    pub(super) fn end_exploration(&mut self, cx: &mut Context<'_>) -> Result<Next, CmaesError> {
        let mut archive = self.archive.clone();
        let mut from_elsewhere = std::mem::take(&mut self.starts);
        archive.sort_by(|a, b| a.f.total_cmp(&b.f));
        let mut starts = self.distinct(cx, archive);
        starts.truncate(self.params.refine_starts.max(1));
        starts.append(&mut from_elsewhere);
        starts.sort_by(|a, b| a.f.total_cmp(&b.f));
        self.refine_queue = self.distinct(cx, starts);
        self.first_round = self.params.schedule == Schedule::Halving;
        self.next_start(cx)
    }

    /// The next queued refinement, or an explore instance when none is left.
    pub(super) fn next_start(&mut self, cx: &mut Context<'_>) -> Result<Next, CmaesError> {
        self.close_first_round(cx);
        if self.refine_queue.is_empty() {
            return self.begin_explore(cx);
        }
        let b = self.refine_queue.remove(0);
        self.begin_refinement(cx, b)
    }

    /// Queue `p`, a rung's result that did not beat the incumbent `incumbent`, as a start of
    /// its own (its free coordinates are re-tuned for another level), ranked by its cost:
    /// unless it has the incumbent's label, or the label of a refinement begun after the first
    /// round, or a queued start of its label is at least as good (which it replaces
    /// otherwise). Without labels every proposal is a start of its own.
    pub(super) fn propose(&mut self, cx: &Context<'_>, incumbent: &Best, p: Best) {
        let label = cx.label(&p.x);
        let same = |x: &[f64]| label.is_some() && cx.label(x) == label;
        let taken = same(&incumbent.x)
            || label
                .as_ref()
                .is_some_and(|l| self.refined_labels.contains(l))
            || self.refine_queue.iter().any(|q| q.f <= p.f && same(&q.x));
        if !taken {
            self.refine_queue.retain(|q| !same(&q.x));
            let at = self.refine_queue.partition_point(|q| q.f <= p.f);
            self.refine_queue.insert(at, p);
        }
    }
}
