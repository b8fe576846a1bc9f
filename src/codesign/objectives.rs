//! The objectives of the co-design's multi-objective search: (−|X|, E) of a physical jump, E
//! the search's energy ([`Energy`]: mechanical or electrical), and for an infeasible candidate a
//! violation that leads the search back to physical jumps; the hypervolume of a set of jumps in
//! the (|X|, E) plane.

use super::sample::Sample;
use crate::moo::pareto::hypervolume_2d;
use crate::moo::Fitness;
use crate::sim::cost::{Energy, MIN_HEIGHT};
use crate::sim::Evaluation;

/// The hypervolume's reference point: (|X|, E) = (0 m, [`Energy::reference_j`]), 60 J
/// mechanical, 150 J electrical. A front point counts only if it jumps and takes less (the
/// published designs take at most 27 J of work and draw at most 76 J).
pub fn reference_point(energy: Energy) -> [f64; 2] {
    [0.0, energy.reference_j()]
}

/// The (|X|, E) point of a sample as the search sees it: its jump, or under `--robust` the
/// P10 of |X| and the P50 of the energy over its perturbed models (`None`: no physical jump
/// among them); E is `energy` (a robust sample's figures count the search's energy already).
pub(crate) fn point(s: &Sample, energy: Energy) -> Option<(f64, f64)> {
    match &s.robust {
        Some(r) => r.energy_p50_j.map(|e| (r.distance_p10_m, e)),
        None => Some((s.eval.jump.distance_m.abs(), energy.of(&s.eval.jump))),
    }
}

/// The solvers' fitness of a sample, in a search of the energies (`energy`) up to
/// `max_energy_j`: a feasible jump that takes more is outside the searched region, infeasible
/// with violation (E − E_max)/E, in (0, 1) (ranked with the jumps the audit rejects). Under
/// `--robust`, a design none of whose perturbed models jumps physically has violation
/// 1 − 1e-9.
pub(crate) fn fitness(s: &Sample, energy: Energy, max_energy_j: f64) -> Fitness {
    let e = &s.eval;
    if !e.feasible {
        return Fitness::Infeasible {
            violation: violation(e),
        };
    }
    match point(s, energy) {
        None => Fitness::Infeasible {
            violation: 1.0 - 1e-9,
        },
        Some((_, energy)) if energy > max_energy_j => Fitness::Infeasible {
            violation: (energy - max_energy_j) / energy,
        },
        Some((d, energy)) => Fitness::Feasible(vec![-d, energy]),
    }
}

/// How far an infeasible evaluation is from a physical jump (smaller is closer):
/// * a jump that the physics audit rejects: 1 − 1/r ∈ (0, 1), r > 1 the largest ratio of an
///   audit figure's error to its tolerance ([`crate::sim::audit::excess`]);
/// * a completed jump infeasible for another reason, every audit figure within its tolerance
///   (short of a search's rise margin, [`crate::sim::Scoring::rise_margin_m`], or a MuJoCo
///   warning): 1 − ½·rise/(rise + 1 cm) ∈ (½, 1] with `rise` its flight's rise (a higher
///   flight is closer), 1 without a flight;
/// * a jump below the minimum height: 1 + (0.01 m − height)/0.01 m ∈ (1, 2];
/// * no completed jump within the step limit: 2;
/// * never simulated (an invalid design, a missing Stage-1 row): 3.
pub fn violation(e: &Evaluation) -> f64 {
    let j = &e.jump;
    if j.steps == 0 {
        return 3.0;
    }
    if j.done_step == 0 {
        return 2.0;
    }
    if j.height_m < MIN_HEIGHT {
        return 1.0 + ((MIN_HEIGHT - j.height_m) / MIN_HEIGHT).clamp(0.0, 1.0);
    }
    let r = crate::sim::audit::excess(&e.audit, j);
    if r > 1.0 {
        return 1.0 - 1.0 / r;
    }
    match e.audit.get("flight_rise_m") {
        Some(rise) if rise > 0.0 => 1.0 - 0.5 * rise / (rise + MIN_HEIGHT),
        _ => 1.0,
    }
}

