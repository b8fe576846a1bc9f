//! The halving schedule ([`super::Schedule::Halving`]): its first round gives every start one
//! cycle, its results are then refined to the end, best first, one per label.

use super::settings::Schedule;
use super::state_machine::ExploreRefineRun;
use crate::cmaes::solver::Best;
use crate::cmaes::strategy::restart_strategy::Context;

impl ExploreRefineRun {
    /// `starts` (best first) without the ones whose label an earlier one has, under
    /// [`Schedule::Halving`] (in turn, as before it existed: all of them).
    pub(super) fn distinct(&self, cx: &Context<'_>, starts: Vec<Best>) -> Vec<Best> {
        if self.params.schedule != Schedule::Halving {
            return starts;
        }
        let mut seen: Vec<Vec<i64>> = Vec::new();
        starts
            .into_iter()
            .filter(|b| match cx.label(&b.x) {
                Some(k) if seen.contains(&k) => false,
                Some(k) => {
                    seen.push(k);
                    true
                }
                None => true,
            })
            .collect()
    }

    /// When the halving schedule's first round has looked at every start, queue its results,
    /// best first and one per label, to be refined to the end.
    pub(super) fn close_first_round(&mut self, cx: &Context<'_>) {
        if self.refine_queue.is_empty() && self.first_round {
            self.first_round = false;
            let mut results = std::mem::take(&mut self.round_results);
            results.sort_by(|a, b| a.f.total_cmp(&b.f));
            self.refine_queue = self.distinct(cx, results);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;

    use super::super::fixtures::{halving_config, points_of, ByLevel, Categorical};
    use crate::cmaes::{Best, Executor, ExecutorState, Problem, Role, Termination};

    #[test]
    fn coarse_scans_look_closer_and_halving_gives_every_start_one_cycle_first() {
        // The optimum's level of coordinate 4 (3 of 0..4) is off the coarse grid (0, 2, 4):
        // only the fine stage can reach it.
        let far_x = vec![0.41, 0.42, 0.43, 0.25, 0.0];
        let far = Best {
            f: Categorical.evaluate(&far_x, 0).0,
            x: far_x.clone(),
        };
        let mut state = Executor::new(&Categorical, halving_config(3, 6000))
            .unwrap()
            .into_state();
        state.add_starts(vec![far.clone()]).unwrap();
        let (gens, result) = points_of(state);
        let best = result.best.clone().unwrap();
        assert!((best.f + 1.0).abs() < 1e-6, "{best:?}");
        assert_eq!(best.x[4], 0.75);

        // Coarse scans: every level of coordinate 3 with coordinate 4 at 0, 0.5, 1; each followed
        // by a fine scan of coordinate 4's levels next to the 3 best, each point once.
        let scans: Vec<usize> = (0..result.runs.len())
            .filter(|&k| result.runs[k].role == Role::Scan)
            .collect();
        assert!(scans.len() >= 8, "{:?}", result.runs);
        for pair in scans.chunks(2) {
            let (coarse, fine) = (&result.runs[pair[0]], &result.runs[pair[1]]);
            assert_eq!(coarse.popsize, 15);
            assert!((1..=6).contains(&fine.popsize), "{fine:?}");
        }
        let coarse_points: Vec<&Vec<Vec<f64>>> = gens
            .iter()
            .filter(|g| g.0.len() == 15)
            .map(|g| &g.0)
            .collect();
        for pts in &coarse_points {
            assert!(pts.iter().all(|p| [0.0, 0.5, 1.0].contains(&p[4])));
        }
        for g in gens.iter().filter(|g| (1..=6).contains(&g.0.len())) {
            let pts = &g.0;
            assert!(pts.iter().all(|p| [0.25, 0.75].contains(&p[4])), "{pts:?}");
            for (i, p) in pts.iter().enumerate() {
                assert!(!pts[..i].contains(p), "a fine point twice");
            }
        }
        // Halving: the first round scans around each of the three starts (the two best explore
        // results and the one from elsewhere) once, before any start gets a second cycle.
        let continuous = |pts: &Vec<Vec<f64>>| pts[0][..3].to_vec();
        let first_round: Vec<Vec<f64>> = coarse_points
            .iter()
            .take(3)
            .map(|p| continuous(p))
            .collect();
        assert!(
            first_round.contains(&far_x[..3].to_vec()),
            "{first_round:?}"
        );
        for (i, c) in first_round.iter().enumerate() {
            assert!(
                !first_round[..i].contains(c),
                "a start refined twice in round one"
            );
        }
    }

    #[test]
    fn starts_of_one_label_are_refined_once_and_halving_resumes_bit_for_bit() {
        let cfg = halving_config(5, 5000);
        let start = |x2: f64, x3: f64| {
            let x = vec![0.5, 0.5, x2, x3, 0.0];
            Best {
                f: Categorical.evaluate(&x, 0).0,
                x,
            }
        };
        // Three starts from elsewhere, two of one label (level 2 of coordinate 3, where none of
        // this seed's explore results lies), the one with x2 = 0.55 the better of those.
        let (better, worse) = (start(0.55, 0.5), start(0.6, 0.52));
        assert!(better.f < worse.f);
        let starts = vec![worse.clone(), better.clone(), start(0.7, 0.0)];
        let fresh = || {
            let mut s = Executor::new(&Categorical, cfg.clone())
                .unwrap()
                .into_state();
            s.add_starts(starts.clone()).unwrap();
            s
        };
        let run = |state: ExecutorState, cut: Option<u64>| {
            let stop = Arc::new(AtomicBool::new(false));
            let flag = stop.clone();
            let mut gens: Vec<(usize, Vec<f64>, Vec<u64>)> = Vec::new();
            let mut ex = Executor::resume(&Categorical, state)
                .label_with(ByLevel)
                .observe_with(|r| {
                    let costs = r.costs.iter().map(|c| c.to_bits()).collect();
                    gens.push((r.xs.len(), r.xs[0].iter().copied().collect(), costs));
                    if Some(r.generation) == cut {
                        flag.store(true, Ordering::SeqCst);
                    }
                    Ok(())
                })
                .stop_flag(stop);
            let result = ex.run().unwrap();
            let state = ex.into_state();
            (gens, result, state)
        };
        let (whole, result, _) = run(fresh(), None);
        // The coarse scans around a start hold its continuous coordinates: the better start of
        // level 2 is scanned, the worse never.
        let scanned: Vec<Vec<f64>> = whole
            .iter()
            .filter(|g| g.0 == 15)
            .map(|g| g.1[..3].to_vec())
            .collect();
        assert!(scanned.contains(&better.x[..3].to_vec()), "{scanned:?}");
        assert!(!scanned.contains(&worse.x[..3].to_vec()), "{scanned:?}");
        // Interrupted in the first round (after the third coarse scan), resumed through a
        // serialised checkpoint: the same generations and result.
        let cut = whole
            .iter()
            .enumerate()
            .filter(|(_, g)| g.0 == 15)
            .map(|(k, _)| k as u64 + 1)
            .nth(2)
            .unwrap()
            + 1;
        let (mut before, stopped, state) = run(fresh(), Some(cut));
        assert_eq!(stopped.termination, Termination::Interrupted);
        let state: ExecutorState =
            serde_json::from_str(&serde_json::to_string(&state).unwrap()).unwrap();
        state.check().unwrap();
        // Starts are only taken while the exploration lasts.
        assert!(state.clone().add_starts(vec![start(0.5, 0.5)]).is_err());
        let (after, resumed, _) = run(state, None);
        before.extend(after);
        assert_eq!(before, whole);
        assert_eq!(resumed, result);
    }
}
