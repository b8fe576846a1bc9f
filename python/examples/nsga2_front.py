#!/usr/bin/env python3
"""pymoo's NSGA-II on fivebar's co-design problem, in-process, and a picture of what it finds.

usage: python python/examples/nsga2_front.py [--case C] [--evals 8000] [--pop 100] [--seed 1]
                                             [--out results/nsga2-py] [--compare FRONT.csv] [--no-plot]

Needs `pip install ./python pymoo` (and matplotlib for the figure). Runs NSGA-II on
`fivebar.pymoo.CodesignProblem`, prints the wall time and the share of it spent inside
`fivebar.batch`, writes the final front (front.csv: the decoded designs' figures by increasing
distance), compares its hypervolume with `fivebar front`'s for the same budget (run here with
`fivebar.front`, or a front.csv given with --compare) and, with matplotlib, draws front.png (both
fronts) and jump.png (the farthest front design's COM
path and its feet, from `fivebar.evaluate(..., trajectory=True)`).
"""

import argparse
import csv
import time
from pathlib import Path

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize

import fivebar
from fivebar.pymoo import CodesignProblem

ap = argparse.ArgumentParser()
ap.add_argument("--case", default="C")
ap.add_argument("--evals", type=int, default=8000)
ap.add_argument("--pop", type=int, default=100)
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--out", default="results/nsga2-py")
ap.add_argument("--compare", help="a `fivebar front` run's front.csv to draw beside")
ap.add_argument("--no-plot", action="store_true")
a = ap.parse_args()
out = Path(a.out)
out.mkdir(parents=True, exist_ok=True)

problem = CodesignProblem(a.case)
t0 = time.perf_counter()
res = minimize(problem, NSGA2(pop_size=a.pop), ("n_eval", a.evals), seed=a.seed, verbose=False)
wall = time.perf_counter() - t0
share = problem.batch_seconds / wall
print(f"NSGA-II, case {a.case}, {problem.evaluations} evaluations: {wall:.1f} s wall, "
      f"{problem.batch_seconds:.1f} s inside fivebar.batch ({100 * share:.1f} %)")

X = np.atleast_2d(res.X)
cols = fivebar.batch(X, case=a.case, as_frame=False)
order = np.argsort(np.abs(cols["distance_m"]))
with open(out / "front.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["distance_m", "energy_j", "cost", *fivebar.space(a.case)])
    for k in order:
        w.writerow([cols["distance_m"][k], cols["energy_j"][k], cols["cost"][k], *X[k]])
print(f"{len(order)} front points in {out / 'front.csv'}; the farthest: "
      f"{abs(cols['distance_m'][order[-1]]):.3f} m on {cols['energy_j'][order[-1]]:.2f} J")


def hypervolume(points, e_max=60.0):
    """Area dominated by the (|X|, E) points with |X| > 0 and E < e_max (larger is better), the
    measure `fivebar front` reports."""
    pts = sorted((d, e) for d, e in points if d > 0 and e < e_max)
    hv, best_e = 0.0, e_max
    for d, e in reversed(pts):  # by decreasing distance
        if e < best_e:
            hv += d * (best_e - e)
            best_e = e
    return hv


ours = list(zip(np.abs(cols["distance_m"]), cols["energy_j"]))
if a.compare:
    compare = Path(a.compare)
else:
    # The same budget through `fivebar front`, in this process.
    run = fivebar.front(out / "fivebar-front", case=a.case, seed=a.seed, max_evaluations=a.evals, quiet=True)
    compare = run.dir / "front.csv"
with open(compare) as f:
    theirs_rows = list(csv.DictReader(f))
theirs = [(abs(float(r["distance_m"])), float(r["energy_j"])) for r in theirs_rows]
print(f"hypervolume (|X| > 0, E < 60 J): NSGA-II {hypervolume(ours):.2f} m·J, "
      f"fivebar front {hypervolume(theirs):.2f} m·J ({compare})")

if not a.no_plot:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(np.abs(cols["distance_m"][order]), cols["energy_j"][order], "o-", label="NSGA-II (pymoo)")
    ax.plot([d for d, _ in sorted(theirs)], [e for _, e in sorted(theirs)], "s-", label="fivebar front")
    ax.set_xlabel("|X| (m)")
    ax.set_ylabel("E (J)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "front.png", dpi=120)

    # One jump: the farthest front design, decoded as the search decoded it.
    far = X[order[-1]]
    design = fivebar.decode(far, case=a.case)
    row = fivebar.batch(far[None, :], case=a.case, as_frame=False)
    jump = fivebar.evaluate(design, trajectory=True)
    assert jump["cost"] == row["cost"][0], (jump["cost"], row["cost"][0])
    t = jump["trajectory"]
    # Row 1 is the first iteration, which reads no kinematics yet (all zeros): leave it out.
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(t["com_x_m"][1:], t["com_z_m"][1:], label="centre of mass")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{abs(jump['distance_m']):.3f} m on {jump['energy_j']:.2f} J")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "jump.png", dpi=120)
    print(f"figures: {out / 'front.png'}, {out / 'jump.png'}")
