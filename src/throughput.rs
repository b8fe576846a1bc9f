//! Simulation throughput (`fivebar bench`): raw `mj_step` of a model next to episode throughput on
//! the same built model (the same steps: the raw loop replays the episode's recorded controls, so
//! MuJoCo does exactly the same work), on one thread and on all threads of a pool; and the full
//! per-candidate cost (MJCF generation + load + episode) as candidates per second. The episodes
//! and candidates drive the hips as the given physics does (`--physics`; by default strict, the
//! DC-motor model), so `--physics strict-ideal` against `strict` is the motor model's cost.
//!
//! Targets (2-core machine, release build): episode ≥ 90% of raw steps/s; all threads ≥ 1.8× one
//! thread.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::design::ResolvedDesign;
use crate::mjcf::names;
use crate::mujoco::{Data, ObjType};
use crate::sim::audit::Physics;
use crate::sim::built::{BuiltModel, ModelVariation};
use crate::sim::cost::CostWeights;
use crate::sim::episode::{Episode, Footprint};
use crate::sim::{evaluate, Scoring};

/// One measurement.
#[derive(Debug, Clone, Serialize)]
pub struct Measurement {
    /// What was measured.
    pub what: String,
    /// Threads used.
    pub threads: usize,
    /// Work items (episodes or candidates).
    pub items: usize,
    /// Wall time \[s\].
    pub seconds: f64,
    /// mj_step calls per second (0 for candidate measurements).
    pub steps_per_s: f64,
    /// Items per second.
    pub items_per_s: f64,
}

/// All measurements and the derived ratios.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The physics mode whose drive the episodes and candidates use (`--physics`).
    pub physics: &'static str,
    /// Steps per episode.
    pub steps_per_episode: usize,
    /// The `mjData` sizes and the most of them one episode used.
    pub footprint: Footprint,
    /// Raw, episode and candidate measurements.
    pub measurements: Vec<Measurement>,
    /// Episode / raw steps/s on one thread.
    pub episode_over_raw_1: f64,
    /// Episode / raw steps/s on all threads.
    pub episode_over_raw_all: f64,
    /// All threads / one thread, episodes.
    pub episode_scaling: f64,
    /// All threads / one thread, candidates.
    pub candidate_scaling: f64,
}

