//! The co-design search space (stage2-jump.md §8): its variables, their bounds, normalisation
//! to [0, 1], decoding into a design, and the cases that fix some variables.
//!
//! The variables are the reference code's, in its order, for the paper's controller:
//! y = [l1, l2, l3, z0, l0, α0, M_l, M_r, g_l, g_r, K, C, T]. The controller's part comes from
//! the controller ([`crate::controller::Param`]): its set points before the actuators, its
//! gains after them, so another controller brings its own.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::controller::{default_controller, Controller, ControllerParams, Role};
use crate::design::{ActuatorSpec, Actuators, Design, Legs};
use crate::motors::Motor;

/// Number of design variables of the default controller.
pub const DIM: usize = 13;

/// Indices of the leg variables (the first four of every space).
pub mod var {
    pub(crate) const L1: usize = 0;
    pub(crate) const L2: usize = 1;
    pub(crate) const L3: usize = 2;
    pub(crate) const Z0: usize = 3;
}

/// Which bounds to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum BoundsKind {
    /// The paper's: g ∈ [4, 25], l0 ∈ [0.2, 7].
    Paper,
    /// The published code's: g ∈ [4, 35], l0 ∈ [0, 10].
    Reference,
}

/// What a variable stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    /// A leg length or the start height (index into l1, l2, l3, z0).
    Leg(usize),
    /// A motor index 1..6 (0 left, 1 right).
    Motor(usize),
    /// A gear ratio (0 left, 1 right).
    GearRatio(usize),
    /// A controller parameter (index into its parameters).
    Controller(usize),
}

/// One search variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// Its name (`samples.csv` column).
    pub name: &'static str,
    /// What it stands for.
    pub role: VarKind,
    /// The paper's bounds.
    pub paper: (f64, f64),
    /// The published code's bounds.
    pub reference: (f64, f64),
    /// The reference's starting value (stage2-jump.md §8.3).
    pub x0: f64,
}

impl Variable {
    /// Its bounds of `kind`.
    pub(crate) fn bounds(&self, kind: BoundsKind) -> (f64, f64) {
        match kind {
            BoundsKind::Paper => self.paper,
            BoundsKind::Reference => self.reference,
        }
    }
}

/// The variables of the search with `controller`, in the reference's order: the legs, the
/// controller's set points, the motors and gear ratios, the controller's gains. The reference
/// x0 is U12/MN8014 at 10:1.
pub(crate) fn variables(controller: &'static dyn Controller) -> Vec<Variable> {
    let same = |name, b: (f64, f64), x0, role| Variable {
        name,
        role,
        paper: b,
        reference: b,
        x0,
    };
    let mut v = vec![
        same("l1", (0.15, 0.35), 0.25, VarKind::Leg(0)),
        same("l2", (0.15, 0.35), 0.25, VarKind::Leg(1)),
        same("l3", (0.05, 0.15), 0.1, VarKind::Leg(2)),
        same("z0", (0.3, 0.6), 0.35, VarKind::Leg(3)),
    ];
    let params = controller.params();
    let of_role = |role: Role| {
        params
            .iter()
            .enumerate()
            .filter(move |(_, p)| p.role == role)
            .map(|(i, p)| Variable {
                name: p.key,
                role: VarKind::Controller(i),
                paper: p.bounds_paper,
                reference: p.bounds_reference,
                x0: p.x0,
            })
    };
    v.extend(of_role(Role::SetPoint));
    let gear = |name, side| Variable {
        name,
        role: VarKind::GearRatio(side),
        paper: (4.0, 25.0),
        reference: (4.0, 35.0),
        x0: 10.0,
    };
    v.extend([
        same("M_l", (1.0, 6.0), 3.0, VarKind::Motor(0)),
        same("M_r", (1.0, 6.0), 4.0, VarKind::Motor(1)),
        gear("g_l", 0),
        gear("g_r", 1),
    ]);
    v.extend(of_role(Role::Gain));
    v
}

/// Variable names of the default controller's space, in order.
pub const NAMES: [&str; DIM] = [
    "l1", "l2", "l3", "z0", "l0", "alpha0", "M_l", "M_r", "g_l", "g_r", "K", "C", "T",
];

