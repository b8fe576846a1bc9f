"""``fivebar.batch`` against ``fivebar batch``, bit for bit, on the published designs and 1000
random designs; its inputs (flat dicts, nested dicts, a DataFrame), its errors and its thread
count."""

import csv
import re
import subprocess
import sys
import tomllib

import numpy as np
import pandas as pd
import pytest

import fivebar
from conftest import csv_columns

# Columns that name where a row came from: the CLI's file and line, the module's origin.
ORIGIN = {"source"}


@pytest.fixture(scope="module")
def random_csv(root, tmp_path_factory):
    path = tmp_path_factory.mktemp("random") / "random1000.csv"
    text = subprocess.run(
        [sys.executable, str(root / "scripts" / "random-designs"), "1000", "11"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    path.write_text(text)
    return path


def flat_rows(path):
    """The CSV's rows as flat dicts, numbers as numbers (the floats as Python reads them)."""
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            d = {}
            for k, v in r.items():
                try:
                    d[k] = float(v) if k not in ("name",) and not k.endswith("motor") else v
                except ValueError:
                    d[k] = v
            rows.append(d)
    return rows


def assert_same(got, want_text, skip=ORIGIN, renamed=None):
    """`got` has the CLI's columns and values; a reason that names the CLI's input file and line
    names the module's origin and row index instead (`renamed`: (the CLI's path, the module's
    origin); line L of the file, under its header, is row L − 2)."""
    want = csv_columns(want_text)
    if renamed:
        at = re.compile(re.escape(f"{renamed[0]}:") + r"(\d+):")
        want["reason"] = [
            at.sub(lambda m: f"{renamed[1]}[{int(m.group(1)) - 2}]:", r, count=1)
            for r in want["reason"]
        ]
    assert list(got) == list(want)
    for k, cells in want.items():
        if k in skip:
            continue
        g = got[k]
        if g.dtype == object:
            assert list(g) == cells, k
        elif g.dtype == bool:
            assert list(g) == [c == "true" for c in cells], k
        else:
            w = np.array([float(c) if c else np.nan for c in cells])
            # Bit for bit: the same doubles, NaN where the CLI writes nothing.
            assert np.array_equal(g.astype(np.float64), w, equal_nan=True), k


def test_1000_random_designs_are_the_clis_rows(cli, random_csv, tmp_path):
    out = tmp_path / "cli.csv"
    cli("batch", "--quiet", "--out", out, random_csv)
    got = fivebar.batch(flat_rows(random_csv), as_frame=False)
    assert_same(got, out.read_text(), renamed=(random_csv, "designs"))
    assert len(got["cost"]) == 1000
    assert sum(r.startswith("designs[") for r in got["reason"]) > 0
    # The random designs exercise both outcomes.
    assert 0 < got["feasible"].sum() < 1000


def test_a_dataframe_and_nested_dicts_are_the_same_designs(cli, root, tmp_path):
    paths = [root / "models" / "designs" / f"{n}.toml" for n in ("nominal", "published_B", "published_C")]
    out = tmp_path / "cli.csv"
    cli("batch", "--quiet", "--physics", "reference", "--out", out, *paths)
    nested = []
    for p in paths:
        with open(p, "rb") as f:
            d = tomllib.load(f)
        d["name"] = p.stem
        nested.append(d)
    got = fivebar.batch(nested, physics="reference", as_frame=False)
    assert_same(got, out.read_text())

    flat = []
    for d in nested:
        flat.append(
            {
                "name": d["name"],
                **d["legs"],
                **d["controller"],
                **{f"{s}.{k}": v for s in ("left", "right") for k, v in d["actuator"][s].items()},
            }
        )
    frame = fivebar.batch(pd.DataFrame(flat), physics="reference")
    assert isinstance(frame, pd.DataFrame)
    assert list(frame["cost"]) == list(got["cost"])
    assert list(frame["name"]) == ["nominal", "published_B", "published_C"]


def test_a_design_that_fails_is_a_row_with_its_reason(cli, tmp_path):
    rows = [
        {"l1": 0.297, "l2": 0.302, "l3": 0.125, "z0": 0.3, "K": 197.4, "C": 7.7, "T": 11.0,
         "l0": 4.2, "alpha0": 1.5, "left.motor": "U10", "left.gear_ratio": 6.0,
         "right.motor": m, "right.gear_ratio": 6.0}
        for m in ("U10", "U99")
    ]
    got = fivebar.batch(rows, as_frame=False)
    assert list(got["feasible"]) == [True, False]
    assert "U99" in got["reason"][1] and got["cost"][1] == 1e6
    # The same rows through the CLI give the same reason.
    path = tmp_path / "two.csv"
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    out = tmp_path / "cli.csv"
    cli("batch", "--quiet", "--out", out, path)
    want = csv_columns(out.read_text())
    assert want["reason"][1].split(": ", 1)[1] == got["reason"][1].split(": ", 1)[1]


def test_cells_of_any_numeric_type_are_the_same_design(cli, root, tmp_path):
    """A cell may be a float, an int, a numpy scalar or a numeric string: each is the number a
    CSV cell with its shortest decimal holds. A bool is no design value. The result columns
    have one dtype each: counts int64, figures float64, feasible bool, texts object."""
    base = {"l1": 0.297, "l2": 0.302, "l3": 0.125, "z0": 0.3, "K": 197.4, "C": 7.7, "T": 11.0,
            "l0": 4.2, "alpha0": 1.5, "left.motor": "U10", "left.gear_ratio": 6.0,
            "right.motor": "U10", "right.gear_ratio": 6.0}
    variants = [
        base,
        {**base, "K": np.float64(197.4), "T": np.float32(11.0), "left.gear_ratio": 6},
        {**base, "K": "197.4", "T": " 11 ", "left.gear_ratio": np.int64(6), "C": np.float64(7.7)},
    ]
    got = fivebar.batch(variants, as_frame=False)
    for k in ("cost", "distance_m", "energy_j", "flight_rise_m"):
        assert got[k][0] == got[k][1] == got[k][2], k
    path = tmp_path / "one.csv"
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(base))
        w.writeheader()
        w.writerow(base)
    out = tmp_path / "cli.csv"
    cli("batch", "--quiet", "--out", out, path)
    want = csv_columns(out.read_text())
    assert got["cost"][0] == float(want["cost"][0])
    assert got["steps"].dtype == np.int64 and got["index"].tolist() == [0, 1, 2]
    assert got["overdriven_steps_left"].dtype == np.int64
    assert got["feasible"].dtype == bool and got["name"].dtype == object
    assert got["timestep_distance_m"].dtype == np.float64 and np.isnan(got["timestep_distance_m"]).all()
    with pytest.raises(ValueError, match=r"cannot be a bool \(True\)"):
        fivebar.batch([{**base, "K": True}])


def test_bad_arguments_raise_value_error(cli, root):
    nominal = root / "models" / "designs" / "nominal.toml"
    p = cli("batch", "--threads", "0", nominal, check=False)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        fivebar.batch([{"l1": 0.3}], threads=0)
    assert "threads" in str(e.value)
    p = cli("batch", "--lambda-distance", "-0.5", nominal, check=False)
    with pytest.raises(ValueError) as e:
        fivebar.batch([{"l1": 0.3}], lambda_distance=-0.5)
    # The CLI's problem, the value named by the keyword the caller wrote rather than the flag.
    line = p.stderr.strip().removeprefix("fivebar: error: ")
    assert line.startswith("--lambda-distance -0.5 ")
    assert str(e.value) == "lambda_distance = -0.5 " + line.removeprefix("--lambda-distance -0.5 ")
    # A header the CLI refuses as a whole is refused the same way.
    with pytest.raises(ValueError, match="unknown column 'frob'"):
        fivebar.batch([{"frob": 1.0}])
    for bad in ([], {"l1": 0.3}, "designs.csv", [1, 2]):
        with pytest.raises(ValueError):
            fivebar.batch(bad)


def test_the_thread_count_changes_nothing(random_csv):
    rows = flat_rows(random_csv)[:200]
    one = fivebar.batch(rows, threads=1, as_frame=False)
    two = fivebar.batch(rows, threads=2, as_frame=False)
    for k in one:
        if one[k].dtype == np.float64:
            assert np.array_equal(one[k], two[k], equal_nan=True), k
        else:
            assert list(one[k]) == list(two[k]), k


def test_an_array_of_normalised_points_is_decoded_as_the_searches_decode(cli, tmp_path):
    # The columns are the search space's; a row is decoded as a search decodes a candidate
    # (z0 clipped to reach, gains rounded to 0.1, motor indices rounded).
    assert fivebar.SPACE == [
        "l1", "l2", "l3", "z0", "l0", "alpha0", "M_l", "M_r", "g_l", "g_r", "K", "C", "T",
    ]
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 1.0, size=(64, 13))
    got = fivebar.batch(x, as_frame=False)
    assert list(got["name"]) == [f"x-{k + 1}" for k in range(64)]
    # Thread count independence on the array path too.
    again = fivebar.batch(x, threads=1, as_frame=False)
    assert np.array_equal(got["cost"], again["cost"])
    # An optimize run's samples.csv holds every candidate's design and its cost: its rows,
    # normalised back with the paper's bounds, are the same candidates.
    run = tmp_path / "run"
    cli("optimize", "--case", "C", "--restarts", "none", "--popsize", "8", "--max-generations", "2",
        "--seed", "4", "--confirm-timestep", "false", "--quiet", "--out", run)
    with open(run / "samples.csv") as f:
        samples = list(csv.DictReader(f))
    bounds = {"l1": (0.15, 0.35), "l2": (0.15, 0.35), "l3": (0.05, 0.15), "z0": (0.3, 0.6),
              "l0": (0.2, 7.0), "alpha0": (-np.pi / 2, np.pi / 2), "M_l": (1.0, 6.0),
              "M_r": (1.0, 6.0), "g_l": (4.0, 25.0), "g_r": (4.0, 25.0), "K": (50.0, 1000.0),
              "C": (0.0, 10.0), "T": (10.0, 50.0)}
    names = fivebar.SPACE
    assert set(names) == set(bounds)
    pts = np.array([[(float(s[n]) - bounds[n][0]) / (bounds[n][1] - bounds[n][0]) for n in names]
                    for s in samples])
    res = fivebar.batch(pts, as_frame=False)
    want = np.array([float(s["cost"]) for s in samples])
    assert np.allclose(res["cost"], want, rtol=1e-9, atol=1e-9), (res["cost"], want)
    with pytest.raises(ValueError, match="13"):
        fivebar.batch(np.zeros((2, 12)))
    with pytest.raises(ValueError, match="bounds"):
        fivebar.batch(x, bounds="wide")


