"""``fivebar.pymoo.CodesignProblem``: pymoo's NSGA-II runs on it, and its objectives and
constraint are ``fivebar.batch``'s figures of the same points."""

import numpy as np
import pytest

pymoo = pytest.importorskip("pymoo")

from pymoo.algorithms.moo.nsga2 import NSGA2  # noqa: E402
from pymoo.optimize import minimize  # noqa: E402

import fivebar  # noqa: E402
from fivebar.pymoo import CodesignProblem  # noqa: E402


def test_the_problems_figures_are_batchs():
    p = CodesignProblem("B")
    assert p.n_var == len(fivebar.space("B")) == 10
    assert fivebar.space("B") == [v for v in fivebar.SPACE if v not in ("l1", "l2", "l3")]
    x = np.random.default_rng(7).uniform(size=(40, 10))
    out = p.evaluate(x, return_as_dictionary=True)
    cols = fivebar.batch(x, case="B", as_frame=False)
    ok = cols["feasible"]
    assert ok.any() and not ok.all()
    assert np.array_equal(out["F"][ok, 0], -np.abs(cols["distance_m"][ok]))
    assert np.array_equal(out["F"][ok, 1], cols["energy_j"][ok])
    assert np.array_equal(out["G"][:, 0] <= 0, ok)
    assert p.evaluations == 40 and p.batch_seconds > 0


def test_nsga2_runs_on_it_and_is_reproducible():
    def run():
        p = CodesignProblem("B")
        res = minimize(p, NSGA2(pop_size=16), ("n_gen", 3), seed=1, verbose=False)
        return p, res

    (p1, r1), (p2, r2) = run(), run()
    assert p1.evaluations == 48
    assert np.array_equal(r1.F, r2.F)
    # Every point of the final front is feasible and is batch's figure of its design.
    feasible = (r1.G[:, 0] <= 0)
    assert feasible.all()
    cols = fivebar.batch(np.atleast_2d(r1.X), case="B", as_frame=False)
    assert np.array_equal(-np.abs(cols["distance_m"]), r1.F[:, 0])


def test_decode_gives_the_design_batch_evaluates():
    x = np.random.default_rng(2).uniform(size=(5, 13))
    cols = fivebar.batch(x, as_frame=False)
    for k in range(5):
        one = fivebar.evaluate(fivebar.decode(x[k]))
        assert one["cost"] == cols["cost"][k] and one["distance_m"] == cols["distance_m"][k]
    with pytest.raises(ValueError, match="13"):
        fivebar.decode(x[0][:12])
