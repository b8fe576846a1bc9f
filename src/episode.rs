//! One jump episode (stage2-jump.md §5–§7): initial pose by inverse kinematics, the loop with the
//! reference's data-staleness rules, ground-contact flag, phase state machine, controllers,
//! saturation and efficiency, positive-power energy, and the cost of the result.

use serde::{Deserialize, Serialize};

use crate::controller::{PdHold, StanceController, StanceInput, VirtualSpringDamper};
use crate::design::ResolvedDesign;
use crate::mujoco::{self, Data, Model, ObjType};

/// Maximum number of iterations (mj_step calls) of one episode: 2 s at 1 ms.
pub const MAX_STEPS: usize = 2000;

/// Cost weight of distance, λ1 (reference value).
pub const LAMBDA_DISTANCE: f64 = 0.55;
/// Distance scale K_d of the cost.
pub const K_DISTANCE: f64 = 20.0;
/// Cost of an infeasible candidate.
pub const INFEASIBLE_COST: f64 = 1e6;
/// Minimum recorded height for a jump to count [m].
pub const MIN_HEIGHT: f64 = 0.01;

/// Errors while building or running an episode.
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// The start pose cannot be reached.
    #[error("start pose out of reach: {0}")]
    OutOfReach(String),
    /// The model lacks an element the episode needs, or uses RK4.
    #[error("model unsuitable for the episode: {0}")]
    Model(String),
    /// MuJoCo failed or the simulation diverged.
    #[error(transparent)]
    Mujoco(#[from] mujoco::Error),
}

/// Planar two-link inverse kinematics (stage2-jump.md §5.2): hip and knee angles that put the tip
/// at (x, z) relative to the hip, with elbow sign `elbow` (+1 or −1).
pub fn two_link_ik(
    x: f64,
    z: f64,
    l1: f64,
    l2: f64,
    elbow: f64,
) -> Result<(f64, f64), EpisodeError> {
    let d = (x * x + z * z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if d.abs() > 1.0 {
        return Err(EpisodeError::OutOfReach(format!(
            "target ({x}, {z}) is beyond links {l1} and {l2} (cos q2 = {d})"
        )));
    }
    let q2 = (elbow * (1.0 - d * d).sqrt()).atan2(d);
    let q1 = z.atan2(x) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    Ok((q1, q2))
}

/// Initial joint angles [q1_l, q2_l, q1_r, q2_r]: both tips directly below the base centre at
/// depth z0, knees outward (left elbow +1, right −1).
pub fn initial_pose(l1: f64, l2: f64, l3: f64, z0: f64) -> Result<[f64; 4], EpisodeError> {
    let h = l3 / 2.0;
    let (q1l, q2l) = two_link_ik(h, -z0, l1, l2, 1.0)?;
    let (q1r, q2r) = two_link_ik(-h, -z0, l1, l2, -1.0)?;
    Ok([q1l, q2l, q1r, q2r])
}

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
    pub fn name(self) -> &'static str {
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

/// Element ids the episode needs, looked up once per model.
#[derive(Debug, Clone, Copy)]
pub struct ModelIds {
    floor: usize,
    feet: [usize; 2],
    tips: [usize; 2],
    base: usize,
    slide_x: usize,
    slide_z: usize,
    slide_z_dof: usize,
    /// qpos addresses of hip_left, knee_left, hip_right, knee_right.
    joint_qpos: [usize; 4],
    /// dof addresses of the same joints.
    joint_dof: [usize; 4],
}

impl ModelIds {
    /// Look the ids up by name; refuse RK4 (the step1/controller/step2 split is invalid there).
    pub fn new(m: &Model) -> Result<ModelIds, EpisodeError> {
        if m.is_rk4() {
            return Err(EpisodeError::Model(
                "the RK4 integrator is not supported".into(),
            ));
        }
        let joint = |n: &str| m.id(ObjType::Joint, n);
        let joints = [
            joint("hip_left")?,
            joint("knee_left")?,
            joint("hip_right")?,
            joint("knee_right")?,
        ];
        Ok(ModelIds {
            floor: m.id(ObjType::Geom, "floor")?,
            feet: [
                m.id(ObjType::Geom, "foot_left")?,
                m.id(ObjType::Geom, "foot_right")?,
            ],
            tips: [
                m.id(ObjType::Site, "left_tip")?,
                m.id(ObjType::Site, "right_tip")?,
            ],
            base: m.id(ObjType::Body, "base")?,
            slide_x: m.joint_qpos_adr(joint("slide_x")?),
            slide_z: m.joint_qpos_adr(joint("slide_z")?),
            slide_z_dof: m.joint_dof_adr(joint("slide_z")?),
            joint_qpos: joints.map(|j| m.joint_qpos_adr(j)),
            joint_dof: joints.map(|j| m.joint_dof_adr(j)),
        })
    }
}

/// Per-side actuator limits used by the episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HipLimits {
    /// τmax per side [N·m] (before efficiency).
    pub torque_limit: [f64; 2],
    /// Efficiency per side [-].
    pub efficiency: [f64; 2],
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
}

