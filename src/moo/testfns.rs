//! Bi-objective test problems with known optimal hypervolume, all 13-dimensional like fivebar's
//! search space: ZDT1, ZDT2, ZDT3 (E. Zitzler, K. Deb, L. Thiele, "Comparison of
//! multiobjective evolutionary algorithms: empirical results", Evolutionary Computation 8(2),
//! 2000), a constrained problem and a mixed-integer problem.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use super::api::MoProblem;
use super::fitness::Fitness;
use crate::cmaes::Discrete;
use crate::search_space::SearchSpace;

/// Dimension of every problem here.
pub const DIM: usize = 13;

/// ZDT's g(x) = 1 + 9 Σ_{i≥2} x_i/(n − 1).
fn zdt_g(x: &[f64]) -> f64 {
    1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64
}

/// ZDT1 on [0, 1]^n: f1 = x1, f2 = g (1 − √(f1/g)). Convex front f2 = 1 − √f1 (g = 1).
pub fn zdt1(x: &[f64]) -> [f64; 2] {
    let g = zdt_g(x);
    [x[0], g * (1.0 - (x[0] / g).sqrt())]
}

/// ZDT2: f2 = g (1 − (f1/g)²). Non-convex front f2 = 1 − f1².
pub fn zdt2(x: &[f64]) -> [f64; 2] {
    let g = zdt_g(x);
    [x[0], g * (1.0 - (x[0] / g).powi(2))]
}

/// ZDT3: f2 = g (1 − √(f1/g) − (f1/g) sin(10π f1)). Front: five disconnected pieces of
/// f2 = 1 − √f1 − f1 sin(10π f1).
pub fn zdt3(x: &[f64]) -> [f64; 2] {
    let g = zdt_g(x);
    let r = x[0] / g;
    [x[0], g * (1.0 - r.sqrt() - r * (10.0 * PI * x[0]).sin())]
}

/// CONSTR (K. Deb, "Multi-Objective Optimization using Evolutionary Algorithms", 2001, §14.1)
/// lifted to n dimensions with a ZDT-style multiplier: x1 ∈ [0.1, 1], x2 ∈ [0, 5], the other
/// x_i ∈ [0, 1]; f1 = x1, f2 = g (1 + x2)/x1 with g = 1 + 9 mean(x3..xn); feasible iff
/// x2 + 9 x1 ≥ 6 and 9 x1 − x2 ≥ 1, the violation being the sum of the two shortfalls. The
/// front (g = 1) runs from (7/18, 9) along f2 = (7 − 9 f1)/f1 (first constraint active, to
/// f1 = 2/3) and then along f2 = 1/f1 (x2 = 0) to (1, 1).
pub fn constr(x: &[f64]) -> Fitness {
    let v = (6.0 - x[1] - 9.0 * x[0]).max(0.0) + (1.0 - 9.0 * x[0] + x[1]).max(0.0);
    if v > 0.0 {
        return Fitness::Infeasible { violation: v };
    }
    let g = 1.0 + 9.0 * x[2..].iter().sum::<f64>() / (x.len() - 2) as f64;
    Fitness::Feasible(vec![x[0], g * (1.0 + x[1]) / x[0]])
}

/// The mixed-integer problem's continuous coordinates and their optimal values.
const MIXED_CONTINUOUS: [(usize, f64); 8] = [
    (1, 0.2),
    (2, 0.35),
    (3, 0.5),
    (4, 0.65),
    (5, 0.8),
    (10, 0.5),
    (11, 0.9),
    (12, 0.7),
];
/// Penalties of the six levels of the first "motor" coordinate (x7): global optimum at level 3,
/// local optima at levels 0 and 5 (reaching level 3 from 5 means crossing the worse level 4).
const MIXED_MOTOR_A: [f64; 6] = [0.6, 0.9, 0.3, 0.0, 0.8, 0.4];
/// Penalties of the second "motor" coordinate (x8): optimum at the end level 0, local optimum at
/// level 3.
const MIXED_MOTOR_B: [f64; 6] = [0.0, 0.5, 0.7, 0.2, 0.9, 0.6];
/// Number of levels of the two "gear" coordinates (x9, x10): k/210, k = 0..210, like fivebar's
/// gear ratios 4.0, 4.1, …, 25.0 normalised to [0, 1].
const MIXED_GEAR_LEVELS: usize = 211;

