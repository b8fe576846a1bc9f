//! Every kind of figure the program draws keeps each series inside its own panel: no pixel of
//! a series colour lies outside the plotting areas, or inside the plotting area of a panel that
//! has no series of that colour. The areas are the figure's layout ([`fivebar::plot::layout`]),
//! not something read from the picture. The figures are drawn from the results of short runs,
//! and the convergence plot also from a long run's kind of history (2000 generations whose
//! medians jump by decades), which a short run does not make.
//!
//! A pixel has a series colour when it is a blend of one of the palette's colours with the
//! white background (anti-aliased edges included); text, axes and grid lines are grey and never
//! count.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fivebar::actuators::{ActuatorTable, BuildConfig, Selection, Variant};
use fivebar::codesign::variables::Case;
use fivebar::plot::{layout, render_png, series_color, Figure, PlotArea};
use fivebar::sim::cost::CostWeights;
use fivebar::sim::dc_motor::DcMotor;
use fivebar::sim::Scoring;

use common::{fivebar, succeeded};

/// A pixel at least this far from grey (largest minus smallest channel) is coloured.
const MIN_CHROMA: i32 = 24;
/// How far (RGB distance) a pixel may be from a blend of palette colours with white and still
/// be that blend (rounding of anti-aliased edges).
const MAX_BLEND_ERROR: f64 = 10.0;

/// `c` − white, for blends written as white + Σ a_i (c_i − white).
fn from_white(c: [u8; 3]) -> [f64; 3] {
    c.map(|v| f64::from(v) - 255.0)
}

/// The distance from `p` to the nearest blend of white with some of the palette colours
/// `colours` (up to three of them, which is enough in RGB: any blend of white and more colours
/// is also one of white and three of them), each with a weight of at least 0, the weights
/// adding up to at most 1. Anti-aliased edges where series cross are such blends.
fn blend_error(p: [u8; 3], colours: &[usize]) -> f64 {
    let q = from_white(p);
    let ds: Vec<[f64; 3]> = colours
        .iter()
        .map(|&i| from_white(series_color(i)))
        .collect();
    let n = ds.len();
    let mut best = f64::INFINITY;
    let mut subsets: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    for i in 0..n {
        for j in i + 1..n {
            subsets.push(vec![i, j]);
            subsets.extend((j + 1..n).map(|k| vec![i, j, k]));
        }
    }
    for subset in subsets {
        let d: Vec<[f64; 3]> = subset.iter().map(|&i| ds[i]).collect();
        let Some(mut w) = least_squares(&d, &q) else {
            continue;
        };
        // Slightly out of the blend region is rounding; further out is another colour.
        let sum: f64 = w.iter().sum();
        if w.iter().any(|&a| a < -0.02) || sum > 1.02 {
            if d.len() > 1 {
                continue;
            }
            w[0] = w[0].clamp(0.0, 1.0);
        }
        let err: f64 = (0..3)
            .map(|k| (q[k] - d.iter().zip(&w).map(|(c, a)| a * c[k]).sum::<f64>()).powi(2))
            .sum::<f64>()
            .sqrt();
        best = best.min(err);
    }
    best
}

/// The weights `w` minimising |q − Σ w_i d_i| (normal equations, Gaussian elimination), or
/// `None` when the colours `d` are (nearly) dependent.
fn least_squares(d: &[[f64; 3]], q: &[f64; 3]) -> Option<Vec<f64>> {
    let n = d.len();
    let dot = |a: &[f64; 3], b: &[f64; 3]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut m: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row: Vec<f64> = (0..n).map(|j| dot(&d[i], &d[j])).collect();
            row.push(dot(&d[i], q));
            row
        })
        .collect();
    for col in 0..n {
        let pivot = (col..n).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[pivot][col].abs() < 1e-6 * dot(&d[col], &d[col]) {
            return None;
        }
        m.swap(col, pivot);
        let pivot_row = m[col].clone();
        for (r, row) in m.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (x, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                    *x -= f * p;
                }
            }
        }
    }
    Some((0..n).map(|i| m[i][n] / m[i][i]).collect())
}

/// The palette colour (`series_color(i)`, i < 9) that `p` is a blend of with white, if any.
fn series_of(p: [u8; 3]) -> Option<usize> {
    let [r, g, b] = p.map(i32::from);
    if r.max(g).max(b) - r.min(g).min(b) < MIN_CHROMA {
        return None;
    }
    (0..9)
        .map(|i| (blend_error(p, &[i]), i))
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .filter(|(err, _)| *err <= MAX_BLEND_ERROR)
        .map(|(_, i)| i)
}

