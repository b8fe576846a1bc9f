//! The cost of one jump (stage2-jump.md §7): J = λ1·(−K_d·|X|) + λ2·E with λ2 = 1 − λ1, or
//! infeasible (cost [`INFEASIBLE_COST`]) if no jump was completed or its apex is below
//! [`MIN_HEIGHT`].

use serde::{Deserialize, Serialize};

use super::jump::{Jump, MAX_STEPS};
use crate::error::ConfigError;

/// Cost weight of distance, λ1 (reference value).
pub const LAMBDA_DISTANCE: f64 = 0.55;
/// Distance scale K_d of the cost.
pub(crate) const K_DISTANCE: f64 = 20.0;
/// Cost of an infeasible candidate.
pub const INFEASIBLE_COST: f64 = 1e6;
/// Minimum recorded height for a jump to count \[m\].
pub const MIN_HEIGHT: f64 = 0.01;

/// Which energy a search counts: the paper's positive mechanical work at the hips, or the
/// positive electrical energy the motors draw (docs/motors.md). Both are always reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Energy {
    /// `energy_j`: Σ dt·max(0, τ·ω) over the push-off, both hips (the paper's E).
    #[default]
    Mechanical,
    /// `electrical_energy_j`: Σ dt·max(0, V·I) over the push-off, both motors.
    Electrical,
}

impl Energy {
    /// The energy of a jump \[J\] (1e6 if none was completed).
    pub(crate) fn of(self, j: &Jump) -> f64 {
        match self {
            Energy::Mechanical => j.energy_j,
            Energy::Electrical => j.electrical.electrical_energy_j,
        }
    }

    /// The name `--energy` gives it.
    pub fn name(self) -> &'static str {
        match self {
            Energy::Mechanical => "mechanical",
            Energy::Electrical => "electrical",
        }
    }

    /// The hypervolume's reference energy and the front's default largest energy \[J\]: 60 J
    /// mechanical (the published designs take at most 27 J), 150 J electrical (they draw at
    /// most 76 J: the same margin of about 2×, docs/moo.md, "How `fivebar front` runs it").
    pub const fn reference_j(self) -> f64 {
        match self {
            Energy::Mechanical => 60.0,
            Energy::Electrical => 150.0,
        }
    }
}

/// Cost weights J = λ1·(−K_d·|X|) + λ2·E, and which energy E is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CostWeights {
    /// Weight of distance λ1 (λ2 = 1 − λ1).
    pub lambda_distance: f64,
    /// Distance scale K_d.
    pub k_distance: f64,
    /// The energy E counts.
    #[serde(default)]
    pub energy: Energy,
}

impl Default for CostWeights {
    fn default() -> Self {
        CostWeights {
            lambda_distance: LAMBDA_DISTANCE,
            k_distance: K_DISTANCE,
            energy: Energy::Mechanical,
        }
    }
}

impl CostWeights {
    /// The weights for λ1 (with the reference K_d), checked: λ1 must lie in [0, 1]. This is the
    /// one place the range is checked; every command builds its weights here.
    pub fn new(lambda_distance: f64) -> Result<CostWeights, ConfigError> {
        if !(0.0..=1.0).contains(&lambda_distance) {
            return Err(ConfigError::new(
                "lambda_distance",
                lambda_distance,
                "must be in [0, 1]",
            ));
        }
        Ok(CostWeights {
            lambda_distance,
            k_distance: K_DISTANCE,
            energy: Energy::Mechanical,
        })
    }

    /// The same weights counting `energy`.
    pub fn with_energy(mut self, energy: Energy) -> CostWeights {
        self.energy = energy;
        self
    }