fn motor_level(v: f64) -> usize {
    (5.0 * v.clamp(0.0, 1.0)).round() as usize
}

/// MIXED13, a mixed-integer toy shaped like fivebar's space, on [0, 1]^13 (0-based indices):
/// x0 continuous (f1 = x0); x6 and x7 "motors" with 6 levels 0, 0.2, …, 1; x8 and x9 "gears"
/// on the 211-level grid k/210; the other eight coordinates continuous with interior optima.
///
/// g = 1 + Σ_cont (x_i − t_i)² + A\[k6\] + B\[k7\] + 4 x8² + 4 (x9 − (33 + 10 (k6 − 3))/210)²,
/// k = the motor level; the best x9 depends on the first motor (x9 = 33/210 at its optimum,
/// like 7.3:1 in fivebar's grid). f2 = g (1 − √(f1/g)), so the front is ZDT1's (g = 1 exactly
/// at the optimum, all discrete values on their grid). Infeasible ("no jump") when
/// x10 + x11 < 1, or when the first motor is at level 0 or 1 and x12 < 0.5; the violation is
/// the sum of the shortfalls. About half of the box is infeasible.
pub fn mixed(x: &[f64]) -> Fitness {
    let separable: f64 = MIXED_CONTINUOUS
        .iter()
        .map(|&(i, t)| (x[i] - t).powi(2))
        .sum();
    mixed_with(x, separable)
}

/// MIXED13-R: [`mixed`] with a non-separable, ill-conditioned continuous part: with
/// d = x_c − t over the eight continuous coordinates, y = Q d for the Householder reflection
/// Q = I − (2/8) 1 1ᵀ (y_i = d_i − 2 mean(d)), and penalty Σ_i w_i y_i² with
/// w_i = 10^{2i/7 − 1}, i = 0..7 (0.1 to 10, condition number 100). Same optimum and front.
pub fn mixed_rotated(x: &[f64]) -> Fitness {
    let d: Vec<f64> = MIXED_CONTINUOUS.iter().map(|&(i, t)| x[i] - t).collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let rotated: f64 = d
        .iter()
        .enumerate()
        .map(|(i, di)| 10f64.powf(2.0 * i as f64 / 7.0 - 1.0) * (di - 2.0 * mean).powi(2))
        .sum();
    mixed_with(x, rotated)
}

fn mixed_with(x: &[f64], continuous_penalty: f64) -> Fitness {
    let k6 = motor_level(x[6]);
    let k7 = motor_level(x[7]);
    let mut v = (1.0 - x[10] - x[11]).max(0.0);
    if k6 <= 1 {
        v += (0.5 - x[12]).max(0.0);
    }
    if v > 0.0 {
        return Fitness::Infeasible { violation: v };
    }
    let gear_target = (33.0 + 10.0 * (k6 as f64 - 3.0)) / 210.0;
    let g = 1.0
        + continuous_penalty
        + MIXED_MOTOR_A[k6]
        + MIXED_MOTOR_B[k7]
        + 4.0 * x[8].powi(2)
        + 4.0 * (x[9] - gear_target).powi(2);
    Fitness::Feasible(vec![x[0], g * (1.0 - (x[0] / g).sqrt())])
}

/// The test problems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TestProblem {
    /// ZDT1, n = 13.
    Zdt1,
    /// ZDT2, n = 13.
    Zdt2,
    /// ZDT3, n = 13.
    Zdt3,
    /// CONSTR lifted to n = 13 ([`constr`]).
    Constr,
    /// MIXED13 ([`mixed`]).
    Mixed,
    /// MIXED13-R ([`mixed_rotated`]).
    MixedRotated,
}

impl TestProblem {
    /// All problems.
    pub const ALL: [TestProblem; 6] = [
        TestProblem::Zdt1,
        TestProblem::Zdt2,
        TestProblem::Zdt3,
        TestProblem::Constr,
        TestProblem::Mixed,
        TestProblem::MixedRotated,
    ];

