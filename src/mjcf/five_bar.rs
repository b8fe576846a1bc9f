//! The five-bar monoped of stage2-jump.md §1 as an [`Mjcf`] document, in the reference layout.
//!
//! Layout (§1.7.4): every hinge at 0 puts all links along +x, as in the reference model. The loop
//! is closed by a `connect` equality between the two shank tips. MuJoCo 2.2 has no `site1/site2`
//! on `connect`, so it is written in the body form (§1.7.2); 2.2 then computes the body2 anchor
//! from the open qpos0 pose, which is wrong, and [`anchor_patch`] gives the post-load fix of
//! §1.7.3 (`eq_data[3..6] = (l2, 0, 0)`). Closing the loop in the XML instead (pre-rotated bodies)
//! changes `body_invweight0` and so the published numbers; that is why this layout is kept.

use super::writer::{
    Body, Connect, Defaults, Geom, Joint, Keyframe, Mjcf, Motor, Options, Shape, Site, Size,
};
use crate::design::ResolvedDesign;
use crate::linkmass::link_mass;
use crate::mujoco::{ModelPatch, SolverOverrides};

/// Names of the model's elements, as the simulation looks them up.
pub mod names {
    /// The ground plane (geom).
    pub(crate) const FLOOR: &str = "floor";
    /// The torso (geom).
    pub(crate) const TORSO: &str = "torso";
    /// The torso body.
    pub(crate) const BASE: &str = "base";
    /// The body carrying the two slides.
    pub(crate) const ROOT: &str = "root";
    /// Horizontal slide of the root (joint).
    pub(crate) const SLIDE_X: &str = "slide_x";
    /// Vertical slide of the root (joint).
    pub(crate) const SLIDE_Z: &str = "slide_z";
    /// Hip joints, left then right.
    pub(crate) const HIPS: [&str; 2] = ["hip_left", "hip_right"];
    /// Knee joints, left then right.
    pub(crate) const KNEES: [&str; 2] = ["knee_left", "knee_right"];
    /// Thigh bodies.
    pub(crate) const THIGH_BODIES: [&str; 2] = ["l1_left", "l1_right"];
    /// Shank bodies.
    pub(crate) const SHANK_BODIES: [&str; 2] = ["l2_left", "l2_right"];
    /// Thigh geoms.
    pub(crate) const THIGHS: [&str; 2] = ["thigh_left", "thigh_right"];
    /// Shank geoms.
    pub(crate) const SHANKS: [&str; 2] = ["shank_left", "shank_right"];
    /// Foot geoms.
    pub(crate) const FEET: [&str; 2] = ["foot_left", "foot_right"];
    /// Shank tip sites.
    pub(crate) const TIPS: [&str; 2] = ["left_tip", "right_tip"];
    /// Hip motors (actuators).
    pub(crate) const MOTORS: [&str; 2] = ["motor_left", "motor_right"];
    /// The loop-closing connect equality.
    pub(crate) const LOOP: &str = "loop";
    /// The keyframe holding the start pose.
    pub(crate) const START_KEY: &str = "start";
}

/// Capsule radius of the thighs \[m\].
pub(crate) const THIGH_RADIUS: f64 = 0.03;
/// Capsule radius of the shanks \[m\].
pub(crate) const SHANK_RADIUS: f64 = 0.025;
/// Radius of the (massless) foot spheres \[m\].
pub(crate) const FOOT_RADIUS: f64 = 0.03;
/// Torso half-sizes in y and z \[m\].
pub(crate) const TORSO_HALF_YZ: f64 = 0.05;

/// One leg (`s` = 0 left, 1 right): thigh body with the hip, shank body with the knee, the foot
/// and the tip site.
/// The hip carries its actuator's reflected inertia `armature` [kg·m²] (none when 0).
fn leg(s: usize, hip_x: f64, l1: f64, l2: f64, m1: f64, m2: f64, armature: f64) -> Body {
    let axis = [0.0, -1.0, 0.0];
    Body {
        name: names::THIGH_BODIES[s].into(),
        pos: [hip_x, 0.0, 0.0],
        joints: vec![Joint {
            name: names::HIPS[s].into(),
            kind: "hinge",
            axis,
            armature: (armature != 0.0).then_some(armature),
        }],
        geoms: vec![Geom {
            name: names::THIGHS[s].into(),
            shape: Shape::Capsule {
                fromto: [0.0, 0.0, 0.0, l1, 0.0, 0.0],
                radius: THIGH_RADIUS,
            },
            mass: Some(m1),
            contype: None,
            conaffinity: None,
            rgba: Some([0.25, 0.45, 0.8, 1.0]),
        }],
        sites: vec![],
        children: vec![Body {
            name: names::SHANK_BODIES[s].into(),
            pos: [l1, 0.0, 0.0],
            joints: vec![Joint {
                name: names::KNEES[s].into(),
                kind: "hinge",
                axis,
                armature: None,
            }],
            geoms: vec![
                Geom {
                    name: names::SHANKS[s].into(),
                    shape: Shape::Capsule {
                        fromto: [0.0, 0.0, 0.0, l2, 0.0, 0.0],
                        radius: SHANK_RADIUS,
                    },
                    mass: Some(m2),
                    contype: None,
                    conaffinity: None,
                    rgba: Some([0.85, 0.55, 0.2, 1.0]),
                },
                Geom {
                    name: names::FEET[s].into(),
                    shape: Shape::Sphere {
                        pos: [l2, 0.0, 0.0],
                        radius: FOOT_RADIUS,
                    },
                    mass: Some(0.0),
                    contype: None,
                    conaffinity: None,
                    rgba: Some([0.2, 0.2, 0.2, 1.0]),
                },
            ],
            sites: vec![Site {
                name: names::TIPS[s].into(),
                pos: [l2, 0.0, 0.0],
            }],
            children: vec![],
        }],
    }
}