impl EpisodeSetup {
    /// The reference set-up for a resolved design (IK start pose, PD 300/30 everywhere).
    pub fn for_design(d: &ResolvedDesign) -> Result<EpisodeSetup, EpisodeError> {
        let l = &d.design.legs;
        Ok(EpisodeSetup {
            pose: initial_pose(l.l1, l.l2, l.l3, d.z0)?,
            limits: HipLimits {
                torque_limit: [d.left.torque_limit_nm, d.right.torque_limit_nm],
                efficiency: [d.left.efficiency, d.right.efficiency],
            },
            pd_ground: PdHold::REFERENCE,
            pd_air: PdHold::REFERENCE,
        })
    }
}

/// One row of a trajectory: the state read at the start of an iteration and what was applied.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Iteration number (1-based).
    pub step: usize,
    /// Time at the start of the iteration [s].
    pub time: f64,
    /// Base x (slide_x) [m].
    pub x: f64,
    /// Base z relative to the start height (slide_z) [m].
    pub z: f64,
    /// Joint angles hip_left, knee_left, hip_right, knee_right [rad].
    pub q: [f64; 4],
    /// Applied hip torques η·τ (left, right) [N·m].
    pub tau: [f64; 2],
    /// Phase after this iteration's update.
    pub phase: Phase,
    /// Foot-floor contact flag.
    pub on_ground: bool,
    /// Energy accumulated so far [J].
    pub energy: f64,
}

/// Result of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// True if one jump was completed.
    pub completed: bool,
    /// Signed distance x_end − x_start [m] (0 if no jump).
    pub distance_m: f64,
    /// Positive mechanical energy [J] (1e6 if no jump).
    pub energy_j: f64,
    /// Apex height relative to the start pose [m] (−1e6 if no jump).
    pub height_m: f64,
    /// Number of mj_step calls.
    pub steps: usize,
    /// Iteration of the start, takeoff, landing and completion (0: did not happen).
    pub start_step: usize,
    pub takeoff_step: usize,
    pub landing_step: usize,
    pub done_step: usize,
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