def test_a_non_finite_or_non_numeric_array_cell_is_a_value_error_naming_its_row_and_column():
    # NaN decoded as motor index 0 and panicked ("index clamped to 1..6") before.
    with pytest.raises(ValueError, match=r"^row 0: column 0 \(l1\) is NaN: a normalised coordinate"):
        fivebar.batch(np.full((2, 13), np.nan))
    x = np.full((3, 13), 0.5)
    x[2, 7] = np.inf
    with pytest.raises(ValueError, match=r"^row 2: column 7 \(M_r\) is inf"):
        fivebar.batch(x)
    x[2, 7] = -np.inf
    with pytest.raises(ValueError, match=r"^row 2: column 7 \(M_r\) is -inf"):
        fivebar.batch(x)
    # An object array: numbers pass as numbers, anything else is named.
    o = np.full((2, 13), 0.5, dtype=object)
    assert fivebar.batch(o, as_frame=False)["name"].tolist() == ["x-1", "x-2"]
    o[1, 3] = "0.4"
    with pytest.raises(ValueError, match=r"^row 1: column 3 is '0.4': .* must be a real number"):
        fivebar.batch(o)
    o[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"^row 1: column 3 \(z0\) is NaN"):
        fivebar.batch(o)
    with pytest.raises(ValueError, match="no designs"):
        fivebar.batch(np.zeros((0, 13)))
    with pytest.raises(ValueError, match=r"^x: column 0 \(l1\) is NaN"):
        fivebar.decode([np.nan] + [0.5] * 12)
    # Finite values outside [0, 1] are clipped, as a search's own candidates are.
    assert fivebar.decode([5.0] * 13) == fivebar.decode([1.0] * 13)