/// The scratch stack of every `mjData`, in mjtNums (64 KiB). `fivebar bench --footprint` over
/// 721 random designs and the published ones (the 1 ms episode strict and with the ideal
/// source, the quarter-step re-simulation, 4 robustness samples each: 5047 simulations) found at
/// most 1020 in use, the same in every simulation: it does not grow with the contacts (35 to 43
/// constraint rows gave the same figure), so even the `size` bound of 75 rows would leave a
/// margin above 4×. MuJoCo's default for this model is 1 286 005 (10 MB), which `mj_makeData`
/// zeroes twice per candidate (fivebar's data and the compiler's): a fifth of a candidate's
/// instructions before this was set. A stack that ran out would fail the simulation with
/// MuJoCo's error, never change a result.
pub(crate) const NSTACK: usize = 8192;

/// Contacts one geom of a body can make with the floor, the only geom it collides with (the
/// contact bits pair every body geom with the floor and no two body geoms): MuJoCo's plane–
/// sphere test gives one, plane–capsule two (its end caps), plane–box at most its eight corners.
fn floor_contacts(shape: &Shape) -> usize {
    match shape {
        Shape::Sphere { .. } => 1,
        Shape::Capsule { .. } => 2,
        Shape::Box { .. } => 8,
        Shape::Plane { .. } => 0,
    }
}

/// The `<size>` of the model: room for every contact its geoms can make and every constraint
/// row, so that MuJoCo can never drop one (a full list is an error of the step anyway,
/// [`crate::mujoco::Error::Full`]), and the [`NSTACK`] stack. The rows are the loop's `connect`
/// (3) and, per contact, the 4 of a pyramidal friction cone of condim 3 (the default, never
/// changed); the model has no joint limits, friction loss or tendons.
fn size(root: &Body) -> Size {
    fn contacts(b: &Body) -> usize {
        b.geoms
            .iter()
            .map(|g| floor_contacts(&g.shape))
            .sum::<usize>()
            + b.children.iter().map(contacts).sum::<usize>()
    }
    let nconmax = contacts(root);
    Size {
        njmax: 3 + 4 * nconmax,
        nconmax,
        nstack: NSTACK,
    }
}

