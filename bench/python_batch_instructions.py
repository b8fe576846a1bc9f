#!/usr/bin/env python3
"""The work of one `fivebar.batch` call, for instruction counts against the `fivebar batch` process.

usage (1000 designs from `scripts/random-designs 1000 5 > d.csv`, one thread each, in a directory
whose Stage-1 table cache both have already written):

    valgrind --tool=callgrind target/release/fivebar batch --threads 1 --quiet --out o.csv d.csv
    BATCH=1 valgrind --tool=callgrind python bench/python_batch_instructions.py d.csv
    BATCH=0 valgrind --tool=callgrind python bench/python_batch_instructions.py d.csv

The call's instructions are the BATCH=1 run's minus the BATCH=0 run's (the interpreter, the
imports and reading the CSV into dicts, which both do); the table's load is inside the call, as
it is inside the command.
"""
import csv
import os
import sys

import numpy as np
import pandas  # noqa: F401  (imported by batch's DataFrame check; here outside the difference)

import fivebar

with open(sys.argv[1]) as f:
    rows = [{k: (v if k == "name" or k.endswith("motor") else float(v)) for k, v in r.items()}
            for r in csv.DictReader(f)]
if os.environ.get("BATCH") == "1":
    cols = fivebar.batch(rows, threads=1, as_frame=False)
    print(len(cols["cost"]), float(np.nansum(cols["cost"])))
else:
    print(len(rows))