/// The paper's four cases (stage2-jump.md §8.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
pub enum Case {
    /// Nominal hardware (legs 0.297/0.302/0.125, U10/U10 at 6:1); controller and z0 optimised.
    #[value(name = "nominal")]
    #[serde(rename = "nominal")]
    Nominal,
    /// Legs optimised, actuators fixed at U10/U10 6:1.
    #[value(name = "A")]
    A,
    /// Actuators optimised, legs fixed at the nominal.
    #[value(name = "B")]
    B,
    /// Everything optimised.
    #[value(name = "C")]
    C,
}

impl Case {
    /// The case a configuration's `keys` name (`case`), C if none.
    pub(crate) fn from_keys(
        keys: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<Case, String> {
        match keys.get("case") {
            None => Ok(Case::C),
            Some(v) => serde_json::from_value(v.clone()).map_err(|e| format!("case: {e}")),
        }
    }

    /// Fixed variables: (name, value in design units).
    pub(crate) fn fixed(self) -> Vec<(&'static str, f64)> {
        let legs = [("l1", 0.297), ("l2", 0.302), ("l3", 0.125)];
        let acts = [("M_l", 2.0), ("M_r", 2.0), ("g_l", 6.0), ("g_r", 6.0)];
        match self {
            Case::Nominal => legs.iter().chain(acts.iter()).copied().collect(),
            Case::A => acts.to_vec(),
            Case::B => legs.to_vec(),
            Case::C => Vec::new(),
        }
    }

    /// Name used in directory names and reports.
    pub fn name(self) -> &'static str {
        match self {
            Case::Nominal => "nominal",
            Case::A => "A",
            Case::B => "B",
            Case::C => "C",
        }
    }

    /// What the case optimises, in words.
    pub(crate) fn description(self) -> &'static str {
        match self {
            Case::Nominal => "nominal hardware, controller and start height optimised",
            Case::A => "legs optimised, actuators fixed (U10/U10 at 6:1)",
            Case::B => "actuators optimised, legs fixed (0.297/0.302/0.125 m)",
            Case::C => "full co-design: legs, actuators and controller",
        }
    }
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// NumPy-style rounding to one decimal: rint(10·v)/10, ties to even.
pub(crate) fn round1(v: f64) -> f64 {
    (10.0 * v).round_ties_even() / 10.0
}

/// Motor from the continuous index variable: clamp(round_half_even(M), 1, 6) (§4.1).
///
/// NaN, which clamping leaves NaN, decodes as the first motor rather than panic: no entry point
/// lets a non-finite coordinate through ([`Space::check_point`]), and a search's candidates are
/// finite, so this only keeps a bug from becoming a panic.
pub(crate) fn motor_from_index(m: f64) -> Motor {
    let i = m.round_ties_even().clamp(1.0, 6.0);
    let i = if i.is_nan() { 1 } else { i as usize };
    Motor::from_index(i).expect("an index in 1..=6 names one of the six motors")
}

/// The search space of one case: which variables are free, their bounds, and the decoding.
#[derive(Debug, Clone)]
pub struct Space {
    /// Case.
    pub case: Case,
    /// Bounds kind.
    pub bounds_kind: BoundsKind,
    /// The controller whose parameters are searched.
    pub controller: &'static dyn Controller,
    /// All variables, in order.
    pub variables: Vec<Variable>,
    /// Bounds of all variables.
    pub bounds: Vec<(f64, f64)>,
    /// Indices of the free variables (searched by CMA-ES, in this order).
    pub free: Vec<usize>,
    /// Values of the fixed variables in design units.
    pub fixed: Vec<(usize, f64)>,
}

/// A decoded candidate: every variable in design units, after the clip and the roundings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decoded {
    /// All values as used (z0 clipped, gains rounded, motors as indices 1..6, ratios raw).
    pub y: Vec<f64>,
    /// The design file equivalent.
    pub design: Design,
}

impl Space {
    /// Space of `case` with the given bounds, for the default controller.
    pub fn new(case: Case, bounds_kind: BoundsKind) -> Space {
        Space::with_controller(case, bounds_kind, default_controller())
    }

