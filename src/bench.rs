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
use crate::sim::cost::CostWeights;
use crate::sim::episode::Episode;
use crate::sim::model::ModelVariation;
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
    /// Wall time [s].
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
    /// The `mjData` stack: its size and the most of it one episode used.
    pub stack: Stack,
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

/// The size of an `mjData` stack and its use, in mjtNums (8 bytes each).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Stack {
    /// The stack's size (`nstack`).
    pub nstack: usize,
    /// The most of it one episode used (`maxuse_stack`).
    pub maxuse_stack: usize,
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
        let _ = writeln!(
            t,
            "mjData stack: {} of {} mjtNums used by one episode ({:.2} %)",
            self.stack.maxuse_stack,
            self.stack.nstack,
            100.0 * self.stack.maxuse_stack as f64 / self.stack.nstack.max(1) as f64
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

/// Take all measurements for one design.
pub fn measure(
    name: &str,
    design: &ResolvedDesign,
    episodes: usize,
    physics: Physics,
    pool: &rayon::ThreadPool,
) -> Result<Report, BenchError> {
    let (episode, _) =
        Episode::with_variation(name, design, &ModelVariation::driven(physics.drive()))?;
    // Record the controls of one episode; the raw loop replays them.
    let mut trace = Vec::new();
    let mut first = Data::new(&episode.built.model)?;
    let result = episode.run_on(&mut first, Some(&mut trace))?;
    let stack = Stack {
        nstack: episode.built.model.nstack(),
        maxuse_stack: first.maxuse_stack(),
    };
    drop(first);
    let steps = result.jump.steps;
    let controls: Vec<[f64; 2]> = trace.iter().map(|r| r.tau).collect();
    let pose = episode.setup.pose;
    let built = &episode.built;
    let ids = built.ids;

    let raw_chunk = |n: usize| -> Result<(), BenchError> {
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
            for c in &controls {
                for (s, &u) in c.iter().enumerate() {
                    d.ctrl_mut()[ids.motors[s]] = u;
                }
                d.step_unchecked()?;
            }
        }
        Ok(())
    };
    let episode_chunk = |n: usize| -> Result<(), BenchError> {
        let mut d = Data::new(&built.model)?;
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
    let all = pool.current_num_threads();
    let parallel = |f: &(dyn Fn(usize) -> Result<(), BenchError> + Sync),
                    n: usize|
     -> Result<f64, BenchError> {
        let sizes = chunks(n, all);
        timed(|| pool.install(|| sizes.par_iter().try_for_each(|&k| f(k))))
    };
    // Warm up caches and the allocator.
    raw_chunk(2)?;
    episode_chunk(2)?;
    let candidates = (episodes / 2).max(1);
    let mut ms = Vec::new();
    let mut push = |what: &str, threads: usize, items: usize, secs: f64, per_item_steps: usize| {
        ms.push(Measurement {
            what: what.to_string(),
            threads,
            items,
            seconds: secs,
            steps_per_s: (items * per_item_steps) as f64 / secs,
            items_per_s: items as f64 / secs,
        });
    };
    push(
        "raw mj_step (replayed controls)",
        1,
        episodes,
        timed(|| raw_chunk(episodes))?,
        steps,
    );
    push(
        "episode",
        1,
        episodes,
        timed(|| episode_chunk(episodes))?,
        steps,
    );
    push(
        "raw mj_step (replayed controls)",
        all,
        episodes,
        parallel(&raw_chunk, episodes)?,
        steps,
    );
    push(
        "episode",
        all,
        episodes,
        parallel(&episode_chunk, episodes)?,
        steps,
    );
    push(
        "candidate (MJCF+load+episode)",
        1,
        candidates,
        timed(|| candidate_chunk(candidates))?,
        steps,
    );
    push(
        "candidate (MJCF+load+episode)",
        all,
        candidates,
        parallel(&candidate_chunk, candidates)?,
        steps,
    );
    let rate = |i: usize| ms[i].steps_per_s;
    Ok(Report {
        physics: physics.name(),
        steps_per_episode: steps,
        stack,
        episode_over_raw_1: rate(1) / rate(0),
        episode_over_raw_all: rate(3) / rate(2),
        episode_scaling: rate(3) / rate(1),
        candidate_scaling: ms[5].items_per_s / ms[4].items_per_s,
        measurements: ms,
    })
}
