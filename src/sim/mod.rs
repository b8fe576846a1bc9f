//! The simulation stage: a resolved design becomes a MuJoCo model ([`built`]), runs one jump
//! ([`episode`], with the design's controller ([`crate::controller`]), audited by [`audit`] as
//! it runs) and is scored ([`cost`]); [`jump`] holds what an episode produces, [`trajectory`]
//! writes and plots its per-step records and [`summary`] prints an evaluation.
//!
//! The files depend on each other in one direction, from the bottom: [`jump`] and [`error`]
//! (shared types), [`built`], [`audit`], [`episode`] (model and audit), [`cost`]
//! (the jump's figures), [`trajectory`], this file, and [`summary`] on top.
//!
//! [`simulate`] is the one path from a resolved design to its episode, and [`evaluate_design`]
//! the one path from a design to its [`Evaluation`]: design → Stage-1 lookup → MJCF in memory →
//! model → one episode → audit → cost. `evaluate`, `batch`, the searches, the quarter-step
//! re-simulation ([`timestep_check`]) and the robustness samples ([`evaluate_varied`]) all take
//! it; the last two vary the model ([`built::ModelVariation`]). Every failure on the way becomes
//! an infeasible evaluation with its reason; nothing panics and nothing is retried (MuJoCo is
//! deterministic: the episode runs once).

pub mod audit;
pub mod built;
pub mod cost;
pub mod dc_motor;
pub mod episode;
pub mod error;
pub mod jump;
mod phases;
pub mod summary;
pub mod trajectory;

use serde::{Deserialize, Serialize};

use crate::design::{ActuatorSource, Design, ResolvedDesign};
use crate::error::one_line;
use audit::{Audit, Physics, TimestepCheck};
use built::ModelVariation;
use cost::{CostWeights, INFEASIBLE_COST};
use dc_motor::Drive;
use episode::{Episode, EpisodeResult};
use error::SimError;
use jump::{Jump, StepRecord};

/// How candidates are scored: the cost weights, the physics mode, and whether every jump is
/// also re-simulated at a quarter of the time step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scoring {
    /// Cost weights.
    pub weights: CostWeights,
    /// Strict physics rejects jumps the audit finds non-physical; reference rejects nothing.
    pub physics: Physics,
    /// Re-simulate every jump at a quarter of the time step (`--audit timestep`, 4× the cost).
    pub timestep_audit: bool,
    /// A search's margin on the flight rise \[m\]: under strict physics a jump whose centre of
    /// mass rises less than the audit's minimum ([`cost::MIN_HEIGHT`]) plus this is infeasible,
    /// so that a search's result still leaves the floor on the robot as built
    /// ([`SEARCH_RISE_MARGIN_M`]). 0 (`evaluate`, `batch`, `robustness`): the audit's verdict
    /// alone. Absent in runs made before it existed (0).
    #[serde(default)]
    pub rise_margin_m: f64,
}

/// The flight-rise margin of a default search \[m\]. A search drives its lowest costs to the
/// smallest hop the audit counts as a jump, and the differences between model and built robot
/// (`fivebar robustness`' default uncertainties) lower the rise of such a hop by up to 1.5 cm
/// in one sample of twenty (Case B's optima: 1.1–1.5 cm, Case C's: 0.7–0.9 cm;
/// docs/search.md, "A margin on the flight rise"). A search's result must rise that much more
/// than the audit's minimum, so that at least 95 % of the robots it stands for jump.
pub const SEARCH_RISE_MARGIN_M: f64 = 0.015;

impl Scoring {
    /// The weights and the physics mode, without the per-candidate re-simulation.
    pub fn new(weights: CostWeights, physics: Physics) -> Scoring {
        Scoring {
            weights,
            physics,
            timestep_audit: false,
            rise_margin_m: 0.0,
        }
    }

    /// The same scoring with a search's margin on the flight rise ([`Scoring::rise_margin_m`]).
    pub(crate) fn with_rise_margin(mut self, margin_m: f64) -> Scoring {
        self.rise_margin_m = margin_m;
        self
    }

    /// Why the jump `jump`, with audit `a`, falls short of the search's margin on the flight
    /// rise (`None`: it does not, or there is no margin, or the physics rejects nothing).
    pub(crate) fn margin_verdict(&self, a: &Audit, jump: &Jump) -> Option<String> {
        if !(self.physics.rejects() && self.rise_margin_m > 0.0 && jump.done_step > 0) {
            return None;
        }
        let need = cost::MIN_HEIGHT + self.rise_margin_m;
        let rise = a.get("flight_rise_m")?;
        (rise < need).then(|| {
            format!(
                "below the search's rise margin: the COM rises {rise:.4} m in flight (a search asks {need:.3}: the audit's {} plus {} for the model's uncertainty)",
                cost::MIN_HEIGHT,
                self.rise_margin_m
            )
        })
    }

    /// The weights with strict physics and no re-simulation.
    pub fn strict(weights: CostWeights) -> Scoring {
        Scoring::new(weights, Physics::Strict)
    }

