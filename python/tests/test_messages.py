"""The module's bad-input messages name what the user wrote: the dict's key path, the list's or
DataFrame's row index and column, never a position inside the JSON or CSV the module makes of
them."""

import copy
import math
import tomllib

import numpy as np
import pandas as pd
import pytest

import fivebar


@pytest.fixture(scope="module")
def nominal(root):
    with open(root / "models" / "designs" / "nominal.toml", "rb") as f:
        return tomllib.load(f)


def edited(design, path, value):
    d = copy.deepcopy(design)
    *head, last = path.split(".")
    node = d
    for k in head:
        node = node[k]
    node[last] = value
    return d


#: (key path, value, what the message must say after the origin and key path).
BAD = [
    ("actuator.left.motor", "U99", "unknown motor 'U99'"),
    ("legs.l1", math.nan, "is nan"),
    ("legs.l1", math.inf, "is inf"),
    ("legs.l1", "long", "invalid type"),
    ("controller.K", [1, 2], "a list"),
    ("actuator.right.gear_ratio", None, "invalid type"),
]


@pytest.mark.parametrize("path,value,says", BAD)
def test_evaluate_of_a_bad_dict_names_the_key(nominal, path, value, says):
    with pytest.raises(ValueError) as e:
        fivebar.evaluate(edited(nominal, path, value))
    msg = str(e.value)
    assert msg.startswith(f"design: {path}"), msg
    assert says in msg, msg
    assert "line 1 column" not in msg, msg


@pytest.mark.parametrize("path,value,says", BAD)
def test_a_bad_nested_dict_in_a_batch_is_its_row_naming_index_and_key(nominal, path, value, says):
    got = fivebar.batch([nominal, nominal, edited(nominal, path, value)], as_frame=False)
    assert list(got["feasible"][:2]) == [True, True]
    assert not got["feasible"][2]
    reason = got["reason"][2]
    assert reason.startswith(f"designs[2]: {path}"), reason
    assert says in reason, reason
    assert "line 1 column" not in reason and "line" not in reason.split(":")[0], reason


def flat(design):
    out = {}
    for section in ("legs", "controller"):
        out.update(design[section])
    for side in ("left", "right"):
        for k, v in design["actuator"][side].items():
            out[f"{side}.{k}"] = v
    return out


@pytest.mark.parametrize("as_frame", [False, True])
def test_a_bad_flat_row_names_its_index_and_column(nominal, as_frame):
    rows = [flat(nominal), flat(nominal), dict(flat(nominal), **{"left.motor": "U99"})]
    designs = pd.DataFrame(rows) if as_frame else rows
    got = fivebar.batch(designs, as_frame=False)
    reason = got["reason"][2]
    origin = "dataframe" if as_frame else "designs"
    assert reason.startswith(f"{origin}[2]: "), reason
    assert "left.motor" in reason and "U99" in reason, reason
    assert "line" not in reason, reason
    assert list(got["source"]) == [f"{origin}[{k}]" for k in range(3)]


def test_no_message_of_an_array_names_a_line():
    for bad in (np.full((1, 13), np.nan), np.zeros((1, 12))):
        with pytest.raises(ValueError) as e:
            fivebar.batch(bad)
        assert "line 1 column" not in str(e.value)