/// Run one jump episode on `data` (which is reset first). If `trace` is given, one
/// [`StepRecord`] per iteration is appended to it.
pub fn run_episode(
    data: &mut Data<'_>,
    ids: &ModelIds,
    setup: &EpisodeSetup,
    controller: &dyn StanceController,
    mut trace: Option<&mut Vec<StepRecord>>,
) -> Result<EpisodeResult, EpisodeError> {
    let nv = data.model().nv();
    let dt = data.model().timestep();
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

    let mut result = EpisodeResult {
        completed: false,
        distance_m: 0.0,
        energy_j: 0.0,
        height_m: 0.0,
        steps: 0,
        start_step: 0,
        takeoff_step: 0,
        landing_step: 0,
        done_step: 0,
    };
    let mut started = false;
    let mut phase = Phase::Ground;
    let mut energy = 0.0;
    let mut x_start = 0.0;
    let mut z_max = 0.0;
    let mut iter = 0;
    while !result.completed && iter < MAX_STEPS {
        iter += 1;
        // a. read (contacts, positions and Jacobians are from the previous step's forward pass)
        let ground = on_ground(data, ids)?;
        let vz = data.qvel()[vz_dof];
        let (x, z) = (data.qpos()[ids.slide_x], data.qpos()[ids.slide_z]);

        // b. phase state machine
        if ground {
            if !started && vz > 0.0 {
                started = true;
                phase = Phase::GroundContact;
                energy = 0.0;
                x_start = x;
                z_max = z;
                result.start_step = iter;
            } else if started && phase == Phase::Air && vz < 0.0 {
                phase = Phase::Landing;
                result.landing_step = iter;
            } else if started && phase == Phase::Landing {
                result.completed = true;
                result.distance_m = x - x_start;
                result.energy_j = energy;
                result.height_m = z_max;
                result.done_step = iter;
                started = false;
                phase = Phase::Ground;
            }
        } else if started && phase == Phase::GroundContact {
            phase = Phase::Air;
            result.takeoff_step = iter;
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
        let ctrl = [0, 1].map(|s| lim.efficiency[s] * tau[s]);

        // d. ctrl and energy (positive mechanical power while pushing off upward)
        data.ctrl_mut()[..2].copy_from_slice(&ctrl);
        if started && ground && vz > 0.0 && phase != Phase::Landing {
            let qd = [data.qvel()[hip_v[0]], data.qvel()[hip_v[1]]];
            energy += dt * (ctrl[0] * qd[0]).max(0.0) + dt * (ctrl[1] * qd[1]).max(0.0);
        }
        if let Some(t) = trace.as_deref_mut() {
            let q = data.qpos();
            t.push(StepRecord {
                step: iter,
                time: data.time(),
                x,
                z,
                q: ids.joint_qpos.map(|a| q[a]),
                tau: ctrl,
                phase,
                on_ground: ground,
                energy: if started || result.completed {
                    energy
                } else {
                    0.0
                },
            });
        }

        // e. one full step
        data.step()?;
    }
    result.steps = iter;
    if !result.completed {
        result.distance_m = 0.0;
        result.energy_j = INFEASIBLE_COST;
        result.height_m = -1e6;
    }
    Ok(result)
}

/// Cost weights J = λ1·(−K_d·|x|) + λ2·E.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CostWeights {
    /// Weight of distance λ1 (λ2 = 1 − λ1).
    pub lambda_distance: f64,
    /// Distance scale K_d.
    pub k_distance: f64,
}

impl Default for CostWeights {
    fn default() -> Self {
        CostWeights {
            lambda_distance: LAMBDA_DISTANCE,
            k_distance: K_DISTANCE,
        }
    }
}

impl CostWeights {
    /// Cost of an episode, or `Err(reason)` if it is infeasible (no completed jump, or apex
    /// below 1 cm; stage2-jump.md §7).
    pub fn cost(&self, r: &EpisodeResult) -> Result<f64, String> {
        if !r.completed {
            return Err(format!("no jump completed within {MAX_STEPS} steps"));
        }
        if r.height_m < MIN_HEIGHT {
            return Err(format!(
                "jump height {:.4} m is below {MIN_HEIGHT} m",
                r.height_m
            ));
        }
        let l1 = self.lambda_distance;
        let l2 = 1.0 - l1;
        Ok(l1 * (-self.k_distance * r.distance_m.abs()) + l2 * r.energy_j)
    }
}

/// A design built into a model, ready to run episodes: the compiled (patched) model and the ids.
pub struct BuiltModel {
    /// The compiled model, anchor fix included.
    pub model: Model,
    /// Ids the episode needs.
    pub ids: ModelIds,
    /// Episode set-up.
    pub setup: EpisodeSetup,
    /// Controller.
    pub controller: VirtualSpringDamper,
}