    /// The same scoring with every jump also re-simulated at a quarter of the time step.
    pub(crate) fn with_timestep_audit(mut self, on: bool) -> Scoring {
        self.timestep_audit = on;
        self
    }
}

/// The outcome of evaluating one design: its jump figures (flattened into the same JSON object),
/// its cost and its physics audit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Distance, energy, height and phase steps.
    #[serde(flatten)]
    pub jump: Jump,
    /// Cost J (1e6 if infeasible).
    pub cost: f64,
    /// Whether the candidate is feasible.
    pub feasible: bool,
    /// Why it is infeasible ("" if feasible).
    pub reason: String,
    /// The physics audit of the jump.
    pub audit: Audit,
}

impl Evaluation {
    /// An infeasible evaluation that never reached the episode.
    pub(crate) fn failed(reason: impl Into<String>) -> Evaluation {
        Evaluation {
            jump: Jump::NONE,
            cost: INFEASIBLE_COST,
            feasible: false,
            reason: one_line(&reason.into()),
            audit: Audit::unmeasured(),
        }
    }

    /// The columns of an evaluation in `samples.csv` and `robustness.csv`: the jump's distance,
    /// energy, height and steps, the cost, feasibility and reason, then the audit's
    /// ([`Audit::csv_columns`]) and the motors' ([`dc_motor::Electrical::csv_columns`]).
    pub fn csv_columns() -> Vec<String> {
        [
            "distance_m",
            "energy_j",
            "height_m",
            "steps",
            "cost",
            "feasible",
            "reason",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain(Audit::csv_columns())
        .chain(dc_motor::Electrical::csv_columns())
        .collect()
    }

    /// The fields of [`Evaluation::csv_columns`] (numbers as shortest round-trip decimals).
    pub fn csv_fields(&self) -> Vec<String> {
        let j = &self.jump;
        let mut f = vec![
            j.distance_m.to_string(),
            j.energy_j.to_string(),
            j.height_m.to_string(),
            j.steps.to_string(),
            self.cost.to_string(),
            self.feasible.to_string(),
            self.reason.clone(),
        ];
        f.extend(self.audit.csv_fields());
        f.extend(self.jump.electrical.csv_fields());
        f
    }

    /// Evaluation of a finished episode (its audit, the re-simulation included, already done):
    /// the cost, or the reason it is infeasible; under strict physics a jump the audit rejects
    /// is infeasible.
    pub fn from_episode(r: &EpisodeResult, scoring: &Scoring) -> Evaluation {
        let verdict = scoring
            .weights
            .cost(&r.jump)
            .and_then(|c| match r.jump.electrical.verdict() {
                Some(why) if scoring.physics.drive() == Drive::DcMotor => Err(why),
                _ => Ok(c),
            })
            .and_then(|c| match audit::verdict(&r.audit, &r.jump) {
                Some(why) if scoring.physics.rejects() => Err(why),
                _ => Ok(c),
            })
            .and_then(|c| match scoring.margin_verdict(&r.audit, &r.jump) {
                Some(why) => Err(why),
                None => Ok(c),
            });
        let (cost, feasible, reason) = match verdict {
            Ok(c) => (c, true, String::new()),
            Err(why) => (INFEASIBLE_COST, false, why),
        };
        Evaluation {
            jump: r.jump,
            cost,
            feasible,
            reason,
            audit: r.audit.clone(),
        }
    }
}

impl Evaluation {
    /// Re-simulate a feasible jump at a quarter of the time step (as `--audit timestep` does)
    /// and judge it again with that re-simulation: under strict physics a jump it finds
    /// non-physical becomes infeasible. An infeasible evaluation, or one already re-simulated,
    /// is left as it is; a re-simulation that fails makes the jump infeasible with its reason.
    pub fn confirm_timestep(&mut self, name: &str, design: &ResolvedDesign, scoring: &Scoring) {
        if !self.feasible || self.audit.timestep.is_some() {
            return;
        }
        let check = match timestep_check(name, design, &self.jump, scoring.physics) {
            Ok(c) => c,
            Err(e) => {
                *self = Evaluation::failed(format!("timestep re-simulation: {e}"));
                return;
            }
        };
        self.audit.timestep = Some(check);
        if let Some(why) = audit::verdict(&self.audit, &self.jump) {
            if scoring.physics.rejects() {
                self.cost = INFEASIBLE_COST;
                self.feasible = false;
                self.reason = why;
            }
        }
    }
}

/// A design after evaluation: its resolved actuators (if the Stage-1 lookup succeeded) and the
/// outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// The design with its actuators resolved, if it could be.
    pub resolved: Option<ResolvedDesign>,
    /// Simulation outcome and cost.
    pub eval: Evaluation,
}

/// Resolve `design` against `source` and evaluate it: the one per-candidate path. A design whose
/// actuators cannot be resolved is infeasible with the reason.
pub fn evaluate_design(
    name: &str,
    design: &Design,
    source: &dyn ActuatorSource,
    scoring: &Scoring,
) -> Evaluated {
    match design.resolve(source) {
        Ok(r) => {
            let eval = evaluate(name, &r, scoring, None);
            Evaluated {
                resolved: Some(r),
                eval,
            }
        }
        Err(e) => Evaluated {
            resolved: None,
            eval: Evaluation::failed(e.to_string()),
        },
    }
}

