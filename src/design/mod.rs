//! Design description: the file format (`[legs]`, `[controller]`, `[actuator.left]`,
//! `[actuator.right]`), its validation, and its resolution into the physical values the model
//! and the episode need (stage2-jump.md §4–§5).
//!
//! ```toml
//! [legs]              # metres
//! l1 = 0.297          # thigh (upper link) length
//! l2 = 0.302          # shank (lower link) length
//! l3 = 0.125          # distance between the two hips
//! z0 = 0.3            # initial base height: must lie in [|l1-l2|, l1+l2], and is then
//!                     # clipped to [|l1-l2|, l1+l2-0.01] as the reference does; the feet,
//!                     # l3/2 beside the hips and that far below, must be within l1+l2
//!
//! [controller]        # virtual spring-damper (stage2-jump.md §6.4); K, C, T, l0 ≥ 0; the
//!                     # parameters are the controller's (crate::controller), `kind = "…"`
//!                     # names another controller
//! K = 197.4           # leg spring stiffness [N/m]
//! C = 7.7             # leg damping [N·s/m]
//! T = 11.0            # torsional stiffness of the leg angle [N·m/rad]
//! l0 = 4.2            # spring rest length [m]
//! alpha0 = 1.50       # leg-angle set point [rad]
//!
//! [actuator.left]
//! motor = "U10"       # U8 U10 U12 MN8014 VT8020 MAD_M6C12
//! gear_ratio = 6.0    # within 0.1 of the Stage-1 table's ratios (4 to 35), unless
//!                     # mass_kg and efficiency are both given
//! # optional overrides: mass_kg, efficiency, torque_limit_nm (before efficiency), and the
//! # motor's supply_voltage_v (default: rated), resistance_ohm (coil), current_limit_a
//! # (default: continuous; the torque limit follows it), rotor_inertia_kgm2 (the rotor's J),
//! # reflected_inertia_kgm2 (the hip's whole armature; 0: none) (docs/motors.md)
//! [actuator.right]
//! motor = "U10"
//! gear_ratio = 6.0
//! ```

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

pub use crate::controller::ControllerParams;
use crate::error::{num, one_line};
use crate::motors::Motor;

pub mod csv;
pub mod kinematics;

/// Errors in a design file or design values.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML/JSON or does not have the expected keys.
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    /// A value is out of range.
    #[error("{0}")]
    Invalid(String),
    /// No mass/efficiency for an actuator.
    #[error("{0}")]
    NoActuatorData(String),
}

/// Leg geometry \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Legs {
    /// Thigh (upper link) length \[m\].
    pub l1: f64,
    /// Shank (lower link) length \[m\].
    pub l2: f64,
    /// Distance between the hips \[m\].
    pub l3: f64,
    /// Initial base height \[m\], before the clip of stage2-jump.md §5.1.
    pub z0: f64,
}

/// One hip actuator: a motor, a gear ratio and optional overrides of the Stage-1 values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Motor code.
    pub motor: Motor,
    /// Gear ratio (raw; used as is for the torque limit, rounded to 0.1 for the table lookup).
    pub gear_ratio: f64,
    /// Actuator mass override \[kg\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Gearbox efficiency override [-].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub efficiency: Option<f64>,
    /// Torque limit override [N·m], before efficiency (stage2-jump.md §4.2: τmax = T_cont·g).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit_nm: Option<f64>,
    /// Supply voltage of the motor \[V\] (default: its rated voltage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supply_voltage_v: Option<f64>,
    /// Coil resistance \[Ω\] (default: the motor's data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resistance_ohm: Option<f64>,
    /// Current limit \[A\] (default: the continuous current); the torque limit follows it
    /// unless `torque_limit_nm` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_limit_a: Option<f64>,
    /// Moment of inertia of the motor's rotor [kg·m²] (default: `models/motors.toml`); the hip
    /// carries it times g².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotor_inertia_kgm2: Option<f64>,
    /// The whole inertia the actuator reflects to the hip, rotor and gearbox [kg·m²] (default:
    /// J_rotor·g² plus the Stage-1 gearbox's share); 0 leaves the hip without armature.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflected_inertia_kgm2: Option<f64>,
}

impl ActuatorSpec {
    /// `motor` at `gear_ratio`, every other value from the motor data and the Stage-1 table.
    pub(crate) fn new(motor: Motor, gear_ratio: f64) -> ActuatorSpec {
        ActuatorSpec {
            motor,
            gear_ratio,
            mass_kg: None,
            efficiency: None,
            torque_limit_nm: None,
            supply_voltage_v: None,
            resistance_ohm: None,
            current_limit_a: None,
            rotor_inertia_kgm2: None,
            reflected_inertia_kgm2: None,
        }
    }
}

