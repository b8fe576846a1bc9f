//! A design built into a MuJoCo model: the generated MJCF (varied by a [`ModelVariation`]),
//! loaded from memory and patched (stage2-jump.md §1.7.3), and the element ids the episode needs
//! (looked up by name, once).

use serde::{Deserialize, Serialize};

use super::dc_motor::Drive;
use super::error::SimError;
use crate::design::ResolvedDesign;
use crate::error::OutputError;
use crate::mjcf::names;
use crate::mujoco::{self, Model, ObjType};

/// How far the feet of a robot standing on the floor start inside it \[m\]. Placed exactly at
/// the floor's height, a foot's contact is found at the first step or not by the rounding of
/// the start pose's kinematics, so the push-off starts at step 2 or step 3 and the whole jump
/// shifts by a step (0.03–0.04 J of push-off work) as a design's legs change by a fraction of
/// a millimetre (docs/search.md, "The cost's resolution"). A micrometre is far above that
/// rounding (about 1e-16 m) and far below the millimetres the floor yields under the robot's
/// weight, so every design's contact starts at the first step and the floor pushes nothing
/// out of the overlap.
pub(crate) const STANDING_OVERLAP_M: f64 = 1e-6;

/// How a simulated model departs from the reference's (robustness samples, the time-step
/// audit). [`ModelVariation::REFERENCE`] changes nothing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelVariation {
    /// MuJoCo steps per 1 ms control period (the time step divided by it), control held.
    pub substeps: usize,
    /// Control periods between computing a control and applying it (0 or more).
    pub control_delay: usize,
    /// Factor on the sliding friction of every geom (the reference's 2.0).
    pub friction_scale: f64,
    /// Contact time constant \[s\] (`solref[0]`; `None`: MuJoCo's 0.02, not written).
    pub contact_timeconst: Option<f64>,
    /// Factors on the masses of the thighs and of the shanks.
    pub link_mass_scale: [f64; 2],
    /// How the hips are driven: the published ideal torque source, or the DC-motor model that
    /// clips each control to what the motor can do at the hip's speed (strict physics).
    pub drive: Drive,
    /// Whether each hip carries its actuator's reflected inertia as `armature` (strict
    /// physics); without it the hips have none, as in the reference's model.
    pub reflected_inertia: bool,
    /// Whether the robot starts standing on the floor (strict physics): the root raised by the
    /// foot radius less [`STANDING_OVERLAP_M`], so that the foot spheres rest on the floor plane
    /// instead of starting 3 cm inside it as in the reference's model (stage2-jump.md §5.4),
    /// the jump started at the first step the feet touch it
    /// ([`crate::sim::episode::EpisodeSetup::start_on_contact`]: standing still, nothing
    /// pushes the body up to start it as the overlap does), and its distance taken at the
    /// touch-down.
    pub feet_on_floor: bool,
}

impl ModelVariation {
    /// No variation: the reference model and episode.
    pub const REFERENCE: ModelVariation = ModelVariation {
        substeps: 1,
        control_delay: 0,
        friction_scale: 1.0,
        contact_timeconst: None,
        link_mass_scale: [1.0, 1.0],
        drive: Drive::Ideal,
        reflected_inertia: false,
        feet_on_floor: false,
    };

    /// Apply the model-side variations to an MJCF document of the five-bar.
    pub(crate) fn apply(&self, mjcf: &mut crate::mjcf::Mjcf) {
        mjcf.option.timestep /= self.substeps.max(1) as f64;
        mjcf.defaults.geom_friction[0] *= self.friction_scale;
        if let Some(tc) = self.contact_timeconst {
            mjcf.defaults.geom_solref = Some([tc, 1.0]);
        }
        for (names, scale) in [
            (names::THIGHS, self.link_mass_scale[0]),
            (names::SHANKS, self.link_mass_scale[1]),
        ] {
            for n in names {
                if let Some(m) = mjcf.geom_mut(n).and_then(|g| g.mass.as_mut()) {
                    *m *= scale;
                }
            }
        }
        if self.feet_on_floor {
            if let Some(root) = mjcf.bodies.iter_mut().find(|b| b.name == names::ROOT) {
                root.pos[2] += crate::mjcf::five_bar::FOOT_RADIUS - STANDING_OVERLAP_M;
            }
        }
        if !self.reflected_inertia {
            for hip in names::HIPS {
                if let Some(j) = mjcf.joint_mut(hip) {
                    j.armature = None;
                }
            }
        }
    }
}

