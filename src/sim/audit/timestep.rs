//! The quarter-step re-simulation (`--audit timestep`, and the best designs of every search):
//! the jump simulated again at a quarter of the time step, the control held over four substeps,
//! and whether its distance and energy agree with the 1 ms jump's.

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use super::check::{Check, Figure};
use super::registry::{check_named, CHECKS};

/// Largest accepted change of distance in the quarter-step re-simulation: this absolute part
/// \[m\] or [`MAX_TIMESTEP_RELATIVE_CHANGE`] of the distance, whichever is larger.
pub(crate) const MAX_TIMESTEP_DISTANCE_CHANGE: f64 = 0.02;
/// Largest accepted change of energy in the quarter-step re-simulation: this absolute part \[J\]
/// or [`MAX_TIMESTEP_RELATIVE_CHANGE`] of the energy, whichever is larger.
pub(crate) const MAX_TIMESTEP_ENERGY_CHANGE: f64 = 0.5;
/// Relative part of the time-step tolerances.
pub(crate) const MAX_TIMESTEP_RELATIVE_CHANGE: f64 = 0.05;

/// The jump re-simulated at a quarter of the time step.
#[derive(Debug, Clone, PartialEq)]
pub struct TimestepCheck {
    /// Signed distance of the re-simulated jump \[m\] (0 if it completes none).
    pub distance_m: f64,
    /// Its energy, as the reference counts it \[J\] (1e6 if it completes none).
    pub energy_j: f64,
    /// Re-simulated minus original distance \[m\].
    pub distance_change_m: f64,
    /// Re-simulated minus original energy \[J\].
    pub energy_change_j: f64,
    /// The re-simulated jump's own values of the checks that report them
    /// ([`super::check::Check::resimulated`]), in the order of [`CHECKS`].
    pub figures: Vec<Figure>,
}

/// The fixed keys of a [`TimestepCheck`] before its figures.
const KEYS: [&str; 4] = [
    "distance_m",
    "energy_j",
    "distance_change_m",
    "energy_change_j",
];

impl TimestepCheck {
    /// The fields as [`KEYS`] orders them.
    fn fixed(&self) -> [f64; 4] {
        [
            self.distance_m,
            self.energy_j,
            self.distance_change_m,
            self.energy_change_j,
        ]
    }

    /// The re-simulated value of the figure `key`.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.figures
            .iter()
            .find(|f| f.check.key() == key)
            .and_then(|f| f.value)
    }

    /// The CSV columns of a re-simulation, `timestep_` and its keys, for the checks `checks`.
    pub fn csv_columns(checks: &[&'static dyn Check]) -> Vec<String> {
        KEYS.iter()
            .copied()
            .chain(checks.iter().filter(|c| c.resimulated()).map(|c| c.key()))
            .map(|k| format!("timestep_{k}"))
            .collect()
    }
}

impl Serialize for TimestepCheck {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(KEYS.len() + self.figures.len()))?;
        for (k, v) in KEYS.iter().zip(self.fixed()) {
            m.serialize_entry(k, &v)?;
        }
        for f in &self.figures {
            m.serialize_entry(f.check.key(), &f.value)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for TimestepCheck {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = TimestepCheck;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a time-step check")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<TimestepCheck, A::Error> {
                let mut fixed: [Option<f64>; 4] = [None; 4];
                let mut figures: Vec<Figure> = CHECKS
                    .iter()
                    .filter(|c| c.resimulated())
                    .map(|&check| Figure { check, value: None })
                    .collect();
                while let Some(key) = map.next_key::<String>()? {
                    if let Some(i) = KEYS.iter().position(|k| *k == key) {
                        fixed[i] = Some(map.next_value()?);
                    } else if let Some(f) = figures.iter_mut().find(|f| f.check.key() == key) {
                        f.value = map.next_value()?;
                    } else if check_named(&key).is_some() {
                        return Err(de::Error::custom(format!("{key} is not re-simulated")));
                    } else {
                        return Err(de::Error::unknown_field(&key, &KEYS));
                    }
                }
                let get = |i: usize| fixed[i].ok_or_else(|| de::Error::missing_field(KEYS[i]));
                Ok(TimestepCheck {
                    distance_m: get(0)?,
                    energy_j: get(1)?,
                    distance_change_m: get(2)?,
                    energy_change_j: get(3)?,
                    figures,
                })
            }
        }
        d.deserialize_map(V)
    }
}

/// Why the re-simulation at a quarter of the time step disagrees with the jump, or `None` if the
/// distance and the energy both agree within their tolerance.
pub fn timestep_verdict(c: &TimestepCheck) -> Option<String> {
    let d0 = c.distance_m - c.distance_change_m;
    let e0 = c.energy_j - c.energy_change_j;
    let d_tol = MAX_TIMESTEP_DISTANCE_CHANGE.max(MAX_TIMESTEP_RELATIVE_CHANGE * d0.abs());
    let e_tol = MAX_TIMESTEP_ENERGY_CHANGE.max(MAX_TIMESTEP_RELATIVE_CHANGE * e0.abs());
    if c.distance_change_m.abs() > d_tol {
        return Some(format!(
            "non-physical: at a quarter of the time step the jump is {:+.3} m instead of {d0:+.3} m (at most {d_tol:.3} apart)",
            c.distance_m
        ));
    }
    if c.energy_change_j.abs() > e_tol {
        return Some(format!(
            "non-physical: at a quarter of the time step the jump takes {:.2} J instead of {e0:.2} J (at most {e_tol:.2} apart)",
            c.energy_j
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(dd: f64, de: f64) -> TimestepCheck {
        TimestepCheck {
            distance_m: 1.0 + dd,
            energy_j: 20.0 + de,
            distance_change_m: dd,
            energy_change_j: de,
            figures: Vec::new(),
        }
    }

    #[test]
    fn the_time_step_check_allows_5_percent_or_2_cm_and_half_a_joule() {
        // 5 % of 1 m = 0.05 m; 5 % of 20 J = 1 J.
        assert_eq!(timestep_verdict(&check(0.049, 0.99)), None);
        assert!(timestep_verdict(&check(-0.051, 0.0))
            .unwrap()
            .contains("+0.949 m"));
        assert!(timestep_verdict(&check(0.0, 1.01))
            .unwrap()
            .contains("21.01 J"));
        // A short hop: the absolute 2 cm applies.
        let short = TimestepCheck {
            distance_m: 0.119,
            energy_j: 1.0,
            distance_change_m: 0.019,
            energy_change_j: 0.0,
            ..check(0.0, 0.0)
        };
        assert_eq!(timestep_verdict(&short), None);
    }

    #[test]
    fn json_has_the_fixed_keys_then_the_resimulated_figures() {
        let mut c = check(0.01, 0.1);
        c.figures = CHECKS
            .iter()
            .filter(|k| k.resimulated())
            .map(|&check| Figure {
                check,
                value: Some(1.5),
            })
            .collect();
        let json = serde_json::to_string(&c).unwrap();
        assert!(
            json.starts_with(r#"{"distance_m":1.01,"energy_j":20.1,"distance_change_m":0.01,"energy_change_j":0.1,"com_accel_x_mps2":1.5,"#),
            "{json}"
        );
        let back: TimestepCheck = serde_json::from_str(&json).unwrap();
        assert_eq!(back, c);
        let bad = json.replace("energy_j", "energy_jj");
        assert!(serde_json::from_str::<TimestepCheck>(&bad).is_err());
    }
}
