//! One jump episode (stage2-jump.md §6): the loop with the reference's data-staleness rules,
//! the ground-contact flag, the phase state machine, the controllers, saturation and efficiency,
//! and the positive-power energy, audited as it runs ([`super::audit`]). The model and its ids
//! come from [`super::model`], the start pose from the design; what the episode produces is in
//! [`super::jump`]. The cost of the result is [`super::cost`]'s business, above this file.

use serde::{Deserialize, Serialize};

use super::audit::{Audit, AuditEvent, AuditStep, Auditor};
use super::error::SimError;
use super::jump::{Frame, Jump, Phase, StepRecord, MAX_STEPS};
use super::model::{BuiltModel, ModelIds, ModelVariation};
use super::motor::{DcMotor, Drive, Meter, MotorStep};
use crate::controller::{StanceController, StanceInput};
use crate::design::ResolvedDesign;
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
    pub const REFERENCE: PdHold = PdHold {
        kp: 300.0,
        kd: 30.0,
    };

    /// Torque for one hip.
    pub fn torque(&self, target: f64, q: f64, qdot: f64) -> f64 {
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
    pub start_on_contact: bool,
}

impl EpisodeSetup {
    /// The reference set-up for a resolved design (IK start pose, PD 300/30 everywhere).
    pub fn for_design(d: &ResolvedDesign) -> Result<EpisodeSetup, SimError> {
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
/// (mjtNums), the constraint rows and the contacts. The MJCF sizes them
/// ([`crate::mjcf::five_bar`]); `fivebar bench --footprint` measures the use over many designs.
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
    pub fn of(data: &Data<'_>) -> Footprint {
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
pub struct Episode {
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
    pub fn new(name: &str, d: &ResolvedDesign) -> Result<(Episode, String), SimError> {
        Self::with_variation(name, d, &ModelVariation::REFERENCE)
    }

    /// The model and the episode of `d` varied by `v` (the reference's when `v` is
    /// [`ModelVariation::REFERENCE`], bit for bit): a time step `v.substeps` times finer with the
    /// control held over as many steps, a control delay, and the model-side changes of
    /// [`ModelVariation::apply`].
    pub fn with_variation(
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
    pub fn run_on(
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
pub fn run_episode(
    data: &mut Data<'_>,
    ids: &ModelIds,
    setup: &EpisodeSetup,
    controller: &dyn StanceController,
    mut trace: Option<&mut Vec<StepRecord>>,
) -> Result<EpisodeResult, SimError> {
    let nv = data.model().nv();
    let substeps = setup.substeps.max(1);
    // The control period: the reference's 1 ms step, or the substeps of a finer model.
    let dt = data.model().timestep() * substeps as f64;
    let step_dt = data.model().timestep();
    let mut auditor = Auditor::new(data.model().gravity());
    let hip_dofs = [ids.joint_dof[0], ids.joint_dof[2]];
    let armature = hip_dofs.map(|v| data.model().dof_armature()[v]);
    let mut meter = Meter::new(&setup.limits.motors, armature);
    let mut electrical_energy = None;
    // The velocities of the state the stale kinematics describe (the previous iteration's), for
    // the mechanical energy at the start and at takeoff.
    let mut prev_qvel = vec![0.0; nv];
    // Whether the last iteration was a contact-free flight step.
    let mut was_free = false;
    let mut delayed: std::collections::VecDeque<[f64; 2]> =
        std::iter::repeat_n([0.0; 2], setup.control_delay).collect();
    data.reset();
    for (k, &adr) in ids.joint_qpos.iter().enumerate() {
        data.qpos_mut()[adr] = setup.pose[k];
    }
    // No mj_forward here: the reference's first iteration sees no contacts and zero kinematics.

    let hip_q = [ids.joint_qpos[0], ids.joint_qpos[2]];
    let hip_v = [ids.joint_dof[0], ids.joint_dof[2]];
    let vz_dof = ids.slide_z_dof;
    let mut jac_l = vec![0.0; 3 * nv];
    let mut jac_r = vec![0.0; 3 * nv];
    let lim = &setup.limits;

    let mut completed = false;
    let mut jump = Jump {
        distance_m: 0.0,
        energy_j: 0.0,
        height_m: 0.0,
        ..Jump::NONE
    };
    let mut started = false;
    let mut phase = Phase::Ground;
    let mut energy = 0.0;
    let mut x_start = 0.0;
    let mut z_max = 0.0;
    let mut iter = 0;
    while !completed && iter < MAX_STEPS {
        iter += 1;
        let mut event = None;
        // a. read (contacts, positions and Jacobians are from the previous step's forward pass)
        let ground = on_ground(data, ids)?;
        let vz = data.qvel()[vz_dof];
        let (x, z) = (data.qpos()[ids.slide_x], data.qpos()[ids.slide_z]);

        // b. phase state machine
        if ground {
            // The reference starts when the floor pushes the body up (vz > 0): its feet start
            // 3 cm inside the floor, and that push is what starts its jump (stage2-jump.md
            // §5.4, kept as published). Standing on the floor, nothing pushes, and the jump
            // starts at the first step the feet touch it.
            if !started && (vz > 0.0 || setup.start_on_contact) {
                started = true;
                phase = Phase::GroundContact;
                energy = 0.0;
                x_start = x;
                z_max = z;
                jump.start_step = iter;
                event = Some(AuditEvent::Start {
                    energy_j: mechanical_energy(data, &prev_qvel)?,
                });
            } else if started && phase == Phase::Air && vz < 0.0 {
                phase = Phase::Landing;
                jump.landing_step = iter;
            } else if started && phase == Phase::Landing {
                completed = true;
                jump.distance_m = x - x_start;
                jump.energy_j = energy;
                electrical_energy = Some(meter.push_off_energy());
                jump.height_m = z_max;
                jump.done_step = iter;
                started = false;
                phase = Phase::Ground;
            }
        } else if started && phase == Phase::GroundContact {
            phase = Phase::Air;
            jump.takeoff_step = iter;
            event = Some(AuditEvent::Takeoff {
                energy_j: mechanical_energy(data, &prev_qvel)?,
            });
        } else if started && phase == Phase::Air {
            z_max = z_max.max(z);
        }

        // c. torques
        let raw = if ground && started {
            data.jac_site(ids.tips[0], &mut jac_l)?;
            data.jac_site(ids.tips[1], &mut jac_r)?;
            let input = StanceInput {
                left_tip: data.site_xpos(ids.tips[0]),
                right_tip: data.site_xpos(ids.tips[1]),
                base: data.xipos(ids.base),
                jac_left: &jac_l,
                jac_right: &jac_r,
                qvel: data.qvel(),
                hip_dofs: hip_v,
            };
            controller.stance_torques(&input)
        } else {
            let pd = if ground {
                setup.pd_ground
            } else {
                setup.pd_air
            };
            let targets = [setup.pose[0], setup.pose[2]];
            [0, 1].map(|s| pd.torque(targets[s], data.qpos()[hip_q[s]], data.qvel()[hip_v[s]]))
        };
        let tau = [0, 1].map(|s| raw[s].clamp(-lim.torque_limit[s], lim.torque_limit[s]));
        let computed = [0, 1].map(|s| lim.efficiency[s] * tau[s]);
        // With a control delay the control applied now is the one computed `delay` periods ago
        // (zero before the first).
        let asked = if setup.control_delay == 0 {
            computed
        } else {
            delayed.push_back(computed);
            delayed.pop_front().unwrap_or([0.0; 2])
        };
        // The motors give what they can at the hips' speeds now (strict physics); the ideal
        // source gives what is asked.
        let qd = [data.qvel()[hip_v[0]], data.qvel()[hip_v[1]]];
        if matches!(event, Some(AuditEvent::Takeoff { .. })) {
            meter.takeoff(qd);
        }
        let ctrl = match lim.drive {
            Drive::Ideal => asked,
            // Within the model's ctrlrange (η·τmax) too, as MuJoCo applies it: it binds only
            // where the load overdrives a motor, which strict physics rejects.
            Drive::DcMotor => [0, 1].map(|s| {
                let range = lim.efficiency[s] * lim.torque_limit[s];
                lim.motors[s].clip(asked[s], qd[s]).tau.clamp(-range, range)
            }),
        };

        // d. ctrl and energy (positive mechanical power while pushing off upward), and what the
        // step asks of the motors
        for (s, &u) in ctrl.iter().enumerate() {
            data.ctrl_mut()[ids.motors[s]] = u;
        }
        let work = dt * (ctrl[0] * qd[0]).max(0.0) + dt * (ctrl[1] * qd[1]).max(0.0);
        let push_off = started && ground && vz > 0.0 && phase != Phase::Landing;
        if push_off {
            energy += work;
        }
        let in_air = started && phase == Phase::Air;
        let motor: [MotorStep; 2] = [0, 1].map(|s| lim.motors[s].step(ctrl[s], qd[s]));
        meter.record(&lim.motors, &motor, qd, dt, push_off, in_air);

        // e. audit: the stale forward pass describes the state one step back
        let floor = in_air && floor_contact(data, ids);
        let floor_force = floor && floor_pushes(data, ids)?;
        let free = in_air && !floor;
        // A contact-free run of the flight starts: its COM velocity starts the ballistic flight.
        let com_velocity = if free && !was_free {
            Some(data.subtree_linvel(0)?)
        } else {
            None
        };
        was_free = free;
        auditor.step(&AuditStep {
            time: data.time() - step_dt,
            com: data.subtree_com(0),
            tips: ids.tips.map(|s| data.site_xpos(s)),
            floor_contact: floor,
            floor_force,
            in_air,
            stance: started && phase == Phase::GroundContact,
            work,
            hip_q: hip_q.map(|a| data.qpos()[a]),
            ctrl,
            com_velocity,
            event,
            qvel: data.qvel(),
        });
        prev_qvel.copy_from_slice(data.qvel());
        if let Some(t) = trace.as_deref_mut() {
            let q = data.qpos();
            t.push(StepRecord {
                step: iter,
                time: data.time(),
                x,
                z,
                vz,
                q: ids.joint_qpos.map(|a| q[a]),
                tau: ctrl,
                hip_speed: qd,
                current_a: motor.map(|m| m.current_a),
                voltage_v: motor.map(|m| m.voltage_v),
                phase,
                on_ground: ground,
                energy: if started || completed { energy } else { 0.0 },
                frame: frame(data, ids),
            });
        }

        // f. one control period
        for _ in 0..substeps {
            data.step()?;
        }
    }
    jump.steps = iter;
    jump.electrical = meter.finish(electrical_energy);
    if !completed {
        jump.distance_m = Jump::NONE.distance_m;
        jump.energy_j = Jump::NONE.energy_j;
        jump.height_m = Jump::NONE.height_m;
    }
    Ok(EpisodeResult {
        jump,
        audit: auditor.finish(),
        footprint: Footprint::of(data),
    })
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
            solver: Some(crate::mjcf::SOLVER),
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
            (18, 75, crate::mjcf::NSTACK)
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
        let e = full(nominal_sized(sized(75, 1, crate::mjcf::NSTACK)));
        assert!(e.contains("contact list (nconmax) is full"), "{e}");
        let e = full(nominal_sized(sized(5, 18, crate::mjcf::NSTACK)));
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
        assert_eq!(rec.phase, Phase::GroundContact);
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