impl Default for ModelVariation {
    fn default() -> Self {
        ModelVariation::REFERENCE
    }
}

/// Element ids and addresses the episode needs, looked up by name once per model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelIds {
    /// The floor geom.
    pub floor: usize,
    /// Foot geoms (left, right).
    pub feet: [usize; 2],
    /// Tip sites (left, right).
    pub tips: [usize; 2],
    /// The torso body.
    pub base: usize,
    /// qpos address of slide_x.
    pub slide_x: usize,
    /// qpos address of slide_z.
    pub slide_z: usize,
    /// dof address of slide_z.
    pub slide_z_dof: usize,
    /// qpos addresses of hip_left, knee_left, hip_right, knee_right.
    pub joint_qpos: [usize; 4],
    /// dof addresses of the same joints.
    pub joint_dof: [usize; 4],
    /// Actuator ids of the hip motors (left, right): the `ctrl` indices.
    pub motors: [usize; 2],
    /// Thigh bodies (left, right); their frames are the hips.
    pub thighs: [usize; 2],
    /// Shank bodies (left, right); their frames are the knees.
    pub shanks: [usize; 2],
}

impl ModelIds {
    /// Look the ids up by name; refuse RK4 (the step1/controller/step2 split is invalid there).
    pub(crate) fn new(m: &Model) -> Result<ModelIds, SimError> {
        if m.is_rk4() {
            return Err(SimError::Model(
                "the RK4 integrator is not supported".into(),
            ));
        }
        let joint = |n: &str| m.id(ObjType::Joint, n);
        let joints = [
            joint(names::HIPS[0])?,
            joint(names::KNEES[0])?,
            joint(names::HIPS[1])?,
            joint(names::KNEES[1])?,
        ];
        let each = |kind: ObjType, n: [&str; 2]| -> Result<[usize; 2], mujoco::Error> {
            Ok([m.id(kind, n[0])?, m.id(kind, n[1])?])
        };
        Ok(ModelIds {
            floor: m.id(ObjType::Geom, names::FLOOR)?,
            feet: each(ObjType::Geom, names::FEET)?,
            tips: each(ObjType::Site, names::TIPS)?,
            base: m.id(ObjType::Body, names::BASE)?,
            slide_x: m.joint_qpos_adr(joint(names::SLIDE_X)?),
            slide_z: m.joint_qpos_adr(joint(names::SLIDE_Z)?),
            slide_z_dof: m.joint_dof_adr(joint(names::SLIDE_Z)?),
            joint_qpos: joints.map(|j| m.joint_qpos_adr(j)),
            joint_dof: joints.map(|j| m.joint_dof_adr(j)),
            motors: each(ObjType::Actuator, names::MOTORS)?,
            thighs: each(ObjType::Body, names::THIGH_BODIES)?,
            shanks: each(ObjType::Body, names::SHANK_BODIES)?,
        })
    }
}

/// A design built into a model: the compiled (patched) model and the ids the episode needs.
pub struct BuiltModel {
    /// The compiled model, anchor fix included.
    pub model: Model,
    /// Ids the episode needs.
    pub ids: ModelIds,
}

impl BuiltModel {
    /// Generate the MJCF, load it from memory, apply the post-load patch, look up the ids.
    /// Returns the model and the MJCF text it was built from.
    pub fn new(name: &str, d: &ResolvedDesign) -> Result<(BuiltModel, String), SimError> {
        Self::with_variation(name, d, &ModelVariation::REFERENCE)
    }

    /// As [`BuiltModel::new`], with the model-side changes of `v` applied to the MJCF (the
    /// reference's model when `v` is [`ModelVariation::REFERENCE`], bit for bit).
    pub(crate) fn with_variation(
        name: &str,
        d: &ResolvedDesign,
        v: &ModelVariation,
    ) -> Result<(BuiltModel, String), SimError> {
        Self::build(name, d, v, false)
    }

