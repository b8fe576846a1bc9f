"""Generated bad input: `fivebar.evaluate` and `fivebar.batch` on dicts, flat rows, DataFrames and
arrays with NaN, ±inf, huge numbers, wrong types and dtypes, missing and extra keys, empty and
ragged tables. Every input gets one of the documented outcomes: a result (feasible or with its
reason) or a ValueError; nothing else, and never a panic (`pyo3_runtime.PanicException`
derives from BaseException, so it fails these tests). `FIVEBAR_FUZZ_EXAMPLES` sets the number of
inputs per test (10 000 by default, as CI runs them); the inputs are derandomised, the same in
every run."""

import copy
import math
import os
import tomllib

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fivebar

EXAMPLES = int(os.environ.get("FIVEBAR_FUZZ_EXAMPLES", "10000"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

with open(os.path.join(os.path.dirname(__file__), "..", "..", "models", "designs", "nominal.toml"), "rb") as f:
    NOMINAL = tomllib.load(f)

PATHS = [
    ("legs", "l1"), ("legs", "l2"), ("legs", "l3"), ("legs", "z0"),
    ("controller", "K"), ("controller", "C"), ("controller", "T"), ("controller", "l0"),
    ("controller", "alpha0"), ("controller", "kind"),
    ("actuator", "left", "motor"), ("actuator", "left", "gear_ratio"),
    ("actuator", "right", "motor"), ("actuator", "right", "gear_ratio"),
    ("actuator", "left", "mass_kg"), ("actuator", "right", "efficiency"),
    ("actuator", "left", "rotor_inertia_kgm2"), ("actuator", "right", "reflected_inertia_kgm2"),
    ("actuator", "left", "supply_voltage_v"), ("actuator", "left", "frob"), ("frob",),
]

#: Values a user's code may put anywhere.
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1.0, max_value=2.0),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from(["U8", "U99", "MAD_M6C12", "", "nan", "1e999", "-0", "ideal"]),
    st.text(max_size=6),
    st.none(),
    st.booleans(),
    st.lists(st.integers(0, 3), max_size=2),
    st.dictionaries(st.sampled_from(["a", "motor"]), st.integers(0, 3), max_size=1),
    st.builds(np.float32, st.floats(width=32, allow_nan=True, allow_infinity=True)),
    st.builds(np.int64, st.integers(-(2**63), 2**63 - 1)),
)


@st.composite
def designs(draw):
    """The nominal design with a few keys set to any value, or removed."""
    d = copy.deepcopy(NOMINAL)
    for path in draw(st.lists(st.sampled_from(PATHS), min_size=1, max_size=3)):
        node = d
        for k in path[:-1]:
            if not isinstance(node.get(k), dict):
                node[k] = {}
            node = node[k]
        if draw(st.booleans()) and path[-1] in node:
            del node[path[-1]]
        else:
            node[path[-1]] = draw(VALUES)
    return d


def flat(design):
    out = {}
    for section in ("legs", "controller"):
        if isinstance(design.get(section), dict):
            out.update(design[section])
    for side in ("left", "right"):
        a = design.get("actuator", {})
        if isinstance(a, dict) and isinstance(a.get(side), dict):
            for k, v in a[side].items():
                out[f"{side}.{k}"] = v
    return out


def documented(call):
    """Run `call`: a result, or a ValueError with a message, and nothing else."""
    try:
        return call()
    except ValueError as e:
        assert str(e), "a ValueError without a message"
        assert "line 1 column" not in str(e), str(e)
        return None


def rows_are_whole(got, n):
    assert len(got["name"]) == n
    for ok, why in zip(got["feasible"], got["reason"]):
        assert bool(ok) == (why == ""), (ok, why)


@FUZZ
@given(designs())
def test_evaluate_of_a_generated_dict(design):
    r = documented(lambda: fivebar.evaluate(design))
    if r is not None:
        assert r["feasible"] == (r["reason"] == "")


@FUZZ
@given(st.lists(designs(), min_size=1, max_size=2))
def test_batch_of_generated_nested_dicts(ds):
    got = documented(lambda: fivebar.batch(ds, as_frame=False, threads=1))
    if got is not None:
        rows_are_whole(got, len(ds))


@FUZZ
@given(st.lists(designs(), min_size=1, max_size=2), st.booleans())
def test_batch_of_generated_flat_rows_and_frames(ds, as_frame):
    rows = [flat(d) for d in ds]
    designs_in = pd.DataFrame(rows) if as_frame else rows
    got = documented(lambda: fivebar.batch(designs_in, as_frame=False, threads=1))
    if got is not None:
        rows_are_whole(got, len(rows))


CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-0.5, max_value=1.5),
    st.integers(-(10**20), 10**20),
)


@FUZZ
@given(
    st.integers(0, 3),
    st.sampled_from([12, 13, 14]),
    st.data(),
    st.sampled_from(["float64", "float32", "int64", "object", "bool", "str"]),
)
def test_batch_of_generated_arrays(n, cols, data, dtype):
    cells = data.draw(st.lists(st.lists(CELLS, min_size=cols, max_size=cols), min_size=n, max_size=n))
    if dtype == "object":
        extra = data.draw(st.sampled_from([None, "0.5", True, 1j, [0.1]]))
        a = np.array(cells, dtype=object).reshape(n, cols)
        if n and data.draw(st.booleans()):
            a[data.draw(st.integers(0, n - 1)), data.draw(st.integers(0, cols - 1))] = extra
    else:
        with np.errstate(all="ignore"):
            try:
                a = np.array(cells, dtype=np.float64).reshape(n, cols).astype(dtype)
            except (OverflowError, ValueError):
                a = np.array(cells, dtype=np.float64).reshape(n, cols)
    got = documented(lambda: fivebar.batch(a, as_frame=False, threads=1))
    if got is not None:
        assert cols == 13 and n > 0
        rows_are_whole(got, n)
        assert all(math.isfinite(float(v)) for v in a.astype(np.float64).ravel())