/// Build the model of `design`, varied by `v`, and run one episode: the one path from a
/// resolved design to its jump. `trace` receives the per-step records.
pub fn simulate(
    name: &str,
    design: &ResolvedDesign,
    v: &ModelVariation,
    trace: Option<&mut Vec<StepRecord>>,
) -> Result<EpisodeResult, SimError> {
    let (episode, _xml) = Episode::with_variation(name, design, v)?;
    episode.run(trace)
}

/// Build the model of `design` and run one episode (and, if asked, its re-simulation at a
/// quarter of the time step). `trace` receives the per-step records of the 1 ms episode.
pub fn evaluate(
    name: &str,
    design: &ResolvedDesign,
    scoring: &Scoring,
    trace: Option<&mut Vec<StepRecord>>,
) -> Evaluation {
    let physics = scoring.physics;
    let mut r = match simulate(name, design, &physics.variation(), trace) {
        Ok(r) => r,
        Err(e) => return Evaluation::failed(e.to_string()),
    };
    if scoring.timestep_audit {
        r.audit.timestep = Some(match timestep_check(name, design, &r.jump, physics) {
            Ok(c) => c,
            Err(e) => return Evaluation::failed(format!("timestep re-simulation: {e}")),
        });
    }
    Evaluation::from_episode(&r, scoring)
}

/// One jump of `design` on the model varied by `v` (a robustness sample), its hips driven and
/// loaded as `scoring`'s physics says, scored by `scoring`.
pub fn evaluate_varied(
    name: &str,
    design: &ResolvedDesign,
    v: &ModelVariation,
    scoring: &Scoring,
) -> Evaluation {
    let v = scoring.physics.vary(*v);
    match simulate(name, design, &v, None) {
        Ok(r) => Evaluation::from_episode(&r, scoring),
        Err(e) => Evaluation::failed(e.to_string()),
    }
}

/// Substeps of the timestep audit: the model's step divided by this, the control held over
/// this many steps.
pub(crate) const TIMESTEP_AUDIT_SUBSTEPS: usize = 4;

/// The jump of `design` re-simulated at a quarter of the time step in `physics`, against its
/// 1 ms figures `jump`.
pub fn timestep_check(
    name: &str,
    design: &ResolvedDesign,
    jump: &Jump,
    physics: Physics,
) -> Result<TimestepCheck, SimError> {
    let fine = ModelVariation {
        substeps: TIMESTEP_AUDIT_SUBSTEPS,
        ..physics.variation()
    };
    let f = simulate(name, design, &fine, None)?;
    Ok(TimestepCheck {
        distance_m: f.jump.distance_m,
        energy_j: f.jump.energy_j,
        distance_change_m: f.jump.distance_m - jump.distance_m,
        energy_change_j: f.jump.energy_j - jump.energy_j,
        figures: f
            .audit
            .figures
            .into_iter()
            .filter(|g| g.check.resimulated())
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A completed jump whose flight rises `rise` m.
    fn jump_rising(rise: f64) -> (Audit, Jump) {
        let mut a = Audit::unmeasured();
        assert!(a.set("flight_rise_m", Some(rise)));
        let j = Jump {
            done_step: 500,
            ..Jump::NONE
        };
        (a, j)
    }

    #[test]
    fn the_rise_margin_rejects_a_hop_below_the_minimum_plus_margin_in_strict_physics_only() {
        let strict = Scoring::strict(CostWeights::default()).with_rise_margin(0.015);
        // 1 cm + 1.5 cm = 2.5 cm: 2.49 cm is short, 2.51 cm is not.
        let (a, j) = jump_rising(0.0249);
        let why = strict
            .margin_verdict(&a, &j)
            .expect("2.49 cm is below 2.5 cm");
        assert!(why.contains("0.0249") && why.contains("0.025"), "{why}");
        let (a, j) = jump_rising(0.0251);
        assert_eq!(strict.margin_verdict(&a, &j), None);
        // No margin, or reference physics (which rejects nothing): no verdict.
        let (a, j) = jump_rising(0.0101);
        assert_eq!(
            Scoring::strict(CostWeights::default()).margin_verdict(&a, &j),
            None
        );
        let reference =
            Scoring::new(CostWeights::default(), Physics::Reference).with_rise_margin(0.015);
        assert_eq!(reference.margin_verdict(&a, &j), None);
        // No completed jump: the cost's own verdict speaks, not the margin's.
        assert_eq!(strict.margin_verdict(&a, &Jump::NONE), None);
    }

    #[test]
    fn a_scoring_written_before_the_margin_reads_back_without_one() {
        let old = r#"{"weights":{"lambda_distance":0.55,"k_distance":20.0,"energy":"mechanical"},"physics":"strict","timestep_audit":false}"#;
        let s: Scoring = serde_json::from_str(old).expect("an old scoring");
        assert_eq!(s.rise_margin_m, 0.0);
    }
}
