//! One jump episode (stage2-jump.md §6): the loop with the reference's data-staleness rules,
//! the ground-contact flag, the phase state machine, the controllers, saturation and efficiency,
//! and the positive-power energy, audited as it runs ([`super::audit`]). The model and its ids
//! come from [`super::built`], the start pose from the design; what the episode produces is in
//! [`super::jump`]. The cost of the result is [`super::cost`]'s business, above this file.

use serde::{Deserialize, Serialize};

use super::audit::{Audit, AuditEvent, AuditStep, Auditor};
use super::built::{BuiltModel, ModelIds, ModelVariation};
use super::dc_motor::{DcMotor, Drive, Meter, MotorStep};
use super::error::SimError;
use super::jump::{Frame, Jump, StepRecord, MAX_STEPS};
use super::phases::{PhaseMachine, Reading, Switch};
use crate::controller::{StanceController, StanceInput};
use crate::design::ResolvedDesign;
use crate::mjcf::five_bar::FOOT_RADIUS;
use crate::mujoco::{self, Data};

/// PD hold of a hip angle: τ = kp·(q* − q) − kd·q̇ (stage2-jump.md §6.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PdHold {
    /// Proportional gain [N·m/rad].
    pub kp: f64,
    /// Derivative gain [N·m·s/rad].
    pub kd: f64,
}

impl PdHold {
    /// The reference's gains on the ground and in the air (canonical path): 300 / 30.
    pub(crate) const REFERENCE: PdHold = PdHold {
        kp: 300.0,
        kd: 30.0,
    };

    /// Torque for one hip.
    pub(crate) fn torque(&self, target: f64, q: f64, qdot: f64) -> f64 {
        self.kp * (target - q) - self.kd * qdot
    }
}

/// Per-side actuator limits used by the episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HipLimits {
    /// τmax per side [N·m] (before efficiency).
    pub torque_limit: [f64; 2],
    /// Efficiency per side [-].
    pub efficiency: [f64; 2],
    /// The motors behind the hips (their figures are always reported; they clip the controls
    /// when `drive` is [`Drive::DcMotor`]).
    pub motors: [DcMotor; 2],
    /// How the hips are driven.
    pub drive: Drive,
}

/// Everything one episode needs besides the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSetup {
    /// Initial joint angles [q1_l, q2_l, q1_r, q2_r].
    pub pose: [f64; 4],
    /// Hip limits.
    pub limits: HipLimits,
    /// PD hold on the ground (before the start).
    pub pd_ground: PdHold,
    /// PD hold in the air.
    pub pd_air: PdHold,
    /// MuJoCo steps per control iteration, the control held over them (1: the reference; the
    /// timestep audit uses 4 on a model with a quarter of the time step).
    pub substeps: usize,
    /// Control periods between computing a control and applying it (0: the reference).
    pub control_delay: usize,
    /// Whether the jump starts at the first step the feet touch the floor (the robot placed on
    /// the floor, [`ModelVariation::feet_on_floor`]) rather than when the floor first pushes
    /// the body up (the reference, whose feet start inside the floor).
    /// Standing on the floor, the jump's distance is also taken at the touch-down,
    /// interpolated inside its step, rather than at the iteration after it
    /// (`PhaseMachine::timed` in `src/sim/phases.rs`).
    pub start_on_contact: bool,
}

impl EpisodeSetup {
    /// The reference set-up for a resolved design (IK start pose, PD 300/30 everywhere).
    pub(crate) fn for_design(d: &ResolvedDesign) -> Result<EpisodeSetup, SimError> {
        Ok(EpisodeSetup {
            pose: d.start_pose()?,
            limits: HipLimits {
                torque_limit: [d.left.torque_limit_nm, d.right.torque_limit_nm],
                efficiency: [d.left.efficiency, d.right.efficiency],
                motors: [DcMotor::of(&d.left), DcMotor::of(&d.right)],
                drive: Drive::Ideal,
            },
            pd_ground: PdHold::REFERENCE,
            pd_air: PdHold::REFERENCE,
            substeps: 1,
            control_delay: 0,
            start_on_contact: false,
        })
    }
}

/// Result of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// The figures of the jump (distance, energy and height as [`Jump::NONE`] if none was
    /// completed: [`Jump::completed`]).
    #[serde(flatten)]
    pub jump: Jump,
    /// The physics audit.
    pub audit: Audit,
    /// How much of its `mjData` the episode used (not an output: for sizing the model).
    #[serde(skip)]
    pub footprint: Footprint,
}

