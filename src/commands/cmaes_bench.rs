//! `fivebar cmaes-bench`: run the CMA-ES implementation on a standard test function for R seeds
//! and report the median number of evaluations to reach the target, the success count and the
//! median best value (for comparison with pycma's figures).

use anyhow::Context;

use fivebar::cmaes::bench::{BenchSettings, Outcome};
use fivebar::error::bad_input;

/// Arguments of `fivebar cmaes-bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Test function: sphere, ellipsoid (condition 1e6), rosenbrock or rastrigin.
    #[arg(long)]
    pub function: String,
    /// Dimension n.
    #[arg(long)]
    pub dim: usize,
    /// Number of runs; run k uses seed `seed + k`.
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Target cost: a run succeeds when it evaluates a cost ≤ target.
    #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
    pub target: f64,
    /// Initial mean x0 = V·1 [default: 3, rosenbrock 0.1].
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub x0: Option<f64>,
    /// Initial step size σ0 [default: 2, rosenbrock 0.5].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub sigma0: Option<f64>,
    /// Restart strategy: none, ipop or bipop [default: ipop for rastrigin, none otherwise].
    #[arg(long)]
    pub restarts: Option<String>,
    /// Maximal number of restarts (with ipop/bipop).
    #[arg(long, default_value_t = 9)]
    pub max_restarts: u32,
    /// Maximal number of evaluations per run, summed over restarts.
    #[arg(long, default_value_t = 300_000)]
    pub max_evals: u64,
    /// Population size λ [default: 4 + ⌊3 ln n⌋].
    #[arg(long)]
    pub popsize: Option<usize>,
    /// Step-size damping: tutorial (Hansen's eq. 55) or pycma (pycma 4.6's larger damping for
    /// large populations); they differ only for large λ, e.g. in IPOP restarts.
    #[arg(long, default_value = "tutorial")]
    pub damping: String,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

impl Args {
    fn settings(&self) -> BenchSettings {
        BenchSettings {
            function: self.function.clone(),
            dim: self.dim,
            runs: self.runs,
            target: self.target,
            x0: self.x0,
            sigma0: self.sigma0,
            restarts: self.restarts.clone(),
            max_restarts: self.max_restarts,
            max_evals: self.max_evals,
            popsize: self.popsize,
            damping: self.damping.clone(),
            seed: self.seed,
        }
    }
}

/// Run the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let bench = args
        .settings()
        .check()
        .map_err(|e| bad_input(e.render(&|k| format!("--{}", k.replace('_', "-")), " ")))?;
    let Outcome {
        results,
        bests,
        summary,
    } = fivebar::cmaes::bench::run(&bench).context("cmaes-bench")?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!(
            "{}",
            fivebar::cmaes::bench::text(&bench, &results, &bests, &summary)
        );
    }
    Ok(())
}
