//! Running a robustness study and writing its outputs: `robustness.csv` (every sample),
//! `summary.json` and `summary.md` (percentiles, physical share, sensitivity, paired
//! comparisons), `histograms` and `tornado` plots (SVG, PNG). Pictures are drawn from the
//! results, after the results are written.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::analysis::{paired, physical_distance, summarize, DesignSummary, Paired};
use std::sync::atomic::{AtomicBool, Ordering};

use super::{evaluate_perturbed, inputs, Perturbation, Uncertainties};
use crate::design::ResolvedDesign;
use crate::error::{ConfigError, OutputError};
use crate::fsutil::{csv_text, write_output};
use crate::plot::{Figure, Panel, Series, Style};
use crate::run::{RunError, RunLock};
use crate::sim::cost::{CostWeights, Energy};
use crate::sim::{Evaluation, Scoring};

/// What a study evaluates.
#[derive(Debug, Clone)]
pub struct Study {
    /// The designs, with their names.
    pub designs: Vec<(String, ResolvedDesign)>,
    /// The uncertainties sampled.
    pub uncertainties: Uncertainties,
    /// Number of samples per design.
    pub samples: usize,
    /// Seed of the perturbations.
    pub seed: u64,
    /// Cost weights (for the cost column).
    pub weights: CostWeights,
}

/// The most samples a study accepts (about an hour per design on two cores).
pub const MAX_SAMPLES: usize = 1_000_000;

/// The files a study writes (besides the run layer's `.lock`).
pub(crate) const FILES: &[&str] = &[
    "robustness.csv",
    "summary.md",
    "summary.json",
    "histograms.svg",
    "histograms.png",
    "tornado.svg",
    "tornado.png",
];

/// Check a number of samples per design: 1 to [`MAX_SAMPLES`].
pub fn check_samples(samples: usize) -> Result<(), ConfigError> {
    if (1..=MAX_SAMPLES).contains(&samples) {
        Ok(())
    } else {
        Err(ConfigError::new(
            "samples",
            "",
            format!("must be between 1 and {MAX_SAMPLES}, got {samples}"),
        ))
    }
}

/// Whether `dir` holds a whole study (its `summary.json`, written last).
pub(crate) fn holds_study(dir: &Path) -> bool {
    dir.join("summary.json").exists()
}

/// The directory of a new study, locked ([`crate::run::dir::claim`]): `out`, refused with
/// [`RunError::Taken`] if it holds a study, or the first free
/// `results/robustness-<first design>-<seed>`, `-2`, ….
pub(crate) fn claim_dir(out: Option<&Path>, study: &Study) -> Result<(PathBuf, RunLock), RunError> {
    let first = study.designs.first().map_or("design", |(n, _)| n.as_str());
    let name = format!("robustness-{first}-{}", study.seed);
    crate::run::dir::claim(out, &name, &holds_study, FILES)
}

/// One line per design for the terminal: physical share, percentiles of |X|, median energy.
pub fn summary_lines(summaries: &[DesignSummary]) -> String {
    let mut t = String::new();
    for s in summaries {
        let e = s.energy_j.map_or("no physical jump".to_string(), |e| {
            format!("E P50 {:.2} J", e.p50)
        });
        let _ = writeln!(
            t,
            "{}: physical in {:.1} % of {} samples, |X| P5 {:.3} P50 {:.3} P95 {:.3} m, {e}",
            s.name,
            100.0 * s.physical_share,
            s.samples,
            s.distance_m.p5,
            s.distance_m.p50,
            s.distance_m.p95
        );
    }
    t
}

