//! Shared fixtures of the unit tests.

use std::sync::OnceLock;

use crate::actuators::{ActuatorTable, Selection, Variant};

/// The published nominal design file (actuator values from the Stage-1 table).
pub(crate) const NOMINAL: &str = include_str!("../models/designs/nominal.toml");

/// The nominal design with the Stage-1 values for U10 @ 6.0 given as overrides, so that
/// simulation tests do not depend on building the table.
pub(crate) const NOMINAL_WITH_OVERRIDES: &str =
    include_str!("../tests/data/nominal_overrides.toml");

/// [`NOMINAL_WITH_OVERRIDES`], resolved (no table needed).
pub(crate) fn nominal() -> crate::design::ResolvedDesign {
    crate::design::Design::from_toml_str(NOMINAL_WITH_OVERRIDES)
        .unwrap()
        .resolve(&crate::design::NoTable)
        .unwrap()
}

/// The Stage-1 table (reference rules), built once per test process.
pub(crate) fn table() -> &'static ActuatorTable {
    static T: OnceLock<ActuatorTable> = OnceLock::new();
    T.get_or_init(|| ActuatorTable::build(Selection::Reference, Variant::Reference).unwrap())
}

#[test]
fn the_two_nominal_files_describe_the_same_design() {
    let a = crate::design::Design::from_toml_str(NOMINAL).unwrap();
    let mut b = crate::design::Design::from_toml_str(NOMINAL_WITH_OVERRIDES).unwrap();
    for s in [&mut b.actuator.left, &mut b.actuator.right] {
        s.mass_kg = None;
        s.efficiency = None;
        s.reflected_inertia_kgm2 = None;
    }
    assert_eq!(a, b);
    // And they resolve to the same physics.
    let t = table();
    let (ra, rb) = (a.resolve(t).unwrap(), nominal());
    assert_eq!(
        ra.left.reflected_inertia_kgm2,
        rb.left.reflected_inertia_kgm2
    );
}