/// The two hip actuators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuators {
    /// Left hip.
    pub left: ActuatorSpec,
    /// Right hip.
    pub right: ActuatorSpec,
}

/// A complete design, as stored in a design file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// Leg geometry.
    pub legs: Legs,
    /// The controller and its parameters.
    pub controller: ControllerParams,
    /// Hip actuators.
    pub actuator: Actuators,
}

fn finite(name: &str, v: f64) -> Result<f64, DesignError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(DesignError::Invalid(format!(
            "{name} = {} is not a finite number",
            num(v)
        )))
    }
}

fn positive(name: &str, v: f64) -> Result<f64, DesignError> {
    finite(name, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(DesignError::Invalid(format!(
            "{name} = {} must be positive",
            num(v)
        )))
    }
}

/// A TOML error in one line: the line of `text` it is on, that line (cut to 60 characters), and
/// the parser's message without its own position.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let message = one_line(e.message());
    let Some(start) = e.span().map(|s| s.start.min(text.len())) else {
        return message;
    };
    let Some(head) = text.get(..start) else {
        return message;
    };
    let line = head.matches('\n').count() + 1;
    let source: String = text
        .lines()
        .nth(line - 1)
        .unwrap_or("")
        .trim()
        .chars()
        .take(60)
        .collect();
    if source.is_empty() {
        format!("line {line}: {message}")
    } else {
        format!("line {line} ({source}): {message}")
    }
}

fn non_negative(name: &str, v: f64) -> Result<f64, DesignError> {
    finite(name, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(DesignError::Invalid(format!(
            "{name} = {} must not be negative",
            num(v)
        )))
    }
}

impl DesignError {
    /// The same error, its parse or validation message named by where the design came from
    /// (`path`: a file, or a program's `design`, `designs[3]`).
    fn at(self, path: &str) -> DesignError {
        match self {
            DesignError::Parse { message, .. } | DesignError::Invalid(message) => {
                DesignError::Parse {
                    path: path.to_string(),
                    message,
                }
            }
            other => other,
        }
    }
}

/// serde_json's message without the ` at line L column C` it appends.
fn json_message_without_position(e: &serde_json::Error) -> String {
    let text = one_line(&e.to_string());
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    text.strip_suffix(&suffix).unwrap_or(&text).to_string()
}

