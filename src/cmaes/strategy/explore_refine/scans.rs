//! The scans that open a refinement cycle: for each group of discrete coordinates in turn,
//! every combination of their levels around the incumbent in one generation, or coarse to fine
//! (every `stride`-th level of the group's last coordinate, then the levels near the best of
//! those).

use super::grid::{coarse_levels, coarse_size, discrete_of, scan_size};
use super::settings::{CoarseScan, ExploreRefine};
use super::state_machine::ExploreRefineRun;
use crate::cmaes::instances::Next;
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::SolverConfig;
use crate::cmaes::strategy::restart_strategy::{Context, Ended};

impl ExploreRefineRun {
    /// The step after a scan: its best point becomes the incumbent if it is better; then the
    /// fine stage of a coarse scan (if it has points and they fit in the budget), the next
    /// group's scan (if it fits), or the cycle's ladder.
    pub(super) fn after_scan(
        &mut self,
        cx: &mut Context<'_>,
        ended: Ended<'_>,
    ) -> Result<Next, CmaesError> {
        let er = &self.params;
        let Some(r) = self.refinement.as_mut() else {
            return Err(CmaesError::Config(
                "a refinement step without its state".into(),
            ));
        };
        if let Some(b) = ended.best {
            if b.f < r.incumbent.f {
                r.incumbent = b;
            }
        }
        if let (Some(c), false) = (er.scan_coarse, r.fine) {
            let scan = &ended.instance.scan;
            let fine = fine_points(cx.solver, er, r.group, c, scan, ended.scan_costs);
            if !fine.is_empty() && fine.len() as u64 <= cx.budget_left() {
                r.fine = true;
                return Ok(Next::Scan(fine));
            }
        }
        r.fine = false;
        let next = r.group + 1;
        if next < er.scan_groups.len() && self.scan_fits(cx, next) {
            if let Some(r) = self.refinement.as_mut() {
                r.group = next;
            }
            return self.begin_scan(cx);
        }
        self.begin_ladder(cx)
    }

    /// Whether the scan of group `g` fits in what is left of the budget (a scan cut short
    /// would favour the first levels; the local CMA-ES runs instead).
    pub(super) fn scan_fits(&self, cx: &Context<'_>, g: usize) -> bool {
        let group = &self.params.scan_groups[g];
        let size = match self.params.scan_coarse {
            Some(c) => coarse_size(cx.solver, group, c.stride),
            None => scan_size(cx.solver, group),
        };
        size.is_some_and(|size| size as u64 <= cx.budget_left())
    }

    /// The scan of the current group around the incumbent: every combination of the group's
    /// levels (of a coarse scan's last coordinate, every `stride`-th), the first coordinate's
    /// levels varying slowest.
    pub(super) fn begin_scan(&self, cx: &Context<'_>) -> Result<Next, CmaesError> {
        let er = &self.params;
        let Some(r) = &self.refinement else {
            return Err(CmaesError::Config("a scan outside a refinement".into()));
        };
        let group = &er.scan_groups[r.group];
        let mut points = vec![r.incumbent.x.clone()];
        for (k, &i) in group.iter().enumerate() {
            let d = discrete_of(cx.solver, i).ok_or_else(|| {
                CmaesError::Config(format!("scan coordinate {i} is not discrete"))
            })?;
            let levels: Vec<f64> = match er.scan_coarse {
                Some(c) if k + 1 == group.len() => coarse_levels(d.levels.len(), c.stride)
                    .map(|j| d.levels[j])
                    .collect(),
                _ => d.levels.clone(),
            };
            points = points
                .into_iter()
                .flat_map(|p| {
                    levels.iter().map(move |&v| {
                        let mut q = p.clone();
                        q[i] = v;
                        q
                    })
                })
                .collect();
        }
        Ok(Next::Scan(points))
    }
}

/// The fine stage of a coarse-to-fine scan of group `g` after its coarse stage (`coarse`, with
/// `costs`): around each of the `keep` best finite coarse points (the earlier first among
/// equal costs), the group's last coordinate at its levels within `stride − 1` that the coarse
/// stage did not evaluate, the other coordinates held; each point once, in that order.
fn fine_points(
    config: &SolverConfig,
    er: &ExploreRefine,
    g: usize,
    c: CoarseScan,
    coarse: &[Vec<f64>],
    costs: &[f64],
) -> Vec<Vec<f64>> {
    let Some(&last) = er.scan_groups[g].last() else {
        return Vec::new();
    };
    let Some(d) = discrete_of(config, last) else {
        return Vec::new();
    };
    let mut ranked: Vec<usize> = (0..coarse.len().min(costs.len()))
        .filter(|&k| costs[k].is_finite())
        .collect();
    ranked.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
    let n = d.levels.len();
    let on_grid: Vec<usize> = coarse_levels(n, c.stride).collect();
    let mut out: Vec<Vec<f64>> = Vec::new();
    for &k in ranked.iter().take(c.keep) {
        let p = &coarse[k];
        let Some(j) = d.levels.iter().position(|&v| v == p[last]) else {
            continue;
        };
        let lo = j.saturating_sub(c.stride - 1);
        let hi = (j + c.stride - 1).min(n - 1);
        for jj in (lo..=hi).filter(|jj| !on_grid.contains(jj)) {
            let mut q = p.clone();
            q[last] = d.levels[jj];
            if !out.contains(&q) {
                out.push(q);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{explore_refine_config, Categorical};
    use crate::cmaes::test_runs::trace;
    use crate::cmaes::{Role, RunSummary};

    #[test]
    fn explore_refine_scans_every_combination_and_finds_the_categorical_optimum() {
        let (gens, result) = trace(&Categorical, explore_refine_config(3, 6000), 2);
        // The optimum: table cell (1, 3) = −1 with the sphere at 0.4 (cost −1).
        let best = result.best.clone().unwrap();
        assert!((best.f + 1.0).abs() < 1e-6, "{best:?}");
        assert!((best.x[3] - 0.25).abs() < 1e-12 && (best.x[4] - 0.75).abs() < 1e-12);
        for v in &best.x[..3] {
            assert!((v - 0.4).abs() < 1e-3, "{best:?}");
        }
        // Explore instances first, then scans of all 25 combinations and local instances with
        // both discrete coordinates held.
        let roles: Vec<Role> = result.runs.iter().map(|r| r.role).collect();
        assert_eq!(roles[0], Role::Explore);
        let scans: Vec<&RunSummary> = result
            .runs
            .iter()
            .filter(|r| r.role == Role::Scan)
            .collect();
        assert!(!scans.is_empty());
        assert!(scans.iter().all(|r| r.popsize == 25 && r.evaluations == 25));
        let local = result.runs.iter().find(|r| r.role == Role::Refine).unwrap();
        assert_eq!(
            local.fixed.iter().map(|f| f.0).collect::<Vec<_>>(),
            vec![3, 4]
        );
        assert_eq!(
            result.evaluations, 6000,
            "the last generation is cut to the budget"
        );
        assert_eq!(gens.len() as u64, result.generations);
    }
}
