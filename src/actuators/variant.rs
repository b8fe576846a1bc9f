//! The rules of a Stage-1 build: which model variant the searches follow and which rule selects
//! one gearbox per target ratio.

use std::fmt;

use serde::{Deserialize, Serialize};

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

impl Variant {
    /// The selection rule this variant implies where none is given: the paper's text selects by
    /// minimum cost, the reference code by its own rule.
    pub fn implied_selection(self) -> Selection {
        match self {
            Variant::Reference => Selection::Reference,
            Variant::Paper => Selection::MinCost,
        }
    }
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