impl Design {
    /// Read a design file: TOML, or JSON if the extension is `.json`.
    pub(crate) fn from_file(path: &Path) -> Result<Design, DesignError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| DesignError::Read {
            path: p.clone(),
            source,
        })?;
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let design = if is_json {
            Design::from_json_str(&text)
        } else {
            Design::from_toml_str(&text)
        };
        design.map_err(|e| e.at(&p))
    }

    /// Parse and validate TOML text. A parse error names the line it is on and what the line
    /// says (`line 22 (reflected_inertia_kgm2 = "big"): invalid type: …`).
    pub fn from_toml_str(text: &str) -> Result<Design, DesignError> {
        let d: Design = toml::from_str(text).map_err(|e| DesignError::Parse {
            path: String::new(),
            message: toml_message(text, &e),
        })?;
        d.validate()?;
        Ok(d)
    }

    /// Parse and validate a design handed over as JSON by a program (the Python module's dicts):
    /// an error names `origin` (`design`, `designs[3]`) and the key path inside it
    /// (`actuator.left.motor`), never a position in the JSON text, which the user did not write.
    pub fn from_keyed_json(text: &str, origin: &str) -> Result<Design, DesignError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let d: Design = serde_path_to_error::deserialize(de).map_err(|e| {
            let keys = e.path().to_string();
            let inner = e.into_inner();
            let message = json_message_without_position(&inner);
            DesignError::Parse {
                path: if keys == "." {
                    origin.to_string()
                } else {
                    format!("{origin}: {keys}")
                },
                message,
            }
        })?;
        d.validate().map_err(|e| e.at(origin))?;
        Ok(d)
    }

    /// Parse and validate JSON text.
    pub(crate) fn from_json_str(text: &str) -> Result<Design, DesignError> {
        let d: Design = serde_json::from_str(text).map_err(|e| DesignError::Parse {
            path: String::new(),
            message: one_line(&e.to_string()),
        })?;
        d.validate()?;
        Ok(d)
    }

    /// The same design with the resolved actuators' mass and efficiency written as overrides,
    /// so that it reproduces `resolved` without the Stage-1 table it was resolved with.
    pub(crate) fn with_actuator_values(&self, resolved: &ResolvedDesign) -> Design {
        let mut d = self.clone();
        for (spec, r) in [
            (&mut d.actuator.left, &resolved.left),
            (&mut d.actuator.right, &resolved.right),
        ] {
            spec.mass_kg = Some(r.mass_kg);
            spec.efficiency = Some(r.efficiency);
            spec.reflected_inertia_kgm2 = Some(r.reflected_inertia_kgm2);
        }
        d
    }

    /// The design as TOML text (loadable by [`Design::from_toml_str`]).
    pub(crate) fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a Design always serialises")
    }

    /// Check every value: finite; positive lengths, gear ratios and overrides; non-negative
    /// gains and spring rest length (0 is allowed: the reference bounds include l0 = 0); a start
    /// height the legs can reach (|l1 − l2| ≤ z0 ≤ l1 + l2; inside that range the clip of §5.1
    /// applies); and a start pose the legs can reach once the hips are l3 apart: the clipped z0
    /// and the hip offset l3/2 must pass the two-link inverse kinematics of stage2-jump.md §5.2,
    /// i.e. |l1 − l2| ≤ √((l3/2)² + z0²) ≤ l1 + l2.
    pub fn validate(&self) -> Result<(), DesignError> {
        let l = &self.legs;
        positive("legs.l1", l.l1)?;
        positive("legs.l2", l.l2)?;
        positive("legs.l3", l.l3)?;
        positive("legs.z0", l.z0)?;
        let reach = l.l1 + l.l2;
        let fold = (l.l1 - l.l2).abs();
        // Both bounds are inclusive up to rounding: 0.302 − 0.297 is 0.0050000000000000044, and
        // z0 = 0.005 must pass (the clip then lifts it onto the bound).
        let slack = 1e-12;
        if l.z0 > reach + slack {
            return Err(DesignError::Invalid(format!(
                "legs.z0 = {} is out of reach: it exceeds l1 + l2 = {}",
                num(l.z0),
                num(reach)
            )));
        }
        if l.z0 < fold - slack {
            return Err(DesignError::Invalid(format!(
                "legs.z0 = {} is out of reach: it is below |l1 - l2| = {}",
                num(l.z0),
                num(fold)
            )));
        }
        if reach - 0.01 <= 0.0 {
            return Err(DesignError::Invalid(format!(
                "legs: l1 + l2 = {} leaves no start height: the reference clips z0 to at most \
                 l1 + l2 - 0.01",
                num(reach)
            )));
        }
        // The episode's start pose puts each foot l3/2 sideways from its hip and the clipped z0
        // below it; ask the same inverse kinematics, so that a design that validates never
        // fails with "start pose out of reach".
        let z0 = self.clipped_z0();
        if kinematics::initial_pose(l.l1, l.l2, l.l3, z0).is_err() {
            let foot = (l.l3 / 2.0).hypot(z0);
            let limit = if foot > reach {
                format!("beyond l1 + l2 = {}", num(reach))
            } else {
                format!("within |l1 - l2| = {}", num(fold))
            };
            return Err(DesignError::Invalid(format!(
                "legs: start pose out of reach: with the hips l3 = {} apart and z0 = {} (after \
                 the clip) the feet are {} from the hips, {limit}",
                num(l.l3),
                num(z0),
                num(foot)
            )));
        }
        self.controller.validate().map_err(DesignError::Invalid)?;
        for (side, a) in [
            ("left", &self.actuator.left),
            ("right", &self.actuator.right),
        ] {
            positive(&format!("actuator.{side}.gear_ratio"), a.gear_ratio)?;
            if let Some(m) = a.mass_kg {
                positive(&format!("actuator.{side}.mass_kg"), m)?;
            }
            if let Some(e) = a.efficiency {
                positive(&format!("actuator.{side}.efficiency"), e)?;
                if e > 1.0 {
                    return Err(DesignError::Invalid(format!(
                        "actuator.{side}.efficiency = {} must be at most 1",
                        num(e)
                    )));
                }
            }
            for (key, v) in [
                ("torque_limit_nm", a.torque_limit_nm),
                ("supply_voltage_v", a.supply_voltage_v),
                ("resistance_ohm", a.resistance_ohm),
                ("current_limit_a", a.current_limit_a),
            ] {
                if let Some(v) = v {
                    positive(&format!("actuator.{side}.{key}"), v)?;
                }
            }
            for (key, v) in [
                ("rotor_inertia_kgm2", a.rotor_inertia_kgm2),
                ("reflected_inertia_kgm2", a.reflected_inertia_kgm2),
            ] {
                if let Some(v) = v {
                    non_negative(&format!("actuator.{side}.{key}"), v)?;
                }
            }
        }
        Ok(())
    }

    /// Base height actually used: clip(z0, |l1 − l2|, l1 + l2 − 0.01) (stage2-jump.md §5.1).
    pub(crate) fn clipped_z0(&self) -> f64 {
        let l = &self.legs;
        let lo = (l.l1 - l.l2).abs();
        let hi = l.l1 + l.l2 - 0.01;
        // NumPy's clip: min(max(x, lo), hi).
        l.z0.max(lo).min(hi)
    }
}

