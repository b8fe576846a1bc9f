//! The outcome of one evaluation, feasible or not, and constrained domination.
//!
//! Constrained domination (Deb et al. 2002, §IV-A, "constrained-domination"): a feasible
//! candidate beats every infeasible one; of two infeasible candidates the one with the smaller
//! violation wins; two feasible candidates compare by Pareto dominance (minimisation).

use serde::{Deserialize, Serialize};

use super::error::MooError;
use super::pareto::{dominates, non_dominated_sort_by};

/// The result of evaluating one candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Fitness {
    /// A feasible candidate and its objective vector (every objective minimised).
    Feasible(Vec<f64>),
    /// An infeasible candidate (e.g. no jump) and by how much it misses feasibility; ≥ 0,
    /// smaller is better. A constant violation is allowed (all infeasible candidates then tie).
    Infeasible {
        /// Constraint violation, ≥ 0.
        violation: f64,
    },
}

/// The violation given to a candidate whose objectives are not finite (NaN or ±∞): worse than
/// any violation a problem reports (a finite value, so that the state serialises to JSON).
pub const NON_FINITE_VIOLATION: f64 = f64::MAX;

impl Fitness {
    /// Whether the candidate is feasible.
    pub fn is_feasible(&self) -> bool {
        matches!(self, Fitness::Feasible(_))
    }

    /// The objectives of a feasible candidate.
    pub fn objectives(&self) -> Option<&[f64]> {
        match self {
            Fitness::Feasible(f) => Some(f),
            Fitness::Infeasible { .. } => None,
        }
    }

    /// The violation: 0 for a feasible candidate.
    pub fn violation(&self) -> f64 {
        match self {
            Fitness::Feasible(_) => 0.0,
            Fitness::Infeasible { violation } => *violation,
        }
    }

    /// Check a fitness returned by a problem and bring it into the form the solvers store:
    /// a feasible fitness must have `n_obj` objectives; one with a non-finite objective becomes
    /// infeasible with [`NON_FINITE_VIOLATION`]; a NaN or +∞ violation becomes
    /// [`NON_FINITE_VIOLATION`]; a negative violation is an error.
    pub(crate) fn sanitised(&self, n_obj: usize, index: usize) -> Result<Fitness, MooError> {
        match self {
            Fitness::Feasible(f) => {
                if f.len() != n_obj {
                    return Err(MooError::BadFitness {
                        index,
                        message: format!("{} objectives, expected {n_obj}", f.len()),
                    });
                }
                if f.iter().all(|v| v.is_finite()) {
                    Ok(self.clone())
                } else {
                    Ok(Fitness::Infeasible {
                        violation: NON_FINITE_VIOLATION,
                    })
                }
            }
            Fitness::Infeasible { violation } => {
                if *violation < 0.0 {
                    return Err(MooError::BadFitness {
                        index,
                        message: format!("negative violation {violation}"),
                    });
                }
                Ok(Fitness::Infeasible {
                    violation: if violation.is_finite() {
                        *violation
                    } else {
                        NON_FINITE_VIOLATION
                    },
                })
            }
        }
    }

    /// The same fitness with `penalty` added to every objective, or to the violation.
    pub(crate) fn penalised(&self, penalty: f64) -> Fitness {
        if penalty == 0.0 {
            return self.clone();
        }
        match self {
            Fitness::Feasible(f) => Fitness::Feasible(f.iter().map(|v| v + penalty).collect()),
            Fitness::Infeasible { violation } => Fitness::Infeasible {
                violation: (violation + penalty).min(NON_FINITE_VIOLATION),
            },
        }
    }
}

/// Constrained domination: whether `a` beats `b` (see the module documentation).
pub fn constrained_dominates(a: &Fitness, b: &Fitness) -> bool {
    match (a, b) {
        (Fitness::Feasible(fa), Fitness::Feasible(fb)) => dominates(fa, fb),
        (Fitness::Feasible(_), Fitness::Infeasible { .. }) => true,
        (Fitness::Infeasible { .. }, Fitness::Feasible(_)) => false,
        (Fitness::Infeasible { violation: va }, Fitness::Infeasible { violation: vb }) => va < vb,
    }
}

/// The levels of a set of fitnesses under constrained domination, best first: the
/// non-dominated fronts of the feasible candidates, then the infeasible candidates grouped by
/// equal violation in increasing order of violation. Indices inside a level are increasing.
pub fn constrained_levels(fits: &[Fitness]) -> Vec<Vec<usize>> {
    non_dominated_sort_by(fits.len(), |i, j| constrained_dominates(&fits[i], &fits[j]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(a: f64, b: f64) -> Fitness {
        Fitness::Feasible(vec![a, b])
    }
    fn inf(v: f64) -> Fitness {
        Fitness::Infeasible { violation: v }
    }

    #[test]
    fn feasible_beats_infeasible_and_violations_rank() {
        assert!(constrained_dominates(&f(100.0, 100.0), &inf(0.0)));
        assert!(!constrained_dominates(&inf(0.0), &f(100.0, 100.0)));
        assert!(constrained_dominates(&inf(0.5), &inf(0.7)));
        assert!(!constrained_dominates(&inf(0.5), &inf(0.5)));
        assert!(constrained_dominates(&f(1.0, 1.0), &f(1.0, 2.0)));
        assert!(!constrained_dominates(&f(1.0, 2.0), &f(2.0, 1.0)));
    }

    #[test]
    fn levels_put_fronts_first_then_violations() {
        let fits = [
            inf(2.0),     // 0
            f(1.0, 2.0),  // 1: front 1
            inf(0.5),     // 2
            f(2.0, 3.0),  // 3: front 2 (dominated by 1)
            f(2.0, 1.0),  // 4: front 1
            inf(0.5),     // 5: ties with 2
            f(10.0, 9.0), // 6: front 3 (dominated by 3)
        ];
        assert_eq!(
            constrained_levels(&fits),
            vec![vec![1, 4], vec![3], vec![6], vec![2, 5], vec![0]]
        );
    }

    #[test]
    fn sanitising_refuses_bad_input_and_maps_non_finite_values() {
        assert!(f(1.0, 2.0).sanitised(3, 0).is_err());
        assert!(inf(-1.0).sanitised(2, 0).is_err());
        assert_eq!(
            f(f64::NAN, 1.0).sanitised(2, 0).unwrap(),
            inf(NON_FINITE_VIOLATION)
        );
        assert_eq!(
            inf(f64::INFINITY).sanitised(2, 0).unwrap(),
            inf(NON_FINITE_VIOLATION)
        );
        assert_eq!(f(1.0, 2.0).sanitised(2, 0).unwrap(), f(1.0, 2.0));
        assert_eq!(f(1.0, 2.0).penalised(0.5), f(1.5, 2.5));
        assert_eq!(inf(1.0).penalised(0.5), inf(1.5));
        assert_eq!(inf(f64::MAX).penalised(1e300), inf(f64::MAX));
    }
}