/// The room an episode's `mjData` had and the most of it the episode used: the scratch stack
/// (mjtNums), the constraint rows and the contacts. The MJCF sizes them (`src/mjcf/five_bar.rs`);
/// `fivebar bench --footprint` measures the use over many designs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Footprint {
    /// `nstack`.
    pub nstack: usize,
    /// `maxuse_stack`.
    pub maxuse_stack: usize,
    /// `njmax`.
    pub njmax: usize,
    /// `maxuse_efc`.
    pub maxuse_efc: usize,
    /// `nconmax`.
    pub nconmax: usize,
    /// `maxuse_con`.
    pub maxuse_con: usize,
}

impl Footprint {
    /// The sizes of `data`'s model and what `data` used since it was made or reset.
    pub(crate) fn of(data: &Data<'_>) -> Footprint {
        let m = data.model();
        Footprint {
            nstack: m.nstack(),
            maxuse_stack: data.maxuse_stack(),
            njmax: m.njmax(),
            maxuse_efc: data.maxuse_efc(),
            nconmax: m.nconmax(),
            maxuse_con: data.maxuse_con(),
        }
    }
}

/// A design ready to jump: its built model, the episode set-up and its stance controller.
pub(crate) struct Episode {
    /// The compiled (patched) model and its ids.
    pub built: BuiltModel,
    /// Episode set-up.
    pub setup: EpisodeSetup,
    /// The stance law of the design's controller.
    pub controller: Box<dyn StanceController>,
}

impl Episode {
    /// The reference model and episode of `d` (stage2-jump.md). Returns the episode and the MJCF
    /// text it was built from.
    #[cfg(test)]
    pub(crate) fn new(name: &str, d: &ResolvedDesign) -> Result<(Episode, String), SimError> {
        Self::with_variation(name, d, &ModelVariation::REFERENCE)
    }

    /// The model and the episode of `d` varied by `v` (the reference's when `v` is
    /// [`ModelVariation::REFERENCE`], bit for bit): a time step `v.substeps` times finer with the
    /// control held over as many steps, a control delay, and the model-side changes of
    /// [`ModelVariation::apply`].
    pub(crate) fn with_variation(
        name: &str,
        d: &ResolvedDesign,
        v: &ModelVariation,
    ) -> Result<(Episode, String), SimError> {
        let mut setup = EpisodeSetup::for_design(d)?;
        setup.substeps = v.substeps.max(1);
        setup.control_delay = v.control_delay;
        setup.limits.drive = v.drive;
        setup.start_on_contact = v.feet_on_floor;
        let (built, xml) = BuiltModel::with_variation(name, d, v)?;
        Ok((
            Episode {
                built,
                setup,
                controller: d.design.controller.stance(),
            },
            xml,
        ))
    }

    /// Run one episode on fresh data.
    pub fn run(&self, trace: Option<&mut Vec<StepRecord>>) -> Result<EpisodeResult, SimError> {
        self.run_on(&mut Data::new(&self.built.model)?, trace)
    }

    /// Run one episode on `data` of this episode's model (reset first), which the caller may
    /// reuse or inspect afterwards.
    pub(crate) fn run_on(
        &self,
        data: &mut Data<'_>,
        trace: Option<&mut Vec<StepRecord>>,
    ) -> Result<EpisodeResult, SimError> {
        run_episode(
            data,
            &self.built.ids,
            &self.setup,
            self.controller.as_ref(),
            trace,
        )
    }
}

/// Foot-floor contact flag (stage2-jump.md §6.2): the first contact between the floor and a
/// foot, and whether any of its first three force components is non-zero.
fn on_ground(d: &Data<'_>, ids: &ModelIds) -> Result<bool, mujoco::Error> {
    for i in 0..d.ncon() {
        let c = d.contact(i);
        let pair =
            |a: usize, b: usize| (c.geom1 == a && c.geom2 == b) || (c.geom1 == b && c.geom2 == a);
        if pair(ids.floor, ids.feet[0]) || pair(ids.floor, ids.feet[1]) {
            let f = d.contact_force(i)?;
            return Ok(f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0);
        }
    }
    Ok(false)
}

/// Whether any geom touches the floor (any contact of the floor geom in the contact list).
fn floor_contact(d: &Data<'_>, ids: &ModelIds) -> bool {
    (0..d.ncon()).any(|i| {
        let c = d.contact(i);
        c.geom1 == ids.floor || c.geom2 == ids.floor
    })
}

/// Whether a contact with the floor carries force (one in the list may not: a geom separating
/// from it).
fn floor_pushes(d: &Data<'_>, ids: &ModelIds) -> Result<bool, mujoco::Error> {
    for i in 0..d.ncon() {
        let c = d.contact(i);
        if c.geom1 == ids.floor || c.geom2 == ids.floor {
            let f = d.contact_force(i)?;
            if f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0 {
                return Ok(true);
            }
        }
    }
    Ok(false)
}

