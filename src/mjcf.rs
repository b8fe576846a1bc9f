//! MJCF generation: a typed model of the few MJCF elements the five-bar needs, written with
//! quick-xml (never by string concatenation), and the five-bar model of stage2-jump.md §1 in the
//! reference layout.
//!
//! Layout (§1.7.4): every hinge at 0 puts all links along +x, as in the reference model. The loop
//! is closed by a `connect` equality between the two shank tips. MuJoCo 2.2 has no `site1/site2`
//! on `connect`, so it is written in the body form (§1.7.2); 2.2 then computes the body2 anchor
//! from the open qpos0 pose, which is wrong, and [`anchor_patch`] gives the post-load fix of
//! §1.7.3 (`eq_data[3..6] = (l2, 0, 0)`). Closing the loop in the XML instead (pre-rotated bodies)
//! changes `body_invweight0` and so the published numbers; that is why this layout is kept.

use std::io::Cursor;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

use crate::design::ResolvedDesign;
use crate::linkmass::link_mass;
use crate::mujoco::{ModelPatch, SolverOverrides};

/// `option` element.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Time step [s].
    pub timestep: f64,
    /// Integrator name (`Euler`, `implicit`; `RK4` is refused by the episode).
    pub integrator: &'static str,
}

/// A joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    /// `slide` or `hinge`.
    pub kind: &'static str,
    pub axis: [f64; 3],
}

/// Geometry of a geom.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Plane with MJCF size (x half-size, y half-size, grid spacing).
    Plane { size: [f64; 3] },
    /// Box with half-sizes.
    Box { half: [f64; 3] },
    /// Capsule between two points with a radius.
    Capsule { fromto: [f64; 6], radius: f64 },
    /// Sphere at a position.
    Sphere { pos: [f64; 3], radius: f64 },
}

/// A geom.
#[derive(Debug, Clone, PartialEq)]
pub struct Geom {
    pub name: String,
    pub shape: Shape,
    /// Mass [kg]; `None` lets MuJoCo use the default density.
    pub mass: Option<f64>,
    /// Contact type/affinity bits (`None`: the default class).
    pub contype: Option<i32>,
    pub conaffinity: Option<i32>,
    /// Colour (display only).
    pub rgba: Option<[f64; 4]>,
}

/// A site.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    pub name: String,
    pub pos: [f64; 3],
}

/// A body and its subtree.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub pos: [f64; 3],
    pub joints: Vec<Joint>,
    pub geoms: Vec<Geom>,
    pub sites: Vec<Site>,
    pub children: Vec<Body>,
}

/// A `connect` equality in the 2.2 body form.
#[derive(Debug, Clone, PartialEq)]
pub struct Connect {
    pub name: String,
    pub body1: String,
    pub body2: String,
    /// Anchor in body1's frame [m].
    pub anchor: [f64; 3],
    pub solref: [f64; 2],
    pub solimp: [f64; 3],
}

/// A `motor` actuator on a joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    pub name: String,
    pub joint: String,
    /// Symmetric control range ±limit [N·m].
    pub ctrl_limit: f64,
}

/// Defaults applied to every joint and geom.
#[derive(Debug, Clone, PartialEq)]
pub struct Defaults {
    pub joint_damping: f64,
    pub geom_friction: [f64; 3],
    pub geom_contype: i32,
    pub geom_conaffinity: i32,
}

/// A complete MJCF document.
#[derive(Debug, Clone, PartialEq)]
pub struct Mjcf {
    pub model: String,
    pub option: Options,
    pub defaults: Defaults,
    pub world_geoms: Vec<Geom>,
    pub bodies: Vec<Body>,
    pub equality: Vec<Connect>,
    pub motors: Vec<Motor>,
}