/// What a figure's PNG shows: per palette colour, the pixels of that colour out of place
/// (outside every plotting area, or in the area of a panel whose own colours cannot make them:
/// where two of its series cross, their edges blend into other shades); and per panel, the
/// series-coloured pixels in place inside it.
#[derive(Debug)]
struct Census {
    misplaced: BTreeMap<usize, usize>,
    /// The first few misplaced pixels, (column, row).
    examples: Vec<(u32, u32)>,
    inside: Vec<usize>,
}

impl Census {
    fn of(fig: &Figure) -> Census {
        let areas: Vec<PlotArea> = layout(fig).unwrap();
        assert_eq!(areas.len(), fig.panels.len());
        // The colours each panel draws in: one per series, by index (legend samples too).
        let colours: Vec<Vec<usize>> = fig
            .panels
            .iter()
            .map(|p| (0..p.series.len()).map(|i| i % 9).collect())
            .collect();
        let png = render_png(fig).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), fig.size_px());
        let mut census = Census {
            misplaced: BTreeMap::new(),
            examples: Vec::new(),
            inside: vec![0; areas.len()],
        };
        for (x, y, p) in img.enumerate_pixels() {
            let Some(c) = series_of(p.0) else { continue };
            match areas.iter().position(|a| a.contains(x, y)) {
                Some(k) if blend_error(p.0, &colours[k]) <= MAX_BLEND_ERROR => {
                    census.inside[k] += 1
                }
                _ => {
                    *census.misplaced.entry(c).or_default() += 1;
                    if census.examples.len() < 5 {
                        census.examples.push((x, y));
                    }
                }
            }
        }
        census
    }
}

/// Check every figure of one kind: each panel with data shows series colours, and none is out
/// of place; a kind with pixels out of place is added to `failures`.
fn check(kind: &str, figs: &[Figure], failures: &mut Vec<String>) {
    assert!(!figs.is_empty(), "{kind}: no figure");
    let mut per_colour = BTreeMap::<usize, usize>::new();
    let mut examples = Vec::new();
    for (f, fig) in figs.iter().enumerate() {
        let c = Census::of(fig);
        for (k, panel) in fig.panels.iter().enumerate() {
            if panel.series.iter().any(|s| !s.points.is_empty()) {
                assert!(c.inside[k] > 0, "{kind}: panel {k} shows no series");
            }
        }
        for (colour, n) in c.misplaced {
            *per_colour.entry(colour).or_default() += n;
        }
        examples.extend(c.examples.into_iter().map(|p| (f, p)));
    }
    let total: usize = per_colour.values().sum();
    eprintln!("{kind}: {total} series pixels out of their panels, by colour index {per_colour:?}");
    if total > 0 {
        failures.push(format!(
            "{kind}: {total} series pixels out of their panels (by colour index: {per_colour:?}; \
             first ones, (figure, (column, row)): {examples:?})"
        ));
    }
}

