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
    /// Time of the forward pass the kinematics come from \[s\].
    pub time: f64,
    /// Whole-robot COM \[m\].
    pub com: [f64; 3],
    /// The two tip sites \[m\].
    pub tips: [[f64; 3]; 2],
    /// Whether any geom touches the floor (in the air phase; false otherwise).
    pub floor_contact: bool,
    /// Whether a contact with the floor carries force (in the air phase; false otherwise). A
    /// contact in the list may carry none: a foot separating from the floor at takeoff.
    pub floor_force: bool,
    /// Whether the phase machine is in the air after this iteration's update.
    pub in_air: bool,
    /// Whether the push-off is under way (between the start and takeoff).
    pub stance: bool,
    /// Positive actuator work of this iteration's step, as the reference counts it
    /// (dt·max(0, u·q̇) per hip, with the velocity read now) \[J\].
    pub work: f64,
    /// The hip angles now (left, right) \[rad\].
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
    pub(crate) fn free_flight(&self) -> bool {
        self.in_air && !self.floor_contact
    }
}

/// A phase event, with the kinetic + potential energy of the stale state (the state one step
/// before the iteration's) \[J\].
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

/// The longest contact-free run of a flight: the COM samples (time \[s\], x \[m\], z \[m\]) and its
/// velocity at the first sample, as the flight checks read it.
#[derive(Debug, Clone, Default)]
pub struct FlightRuns {
    longest: FlightRun,
    current: FlightRun,
}

/// One contact-free run.
#[derive(Debug, Clone, Default)]
pub(crate) struct FlightRun {
    /// (time \[s\], COM x \[m\], COM z \[m\]) per step.
    pub samples: Vec<(f64, f64, f64)>,
    /// The COM velocity at the first sample [m/s].
    pub v0: Option<[f64; 3]>,
}

impl FlightRuns {
    /// Record one iteration: a free-flight step extends the current run, any other step ends it.
    pub(crate) fn step(&mut self, s: &AuditStep<'_>) {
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
    pub(crate) fn finish(&mut self) -> &FlightRun {
        self.close();
        &self.longest
    }
}

/// The jump's flight: the longest run of air-phase steps in which nothing pushes on the floor
/// (no floor contact carries force; the first of equal runs). A run ends at the first step in
/// which a floor contact carries force again, or the phase machine leaves the air. Contact
/// carrying force, not contact in the list, separates the runs: at takeoff a foot that lets go
/// stays in the contact list for some steps, and one foot may still push for a few steps after
/// the takeoff the phase machine declares (its foot test reads the first foot contact only,
/// stage2-jump.md §6.2). A run a few steps long followed by a touch-down is a takeoff's
/// chatter, not the flight.
#[derive(Debug, Clone, Copy, Default)]
pub struct Flight {
    took_off: bool,
    longest: Option<Run>,
    current: Option<Run>,
}

/// One run of [`Flight`].
#[derive(Debug, Clone, Copy)]
struct Run {
    /// Time of its first step and of the step that ends it (or of its last, if the episode
    /// ends in the air) [s].
    t: (f64, f64),
    /// COM z at its first step and the highest COM z of the run [m].
    z: (f64, f64),
}

impl Flight {
    /// Record one iteration.
    pub(crate) fn step(&mut self, s: &AuditStep<'_>) {
        self.took_off |= matches!(s.event, Some(AuditEvent::Takeoff { .. }));
        let flying = s.in_air && !s.floor_force;
        match (&mut self.current, flying) {
            (None, true) => {
                self.current = Some(Run {
                    t: (s.time, s.time),
                    z: (s.com[2], s.com[2]),
                })
            }
            (Some(run), _) => {
                run.t.1 = s.time;
                if flying {
                    run.z.1 = run.z.1.max(s.com[2]);
                } else {
                    self.close();
                }
            }
            (None, false) => {}
        }
    }

    /// End the current run, keeping it if it is the longest so far.
    fn close(&mut self) {
        if let Some(run) = self.current.take() {
            let d = |r: &Run| r.t.1 - r.t.0;
            if self.longest.is_none_or(|l| d(&run) > d(&l)) {
                self.longest = Some(run);
            }
        }
    }

