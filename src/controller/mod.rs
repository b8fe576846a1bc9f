//! Jump controllers: the design's `[controller]` section and the stance law it stands for.
//!
//! A controller ([`Controller`], in `api.rs`) names its parameters ([`Param`]: key, bounds,
//! starting value, role) and builds its stance law ([`StanceController`]) from their values. The
//! design file, the batch CSV and the search space read the parameters from it, so a new
//! controller is a new file plus one line in [`CONTROLLERS`] (docs/extending.md). The paper's
//! virtual spring-damper ([`spring_damper`]) is the first entry and the default: a design file
//! whose `[controller]` has no `kind` uses it.

pub mod api;
pub mod spring_damper;

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

pub use api::{Controller, Param, Role, StanceController, StanceInput};

use crate::error::num;

/// Every controller; the first is the default.
pub static CONTROLLERS: &[&dyn Controller] = &[&spring_damper::SpringDamper];

/// The default controller (the paper's virtual spring-damper).
pub(crate) fn default_controller() -> &'static dyn Controller {
    CONTROLLERS[0]
}

/// The controller named `name` among `registry`.
pub(crate) fn controller_named(
    name: &str,
    registry: &[&'static dyn Controller],
) -> Option<&'static dyn Controller> {
    registry.iter().copied().find(|c| c.name() == name)
}

