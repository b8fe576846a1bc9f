"""Shared fixtures: the repository, the ``fivebar`` binary the module is compared with, and a
runner for it. The binary is ``$FIVEBAR_BIN`` or ``target/release/fivebar`` of the repository
(``cargo build --release``; ``.ci/run`` builds it before these tests)."""

import csv
import io
import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli():
    exe = Path(os.environ.get("FIVEBAR_BIN", ROOT / "target" / "release" / "fivebar"))
    if not exe.is_file():
        pytest.fail(f"{exe}: no fivebar binary (cargo build --release, or set FIVEBAR_BIN)")

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], cwd=ROOT, capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"fivebar {' '.join(map(str, args))}: {p.stderr}")
        return p

    return run


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    # The Stage-1 table's cache (results/cache) is relative to the working directory, as for
    # the command line: share the repository's.
    monkeypatch.chdir(ROOT)


def csv_columns(text: str):
    rows = list(csv.reader(io.StringIO(text)))
    return {h: [r[k] for r in rows[1:]] for k, h in enumerate(rows[0])}


def cli_json(cli, *args):
    return json.loads(cli(*args).stdout)
