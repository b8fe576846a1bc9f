//! The motors' electrical side (docs/motors.md): a battery that sags under the jump's current,
//! and coils that are warmer, so more resistive, than the data sheet's 25 °C. Both act through
//! the DC-motor model of strict physics.

use super::Uncertainty;
use crate::design::ResolvedDesign;
use crate::sim::built::ModelVariation;

/// Temperature coefficient of copper's resistance near room temperature [1/K].
pub(crate) const COPPER_ALPHA: f64 = 0.00393;

/// Supply sag: the supply voltage of both motors × U[1 − a, 1] (default a = 0.15). A lithium
/// pack delivering the tens of amperes of a push-off sits 10–20 % below its rated voltage,
/// more as it discharges; both hips share it, so one draw serves both.
#[derive(Debug)]
pub(crate) struct SupplySag;

impl Uncertainty for SupplySag {
    fn key(&self) -> &'static str {
        "supply_sag"
    }
    fn default_width(&self) -> f64 {
        0.15
    }
    fn max_width(&self) -> f64 {
        0.9
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["supply_scale"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        // u ∈ [−1, 1] → [1 − a, 1].
        vec![1.0 - width * 0.5 * (u[0] + 1.0)]
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        d.left.supply_voltage_v *= v[0];
        d.right.supply_voltage_v *= v[0];
    }
}

/// Coil temperature: each coil ΔT ~ U[0, a] K above 25 °C (default a = 60 K), its resistance ×
/// (1 + 0.00393·ΔT), up to +24 % at the default. Windings reach 60–90 °C after a series of
/// jumps; the magnets' loss of Kt with temperature (about −0.1 %/K) is left out.
#[derive(Debug)]
pub(crate) struct CoilTemperature;

impl Uncertainty for CoilTemperature {
    fn key(&self) -> &'static str {
        "coil_temperature"
    }
    fn default_width(&self) -> f64 {
        60.0
    }
    fn max_width(&self) -> f64 {
        150.0
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["coil_temperature_rise_l_k", "coil_temperature_rise_r_k"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![width * 0.5 * (u[0] + 1.0), width * 0.5 * (u[1] + 1.0)]
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        d.left.resistance_ohm *= 1.0 + COPPER_ALPHA * v[0];
        d.right.resistance_ohm *= 1.0 + COPPER_ALPHA * v[1];
    }
}
