//! The typed model of the few MJCF elements the five-bar needs, and its writer (quick-xml,
//! never string concatenation).

use std::io::Cursor;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

/// `option` element.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Options {
    /// Time step \[s\].
    pub timestep: f64,
    /// Integrator name (`Euler`, `implicit`; `RK4` is refused by the episode).
    pub integrator: &'static str,
}

/// `size` element: what MuJoCo allocates in every `mjData` of the model (fivebar's and the one
/// the compiler makes inside `mj_loadXML`), instead of its defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Size {
    /// Constraint rows (`njmax`).
    pub njmax: usize,
    /// Contacts (`nconmax`).
    pub nconmax: usize,
    /// The scratch stack, in mjtNums (`nstack`).
    pub nstack: usize,
}

/// A joint.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Joint {
    pub name: String,
    /// `slide` or `hinge`.
    pub kind: &'static str,
    pub axis: [f64; 3],
    /// Inertia added to the joint's own degree of freedom [kg·m² for a hinge] (`armature`:
    /// a rotor and gears reflected through their ratio); `None` writes none (MuJoCo's 0).
    pub armature: Option<f64>,
}

/// Geometry of a geom.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Shape {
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
pub(crate) struct Geom {
    pub name: String,
    pub shape: Shape,
    /// Mass \[kg\]; `None` lets MuJoCo use the default density.
    pub mass: Option<f64>,
    /// Contact type/affinity bits (`None`: the default class).
    pub contype: Option<i32>,
    pub conaffinity: Option<i32>,
    /// Colour (display only).
    pub rgba: Option<[f64; 4]>,
}

/// A site.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Site {
    pub name: String,
    pub pos: [f64; 3],
}

/// A body and its subtree.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Body {
    pub name: String,
    pub pos: [f64; 3],
    pub joints: Vec<Joint>,
    pub geoms: Vec<Geom>,
    pub sites: Vec<Site>,
    pub children: Vec<Body>,
}

/// A `connect` equality in the 2.2 body form.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Connect {
    pub name: String,
    pub body1: String,
    pub body2: String,
    /// Anchor in body1's frame \[m\].
    pub anchor: [f64; 3],
    pub solref: [f64; 2],
    pub solimp: [f64; 3],
}

/// A `motor` actuator on a joint.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Motor {
    pub name: String,
    pub joint: String,
    /// Symmetric control range ±limit [N·m].
    pub ctrl_limit: f64,
}

/// A keyframe: a named state that viewers (`mujoco-simulate`'s Load key) and
/// `mj_resetDataKeyframe` can restore. It does not change `qpos0` or the simulation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Keyframe {
    pub name: String,
    /// Generalized positions, nq values in the model's qpos order.
    pub qpos: Vec<f64>,
}

/// Defaults applied to every joint and geom.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Defaults {
    pub joint_damping: f64,
    pub geom_friction: [f64; 3],
    /// Contact `solref` (time constant \[s\], damping ratio); `None` leaves MuJoCo's (0.02, 1).
    pub geom_solref: Option<[f64; 2]>,
    pub geom_contype: i32,
    pub geom_conaffinity: i32,
}

/// A complete MJCF document.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Mjcf {
    pub model: String,
    pub option: Options,
    /// `None` leaves MuJoCo's default sizes.
    pub size: Option<Size>,
    pub defaults: Defaults,
    pub world_geoms: Vec<Geom>,
    pub bodies: Vec<Body>,
    pub equality: Vec<Connect>,
    pub motors: Vec<Motor>,
    pub keyframes: Vec<Keyframe>,
    /// Write a directional light (display only: `mujoco-simulate` shows the model lit).
    pub light: bool,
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
            let mut attrs = vec![
                ("name", j.name.clone()),
                ("type", j.kind.into()),
                ("axis", fmt_vec(&j.axis)),
            ];
            if let Some(a) = j.armature {
                attrs.push(("armature", fmt_f(a)));
            }
            empty(w, "joint", &attrs);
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

impl Body {
    fn clear_colours(&mut self) {
        for g in &mut self.geoms {
            g.rgba = None;
        }
        for c in &mut self.children {
            c.clear_colours();
        }
    }

    fn geom_mut(&mut self, name: &str) -> Option<&mut Geom> {
        if let Some(g) = self.geoms.iter_mut().find(|g| g.name == name) {
            return Some(g);
        }
        self.children.iter_mut().find_map(|c| c.geom_mut(name))
    }

    fn joint_mut(&mut self, name: &str) -> Option<&mut Joint> {
        if let Some(j) = self.joints.iter_mut().find(|j| j.name == name) {
            return Some(j);
        }
        self.children.iter_mut().find_map(|c| c.joint_mut(name))
    }
}

impl Mjcf {
    /// Leave out what only a viewer uses: the light, the geoms' colours and the keyframes (none
    /// of them enters the physics, and `mj_step` never reads them). MuJoCo parses each number
    /// through a string stream, and these are a tenth of what a load costs (docs/performance.md),
    /// so the model a candidate simulates goes without them; the files written for inspection
    /// keep them.
    pub(crate) fn without_display(mut self) -> Mjcf {
        self.light = false;
        self.keyframes.clear();
        for g in &mut self.world_geoms {
            g.rgba = None;
        }
        for b in &mut self.bodies {
            b.clear_colours();
        }
        self
    }

    /// The geom called `name`, anywhere in the body tree.
    pub(crate) fn geom_mut(&mut self, name: &str) -> Option<&mut Geom> {
        self.bodies.iter_mut().find_map(|b| b.geom_mut(name))
    }

    /// The joint called `name`, anywhere in the body tree.
    pub(crate) fn joint_mut(&mut self, name: &str) -> Option<&mut Joint> {
        self.bodies.iter_mut().find_map(|b| b.joint_mut(name))
    }

    /// The document as MJCF text.
    pub(crate) fn to_xml(&self) -> String {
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
        if let Some(size) = &self.size {
            empty(
                &mut w,
                "size",
                &[
                    ("njmax", size.njmax.to_string()),
                    ("nconmax", size.nconmax.to_string()),
                    ("nstack", size.nstack.to_string()),
                ],
            );
        }
        open(&mut w, "default", &[]);
        empty(
            &mut w,
            "joint",
            &[("damping", fmt_f(self.defaults.joint_damping))],
        );
        let mut geom = vec![
            ("friction", fmt_vec(&self.defaults.geom_friction)),
            ("contype", self.defaults.geom_contype.to_string()),
            ("conaffinity", self.defaults.geom_conaffinity.to_string()),
        ];
        if let Some(s) = self.defaults.geom_solref {
            geom.push(("solref", fmt_vec(&s)));
        }
        empty(&mut w, "geom", &geom);
        close(&mut w, "default");
        open(&mut w, "worldbody", &[]);
        if self.light {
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
        }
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
        if !self.keyframes.is_empty() {
            open(&mut w, "keyframe", &[]);
            for k in &self.keyframes {
                empty(
                    &mut w,
                    "key",
                    &[("name", k.name.clone()), ("qpos", fmt_vec(&k.qpos))],
                );
            }
            close(&mut w, "keyframe");
        }
        close(&mut w, "mujoco");
        let mut s = String::from_utf8(w.into_inner().into_inner()).expect("quick-xml writes UTF-8");
        s.push('\n');
        s
    }
}