    /// Name used in tables.
    pub fn name(self) -> &'static str {
        match self {
            TestProblem::Zdt1 => "zdt1",
            TestProblem::Zdt2 => "zdt2",
            TestProblem::Zdt3 => "zdt3",
            TestProblem::Constr => "constr",
            TestProblem::Mixed => "mixed",
            TestProblem::MixedRotated => "mixed-rot",
        }
    }

    /// The search space.
    pub fn space(self) -> SearchSpace {
        match self {
            TestProblem::Constr => {
                let mut lower = vec![0.0; DIM];
                let mut upper = vec![1.0; DIM];
                lower[0] = 0.1;
                upper[1] = 5.0;
                SearchSpace::new(lower, upper)
            }
            TestProblem::Mixed | TestProblem::MixedRotated => {
                SearchSpace::unit(DIM).with_discrete(vec![
                    Discrete::uniform(6, 0.0, 1.0, 6),
                    Discrete::uniform(7, 0.0, 1.0, 6),
                    Discrete::uniform(8, 0.0, 1.0, MIXED_GEAR_LEVELS),
                    Discrete::uniform(9, 0.0, 1.0, MIXED_GEAR_LEVELS),
                ])
            }
            _ => SearchSpace::unit(DIM),
        }
    }

    /// Reference point of the hypervolume.
    pub fn reference(self) -> [f64; 2] {
        match self {
            TestProblem::Constr => [1.0, 9.0],
            _ => [1.0, 1.0],
        }
    }

    /// Hypervolume of the true front with respect to [`reference`](Self::reference):
    /// ZDT1 ∫₀¹ √t dt = 2/3; ZDT2 ∫₀¹ t² dt = 1/3; ZDT3 1.044426 (numerical: the attainment
    /// surface of f2 = 1 − √t − t sin(10πt) integrated on 2·10⁷ points; pymoo's 100-point
    /// reference front gives 1.0418); CONSTR ∫ (18 − 7/t) dt over [7/18, 2/3] plus
    /// ∫ (9 − 1/t) dt over [2/3, 1] = 8 − 7 ln(12/7) + ln(2/3); MIXED13 and MIXED13-R as
    /// ZDT1.
    pub fn optimal_hypervolume(self) -> f64 {
        match self {
            TestProblem::Zdt1 | TestProblem::Mixed | TestProblem::MixedRotated => 2.0 / 3.0,
            TestProblem::Zdt2 => 1.0 / 3.0,
            TestProblem::Zdt3 => 1.044_426_007,
            TestProblem::Constr => 8.0 - 7.0 * (12.0f64 / 7.0).ln() + (2.0f64 / 3.0).ln(),
        }
    }

    /// A Pareto-optimal point with first coordinate `t` (t ∈ [0, 1] for ZDT and MIXED13,
    /// t ∈ [7/18, 1] for CONSTR).
    pub fn optimal_point(self, t: f64) -> Vec<f64> {
        let mut x = vec![0.0; DIM];
        x[0] = t;
        match self {
            TestProblem::Constr => x[1] = (6.0 - 9.0 * t).max(0.0),
            TestProblem::Mixed | TestProblem::MixedRotated => {
                for (i, v) in MIXED_CONTINUOUS {
                    x[i] = v;
                }
                x[6] = 0.6;
                x[7] = 0.0;
                x[8] = 0.0;
                x[9] = 33.0 / 210.0;
            }
            _ => {}
        }
        x
    }
}

impl MoProblem for TestProblem {
    type Info = ();
    fn evaluate(&self, x: &[f64], _generation: u64) -> (Fitness, ()) {
        let f = match self {
            TestProblem::Zdt1 => Fitness::Feasible(zdt1(x).to_vec()),
            TestProblem::Zdt2 => Fitness::Feasible(zdt2(x).to_vec()),
            TestProblem::Zdt3 => Fitness::Feasible(zdt3(x).to_vec()),
            TestProblem::Constr => constr(x),
            TestProblem::Mixed => mixed(x),
            TestProblem::MixedRotated => mixed_rotated(x),
        };
        (f, ())
    }
}

