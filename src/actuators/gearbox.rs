//! What a gearbox type is: a trait every type implements ([`Gearbox`], one file each: SSPG,
//! CPG, WPG), with the type's data next to it, the design representation they share
//! ([`Design`], [`FaceWidths`], [`Evaluation`]) and the handle the rest of the crate holds
//! ([`GearboxType`]). The list of types is `registry.rs` (docs/extending.md).

use std::fmt;
use std::hash::{Hash, Hasher};

use serde::{Serialize, Serializer};

use super::data::{self, Bearing};
use super::inertia::MovingPart;
use super::variant::Variant;
use crate::motors::MotorSpec;

/// A gearbox type: its enumeration, its model and how the reference's per-type search treats
/// it (stage1-actuators.md §4–§8).
pub trait Gearbox: Sync + fmt::Debug {
    /// Upper-case code used in file names, tables and JSON (`SSPG`).
    fn code(&self) -> &'static str;
    /// Width W of the ratio window a sweep target accepts candidates in (§4).
    fn window_width(&self) -> f64;
    /// Ratio penalty K_g of the search cost in the reference variant (the paper variant uses 1
    /// for every type).
    fn reference_ratio_penalty(&self) -> f64;
    /// The last target of the reference's per-type sweep (the paper variant sweeps every type
    /// to 60).
    fn reference_sweep_max(&self) -> f64;
    /// Whether a candidate of equal cost replaces the best so far during the scan (the
    /// reference's SSPG compares with `<=`, the others with `<`).
    fn accepts_ties(&self) -> bool {
        false
    }
    /// Whether the recorded cost of a row carries the ratio penalty in `variant` (the reference
    /// WPG sweep records 0.33·M − 0.67·η without it).
    fn records_ratio_penalty(&self, variant: Variant) -> bool {
        let _ = variant;
        true
    }
    /// Whether the reference selection only falls back on this type when no other has a row
    /// (WPG).
    fn selection_fallback(&self) -> bool {
        false
    }
    /// Whether the `Torque_Density` column is rounded to 3 decimals (all but SSPG, §8).
    fn rounds_torque_density(&self) -> bool {
        true
    }
    /// Largest gearbox diameter for the motor `spec` \[mm\] (§2).
    fn max_diameter(&self, spec: &MotorSpec) -> f64;
    /// The feasible designs for the motor `spec`, in the reference's enumeration order.
    fn feasible(&self, spec: &MotorSpec) -> Vec<Design>;
    /// Evaluate a design with its own face widths.
    fn evaluate(&self, d: &Design, spec: &MotorSpec) -> Evaluation;
    /// The moving parts of a design with face widths `fw` for the motor `spec`, each with its
    /// speed per unit output speed ([`super::inertia`]): what the gearbox adds to the inertia
    /// of the joint it drives.
    fn moving_parts(&self, d: &Design, fw: &FaceWidths, spec: &MotorSpec) -> Vec<MovingPart>;
    /// The state of one motor's scan over the sweep targets: by default the designs are
    /// evaluated once ([`Precomputed`]); a type whose search cost depends on the scan's history
    /// brings its own (WPG's carried-over spacer, §7.8).
    fn scan<'a>(
        &self,
        designs: &'a [Design],
        spec: &'a MotorSpec,
        variant: Variant,
    ) -> Box<dyn Scan + 'a> {
        let _ = variant;
        Box::new(Precomputed::new(
            designs.iter().map(|d| self.evaluate(d, spec)).collect(),
        ))
    }
    /// The type's columns of the per-type CSV, between `gearRatio` and `mass` (§8 names).
    fn csv_columns(&self) -> &'static [&'static str];
    /// The values of [`Gearbox::csv_columns`] for a design and its face widths, as the
    /// reference prints them (Python `repr`, face widths rounded to 3 decimals).
    fn csv_values(&self, d: &Design, fw: &FaceWidths) -> Vec<String>;
    /// The names of the tooth counts a table row lists, in its order (`sun, planet, ring`).
    fn teeth_names(&self) -> &'static str;
    /// The source text of the type's file (`include_str!`), part of the Stage-1 cache's
    /// fingerprint: a change to the type rebuilds the cached table.
    fn source(&self) -> &'static str;
}

/// One motor's scan of a type's feasible designs over the sweep targets (§4).
pub trait Scan {
    /// A new target starts.
    fn new_target(&mut self) {}
    /// The ratio-free search cost 0.33·M − 0.67·η of design `i` at this point of the scan.
    fn base_cost(&mut self, i: usize) -> f64;
    /// Design `i` was accepted as the best so far of the current target.
    fn accepted(&mut self, i: usize) {
        let _ = i;
    }
    /// The evaluation design `i` is reported with (its own face widths).
    fn evaluation(&mut self, i: usize) -> Evaluation;
}