fn fmt_vec(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn fmt_f(x: f64) -> String {
    format!("{x}")
}

type W = Writer<Cursor<Vec<u8>>>;

fn empty(w: &mut W, tag: &str, attrs: &[(&str, String)]) {
    let mut e = BytesStart::new(tag);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    w.write_event(Event::Empty(e))
        .expect("writing to memory cannot fail");
}

fn open(w: &mut W, tag: &str, attrs: &[(&str, String)]) {
    let mut e = BytesStart::new(tag);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    w.write_event(Event::Start(e))
        .expect("writing to memory cannot fail");
}

fn close(w: &mut W, tag: &str) {
    w.write_event(Event::End(BytesEnd::new(tag)))
        .expect("writing to memory cannot fail");
}

impl Geom {
    fn write(&self, w: &mut W) {
        let mut a: Vec<(&str, String)> = vec![("name", self.name.clone())];
        match &self.shape {
            Shape::Plane { size } => {
                a.push(("type", "plane".into()));
                a.push(("size", fmt_vec(size)));
            }
            Shape::Box { half } => {
                a.push(("type", "box".into()));
                a.push(("size", fmt_vec(half)));
            }
            Shape::Capsule { fromto, radius } => {
                a.push(("type", "capsule".into()));
                a.push(("fromto", fmt_vec(fromto)));
                a.push(("size", fmt_f(*radius)));
            }
            Shape::Sphere { pos, radius } => {
                a.push(("type", "sphere".into()));
                a.push(("pos", fmt_vec(pos)));
                a.push(("size", fmt_f(*radius)));
            }
        }
        if let Some(m) = self.mass {
            a.push(("mass", fmt_f(m)));
        }
        if let Some(c) = self.contype {
            a.push(("contype", c.to_string()));
        }
        if let Some(c) = self.conaffinity {
            a.push(("conaffinity", c.to_string()));
        }
        if let Some(c) = self.rgba {
            a.push(("rgba", fmt_vec(&c)));
        }
        empty(w, "geom", &a);
    }
}

impl Body {
    fn write(&self, w: &mut W) {
        open(
            w,
            "body",
            &[("name", self.name.clone()), ("pos", fmt_vec(&self.pos))],
        );
        for j in &self.joints {
            empty(
                w,
                "joint",
                &[
                    ("name", j.name.clone()),
                    ("type", j.kind.into()),
                    ("axis", fmt_vec(&j.axis)),
                ],
            );
        }
        for g in &self.geoms {
            g.write(w);
        }
        for s in &self.sites {
            empty(
                w,
                "site",
                &[("name", s.name.clone()), ("pos", fmt_vec(&s.pos))],
            );
        }
        for c in &self.children {
            c.write(w);
        }
        close(w, "body");
    }
}

impl Mjcf {
    /// The document as MJCF text.
    pub fn to_xml(&self) -> String {
        let mut w = Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 2);
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("utf-8"), None)))
            .expect("writing to memory cannot fail");
        open(&mut w, "mujoco", &[("model", self.model.clone())]);
        empty(
            &mut w,
            "compiler",
            &[
                ("angle", "radian".into()),
                ("inertiafromgeom", "true".into()),
                ("autolimits", "true".into()),
            ],
        );
        empty(
            &mut w,
            "option",
            &[
                ("timestep", fmt_f(self.option.timestep)),
                ("integrator", self.option.integrator.into()),
            ],
        );
        open(&mut w, "default", &[]);
        empty(
            &mut w,
            "joint",
            &[("damping", fmt_f(self.defaults.joint_damping))],
        );
        empty(
            &mut w,
            "geom",
            &[
                ("friction", fmt_vec(&self.defaults.geom_friction)),
                ("contype", self.defaults.geom_contype.to_string()),
                ("conaffinity", self.defaults.geom_conaffinity.to_string()),
            ],
        );
        close(&mut w, "default");
        open(&mut w, "worldbody", &[]);
        // Display only: a light so that mujoco-simulate shows the model lit.
        empty(
            &mut w,
            "light",
            &[
                ("name", "sun".into()),
                ("pos", "0 0 3".into()),
                ("dir", "0 0 -1".into()),
                ("directional", "true".into()),
            ],
        );
        for g in &self.world_geoms {
            g.write(&mut w);
        }
        for b in &self.bodies {
            b.write(&mut w);
        }
        close(&mut w, "worldbody");
        if !self.equality.is_empty() {
            open(&mut w, "equality", &[]);
            for c in &self.equality {
                empty(
                    &mut w,
                    "connect",
                    &[
                        ("name", c.name.clone()),
                        ("body1", c.body1.clone()),
                        ("body2", c.body2.clone()),
                        ("anchor", fmt_vec(&c.anchor)),
                        ("solref", fmt_vec(&c.solref)),
                        ("solimp", fmt_vec(&c.solimp)),
                    ],
                );
            }
            close(&mut w, "equality");
        }
        if !self.motors.is_empty() {
            open(&mut w, "actuator", &[]);
            for m in &self.motors {
                empty(
                    &mut w,
                    "motor",
                    &[
                        ("name", m.name.clone()),
                        ("joint", m.joint.clone()),
                        ("gear", "1".into()),
                        ("ctrllimited", "true".into()),
                        ("ctrlrange", fmt_vec(&[-m.ctrl_limit, m.ctrl_limit])),
                    ],
                );
            }
            close(&mut w, "actuator");
        }
        close(&mut w, "mujoco");
        let mut s = String::from_utf8(w.into_inner().into_inner()).expect("quick-xml writes UTF-8");
        s.push('\n');
        s
    }
}

