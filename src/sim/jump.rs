//! What one jump episode produces, shared by every file of the simulation stage: the phases,
//! the per-step records and the figures of the jump. It is the bottom of `sim/` with
//! [`super::dc_motor`] (the electrical figures), the only file of `sim/` it names.

use serde::{Deserialize, Serialize};

use super::dc_motor::Electrical;

/// Maximum number of control iterations of one episode: 2 s at 1 ms.
pub(crate) const MAX_STEPS: usize = 2000;

/// Jump phase (stage2-jump.md §6.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Standing, before the start or after completion.
    Ground,
    /// Pushing off.
    GroundContact,
    /// Airborne.
    Air,
    /// Touching down.
    Landing,
}

impl Phase {
    /// Name used in trajectory files.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Phase::Ground => "ground",
            Phase::GroundContact => "ground_contact",
            Phase::Air => "air",
            Phase::Landing => "landing",
        }
    }

    /// Numeric code used in plots (0..3).
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// One row of a trajectory: the state read at the start of an iteration and what was applied.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Iteration number (1-based).
    pub step: usize,
    /// Time at the start of the iteration \[s\].
    pub time: f64,
    /// Base x (slide_x) \[m\].
    pub x: f64,
    /// Base z relative to the start height (slide_z) \[m\].
    pub z: f64,
    /// Base vertical velocity (slide_z) [m/s].
    pub vz: f64,
    /// Joint angles hip_left, knee_left, hip_right, knee_right \[rad\].
    pub q: [f64; 4],
    /// Applied hip torques η·τ (left, right) [N·m].
    pub tau: [f64; 2],
    /// Hip speeds the torques were applied at (left, right) [rad/s].
    pub hip_speed: [f64; 2],
    /// Motor currents (left, right) \[A\].
    pub current_a: [f64; 2],
    /// Motor terminal voltages asked for (left, right) \[V\].
    pub voltage_v: [f64; 2],
    /// Phase after this iteration's update.
    pub phase: Phase,
    /// Foot-floor contact flag.
    pub on_ground: bool,
    /// Energy accumulated so far \[J\].
    pub energy: f64,
    /// Where the bodies were, from the forward pass this iteration reads (world x, z) \[m\].
    pub frame: Frame,
}

/// Positions of the robot's parts in the side view (world x, z) \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Frame {
    /// Hips (left, right).
    pub hips: [[f64; 2]; 2],
    /// Knees (left, right).
    pub knees: [[f64; 2]; 2],
    /// Shank tips (left, right).
    pub tips: [[f64; 2]; 2],
    /// Centre of mass of the whole robot.
    pub com: [f64; 2],
}

/// The figures of one jump, as every output reports them (`evaluate --json`, `batch`,
/// `samples.csv`, `best.json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Jump {
    /// Signed distance x_end − x_start \[m\] (0 if no jump): x_end is the base x at the
    /// iteration after the touch-down in the reference, at the touch-down itself in strict
    /// physics (`PhaseMachine::timed` in `src/sim/phases.rs`).
    pub distance_m: f64,
    /// Positive mechanical energy \[J\] (1e6 if no jump).
    pub energy_j: f64,
    /// Apex height relative to the start pose \[m\] (−1e6 if no jump).
    pub height_m: f64,
    /// Number of mj_step calls.
    pub steps: usize,
    /// Iteration of the start of the push-off (0: none).
    pub start_step: usize,
    /// Iteration of takeoff (0: none).
    pub takeoff_step: usize,
    /// Iteration of touch-down (0: none).
    pub landing_step: usize,
    /// Iteration in which the jump completed (0: none).
    pub done_step: usize,
    /// The electrical figures of the motors.
    #[serde(flatten)]
    pub electrical: Electrical,
}

impl Jump {
    /// The figures of a candidate with no jump at all (never simulated, or no step taken):
    /// distance 0, energy 1e6 J, height −1e6 m, as the reference records them (its arrays start
    /// with these sentinels; the energy's equals the infeasible cost, but it is an energy).
    pub const NONE: Jump = Jump {
        distance_m: 0.0,
        energy_j: 1e6,
        height_m: -1e6,
        steps: 0,
        start_step: 0,
        takeoff_step: 0,
        landing_step: 0,
        done_step: 0,
        electrical: Electrical::NONE,
    };

    /// Whether a jump was completed (it has a done step).
    pub fn completed(&self) -> bool {
        self.done_step > 0
    }
}