def test_evaluate_of_1000_random_designs_is_the_clis_batch_row(cli, random_csv, tmp_path):
    out = tmp_path / "cli.csv"
    cli("batch", "--quiet", "--out", out, random_csv)
    want = csv_columns(out.read_text())
    keys = [k for k in want if k not in ("index", "name", "source", "reason", "feasible")]
    for k, row in enumerate(flat_rows(random_csv)):
        design = {
            "legs": {n: row[n] for n in ("l1", "l2", "l3", "z0")},
            "controller": {n: row[n] for n in ("K", "C", "T", "l0", "alpha0")},
            "actuator": {
                s: {"motor": row[f"{s}.motor"], "gear_ratio": row[f"{s}.gear_ratio"]}
                for s in ("left", "right")
            },
        }
        try:
            r = fivebar.evaluate(design)
        except ValueError as e:
            # A design the CLI's CSV row also refused (out of reach, ...).
            assert want["feasible"][k] == "false" and want["steps"][k] == "0", (k, e)
            continue
        assert r["feasible"] == (want["feasible"][k] == "true"), k
        flat = {**r, **r["audit"]}
        for name in ("distance_m", "energy_j", "height_m", "cost", "steps"):
            assert float(flat[name]) == float(want[name][k]), (k, name)
        for name in keys:
            if name in r["audit"] and not isinstance(r["audit"][name], dict):
                v = r["audit"][name]
                assert (v is None and want[name][k] == "") or float(v) == float(want[name][k]), (k, name)