/// Kinetic + potential energy of the state the last forward pass describes [J]: Σ m·(−g)·x_com
/// over the bodies, plus ½ q̇ᵀ M q̇ with that pass's inertia matrix and `qvel`, its velocities.
fn mechanical_energy(d: &Data<'_>, qvel: &[f64]) -> Result<f64, mujoco::Error> {
    let m = d.model();
    let g = m.gravity();
    let potential: f64 = m
        .body_mass()
        .iter()
        .enumerate()
        .map(|(b, &mass)| {
            let p = d.xipos(b);
            -mass * (g[0] * p[0] + g[1] * p[1] + g[2] * p[2])
        })
        .sum();
    let mv = d.mul_m(qvel)?;
    let kinetic = 0.5 * mv.iter().zip(qvel).map(|(a, b)| a * b).sum::<f64>();
    Ok(potential + kinetic)
}

/// The side-view positions of the last forward pass.
fn frame(d: &Data<'_>, ids: &ModelIds) -> Frame {
    let xz = |p: [f64; 3]| [p[0], p[2]];
    Frame {
        hips: ids.thighs.map(|b| xz(d.xpos(b))),
        knees: ids.shanks.map(|b| xz(d.xpos(b))),
        tips: ids.tips.map(|s| xz(d.site_xpos(s))),
        com: xz(d.subtree_com(0)),
    }
}

/// Run one jump episode on `data` (which is reset first). If `trace` is given, one
/// [`StepRecord`] per iteration is appended to it.
pub(crate) fn run_episode(
    data: &mut Data<'_>,
    ids: &ModelIds,
    setup: &EpisodeSetup,
    controller: &dyn StanceController,
    trace: Option<&mut Vec<StepRecord>>,
) -> Result<EpisodeResult, SimError> {
    let mut state = EpisodeState::start(data, ids, setup, controller, trace);
    while state.step()? {}
    Ok(state.finish())
}

// The loop's first step runs unconditionally (`step` reports whether another follows).
const _: () = assert!(MAX_STEPS > 0);

/// What one iteration applied, for the audit and the trajectory.
#[derive(Debug, Clone, Copy)]
struct Applied {
    /// The hip controls written to `ctrl` (left, right) [N·m].
    ctrl: [f64; 2],
    /// The hip speeds they were applied at (left, right) [rad/s].
    hip_speed: [f64; 2],
    /// What the controls ask of the motors (left, right).
    motor: [MotorStep; 2],
    /// Positive actuator work of the control period, as the reference counts it [J].
    work: f64,
    /// Whether the phase machine is in the air after this iteration's update.
    in_air: bool,
}

/// One episode under way: the data it steps and everything the loop carries from one control
/// period to the next. [`EpisodeState::start`] resets the data, [`EpisodeState::step`] runs one
/// control iteration (stage2-jump.md §6.1's steps, with the audit and the trajectory between
/// writing ctrl and stepping), [`EpisodeState::finish`] turns the state into the result. The
/// buffers of the episode's own work in a step (the Jacobians, the stale velocities, the delay
/// line) are allocated at the start; what a step still allocates is the mass-matrix product of
/// the mechanical energy in the start and takeoff iterations, and the growth of the audit's
/// flight samples and of the trajectory.
struct EpisodeState<'a, 'm> {
    /// The episode's `mjData`: reset at the start, stepped `substeps` times per period, and
    /// read for the footprint at the end.
    data: &'a mut Data<'m>,
    /// The ids of the model's joints, bodies, sites and actuators.
    ids: &'a ModelIds,
    /// The start pose, limits, PD holds, substeps and control delay.
    setup: &'a EpisodeSetup,
    /// The stance law during the push-off.
    controller: &'a dyn StanceController,
    /// The trajectory being recorded (one [`StepRecord`] per iteration), if asked for.
    trace: Option<&'a mut Vec<StepRecord>>,
    /// MuJoCo steps per control period (at least 1).
    substeps: usize,
    /// The control period: the reference's 1 ms step, or the substeps of a finer model [s].
    dt: f64,
    /// The model's time step [s]: the stale forward pass is one step behind `data.time()`.
    step_dt: f64,
    /// The `qpos` addresses of the hips (left, right).
    hip_q: [usize; 2],
    /// The dofs of the hips (left, right).
    hip_v: [usize; 2],
    /// Scratch for the tip sites' translational Jacobians (left, right), 3 × nv each, filled
    /// for the stance law.
    jac: [Vec<f64>; 2],
    /// The number of the iteration under way (1-based; 0 before the first).
    iteration: usize,
    /// The phase machine and the jump's figures.
    phases: PhaseMachine,
    /// The controls computed but not yet applied, oldest first (`control_delay` of them; zeros
    /// before the first computed control).
    delayed: std::collections::VecDeque<[f64; 2]>,
    /// The motors' electrical bookkeeping.
    meter: Meter,
    /// The push-off's electrical energy, taken from the meter when the jump completes [J].
    push_off_electrical: Option<f64>,
    /// The audit checks' measurements.
    auditor: Auditor,
    /// Whether the last iteration was a contact-free flight step (a new run of them starts a
    /// ballistic flight for the audit).
    was_free: bool,
    /// The velocities of the state the stale kinematics describe (the previous iteration's),
    /// for the mechanical energy at the start and at takeoff.
    prev_qvel: Vec<f64>,
}

