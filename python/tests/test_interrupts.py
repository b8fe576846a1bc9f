"""Ctrl-C in a real interpreter: each long call of the module, started in a Python process of
its own as a shell or a notebook kernel starts it, gets SIGINT in the middle. The process
reports when its KeyboardInterrupt arrived (CLOCK_MONOTONIC is one clock for every process of
the machine), whether Python's SIGINT handler is the same afterwards, and whether a second
Ctrl-C still raises; an interrupted search is then resumed to its end."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

#: The time from SIGINT to KeyboardInterrupt a call may take (the module polls every 20 ms;
#: a search stops at its next generation, a batch at its next design).
LIMIT_S = 2.0

#: The child's prologue. A process started with SIGINT ignored (a shell's background job, and
#: so possibly this test's own interpreter) has no KeyboardInterrupt at all: Python installs its
#: handler only where SIGINT is not ignored. The child says so and restores the default first,
#: so that the test measures the module, not the way it was started.
PROLOGUE = textwrap.dedent(
    """
    import json, os, signal, sys, time
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        print("note: SIGINT was ignored in this process (started as a background job);"
              " restoring Python's default handler", file=sys.stderr)
        signal.signal(signal.SIGINT, signal.default_int_handler)
    import fivebar
    import numpy as np
    before = signal.getsignal(signal.SIGINT)

    def report(**kw):
        print(json.dumps(kw), flush=True)

    def second_ctrl_c_raises():
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
        except KeyboardInterrupt:
            return True
        return False

    def call(work):
        print("START", flush=True)
        t0 = time.monotonic()
        try:
            work()
        except KeyboardInterrupt:
            t = time.monotonic()
            report(interrupted=t, elapsed=t - t0,
                   handler_same=signal.getsignal(signal.SIGINT) is before,
                   again=second_ctrl_c_raises())
            return
        report(interrupted=None, elapsed=time.monotonic() - t0)
    """
)


def interrupt(tmp_path: Path, body: str, after_s: float) -> dict:
    """Run PROLOGUE + body in a new interpreter (working directory `tmp_path`), send SIGINT
    `after_s` after it printed START, and return its report with `latency` (SIGINT to
    KeyboardInterrupt, in seconds)."""
    script = PROLOGUE + textwrap.dedent(body)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    p = subprocess.Popen(
        [sys.executable, "-c", script],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        # A child of its own session: the SIGINT goes to it alone, never to pytest.
        start_new_session=True,
    )
    line = p.stdout.readline()
    assert line.strip() == "START", f"{line!r} {p.stderr.read()}"
    time.sleep(after_s)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    got = json.loads(out.strip().splitlines()[-1])
    assert got["interrupted"] is not None, f"the call ended without KeyboardInterrupt: {got} {err}"
    got["latency"] = got["interrupted"] - sent
    got["stderr"] = err
    return got


def check(got: dict) -> None:
    print(f"SIGINT to KeyboardInterrupt: {got['latency']:.3f} s")
    assert 0 <= got["latency"] <= LIMIT_S, got
    assert got["handler_same"], f"Python's SIGINT handler was replaced: {got}"
    assert got["again"], f"a second Ctrl-C after the call raised nothing: {got}"


def test_a_batch_of_6000_points_stops_within_the_limit_and_returns_nothing(tmp_path):
    got = interrupt(
        tmp_path,
        """
        x = np.random.default_rng(1).random((6000, 13))
        call(lambda: fivebar.batch(x, threads=2))
        """,
        after_s=3.0,
    )
    check(got)
    # Without the interrupt the batch takes far longer than the time it ran.
    assert got["elapsed"] < 3.0 + LIMIT_S, got


def test_evaluate_in_a_loop_stops_within_the_limit(tmp_path, root):
    design = root / "models" / "designs" / "nominal.toml"
    got = interrupt(
        tmp_path,
        f"""
        design = {str(design)!r}
        def work():
            while True:
                fivebar.evaluate(design, audit_timestep=True, trajectory=True)
        call(work)
        """,
        after_s=2.0,
    )
    check(got)


def test_the_actuator_table_stops_within_the_limit(tmp_path):
    got = interrupt(
        tmp_path,
        """
        def work():
            while True:
                fivebar.actuator_table()
                fivebar.actuator("U8", 6.0)
        call(work)
        """,
        after_s=2.0,
    )
    check(got)


def test_a_robustness_study_stops_within_the_limit_and_writes_nothing(tmp_path, root):
    design = root / "models" / "designs" / "nominal.toml"
    got = interrupt(
        tmp_path,
        f"""
        call(lambda: fivebar.robustness([{str(design)!r}], "rob", samples=20000, threads=2))
        """,
        after_s=3.0,
    )
    check(got)
    assert not (tmp_path / "rob" / "summary.json").exists()


@pytest.mark.parametrize("command", ["optimize", "front"])
def test_an_interrupted_search_keeps_its_checkpoint_and_resumes_to_the_same_end(
    tmp_path, command
):
    flags = "case='B', seed=3, max_evaluations=3000, threads=2, quiet=True"
    got = interrupt(
        tmp_path,
        f"""
        call(lambda: fivebar.{command}("run", {flags}))
        """,
        after_s=3.0,
    )
    check(got)
    run = tmp_path / "run"
    assert (run / "checkpoint.json").exists(), sorted(p.name for p in run.iterdir())
    # Resume in a new process, as a user would after the interrupt, and compare with the same
    # search run without one.
    code = textwrap.dedent(
        f"""
        import fivebar
        fivebar.{command}(resume="run")
        fivebar.{command}("whole", {flags})
        """
    )
    p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    result = "best.json" if command == "optimize" else "front.csv"
    a = (run / result).read_text()
    b = (tmp_path / "whole" / result).read_text()
    if command == "optimize":
        strip = lambda t: {k: v for k, v in json.loads(t).items() if k != "elapsed_s"}
        assert strip(a) == strip(b)
    else:
        assert a == b
