"""fivebar's co-design problem as a pymoo ``Problem`` (``pip install pymoo``).

``CodesignProblem(case="C")`` is the distance-energy problem ``fivebar front`` solves, over the
normalised search space the command line uses (``fivebar.space(case)``, each variable in
[0, 1], decoded as the searches decode), vectorised through :func:`fivebar.batch`: pymoo
minimises (−|X|, E) with one inequality constraint, G ≤ 0 for a feasible jump. The violation of
an infeasible candidate, smaller is better: 0.01 − height for a completed jump below the
published minimum height; 1 for no completed jump, or one the physics audit or the motors
reject; 2 for a candidate that was never simulated. The time spent inside ``batch`` is kept in
``batch_seconds`` (and ``evaluations``), to tell the optimiser's own overhead from the
simulations'.
"""

from __future__ import annotations

import time
from typing import Optional

import numpy as np
from pymoo.core.problem import Problem

from . import batch, space

__all__ = ["CodesignProblem"]

#: The published minimum jump height [m].
MIN_HEIGHT = 0.01


class CodesignProblem(Problem):
    """The co-design problem of ``case`` ("nominal", "A", "B" or "C") as a pymoo Problem."""

    def __init__(
        self,
        case: str = "C",
        *,
        physics: str = "strict",
        bounds: str = "paper",
        threads: Optional[int] = None,
        energy: str = "mechanical",
    ):
        self.case, self.physics, self.bounds_kind = case, physics, bounds
        self.threads, self.energy = threads, energy
        self.variables = space(case)
        self.batch_seconds = 0.0
        self.evaluations = 0
        super().__init__(n_var=len(self.variables), n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

    def _evaluate(self, x, out, *args, **kwargs):
        t = time.perf_counter()
        cols = batch(
            np.atleast_2d(np.asarray(x, dtype=np.float64)),
            case=self.case,
            bounds=self.bounds_kind,
            physics=self.physics,
            threads=self.threads,
            energy=self.energy,
            as_frame=False,
        )
        self.batch_seconds += time.perf_counter() - t
        self.evaluations += len(cols["cost"])
        ok = cols["feasible"]
        distance = np.abs(cols["distance_m"])
        e = cols["electrical_energy_j"] if self.energy == "electrical" else cols["energy_j"]
        out["F"] = np.column_stack([np.where(ok, -distance, 0.0), np.where(ok, e, 1e6)])
        completed = cols["done_step"] > 0
        low = completed & (cols["height_m"] < MIN_HEIGHT)
        g = np.where(ok, 0.0, np.where(low, MIN_HEIGHT - cols["height_m"], 1.0))
        g = np.where(cols["steps"] == 0, 2.0, g)
        out["G"] = g[:, None]
