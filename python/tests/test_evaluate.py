"""``fivebar.evaluate`` and the actuator table against the command line, bit for bit."""

import json
import math
import tomllib

import numpy as np
import pytest

import fivebar
from conftest import cli_json, csv_columns

PUBLISHED = ["nominal", "published_A", "published_B", "published_C"]


@pytest.mark.parametrize("name", PUBLISHED)
@pytest.mark.parametrize("physics", ["strict", "strict-ideal", "reference"])
def test_evaluate_a_path_is_evaluate_json(cli, root, name, physics):
    path = root / "models" / "designs" / f"{name}.toml"
    want = cli_json(cli, "evaluate", "--json", "--physics", physics, path)
    got = fivebar.evaluate(path, physics=physics)
    assert got == want
    # Floats compare exactly: == on floats parsed from the same shortest decimals.
    assert got["cost"] == want["cost"] and isinstance(got["cost"], float)


@pytest.mark.parametrize("name", PUBLISHED)
def test_a_dict_with_the_files_keys_is_the_file(cli, root, name):
    path = root / "models" / "designs" / f"{name}.toml"
    with open(path, "rb") as f:
        design = tomllib.load(f)
    want = cli_json(cli, "evaluate", "--json", "--audit", "timestep", "--lambda-distance", "0.7", path)
    got = fivebar.evaluate(design, audit_timestep=True, lambda_distance=0.7)
    assert got == want
    assert "timestep" in got["audit"]


def test_the_trajectory_is_evaluate_trajectory(cli, root, tmp_path):
    path = root / "models" / "designs" / "nominal.toml"
    out = tmp_path / "t.csv"
    cli("evaluate", path, "--trajectory", out)
    want = csv_columns(out.read_text())
    got = fivebar.evaluate(path, trajectory=True)["trajectory"]
    assert list(got) == list(want)
    assert list(got["phase"]) == want["phase"]
    for k in want:
        if k != "phase":
            assert got[k].dtype == np.float64
            assert list(got[k]) == [float(c) for c in want[k]], k
    # The nominal design's published figures (stage2-jump.md §9): start at step 16.
    assert got["step"][0] == 1.0 and len(got["step"]) == fivebar.evaluate(path)["steps"]


def test_bad_arguments_raise_the_clis_message(cli, root, tmp_path):
    path = root / "models" / "designs" / "nominal.toml"
    p = cli("evaluate", "--lambda-distance", "1.5", path, check=False)
    assert p.returncode == 2
    line = p.stderr.strip().removeprefix("fivebar: error: ")
    with pytest.raises(ValueError) as e:
        fivebar.evaluate(path, lambda_distance=1.5)
    # The CLI's problem, the value named by the keyword the caller wrote rather than the flag.
    assert line.startswith("--lambda-distance 1.5 ")
    assert str(e.value) == "lambda_distance = 1.5 " + line.removeprefix("--lambda-distance 1.5 ")

    missing = tmp_path / "nope.toml"
    p = cli("evaluate", missing, check=False)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        fivebar.evaluate(missing)
    assert str(e.value) == p.stderr.strip().removeprefix("fivebar: error: ")

    with open(path, "rb") as f:
        design = tomllib.load(f)
    design["actuator"]["left"]["motor"] = "U99"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(design))
    p = cli("evaluate", bad, check=False)
    assert p.returncode == 2 and "U99" in p.stderr
    with pytest.raises(ValueError, match="U99"):
        fivebar.evaluate(design)
    with pytest.raises(ValueError, match="physics"):
        fivebar.evaluate(path, physics="loose")
    with pytest.raises(ValueError, match="energy"):
        fivebar.evaluate(path, energy="thermal")
    with pytest.raises(ValueError, match="design"):
        fivebar.evaluate(42)


def test_the_actuator_table_is_the_clis(cli, tmp_path):
    cli("actuators", "--out", tmp_path)
    want = json.loads((tmp_path / "actuator_table.json").read_text())
    rows = want["rows"] if isinstance(want, dict) else want
    got = fivebar.actuator_table()
    assert got == rows
    assert len(got) == 6 * 305
    # One row, as a design resolves it: the U10 at 6:1 is an SSPG of 0.853 kg (the nominal's).
    row = fivebar.actuator("U10", 6.04)
    assert (row["motor"], row["target_ratio"], row["gearbox"]) == ("U10", 6.0, "SSPG")
    assert math.isclose(row["mass_kg"], 0.853, abs_tol=1e-12)
    with pytest.raises(ValueError, match="U99"):
        fivebar.actuator("U99", 6.0)


def test_load_run_reads_what_the_cli_wrote(cli, tmp_path):
    run = tmp_path / "run"
    cli("optimize", "--case", "B", "--restarts", "none", "--popsize", "8", "--max-generations", "3",
        "--seed", "2", "--quiet", "--out", run)
    r = fivebar.load_run(run)
    assert r.config["seed"] == 2 and r.config["case"] == "B"
    with open(run / "samples.csv") as f:
        import csv
        rows = list(csv.DictReader(f))
    assert len(r.samples["cost"]) == len(rows) == 24
    assert list(r.samples["cost"]) == [float(x["cost"]) for x in rows]
    assert r.samples["feasible"].dtype == bool
    assert list(r.samples["motor_l"]) == [x["motor_l"] for x in rows]
    assert r.best == json.loads((run / "best.json").read_text())
    assert r.best["cost"] == min(c for c, ok in zip(r.samples["cost"], r.samples["feasible"]) if ok)
    assert r.front is None and len(r.generations["generation"]) == 3
    with pytest.raises(ValueError, match="not a run directory"):
        fivebar.load_run(tmp_path)