/// The published designs of the reference repository (`models/designs`), built in: the name a
/// front gives each, and its TOML.
pub const PUBLISHED: [(&str, &str); 4] = [
    ("nominal", include_str!("../../models/designs/nominal.toml")),
    ("A", include_str!("../../models/designs/published_A.toml")),
    ("B", include_str!("../../models/designs/published_B.toml")),
    ("C", include_str!("../../models/designs/published_C.toml")),
];

/// A design's name from its file: the file stem (`models/designs/nominal.toml` → `nominal`).
pub fn design_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "design".into())
}

/// Read, validate and resolve the design file `path` against `source`; an error in its values
/// names the file.
pub fn load(path: &Path, source: &dyn ActuatorSource) -> Result<ResolvedDesign, DesignError> {
    Design::from_file(path)?
        .resolve(source)
        .map_err(|e| match e {
            DesignError::Invalid(m) => DesignError::Invalid(format!("{}: {m}", path.display())),
            DesignError::NoActuatorData(m) => {
                DesignError::NoActuatorData(format!("{}: {m}", path.display()))
            }
            other => other,
        })
}

/// [`load`] every file of `paths`, each named by [`design_name`]; two files of one name are an
/// error (a study's outputs tell its designs apart by name).
pub fn load_named(
    paths: &[&Path],
    source: &dyn ActuatorSource,
) -> Result<Vec<(String, ResolvedDesign)>, DesignError> {
    let mut designs: Vec<(String, ResolvedDesign)> = Vec::new();
    for p in paths {
        let name = design_name(p);
        if designs.iter().any(|(n, _)| n == &name) {
            return Err(DesignError::Invalid(format!(
                "{}: two designs are named {name} (their file stem)",
                p.display()
            )));
        }
        designs.push((name, load(p, source)?));
    }
    Ok(designs)
}

/// Stage-1 values of one actuator: what a table lookup returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActuatorData {
    /// Gearbox type label (`SSPG`, `CPG`, `WPG`, or `override`).
    pub gearbox: String,
    /// Actuator mass (motor + gearbox) \[kg\].
    pub mass_kg: f64,
    /// Gearbox efficiency [-].
    pub efficiency: f64,
    /// The gearbox's moving parts reflected to the output [kg·m²] (the rotor not included).
    pub gearbox_inertia_kgm2: f64,
}

/// A source of actuator data (the Stage-1 table).
pub trait ActuatorSource: Sync {
    /// Data for `motor` at `gear_ratio` (raw), or `None` if the table has no row for it.
    fn actuator(&self, motor: Motor, gear_ratio: f64) -> Option<ActuatorData>;

    /// The smallest and largest gear ratio the source has data for `motor` at, if any (named in
    /// the error when [`ActuatorSource::actuator`] returns `None`).
    fn covered_ratios(&self, motor: Motor) -> Option<(f64, f64)>;
}

/// No table: only designs with `mass_kg` and `efficiency` overrides can be resolved.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoTable;

impl ActuatorSource for NoTable {
    fn actuator(&self, _motor: Motor, _gear_ratio: f64) -> Option<ActuatorData> {
        None
    }

    fn covered_ratios(&self, _motor: Motor) -> Option<(f64, f64)> {
        None
    }
}

/// The Stage-1 table is the source of actuator data (stage2-jump.md §4.3): the row of the
/// nearest target ratio, as the reference looks it up, but only for ratios the motor's rows
/// cover. A ratio that, rounded to 0.1, lies more than 0.1 below the motor's smallest target or
/// above its largest has no data (the reference would silently take the end row: 1e6 would get
/// the 35.0 gearbox); gaps inside the range keep the nearest row.
impl ActuatorSource for crate::actuators::ActuatorTable {
    fn actuator(&self, motor: Motor, gear_ratio: f64) -> Option<ActuatorData> {
        let (lo, hi) = self.covered_ratios(motor)?;
        // Compare in whole tenths, as the lookup rounds, so that 3.9 is 0.1 below 4.0 exactly.
        let tenths = |r: f64| (10.0 * r).round_ties_even();
        let t = tenths(gear_ratio);
        if !t.is_finite() || t < tenths(lo) - 1.0 || t > tenths(hi) + 1.0 {
            return None;
        }
        self.lookup(motor, gear_ratio).map(|row| ActuatorData {
            gearbox: row.gearbox.to_string(),
            mass_kg: row.mass_kg,
            efficiency: row.efficiency,
            gearbox_inertia_kgm2: row.gearbox_reflected_kgm2,
        })
    }

