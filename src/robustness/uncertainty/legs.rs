//! The legs as built: link masses, link lengths and the start height.

use super::{relative, Uncertainty};
use crate::design::ResolvedDesign;
use crate::sim::built::ModelVariation;

/// Link masses: × U[1 − a, 1 + a], thighs and shanks apart (default a = 0.1). The link-mass fit
/// (`models/link_mass_table.csv`) against a built link: fasteners, wiring, ±10 %.
#[derive(Debug)]
pub(crate) struct LinkMass;

impl Uncertainty for LinkMass {
    fn key(&self) -> &'static str {
        "link_mass"
    }
    fn default_width(&self) -> f64 {
        0.10
    }
    fn max_width(&self) -> f64 {
        0.99
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["thigh_mass_scale", "shank_mass_scale"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![relative(width, u[0]), relative(width, u[1])]
    }
    fn apply(&self, _w: f64, v: &[f64], _d: &mut ResolvedDesign, m: &mut ModelVariation) {
        m.link_mass_scale = [v[0], v[1]];
    }
}

/// Start height: + U[−a, a] \[m\] (default 5 mm): how precisely a robot is dropped or placed. The
/// changed height is clipped to the built legs as the reference clips it.
#[derive(Debug)]
pub(crate) struct StartHeight;

impl Uncertainty for StartHeight {
    fn key(&self) -> &'static str {
        "start_height_m"
    }
    fn default_width(&self) -> f64 {
        0.005
    }
    fn max_width(&self) -> f64 {
        0.1
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["start_height_change_m"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        vec![width * u[0]]
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        d.z0 += v[0];
    }
}

/// Link lengths: + U[−a, a] \[m\], l1, l2 and l3 apart (default 0.5 mm): machining and assembly
/// tolerances. A changed length moves its link mass with it (through the link-mass table).
#[derive(Debug)]
pub(crate) struct LinkLength;

impl Uncertainty for LinkLength {
    fn key(&self) -> &'static str {
        "link_length_m"
    }
    fn default_width(&self) -> f64 {
        0.0005
    }
    fn max_width(&self) -> f64 {
        0.05
    }
    fn inputs(&self) -> &'static [&'static str] {
        &["l1_change_m", "l2_change_m", "l3_change_m"]
    }
    fn sample(&self, width: f64, u: &[f64]) -> Vec<f64> {
        u.iter().map(|x| width * x).collect()
    }
    fn apply(&self, _w: f64, v: &[f64], d: &mut ResolvedDesign, _m: &mut ModelVariation) {
        let legs = &mut d.design.legs;
        legs.l1 += v[0];
        legs.l2 += v[1];
        legs.l3 += v[2];
    }
}
