#!/usr/bin/env python3
"""fivebar.batch against `fivebar batch` on the same designs, interleaved rounds on one machine.

usage: bench/python_batch.py [N] [ROUNDS]   (defaults 8000 designs, 6 rounds)

Needs the package installed (`pip install ./python`) and target/release/fivebar. The designs
are scripts/random-designs N 5 (uniform over the paper's Case C bounds). Prints each round's
wall time of the command (`batch --quiet --out`, process start and CSV writing included) and of
the Python call (rows of dicts in, columns of numpy arrays out), wall and CPU time (user + system,
of the child process and of this process), and the medians' ratios. The order alternates between
rounds, so that neither always runs on a warmer machine; the first round warms both (the table
cache, pandas' import), and is not counted.
"""
import csv
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import fivebar

root = Path(__file__).resolve().parents[1]
n = int(sys.argv[1]) if len(sys.argv) > 1 else 8000
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 6
with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "designs.csv"
    path.write_text(subprocess.run([sys.executable, str(root / "scripts" / "random-designs"), str(n), "5"],
                                   capture_output=True, text=True, check=True).stdout)
    with open(path) as f:
        rows = [{k: (v if k == "name" or k.endswith("motor") else float(v)) for k, v in r.items()}
                for r in csv.DictReader(f)]
    cli_t, py_t, cli_c, py_c = [], [], [], []

    def cpu(who):
        r = resource.getrusage(who)
        return r.ru_utime + r.ru_stime

    def run_cli():
        t, c = time.perf_counter(), cpu(resource.RUSAGE_CHILDREN)
        subprocess.run([str(root / "target" / "release" / "fivebar"), "batch", "--quiet", "--out",
                        str(Path(tmp) / "out.csv"), str(path)], check=True, cwd=root)
        cli_t.append(time.perf_counter() - t)
        cli_c.append(cpu(resource.RUSAGE_CHILDREN) - c)

    def run_py():
        t, c = time.perf_counter(), cpu(resource.RUSAGE_SELF)
        cols = fivebar.batch(rows, as_frame=False)
        py_t.append(time.perf_counter() - t)
        py_c.append(cpu(resource.RUSAGE_SELF) - c)
        return cols

    for k in range(rounds + 1):
        if k % 2 == 0:
            run_cli()
            cols = run_py()
        else:
            cols = run_py()
            run_cli()
        label = "warm-up" if k == 0 else f"round {k}"
        print(f"{label}: fivebar batch {cli_t[-1]:.2f} s ({cli_c[-1]:.2f} s CPU),"
              f" fivebar.batch {py_t[-1]:.2f} s ({py_c[-1]:.2f} s CPU)", flush=True)
    assert len(cols["cost"]) == n
    med = lambda v: statistics.median(v[1:])
    c, p = med(cli_t), med(py_t)
    print(f"{n} designs, medians of {rounds}: fivebar batch {c:.2f} s ({n / c:.0f}/s), fivebar.batch"
          f" {p:.2f} s ({n / p:.0f}/s); fivebar.batch / fivebar batch = {p / c:.3f} wall,"
          f" {med(py_c) / med(cli_c):.3f} CPU")