/// Capsule radius of the thighs [m].
pub const THIGH_RADIUS: f64 = 0.03;
/// Capsule radius of the shanks [m].
pub const SHANK_RADIUS: f64 = 0.025;
/// Radius of the (massless) foot spheres [m].
pub const FOOT_RADIUS: f64 = 0.03;
/// Torso half-sizes in y and z [m].
pub const TORSO_HALF_YZ: f64 = 0.05;

fn leg(side: &str, hip_x: f64, l1: f64, l2: f64, m1: f64, m2: f64) -> Body {
    let axis = [0.0, -1.0, 0.0];
    Body {
        name: format!("l1_{side}"),
        pos: [hip_x, 0.0, 0.0],
        joints: vec![Joint {
            name: format!("hip_{side}"),
            kind: "hinge",
            axis,
        }],
        geoms: vec![Geom {
            name: format!("thigh_{side}"),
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
            name: format!("l2_{side}"),
            pos: [l1, 0.0, 0.0],
            joints: vec![Joint {
                name: format!("knee_{side}"),
                kind: "hinge",
                axis,
            }],
            geoms: vec![
                Geom {
                    name: format!("shank_{side}"),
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
                    name: format!("foot_{side}"),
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
                name: format!("{side}_tip"),
                pos: [l2, 0.0, 0.0],
            }],
            children: vec![],
        }],
    }
}

/// The five-bar monoped of stage2-jump.md §1 for a resolved design.
pub fn five_bar(model_name: &str, d: &ResolvedDesign) -> Mjcf {
    let l = &d.design.legs;
    let (l1, l2, l3) = (l.l1, l.l2, l.l3);
    let (m1, m2) = (link_mass(l1), link_mass(l2));
    let base = Body {
        name: "base".into(),
        pos: [0.0, 0.0, 0.0],
        joints: vec![],
        geoms: vec![Geom {
            name: "torso".into(),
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
            leg("left", -l3 / 2.0, l1, l2, m1, m2),
            leg("right", l3 / 2.0, l1, l2, m1, m2),
        ],
    };
    let root = Body {
        name: "root".into(),
        pos: [0.0, 0.0, d.z0],
        joints: vec![
            Joint {
                name: "slide_x".into(),
                kind: "slide",
                axis: [1.0, 0.0, 0.0],
            },
            Joint {
                name: "slide_z".into(),
                kind: "slide",
                axis: [0.0, 0.0, 1.0],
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
        defaults: Defaults {
            joint_damping: 0.1,
            geom_friction: [2.0, 0.005, 0.0001],
            geom_contype: 1,
            geom_conaffinity: 2,
        },
        world_geoms: vec![Geom {
            name: "floor".into(),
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
            name: "loop".into(),
            body1: "l2_left".into(),
            body2: "l2_right".into(),
            anchor: [l2, 0.0, 0.0],
            solref: [0.01, 1.0],
            solimp: [0.9, 0.95, 0.001],
        }],
        motors: vec![
            Motor {
                name: "motor_left".into(),
                joint: "hip_left".into(),
                ctrl_limit: d.left.ctrl_limit(),
            },
            Motor {
                name: "motor_right".into(),
                joint: "hip_right".into(),
                ctrl_limit: d.right.ctrl_limit(),
            },
        ],
    }
}

/// Solver settings written after loading (stage2-jump.md §1.1): 500 iterations, tolerance 1e-10.
pub const SOLVER: SolverOverrides = SolverOverrides {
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
    use crate::design::{Design, NoTable};
    use crate::mujoco::{Model, ObjType};

    fn nominal() -> ResolvedDesign {
        Design::from_toml_str(crate::test_support::NOMINAL_WITH_OVERRIDES)
            .unwrap()
            .resolve(&NoTable)
            .unwrap()
    }

    #[test]
    fn golden_file() {
        // The generated XML of the nominal design, byte for byte. Regenerate deliberately with
        // `FIVEBAR_BLESS=1 cargo test golden_file` if the layout changes.
        let xml = five_bar("nominal", &nominal()).to_xml();
        if std::env::var_os("FIVEBAR_BLESS").is_some() {
            std::fs::write("tests/golden/nominal.xml", &xml).unwrap();
        }
        assert_eq!(xml, include_str!("../tests/golden/nominal.xml"));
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