impl<'a, 'm> EpisodeState<'a, 'm> {
    /// Reset `data` to the start pose and set up the loop's state.
    fn start(
        data: &'a mut Data<'m>,
        ids: &'a ModelIds,
        setup: &'a EpisodeSetup,
        controller: &'a dyn StanceController,
        trace: Option<&'a mut Vec<StepRecord>>,
    ) -> EpisodeState<'a, 'm> {
        let model = data.model();
        let nv = model.nv();
        let substeps = setup.substeps.max(1);
        let hip_v = [ids.joint_dof[0], ids.joint_dof[2]];
        let armature = hip_v.map(|v| model.dof_armature()[v]);
        // Room for the control pushed before the oldest is taken off.
        let mut delayed = std::collections::VecDeque::with_capacity(setup.control_delay + 1);
        delayed.extend(std::iter::repeat_n([0.0; 2], setup.control_delay));
        let state = EpisodeState {
            substeps,
            dt: model.timestep() * substeps as f64,
            step_dt: model.timestep(),
            hip_q: [ids.joint_qpos[0], ids.joint_qpos[2]],
            hip_v,
            jac: [vec![0.0; 3 * nv], vec![0.0; 3 * nv]],
            iteration: 0,
            phases: if setup.start_on_contact {
                PhaseMachine::timed()
            } else {
                PhaseMachine::new()
            },
            delayed,
            meter: Meter::new(&setup.limits.motors, armature),
            push_off_electrical: None,
            auditor: Auditor::new(model.gravity()),
            was_free: false,
            prev_qvel: vec![0.0; nv],
            data,
            ids,
            setup,
            controller,
            trace,
        };
        state.data.reset();
        for (k, &adr) in ids.joint_qpos.iter().enumerate() {
            state.data.qpos_mut()[adr] = setup.pose[k];
        }
        // No mj_forward here: the reference's first iteration sees no contacts and zero
        // kinematics.
        state
    }

    /// Run one control iteration; whether the episode goes on (the jump is not complete and
    /// the iterations are not used up).
    fn step(&mut self) -> Result<bool, SimError> {
        self.iteration += 1;
        // a. read (contacts, positions and Jacobians are from the previous step's forward pass)
        let now = self.read()?;
        // b. phase state machine
        let event = self.switch_phase(&now)?;
        // c. torques
        let asked = self.control(&now)?;
        let hip_speed = self.hip_speeds();
        let ctrl = self.drive(asked, hip_speed);
        // d. ctrl and energy
        let applied = self.apply(&now, ctrl, hip_speed);
        // e. audit and trajectory
        self.audit(&applied, event)?;
        self.record(&now, &applied);
        // f. one control period
        for _ in 0..self.substeps {
            self.data.step()?;
        }
        Ok(!self.phases.completed && self.iteration < MAX_STEPS)
    }

    /// a. The contact flag and the base's slide joints.
    fn read(&self) -> Result<Reading, SimError> {
        let (d, ids) = (&*self.data, self.ids);
        let ground = on_ground(d, ids)?;
        // The feet's clearance only where a timed touch-down reads it (NaN elsewhere).
        let clearance = if self.phases.reads_clearance(ground) {
            ids.tips
                .map(|t| d.site_xpos(t)[2])
                .into_iter()
                .fold(f64::INFINITY, f64::min)
                - FOOT_RADIUS
        } else {
            f64::NAN
        };
        Ok(Reading {
            ground,
            vz: d.qvel()[ids.slide_z_dof],
            x: d.qpos()[ids.slide_x],
            z: d.qpos()[ids.slide_z],
            clearance,
        })
    }

    /// b. Update the phase machine; the audit's event of the start or takeoff (with the
    /// mechanical energy of the stale state). At takeoff the meter keeps the rotors' energy, at
    /// completion the push-off's electrical energy.
    fn switch_phase(&mut self, now: &Reading) -> Result<Option<AuditEvent>, SimError> {
        let switch = self
            .phases
            .update(self.iteration, now, self.setup.start_on_contact);
        Ok(match switch {
            Some(Switch::Start) => Some(AuditEvent::Start {
                energy_j: mechanical_energy(self.data, &self.prev_qvel)?,
            }),
            Some(Switch::Takeoff) => {
                let energy_j = mechanical_energy(self.data, &self.prev_qvel)?;
                self.meter.takeoff(self.hip_speeds());
                Some(AuditEvent::Takeoff { energy_j })
            }
            Some(Switch::Done) => {
                self.push_off_electrical = Some(self.meter.push_off_energy());
                None
            }
            Some(Switch::Landing) | None => None,
        })
    }