    /// The longest run, after the last step: `Some(None)` after a takeoff with no run at all,
    /// `None` without a takeoff.
    fn finish(&mut self) -> Option<Option<Run>> {
        self.close();
        self.took_off.then_some(self.longest)
    }

    /// How high the COM rose in the flight above its height at the flight's start \[m\]: 0 after
    /// a takeoff with no flight, `None` without a takeoff.
    pub(crate) fn rise(&mut self) -> Option<f64> {
        self.finish().map(|r| r.map_or(0.0, |r| r.z.1 - r.z.0))
    }

    /// How long the flight lasted, from its first step to the step that ends it \[s\]: 0 after a
    /// takeoff with no flight, `None` without a takeoff.
    pub(crate) fn duration(&mut self) -> Option<f64> {
        self.finish().map(|r| r.map_or(0.0, |r| r.t.1 - r.t.0))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// One iteration at `k` ms: COM height `z`, in the air phase or not, a floor contact
    /// carrying force or not, and the takeoff event at `takeoff`.
    fn at(k: usize, z: f64, in_air: bool, force: bool, takeoff: bool) -> AuditStep<'static> {
        AuditStep {
            time: k as f64 * 1e-3,
            com: [0.0, 0.0, z],
            tips: [[0.0; 3]; 2],
            floor_contact: in_air && force,
            floor_force: in_air && force,
            in_air,
            stance: false,
            work: 0.0,
            hip_q: [0.0; 2],
            ctrl: [0.0; 2],
            com_velocity: None,
            event: takeoff.then_some(AuditEvent::Takeoff { energy_j: 0.0 }),
            qvel: &[],
        }
    }

    #[test]
    fn the_flight_is_the_longest_force_free_run_of_the_air_phase() {
        let mut f = Flight::default();
        // Stance, takeoff at 10 with one step of chatter (10–11 free, a foot pushes at 12),
        // then a 1.5 m/s ballistic flight from 13 until a touch-down at 313.
        for k in 0..10 {
            f.step(&at(k, 0.3, false, false, false));
        }
        f.step(&at(10, 0.30, true, false, true));
        f.step(&at(11, 0.301, true, false, false));
        f.step(&at(12, 0.302, true, true, false));
        let z = |k: usize| {
            let t = (k - 13) as f64 * 1e-3;
            0.303 + 1.5 * t - 4.905 * t * t
        };
        for k in 13..313 {
            f.step(&at(k, z(k), true, false, false));
        }
        f.step(&at(313, z(313), true, true, false));
        f.step(&at(314, z(314), false, false, false));
        // Apex 1.5²/(2·9.81) = 0.1147 m above the flight's start, reached at 13 + 153 ms.
        let apex = (0..300).map(|i| z(13 + i)).fold(f64::MIN, f64::max);
        assert!((apex - 0.303 - 0.1147).abs() < 2e-4, "{apex}");
        assert!((f.rise().unwrap() - (apex - 0.303)).abs() < 1e-12);
        assert!((f.duration().unwrap() - 0.300).abs() < 1e-12);
    }

    #[test]
    fn a_takeoff_without_a_flight_rises_nothing_and_no_takeoff_has_no_figure() {
        let mut never = Flight::default();
        never.step(&at(0, 0.3, false, false, false));
        assert_eq!((never.rise(), never.duration()), (None, None));

        // The foot lets go while something still pushes on the floor, until the phase machine
        // lands: no step of the air phase is free of force.
        let mut dragged = Flight::default();
        dragged.step(&at(5, 0.3, true, true, true));
        dragged.step(&at(6, 0.29, true, true, false));
        dragged.step(&at(7, 0.28, false, false, false));
        assert_eq!((dragged.rise(), dragged.duration()), (Some(0.0), Some(0.0)));

        // A token hop while falling: three free steps, the COM going down.
        let mut token = Flight::default();
        token.step(&at(5, 0.30, true, false, true));
        token.step(&at(6, 0.299, true, false, false));
        token.step(&at(7, 0.297, true, false, false));
        token.step(&at(8, 0.294, true, true, false));
        assert_eq!(token.rise(), Some(0.0));
        assert!((token.duration().unwrap() - 0.003).abs() < 1e-12);
    }
}