/// The hypervolume of the feasible samples `samples` (their [`point`]s) in the (|X|, E) plane
/// against [`reference_point`] of `energy` [m·J] (dominated ones add nothing).
pub(crate) fn hypervolume_of<'a>(
    samples: impl IntoIterator<Item = &'a Sample>,
    energy: Energy,
) -> f64 {
    let pts: Vec<(f64, f64)> = samples
        .into_iter()
        .filter(|s| s.eval.feasible)
        .filter_map(|s| point(s, energy))
        .collect();
    hypervolume_points(&pts, energy)
}

/// The hypervolume of (|X|, E) points against [`reference_point`] of `energy` [m·J].
pub fn hypervolume_points(points: &[(f64, f64)], energy: Energy) -> f64 {
    let r = reference_point(energy);
    let pts: Vec<[f64; 2]> = points.iter().map(|&(d, e)| [-d.abs(), e]).collect();
    hypervolume_2d(&pts, [-r[0], r[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hypervolume_of_points_by_hand() {
        // (1 m, 20 J) alone: 1 × 40; with (0.5 m, 10 J): + 0.5 × 10.
        let m = Energy::Mechanical;
        assert!((hypervolume_points(&[(1.0, 20.0)], m) - 40.0).abs() < 1e-12);
        assert!((hypervolume_points(&[(-1.0, 20.0), (0.5, 10.0)], m) - 45.0).abs() < 1e-12);
        // Above the reference energy or without distance: nothing.
        assert_eq!(hypervolume_points(&[(2.0, 61.0), (0.0, 1.0)], m), 0.0);
        // The electrical reference energy is 150 J: (1 m, 61 J) adds 1 × 89.
        let e = Energy::Electrical;
        assert!((hypervolume_points(&[(1.0, 61.0)], e) - 89.0).abs() < 1e-12);
    }

    /// A backward jump counts by its length: (|X|, E) and objectives (−|X|, E).
    #[test]
    fn backward_jumps_count_by_their_length() {
        use crate::design::Design;
        let mut eval = Evaluation::failed("x");
        eval.feasible = true;
        eval.reason.clear();
        eval.jump.steps = 500;
        eval.jump.done_step = 500;
        eval.jump.height_m = 0.3;
        eval.jump.distance_m = -1.25;
        eval.jump.energy_j = 20.0;
        let s = Sample {
            y: vec![0.0; 13],
            design: Design::from_toml_str(crate::test_support::NOMINAL).unwrap(),
            resolved: None,
            eval,
            robust: None,
        };
        let m = Energy::Mechanical;
        assert_eq!(point(&s, m), Some((1.25, 20.0)));
        assert_eq!(fitness(&s, m, 60.0), Fitness::Feasible(vec![-1.25, 20.0]));
        assert!((hypervolume_of([&s], m) - 1.25 * 40.0).abs() < 1e-12);
        // Above the energy cap: infeasible, violation (E − E_max)/E.
        match fitness(&s, m, 16.0) {
            Fitness::Infeasible { violation } => assert!((violation - 0.2).abs() < 1e-12),
            f => panic!("{f:?}"),
        }
    }

    #[test]
    fn violations_order_the_failures() {
        use crate::sim::jump::Jump;
        let mut e = Evaluation::failed("no such motor");
        assert_eq!(violation(&e), 3.0);
        e.jump = Jump {
            steps: 100,
            ..Jump::NONE
        };
        assert_eq!(violation(&e), 2.0);
        e.jump.done_step = 90;
        e.jump.height_m = 0.004;
        assert!((violation(&e) - 1.6).abs() < 1e-12);
        e.jump.height_m = 0.1;
        e.audit.set("com_accel_z_mps2", Some(-9.81 + 0.6)); // twice the tolerance
        assert!((violation(&e) - 0.5).abs() < 1e-12);
        // Every figure within its tolerance (short of a search's rise margin): graded by the
        // rise, 1 − ½·rise/(rise + 1 cm): 0.75 at 1 cm, 0.625 at 3 cm.
        e.audit.set("com_accel_z_mps2", Some(-9.81));
        e.audit.set("flight_rise_m", Some(0.01));
        assert!((violation(&e) - 0.75).abs() < 1e-12);
        e.audit.set("flight_rise_m", Some(0.03));
        assert!((violation(&e) - 0.625).abs() < 1e-12);
    }
}