/// Why a measurement failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The model cannot be built or simulated.
    #[error(transparent)]
    Sim(#[from] crate::sim::error::SimError),
    /// MuJoCo failed.
    #[error(transparent)]
    Mujoco(#[from] crate::mujoco::Error),
    /// Two runs of the same work gave different results.
    #[error("{what} is not deterministic: {first} steps, then {again}")]
    NotDeterministic {
        /// What was run twice.
        what: &'static str,
        /// The steps of the first run.
        first: usize,
        /// What a later run gave.
        again: String,
    },
}

/// Largest number of episodes per measurement: about an hour on one core.
pub const MAX_EPISODES: usize = 1_000_000;

/// Check a number of episodes per measurement: 1 to [`MAX_EPISODES`].
pub fn check_episodes(episodes: usize) -> Result<(), crate::error::ConfigError> {
    if (1..=MAX_EPISODES).contains(&episodes) {
        Ok(())
    } else {
        Err(crate::error::ConfigError::new(
            "episodes",
            "",
            format!("must be between 1 and {MAX_EPISODES}, got {episodes}"),
        ))
    }
}

impl Report {
    /// The report as a table, for the design `name` measured with `episodes` episodes on
    /// `threads` threads, with the targets next to the ratios.
    pub fn text(&self, name: &str, episodes: usize, threads: usize) -> String {
        use std::fmt::Write as _;
        let mut t = format!(
            "fivebar bench: {name}, {} physics, {} steps per episode, {episodes} episodes per \
             measurement, {threads} threads\n",
            self.physics, self.steps_per_episode
        );
        let _ = writeln!(
            t,
            "{:<34} {:>7} {:>9} {:>13} {:>12}",
            "measurement", "threads", "time [s]", "steps/s", "items/s"
        );
        for m in &self.measurements {
            let _ = writeln!(
                t,
                "{:<34} {:>7} {:>9.3} {:>13.0} {:>12.1}",
                m.what, m.threads, m.seconds, m.steps_per_s, m.items_per_s
            );
        }
        let _ = writeln!(
            t,
            "episode / raw mj_step: {:.3} (1 thread), {:.3} ({threads} threads)   target >= 0.90",
            self.episode_over_raw_1, self.episode_over_raw_all
        );
        let _ = writeln!(
            t,
            "scaling {threads} threads / 1 thread: episodes {:.2}x, candidates {:.2}x   target >= \
             1.8x on 2 cores",
            self.episode_scaling, self.candidate_scaling
        );
        let f = &self.footprint;
        let _ = writeln!(
            t,
            "mjData used by one episode: stack {} of {} mjtNums, constraint rows {} of {}, \
             contacts {} of {}",
            f.maxuse_stack, f.nstack, f.maxuse_efc, f.njmax, f.maxuse_con, f.nconmax
        );
        t
    }
}

/// Split `n` items into `k` contiguous chunk sizes.
fn chunks(n: usize, k: usize) -> Vec<usize> {
    (0..k).map(|i| n / k + usize::from(i < n % k)).collect()
}

fn timed<F: FnOnce() -> Result<(), BenchError>>(f: F) -> Result<f64, BenchError> {
    let t = Instant::now();
    f()?;
    Ok(t.elapsed().as_secs_f64())
}

/// Replay `controls` `n` times on a fresh `mjData` of `built`, each time from `pose` (the hips'
/// and knees' angles): `mj_step` alone, with no controller and no audit.
fn replay(
    built: &BuiltModel,
    pose: &[f64; 4],
    controls: &[[f64; 2]],
    n: usize,
) -> Result<(), BenchError> {
    let mut d = Data::new(&built.model)?;
    let joints = [
        names::HIPS[0],
        names::KNEES[0],
        names::HIPS[1],
        names::KNEES[1],
    ];
    let qadr: Vec<usize> = joints
        .iter()
        .map(|j| {
            built
                .model
                .id(ObjType::Joint, j)
                .map(|id| built.model.joint_qpos_adr(id))
        })
        .collect::<Result<_, _>>()?;
    for _ in 0..n {
        d.reset();
        for (k, &a) in qadr.iter().enumerate() {
            d.qpos_mut()[a] = pose[k];
        }
        for c in controls {
            for (s, &u) in c.iter().enumerate() {
                d.ctrl_mut()[built.ids.motors[s]] = u;
            }
            d.step_unchecked()?;
        }
    }
    Ok(())
}

/// `n` runs of some work, checked to take `steps` steps each time.
type Chunk<'a> = dyn Fn(usize) -> Result<(), BenchError> + Sync + 'a;

/// Take all measurements for one design.
pub fn measure(
    name: &str,
    design: &ResolvedDesign,
    episodes: usize,
    physics: Physics,
    pool: &rayon::ThreadPool,
) -> Result<Report, BenchError> {
    let (episode, _) = Episode::with_variation(name, design, &physics.variation())?;
    // Record the controls of one episode; the raw loop replays them.
    let mut trace = Vec::new();
    let result = episode.run(Some(&mut trace))?;
    let footprint = result.footprint;
    let steps = result.jump.steps;
    let controls: Vec<[f64; 2]> = trace.iter().map(|r| r.tau).collect();
    let pose = episode.setup.pose;

    let raw_chunk = |n: usize| replay(&episode.built, &pose, &controls, n);
    let episode_chunk = |n: usize| -> Result<(), BenchError> {
        let mut d = Data::new(&episode.built.model)?;
        for _ in 0..n {
            let r = episode.run_on(&mut d, None)?;
            if r.jump.steps != steps {
                return Err(BenchError::NotDeterministic {
                    what: "the episode",
                    first: steps,
                    again: format!("{} steps", r.jump.steps),
                });
            }
        }
        Ok(())
    };
    let scoring = Scoring::new(CostWeights::default(), physics);
    let candidate_chunk = |n: usize| -> Result<(), BenchError> {
        for _ in 0..n {
            let e = evaluate(name, design, &scoring, None);
            if e.jump.steps != steps {
                return Err(BenchError::NotDeterministic {
                    what: "the candidate evaluation",
                    first: steps,
                    again: format!("{} steps ({})", e.jump.steps, e.reason),
                });
            }
        }
        Ok(())
    };
    // Warm up caches and the allocator.
    raw_chunk(2)?;
    episode_chunk(2)?;
    let all = pool.current_num_threads();
    let candidates = (episodes / 2).max(1);
    let raw: (&str, &Chunk, usize) = ("raw mj_step (replayed controls)", &raw_chunk, episodes);
    let run: (&str, &Chunk, usize) = ("episode", &episode_chunk, episodes);
    let cand: (&str, &Chunk, usize) = (
        "candidate (MJCF+load+episode)",
        &candidate_chunk,
        candidates,
    );
    // The order the report's ratios below read them in.
    let plan = [
        (raw, 1),
        (run, 1),
        (raw, all),
        (run, all),
        (cand, 1),
        (cand, all),
    ];
    let mut ms = Vec::with_capacity(plan.len());
    for ((what, chunk, items), threads) in plan {
        let seconds = if threads == 1 {
            timed(|| chunk(items))?
        } else {
            let sizes = chunks(items, threads);
            timed(|| pool.install(|| sizes.par_iter().try_for_each(|&k| chunk(k))))?
        };
        ms.push(Measurement {
            what: what.to_string(),
            threads,
            items,
            seconds,
            steps_per_s: (items * steps) as f64 / seconds,
            items_per_s: items as f64 / seconds,
        });
    }
    let rate = |i: usize| ms[i].steps_per_s;
    Ok(Report {
        physics: physics.name(),
        steps_per_episode: steps,
        footprint,
        episode_over_raw_1: rate(1) / rate(0),
        episode_over_raw_all: rate(3) / rate(2),
        episode_scaling: rate(3) / rate(1),
        candidate_scaling: ms[5].items_per_s / ms[4].items_per_s,
        measurements: ms,
    })
}

/// Robustness samples per design in [`footprint_study`].
pub const FOOTPRINT_ROBUSTNESS_SAMPLES: u64 = 4;

/// One kind of simulation in a [`FootprintStudy`]: the most of its `mjData` any design used.
#[derive(Debug, Clone, Serialize)]
pub struct FootprintRow {
    /// The kind of simulation.
    pub what: &'static str,
    /// Simulations that ran to their end.
    pub simulations: usize,
    /// Simulations that stopped with an error (the design's own failure: an impossible start,
    /// a diverged step; a full stack or contact list would be counted here too).
    pub failed: usize,
    /// Failures that were MuJoCo running out of room (the stack, the contacts, the constraint
    /// rows): a size too small for the model. Must be 0.
    pub out_of_room: usize,
    /// The sizes (`nstack`, `njmax`, `nconmax`: the same for every design) and what the last
    /// simulation used.
    pub size: Footprint,
    /// The most any simulation used, per quantity (its `maxuse_*`; the sizes are not set).
    pub most: Footprint,
    /// The design that used the most stack.
    pub most_stack_design: String,
}

/// What the simulations of many designs used of their `mjData`, per kind of simulation: the
/// 1 ms episode (as `physics` drives it, and with the ideal source of the reference), the
/// quarter-step re-simulation, and [`FOOTPRINT_ROBUSTNESS_SAMPLES`] robustness samples per design
/// at the default uncertainties (the trajectory replays of `evaluate --trajectory` and the
/// published replays run the 1 ms episode).
#[derive(Debug, Clone, Serialize)]
pub struct FootprintStudy {
    /// Designs simulated.
    pub designs: usize,
    /// One row per kind of simulation.
    pub rows: Vec<FootprintRow>,
}

/// Run [`FootprintStudy`] over `designs` (name, resolved design) on `pool`.
pub fn footprint_study(
    designs: &[(String, ResolvedDesign)],
    physics: Physics,
    pool: &rayon::ThreadPool,
) -> FootprintStudy {
    use crate::robustness::Uncertainties;
    use crate::sim::{simulate, TIMESTEP_AUDIT_SUBSTEPS};
    let uncertainties = Uncertainties::default();
    let kinds: [&'static str; 4] = [
        "1 ms episode",
        "1 ms episode, ideal source (reference)",
        "quarter-step re-simulation",
        "robustness samples",
    ];
    // Per design and kind, the outcomes of its simulations (a failure: whether it was MuJoCo
    // running out of room).
    type Outcome = Result<Footprint, bool>;
    let per_design: Vec<[Vec<Outcome>; 4]> = pool.install(|| {
        designs
            .par_iter()
            .map(|(name, d)| {
                let run = |d: &ResolvedDesign, v: &ModelVariation| -> Outcome {
                    simulate(name, d, v, None)
                        .map(|r| r.footprint)
                        .map_err(|e| e.is_out_of_room())
                };
                let driven = physics.variation();
                let first = run(d, &driven);
                // In the reference physics, the reference's episode is that one.
                let reference = Physics::Reference.variation();
                let ideal = if driven == reference {
                    first
                } else {
                    run(d, &reference)
                };
                let fine = ModelVariation {
                    substeps: TIMESTEP_AUDIT_SUBSTEPS,
                    ..driven
                };
                let robust = (0..FOOTPRINT_ROBUSTNESS_SAMPLES)
                    .map(|k| {
                        let (p, v) = uncertainties.sample(1, k).apply(d);
                        run(&p, &physics.vary(v))
                    })
                    .collect();
                [vec![first], vec![ideal], vec![run(d, &fine)], robust]
            })
            .collect()
    });
    let rows = kinds
        .iter()
        .enumerate()
        .map(|(k, &what)| {
            let mut row = FootprintRow {
                what,
                simulations: 0,
                failed: 0,
                out_of_room: 0,
                size: Footprint::default(),
                most: Footprint::default(),
                most_stack_design: String::new(),
            };
            for ((name, _), outcomes) in designs.iter().zip(&per_design) {
                for o in &outcomes[k] {
                    match *o {
                        Ok(f) => {
                            row.simulations += 1;
                            if f.maxuse_stack > row.most.maxuse_stack {
                                row.most_stack_design = name.clone();
                            }
                            let m = &mut row.most;
                            m.maxuse_stack = m.maxuse_stack.max(f.maxuse_stack);
                            m.maxuse_efc = m.maxuse_efc.max(f.maxuse_efc);
                            m.maxuse_con = m.maxuse_con.max(f.maxuse_con);
                            row.size = f;
                        }
                        Err(out_of_room) => {
                            row.failed += 1;
                            row.out_of_room += usize::from(out_of_room);
                        }
                    }
                }
            }
            row
        })
        .collect();
    FootprintStudy {
        designs: designs.len(),
        rows,
    }
}

impl FootprintStudy {
    /// The study as a table.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut t = String::new();
        let _ = writeln!(t, "mjData use over {} designs", self.designs);
        let _ = writeln!(
            t,
            "{:<40} {:>6} {:>6} {:>6} {:>16} {:>10} {:>10}  most stack",
            "simulation", "ran", "failed", "room", "stack", "rows", "contacts"
        );
        for r in &self.rows {
            let (m, s) = (&r.most, &r.size);
            let _ = writeln!(
                t,
                "{:<40} {:>6} {:>6} {:>6} {:>16} {:>10} {:>10}  {}",
                r.what,
                r.simulations,
                r.failed,
                r.out_of_room,
                format!("{}/{}", m.maxuse_stack, s.nstack),
                format!("{}/{}", m.maxuse_efc, s.njmax),
                format!("{}/{}", m.maxuse_con, s.nconmax),
                r.most_stack_design
            );
        }
        t
    }
}