    /// Space of `case` with the given bounds, searching the parameters of `controller`.
    pub(crate) fn with_controller(
        case: Case,
        bounds_kind: BoundsKind,
        controller: &'static dyn Controller,
    ) -> Space {
        let variables = variables(controller);
        let index = |name: &str| {
            variables
                .iter()
                .position(|v| v.name == name)
                .expect("a case fixes variables of the space")
        };
        let fixed: Vec<(usize, f64)> = case
            .fixed()
            .into_iter()
            .map(|(n, v)| (index(n), v))
            .collect();
        let free = (0..variables.len())
            .filter(|i| fixed.iter().all(|f| f.0 != *i))
            .collect();
        Space {
            case,
            bounds_kind,
            controller,
            bounds: variables.iter().map(|v| v.bounds(bounds_kind)).collect(),
            variables,
            free,
            fixed,
        }
    }

    /// Dimension of the search (number of free variables).
    pub(crate) fn dim(&self) -> usize {
        self.free.len()
    }

    /// The names of all variables, in order.
    pub fn names(&self) -> Vec<&'static str> {
        self.variables.iter().map(|v| v.name).collect()
    }

    /// The index of the variable `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// Normalise design value `v` of variable `i` to [0, 1].
    pub fn normalize(&self, i: usize, v: f64) -> f64 {
        let (lo, hi) = self.bounds[i];
        (v - lo) / (hi - lo)
    }

    /// The reference x0 (§8.3) restricted to the free variables, normalised.
    pub(crate) fn x0(&self) -> Vec<f64> {
        self.free
            .iter()
            .map(|&i| self.normalize(i, self.variables[i].x0))
            .collect()
    }

    /// Per side, the positions (in the free vector) of its free actuator coordinates, motor
    /// first, then gear ratio: the groups of coordinates that pick one actuator from the
    /// table. Sides without free actuator coordinates are left out.
    pub(crate) fn actuator_groups(&self) -> Vec<Vec<usize>> {
        (0..2)
            .map(|side| {
                let pos = |want: VarKind| {
                    self.free
                        .iter()
                        .position(|&i| self.variables[i].role == want)
                };
                [pos(VarKind::Motor(side)), pos(VarKind::GearRatio(side))]
                    .into_iter()
                    .flatten()
                    .collect::<Vec<usize>>()
            })
            .filter(|g| !g.is_empty())
            .collect()
    }

    /// Coordinates of the free vector held at values (normalised), as a reader writes them:
    /// "M_l U8, g_l 4.0" (motors by name, the others in design units).
    pub(crate) fn describe_fixed(&self, fixed: &[(usize, f64)]) -> String {
        fixed
            .iter()
            .filter_map(|&(pos, v)| {
                let i = *self.free.get(pos)?;
                let var = &self.variables[i];
                let (lo, hi) = self.bounds[i];
                let y = lo + v.clamp(0.0, 1.0) * (hi - lo);
                Some(match var.role {
                    VarKind::Motor(_) => format!("{} {}", var.name, motor_from_index(y)),
                    _ => format!("{} {}", var.name, round1(y)),
                })
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Positions (in the free vector) of the motor coordinates, ascending.
    pub(crate) fn motor_positions(&self) -> Vec<usize> {
        self.free
            .iter()
            .enumerate()
            .filter(|(_, &i)| matches!(self.variables[i].role, VarKind::Motor(_)))
            .map(|(pos, _)| pos)
            .collect()
    }

    /// Positions (in the free vector) and grids of the discrete coordinates: motor indices
    /// (6 levels) and gear ratios (0.1 grid), as (position, levels in normalised units).
    pub(crate) fn discrete_levels(&self) -> Vec<(usize, Vec<f64>)> {
        let mut out = Vec::new();
        for (pos, &i) in self.free.iter().enumerate() {
            let (lo, hi) = self.bounds[i];
            let levels: Vec<f64> = match self.variables[i].role {
                VarKind::Motor(_) => (1..=6).map(|m| self.normalize(i, m as f64)).collect(),
                VarKind::GearRatio(_) => {
                    let n = ((hi - lo) * 10.0).round() as usize;
                    (0..=n)
                        .map(|k| self.normalize(i, round1(lo + k as f64 / 10.0)))
                        .collect()
                }
                _ => continue,
            };
            out.push((pos, levels));
        }
        out
    }

    /// Why the normalised point `x` given by a user cannot be decoded: the wrong number of
    /// coordinates, or a non-finite one (NaN or ±inf, named by its 0-based column, as numpy
    /// counts, and its variable). A finite value
    /// outside [0, 1] is clipped to the bound, as a search's own candidates are; a non-finite
    /// one is far more likely a bug in the caller's code than a wish for the bound, so every
    /// entry point that takes normalised points (the Python module's `batch` of an array and
    /// `decode`) rejects it with this message.
    pub fn check_point(&self, x: &[f64]) -> Result<(), String> {
        if x.len() != self.dim() {
            return Err(format!(
                "a point of case {}'s search space has {} columns ({}), not {}",
                self.case.name(),
                self.dim(),
                self.free_names().join(", "),
                x.len()
            ));
        }
        match x.iter().position(|v| !v.is_finite()) {
            Some(k) => Err(format!(
                "column {} ({}) is {}: a normalised coordinate must be a finite number (finite values outside [0, 1] are clipped to the bounds)",
                k,
                self.free_names()[k],
                x[k]
            )),
            None => Ok(()),
        }
    }

    /// The names of the free variables, in the order of a normalised point's coordinates.
    pub(crate) fn free_names(&self) -> Vec<&'static str> {
        self.free.iter().map(|&i| self.variables[i].name).collect()
    }

    /// Decode a normalised free vector: clip to [0, 1], scale, insert the fixed values, clip z0
    /// to [|l1 − l2|, l1 + l2 − 0.01], round the controller's gains (K, C, T) to 0.1; its set
    /// points (l0, α0) are not rounded; motor indices are rounded half-to-even and clamped; gear
    /// ratios stay raw.
    pub fn decode(&self, x: &[f64]) -> Decoded {
        assert_eq!(x.len(), self.free.len(), "free vector length");
        let n = self.variables.len();
        let mut y = vec![0.0; n];
        for (&i, &xi) in self.free.iter().zip(x) {
            let (lo, hi) = self.bounds[i];
            y[i] = lo + xi.clamp(0.0, 1.0) * (hi - lo);
        }
        for &(i, v) in &self.fixed {
            y[i] = v;
        }
        let (l1, l2) = (y[var::L1], y[var::L2]);
        y[var::Z0] = y[var::Z0].max((l1 - l2).abs()).min(l1 + l2 - 0.01);
        let params = self.controller.params();
        let mut values = vec![0.0; params.len()];
        let mut motors = [Motor::U8; 2];
        let mut ratios = [0.0; 2];
        for (i, v) in self.variables.iter().enumerate() {
            match v.role {
                VarKind::Controller(k) => {
                    if params[k].role == Role::Gain {
                        y[i] = round1(y[i]);
                    }
                    values[k] = y[i];
                }
                VarKind::Motor(s) => {
                    motors[s] = motor_from_index(y[i]);
                    y[i] = motors[s].index() as f64;
                }
                VarKind::GearRatio(s) => ratios[s] = y[i],
                VarKind::Leg(_) => {}
            }
        }
        let act = |motor, g| ActuatorSpec::new(motor, g);
        let design = Design {
            legs: Legs {
                l1,
                l2,
                l3: y[var::L3],
                z0: y[var::Z0],
            },
            controller: ControllerParams::new(self.controller, values),
            actuator: Actuators {
                left: act(motors[0], ratios[0]),
                right: act(motors[1], ratios[1]),
            },
        };
        Decoded { y, design }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_motor_index_decodes_without_a_panic_and_a_user_point_with_one_is_refused() {
        // NaN as usize is 0, which names no motor: this panicked before.
        assert_eq!(motor_from_index(f64::NAN), Motor::U8);
        assert_eq!(
            motor_from_index(f64::INFINITY),
            Motor::from_index(6).unwrap()
        );
        let s = Space::new(Case::C, BoundsKind::Paper);
        let d = s.decode(&[f64::NAN; 13]).design;
        assert_eq!(d.actuator.left.motor, Motor::U8);
        let mut x = vec![0.5; 13];
        assert_eq!(s.check_point(&x), Ok(()));
        x[7] = f64::NEG_INFINITY;
        let why = s.check_point(&x).unwrap_err();
        assert!(why.starts_with("column 7 (M_r) is -inf"), "{why}");
        x[7] = 2.0; // clipped, as a search's candidates are
        assert_eq!(s.check_point(&x), Ok(()));
        let why = s.check_point(&x[..12]).unwrap_err();
        assert!(
            why.starts_with("a point of case C's search space has 13 columns (l1, l2,"),
            "{why}"
        );
        assert!(why.ends_with("not 12"), "{why}");
    }

    #[test]
    fn reference_x0_matches_spec() {
        // stage2-jump.md §8.3 with the code's bounds.
        let s = Space::new(Case::C, BoundsKind::Reference);
        let x0 = s.x0();
        let expect = [
            0.5, 0.5, 0.5, 0.16667, 0.5, 0.5, 0.4, 0.6, 0.19355, 0.19355, 0.52632, 0.5, 0.5,
        ];
        for (a, b) in x0.iter().zip(expect) {
            assert!((a - b).abs() < 5e-6, "{a} vs {b}");
        }
        let d = s.decode(&x0).design;
        assert_eq!(d.actuator.left.motor, Motor::U12);
        assert_eq!(d.actuator.right.motor, Motor::MN8014);
        assert!((d.actuator.left.gear_ratio - 10.0).abs() < 1e-12);
    }

    #[test]
    fn default_x0_is_the_reference_x0_normalised_with_the_paper_bounds() {
        let cfg = crate::optimize::config::OptimizeConfig::defaults(Case::C);
        assert_eq!(cfg.bounds, BoundsKind::Paper);
        let s = Space::new(Case::C, cfg.bounds);
        let x0 = s.x0();
        // l0 = 5 in [0.2, 7] and g = 10 in [4, 25]; every other coordinate as §8.3.
        let close = |i: usize, v: f64| assert!((x0[i] - v).abs() < 1e-12, "x0[{i}] = {}", x0[i]);
        assert_eq!(s.names(), NAMES);
        close(s.index("l0").unwrap(), 4.8 / 6.8);
        close(s.index("g_l").unwrap(), 6.0 / 21.0);
        close(s.index("g_r").unwrap(), 6.0 / 21.0);
        close(var::L1, 0.5);
        close(var::Z0, 0.16666666666666666);
    }

    #[test]
    fn motor_rounding_is_half_to_even() {
        assert_eq!(motor_from_index(2.5), Motor::U10);
        assert_eq!(motor_from_index(3.5), Motor::MN8014);
        assert_eq!(motor_from_index(0.2), Motor::U8);
        assert_eq!(motor_from_index(6.49), Motor::MadM6c12);
    }

    #[test]
    fn gains_rounded_z0_clipped_l0_raw() {
        let s = Space::new(Case::C, BoundsKind::Paper);
        let mut x = vec![0.5; DIM];
        x[var::L1] = 0.0; // l1 = 0.15
        x[var::L2] = 0.0; // l2 = 0.15 → z0 ≤ 0.29
        x[var::Z0] = 1.0; // z0 = 0.6
        x[s.index("K").unwrap()] = 0.123456;
        x[s.index("l0").unwrap()] = 0.333;
        let d = s.decode(&x);
        assert!((d.design.legs.z0 - 0.29).abs() < 1e-15);
        assert_eq!(
            d.design.controller.get("K"),
            Some(round1(50.0 + 0.123456 * 950.0))
        );
        assert_eq!(d.design.controller.get("l0"), Some(0.2 + 0.333 * 6.8));
        d.design.validate().unwrap();
    }

    #[test]
    fn cases_fix_the_published_values() {
        let s = Space::new(Case::Nominal, BoundsKind::Paper);
        assert_eq!(s.dim(), 6);
        let d = s.decode(&[0.5; 6]).design;
        assert_eq!((d.legs.l1, d.legs.l2, d.legs.l3), (0.297, 0.302, 0.125));
        assert_eq!(d.actuator.left.motor, Motor::U10);
        assert_eq!(d.actuator.right.gear_ratio, 6.0);
        assert_eq!(Space::new(Case::A, BoundsKind::Paper).dim(), 9);
        assert_eq!(Space::new(Case::B, BoundsKind::Paper).dim(), 10);
        assert_eq!(Space::new(Case::C, BoundsKind::Paper).dim(), 13);
    }

    #[test]
    fn discrete_grids() {
        let s = Space::new(Case::C, BoundsKind::Paper);
        let d = s.discrete_levels();
        assert_eq!(d.len(), 4);
        assert_eq!(d[0].0, s.index("M_l").unwrap());
        assert_eq!(d[0].1.len(), 6);
        assert_eq!(d[2].1.len(), 211); // 4.0, 4.1, …, 25.0
        assert!((d[2].1[1] - 0.1 / 21.0).abs() < 1e-12);
    }
}