    fn covered_ratios(&self, motor: Motor) -> Option<(f64, f64)> {
        self.motor_rows(motor).fold(None, |range, row| {
            let t = row.target_ratio;
            Some(range.map_or((t, t), |(lo, hi): (f64, f64)| (lo.min(t), hi.max(t))))
        })
    }
}

/// A shared source is a source.
impl<T: ActuatorSource + Send + ?Sized> ActuatorSource for std::sync::Arc<T> {
    fn actuator(&self, motor: Motor, gear_ratio: f64) -> Option<ActuatorData> {
        (**self).actuator(motor, gear_ratio)
    }

    fn covered_ratios(&self, motor: Motor) -> Option<(f64, f64)> {
        (**self).covered_ratios(motor)
    }
}

/// One actuator with every physical value resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResolvedActuator {
    /// Motor.
    pub motor: Motor,
    /// Raw gear ratio.
    pub gear_ratio: f64,
    /// Gearbox type label.
    pub gearbox: String,
    /// Actuator mass \[kg\].
    pub mass_kg: f64,
    /// Efficiency η [-].
    pub efficiency: f64,
    /// Torque limit τmax before efficiency [N·m] (Kt·I_max·g unless overridden).
    pub torque_limit_nm: f64,
    /// Supply voltage of the motor \[V\].
    pub supply_voltage_v: f64,
    /// Coil resistance \[Ω\].
    pub resistance_ohm: f64,
    /// Current limit I_max \[A\].
    pub current_limit_a: f64,
    /// Torque constant Kt = Ke of the motor [N·m/A] (60/(2π·kv)).
    pub kt_nm_per_a: f64,
    /// Moment of inertia of the motor's rotor [kg·m²].
    pub rotor_inertia_kgm2: f64,
    /// The rotor reflected to the hip, J_rotor·g² with the raw ratio [kg·m²].
    pub rotor_reflected_kgm2: f64,
    /// The gearbox's moving parts reflected to the hip [kg·m²]: the Stage-1 row's, 0 when mass
    /// and efficiency are both overridden (the gearbox is then not the table's).
    pub gearbox_reflected_kgm2: f64,
    /// The inertia the actuator adds to the hip [kg·m²]: rotor plus gearbox, or the design's
    /// `reflected_inertia_kgm2`. The hip joint's `armature` in strict physics.
    pub reflected_inertia_kgm2: f64,
}

impl ResolvedActuator {
    /// Applied-torque limit η·τmax [N·m] (the motor's ctrlrange).
    pub(crate) fn ctrl_limit(&self) -> f64 {
        self.efficiency * self.torque_limit_nm
    }
}

/// A design with both actuators resolved: everything the model and the episode need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResolvedDesign {
    /// The design as given.
    pub design: Design,
    /// Base height after the clip \[m\].
    pub z0: f64,
    /// Left hip actuator.
    pub left: ResolvedActuator,
    /// Right hip actuator.
    pub right: ResolvedActuator,
}

impl ResolvedDesign {
    /// The start pose [q1_l, q2_l, q1_r, q2_r]: both feet l3/2 beside their hips and the clipped
    /// z0 below them (stage2-jump.md §5.2). The episode starts from it and the model's `start`
    /// keyframe shows it.
    pub(crate) fn start_pose(&self) -> Result<[f64; 4], kinematics::OutOfReach> {
        let l = &self.design.legs;
        kinematics::initial_pose(l.l1, l.l2, l.l3, self.z0)
    }

    /// Torso mass = 0.0 + M_act,l + M_act,r \[kg\] (stage2-jump.md §4.4).
    pub(crate) fn torso_mass(&self) -> f64 {
        0.0 + self.left.mass_kg + self.right.mass_kg
    }
}

/// τmax = (Kt·I_cont)·g with Kt = 60/(2π·Kv) and the raw gear ratio (stage2-jump.md §4.2).
pub fn torque_limit(motor: Motor, gear_ratio: f64) -> f64 {
    torque_limit_at(motor, motor.spec().i_cont, gear_ratio)
}

/// τmax = (Kt·I_max)·g for the current limit `current_a` (the reference's with the continuous
/// current, in its order of operations).
pub(crate) fn torque_limit_at(motor: Motor, current_a: f64, gear_ratio: f64) -> f64 {
    motor.spec().kt() * current_a * gear_ratio
}