    /// c. The hip torques to apply now: the stance law while pushing off on the ground, the PD
    /// hold of the start pose otherwise; clamped to τmax, times the efficiency, and with a
    /// control delay the one computed `control_delay` periods ago (zero before the first).
    fn control(&mut self, now: &Reading) -> Result<[f64; 2], SimError> {
        let raw = if now.ground && self.phases.started {
            self.stance_torques()?
        } else {
            self.pd_torques(now.ground)
        };
        let lim = &self.setup.limits;
        let tau = [0, 1].map(|s| raw[s].clamp(-lim.torque_limit[s], lim.torque_limit[s]));
        let computed = [0, 1].map(|s| lim.efficiency[s] * tau[s]);
        Ok(if self.setup.control_delay == 0 {
            computed
        } else {
            self.delayed.push_back(computed);
            self.delayed.pop_front().unwrap_or([0.0; 2])
        })
    }

    /// The stance law's torques, from the stale tip positions and Jacobians.
    fn stance_torques(&mut self) -> Result<[f64; 2], SimError> {
        let (d, ids) = (&*self.data, self.ids);
        let [jac_l, jac_r] = &mut self.jac;
        d.jac_site(ids.tips[0], jac_l)?;
        d.jac_site(ids.tips[1], jac_r)?;
        let input = StanceInput {
            left_tip: d.site_xpos(ids.tips[0]),
            right_tip: d.site_xpos(ids.tips[1]),
            base: d.xipos(ids.base),
            jac_left: jac_l,
            jac_right: jac_r,
            qvel: d.qvel(),
            hip_dofs: self.hip_v,
        };
        Ok(self.controller.stance_torques(&input))
    }

    /// The PD hold of the start pose's hip angles (the ground's gains or the air's).
    fn pd_torques(&self, ground: bool) -> [f64; 2] {
        let setup = self.setup;
        let pd = if ground {
            setup.pd_ground
        } else {
            setup.pd_air
        };
        let targets = [setup.pose[0], setup.pose[2]];
        let (q, v) = (self.data.qpos(), self.data.qvel());
        [0, 1].map(|s| pd.torque(targets[s], q[self.hip_q[s]], v[self.hip_v[s]]))
    }

    /// The hips' speeds now (left, right) [rad/s].
    fn hip_speeds(&self) -> [f64; 2] {
        let v = self.data.qvel();
        [v[self.hip_v[0]], v[self.hip_v[1]]]
    }

    /// The controls the drive gives for `asked` at the hip speeds `hip_speed`: the motors give
    /// what they can at those speeds (strict physics); the ideal source gives what is asked.
    fn drive(&self, asked: [f64; 2], hip_speed: [f64; 2]) -> [f64; 2] {
        let lim = &self.setup.limits;
        match lim.drive {
            Drive::Ideal => asked,
            // Within the model's ctrlrange (η·τmax) too, as MuJoCo applies it: it binds only
            // where the load overdrives a motor, which strict physics rejects.
            Drive::DcMotor => [0, 1].map(|s| {
                let range = lim.efficiency[s] * lim.torque_limit[s];
                lim.motors[s]
                    .clip(asked[s], hip_speed[s])
                    .tau
                    .clamp(-range, range)
            }),
        }
    }

    /// d. Write the controls; count their positive mechanical power while pushing off upward
    /// as the jump's energy, and meter what the period asks of the motors.
    fn apply(&mut self, now: &Reading, ctrl: [f64; 2], hip_speed: [f64; 2]) -> Applied {
        for (s, &u) in ctrl.iter().enumerate() {
            self.data.ctrl_mut()[self.ids.motors[s]] = u;
        }
        let (dt, qd) = (self.dt, hip_speed);
        let work = dt * (ctrl[0] * qd[0]).max(0.0) + dt * (ctrl[1] * qd[1]).max(0.0);
        let push_off = self.phases.pushing_off(now);
        if push_off {
            self.phases.energy += work;
        }
        let in_air = self.phases.in_air();
        let motors = &self.setup.limits.motors;
        let motor: [MotorStep; 2] = [0, 1].map(|s| motors[s].step(ctrl[s], qd[s]));
        self.meter.record(motors, &motor, qd, dt, push_off, in_air);
        Applied {
            ctrl,
            hip_speed,
            motor,
            work,
            in_air,
        }
    }