    /// The model of `d` as simulated, with what only a viewer uses (light, colours, the start
    /// keyframe, [`crate::mjcf::Mjcf::without_display`]) kept when `display`: the files written
    /// for inspection have it, the candidates go without. The physics is the same either way.
    fn build(
        name: &str,
        d: &ResolvedDesign,
        v: &ModelVariation,
        display: bool,
    ) -> Result<(BuiltModel, String), SimError> {
        let mut mjcf = crate::mjcf::five_bar(name, d);
        v.apply(&mut mjcf);
        if !display {
            mjcf = mjcf.without_display();
        }
        let xml = mjcf.to_xml();
        let model =
            Model::from_xml_str_patched(&xml, &crate::mjcf::anchor_patch(d.design.legs.l2))?;
        let ids = ModelIds::new(&model)?;
        Ok((BuiltModel { model, ids }, xml))
    }
}

/// Build the model of `design` as `v` varies it (the physics' model:
/// [`crate::sim::audit::Physics::variation`]) and write `<dir>/<name>.xml` (the generated MJCF)
/// and `<dir>/<name>.mjb` (the compiled model exactly as simulated, patches included), each
/// atomically. Returns the paths written and the built model.
pub fn write_model_files(
    name: &str,
    design: &ResolvedDesign,
    v: &ModelVariation,
    dir: &std::path::Path,
) -> Result<([std::path::PathBuf; 2], BuiltModel), OutputError> {
    let (built, xml) = BuiltModel::build(name, design, v, true)
        .map_err(|e| OutputError::Model(format!("cannot build the model: {e}")))?;
    let xml_path = dir.join(format!("{name}.xml"));
    let mjb_path = dir.join(format!("{name}.mjb"));
    crate::fsutil::write_output(&xml_path, &xml)?;
    built
        .model
        .save_mjb(&mjb_path)
        .map_err(|e| OutputError::Model(format!("cannot write {}: {e}", mjb_path.display())))?;
    Ok(([xml_path, mjb_path], built))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuators::GearboxType;
    use crate::design::Design;
    use crate::motors::Motor;
    use crate::sim::audit::Physics;

    #[test]
    fn each_hip_carries_its_stage1_rows_inertia_for_every_motor_and_gearbox_type() {
        // For each motor and gearbox type, the first table row of that type: a design with the
        // left hip at that row's target ratio compiles to a model whose left hip has exactly the
        // row's reflected inertia as armature (strict physics), and none in the reference's.
        let table = crate::test_support::table();
        let mut checked = 0;
        for motor in Motor::ALL {
            for gearbox in GearboxType::all() {
                let row = table
                    .motor_rows(motor)
                    .find(|r| r.gearbox == gearbox)
                    .unwrap_or_else(|| panic!("{motor} has a {gearbox} row"));
                let mut d = Design::from_toml_str(crate::test_support::NOMINAL).unwrap();
                d.actuator.left.motor = motor;
                d.actuator.left.gear_ratio = row.target_ratio;
                let r = d.resolve(table).unwrap();
                assert_eq!(r.left.gearbox, gearbox.code());
                let strict = Physics::Strict.variation();
                let (built, xml) = BuiltModel::with_variation("d", &r, &strict).unwrap();
                let hip = built.ids.joint_dof[0];
                let armature = built.model.dof_armature()[hip];
                let want =
                    row.rotor_inertia_kgm2 * row.target_ratio.powi(2) + row.gearbox_reflected_kgm2;
                assert!(
                    (armature - want).abs() <= 1e-15 * want,
                    "{motor} {gearbox} {}: {armature} vs {want}",
                    row.target_ratio
                );
                assert_eq!(armature, row.reflected_inertia_kgm2, "{motor} {gearbox}");
                assert!(xml.contains("armature="), "{motor} {gearbox}");
                let (reference, xml) =
                    BuiltModel::with_variation("d", &r, &Physics::Reference.variation()).unwrap();
                assert_eq!(reference.model.dof_armature()[hip], 0.0);
                assert!(!xml.contains("armature"), "{motor} {gearbox}");
                checked += 1;
            }
        }
        assert_eq!(checked, 18);
    }
}