fn resolve_one(
    side: &str,
    a: &ActuatorSpec,
    source: &dyn ActuatorSource,
) -> Result<ResolvedActuator, DesignError> {
    let (gearbox, mass, eff, gearbox_inertia) = match (a.mass_kg, a.efficiency) {
        (Some(m), Some(e)) => ("override".to_string(), m, e, 0.0),
        (m, e) => {
            let row = source.actuator(a.motor, a.gear_ratio).ok_or_else(|| {
                let covered = match source.covered_ratios(a.motor) {
                    Some((lo, hi)) => format!(
                        "the table covers {} from {} to {}",
                        a.motor,
                        num(lo),
                        num(hi)
                    ),
                    None => format!("the table has no rows for {}", a.motor),
                };
                DesignError::NoActuatorData(format!(
                    "actuator.{side}: no Stage-1 actuator data for {} at gear ratio {} ({covered}; give mass_kg and efficiency, or use a ratio the table covers)",
                    a.motor,
                    num(a.gear_ratio)
                ))
            })?;
            (
                row.gearbox,
                m.unwrap_or(row.mass_kg),
                e.unwrap_or(row.efficiency),
                row.gearbox_inertia_kgm2,
            )
        }
    };
    let spec = a.motor.spec();
    let current_limit_a = a.current_limit_a.unwrap_or(spec.i_cont);
    let rotor = a.rotor_inertia_kgm2.unwrap_or(spec.rotor_inertia);
    let rotor_reflected = rotor * a.gear_ratio * a.gear_ratio;
    Ok(ResolvedActuator {
        motor: a.motor,
        gear_ratio: a.gear_ratio,
        gearbox,
        mass_kg: mass,
        efficiency: eff,
        torque_limit_nm: a
            .torque_limit_nm
            .unwrap_or_else(|| torque_limit_at(a.motor, current_limit_a, a.gear_ratio)),
        supply_voltage_v: a.supply_voltage_v.unwrap_or(spec.rated_voltage),
        resistance_ohm: a.resistance_ohm.unwrap_or(spec.resistance),
        current_limit_a,
        kt_nm_per_a: spec.kt(),
        rotor_inertia_kgm2: rotor,
        rotor_reflected_kgm2: rotor_reflected,
        gearbox_reflected_kgm2: gearbox_inertia,
        reflected_inertia_kgm2: a
            .reflected_inertia_kgm2
            .unwrap_or(rotor_reflected + gearbox_inertia),
    })
}

impl Design {
    /// Resolve both actuators (overrides first, then `source`) and clip z0.
    pub fn resolve(&self, source: &dyn ActuatorSource) -> Result<ResolvedDesign, DesignError> {
        self.validate()?;
        Ok(ResolvedDesign {
            design: self.clone(),
            z0: self.clipped_z0(),
            left: resolve_one("left", &self.actuator.left, source)?,
            right: resolve_one("right", &self.actuator.right, source)?,
        })
    }
}

impl fmt::Display for Design {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let l = &self.legs;
        let c: Vec<String> = self
            .controller
            .iter()
            .map(|(p, v)| format!("{} {v}", p.key))
            .collect();
        write!(
            f,
            "l1 {} l2 {} l3 {} z0 {} | {} | {} @{} / {} @{}",
            l.l1,
            l.l2,
            l.l3,
            l.z0,
            c.join(" "),
            self.actuator.left.motor,
            self.actuator.left.gear_ratio,
            self.actuator.right.motor,
            self.actuator.right.gear_ratio
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_support::NOMINAL_WITH_OVERRIDES as NOMINAL;

    #[test]
    fn nominal_parses_and_resolves_with_overrides() {
        let d = Design::from_toml_str(NOMINAL).unwrap();
        assert_eq!(d.actuator.left.motor, Motor::U10);
        assert!((d.clipped_z0() - 0.3000163232768618).abs() < 1e-16);
    }

    #[test]
    fn nominal_torque_limit_and_ctrlrange() {
        // stage2-jump.md §1.5 and §9.2: τmax 20.6265, ctrlrange ±19.636409554723574.
        let t = torque_limit(Motor::U10, 6.0);
        assert!((t - 20.6265).abs() < 1e-4);
        assert!((0.952 * t - 19.636409554723574).abs() < 1e-14);
    }

    #[test]
    fn a_programs_json_is_named_by_its_origin_and_keys_never_by_a_position() {
        let d = Design::from_toml_str(NOMINAL).unwrap();
        let mut v = serde_json::to_value(&d).unwrap();
        let refused = |v: &serde_json::Value, origin: &str| {
            Design::from_keyed_json(&v.to_string(), origin)
                .unwrap_err()
                .to_string()
        };
        v["actuator"]["left"]["motor"] = serde_json::json!("U99");
        let e = refused(&v, "designs[3]");
        assert!(
            e.starts_with("designs[3]: actuator.left.motor: unknown motor 'U99' (expected one of"),
            "{e}"
        );
        assert!(!e.contains("line 1") && !e.contains("column"), "{e}");
        v["actuator"]["left"]["motor"] = serde_json::json!("U10");
        v["legs"]["l1"] = serde_json::json!("long");
        let e = refused(&v, "design");
        assert!(
            e.starts_with("design: legs.l1: invalid type: string \"long\""),
            "{e}"
        );
        v["legs"]["l1"] = serde_json::json!(-1.0);
        let e = refused(&v, "design");
        assert!(e.starts_with("design: ") && e.contains("l1"), "{e}");
        // A design file's JSON keeps its line and column: the user wrote that text.
        v["legs"]["l1"] = serde_json::json!("long");
        let e = Design::from_json_str(&v.to_string())
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1 column"), "{e}");
    }

    #[test]
    fn missing_key_is_named() {
        let text = NOMINAL.replace("l2 = 0.302\n", "");
        let e = Design::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.contains("l2"), "{e}");
    }

