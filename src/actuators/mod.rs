//! Stage 1: planetary-gearbox brute force and the gear-ratio → actuator table
//! (stage1-actuators.md).

pub mod cpg;
pub mod data;
pub mod design;
pub mod mesh;
pub mod search;
pub mod sspg;
pub mod table;
pub mod wpg;

pub use table::{ActuatorTable, BuildConfig, TableRow, TargetGrid};

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// Gearbox type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum GearboxType {
    /// Single-stage planetary.
    Sspg,
    /// Compound planetary.
    Cpg,
    /// Wolfrom (3K) planetary.
    Wpg,
}

impl GearboxType {
    /// All types in the order of the selection (SSPG, CPG, WPG).
    pub const ALL: [GearboxType; 3] = [GearboxType::Sspg, GearboxType::Cpg, GearboxType::Wpg];

    /// Upper-case code used in file names and tables.
    pub fn code(self) -> &'static str {
        match self {
            GearboxType::Sspg => "SSPG",
            GearboxType::Cpg => "CPG",
            GearboxType::Wpg => "WPG",
        }
    }
}

impl fmt::Display for GearboxType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// Error for an unknown gearbox type.
#[derive(Debug, Clone, thiserror::Error)]
#[error("unknown gearbox type '{0}' (expected one of sspg, cpg, wpg)")]
pub struct UnknownGearbox(pub String);

impl FromStr for GearboxType {
    type Err = UnknownGearbox;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        GearboxType::ALL
            .iter()
            .copied()
            .find(|g| g.code().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| UnknownGearbox(s.to_string()))
    }
}

/// Which rule picks the gearbox type for a target ratio (§9).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum, Default,
)]
#[serde(rename_all = "kebab-case")]
pub enum Selection {
    /// The published table's rule: the lowest-cost SSPG/CPG candidate within 0.1, WPG only as a
    /// fallback.
    #[default]
    Reference,
    /// The lowest recorded cost among all candidates within 0.1.
    MinCost,
}

/// Which model variant the searches follow.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum, Default,
)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// The reference code, quirks included (K_g = 10/10/1, stale WPG spacer state).
    #[default]
    Reference,
    /// The paper's text: K_g = 1 for every type, WPG sized with its own face width, every type
    /// swept over 4.0–60.
    Paper,
}

impl fmt::Display for Selection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Selection::Reference => "reference",
            Selection::MinCost => "min-cost",
        })
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variant::Reference => "reference",
            Variant::Paper => "paper",
        })
    }
}

/// Errors of Stage 1.
#[derive(Debug, thiserror::Error)]
pub enum Stage1Error {
    /// The selection grid is invalid (bad input).
    #[error("{0}")]
    InvalidGrid(String),
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The table could not be serialised.
    #[error("cannot serialise the actuator table: {0}")]
    Serialize(String),
}
