#!/usr/bin/env python3
"""fivebar.batch against `fivebar batch` on the same designs, interleaved rounds on one machine.

usage: bench/python_batch.py [N] [ROUNDS]   (defaults 8000 designs, 4 rounds)

Needs the package installed (`pip install ./python`) and target/release/fivebar. The designs
are scripts/random-designs N 5 (uniform over the paper's Case C bounds). Prints each round's
wall time of the command (`batch --quiet --out`, process start and CSV writing included) and of
the Python call (rows of dicts in, columns of numpy arrays out), and the medians' ratio.
"""
import csv
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import fivebar

root = Path(__file__).resolve().parents[1]
n = int(sys.argv[1]) if len(sys.argv) > 1 else 8000
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 4
with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "designs.csv"
    path.write_text(subprocess.run([sys.executable, str(root / "scripts" / "random-designs"), str(n), "5"],
                                   capture_output=True, text=True, check=True).stdout)
    with open(path) as f:
        rows = [{k: (v if k == "name" or k.endswith("motor") else float(v)) for k, v in r.items()}
                for r in csv.DictReader(f)]
    cli_t, py_t = [], []
    def run_cli():
        t = time.perf_counter()
        subprocess.run([str(root / "target" / "release" / "fivebar"), "batch", "--quiet", "--out",
                        str(Path(tmp) / "out.csv"), str(path)], check=True, cwd=root)
        cli_t.append(time.perf_counter() - t)

    def run_py():
        t = time.perf_counter()
        cols = fivebar.batch(rows, as_frame=False)
        py_t.append(time.perf_counter() - t)
        return cols

    for k in range(rounds):
        # Alternate which goes first, so that neither always runs on a warmer machine.
        if k % 2 == 0:
            run_cli()
            cols = run_py()
        else:
            cols = run_py()
            run_cli()
        print(f"round {k + 1}: fivebar batch {cli_t[-1]:.2f} s, fivebar.batch {py_t[-1]:.2f} s", flush=True)
    assert len(cols["cost"]) == n
    c, p = statistics.median(cli_t), statistics.median(py_t)
    print(f"{n} designs, medians: fivebar batch {c:.2f} s ({n / c:.0f}/s), fivebar.batch {p:.2f} s"
          f" ({n / p:.0f}/s); fivebar.batch / fivebar batch = {p / c:.3f}")