/// The five-bar monoped of stage2-jump.md §1 for a resolved design, each hip carrying its
/// actuator's reflected inertia as `armature` (the reference's model has none:
/// [`crate::sim::built::ModelVariation`] takes it out for `--physics reference`).
pub fn five_bar(model_name: &str, d: &ResolvedDesign) -> Mjcf {
    let l = &d.design.legs;
    let (l1, l2, l3) = (l.l1, l.l2, l.l3);
    let (m1, m2) = (link_mass(l1), link_mass(l2));
    let base = Body {
        name: names::BASE.into(),
        pos: [0.0, 0.0, 0.0],
        joints: vec![],
        geoms: vec![Geom {
            name: names::TORSO.into(),
            // The x half-size is l3 itself (not l3/2), as in the reference model.
            shape: Shape::Box {
                half: [l3, TORSO_HALF_YZ, TORSO_HALF_YZ],
            },
            mass: Some(d.torso_mass()),
            contype: None,
            conaffinity: None,
            rgba: Some([0.5, 0.5, 0.55, 1.0]),
        }],
        sites: vec![],
        children: vec![
            leg(0, -l3 / 2.0, l1, l2, m1, m2, d.left.reflected_inertia_kgm2),
            leg(1, l3 / 2.0, l1, l2, m1, m2, d.right.reflected_inertia_kgm2),
        ],
    };
    let root = Body {
        name: names::ROOT.into(),
        pos: [0.0, 0.0, d.z0],
        joints: vec![
            Joint {
                name: names::SLIDE_X.into(),
                kind: "slide",
                axis: [1.0, 0.0, 0.0],
                armature: None,
            },
            Joint {
                name: names::SLIDE_Z.into(),
                kind: "slide",
                axis: [0.0, 0.0, 1.0],
                armature: None,
            },
        ],
        geoms: vec![],
        sites: vec![],
        children: vec![base],
    };
    Mjcf {
        model: model_name.to_string(),
        option: Options {
            timestep: 0.001,
            integrator: "implicit",
        },
        size: Some(size(&root)),
        defaults: Defaults {
            joint_damping: 0.1,
            geom_friction: [2.0, 0.005, 0.0001],
            geom_solref: None,
            geom_contype: 1,
            geom_conaffinity: 2,
        },
        world_geoms: vec![Geom {
            name: names::FLOOR.into(),
            shape: Shape::Plane {
                size: [5.0, 5.0, 0.25],
            },
            mass: None,
            contype: Some(2),
            conaffinity: Some(1),
            rgba: Some([0.8, 0.85, 0.8, 1.0]),
        }],
        bodies: vec![root],
        equality: vec![Connect {
            name: names::LOOP.into(),
            body1: names::SHANK_BODIES[0].into(),
            body2: names::SHANK_BODIES[1].into(),
            anchor: [l2, 0.0, 0.0],
            solref: [0.01, 1.0],
            solimp: [0.9, 0.95, 0.001],
        }],
        motors: vec![
            Motor {
                name: names::MOTORS[0].into(),
                joint: names::HIPS[0].into(),
                ctrl_limit: d.left.ctrl_limit(),
            },
            Motor {
                name: names::MOTORS[1].into(),
                joint: names::HIPS[1].into(),
                ctrl_limit: d.right.ctrl_limit(),
            },
        ],
        // The start pose (slides at 0, hips and knees from the inverse kinematics), so that a
        // viewer shows where the jump begins; a pose out of reach has none (such a design is
        // refused before it is built).
        keyframes: d
            .start_pose()
            .map(|q| Keyframe {
                name: names::START_KEY.into(),
                qpos: vec![0.0, 0.0, q[0], q[1], q[2], q[3]],
            })
            .into_iter()
            .collect(),
        light: true,
    }
}

/// Solver settings written after loading (stage2-jump.md §1.1): 500 iterations, tolerance 1e-10.
pub(crate) const SOLVER: SolverOverrides = SolverOverrides {
    iterations: 500,
    tolerance: 1e-10,
};