    /// e. Hand the audit this iteration: the stale forward pass describes the state one step
    /// back.
    fn audit(&mut self, applied: &Applied, event: Option<AuditEvent>) -> Result<(), SimError> {
        let in_air = applied.in_air;
        let floor = in_air && floor_contact(self.data, self.ids);
        let floor_force = floor && floor_pushes(self.data, self.ids)?;
        let free = in_air && !floor;
        // A contact-free run of the flight starts: its COM velocity starts the ballistic flight.
        let com_velocity = if free && !self.was_free {
            Some(self.data.subtree_linvel(0)?)
        } else {
            None
        };
        self.was_free = free;
        let (d, ids) = (&*self.data, self.ids);
        self.auditor.step(&AuditStep {
            time: d.time() - self.step_dt,
            com: d.subtree_com(0),
            tips: ids.tips.map(|s| d.site_xpos(s)),
            floor_contact: floor,
            floor_force,
            in_air,
            stance: self.phases.in_stance(),
            work: applied.work,
            hip_q: self.hip_q.map(|a| d.qpos()[a]),
            ctrl: applied.ctrl,
            com_velocity,
            event,
            qvel: d.qvel(),
        });
        self.prev_qvel.copy_from_slice(d.qvel());
        Ok(())
    }

    /// e. Append this iteration's row to the trajectory, if one is recorded.
    fn record(&mut self, now: &Reading, applied: &Applied) {
        let Some(t) = self.trace.as_deref_mut() else {
            return;
        };
        let (d, ids) = (&*self.data, self.ids);
        let q = d.qpos();
        t.push(StepRecord {
            step: self.iteration,
            time: d.time(),
            x: now.x,
            z: now.z,
            vz: now.vz,
            q: ids.joint_qpos.map(|a| q[a]),
            tau: applied.ctrl,
            hip_speed: applied.hip_speed,
            current_a: applied.motor.map(|m| m.current_a),
            voltage_v: applied.motor.map(|m| m.voltage_v),
            phase: self.phases.phase,
            on_ground: now.ground,
            energy: self.phases.shown_energy(),
            frame: frame(d, ids),
        });
    }