/// A `generations.csv` like a long optimisation run's: 2000 generations of 20, the medians
/// jumping between a cost near the best and up to five decades above it from one generation to
/// the next (pseudo-random, fixed).
fn long_run_generations(path: &Path) {
    let mut text = String::from(
        "generation,run,popsize,evaluations,best_cost,median_cost,sigma,best_so_far_cost,\
         best_so_far_distance_m,best_so_far_energy_j,feasible,elapsed_s\n",
    );
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut so_far = 3.0_f64;
    for g in 1..=2000u32 {
        let decades = if uniform() < 0.1 { 5.0 } else { 1.0 };
        let median = -0.23 + 10f64.powf(decades * uniform() - 1.0);
        let best = -0.23 + 10f64.powf(2.0 * uniform() - 3.0) * so_far.max(1e-3);
        so_far = so_far.min(best);
        let (d, e) = (0.3 + 0.5 * so_far.max(0.0), 6.0 + 20.0 * so_far.max(0.0));
        text.push_str(&format!(
            "{g},0,20,{},{best},{median},NaN,{so_far},{d},{e},15,0.1\n",
            20 * g
        ));
    }
    std::fs::write(path, text).unwrap();
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Run `fivebar ARGS... --out DIR --quiet` in `cwd` (so that its caches stay in the temporary
/// directory), which must succeed.
fn run(cwd: &Path, args: &[&str], out: &Path) {
    let o = fivebar()
        .current_dir(cwd)
        .args(args)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap();
    succeeded(&o);
}

fn table(dir: &Path) -> ActuatorTable {
    ActuatorTable::load_or_build(&dir.join("cache"), Selection::Reference, Variant::Reference)
        .unwrap()
        .0
}

fn trajectory_figure(table: &ActuatorTable) -> Figure {
    let path = repo().join("models/designs/nominal.toml");
    let design = fivebar::design::load(&path, table).unwrap();
    let scoring = Scoring::strict(CostWeights::default());
    let mut trace = Vec::new();
    let eval = fivebar::sim::evaluate("nominal", &design, &scoring, Some(&mut trace));
    assert!(eval.jump.steps > 0, "{eval:?}");
    let motors = [DcMotor::of(&design.left), DcMotor::of(&design.right)];
    fivebar::sim::trajectory::figure(&trace, &motors, "nominal: one jump")
}

fn robustness_figures(table: &ActuatorTable) -> Vec<Figure> {
    use fivebar::robustness::outputs::{figures, run, Study};
    let designs = ["nominal", "published_C"].map(|n| {
        let path = repo().join(format!("models/designs/{n}.toml"));
        (n.to_string(), fivebar::design::load(&path, table).unwrap())
    });
    let study = Study {
        designs: designs.to_vec(),
        uncertainties: Default::default(),
        samples: 40,
        seed: 4,
        weights: CostWeights::default(),
    };
    let result = run(&study, &|| {}, &std::sync::atomic::AtomicBool::new(false));
    let (histograms, tornado) = figures(&study, &result);
    vec![histograms, tornado.expect("a tornado chart")]
}

fn front_figures(front: &Path, opt: &Path, table: &ActuatorTable) -> Vec<Figure> {
    use fivebar::front::config::FrontConfig;
    use fivebar::front::outputs::{front_figure, hypervolume_figure, Published, PUBLISHED};
    let cfg: FrontConfig = fivebar::run::config::read_config(front, "front").unwrap();
    let run = fivebar::front::report::read(front).unwrap();
    let hv = fivebar::codesign::objectives::hypervolume_points(&run.points, cfg.energy);
    let scoring = Scoring::strict(CostWeights::default());
    let published: Vec<Published> = PUBLISHED
        .iter()
        .map(|(name, text)| {
            let design = fivebar::design::Design::from_toml_str(text).unwrap();
            let eval = fivebar::sim::evaluate_design(name, &design, table, &scoring).eval;
            Published {
                name,
                eval,
                dominated_by: None,
            }
        })
        .collect();
    let fronts = [front, opt].map(|d| fivebar::front::report::read(d).unwrap());
    vec![
        front_figure(&cfg, &run.points, hv, &published),
        hypervolume_figure(&cfg, &front.join("generations.csv")).unwrap(),
        fivebar::front::report::figure(&fronts),
    ]
}

#[test]
fn every_series_stays_inside_its_panel_in_every_figure_kind() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let table = table(dir);
    let (opt, front, act) = (dir.join("opt"), dir.join("front"), dir.join("act"));
    let opt_args = [
        "optimize",
        "--case",
        "B",
        "--seed",
        "3",
        "--max-evals",
        "800",
    ];
    run(dir, &opt_args, &opt);
    let front_args = [
        "front",
        "--max-evals",
        "120",
        "--popsize",
        "10",
        "--seed",
        "1",
    ];
    run(dir, &front_args, &front);
    run(dir, &["actuators"], &act);

    let mut failures = Vec::new();
    check("trajectory", &[trajectory_figure(&table)], &mut failures);
    let long = dir.join("long-generations.csv");
    long_run_generations(&long);
    let convergence = [
        (Case::B, 3, opt.join("generations.csv")),
        (Case::C, 1, long),
    ]
    .map(|(case, seed, path)| {
        fivebar::optimize::outputs::convergence_figure(case, seed, &path).unwrap()
    });
    check("convergence", &convergence, &mut failures);
    let [front_fig, hypervolume, fronts] =
        <[Figure; 3]>::try_from(front_figures(&front, &opt, &table)).unwrap();
    check("front", &[front_fig], &mut failures);
    check("hypervolume", &[hypervolume], &mut failures);
    check("report fronts", &[fronts], &mut failures);
    let [histograms, tornado] = <[Figure; 2]>::try_from(robustness_figures(&table)).unwrap();
    check("histograms", &[histograms], &mut failures);
    check("tornado", &[tornado], &mut failures);
    let build = BuildConfig::all(Selection::Reference, Variant::Reference);
    let actuators: Vec<Figure> = fivebar::actuators::outputs::figures(&act, &build)
        .unwrap()
        .into_iter()
        .map(|(_, f)| f)
        .collect();
    check("actuators", &actuators, &mut failures);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
