//! What a jump controller is: a named stance law with its parameters. The design file's
//! `[controller]` section, the batch CSV's columns and the search space's controller variables
//! are read from [`Controller::params`]; the episode asks [`Controller::stance`] for the law.
//! Each controller is a file of `src/controller/` implementing [`Controller`]; the list in
//! `src/controller/mod.rs` ([`super::CONTROLLERS`]) names them (docs/extending.md).

/// What a stance controller sees, one step old where stage2-jump.md §6.1 says so.
#[derive(Debug, Clone, Copy)]
pub struct StanceInput<'a> {
    /// World position of the left tip site \[m\].
    pub left_tip: [f64; 3],
    /// World position of the right tip site \[m\].
    pub right_tip: [f64; 3],
    /// World position of the torso centre of mass \[m\].
    pub base: [f64; 3],
    /// Translational Jacobian of the left tip, 3 × nv row-major.
    pub jac_left: &'a [f64],
    /// Translational Jacobian of the right tip, 3 × nv row-major.
    pub jac_right: &'a [f64],
    /// Generalized velocities (current).
    pub qvel: &'a [f64],
    /// dof addresses of the left and right hips.
    pub hip_dofs: [usize; 2],
}

/// A stance-phase law: raw (unsaturated, pre-efficiency) hip torques [N·m]. The episode owns the
/// phase logic, the hold before the start and in the air, the saturation and the efficiency.
pub trait StanceController: Sync + Send {
    /// Hip torques (left, right).
    fn stance_torques(&self, input: &StanceInput<'_>) -> [f64; 2];
}

/// How the search treats a controller parameter. The reference searches the set points before
/// the actuators and the gains after them (y = [l1, l2, l3, z0, set points, M_l, M_r, g_l, g_r,
/// gains]), and rounds the gains to 0.1 when it decodes a candidate (stage2-jump.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A set point (a length or an angle): searched before the actuators, used raw.
    SetPoint,
    /// A gain: searched after the actuators, rounded to 0.1 when decoded.
    Gain,
}

/// One parameter of a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// Key in design files, CSV columns (`controller.<key>`) and search variables.
    pub key: &'static str,
    /// What it is, with its unit.
    pub doc: &'static str,
    /// Its symbol in tables (`α0`).
    pub symbol: &'static str,
    /// Its column head in the paper's Table I layout (`α0 (rad)`).
    pub table_head: &'static str,
    /// Decimals in tables.
    pub digits: usize,
    /// Set point or gain.
    pub role: Role,
    /// Search bounds of the paper (`--bounds paper`).
    pub bounds_paper: (f64, f64),
    /// Search bounds of the published code (`--bounds reference`).
    pub bounds_reference: (f64, f64),
    /// The search's starting value (the reference's x0, stage2-jump.md §8.3).
    pub x0: f64,
    /// The smallest value a design may give (`None`: any finite value).
    pub min: Option<f64>,
}

/// A jump controller: its name, its parameters, and its stance law for given values.
pub trait Controller: Sync + std::fmt::Debug {
    /// Name in design files (`kind = "…"` under `[controller]`; the default controller's may be
    /// left out) and CSV cells (`controller.kind`).
    fn name(&self) -> &'static str;
    /// Its parameters, in the order of the design file.
    fn params(&self) -> &'static [Param];
    /// The keys of [`Controller::params`], in the same order (for error messages).
    fn keys(&self) -> &'static [&'static str];
    /// The stance law with parameter values `values` (in the order of [`Controller::params`]).
    fn stance(&self, values: &[f64]) -> Box<dyn StanceController>;
}