    #[test]
    fn unknown_key_and_unknown_motor_are_refused() {
        let e = Design::from_toml_str(&NOMINAL.replace("l3 =", "l4 = 1.0\nl3 ="))
            .unwrap_err()
            .to_string();
        assert!(e.contains("l4"), "{e}");
        let e = Design::from_toml_str(&NOMINAL.replacen("\"U10\"", "\"U9\"", 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("U9"), "{e}");
    }

    #[test]
    fn nan_negative_and_out_of_reach_are_refused() {
        for (from, to, needle) in [
            ("l1 = 0.297", "l1 = nan", "legs.l1"),
            ("l1 = 0.297", "l1 = -0.297", "legs.l1"),
            ("z0 = 0.3000163232768618", "z0 = 0.6", "out of reach"),
            ("z0 = 0.3000163232768618", "z0 = 0.001", "out of reach"),
        ] {
            let e = Design::from_toml_str(&NOMINAL.replace(from, to))
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{to}: {e}");
        }
    }

    #[test]
    fn legs_too_short_for_any_start_height_are_refused() {
        let text = NOMINAL
            .replace("l1 = 0.297", "l1 = 0.004")
            .replace("l2 = 0.302", "l2 = 0.004")
            .replace("l3 = 0.125", "l3 = 0.001")
            .replace("z0 = 0.3000163232768618", "z0 = 0.004");
        let e = Design::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.contains("leaves no start height"), "{e}");
    }

    #[test]
    fn the_z0_bounds_are_inclusive_despite_rounding() {
        // |0.297 − 0.302| is 0.0050000000000000044 in f64; l1 + l2 is 0.599.
        for z0 in ["0.005", "0.599"] {
            let text = NOMINAL.replace("z0 = 0.3000163232768618", &format!("z0 = {z0}"));
            assert!(Design::from_toml_str(&text).is_ok(), "z0 = {z0}");
        }
        let text = NOMINAL.replace("z0 = 0.3000163232768618", "z0 = 0.004999999");
        assert!(Design::from_toml_str(&text).is_err());
    }

    #[test]
    fn hips_too_wide_for_the_start_pose_are_refused() {
        // l3/2 = 0.55 beside the hip and z0 = 0.3 below it is 0.627 m away, beyond 0.599.
        let wide = NOMINAL.replace("l3 = 0.125", "l3 = 1.1");
        let e = Design::from_toml_str(&wide).unwrap_err().to_string();
        assert!(e.contains("start pose out of reach"), "{e}");
        assert!(e.contains("l3 = 1.1") && e.contains("0.599"), "{e}");
        // Whatever validates has a start pose: sweep l3 and z0 over and past the edge.
        for i in 0..=60 {
            for j in 0..=60 {
                let (l3, z0) = (0.02 * i as f64, 0.01 * j as f64);
                let text = NOMINAL
                    .replace("l3 = 0.125", &format!("l3 = {l3}"))
                    .replace("z0 = 0.3000163232768618", &format!("z0 = {z0}"));
                if let Ok(d) = Design::from_toml_str(&text) {
                    let r = d.resolve(&NoTable).unwrap();
                    assert!(
                        kinematics::initial_pose(0.297, 0.302, l3, r.z0).is_ok(),
                        "{l3} {z0}"
                    );
                }
            }
        }
    }

