//! The jump's phases as a state machine (stage2-jump.md §6.3): what an iteration reads, the
//! phase changes it makes and the figures recorded as the phases pass. It reads nothing of
//! MuJoCo; [`super::episode`] feeds it one [`Reading`] per control iteration.

use super::jump::{Jump, Phase};

/// What one iteration reads first (stage2-jump.md §6.1): the contact flag from the previous
/// step's forward pass and the base's slide joints now.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reading {
    /// The foot-floor contact flag ([`on_ground`]).
    pub(super) ground: bool,
    /// Base vertical velocity (slide_z) [m/s].
    pub(super) vz: f64,
    /// Base x (slide_x) [m].
    pub(super) x: f64,
    /// Base z relative to the start height (slide_z) [m].
    pub(super) z: f64,
    /// The lower foot's height above the floor in the previous step's forward pass (the state
    /// the contact flag describes, one step behind `x`) [m]: negative inside the floor.
    pub(super) clearance: f64,
}

/// A change the phase machine made in one iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Switch {
    /// The push-off started.
    Start,
    /// The feet left the floor.
    Takeoff,
    /// The falling robot touched the floor.
    Landing,
    /// The jump is complete (the iteration after touch-down).
    Done,
}

/// The jump's phase state machine (stage2-jump.md §6.3) and the figures it records as the
/// phases pass. It reads nothing but the [`Reading`]s it is given.
#[derive(Debug, Clone)]
pub(super) struct PhaseMachine {
    /// Whether the jump is under way: from the start to completion.
    pub(super) started: bool,
    /// Whether the jump completed (touch-down and one more ground iteration).
    pub(super) completed: bool,
    /// The phase after the last update.
    pub(super) phase: Phase,
    /// Positive mechanical energy of the push-off so far [J].
    pub(super) energy: f64,
    /// Base x at the start [m], for the distance.
    x_start: f64,
    /// Highest base z since the start [m].
    z_max: f64,
    /// Whether the distance is taken at the touch-down itself, interpolated inside its step
    /// ([`PhaseMachine::timed`]), rather than at the iteration after it (the reference).
    timed_touchdown: bool,
    /// The previous iteration's base x [m]: the x of the state its successor's contact flag
    /// and clearance describe.
    x_prev: f64,
    /// The previous iteration's (clearance, base x of that state) in the air, for the
    /// touch-down's interpolation.
    air_prev: Option<(f64, f64)>,
    /// Base x at the touch-down, interpolated (when `timed_touchdown`) [m].
    x_touchdown: Option<f64>,
    /// The figures recorded so far: the iterations of the phase changes, and the distance,
    /// energy and height at completion (zero until then; [`Jump::NONE`]'s if the jump never
    /// completes, set by [`EpisodeState::finish`]).
    pub(super) jump: Jump,
}

impl PhaseMachine {
    /// Standing on the ground, nothing recorded; the distance taken as the reference takes it
    /// (base x at the iteration after the touch-down).
    pub(super) fn new() -> PhaseMachine {
        PhaseMachine {
            started: false,
            completed: false,
            phase: Phase::Ground,
            energy: 0.0,
            x_start: 0.0,
            z_max: 0.0,
            timed_touchdown: false,
            x_prev: 0.0,
            air_prev: None,
            x_touchdown: None,
            jump: Jump {
                distance_m: 0.0,
                energy_j: 0.0,
                height_m: 0.0,
                ..Jump::NONE
            },
        }
    }

    /// As [`PhaseMachine::new`], with the distance taken at the touch-down itself (strict
    /// physics): the base x where the lower foot's clearance crosses zero, interpolated
    /// linearly between the last state in the air and the first in contact. The reference's
    /// distance is the base x one iteration after the step that found the contact, so it moves
    /// in whole steps (about 1 mm at 1 m/s) as a design's touch-down crosses a step's
    /// boundary; a search's local CMA-ES then ranks its candidates partly by which step their
    /// landing fell on (docs/search.md, "The cost's resolution"). Timed inside the step, the
    /// distance is a continuous function of the design. It is shorter than the reference's
    /// by what the base moves in the two to three steps after the touch-down.
    pub(super) fn timed() -> PhaseMachine {
        PhaseMachine {
            timed_touchdown: true,
            ..PhaseMachine::new()
        }
    }

