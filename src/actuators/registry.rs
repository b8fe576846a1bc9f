//! The list of gearbox types, and reading a type back from its code: adding a type is a new
//! file of `src/actuators/` implementing [`Gearbox`] and one line here (docs/extending.md).

use std::str::FromStr;

use serde::{Deserialize, Deserializer};

use super::gearbox::{Gearbox, GearboxType};
use super::{cpg, sspg, wpg};

/// Every gearbox type, in the order of the selection and the outputs (SSPG, CPG, WPG).
pub static GEARBOXES: &[&dyn Gearbox] = &[&sspg::Sspg, &cpg::Cpg, &wpg::Wpg];

impl GearboxType {
    /// The single-stage planetary ([`sspg`]).
    pub const SSPG: GearboxType = GearboxType(&sspg::Sspg);
    /// The compound planetary ([`cpg`]).
    pub const CPG: GearboxType = GearboxType(&cpg::Cpg);
    /// The Wolfrom planetary ([`wpg`]).
    pub const WPG: GearboxType = GearboxType(&wpg::Wpg);

    /// Every type of [`GEARBOXES`], in order.
    pub fn all() -> Vec<GearboxType> {
        GEARBOXES.iter().map(|&g| GearboxType(g)).collect()
    }
}

/// Error for an unknown gearbox type.
#[derive(Debug, Clone, thiserror::Error)]
#[error("unknown gearbox type '{0}' (expected one of {list})", list = codes())]
pub struct UnknownGearbox(pub String);

/// The codes of the types, lower case, for messages (`sspg, cpg, wpg`).
fn codes() -> String {
    GEARBOXES
        .iter()
        .map(|g| g.code().to_ascii_lowercase())
        .collect::<Vec<_>>()
        .join(", ")
}

impl FromStr for GearboxType {
    type Err = UnknownGearbox;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        GEARBOXES
            .iter()
            .find(|g| g.code().eq_ignore_ascii_case(s.trim()))
            .map(|&g| GearboxType(g))
            .ok_or_else(|| UnknownGearbox(s.to_string()))
    }
}

impl<'de> Deserialize<'de> for GearboxType {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let code = String::deserialize(d)?;
        code.parse().map_err(serde::de::Error::custom)
    }
}
