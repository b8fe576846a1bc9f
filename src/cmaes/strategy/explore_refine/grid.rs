//! The grids of the discrete coordinates as the scans see them: which coordinate is discrete,
//! the levels of a coarse scan, and how many points a scan has.

use crate::cmaes::margin::Discrete;
use crate::cmaes::solver::SolverConfig;

/// The discrete coordinate `i` of `config`, if it is one.
pub(super) fn discrete_of(config: &SolverConfig, i: usize) -> Option<&Discrete> {
    config.discrete.iter().find(|d| d.index == i)
}

/// The level indices of a coarse scan of `n` levels: every `stride`-th, and the last.
pub(super) fn coarse_levels(n: usize, stride: usize) -> impl Iterator<Item = usize> {
    (0..n)
        .step_by(stride.max(1))
        .chain((n > 0 && (n - 1) % stride.max(1) != 0).then_some(n - 1))
}

/// The number of points of the coarse stage of a scan of `group`; `None` if one of its
/// coordinates is not discrete.
pub(super) fn coarse_size(config: &SolverConfig, group: &[usize], stride: usize) -> Option<usize> {
    let (&last, rest) = group.split_last()?;
    let n = discrete_of(config, last)?.levels.len();
    scan_size(config, rest).map(|m| m.saturating_mul(coarse_levels(n, stride).count()))
}

/// The number of points of a scan of `group` (every combination of its coordinates' levels);
/// `None` if one of them is not discrete.
pub(super) fn scan_size(config: &SolverConfig, group: &[usize]) -> Option<usize> {
    group.iter().try_fold(1usize, |n, &i| {
        discrete_of(config, i).map(|d| n.saturating_mul(d.levels.len()))
    })
}