/// The names of the controllers of `registry`, for messages (`spring-damper, …`).
fn names(registry: &[&'static dyn Controller]) -> String {
    registry
        .iter()
        .map(|c| c.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The `[controller]` section of a design: which controller, and its parameter values.
#[derive(Clone)]
pub struct ControllerParams {
    /// The controller.
    pub kind: &'static dyn Controller,
    /// The values of its parameters, in the order of [`Controller::params`].
    pub values: Vec<f64>,
}

impl PartialEq for ControllerParams {
    fn eq(&self, other: &Self) -> bool {
        self.kind.name() == other.kind.name() && self.values == other.values
    }
}

impl fmt::Debug for ControllerParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut m = f.debug_struct("ControllerParams");
        m.field("kind", &self.kind.name());
        for (p, v) in self.kind.params().iter().zip(&self.values) {
            m.field(p.key, v);
        }
        m.finish()
    }
}

impl ControllerParams {
    /// The values `values` of the controller `kind` (in the order of its parameters).
    pub(crate) fn new(kind: &'static dyn Controller, values: Vec<f64>) -> ControllerParams {
        assert_eq!(values.len(), kind.params().len(), "one value per parameter");
        ControllerParams { kind, values }
    }

    /// The value of the parameter `key`.
    pub(crate) fn get(&self, key: &str) -> Option<f64> {
        self.kind
            .params()
            .iter()
            .position(|p| p.key == key)
            .map(|i| self.values[i])
    }

    /// (parameter, value) pairs in the order of the design file.
    pub(crate) fn iter(&self) -> impl Iterator<Item = (&'static Param, f64)> + '_ {
        self.kind.params().iter().zip(self.values.iter().copied())
    }

    /// Check every value: finite, and at least its parameter's minimum. The message names the
    /// key as `controller.<key>`.
    pub fn validate(&self) -> Result<(), String> {
        for (p, v) in self.iter() {
            if !v.is_finite() {
                return Err(format!(
                    "controller.{} = {} is not a finite number",
                    p.key,
                    num(v)
                ));
            }
            match p.min {
                Some(m) if v < m && m == 0.0 => {
                    return Err(format!(
                        "controller.{} = {} must not be negative",
                        p.key,
                        num(v)
                    ))
                }
                Some(m) if v < m => {
                    return Err(format!(
                        "controller.{} = {} must be at least {}",
                        p.key,
                        num(v),
                        num(m)
                    ))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The stance law of these values.
    pub(crate) fn stance(&self) -> Box<dyn StanceController> {
        self.kind.stance(&self.values)
    }

    /// Read a `[controller]` section given as (key, value) entries in file order, the
    /// controllers of `registry` known: `kind` picks the controller (default: the first of
    /// `registry`), every other key must be one of its parameters, each given once.
    pub(crate) fn from_entries<E: de::Error>(
        kind: Option<&str>,
        entries: Vec<(String, f64)>,
        registry: &[&'static dyn Controller],
    ) -> Result<ControllerParams, E> {
        let kind = match kind {
            None => registry[0],
            Some(name) => controller_named(name, registry).ok_or_else(|| {
                E::custom(format!(
                    "unknown controller `{name}` (expected one of {})",
                    names(registry)
                ))
            })?,
        };
        let mut values: Vec<Option<f64>> = vec![None; kind.params().len()];
        for (key, v) in entries {
            let i = kind
                .params()
                .iter()
                .position(|p| p.key == key)
                .ok_or_else(|| E::unknown_field(&key, kind.keys()))?;
            if values[i].replace(v).is_some() {
                return Err(E::duplicate_field(kind.keys()[i]));
            }
        }
        let values = values
            .into_iter()
            .zip(kind.keys())
            .map(|(v, k)| v.ok_or_else(|| E::missing_field(k)))
            .collect::<Result<Vec<f64>, E>>()?;
        Ok(ControllerParams { kind, values })
    }
}

/// Written as the design file's `[controller]`: `kind` only for a controller other than the
/// default, then the parameters in order.
impl Serialize for ControllerParams {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let default = self.kind.name() == default_controller().name();
        let mut m = s.serialize_map(Some(self.values.len() + usize::from(!default)))?;
        if !default {
            m.serialize_entry("kind", self.kind.name())?;
        }
        for (p, v) in self.iter() {
            m.serialize_entry(p.key, &v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for ControllerParams {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ControllerParams;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a controller section")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<ControllerParams, A::Error> {
                let mut kind: Option<String> = None;
                let mut entries = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if key == "kind" {
                        kind = Some(map.next_value()?);
                    } else {
                        entries.push((key, map.next_value::<f64>()?));
                    }
                }
                ControllerParams::from_entries(kind.as_deref(), entries, CONTROLLERS)
            }
        }
        d.deserialize_map(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A controller that is not in [`CONTROLLERS`]: a constant torque on each hip.
    #[derive(Debug)]
    struct Constant;

    const PARAMS: [Param; 1] = [Param {
        key: "tau",
        doc: "hip torque [N·m]",
        symbol: "τ",
        table_head: "τ (N·m)",
        digits: 1,
        role: Role::Gain,
        bounds_paper: (0.0, 10.0),
        bounds_reference: (0.0, 10.0),
        x0: 5.0,
        min: Some(0.0),
    }];

    struct Push(f64);

    impl StanceController for Push {
        fn stance_torques(&self, _input: &StanceInput<'_>) -> [f64; 2] {
            [self.0, -self.0]
        }
    }

    impl Controller for Constant {
        fn name(&self) -> &'static str {
            "constant"
        }
        fn params(&self) -> &'static [Param] {
            &PARAMS
        }
        fn keys(&self) -> &'static [&'static str] {
            &["tau"]
        }
        fn stance(&self, values: &[f64]) -> Box<dyn StanceController> {
            Box::new(Push(values[0]))
        }
    }

    static WITH_CONSTANT: &[&dyn Controller] = &[&spring_damper::SpringDamper, &Constant];

    fn read(
        kind: Option<&str>,
        entries: &[(&str, f64)],
    ) -> Result<ControllerParams, serde::de::value::Error> {
        ControllerParams::from_entries(
            kind,
            entries.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            WITH_CONSTANT,
        )
    }

    #[test]
    fn a_controller_defined_elsewhere_is_read_validated_and_built() {
        let c = read(Some("constant"), &[("tau", 2.5)]).unwrap();
        assert_eq!(c.get("tau"), Some(2.5));
        assert_eq!(
            toml::to_string(&c).unwrap(),
            "kind = \"constant\"\ntau = 2.5\n"
        );
        let input = StanceInput {
            left_tip: [0.0; 3],
            right_tip: [0.0; 3],
            base: [0.0; 3],
            jac_left: &[],
            jac_right: &[],
            qvel: &[],
            hip_dofs: [0, 1],
        };
        assert_eq!(c.stance().stance_torques(&input), [2.5, -2.5]);
        let neg = read(Some("constant"), &[("tau", -1.0)]).unwrap();
        assert_eq!(
            neg.validate().unwrap_err(),
            "controller.tau = -1 must not be negative"
        );
        // Its keys are its own: the spring-damper's are unknown to it, and the other way round.
        let e = read(Some("constant"), &[("K", 1.0)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown field `K`") && e.contains("`tau`"),
            "{e}"
        );
        let e = read(None, &[("tau", 1.0)]).unwrap_err().to_string();
        assert!(e.contains("unknown field `tau`"), "{e}");
        let e = read(Some("bang"), &[]).unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown controller `bang` (expected one of spring-damper, constant)"
        );
        let e = read(Some("constant"), &[]).unwrap_err().to_string();
        assert_eq!(e, "missing field `tau`");
    }

    #[test]
    fn the_default_controller_is_written_without_its_kind() {
        let c = read(
            None,
            &[
                ("K", 197.4),
                ("C", 7.7),
                ("T", 11.0),
                ("l0", 4.2),
                ("alpha0", 1.5),
            ],
        )
        .unwrap();
        assert_eq!(
            toml::to_string(&c).unwrap(),
            "K = 197.4\nC = 7.7\nT = 11.0\nl0 = 4.2\nalpha0 = 1.5\n"
        );
        assert_eq!(c.get("alpha0"), Some(1.5));
        assert_eq!(c.get("tau"), None);
        let dup = ControllerParams::from_entries::<serde::de::value::Error>(
            None,
            vec![("K".into(), 1.0), ("K".into(), 2.0)],
            CONTROLLERS,
        )
        .unwrap_err()
        .to_string();
        assert_eq!(dup, "duplicate field `K`");
    }
}