    /// Update the phase from iteration `iteration`'s reading `now`. The jump starts on the
    /// ground when the floor pushes the body up, or at the first ground contact if
    /// `start_on_contact`.
    pub(super) fn update(
        &mut self,
        iteration: usize,
        now: &Reading,
        start_on_contact: bool,
    ) -> Option<Switch> {
        let switch = self.switch(iteration, now, start_on_contact);
        if self.phase == Phase::Air {
            self.air_prev = Some((now.clearance, self.x_prev));
        }
        self.x_prev = now.x;
        switch
    }

    /// The phase change of [`PhaseMachine::update`].
    fn switch(
        &mut self,
        iteration: usize,
        now: &Reading,
        start_on_contact: bool,
    ) -> Option<Switch> {
        if now.ground {
            // The reference starts when the floor pushes the body up (vz > 0): its feet start
            // 3 cm inside the floor, and that push is what starts its jump (stage2-jump.md
            // §5.4, kept as published). Standing on the floor, nothing pushes, and the jump
            // starts at the first step the feet touch it.
            if !self.started && (now.vz > 0.0 || start_on_contact) {
                self.start(iteration, now);
                Some(Switch::Start)
            } else if self.started && self.phase == Phase::Air && now.vz < 0.0 {
                self.phase = Phase::Landing;
                self.jump.landing_step = iteration;
                self.x_touchdown = self.touchdown_x(now);
                Some(Switch::Landing)
            } else if self.started && self.phase == Phase::Landing {
                self.complete(iteration, now);
                Some(Switch::Done)
            } else {
                None
            }
        } else if self.started && self.phase == Phase::GroundContact {
            self.phase = Phase::Air;
            self.jump.takeoff_step = iteration;
            Some(Switch::Takeoff)
        } else {
            if self.started && self.phase == Phase::Air {
                self.z_max = self.z_max.max(now.z);
            }
            None
        }
    }

    /// The push-off starts at iteration `iteration`.
    fn start(&mut self, iteration: usize, now: &Reading) {
        self.started = true;
        self.phase = Phase::GroundContact;
        self.energy = 0.0;
        self.x_start = now.x;
        self.z_max = now.z;
        self.air_prev = None;
        self.x_touchdown = None;
        self.jump.start_step = iteration;
    }

    /// Whether an iteration whose contact flag is `ground` needs its reading's clearance: in a
    /// timed jump, from the takeoff iteration (on the push-off, off the ground) through the
    /// air to the touch-down's. Elsewhere it is not read, so the episode does not compute it.
    pub(super) fn reads_clearance(&self, ground: bool) -> bool {
        self.timed_touchdown
            && self.started
            && (self.phase == Phase::Air || (self.phase == Phase::GroundContact && !ground))
    }

    /// The base x at the touch-down found by reading `now` (timed physics only): between the
    /// last state in the air (clearance c0 > 0 at x0) and the state now in contact (c1 at the
    /// previous iteration's x), at the fraction c0 / (c0 − c1) of the step, clamped to the
    /// step. Without a state in the air before it, the contact's own state.
    fn touchdown_x(&self, now: &Reading) -> Option<f64> {
        if !self.timed_touchdown {
            return None;
        }
        let x1 = self.x_prev;
        Some(match self.air_prev {
            Some((c0, x0)) if c0 > now.clearance => {
                let f = (c0 / (c0 - now.clearance)).clamp(0.0, 1.0);
                x0 + f * (x1 - x0)
            }
            _ => x1,
        })
    }

    /// The jump completes at iteration `iteration`: its figures, and back to the ground.
    fn complete(&mut self, iteration: usize, now: &Reading) {
        self.completed = true;
        self.jump.distance_m = self.x_touchdown.unwrap_or(now.x) - self.x_start;
        self.jump.energy_j = self.energy;
        self.jump.height_m = self.z_max;
        self.jump.done_step = iteration;
        self.started = false;
        self.phase = Phase::Ground;
    }