/// The results of a study.
#[derive(Debug, Clone)]
pub struct StudyResult {
    /// The perturbations, sample by sample (the same for every design).
    pub perturbations: Vec<Perturbation>,
    /// Each design's unperturbed evaluation.
    pub unperturbed: Vec<Evaluation>,
    /// Each design's evaluations, sample by sample.
    pub evaluations: Vec<Vec<Evaluation>>,
    /// Each design's summary.
    pub summaries: Vec<DesignSummary>,
    /// Every design after the first against the first, sample by sample.
    pub paired: Vec<Paired>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct SummaryFile {
    pub seed: u64,
    pub samples: usize,
    /// The energy of the statistics (absent in studies made before it existed: mechanical).
    #[serde(default)]
    pub energy: Energy,
    pub uncertainties: Uncertainties,
    pub designs: Vec<DesignSummary>,
    pub paired: Vec<Paired>,
}

/// Evaluate every design on every sample in the current rayon pool (results in design and sample
/// order, whatever the thread count); `done` is called once per evaluation. Once `stop` is
/// raised the remaining samples are left out (rows `interrupted`, [`crate::batch::evaluate_all`]):
/// the caller discards such a study. A sample whose evaluation panics is an infeasible row naming
/// the design.
pub fn run(study: &Study, done: &(dyn Fn() + Sync), stop: &AtomicBool) -> StudyResult {
    let perts: Vec<Perturbation> = (0..study.samples as u64)
        .map(|k| study.uncertainties.sample(study.seed, k))
        .collect();
    let scoring = Scoring::strict(study.weights);
    let unperturbed: Vec<Evaluation> = study
        .designs
        .par_iter()
        .map(|(n, d)| crate::sim::evaluate(n, d, &scoring, None))
        .collect();
    let jobs: Vec<(usize, usize)> = (0..study.designs.len())
        .flat_map(|i| (0..perts.len()).map(move |k| (i, k)))
        .collect();
    let flat: Vec<Evaluation> = jobs
        .par_iter()
        .map(|&(i, k)| {
            let (n, d) = &study.designs[i];
            let e = if stop.load(Ordering::Relaxed) {
                Evaluation::failed(crate::batch::INTERRUPTED.to_string())
            } else {
                crate::batch::guarded(n, || evaluate_perturbed(n, d, &perts[k], &scoring))
            };
            done();
            e
        })
        .collect();
    let evaluations: Vec<Vec<Evaluation>> = flat
        .chunks(perts.len().max(1))
        .map(<[Evaluation]>::to_vec)
        .collect();
    let summaries: Vec<DesignSummary> = study
        .designs
        .iter()
        .zip(&unperturbed)
        .zip(&evaluations)
        .map(|(((n, _), u), e)| summarize(n, u, &perts, e, study.weights.energy))
        .collect();
    let paired = (1..study.designs.len())
        .map(|i| {
            paired(
                &study.designs[0].0,
                &evaluations[0],
                &study.designs[i].0,
                &evaluations[i],
            )
        })
        .collect();
    StudyResult {
        perturbations: perts,
        unperturbed,
        evaluations,
        summaries,
        paired,
    }
}

/// The columns of `robustness.csv`.
fn header() -> Vec<String> {
    let mut h: Vec<String> = ["design", "sample"].iter().map(|s| s.to_string()).collect();
    h.extend(inputs().iter().map(|s| s.to_string()));
    h.extend(Evaluation::csv_columns());
    h
}

/// How a study run by [`run_in`] ended.
#[derive(Debug)]
pub enum StudyEnd {
    /// Its outputs are in `dir`; each design's summary, in the study's order.
    Written {
        /// The study's directory.
        dir: PathBuf,
        /// Each design's summary.
        summaries: Vec<DesignSummary>,
    },
    /// The stop flag was raised: nothing was written to `dir`.
    Interrupted {
        /// The directory the study had claimed.
        dir: PathBuf,
    },
}

/// Why [`run_in`] could not run a study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The directory cannot be claimed.
    #[error(transparent)]
    Dir(#[from] RunError),
    /// The thread pool cannot be made.
    #[error(transparent)]
    Pool(#[from] crate::parallel::PoolError),
    /// An output cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Run `study` to its end as `fivebar robustness` does, for the command line and programs
/// alike: the directory `out` (or the first free default one) claimed and locked until the
/// study is written, the samples on a pool of `threads` threads with `progress` called after
/// each, and nothing written if `stop` is raised.
pub fn run_in(
    out: Option<&Path>,
    study: &Study,
    threads: Option<usize>,
    progress: &(dyn Fn() + Sync),
    stop: &AtomicBool,
) -> Result<StudyEnd, StudyError> {
    let pool = crate::parallel::thread_pool(threads)?;
    // The lock is held until the study is written.
    let (dir, _lock) = claim_dir(out, study)?;
    let result = pool.install(|| run(study, progress, stop));
    if stop.load(Ordering::SeqCst) {
        return Ok(StudyEnd::Interrupted { dir });
    }
    write(&dir, study, &result)?;
    Ok(StudyEnd::Written {
        dir,
        summaries: result.summaries,
    })
}

/// Write every output of `result` into `dir`.
pub(crate) fn write(dir: &Path, study: &Study, result: &StudyResult) -> Result<(), OutputError> {
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        write_output(&p, text)
    };
    let rows = study.designs.iter().enumerate().flat_map(|(i, (name, _))| {
        result.evaluations[i]
            .iter()
            .zip(&result.perturbations)
            .enumerate()
            .map(move |(k, (e, p))| {
                let mut r = vec![name.clone(), k.to_string()];
                r.extend(p.inputs().iter().map(|v| v.to_string()));
                r.extend(e.csv_fields());
                r
            })
    });
    w(
        "robustness.csv",
        &csv_text(std::iter::once(header()).chain(rows)),
    )?;
    let summary = SummaryFile {
        seed: study.seed,
        samples: study.samples,
        energy: study.weights.energy,
        uncertainties: study.uncertainties.clone(),
        designs: result.summaries.clone(),
        paired: result.paired.clone(),
    };
    w("summary.md", &summary_md(&summary))?;
    plots(dir, study, result)?;
    // Written last: a directory with `summary.json` holds a whole study (`--out` refuses it, a
    // sweep counts the task done).
    w(
        "summary.json",
        &(serde_json::to_string_pretty(&summary)
            .map_err(|e| OutputError::Model(format!("cannot serialise summary.json: {e}")))?
            + "\n"),
    )?;
    Ok(())
}

/// `summary.md`: one table over the designs, the paired comparisons, the sensitivity ranking.
pub(crate) fn summary_md(s: &SummaryFile) -> String {
    let mut t = format!(
        "# Robustness: {} samples per design (seed {})\n\n\
         Distances are |X| of the physical jumps (strict physics), a sample without one counting \
         0 m; energies ({}) are over the physical jumps. The designs share their perturbations \
         (common random numbers).\n\n",
        s.samples,
        s.seed,
        s.energy.name()
    );
    // `|` inside a cell is escaped, or it would end the cell.
    t.push_str("| design | unperturbed \\|X\\| (m) | physical | \\|X\\| P5 | P50 | P95 (m) | E P5 | P50 | P95 (J) |\n");
    t.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for d in &s.designs {
        let u = if d.unperturbed.feasible {
            format!("{:.3}", d.unperturbed.jump.distance_m.abs())
        } else {
            "– (not physical)".to_string()
        };
        let e = d.energy_j.map_or("– | – | –".to_string(), |e| {
            format!("{:.2} | {:.2} | {:.2}", e.p5, e.p50, e.p95)
        });
        let _ = writeln!(
            t,
            "| {} | {u} | {:.1} % | {:.3} | {:.3} | {:.3} | {e} |",
            d.name,
            100.0 * d.physical_share,
            d.distance_m.p5,
            d.distance_m.p50,
            d.distance_m.p95
        );
    }
    if !s.paired.is_empty() {
        t.push_str("\n## Paired against the first design\n\n| design | against | jumps farther in | median \\|X\\| difference (m) |\n|---|---|---|---|\n");
        for p in &s.paired {
            let _ = writeln!(
                t,
                "| {} | {} | {:.1} % of the samples | {:+.3} |",
                p.name,
                p.against,
                100.0 * p.farther_share,
                p.median_distance_difference_m
            );
        }
    }
    t.push_str("\n## Sensitivity of |X| (standardized regression coefficients)\n\n");
    for d in &s.designs {
        let _ = writeln!(t, "**{}** (R² {:.2}):", d.name, d.r2);
        for x in d.sensitivity.iter().take(6) {
            let _ = writeln!(t, "- {}: {:+.3}", x.input, x.src);
        }
        t.push('\n');
    }
    t
}

/// A histogram of `v` over `bins` equal bins from `lo` to `hi`, as the outline of its bars.
fn histogram(v: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<(f64, f64)> {
    let w = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for &x in v {
        if w > 0.0 && x.is_finite() {
            let b = (((x - lo) / w) as usize).min(bins - 1);
            counts[b] += 1;
        }
    }
    let mut pts = vec![(lo, 0.0)];
    for (b, &c) in counts.iter().enumerate() {
        let a = lo + b as f64 * w;
        pts.push((a, c as f64));
        pts.push((a + w, c as f64));
    }
    pts.push((hi, 0.0));
    pts
}

fn plots(dir: &Path, study: &Study, result: &StudyResult) -> Result<(), OutputError> {
    let (histograms, tornado) = figures(study, result);
    crate::plot::write_svg_and_png(&histograms, &dir.join("histograms"))
        .map_err(OutputError::plot("the histograms"))?;
    if let Some(fig) = tornado {
        crate::plot::write_svg_and_png(&fig, &dir.join("tornado"))
            .map_err(OutputError::plot("the tornado plot"))?;
    }
    Ok(())
}

/// The figures of a study: the histograms of |X| and of the energy per design, and the tornado
/// chart of each design's sensitivity (none when no design has one).
pub fn figures(study: &Study, result: &StudyResult) -> (Figure, Option<Figure>) {
    let names: Vec<&str> = study.designs.iter().map(|(n, _)| n.as_str()).collect();
    let dist: Vec<Vec<f64>> = result
        .evaluations
        .iter()
        .map(|e| e.iter().map(physical_distance).collect())
        .collect();
    let energy: Vec<Vec<f64>> = result
        .evaluations
        .iter()
        .map(|e| {
            e.iter()
                .filter(|e| e.feasible)
                .map(|e| study.weights.energy.of(&e.jump))
                .collect()
        })
        .collect();
    let span = |vs: &[Vec<f64>]| {
        let all = vs.iter().flatten().copied().filter(|v| v.is_finite());
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (0.0, 1.0)
        }
    };
    let (dl, dh) = span(&dist);
    let (el, eh) = span(&energy);
    let mut dp = Panel::new(
        "|X| of the physical jumps (0 m: no physical jump)",
        "|X| (m)",
        "samples",
    );
    let mut ep = Panel::new("energy of the physical jumps", "E (J)", "samples");
    for (i, n) in names.iter().enumerate() {
        dp = dp.with(Series::new(
            *n,
            Style::Line,
            histogram(&dist[i], dl, dh, 40),
        ));
        ep = ep.with(Series::new(
            *n,
            Style::Line,
            histogram(&energy[i], el, eh, 40),
        ));
    }
    let histograms = Figure::new(
        format!("robustness, {} samples per design", study.samples),
        1,
        vec![dp, ep],
    );
    // Tornado: the eight largest standardized regression coefficients of each design, one bar
    // each, largest at the top, named on the axis.
    let panels: Vec<Panel> = result
        .summaries
        .iter()
        .map(|s| {
            let top: Vec<_> = s.sensitivity.iter().take(8).collect();
            let row = |k: usize| (top.len() - k) as f64;
            let names = top
                .iter()
                .enumerate()
                .map(|(k, x)| (row(k), x.input.clone()))
                .collect();
            top.iter().enumerate().fold(
                Panel::new(
                    format!("{} (R² {:.2})", s.name, s.r2),
                    "standardized regression coefficient of |X|",
                    "inputs, largest at the top",
                )
                .with_y_names(names),
                |p, (k, x)| {
                    p.with(Series::new(
                        "",
                        Style::Highlight,
                        vec![(0.0, row(k)), (x.src, row(k))],
                    ))
                },
            )
        })
        .collect();
    let tornado =
        (!panels.is_empty()).then(|| Figure::new("sensitivity of the jump distance", 1, panels));
    (histograms, tornado)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_counts_every_value_once() {
        let h = histogram(&[0.0, 0.5, 0.99, 1.0, 2.0], 0.0, 2.0, 2);
        // Bins [0, 1) and [1, 2]: 3 and 2.
        assert_eq!(
            h,
            vec![
                (0.0, 0.0),
                (0.0, 3.0),
                (1.0, 3.0),
                (1.0, 2.0),
                (2.0, 2.0),
                (2.0, 0.0)
            ]
        );
    }
}
