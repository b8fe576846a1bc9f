"""Runs from Python are the command's runs: the same outputs, and a run started on one side
resumes on the other (killed mid-run, resumed, equal to the uninterrupted run). Python gives a
run its configuration by `config.toml`'s keys, the command line by its flags."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

import fivebar

# Case B, one CMA-ES instance of 60 generations of 8: a few seconds, with a checkpoint per
# generation to be killed between.
KEYS = dict(case="B", restarts="none", popsize=8, max_generations=60, seed=3)


def cli_flags():
    return ["--case", "B", "--restarts", "none", "--popsize", "8", "--max-generations", "60",
            "--seed", "3", "--quiet"]


def generations(run):
    """Generations logged so far (the log is .generations.partial.csv until the run ends)."""
    path = run / ".generations.partial.csv"
    return max(0, len(path.read_text().splitlines()) - 1) if path.is_file() else 0


def kill_after(proc, run, n):
    """SIGKILL `proc` once `run` has logged `n` generations (of 60); fail if it ended first."""
    deadline = time.time() + 120
    while generations(run) < n:
        assert proc.poll() is None, f"the run ended before generation {n}"
        assert time.time() < deadline
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()


def without_time(path):
    """generations.csv without its last column (elapsed_s, a wall-clock time)."""
    return [line.rsplit(",", 1)[0] for line in path.read_text().splitlines()]


def same_run(a, b):
    assert (a / "samples.csv").read_text() == (b / "samples.csv").read_text()
    assert without_time(a / "generations.csv") == without_time(b / "generations.csv")
    assert json.loads((a / "best.json").read_text()) == json.loads((b / "best.json").read_text())


@pytest.fixture(scope="module")
def whole(cli, tmp_path_factory):
    run = tmp_path_factory.mktemp("whole") / "run"
    cli("optimize", *cli_flags(), "--out", run)
    return run


def test_a_run_from_python_is_the_commands_run(whole, tmp_path):
    r = fivebar.optimize(tmp_path / "py", quiet=True, **KEYS)
    same_run(r.dir, whole)
    assert r.best["cost"] == json.loads((whole / "best.json").read_text())["cost"]
    # A second run in the same process works too (one Ctrl-C handler per process).
    again = fivebar.optimize(tmp_path / "py2", quiet=True, **KEYS)
    same_run(again.dir, whole)


def test_started_from_python_resumed_from_the_cli(cli, whole, tmp_path, root):
    run = tmp_path / "part"
    code = (
        "import fivebar, sys; "
        f"fivebar.optimize(sys.argv[1], quiet=True, **{KEYS!r})"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(run)], cwd=root)
    kill_after(proc, run, 5)
    assert not (run / "best.json").exists()
    cli("optimize", "--resume", run, "--quiet")
    same_run(run, whole)


def test_started_from_the_cli_resumed_from_python(cli, whole, tmp_path, root):
    run = tmp_path / "part"
    exe = os.environ.get("FIVEBAR_BIN", str(root / "target" / "release" / "fivebar"))
    proc = subprocess.Popen([exe, "optimize", *cli_flags(), "--out", str(run)], cwd=root)
    kill_after(proc, run, 5)
    assert not (run / "best.json").exists()
    r = fivebar.optimize(resume=run, quiet=True)
    same_run(r.dir, whole)


def test_bad_keys_raise_the_clis_message_in_their_own_names(cli, tmp_path):
    p = cli("optimize", "--popsize", "0", "--out", tmp_path / "x", check=False)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        fivebar.optimize(tmp_path / "y", popsize=0)
    cli_line = p.stderr.strip().removeprefix("fivebar: error: ")
    # The same problem, the value named by its key rather than its flag.
    assert cli_line.startswith("--popsize 0 ") and str(e.value).startswith("popsize = 0 ")
    assert str(e.value).removeprefix("popsize = 0 ") == cli_line.removeprefix("--popsize 0 ")
    with pytest.raises(ValueError, match="unknown key 'frobnicate'.*max_evaluations"):
        fivebar.optimize(tmp_path / "z", frobnicate=3)
    # A flag's name is not a key: the message lists the keys.
    with pytest.raises(ValueError, match="unknown key 'max_evals'"):
        fivebar.optimize(tmp_path / "z", max_evals=3)
    with pytest.raises(ValueError, match="^seed: "):
        fivebar.optimize(tmp_path / "z", seed="five")
    with pytest.raises(ValueError, match="sigma0: nan is not a finite number"):
        fivebar.optimize(tmp_path / "z", sigma0=float("nan"))
    with pytest.raises(ValueError, match="run directory"):
        fivebar.optimize()
    with pytest.raises(ValueError, match="True or False"):
        fivebar.optimize(tmp_path / "w", quiet="yes")
    with pytest.raises(ValueError, match="cannot be combined with resume="):
        fivebar.optimize(resume=tmp_path / "y", seed=2)
    # Nothing was written for any of them.
    for d in "yzw":
        assert not (tmp_path / d).exists(), d


def test_pythons_ctrl_c_handler_is_back_after_a_run(tmp_path):
    # Python's own handler, whatever this process inherited (a shell's background job starts
    # with SIGINT ignored, and Python then installs none).
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        fivebar.optimize(tmp_path / "r", case="B", restarts="none", popsize=8, max_generations=2, quiet=True)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            # Python runs its handler at its main thread's next check.
            time.sleep(1)
    finally:
        signal.signal(signal.SIGINT, inherited)


def test_front_and_robustness_from_python_are_the_commands(cli, root, tmp_path):
    cli("front", "--case", "B", "--max-evals", "60", "--seed", "2", "--quiet", "--out", tmp_path / "cf")
    r = fivebar.front(tmp_path / "pf", case="B", max_evaluations=60, seed=2, quiet=True)
    assert (r.dir / "front.csv").read_text() == (tmp_path / "cf" / "front.csv").read_text()
    assert r.front is not None and len(r.front["distance_m"]) >= 1
    nominal = root / "models" / "designs" / "nominal.toml"
    cli("robustness", "--samples", "12", "--quiet", "--out", tmp_path / "cr", nominal)
    d = fivebar.robustness(nominal, tmp_path / "pr", samples=12, quiet=True)
    names = sorted(p.name for p in (tmp_path / "cr").iterdir() if p.suffix == ".csv")
    assert names and names == sorted(p.name for p in d.iterdir() if p.suffix == ".csv")
    for n in names:
        assert (d / n).read_text() == (tmp_path / "cr" / n).read_text(), n