    /// Whether the iteration reading `now` pushes off upward (its work counts as the jump's
    /// energy).
    pub(super) fn pushing_off(&self, now: &Reading) -> bool {
        self.started && now.ground && now.vz > 0.0 && self.phase != Phase::Landing
    }

    /// Whether the robot is in the air phase.
    pub(super) fn in_air(&self) -> bool {
        self.started && self.phase == Phase::Air
    }

    /// Whether the push-off is under way (between the start and takeoff).
    pub(super) fn in_stance(&self) -> bool {
        self.started && self.phase == Phase::GroundContact
    }

    /// The energy the trajectory shows: the push-off's so far once the jump started, else 0.
    pub(super) fn shown_energy(&self) -> f64 {
        if self.started || self.completed {
            self.energy
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_phase_machine_walks_a_jump_through_its_phases() {
        use Phase::{Air, Ground, GroundContact, Landing};
        let at = |ground, vz, x, z| Reading {
            ground,
            vz,
            x,
            z,
            clearance: if ground { -1e-3 } else { 0.05 },
        };
        let mut p = PhaseMachine::new();
        // Standing still does not start the reference's jump; it starts standing on the floor.
        assert_eq!(
            p.clone().update(1, &at(true, 0.0, 0.0, 0.0), true),
            Some(Switch::Start)
        );
        let run = [
            (at(true, 0.0, 0.0, 0.0), None, Ground),
            (at(true, 0.5, 0.1, -0.1), Some(Switch::Start), GroundContact),
            (at(true, 0.8, 0.2, 0.0), None, GroundContact),
            (at(false, 1.0, 0.3, 0.3), Some(Switch::Takeoff), Air),
            (at(false, 0.1, 0.4, 0.25), None, Air),
            (at(false, -1.0, 0.5, 0.1), None, Air),
            (at(true, -0.5, 0.6, 0.0), Some(Switch::Landing), Landing),
            (at(true, 0.0, 0.7, 0.0), Some(Switch::Done), Ground),
        ];
        let mut pushing = Vec::new();
        for (k, (now, switch, phase)) in run.iter().enumerate() {
            assert_eq!(p.update(k + 1, now, false), *switch, "iteration {}", k + 1);
            assert_eq!(p.phase, *phase, "iteration {}", k + 1);
            if p.pushing_off(now) {
                pushing.push(k + 1);
                p.energy += 1.5;
            }
        }
        assert_eq!(pushing, [2, 3]);
        let j = p.jump;
        assert!(p.completed && !p.started);
        assert_eq!(
            (j.start_step, j.takeoff_step, j.landing_step, j.done_step),
            (2, 4, 7, 8)
        );
        assert!((j.distance_m - 0.6).abs() < 1e-12, "{j:?}");
        assert!((j.energy_j - 3.0).abs() < 1e-12, "{j:?}");
        // The highest of the air iterations after takeoff's (stage2-jump.md §6.3: the takeoff
        // iteration only switches the phase).
        assert!((j.height_m - 0.25).abs() < 1e-12, "{j:?}");
        assert!((p.shown_energy() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_timed_touchdown_is_interpolated_inside_its_step() {
        // Clearance and x as an episode reads them: the clearance describes the state one
        // iteration behind the x read with it.
        let at = |ground, vz, x, clearance| Reading {
            ground,
            vz,
            x,
            z: 0.05,
            clearance,
        };
        let run = [
            at(true, 0.5, 0.1, -1e-3),
            at(false, 1.0, 0.3, 0.02),
            at(false, -0.5, 0.4, 0.03),
            // The state at x 0.4 is 1 cm above the floor, ...
            at(false, -1.0, 0.5, 0.01),
            // ... the state at x 0.5 is 3 cm inside it: the touch-down a quarter of the way,
            // at x 0.425.
            at(true, -0.5, 0.6, -0.03),
            at(true, 0.0, 0.7, -0.03),
        ];
        for (mut p, want) in [(PhaseMachine::new(), 0.6), (PhaseMachine::timed(), 0.325)] {
            for (k, now) in run.iter().enumerate() {
                p.update(k + 1, now, true);
            }
            assert!(p.completed);
            assert!(
                (p.jump.distance_m - want).abs() < 1e-12,
                "{}",
                p.jump.distance_m
            );
        }
    }
}
