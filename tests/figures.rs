//! Every kind of figure the program draws, rendered from real results, keeps its series inside
//! its panels: no pixel of a series colour lies outside the panels' plotting areas. The areas
//! are the figure's layout ([`fivebar::plot::layout`]), not something read from the picture.
//!
//! A pixel belongs to a series colour when it is a blend of one of the palette's colours with
//! the white background (anti-aliased edges included); text, axes and grid lines are grey and
//! never count.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fivebar::actuators::{ActuatorTable, BuildConfig, Selection, Variant};
use fivebar::codesign::space::Case;
use fivebar::plot::{layout, render_png, series_color, Figure, PlotArea};
use fivebar::sim::cost::CostWeights;
use fivebar::sim::motor::DcMotor;
use fivebar::sim::Scoring;

use common::{fivebar, succeeded};

/// A pixel at least this far from grey (largest minus smallest channel) is coloured.
const MIN_CHROMA: i32 = 24;
/// How far (RGB distance) a coloured pixel may be from its best blend of a palette colour with
/// white before it is taken for something else.
const MAX_BLEND_ERROR: f64 = 40.0;

/// The palette colour (`series_color(i)`, i < 9) that `p` is a blend of with white, if any.
fn series_of(p: [u8; 3]) -> Option<usize> {
    let [r, g, b] = p.map(i32::from);
    if r.max(g).max(b) - r.min(g).min(b) < MIN_CHROMA {
        return None;
    }
    let mut best = (f64::INFINITY, 0);
    for i in 0..9 {
        let c = series_color(i).map(f64::from);
        // p = a·c + (1 − a)·255, least squares in a, clamped to a blend.
        let d: [f64; 3] = std::array::from_fn(|k| c[k] - 255.0);
        let q: [f64; 3] = std::array::from_fn(|k| f64::from(p[k]) - 255.0);
        let dd: f64 = d.iter().map(|v| v * v).sum();
        let a = (d.iter().zip(&q).map(|(x, y)| x * y).sum::<f64>() / dd).clamp(0.0, 1.0);
        let err = d
            .iter()
            .zip(&q)
            .map(|(x, y)| (a * x - y).powi(2))
            .sum::<f64>()
            .sqrt();
        if err < best.0 {
            best = (err, i);
        }
    }
    (best.0 <= MAX_BLEND_ERROR).then_some(best.1)
}

/// What a figure's PNG shows: per palette colour, the pixels of that colour outside every
/// plotting area; and per panel, the series-coloured pixels inside it.
#[derive(Debug)]
struct Census {
    outside: BTreeMap<usize, usize>,
    inside: Vec<usize>,
}

impl Census {
    fn of(fig: &Figure) -> Census {
        let areas: Vec<PlotArea> = layout(fig).unwrap();
        assert_eq!(areas.len(), fig.panels.len());
        let png = render_png(fig).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), fig.size_px());
        let mut census = Census {
            outside: BTreeMap::new(),
            inside: vec![0; areas.len()],
        };
        for (x, y, p) in img.enumerate_pixels() {
            let Some(s) = series_of(p.0) else { continue };
            match areas.iter().position(|a| a.contains(x, y)) {
                Some(k) => census.inside[k] += 1,
                None => *census.outside.entry(s).or_default() += 1,
            }
        }
        census
    }

    fn outside_total(&self) -> usize {
        self.outside.values().sum()
    }
}

/// Check every figure of one kind: each panel with data shows series colours, and none shows
/// outside the plotting areas. Returns the pixels outside, for the failure message.
fn check(kind: &str, figs: &[Figure], failures: &mut Vec<String>) {
    assert!(!figs.is_empty(), "{kind}: no figure");
    let mut outside = 0;
    let mut per_colour = BTreeMap::<usize, usize>::new();
    for fig in figs {
        let c = Census::of(fig);
        for (k, panel) in fig.panels.iter().enumerate() {
            let has_points = panel.series.iter().any(|s| !s.points.is_empty());
            if has_points {
                assert!(c.inside[k] > 0, "{kind}: panel {k} shows no series");
            }
        }
        outside += c.outside_total();
        for (s, n) in &c.outside {
            *per_colour.entry(*s).or_default() += n;
        }
    }
    eprintln!("{kind}: {outside} series pixels outside the plotting areas {per_colour:?}");
    if outside > 0 {
        failures.push(format!(
            "{kind}: {outside} pixels outside (by series colour index: {per_colour:?})"
        ));
    }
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
    let result = run(&study, &|| {});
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
    run(
        dir,
        &[
            "optimize",
            "--case",
            "B",
            "--seed",
            "3",
            "--max-evals",
            "800",
        ],
        &opt,
    );
    run(
        dir,
        &[
            "front",
            "--max-evals",
            "120",
            "--popsize",
            "10",
            "--seed",
            "1",
        ],
        &front,
    );
    run(dir, &["actuators"], &act);

    let mut failures = Vec::new();
    check("trajectory", &[trajectory_figure(&table)], &mut failures);
    let convergence =
        fivebar::optimize::outputs::convergence_figure(Case::B, 3, &opt.join("generations.csv"))
            .unwrap();
    check("convergence", &[convergence], &mut failures);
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
