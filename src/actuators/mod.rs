//! Stage 1: planetary-gearbox brute force and the gear-ratio → actuator table
//! (stage1-actuators.md).
//!
//! Flow: each gearbox type ([`Gearbox`], in [`gearbox`]) is a file, [`sspg`], [`cpg`], [`wpg`],
//! listed in [`registry`]. A type enumerates its feasible designs once per motor (in the
//! reference's nested loop order) and sizes them with the common mesh model of [`mesh`], the
//! data of [`data`] (`models/gearbox.toml`, embedded) and its own constants; [`brute_force`] scans
//! the feasible set for every sweep target (window, cost, tie-breaking, the type's scan state
//! such as WPG's stale spacer) and gives the per-type rows; [`table`] selects one gearbox per
//! target ratio and motor and serves the Stage-2 [`ActuatorTable::lookup`].
//!
//! Decisions and conventions:
//! - Per-type CSVs are plain comma-separated (not the reference's `" , "`), with the §8 column
//!   names (typos included: `fwPanetSmallMM`) and a leading `target` column; floats in Python
//!   `repr` form, so values compare textually with the published files.
//! - `TableRow::mass_kg` and `efficiency` are rounded to 3 decimals, as the published table
//!   prints them; `torque_limit_nm` = η·T·t with that rounded η and the target ratio t. The
//!   unrounded values are kept in `mass_kg_unrounded` / `efficiency_unrounded`.
//! - `cost` is the recorded per-type cost. In the reference variant the published selection's
//!   WPG costs (+6 … +16, from an unrecoverable earlier run, §9) are not reproduced: WPG rows
//!   carry the per-type file's cost 0.33·M − 0.67·η. The reference selection rule does not rank
//!   WPG against SSPG/CPG, so gearbox, mass and efficiency of all 1830 rows agree, and so does
//!   the ratio except that WPG rows carry the per-type file's value, which differs from the
//!   published selection's in the last one or two digits (…235 against …237, §9).
//!
//! `Variant::Paper` follows the paper's text: K_g = 1 for every type, the WPG spacer sized with
//! the candidate's own face width during the search, every type swept 4.0–60 (accumulated
//! targets) and, unless `--selection` says otherwise, minimum-cost selection. Against the default
//! table (all six motors, grid 4.0–35.0) it changes: 1834 rows instead of 1830 (7 targets gain a
//! row, 3 lose theirs), 127 rows change gearbox type (102 CPG → WPG, 24 CPG → SSPG, 1 SSPG →
//! CPG), 515 rows a different design (type, teeth, module or planets); efficiency drops by 0.0038 and mass by 0.0175 kg on average (WPG is chosen from
//! about 13.5–17 on instead of about 17), and the largest mass change of a row is 0.577 kg. For
//! comparison, `--selection min-cost` on the reference sweeps changes 282 rows from CPG to WPG
//! (§9: the published selection script's own result).

pub mod brute_force;
pub mod cpg;
pub mod data;
pub mod error;
pub mod gearbox;
pub mod inertia;
pub mod mass;
pub mod mesh;
pub mod outputs;
pub mod pyfmt;
pub mod registry;
pub mod sspg;
pub mod table;
pub mod variant;
pub mod wpg;

pub use error::Stage1Error;
pub use gearbox::{Gearbox, GearboxType};
pub use registry::{UnknownGearbox, GEARBOXES};
pub use table::{ActuatorTable, BuildConfig, CacheStatus, TableRow, TargetGrid, DEFAULT_CACHE_DIR};
pub use variant::{Selection, Variant};