impl fmt::Display for TestProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TestProblem {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TestProblem::ALL
            .iter()
            .copied()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("unknown test problem '{s}'"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::moo::pareto::hypervolume_2d;

    #[test]
    fn zdt_values_by_hand() {
        // x = (0.25, 0.5, 0, …, 0), n = 13: g = 1 + 9·0.5/12 = 1.375.
        let mut x = vec![0.0; DIM];
        x[0] = 0.25;
        x[1] = 0.5;
        let g: f64 = 1.375;
        let f = zdt1(&x);
        assert!((f[1] - g * (1.0 - (0.25 / g).sqrt())).abs() < 1e-15);
        assert!((f[1] - 0.788_698_030_022_071_3).abs() < 1e-12, "{}", f[1]);
        let f = zdt2(&x);
        assert!((f[1] - (1.375 - 0.0625 / 1.375)).abs() < 1e-15);
        // ZDT3 at g = 1, f1 = 0.25: 1 − 0.5 − 0.25 sin(2.5π) = 0.25.
        let mut x = vec![0.0; DIM];
        x[0] = 0.25;
        assert!((zdt3(&x)[1] - 0.25).abs() < 1e-15);
    }

    #[test]
    fn dense_true_fronts_reach_the_optimal_hypervolume() {
        // Evaluate the Pareto-optimal set on a fine grid of t: the hypervolume approaches the
        // stated value from below, within the discretisation error (≈ range/points).
        let points = 20_000;
        for p in TestProblem::ALL {
            let (lo, hi) = match p {
                TestProblem::Constr => (7.0 / 18.0, 1.0),
                _ => (0.0, 1.0),
            };
            let objs: Vec<Vec<f64>> = (0..=points)
                .map(|k| {
                    let t = lo + (hi - lo) * k as f64 / points as f64;
                    let x = p.optimal_point(t);
                    let x = p.space().repair(&nalgebra::DVector::from_vec(x));
                    match p.evaluate(x.as_slice(), 0).0 {
                        Fitness::Feasible(f) => f,
                        Fitness::Infeasible { violation } => {
                            panic!("{p}: optimal point at t = {t} infeasible ({violation})")
                        }
                    }
                })
                .collect();
            let hv = hypervolume_2d(&objs, p.reference());
            let opt = p.optimal_hypervolume();
            let tol = match p {
                TestProblem::Constr => 3e-3, // f2 spans 8 units
                _ => 3e-4,
            };
            assert!(hv <= opt + 1e-9 && opt - hv < tol, "{p}: {hv} vs {opt}");
        }
    }

    #[test]
    fn constr_and_mixed_constraints() {
        let mut x = vec![0.0; DIM];
        x[0] = 0.5;
        x[1] = 0.5; // x2 + 9 x1 = 5 < 6: violation 1
        assert_eq!(constr(&x), Fitness::Infeasible { violation: 1.0 });
        x[1] = 1.5; // 6 ≥ 6 and 4.5 − 1.5 = 3 ≥ 1: feasible, f2 = 2.5/0.5
        assert_eq!(constr(&x), Fitness::Feasible(vec![0.5, 5.0]));
        let mut y = TestProblem::Mixed.optimal_point(0.25);
        assert_eq!(mixed(&y), Fitness::Feasible(vec![0.25, 0.5]));
        y[10] = 0.05; // x10 + x11 = 0.95: violation 0.05
        let v = mixed(&y).violation();
        assert!((v - 0.05).abs() < 1e-15, "{v}");
        let mut y = TestProblem::Mixed.optimal_point(0.25);
        y[6] = 0.2; // first motor at level 1 with x12 = 0.7 ≥ 0.5: feasible, penalty 0.9
        assert!(mixed(&y).is_feasible());
        y[12] = 0.3;
        assert!((mixed(&y).violation() - 0.2).abs() < 1e-15);
        assert_eq!("zdt3".parse::<TestProblem>(), Ok(TestProblem::Zdt3));
        // MIXED13-R by hand: only x1 off its target by 0.4: d = 0.4 e_0, mean 0.05, y = (0.3,
        // −0.1, …, −0.1); penalty 0.1·0.09 + Σ_{i=1..7} w_i·0.01.
        let mut z = TestProblem::Mixed.optimal_point(0.25);
        z[1] += 0.4;
        let w = |i: i32| 10f64.powf(2.0 * i as f64 / 7.0 - 1.0);
        let pen = w(0) * 0.09 + (1..8).map(|i| w(i) * 0.01).sum::<f64>();
        let g = 1.0 + pen;
        let expect = g * (1.0 - (0.25 / g).sqrt());
        let got = mixed_rotated(&z).objectives().unwrap()[1];
        assert!((got - expect).abs() < 1e-12, "{got} vs {expect}");
    }
}