    /// The formula J = λ1·(−K_d·|X|) + λ2·E with its numbers, for a reader (E_el for the
    /// electrical energy). λ2 is shown rounded to 12 decimals, so that 1 − 0.55 reads 0.45 and
    /// not 0.44999999999999996; the cost itself uses the unrounded 1 − λ1, as the reference
    /// does.
    pub(crate) fn formula(&self) -> String {
        let l2 = (1e12 * (1.0 - self.lambda_distance)).round() / 1e12;
        format!(
            "{}·(−{}·|X|) + {}·{}",
            crate::error::num(self.lambda_distance),
            crate::error::num(self.k_distance),
            crate::error::num(l2),
            match self.energy {
                Energy::Mechanical => "E",
                Energy::Electrical => "E_el",
            }
        )
    }

    /// Cost of a jump, or `Err(reason)` if it is infeasible (no completed jump, or apex below
    /// 1 cm; stage2-jump.md §7).
    pub(crate) fn cost(&self, j: &Jump) -> Result<f64, String> {
        if !j.completed() {
            return Err(format!("no jump completed within {MAX_STEPS} steps"));
        }
        if j.height_m < MIN_HEIGHT {
            return Err(format!(
                "jump height {:.4} m is below {MIN_HEIGHT} m",
                j.height_m
            ));
        }
        let l1 = self.lambda_distance;
        let l2 = 1.0 - l1;
        Ok(l1 * (-self.k_distance * j.distance_m.abs()) + l2 * self.energy.of(j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_formula_shows_the_energy_weight_as_a_reader_would_write_it() {
        let w = CostWeights::new(0.55).unwrap();
        assert_eq!(1.0 - 0.55, 0.44999999999999996);
        assert_eq!(w.formula(), "0.55·(−20·|X|) + 0.45·E");
        assert_eq!(
            CostWeights::new(0.0).unwrap().formula(),
            "0·(−20·|X|) + 1·E"
        );
    }

    #[test]
    fn lambda_is_checked_once_here() {
        assert!(CostWeights::new(0.0).is_ok() && CostWeights::new(1.0).is_ok());
        assert_eq!(CostWeights::new(0.55).unwrap(), CostWeights::default());
        for bad in [-0.1, 1.5, f64::NAN] {
            let e = CostWeights::new(bad).unwrap_err();
            assert_eq!(e.key, "lambda_distance");
            assert_eq!(
                e.to_string(),
                format!("lambda_distance = {bad} must be in [0, 1]")
            );
        }
    }

    fn jump(distance_m: f64, energy_j: f64, height_m: f64) -> Jump {
        Jump {
            distance_m,
            energy_j,
            height_m,
            steps: 500,
            start_step: 10,
            takeoff_step: 100,
            landing_step: 499,
            done_step: 500,
            ..Jump::NONE
        }
    }

    #[test]
    fn forward_and_backward_jumps_cost_the_same() {
        // 0.55·(−20·0.5) + 0.45·10 = −5.5 + 4.5 = −1.0, for +0.5 m and for −0.5 m.
        let w = CostWeights::default();
        for x in [0.5, -0.5] {
            let c = w.cost(&jump(x, 10.0, 0.1)).unwrap();
            assert!((c - -1.0).abs() < 1e-12, "{x}: {c}");
        }
        // λ1 = 0.9: 0.9·(−20·0.5) + 0.1·10 = −9 + 1 = −8.
        let c = CostWeights::new(0.9)
            .unwrap()
            .cost(&jump(-0.5, 10.0, 0.1))
            .unwrap();
        assert!((c - -8.0).abs() < 1e-12, "{c}");
    }

    #[test]
    fn low_and_unfinished_jumps_are_infeasible() {
        let w = CostWeights::default();
        let low = w.cost(&jump(0.3, 1.0, 0.0099)).unwrap_err();
        assert_eq!(low, "jump height 0.0099 m is below 0.01 m");
        assert!(w.cost(&jump(0.3, 1.0, 0.01)).is_ok());
        assert_eq!(
            w.cost(&Jump::NONE).unwrap_err(),
            "no jump completed within 2000 steps"
        );
    }
}
