#!/usr/bin/env python3
"""Emulate refinement schedules of explore-refine on a finished run's starts (docs/search.md,
"Orientation and front starts"). Indicative only: every evaluation is fivebar's (`fivebar.batch`,
strict physics, without the search's quarter-step confirmation), the scans are fivebar's (each
side's 6 motors x 211 ratios, the other coordinates held), but the local CMA-ES is pycma's
(lambda 16, sigma0 0.03, the actuators held), not fivebar's.

usage: bench/refine_emulation.py --starts optimize DIR [--explore N] | front DIR
                                 [--schedule in-turn|halving] [--take K] [--reflect]
                                 [--local EVALS] [--budget 40000]

  optimize DIR   the best sample of each of the first N instances (the explore instances; read
                 N from the run's summary.md) of an optimize run's samples.csv; the budget left
                 is 40000 minus their evaluations
  front DIR      the best distinct points of a front run's front.csv by weighted cost (another
                 motor pair, another ratio third or the other direction); 8000 spent
  --take K       how many starts (default 5); --reflect adds each start's reflection (the
                 actuators swapped, alpha0 negated) after it
  in-turn        each start refined to the end (cycles of both scans and a local CMA-ES while a
                 cycle gains more than 1 %), one after the other, as explore-refine does
  halving        one cycle for each start, then the best two continued to the end

Needs `pip install ./python cma`.
"""

import argparse
import csv
from pathlib import Path

import cma
import numpy as np

import fivebar

NAMES = fivebar.SPACE
ACTUATORS = [NAMES.index(n) for n in ("M_l", "M_r", "g_l", "g_r")]
FREE = [i for i in range(len(NAMES)) if i not in ACTUATORS]
RATIOS = np.arange(211) / 210  # the 0.1 grid of 4.0-25.0, normalised


def _value(design, name):
    legs, c, a = design["legs"], design["controller"], design["actuator"]
    if name in legs:
        return legs[name]
    if name in c:
        return c[name]
    return {"g_l": a["left"]["gear_ratio"], "g_r": a["right"]["gear_ratio"]}[name]


def _bounds():
    """Each continuous variable's bounds and the motors' order, read back through decode."""
    mid = np.full(len(NAMES), 0.5)
    lo, hi = {}, {}
    for i, n in enumerate(NAMES):
        if n in ("M_l", "M_r"):
            continue
        for v, d in ((0.0, lo), (1.0, hi)):
            x = mid.copy()
            x[i] = v
            d[n] = _value(fivebar.decode(list(x)), n)
    motors = []
    for k in range(6):
        x = mid.copy()
        x[NAMES.index("M_l")] = k / 5
        motors.append(fivebar.decode(list(x))["actuator"]["left"]["motor"])
    return lo, hi, motors


LO, HI, MOTORS = _bounds()


def encode(row, reflect=False):
    """The normalised point of a samples/front CSV row (physical values), or its reflection."""
    v = {n: float(row[n]) for n in NAMES if n not in ("M_l", "M_r")}
    ml, mr = row["motor_l"], row["motor_r"]
    if reflect:
        v["g_l"], v["g_r"], ml, mr, v["alpha0"] = v["g_r"], v["g_l"], mr, ml, -v["alpha0"]
    x = np.empty(len(NAMES))
    for i, n in enumerate(NAMES):
        if n in ("M_l", "M_r"):
            x[i] = MOTORS.index(ml if n == "M_l" else mr) / 5
        else:
            x[i] = (v[n] - LO[n]) / (HI[n] - LO[n])
    return x


class Budget:
    def __init__(self, left):
        self.left = left
        self.used = 0
        self.best = float("inf")

    def cost(self, X):
        out = fivebar.batch(np.atleast_2d(X), as_frame=False)
        self.used += len(out["cost"])
        f = np.where(out["feasible"], out["cost"], 1e6)
        k = int(np.argmin(f))
        if f[k] < self.best:
            self.best, self.best_x = float(f[k]), np.atleast_2d(X)[k].copy()
        return f


def scan_points(x, m_i, g_i, levels):
    P = np.tile(x, (6 * len(levels), 1))
    P[:, ACTUATORS[m_i]] = np.repeat(np.arange(6) / 5, len(levels))
    P[:, ACTUATORS[g_i]] = np.tile(levels, 6)
    return P


def scan(b, x, fx, m_i, g_i):
    """One side's scan: every motor at every ratio (`--scan full`), or (`coarse`) every motor at
    every fifth ratio, then every ratio within 0.4 of the three best of those, their motor held."""
    if not a.coarse:
        P = scan_points(x, m_i, g_i, RATIOS)
    else:
        C = scan_points(x, m_i, g_i, RATIOS[::5])
        f = b.cost(C)
        fine = []
        for k in np.argsort(f)[:3]:
            j = int(round(C[k, ACTUATORS[g_i]] * 210))
            for jj in range(max(0, j - 4), min(210, j + 4) + 1):
                if jj % 5:
                    q = C[k].copy()
                    q[ACTUATORS[g_i]] = RATIOS[jj]
                    fine.append(q)
        P = np.vstack([C, np.array(fine)]) if fine else C
        f = np.concatenate([f, b.cost(np.array(fine))]) if fine else f
        k = int(np.argmin(f))
        return (P[k].copy(), f[k]) if f[k] < fx else (x, fx)
    f = b.cost(P)
    k = int(np.argmin(f))
    return (P[k].copy(), f[k]) if f[k] < fx else (x, fx)


