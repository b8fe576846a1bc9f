//! The motor database (`models/motors.toml`, embedded at compile time).

use std::fmt;
use std::str::FromStr;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

/// One of the six motors. The declaration order is the optimizer's motor index 1..6
/// (stage2-jump.md §4.1).
///
/// Codes are written as [`Motor::code`] gives them and read case-insensitively, in files as on
/// the command line (`u10` is `U10`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String")]
pub enum Motor {
    U8,
    U10,
    U12,
    MN8014,
    VT8020,
    #[serde(rename = "MAD_M6C12")]
    MadM6c12,
}

impl Motor {
    /// All motors in index order.
    pub const ALL: [Motor; 6] = [
        Motor::U8,
        Motor::U10,
        Motor::U12,
        Motor::MN8014,
        Motor::VT8020,
        Motor::MadM6c12,
    ];

    /// The motor code used in files and on the command line.
    pub fn code(self) -> &'static str {
        match self {
            Motor::U8 => "U8",
            Motor::U10 => "U10",
            Motor::U12 => "U12",
            Motor::MN8014 => "MN8014",
            Motor::VT8020 => "VT8020",
            Motor::MadM6c12 => "MAD_M6C12",
        }
    }

    /// 1-based optimizer index.
    pub(crate) fn index(self) -> usize {
        Motor::ALL
            .iter()
            .position(|&m| m == self)
            .expect("Motor::ALL lists every motor variant")
            + 1
    }

    /// Motor from a 1-based index.
    pub(crate) fn from_index(i: usize) -> Option<Motor> {
        i.checked_sub(1).and_then(|k| Motor::ALL.get(k).copied())
    }

    /// Data sheet values.
    pub(crate) fn spec(self) -> &'static MotorSpec {
        &database()[self.index() - 1]
    }
}

impl fmt::Display for Motor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// Error for an unknown motor code.
#[derive(Debug, Clone, thiserror::Error)]
#[error("unknown motor '{0}' (expected one of U8, U10, U12, MN8014, VT8020, MAD_M6C12)")]
pub struct UnknownMotor(pub String);

impl FromStr for Motor {
    type Err = UnknownMotor;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Motor::ALL
            .iter()
            .copied()
            .find(|m| m.code().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| UnknownMotor(s.to_string()))
    }
}

impl TryFrom<String> for Motor {
    type Error = UnknownMotor;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

/// Data of one motor, in the units of `models/motors.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorSpec {
    /// Motor code (`U8` …).
    pub code: String,
    /// Human-readable name.
    pub name: String,
    /// Speed constant [rpm/V].
    pub kv: f64,
    /// Maximum continuous current \[A\].
    pub i_cont: f64,
    /// Rated voltage \[V\].
    pub rated_voltage: f64,
    /// Motor mass \[kg\].
    pub mass: f64,
    /// Outer diameter \[mm\].
    pub diameter: f64,
    /// Axial length \[mm\].
    pub length: f64,
    /// Output mounting-hole pitch-circle diameter \[mm\].
    pub output_hole_pcd: f64,
    /// Output mounting-hole diameter \[mm\].
    pub output_hole_dia: f64,
    /// Factor on the diameter bound of the gearbox [-].
    pub dia_factor: f64,
    /// Coil resistance \[Ω\].
    pub resistance: f64,
    /// Moment of inertia of the rotor about its axis [kg·m²]: an estimate (no data sheet gives
    /// it; docs/motors.md has the method and its uncertainty).
    pub rotor_inertia: f64,
}

impl MotorSpec {
    /// Continuous torque T = I_cont / (Kv·2π/60) [N·m], computed in this order (stage 1 §2).
    pub(crate) fn torque_cont(&self) -> f64 {
        self.i_cont / (self.kv * 2.0 * std::f64::consts::PI / 60.0)
    }

    /// Torque constant Kt = 60/(2π·Kv) [N·m/A] (stage 2 §4.2).
    pub(crate) fn kt(&self) -> f64 {
        60.0 / (2.0 * std::f64::consts::PI * self.kv)
    }
}

#[derive(Deserialize)]
struct File {
    motor: Vec<MotorSpec>,
}

fn database() -> &'static [MotorSpec] {
    static DB: OnceLock<Vec<MotorSpec>> = OnceLock::new();
    DB.get_or_init(|| {
        let file: File = toml::from_str(include_str!("../models/motors.toml"))
            .expect("models/motors.toml is embedded and checked by tests");
        file.motor
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_read_case_insensitively_and_written_canonically() {
        for m in Motor::ALL {
            let lower: Motor =
                serde_json::from_str(&format!("\"{}\"", m.code().to_lowercase())).unwrap();
            assert_eq!(lower, m);
            assert_eq!(
                serde_json::to_string(&m).unwrap(),
                format!("\"{}\"", m.code())
            );
        }
        let err = serde_json::from_str::<Motor>("\"U9\"")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("unknown motor 'U9' (expected one of U8,"),
            "{err}"
        );
    }

    #[test]
    fn database_matches_enum_order() {
        for m in Motor::ALL {
            assert_eq!(m.spec().code, m.code());
            assert_eq!(Motor::from_index(m.index()), Some(m));
        }
        assert_eq!(Motor::from_index(0), None);
        assert_eq!(Motor::from_index(7), None);
    }

    #[test]
    fn continuous_torques_match_stage1_spec() {
        // stage1-actuators.md §2, f64 values computed as I_cont/(Kv·2π/60).
        let expected = [
            (Motor::U8, 2.291831180523293),
            (Motor::U10, 3.437746770784939),
            (Motor::U12, 7.559859796865029),
            (Motor::MN8014, 4.965634224467134),
            (Motor::VT8020, 3.819718634205488),
            (Motor::MadM6c12, 2.304563575970645),
        ];
        for (m, t) in expected {
            assert!((m.spec().torque_cont() - t).abs() < 1e-15, "{m}");
        }
    }

    #[test]
    fn parse_codes() {
        assert_eq!("MAD_M6C12".parse::<Motor>().unwrap(), Motor::MadM6c12);
        assert_eq!("u10".parse::<Motor>().unwrap(), Motor::U10);
        assert!("U9".parse::<Motor>().is_err());
    }
}
