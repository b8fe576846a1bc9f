//! What an audit check is: a figure measured over one episode from the steps the episode hands
//! it, with a tolerance and the reason strict physics gives when the figure exceeds it. Each
//! check is a file of `sim/audit/` implementing [`Check`]; the list in `sim/audit/mod.rs`
//! ([`super::CHECKS`]) names them (docs/extending.md).

use crate::sim::jump::Jump;

/// What the episode hands every check each iteration. All kinematics come from the same stale
/// forward pass the episode reads its contacts from (one step old), except `qvel`, read now, and
/// the control just computed.
#[derive(Debug, Clone, Copy)]
pub struct AuditStep<'a> {
    /// Time of the forward pass the kinematics come from [s].
    pub time: f64,
    /// Whole-robot COM [m].
    pub com: [f64; 3],
    /// The two tip sites [m].
    pub tips: [[f64; 3]; 2],
    /// Whether any geom touches the floor.
    pub floor_contact: bool,
    /// Whether the phase machine is in the air after this iteration's update.
    pub in_air: bool,
    /// Whether the push-off is under way (between the start and takeoff).
    pub stance: bool,
    /// Positive actuator work of this iteration's step, as the reference counts it
    /// (dt·max(0, u·q̇) per hip, with the velocity read now) [J].
    pub work: f64,
    /// The hip angles now (left, right) [rad].
    pub hip_q: [f64; 2],
    /// The hip controls applied in this iteration's step (left, right) [N·m].
    pub ctrl: [f64; 2],
    /// The COM velocity of the stale state [m/s], given at the first step of every contact-free
    /// run of the flight (it starts a ballistic prediction), `None` otherwise.
    pub com_velocity: Option<[f64; 3]>,
    /// A phase event of this iteration, if any.
    pub event: Option<AuditEvent>,
    /// Current generalized velocities.
    pub qvel: &'a [f64],
}

impl AuditStep<'_> {
    /// Whether this step is a sample of a contact-free flight: in the air phase, and no geom
    /// touches the floor.
    pub fn free_flight(&self) -> bool {
        self.in_air && !self.floor_contact
    }
}

/// A phase event, with the kinetic + potential energy of the stale state (the state one step
/// before the iteration's) [J].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AuditEvent {
    /// The push-off starts.
    Start { energy_j: f64 },
    /// Takeoff.
    Takeoff { energy_j: f64 },
}

/// One episode's measurement of a figure.
pub trait Measure: Send {
    /// Record one iteration.
    fn step(&mut self, s: &AuditStep<'_>);
    /// The figure over the episode (`None`: it does not exist, e.g. no flight to fit).
    fn finish(&mut self) -> Option<f64>;
}

/// An audit check: a figure, how it is measured, its tolerance and its reason.
pub trait Check: Sync + std::fmt::Debug {
    /// The figure's key in JSON objects and CSV columns (`com_accel_z_mps2`).
    fn key(&self) -> &'static str;
    /// Its name in tables and summaries (`COM z''`).
    fn label(&self) -> &'static str;
    /// Its unit (`m/s²`).
    fn unit(&self) -> &'static str;
    /// Decimals when printed.
    fn digits(&self) -> usize;
    /// A fresh measurement for one episode, under gravity `gravity` [m/s²].
    fn measure(&self, gravity: [f64; 3]) -> Box<dyn Measure>;
    /// The figure of a candidate that was never simulated.
    fn unmeasured(&self) -> Option<f64> {
        None
    }
    /// How far the figure `value` of the jump `jump` is from physical, and how far it may be:
    /// (error, tolerance); strict physics rejects the jump when error > tolerance. `None`: the
    /// figure is reported, not checked.
    fn limit(&self, value: f64, jump: &Jump) -> Option<(f64, f64)>;
    /// Why strict physics rejects a jump with `value` against `tolerance`.
    fn reason(&self, value: f64, tolerance: f64) -> String;
    /// Whether the quarter-step re-simulation reports its own value of this figure too.
    fn resimulated(&self) -> bool {
        false
    }
    /// The order in which strict physics names failing checks (the lowest first).
    fn rank(&self) -> u32;
}

/// The longest contact-free run of a flight: the COM samples (time [s], x [m], z [m]) and its
/// velocity at the first sample, as the flight checks read it.
#[derive(Debug, Clone, Default)]
pub struct FlightRuns {
    longest: FlightRun,
    current: FlightRun,
}

/// One contact-free run.
#[derive(Debug, Clone, Default)]
pub struct FlightRun {
    /// (time [s], COM x [m], COM z [m]) per step.
    pub samples: Vec<(f64, f64, f64)>,
    /// The COM velocity at the first sample [m/s].
    pub v0: Option<[f64; 3]>,
}

impl FlightRuns {
    /// Record one iteration: a free-flight step extends the current run, any other step ends it.
    pub fn step(&mut self, s: &AuditStep<'_>) {
        if s.free_flight() {
            if self.current.samples.is_empty() {
                self.current.v0 = s.com_velocity;
            }
            self.current.samples.push((s.time, s.com[0], s.com[2]));
        } else if !self.current.samples.is_empty() {
            self.close();
        }
    }

    /// End the current run, keeping it if it is the longest so far (the first of equal lengths).
    fn close(&mut self) {
        if self.current.samples.len() > self.longest.samples.len() {
            self.longest = std::mem::take(&mut self.current);
        } else {
            self.current.samples.clear();
            self.current.v0 = None;
        }
    }

    /// The longest run of the episode.
    pub fn finish(&mut self) -> &FlightRun {
        self.close();
        &self.longest
    }
}

/// One figure of an audit: its check and its value (`None`: it does not exist for this jump).
#[derive(Clone, Copy)]
pub struct Figure {
    /// The check that measures it.
    pub check: &'static dyn Check,
    /// Its value.
    pub value: Option<f64>,
}

impl PartialEq for Figure {
    fn eq(&self, other: &Figure) -> bool {
        self.check.key() == other.check.key() && self.value == other.value
    }
}

impl std::fmt::Debug for Figure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {:?}", self.check.key(), self.value)
    }
}