    /// The episode's result: the jump's figures (the sentinels of [`Jump::NONE`] if it did
    /// not complete), the motors', the audit's and the data's footprint.
    fn finish(self) -> EpisodeResult {
        let mut jump = self.phases.jump;
        jump.steps = self.iteration;
        jump.electrical = self.meter.finish(self.push_off_electrical);
        if !self.phases.completed {
            jump.distance_m = Jump::NONE.distance_m;
            jump.energy_j = Jump::NONE.energy_j;
            jump.height_m = Jump::NONE.height_m;
        }
        EpisodeResult {
            jump,
            audit: self.auditor.finish(),
            footprint: Footprint::of(self.data),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mujoco::Model;
    use crate::sim::cost::CostWeights;

    use crate::test_support::nominal;

    #[test]
    fn nominal_jump_matches_spec() {
        // stage2-jump.md §10.
        let (b, _) = Episode::new("nominal", &nominal()).unwrap();
        let r = b.run(None).unwrap().jump;
        // The spec's values agree to 4e-16 m and 3e-14 J; 1e-12 leaves room for libm only.
        assert!((r.distance_m - 0.726028061498637).abs() < 1e-12, "{r:?}");
        assert!((r.energy_j - 26.7026165213818).abs() < 1e-12, "{r:?}");
        assert!((r.height_m - 0.256616936819239).abs() < 1e-12, "{r:?}");
        assert_eq!(
            (
                r.steps,
                r.start_step,
                r.takeoff_step,
                r.landing_step,
                r.done_step
            ),
            (590, 16, 304, 589, 590)
        );
        let cost = CostWeights::default()
            .cost(&b.run(None).unwrap().jump)
            .unwrap();
        assert!((cost - 4.029869).abs() < 1e-6, "{cost}");
    }

    #[test]
    fn without_the_anchor_fix_the_nominal_design_barely_moves() {
        // stage2-jump.md §1.7.3: with 2.2's compiled anchor the loop is not closed at the
        // tips and the nominal design "jumps" −0.024 m with 0.91 J (figures to the digits
        // the spec gives).
        let (mut b, xml) = Episode::new("nominal", &nominal()).unwrap();
        let patch = crate::mujoco::ModelPatch {
            solver: Some(crate::mjcf::five_bar::SOLVER),
            eq_data: Vec::new(),
        };
        b.built.model = Model::from_xml_str_patched(&xml, &patch).unwrap();
        b.built.ids = ModelIds::new(&b.built.model).unwrap();
        let r = b.run(None).unwrap().jump;
        assert!((r.distance_m - -0.024).abs() < 5e-4, "{r:?}");
        assert!((r.energy_j - 0.91).abs() < 5e-3, "{r:?}");
    }

    /// The nominal episode on its MJCF with `size` instead of the sizes the model gets.
    fn nominal_sized(size: crate::mjcf::Size) -> Result<EpisodeResult, SimError> {
        let d = nominal();
        let mut mjcf = crate::mjcf::five_bar("nominal", &d);
        ModelVariation::REFERENCE.apply(&mut mjcf);
        mjcf.size = Some(size);
        let (mut b, _) = Episode::new("nominal", &d).unwrap();
        b.built.model = Model::from_xml_str_patched(
            &mjcf.to_xml(),
            &crate::mjcf::anchor_patch(d.design.legs.l2),
        )?;
        b.built.ids = ModelIds::new(&b.built.model).unwrap();
        b.run(None)
    }

    #[test]
    fn the_display_elements_do_not_change_the_jump() {
        // Candidates simulate the MJCF without light, colours and keyframe; the files written
        // for inspection have them. The same jump, bit for bit, and the text does differ (the
        // strict model: its hips carry their armature in both).
        let d = nominal();
        let strict = crate::sim::audit::Physics::Strict.variation();
        let (b, bare_xml) = Episode::with_variation("nominal", &d, &strict).unwrap();
        let mut shown_mjcf = crate::mjcf::five_bar("nominal", &d);
        strict.apply(&mut shown_mjcf);
        let shown_xml = shown_mjcf.to_xml();
        assert!(shown_xml.contains("armature=") && bare_xml.contains("armature="));
        assert!(shown_xml.contains("<light") && shown_xml.contains("rgba"));
        assert!(!bare_xml.contains("<light") && !bare_xml.contains("rgba"));
        assert!(!bare_xml.contains("<keyframe"));
        let bare = b.run(None).unwrap();
        let (mut shown, _) = Episode::with_variation("nominal", &d, &strict).unwrap();
        shown.built.model =
            Model::from_xml_str_patched(&shown_xml, &crate::mjcf::anchor_patch(d.design.legs.l2))
                .unwrap();
        shown.built.ids = ModelIds::new(&shown.built.model).unwrap();
        let shown = shown.run(None).unwrap();
        assert_eq!(bare.jump, shown.jump);
        assert_eq!(bare.audit, shown.audit);
        assert!(bare.jump.distance_m > 0.6, "{:?}", bare.jump);
    }

    #[test]
    fn the_sized_model_has_room_for_every_contact_and_row() {
        // Counted by hand from the model: a box torso (up to 8 corners on the floor), four
        // capsule links (2 end caps each), two foot spheres (1 each): 18 contacts; 4 rows each
        // (pyramidal cone, condim 3) and the loop's 3.
        let r = Episode::new("nominal", &nominal())
            .unwrap()
            .0
            .run(None)
            .unwrap();
        let f = r.footprint;
        assert_eq!(
            (f.nconmax, f.njmax, f.nstack),
            (18, 75, crate::mjcf::five_bar::NSTACK)
        );
        assert!(f.maxuse_con >= 1 && f.maxuse_con <= f.nconmax, "{f:?}");
        assert!(f.maxuse_efc >= 3 && f.maxuse_efc <= f.njmax, "{f:?}");
        // The margin the NSTACK doc comment claims.
        assert!(
            f.maxuse_stack > 0 && 4 * f.maxuse_stack <= f.nstack,
            "{f:?}"
        );
    }

    #[test]
    fn a_model_that_runs_out_of_room_fails_instead_of_dropping_physics() {
        let sized = |njmax, nconmax, nstack| crate::mjcf::Size {
            njmax,
            nconmax,
            nstack,
        };
        let full = |r: Result<EpisodeResult, SimError>| match r {
            Err(e) => e.to_string(),
            Ok(r) => panic!("ran to the end: {:?}", r.footprint),
        };
        // The nominal design touches down with both feet: two contacts.
        let e = full(nominal_sized(sized(75, 1, crate::mjcf::five_bar::NSTACK)));
        assert!(e.contains("contact list (nconmax) is full"), "{e}");
        let e = full(nominal_sized(sized(5, 18, crate::mjcf::five_bar::NSTACK)));
        assert!(e.contains("constraint rows (njmax) are full"), "{e}");
        let e = full(nominal_sized(sized(75, 18, 200)));
        // The compiler's own mjData already overflows: the load fails.
        assert!(e.contains("Stack overflow"), "{e}");
    }

    /// What the controller saw at its first stance call.
    #[derive(Clone)]
    struct Seen {
        qvel: Vec<f64>,
        base: [f64; 3],
        left_tip: [f64; 3],
        right_tip: [f64; 3],
        jac_left: Vec<f64>,
        jac_right: Vec<f64>,
        terms: crate::controller::spring_damper::VirtualTerms,
    }

    /// Records the inputs and terms of the first stance call.
    struct Probe {
        inner: crate::controller::spring_damper::VirtualSpringDamper,
        first: std::sync::Mutex<Option<Seen>>,
    }

    impl StanceController for Probe {
        fn stance_torques(&self, s: &StanceInput<'_>) -> [f64; 2] {
            let terms = self.inner.terms(s);
            let mut f = self.first.lock().unwrap();
            if f.is_none() {
                *f = Some(Seen {
                    qvel: s.qvel.to_vec(),
                    base: s.base,
                    left_tip: s.left_tip,
                    right_tip: s.right_tip,
                    jac_left: s.jac_left.to_vec(),
                    jac_right: s.jac_right.to_vec(),
                    terms,
                });
            }
            terms.torques
        }
    }

    /// The nominal episode with a probe: what the controller saw at its first stance call, and
    /// the trajectory.
    fn first_stance_call() -> (Seen, Vec<StepRecord>) {
        let (b, _) = Episode::new("nominal", &nominal()).unwrap();
        let probe = Probe {
            inner: crate::controller::spring_damper::VirtualSpringDamper::from_values(
                &nominal().design.controller.values,
            ),
            first: std::sync::Mutex::new(None),
        };
        let mut data = Data::new(&b.built.model).unwrap();
        let mut trace = Vec::new();
        run_episode(&mut data, &b.built.ids, &b.setup, &probe, Some(&mut trace)).unwrap();
        let seen = probe.first.lock().unwrap().clone().unwrap();
        (seen, trace)
    }

    #[test]
    fn controller_check_values_at_the_start_iteration() {
        // stage2-jump.md §6.4 (nominal, iteration 16, MuJoCo 2.2.2), to 1e-9.
        let (seen, trace) = first_stance_call();
        let (qvel, base, lt, rt) = (&seen.qvel, seen.base, seen.left_tip, seen.right_tip);
        let (jl, jr, t) = (&seen.jac_left, &seen.jac_right, seen.terms);
        let close =
            |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-9, "{what}: {a} vs {b}");
        let rec = &trace[15];
        assert_eq!(rec.step, 16);
        let q = [
            -2.42002841679,
            2.08849393144,
            -0.721564236801,
            -2.08849393144,
        ];
        for (got, want) in rec.q.iter().zip(q) {
            close(*got, want, "qpos joint");
        }
        close(rec.z, -4.43375378205e-4, "slide_z");
        close(qvel[2], -0.571347449799, "qvel hip_l");
        close(base[2], 0.299571931319, "b_z");
        close((lt[2] + rt[2]) / 2.0, 0.00460627705843, "e_z");
        close(t.length, 0.29496565426, "l");
        close(t.length_rate, -0.480994110972, "ldot");
        assert!(t.alpha.abs() < 1e-6, "alpha {}", t.alpha);
        close(t.spring_force, 774.574662505, "F_l");
        close(t.torsion, 16.5372252176, "tau_t");
        close(t.force[0], -56.0649179955, "F_x");
        close(t.force[2], 774.574662505, "F_z");
        let nv = qvel.len();
        // Column of J = (J_L + J_R)/2 at dof c.
        let col = |c: usize| [0, 1, 2].map(|r| (jl[r * nv + c] + jr[r * nv + c]) / 2.0);
        let jl_hip = col(2);
        close(jl_hip[0], 0.14748282713, "J hip_l x");
        close(jl_hip[2], 0.0312825279715, "J hip_l z");
        let jr_hip = col(4);
        close(jr_hip[0], 0.14748282713, "J hip_r x");
        close(jr_hip[2], -0.0312825279715, "J hip_r z");
        close(t.torques[0], 15.9620409371, "tau_raw l");
        close(t.torques[1], -32.4992661546, "tau_raw r");
        close(rec.tau[0], 15.1958629721, "ctrl l");
        close(rec.tau[1], -19.6364095547, "ctrl r");
        assert_eq!(rec.phase, crate::sim::jump::Phase::GroundContact);
    }

    #[test]
    fn controller_check_values_lateral_and_x_components() {
        // stage2-jump.md §6.4 (nominal, iteration 16): qpos[slide_x] = −5.776e−18 and
        // b = (−5.25e−18, 0, …), both to the digits printed; the y components of b, of F and of
        // the hip columns of J are 0.
        let (seen, trace) = first_stance_call();
        let rec = &trace[15];
        assert_eq!(rec.step, 16);
        assert!((rec.x - -5.776e-18).abs() < 5e-22, "slide_x {:e}", rec.x);
        assert!(
            (seen.base[0] - -5.25e-18).abs() < 5e-21,
            "b_x {:e}",
            seen.base[0]
        );
        assert_eq!(seen.base[1], 0.0);
        assert_eq!(seen.terms.force[1], 0.0);
        let nv = seen.qvel.len();
        for c in [2, 4] {
            let jy = (seen.jac_left[nv + c] + seen.jac_right[nv + c]) / 2.0;
            assert_eq!(jy, 0.0, "J_y at dof {c}");
        }
    }
}