impl BuiltModel {
    /// Generate the MJCF, load it from memory, apply the post-load patch, look up the ids.
    pub fn new(name: &str, d: &ResolvedDesign) -> Result<(BuiltModel, String), EpisodeError> {
        let setup = EpisodeSetup::for_design(d)?;
        let xml = crate::mjcf::five_bar(name, d).to_xml();
        let model =
            Model::from_xml_str_patched(&xml, &crate::mjcf::anchor_patch(d.design.legs.l2))?;
        let ids = ModelIds::new(&model)?;
        Ok((
            BuiltModel {
                model,
                ids,
                setup,
                controller: VirtualSpringDamper {
                    gains: d.design.controller,
                },
            },
            xml,
        ))
    }

    /// Run one episode on fresh data.
    pub fn run(&self, trace: Option<&mut Vec<StepRecord>>) -> Result<EpisodeResult, EpisodeError> {
        let mut data = Data::new(&self.model)?;
        run_episode(&mut data, &self.ids, &self.setup, &self.controller, trace)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{Design, NoTable};

    fn nominal() -> ResolvedDesign {
        Design::from_toml_str(crate::test_support::NOMINAL_WITH_OVERRIDES)
            .unwrap()
            .resolve(&NoTable)
            .unwrap()
    }

    #[test]
    fn ik_check_values() {
        // stage2-jump.md §5.5.
        let q = initial_pose(0.297, 0.302, 0.125, 0.3000163232768618).unwrap();
        let expect = [
            -2.413223006306,
            2.06758349012737,
            -0.728369647283794,
            -2.06758349012737,
        ];
        for (got, want) in q.iter().zip(expect) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn ik_out_of_reach_is_an_error() {
        assert!(matches!(
            two_link_ik(0.0, -1.0, 0.3, 0.3, 1.0),
            Err(EpisodeError::OutOfReach(_))
        ));
    }

    #[test]
    fn nominal_jump_matches_spec() {
        // stage2-jump.md §10.
        let (b, _) = BuiltModel::new("nominal", &nominal()).unwrap();
        let r = b.run(None).unwrap();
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
        let cost = CostWeights::default().cost(&r).unwrap();
        assert!((cost - 4.029869).abs() < 1e-6, "{cost}");
    }

    #[test]
    fn without_the_anchor_fix_the_nominal_design_barely_moves() {
        // stage2-jump.md §1.7.3: with 2.2's compiled anchor the loop is not closed at the
        // tips and the nominal design "jumps" −0.024 m with 0.91 J (figures to the digits
        // the spec gives).
        let (mut b, xml) = BuiltModel::new("nominal", &nominal()).unwrap();
        let patch = crate::mujoco::ModelPatch {
            solver: Some(crate::mjcf::SOLVER),
            eq_data: Vec::new(),
        };
        b.model = Model::from_xml_str_patched(&xml, &patch).unwrap();
        b.ids = ModelIds::new(&b.model).unwrap();
        let r = b.run(None).unwrap();
        assert!((r.distance_m - -0.024).abs() < 5e-4, "{r:?}");
        assert!((r.energy_j - 0.91).abs() < 5e-3, "{r:?}");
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
        terms: crate::controller::VirtualTerms,
    }

    /// Records the inputs and terms of the first stance call.
    struct Probe {
        inner: VirtualSpringDamper,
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

    #[test]
    fn controller_check_values_at_the_start_iteration() {
        // stage2-jump.md §6.4 (nominal, iteration 16, MuJoCo 2.2.2), to 1e-9.
        let d = nominal();
        let (b, _) = BuiltModel::new("nominal", &d).unwrap();
        let probe = Probe {
            inner: b.controller,
            first: std::sync::Mutex::new(None),
        };
        let mut data = Data::new(&b.model).unwrap();
        let mut trace = Vec::new();
        run_episode(&mut data, &b.ids, &b.setup, &probe, Some(&mut trace)).unwrap();
        let seen = probe.first.lock().unwrap().clone().unwrap();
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
        let (b, _) = BuiltModel::new("nominal", &nominal()).unwrap();
        let probe = Probe {
            inner: b.controller,
            first: std::sync::Mutex::new(None),
        };
        let mut data = Data::new(&b.model).unwrap();
        let mut trace = Vec::new();
        run_episode(&mut data, &b.ids, &b.setup, &probe, Some(&mut trace)).unwrap();
        let seen = probe.first.lock().unwrap().clone().unwrap();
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