    #[test]
    fn negative_gains_are_refused_and_zero_is_allowed() {
        for key in ["K = 197.4", "C = 7.7", "T = 11.0", "l0 = 4.200087274579142"] {
            let name = key.split(' ').next().unwrap();
            let neg = NOMINAL.replace(key, &format!("{name} = -1.0"));
            let e = Design::from_toml_str(&neg).unwrap_err().to_string();
            assert_eq!(e, format!("controller.{name} = -1 must not be negative"));
            let zero = NOMINAL.replace(key, &format!("{name} = 0.0"));
            assert!(Design::from_toml_str(&zero).is_ok(), "{name} = 0");
        }
    }

    #[test]
    fn huge_numbers_print_compactly() {
        let e = Design::from_toml_str(&NOMINAL.replace("l1 = 0.297", "l1 = 1e300"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("|l1 - l2| = 1e300"), "{e}");
        assert!(e.len() < 120, "{e}");
    }

    #[test]
    fn gear_ratios_outside_the_table_have_no_data() {
        let table = crate::test_support::table();
        let at = |g: &str| {
            let text = crate::test_support::NOMINAL
                .replace("gear_ratio = 6.0", &format!("gear_ratio = {g}"));
            Design::from_toml_str(&text).unwrap().resolve(table)
        };
        for g in ["1e6", "0.5", "3.84", "35.16"] {
            let e = at(g).unwrap_err();
            assert!(matches!(e, DesignError::NoActuatorData(_)), "{g}: {e}");
            let e = e.to_string();
            assert!(e.contains("U10") && e.contains("from 4 to 35"), "{g}: {e}");
        }
        assert!(at("1e6")
            .unwrap_err()
            .to_string()
            .contains("gear ratio 1000000"));
        // Within 0.1 of the ends the end rows stay; inside, the nearest row.
        for (g, target) in [("3.9", 4.0), ("3.86", 4.0), ("35.1", 35.0), ("6.05", 6.0)] {
            let r = at(g).unwrap();
            let want = table.lookup(Motor::U10, target).unwrap();
            assert_eq!(r.left.mass_kg, want.mass_kg, "{g}");
        }
        // Overrides work for any positive ratio.
        let text = NOMINAL.replace("gear_ratio = 6.0", "gear_ratio = 1e6");
        let r = Design::from_toml_str(&text)
            .unwrap()
            .resolve(table)
            .unwrap();
        assert_eq!(r.left.gearbox, "override");
    }

    #[test]
    fn clip_applies_inside_the_reachable_range() {
        // z0 = 0.595 is reachable (< 0.599) but above l1 + l2 − 0.01 = 0.589.
        let d = Design::from_toml_str(&NOMINAL.replace("z0 = 0.3000163232768618", "z0 = 0.595"))
            .unwrap();
        assert!((d.clipped_z0() - (0.297 + 0.302 - 0.01)).abs() < 1e-15);
    }

    #[test]
    fn without_overrides_and_without_table_is_a_clear_error() {
        let d = Design::from_toml_str(crate::test_support::NOMINAL).unwrap();
        let e = d.resolve(&NoTable).unwrap_err().to_string();
        assert!(e.contains("no Stage-1 actuator data"), "{e}");
    }

    #[test]
    fn table_lookup_gives_the_published_nominal_actuators() {
        // stage2-jump.md §9.2: U10 @ 6.0 → SSPG, η 0.952, 0.853 kg; torso 1.706 kg.
        let d = Design::from_toml_str(crate::test_support::NOMINAL).unwrap();
        let r = d.resolve(crate::test_support::table()).unwrap();
        assert_eq!(r.left.gearbox, "SSPG");
        assert_eq!((r.left.mass_kg, r.left.efficiency), (0.853, 0.952));
        assert_eq!(r.torso_mass(), 1.706);
        assert_eq!(r.right, r.left);
    }

    #[test]
    fn json_is_accepted_and_round_trips() {
        let d = Design::from_toml_str(NOMINAL).unwrap();
        let json = serde_json::to_string(&d).unwrap();
        assert_eq!(Design::from_json_str(&json).unwrap(), d);
        assert_eq!(Design::from_toml_str(&d.to_toml_string()).unwrap(), d);
    }

    #[test]
    fn stage2_continuous_torques_kt_times_current() {
        // stage2-jump.md §4.2: τ_cont = Kt·I_cont, Kt = 60/(2π·Kv), printed to 10 decimals.
        for (motor, tau) in [
            (Motor::U8, 2.2918311805),
            (Motor::U10, 3.4377467708),
            (Motor::U12, 7.5598597969),
            (Motor::MN8014, 4.9656342245),
            (Motor::VT8020, 3.8197186342),
            (Motor::MadM6c12, 2.3045635760),
        ] {
            let t = torque_limit(motor, 1.0);
            assert!((t - tau).abs() < 5e-11, "{motor}: {t}");
        }
    }
}
