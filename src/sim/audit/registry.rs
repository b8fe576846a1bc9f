//! The list of audit checks: adding a check is a new file of `sim/audit/` and one line here
//! (docs/extending.md).

use super::check::Check;
use super::{
    ballistic, com_accel, energy_balance, flight_rise, flight_time, ground_distance, hold_chatter,
    loop_gap, pushoff_work, total_work,
};

/// Every audit check, in the order of the figures in JSON objects and CSV columns.
pub static CHECKS: &[&dyn Check] = &[
    &com_accel::X,
    &com_accel::Z,
    &ballistic::Ballistic,
    &loop_gap::LoopGap,
    &energy_balance::EnergyBalance,
    &total_work::TotalWork,
    &flight_time::FlightTime,
    &ground_distance::GroundDistance,
    &flight_rise::FlightRise,
    &pushoff_work::PushoffWork,
    &hold_chatter::HoldChatter,
];

/// The check whose figure is `key`, if any.
pub fn check_named(key: &str) -> Option<&'static dyn Check> {
    CHECKS.iter().copied().find(|c| c.key() == key)
}