/// The post-load patch: solver settings, and the body2-side anchor of the loop-closing
/// `connect` (equality 0) set to the right tip (l2, 0, 0) (stage2-jump.md §1.7.3).
pub fn anchor_patch(l2: f64) -> ModelPatch {
    ModelPatch {
        solver: Some(SOLVER),
        eq_data: vec![(0, 3, l2), (0, 4, 0.0), (0, 5, 0.0)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mujoco::{Model, ObjType};
    use crate::test_support::nominal;

    #[test]
    fn golden_file() {
        // The reference's model of the nominal design (no armature), byte for byte. Regenerate
        // deliberately with `FIVEBAR_BLESS=1 cargo test golden_file` if the layout changes.
        let mut mjcf = five_bar("nominal", &nominal());
        crate::sim::audit::Physics::Reference
            .variation()
            .apply(&mut mjcf);
        let xml = mjcf.to_xml();
        if std::env::var_os("FIVEBAR_BLESS").is_some() {
            std::fs::write("tests/golden/nominal.xml", &xml).unwrap();
        }
        assert_eq!(xml, include_str!("../../tests/golden/nominal.xml"));
    }

    #[test]
    fn compiled_nominal_matches_spec_check_values() {
        // stage2-jump.md §1.2.
        let d = nominal();
        let xml = five_bar("nominal", &d).to_xml();
        let m = Model::from_xml_str_patched(&xml, &anchor_patch(0.302)).unwrap();
        assert_eq!(
            (m.nq(), m.nv(), m.nbody(), m.ngeom(), m.nu()),
            (6, 6, 7, 8, 2)
        );
        let mass = m.body_mass();
        let inertia = m.body_inertia();
        let ipos = m.body_ipos();
        let base = m.id(ObjType::Body, "base").unwrap();
        // The spec prints inertias to 6 significant digits: compare to that precision.
        let close6 = |a: f64, b: f64| ((a - b) / b).abs() < 5e-6;
        assert!((mass[base] - 1.706).abs() < 1e-12);
        for (k, v) in [0.00284333, 0.0103071, 0.0103071].iter().enumerate() {
            assert!(close6(inertia[3 * base + k], *v), "base inertia {k}");
        }
        for side in ["left", "right"] {
            let b1 = m.id(ObjType::Body, &format!("l1_{side}")).unwrap();
            let b2 = m.id(ObjType::Body, &format!("l2_{side}")).unwrap();
            assert!((mass[b1] - 0.481).abs() < 1e-12);
            assert!((mass[b2] - 0.4851).abs() < 1e-12);
            assert!((ipos[3 * b1] - 0.1485).abs() < 1e-12);
            assert!((ipos[3 * b2] - 0.151).abs() < 1e-12);
            for (k, v) in [0.00468174, 0.00468174, 0.000211312].iter().enumerate() {
                assert!(close6(inertia[3 * b1 + k], *v), "l1 inertia {k}");
            }
            for (k, v) in [0.00463675, 0.00463675, 0.00014858].iter().enumerate() {
                assert!(close6(inertia[3 * b2 + k], *v), "l2 inertia {k}");
            }
        }
        let cr = m.actuator_ctrlrange();
        assert!((cr[1] - 19.636409554723574).abs() < 1e-12);
        assert_eq!(m.solver_iterations(), 500);
        assert_eq!(m.solver_tolerance(), 1e-10);
    }

    #[test]
    fn the_start_keyframe_holds_the_ik_pose_and_leaves_qpos0_alone() {
        // stage2-jump.md §5.5: the nominal start pose.
        let xml = five_bar("nominal", &nominal()).to_xml();
        let m = Model::from_xml_str_patched(&xml, &anchor_patch(0.302)).unwrap();
        assert_eq!(m.nkey(), 1);
        let key = m.key_qpos(0);
        let want = [
            0.0,
            0.0,
            -2.413223006306,
            2.06758349012737,
            -0.728369647283794,
            -2.06758349012737,
        ];
        for (got, want) in key.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{key:?}");
        }
        // qpos0 is all zeros (the reference layout): a reset does not load the keyframe.
        let mut d = crate::mujoco::Data::new(&m).unwrap();
        d.reset();
        assert!(d.qpos().iter().all(|&q| q == 0.0), "{:?}", d.qpos());
    }

    #[test]
    fn anchor_fix_is_needed_and_applied() {
        // stage2-jump.md §1.7.3: 2.2 compiles eq_data = (l2,0,0 | l2 − l3,0,0).
        let xml = five_bar("nominal", &nominal()).to_xml();
        let raw = Model::from_xml_str(&xml).unwrap();
        let e = raw.eq_data(0);
        assert!(
            (e[0] - 0.302).abs() < 1e-15 && (e[3] - 0.177).abs() < 1e-12,
            "{e:?}"
        );
        let fixed = Model::from_xml_str_patched(&xml, &anchor_patch(0.302)).unwrap();
        assert_eq!(&fixed.eq_data(0)[..6], &[0.302, 0.0, 0.0, 0.302, 0.0, 0.0]);
    }

    #[test]
    fn compiled_nominal_ids_and_orders_match_spec() {
        // stage2-jump.md §1.2: nq = nv = 6 in the order [slide_x, slide_z, hip_left, knee_left,
        // hip_right, knee_right] (dof addresses 0..5); bodies world, root, base, l1_left,
        // l2_left, l1_right, l2_right = 0..6; geoms floor, torso, thigh_left, shank_left,
        // foot_left, thigh_right, shank_right, foot_right = 0..7; 2 sites, 2 actuators, and the
        // connect equality is id 0.
        let xml = five_bar("nominal", &nominal()).to_xml();
        let m = Model::from_xml_str_patched(&xml, &anchor_patch(0.302)).unwrap();
        assert_eq!(
            (m.nq(), m.nv(), m.nsite(), m.nu(), m.neq()),
            (6, 6, 2, 2, 1)
        );
        let joints = [
            "slide_x",
            "slide_z",
            "hip_left",
            "knee_left",
            "hip_right",
            "knee_right",
        ];
        for (k, name) in joints.iter().enumerate() {
            let j = m.id(ObjType::Joint, name).unwrap();
            assert_eq!((m.joint_qpos_adr(j), m.joint_dof_adr(j)), (k, k), "{name}");
        }
        let bodies = [
            "world", "root", "base", "l1_left", "l2_left", "l1_right", "l2_right",
        ];
        for (k, name) in bodies.iter().enumerate() {
            assert_eq!(m.id(ObjType::Body, name).unwrap(), k, "{name}");
        }
        let geoms = [
            "floor",
            "torso",
            "thigh_left",
            "shank_left",
            "foot_left",
            "thigh_right",
            "shank_right",
            "foot_right",
        ];
        assert_eq!(m.ngeom(), geoms.len());
        for (k, name) in geoms.iter().enumerate() {
            assert_eq!(m.id(ObjType::Geom, name).unwrap(), k, "{name}");
        }
        assert_eq!(m.id(ObjType::Actuator, "motor_left").unwrap(), 0);
        assert_eq!(m.id(ObjType::Actuator, "motor_right").unwrap(), 1);
    }
}
