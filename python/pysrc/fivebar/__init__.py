"""fivebar from Python: the audited jump evaluator, batch evaluation and the Stage-1 actuator table.

Every function runs the code the ``fivebar`` command runs, so that its figures are the command
line's bit for bit: ``evaluate`` returns what ``fivebar evaluate --json`` prints, ``batch`` the
columns of ``fivebar batch``'s CSV. Simulations run in Rust with the GIL released. Bad arguments
raise ``ValueError`` with the one-line message the command line prints; a design that fails
inside ``batch`` is a row with its reason, never an exception.

Ctrl-C raises ``KeyboardInterrupt`` within about a second from every call; the module installs
no signal handler, so Python's stays as it was. An interrupted ``batch`` returns nothing, an
interrupted ``robustness`` writes nothing, and an interrupted ``optimize`` or ``front`` keeps
its checkpoint (``resume=`` continues it).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from collections import abc
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _fivebar

__all__ = [
    "evaluate",
    "batch",
    "actuator_table",
    "actuator",
    "optimize",
    "front",
    "robustness",
    "load_run",
    "Run",
    "SPACE",
    "space",
    "decode",
    "__version__",
]
__version__: str = _fivebar.__version__

#: The 13 variables of the search space, in the columns' order of an array of designs.
SPACE: List[str] = list(_fivebar.space_names("C"))


def decode(x: Sequence[float], *, case: str = "C", bounds: str = "paper") -> Dict[str, Any]:
    """The design (a dict with the design file's keys) of the normalised point ``x`` of
    ``case``'s search space, decoded as the searches and :func:`batch` decode it."""
    return json.loads(_fivebar.decode_json([float(v) for v in x], case=case, bounds=bounds))


def space(case: str = "C") -> List[str]:
    """The free variables of ``case``'s search space, in the columns' order of an array of
    designs (Case C: :data:`SPACE`)."""
    return list(_fivebar.space_names(case))

Design = Union[Mapping[str, Any], str, "os.PathLike[str]"]

#: Result columns counted in floats by the Rust half that are counts (int64) here.
_INT_COLUMNS = {"overdriven_steps_left", "overdriven_steps_right"}


def _scoring(physics: str, lambda_distance: float, energy: str, audit_timestep: bool) -> dict:
    if not isinstance(physics, str):
        raise ValueError(f"physics must be a string, not {type(physics).__name__}")
    if not isinstance(energy, str):
        raise ValueError(f"energy must be a string, not {type(energy).__name__}")
    return dict(
        physics=physics,
        lambda_distance=float(lambda_distance),
        energy=energy,
        audit_timestep=bool(audit_timestep),
    )


def _columns(text: str) -> Dict[str, List[str]]:
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    return {h: [r[k] for r in body] for k, h in enumerate(header)}


def _result_columns(cols: Sequence[Any]) -> Dict[str, np.ndarray]:
    """``batch``'s result columns from the Rust half's (name, kind, values): ``count``,
    ``number`` and ``flag`` values come as the bytes of int64, float64 and bool arrays, ``text``
    as a list of str. The overdriven-steps columns, counted in floats in Rust, become int64."""
    dtypes = {"count": "<i8", "number": "<f8", "flag": np.bool_}
    out: Dict[str, np.ndarray] = {}
    for name, kind, values in cols:
        if kind == "text":
            out[name] = np.array(values, dtype=object)
        else:
            a = np.frombuffer(values, dtype=dtypes[kind])
            out[name] = a.astype(np.int64) if name in _INT_COLUMNS else a.copy()
    return out


def _design_json(design: Mapping[str, Any], origin: str) -> str:
    """A nested design dict as the JSON the Rust half reads. A non-finite number is a ValueError
    naming ``origin`` and the key path (``design: legs.l1 is nan: …``), as is a value JSON
    cannot hold; numpy scalars count as the numbers they are."""

    def walk(d: Mapping[str, Any], path: tuple) -> None:
        for k, v in d.items():
            where = ".".join(map(str, path + (k,)))
            if isinstance(v, abc.Mapping):
                walk(v, path + (k,))
            elif isinstance(v, (float, np.floating)) and not math.isfinite(v):
                raise ValueError(f"{origin}: {where} is {v}: a design value must be a finite number")
            elif not isinstance(v, (str, bool, int, float, np.generic, type(None))):
                raise ValueError(
                    f"{origin}: {where} is a {type(v).__name__} ({v!r}): a design value is a number or a string"
                )

    walk(design, ())

    def scalar(v: Any) -> Any:
        if isinstance(v, np.generic):
            return v.item()
        raise ValueError(f"{origin}: a value of type {type(v).__name__} is no design value")

    return json.dumps(design, default=scalar, allow_nan=False)


def _is_path(design: Any) -> bool:
    return isinstance(design, (str, os.PathLike))


def evaluate(
    design: Design,
    *,
    physics: str = "strict",
    lambda_distance: float = 0.55,
    audit_timestep: bool = False,
    trajectory: bool = False,
    energy: str = "mechanical",
) -> Dict[str, Any]:
    """Simulate one design for one jump.

    ``design`` is a dict with the design file's keys (``{"legs": {...}, "controller": {...},
    "actuator": {"left": {...}, "right": {...}}}``) or the path of a design file (TOML, or JSON
    with a ``.json`` extension). Returns the object ``fivebar evaluate --json`` prints, as a dict;
    with ``trajectory=True`` it also holds ``"trajectory"``, the columns of ``evaluate
    --trajectory``'s CSV as numpy arrays (``phase`` as strings).
    """
    kw = _scoring(physics, lambda_distance, energy, audit_timestep)
    if _is_path(design):
        out, traj = _fivebar.evaluate(path=os.fspath(design), trajectory=bool(trajectory), **kw)
    elif isinstance(design, abc.Mapping):
        out, traj = _fivebar.evaluate(
            design_json=_design_json(design, "design"), trajectory=bool(trajectory), **kw
        )
    else:
        raise ValueError(
            f"a design is a dict with the design file's keys or a path, not {type(design).__name__}"
        )
    result = json.loads(out)
    if traj is not None:
        cols = _columns(traj)
        result["trajectory"] = {
            k: (np.array(v, dtype=object) if k == "phase" else np.array([float(c) for c in v]))
            for k, v in cols.items()
        }
    return result


#: Cell types that are never a nested section (checked first: the ABC check is slow).
_SCALARS = (float, int, str, type(None), np.generic)


def _is_nested(d: Mapping[str, Any]) -> bool:
    return any(not isinstance(v, _SCALARS) and isinstance(v, abc.Mapping) for v in d.values())


def batch(
    designs: Any,
    *,
    threads: Optional[int] = None,
    physics: str = "strict",
    lambda_distance: float = 0.55,
    audit_timestep: bool = False,
    energy: str = "mechanical",
    as_frame: Optional[bool] = None,
    bounds: str = "paper",
    case: str = "C",
) -> Any:
    """Evaluate many designs in parallel (GIL released), in input order.

    ``designs`` is a list of dicts, each either flat with the batch CSV's column names (``l1``,
    ``left.motor``, ...; numbers as numbers) or nested as a design file, or a pandas DataFrame
    with those columns, or a 2-D numpy array whose rows are normalised points of a case's search
    space (``case``, default ``"C"``: the 13 variables :data:`SPACE`; B, A and nominal search
    fewer, :func:`space`), with ``bounds`` ``"paper"`` or ``"reference"``, decoded as every
    search decodes its candidates. Returns the columns of ``fivebar batch``'s CSV: a dict of numpy arrays,
    or a pandas DataFrame when pandas is installed (``as_frame`` forces either). A design that
    fails is a row with ``feasible`` False and its ``reason``.
    """
    kw = _scoring(physics, lambda_distance, energy, audit_timestep)
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
            raise ValueError(f"threads must be an integer, not {type(threads).__name__}")
        threads = int(threads)
        if threads < 1:
            raise ValueError(f"--threads {threads}: must be at least 1")
    frame_type = _pandas_frame()
    if isinstance(designs, np.ndarray):
        if designs.ndim != 2:
            raise ValueError(
                "an array of designs has one row per design and a column per variable of"
                f" case {case}'s search space, not {designs.ndim} dimensions"
            )
        out = _fivebar.batch_array(
            _float_rows(designs, case),
            case=case,
            bounds=bounds,
            threads=threads,
            **kw,
        )
    elif frame_type is not None and isinstance(designs, frame_type):
        header = [str(c) for c in designs.columns]
        rows = [list(r) for r in zip(*(designs[c].tolist() for c in designs.columns))]
        out = _fivebar.batch(header=header, rows=rows, origin="dataframe", threads=threads, **kw)
    else:
        if isinstance(designs, abc.Mapping) or _is_path(designs):
            raise ValueError("designs must be a list of dicts or a DataFrame")
        items = list(designs)
        if not items:
            raise ValueError("no designs: the list is empty")
        if not all(isinstance(d, abc.Mapping) for d in items):
            raise ValueError("every design must be a dict")
        if all(_is_nested(d) for d in items):
            names = [str(d.get("name", f"designs-{k + 1}")) for k, d in enumerate(items)]
            # A design the JSON cannot hold (a NaN, an object) is a row with its reason, as a
            # design the Rust half refuses is.
            jsons, invalid = [], []
            for i, d in enumerate(items):
                try:
                    jsons.append(_design_json({k: v for k, v in d.items() if k != "name"}, f"designs[{i}]"))
                except ValueError as e:
                    jsons.append("null")
                    invalid.append((i, str(e)))
            out = _fivebar.batch(
                designs_json=jsons, names=names, invalid=invalid, threads=threads, **kw
            )
        elif any(_is_nested(d) for d in items):
            raise ValueError("designs mix flat rows and nested design dicts")
        else:
            # Every key of any row, in first-seen order; a row without one has an empty cell.
            header = list(dict.fromkeys(k for d in items for k in d))
            rows = [list(map(d.get, header)) for d in items]
            out = _fivebar.batch(header=header, rows=rows, threads=threads, **kw)
    cols = _result_columns(out)
    if as_frame is None:
        as_frame = frame_type is not None
    if as_frame:
        import pandas as pd

        return pd.DataFrame(cols)
    return cols


def _float_rows(a: np.ndarray, case: str) -> List[List[float]]:
    """The rows of a 2-D array of normalised points as lists of floats. A cell that is not a
    real number (an object array's string, None or complex, a bool) is a ValueError naming its
    row and column; non-finite values are checked by the Rust half, with the variable's name."""
    if a.dtype.kind in "fiu":
        return a.astype(np.float64).tolist()
    for (r, c), v in np.ndenumerate(a):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ValueError(
                f"row {r}: column {c} is {v!r}: a normalised coordinate of case {case}'s search"
                " space must be a real number"
            )
    return a.astype(np.float64).tolist()


def _pandas_frame():
    try:
        import pandas as pd
    except ImportError:
        return None
    return pd.DataFrame


def actuator_table() -> List[Dict[str, Any]]:
    """The reference Stage-1 table's rows (``actuator_table.json``): one dict per motor and
    target ratio, with the selected gearbox, its mass, efficiency and torque limit."""
    return json.loads(_fivebar.actuator_table_json())


def actuator(motor: str, gear_ratio: float) -> Dict[str, Any]:
    """The Stage-1 row a design with ``motor`` at ``gear_ratio`` uses (the ratio rounded to the
    0.1 grid, stage2-jump.md §4.3)."""
    if not isinstance(motor, str):
        raise ValueError(f"motor must be a string, not {type(motor).__name__}")
    return json.loads(_fivebar.actuator_json(motor, float(gear_ratio)))


@dataclass
class Run:
    """The outputs of one run directory (``fivebar optimize`` or ``fivebar front``), as read by
    :func:`load_run`. A file the run has not written is ``None``."""

    #: The directory.
    dir: Path
    #: ``config.toml``: the run's configuration.
    config: Dict[str, Any]
    #: ``samples.csv``: every evaluation, as columns.
    samples: Optional[Dict[str, np.ndarray]]
    #: ``best.json`` (optimize): the reported design and its evaluation.
    best: Optional[Dict[str, Any]]
    #: ``front.csv`` (front): the checked front, as columns.
    front: Optional[Dict[str, np.ndarray]]
    #: ``generations.csv``: one row per generation, as columns.
    generations: Optional[Dict[str, np.ndarray]]


def _csv_file(path: Path) -> Optional[Dict[str, np.ndarray]]:
    """A CSV file as columns: numbers as float64 (NaN for empty cells), true/false as bool,
    anything else as strings."""
    if not path.is_file():
        return None
    out = {}
    for name, cells in _columns(path.read_text()).items():
        filled = [c for c in cells if c != ""]
        if filled and all(c in ("true", "false") for c in filled):
            out[name] = np.array([c == "true" for c in cells], dtype=bool)
            continue
        try:
            out[name] = np.array([float(c) if c != "" else math.nan for c in cells])
        except ValueError:
            out[name] = np.array(cells, dtype=object)
    return out


def load_run(dir: Union[str, "os.PathLike[str]"]) -> Run:
    """Read a run directory's outputs: its configuration, samples, best design, front and
    generations. Raises ``ValueError`` if ``dir`` is not a run directory (no config.toml)."""
    d = Path(dir)
    cfg = d / "config.toml"
    if not cfg.is_file():
        raise ValueError(f"{d}: not a run directory (no config.toml)")
    best = d / "best.json"
    return Run(
        dir=d,
        config=json.loads(_fivebar.toml_to_json(cfg.read_text())),
        samples=_csv_file(d / "samples.csv"),
        best=json.loads(best.read_text()) if best.is_file() else None,
        front=_csv_file(d / "front.csv"),
        generations=_csv_file(d / "generations.csv"),
    )


def _config_value(key: str, v: Any) -> Any:
    """A configuration value as JSON takes it; a non-finite number is refused, naming the key."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(float(v)):
            raise ValueError(f"{key}: {float(v)!r} is not a finite number")
        return float(v)
    if isinstance(v, str):
        return v
    raise ValueError(f"{key}: expected a number, a string or a bool, got {type(v).__name__}")


def _search(
    kind: str,
    out: Any,
    resume: Any,
    reference: bool,
    threads: Optional[int],
    quiet: bool,
    config: Mapping[str, Any],
) -> Run:
    keys = {k: _config_value(k, v) for k, v in config.items()}
    if out is not None and resume is not None:
        raise ValueError("give out= or resume=, not both")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))):
        raise ValueError(f"threads: expected a whole number, got {threads!r}")
    if not isinstance(quiet, bool):
        raise ValueError(f"quiet: give True or False, not {quiet!r}")
    call = [repr(os.fspath(out))] if out is not None else []
    if reference:
        call.append("preset='reference'")
    call += [f"{k}={v!r}" for k, v in keys.items()]
    again = f"fivebar.{kind}({', '.join(call)})"
    d = _fivebar.run_search(
        kind,
        json.dumps(keys),
        out=None if out is None else os.fspath(out),
        resume=None if resume is None else os.fspath(resume),
        reference=reference,
        threads=None if threads is None else int(threads),
        quiet=quiet,
        again=again,
    )
    return load_run(d)


def _preset(preset: Optional[str]) -> bool:
    if preset is None:
        return False
    if preset == "reference":
        return True
    raise ValueError(f"preset: expected 'reference', got {preset!r}")


def optimize(
    out: Any = None,
    *,
    resume: Any = None,
    preset: Optional[str] = None,
    threads: Optional[int] = None,
    quiet: bool = False,
    **config: Any,
) -> Run:
    """Run the co-design search (``fivebar optimize``) in this process into the run directory
    ``out``, or continue the run in ``resume``, and return its outputs (:func:`load_run`).
    ``config`` are the keys of the run's ``config.toml`` over the defaults of its case (or
    over the published set-up with ``preset="reference"``): ``fivebar.optimize("runs/c1",
    case="C", seed=1, max_evaluations=8000)``; a resumed run keeps its own configuration.
    ``threads`` and ``quiet`` are how it runs. The run is the command's: the same directory,
    checkpoint, lock, and resume from either side. Ctrl-C raises KeyboardInterrupt within about
    a second and keeps the checkpoint."""
    return _search("optimize", out, resume, _preset(preset), threads, quiet, config)


def front(
    out: Any = None,
    *,
    resume: Any = None,
    threads: Optional[int] = None,
    quiet: bool = False,
    **config: Any,
) -> Run:
    """Search the distance–energy front (``fivebar front``) in this process, as
    :func:`optimize` (``config`` are the keys of a front run's ``config.toml``:
    ``fivebar.front("runs/f1", case="B", max_evaluations=2000)``)."""
    return _search("front", out, resume, False, threads, quiet, config)


def robustness(
    designs: Any,
    out: Any = None,
    *,
    samples: int = 1000,
    seed: int = 1,
    perturb: Any = None,
    lambda_distance: float = 0.55,
    energy: str = "mechanical",
    threads: Optional[int] = None,
    quiet: bool = False,
) -> Path:
    """Run a robustness study (``fivebar robustness``) in this process on the design files
    ``designs`` (a path or a list of paths): ``samples`` perturbed models per design from
    ``seed``, with the uncertainties of the TOML file ``perturb`` (the defaults without one).
    Writes into ``out`` (or the first free default directory) and returns it; an interrupted
    study writes nothing."""
    if _is_path(designs):
        designs = [designs]
    for name, v in (("samples", samples), ("seed", seed)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ValueError(f"{name}: expected a whole number, got {v!r}")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))):
        raise ValueError(f"threads: expected a whole number, got {threads!r}")
    if not isinstance(quiet, bool):
        raise ValueError(f"quiet: give True or False, not {quiet!r}")
    d = _fivebar.robustness_study(
        [os.fspath(p) for p in designs],
        out=None if out is None else os.fspath(out),
        samples=int(samples),
        seed=int(seed),
        perturb=None if perturb is None else os.fspath(perturb),
        lambda_distance=float(_config_value("lambda_distance", lambda_distance)),
        energy=energy,
        threads=None if threads is None else int(threads),
        quiet=quiet,
    )
    return Path(d)