/// The scan of a type whose costs do not depend on the search: every design evaluated once.
pub struct Precomputed {
    evals: Vec<(Evaluation, f64)>,
}

impl Precomputed {
    /// The scan over designs with these evaluations.
    pub(crate) fn new(evals: Vec<Evaluation>) -> Precomputed {
        Precomputed {
            evals: evals
                .into_iter()
                .map(|e| {
                    let c = base_cost(e.mass_kg, e.efficiency);
                    (e, c)
                })
                .collect(),
        }
    }
}

impl Scan for Precomputed {
    fn base_cost(&mut self, i: usize) -> f64 {
        self.evals[i].1
    }
    fn evaluation(&mut self, i: usize) -> Evaluation {
        self.evals[i].0.clone()
    }
}

/// 0.33·M + (−0.67)·η, the ratio-free part of the search cost (K_width = 0 adds nothing).
pub(crate) fn base_cost(mass_kg: f64, efficiency: f64) -> f64 {
    let d = data::data();
    d.k_mass * mass_kg + d.k_eff * efficiency
}

/// A gearbox type, as the rest of the crate holds it: a handle to its [`Gearbox`]
/// implementation. Compared, hashed and ordered by code; serialised as its code.
#[derive(Clone, Copy)]
pub struct GearboxType(pub &'static dyn Gearbox);

impl GearboxType {
    /// The type's code (`SSPG`).
    pub fn code(self) -> &'static str {
        self.0.code()
    }
}

impl std::ops::Deref for GearboxType {
    type Target = dyn Gearbox;
    fn deref(&self) -> &(dyn Gearbox + 'static) {
        self.0
    }
}

impl PartialEq for GearboxType {
    fn eq(&self, other: &Self) -> bool {
        self.code() == other.code()
    }
}

impl Eq for GearboxType {}

impl Hash for GearboxType {
    fn hash<H: Hasher>(&self, h: &mut H) {
        self.code().hash(h);
    }
}

impl fmt::Debug for GearboxType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

impl fmt::Display for GearboxType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

impl Serialize for GearboxType {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.code())
    }
}

/// One gearbox design: type, modules \[mm\], tooth counts, planet count and gear ratio.
///
/// Field meaning per type: SSPG uses `module_mm` (= `module_small_mm`), `ns`, `np`, `nr`;
/// CPG uses `module_mm` = m_B, `module_small_mm` = m_S, `ns`, `np` = NpBig, `np_small` = NpSmall,
/// `nr` (the fixed ring); WPG adds `nr` = NrBig (fixed) and `nr_small` = NrSmall (output).
/// Unused tooth counts are 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// Gearbox type.
    pub gearbox: GearboxType,
    /// Module of the sun/large stage \[mm\] (SSPG: the module).
    pub module_mm: f64,
    /// Module of the small stage \[mm\] (SSPG: equal to `module_mm`).
    pub module_small_mm: f64,
    /// Sun teeth.
    pub ns: u32,
    /// Planet teeth (SSPG) or large-planet teeth (CPG, WPG).
    pub np: u32,
    /// Small-planet teeth (CPG, WPG); 0 for SSPG.
    pub np_small: u32,
    /// Ring teeth (SSPG, CPG) or large fixed ring teeth (WPG).
    pub nr: u32,
    /// Small output ring teeth (WPG); 0 otherwise.
    pub nr_small: u32,
    /// Number of planets.
    pub num_planets: u32,
    /// Gear ratio (input speed / output speed).
    pub gear_ratio: f64,
}

/// Face widths \[mm\] of a design; fields a type does not have are `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceWidths {
    /// Sun face width \[mm\].
    pub sun_mm: f64,
    /// Planet (SSPG) or large-planet face width \[mm\].
    pub planet_mm: f64,
    /// Small-planet face width \[mm\] (CPG, WPG).
    pub planet_small_mm: Option<f64>,
    /// Ring (SSPG, CPG) or large-ring (WPG) face width \[mm\].
    pub ring_mm: f64,
    /// Small-ring face width \[mm\] (WPG).
    pub ring_small_mm: Option<f64>,
}