def cycle(b, x, fx, seed, local_evals):
    """Both scans, then the local CMA-ES; the incumbent and its cost after them."""
    for m_i, g_i in ((0, 2), (1, 3)):
        if b.used + 6 * len(RATIOS) > b.left:
            return x, fx
        x, fx = scan(b, x, fx, m_i, g_i)
    es = cma.CMAEvolutionStrategy(x[FREE], 0.03, {"popsize": 16, "seed": seed, "bounds": [0, 1],
                                                  "verbose": -9, "maxfevals": local_evals})
    while not es.stop() and b.used + 16 <= b.left:
        X = np.array(es.ask())
        full = np.tile(x, (len(X), 1))
        full[:, FREE] = X
        f = b.cost(full)
        es.tell(list(X), list(f))
        k = int(np.argmin(f))
        if f[k] < fx:
            x, fx = full[k].copy(), f[k]
    return x, fx


def to_end(b, x, fx, local_evals, first=1):
    c = first
    while b.used < b.left:
        start = fx
        x, fx = cycle(b, x, fx, c, local_evals)
        c += 1
        if start - fx <= 0.01 * abs(fx):
            break
    return x, fx


def starts(kind, run, take, reflect):
    run = Path(run)
    if kind == "optimize":
        rows = [r for r in csv.DictReader(open(run / "samples.csv")) if int(r["run"]) < a.explore]
        spent = len(rows)
        best = {}
        for r in rows:
            if r["feasible"] == "true" and (r["run"] not in best or float(r["cost"]) < float(best[r["run"]]["cost"])):
                best[r["run"]] = r
        chosen = sorted(best.values(), key=lambda r: float(r["cost"]))[:take]
    else:
        spent = 8000
        chosen, seen = [], set()
        for r in sorted(csv.DictReader(open(run / "front.csv")), key=lambda r: float(r["cost"])):
            key = (r["motor_l"], r["motor_r"], round(float(r["g_l"]) / 3), round(float(r["g_r"]) / 3),
                   float(r["distance_m"]) > 0)
            if key not in seen:
                seen.add(key)
                chosen.append(r)
        chosen = chosen[:take]
    out = []
    for r in chosen:
        out.append(("as found", encode(r), float(r["cost"])))
        if reflect:
            out.append(("reflected", encode(r, True), float(r["cost"])))
    return spent, out


ap = argparse.ArgumentParser()
ap.add_argument("--starts", nargs=2, metavar=("KIND", "DIR"), required=True)
ap.add_argument("--explore", type=int, default=5)
ap.add_argument("--schedule", choices=["in-turn", "halving"], default="in-turn")
ap.add_argument("--take", type=int, default=5)
ap.add_argument("--reflect", action="store_true")
ap.add_argument("--local", type=int, default=2000)
ap.add_argument("--budget", type=int, default=40000)
ap.add_argument("--front", help="a front run whose starts join the others (8000 more spent)")
ap.add_argument("--coarse", action="store_true", help="coarse-to-fine scans")
ap.add_argument("--continue", dest="keep", type=int, default=2, help="halving: how many continue")
a = ap.parse_args()

spent, todo = starts(a.starts[0], a.starts[1], a.take, a.reflect)
if a.front:
    more_spent, more = starts("front", a.front, a.take, a.reflect)
    spent += more_spent
    todo = sorted(todo + more, key=lambda t: t[2])
b = Budget(a.budget - spent)
if a.schedule == "in-turn":
    for tag, x, f in todo:
        if b.used >= b.left:
            break
        x, f = to_end(b, x, f, a.local)
        print(f"  {tag}: {f:.4f} after {b.used}", flush=True)
else:
    done = []
    for tag, x, f in todo:
        if b.used >= b.left:
            break
        x, f = cycle(b, x, f, 1, a.local)
        done.append((f, tag, x))
        print(f"  one cycle, {tag}: {f:.4f} after {b.used}", flush=True)
    for f, tag, x in sorted(done, key=lambda t: t[0])[:a.keep]:
        if b.used >= b.left:
            break
        x, f = to_end(b, x, f, a.local, first=2)
        print(f"  continued, {tag}: {f:.4f} after {b.used}", flush=True)
print(f"lowest cost {b.best:.4f}; {spent} + {b.used} evaluations")
# The result checked as the search would report it: at a quarter of the time step too.
r = fivebar.batch(b.best_x[None, :], audit_timestep=True, as_frame=False)
print(f"its jump: {r['distance_m'][0]:.3f} m on {r['energy_j'][0]:.2f} J, take-off at step {r['takeoff_step'][0]},"
      f" flight {r['flight_time_s'][0]:.2f} s; at a quarter of the time step {r['timestep_distance_m'][0]:.3f} m on"
      f" {r['timestep_energy_j'][0]:.2f} J, feasible {bool(r['feasible'][0])} {r['reason'][0]}")