/// The evaluation of a design: everything a per-type result row reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Face widths after the planet-bearing rule \[mm\].
    pub face_widths: FaceWidths,
    /// Gearbox efficiency η [-], unrounded.
    pub efficiency: f64,
    /// Actuator mass M (motor included) \[kg\], unrounded.
    pub mass_kg: f64,
    /// The main output bearing.
    pub bearing: Bearing,
    /// Actuator axial width \[mm\].
    pub width_mm: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuators::brute_force::{csv_header, per_type_csv, sweep};
    use crate::actuators::table::{select_all, BuildConfig, TargetGrid};
    use crate::actuators::{Selection, Variant};
    use crate::motors::Motor;

    /// A gearbox type that is not in the list, defined here: three fixed designs.
    #[derive(Debug)]
    struct Toy;

    static TOY: Toy = Toy;

    impl Gearbox for Toy {
        fn code(&self) -> &'static str {
            "TOY"
        }
        fn window_width(&self) -> f64 {
            1.0
        }
        fn reference_ratio_penalty(&self) -> f64 {
            1.0
        }
        fn reference_sweep_max(&self) -> f64 {
            9.0
        }
        fn max_diameter(&self, spec: &MotorSpec) -> f64 {
            spec.diameter
        }
        fn feasible(&self, _spec: &MotorSpec) -> Vec<Design> {
            [5.0, 6.0, 8.0]
                .map(|gear_ratio| Design {
                    gearbox: GearboxType(&TOY),
                    module_mm: 1.0,
                    module_small_mm: 1.0,
                    ns: 20,
                    np: 30,
                    np_small: 0,
                    nr: 80,
                    nr_small: 0,
                    num_planets: 3,
                    gear_ratio,
                })
                .to_vec()
        }
        fn evaluate(&self, d: &Design, _spec: &MotorSpec) -> Evaluation {
            Evaluation {
                face_widths: FaceWidths {
                    sun_mm: 5.0,
                    planet_mm: 5.0,
                    planet_small_mm: None,
                    ring_mm: 5.0,
                    ring_small_mm: None,
                },
                efficiency: 0.9,
                mass_kg: 0.5 + 0.01 * d.gear_ratio,
                bearing: data::pick_bearing(20.0).unwrap(),
                width_mm: 50.0,
            }
        }
        fn moving_parts(
            &self,
            d: &Design,
            _fw: &FaceWidths,
            spec: &MotorSpec,
        ) -> Vec<crate::actuators::inertia::MovingPart> {
            vec![crate::actuators::inertia::sun(
                spec,
                20.0,
                10.0,
                d.gear_ratio,
            )]
        }
        fn csv_columns(&self) -> &'static [&'static str] {
            &["Nring"]
        }
        fn csv_values(&self, d: &Design, _fw: &FaceWidths) -> Vec<String> {
            vec![d.nr.to_string()]
        }
        fn teeth_names(&self) -> &'static str {
            "ring"
        }
        fn source(&self) -> &'static str {
            ""
        }
    }

    #[test]
    fn a_gearbox_defined_elsewhere_is_swept_written_and_selected() {
        let toy = GearboxType(&TOY);
        let s = sweep(Motor::U8, toy, Variant::Reference);
        // Targets 4.0 … 9.0 with a window of ±0.5: 5 and 6 each cover targets within 0.5 of
        // them, 8 those from 7.5 to 8.5.
        let at = |t: f64| {
            s.rows
                .iter()
                .find(|r| (r.target - t).abs() < 1e-6)
                .map(|r| r.design.gear_ratio)
        };
        assert_eq!(at(4.0), None);
        assert_eq!(at(5.0), Some(5.0));
        assert_eq!(at(6.2), Some(6.0));
        assert_eq!(at(7.0), None);
        assert_eq!(at(8.4), Some(8.0));
        // The recorded cost: 0.33·M − 0.67·η + 1·|GR − t|.
        let r = s
            .rows
            .iter()
            .find(|r| (r.target - 6.2).abs() < 1e-6)
            .unwrap();
        let want = 0.33 * 0.56 - 0.67 * 0.9 + (6.0f64 - r.target).abs();
        assert!((r.cost - want).abs() < 1e-12, "{} vs {want}", r.cost);
        assert_eq!(csv_header(toy)[3], "Nring");
        assert!(per_type_csv(&s).starts_with("target,iter,gearRatio,Nring,mass,"));
        // Next to SSPG (swept to 7.2) it is selected where SSPG has nothing within 0.1.
        let cfg = BuildConfig {
            motors: vec![Motor::U8],
            gearboxes: vec![GearboxType::SSPG, toy],
            grid: TargetGrid {
                min: 4.0,
                max: 9.0,
                step: 0.1,
            },
            selection: Selection::Reference,
            variant: Variant::Reference,
        };
        let sweeps = vec![sweep(Motor::U8, GearboxType::SSPG, Variant::Reference), s];
        let rows = select_all(&cfg, &sweeps);
        let row = rows.iter().find(|r| r.target_ratio == 8.0).unwrap();
        assert_eq!(row.gearbox, toy);
        assert_eq!(serde_json::to_string(&row.gearbox).unwrap(), "\"TOY\"");
        assert_eq!(row.gearbox.teeth_names(), "ring");
    }
}
