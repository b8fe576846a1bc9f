"""Type stubs of the Rust half of ``fivebar`` (python/src/lib.rs). Use the functions of
``fivebar`` itself; these hand back the command line's text (JSON, CSV) or, for the batches,
the values of ``fivebar batch``'s CSV columns."""

from typing import Any, List, Optional, Tuple, Union

#: A result column: (name, kind, values); kind ``count``, ``number`` or ``flag`` with the bytes
#: of a little-endian int64, float64 (NaN for an empty cell) or bool array, or ``text`` with a
#: list of str.
Column = Tuple[str, str, Union[bytes, List[str]]]

__version__: str

def evaluate(
    *,
    design_json: Optional[str] = None,
    path: Optional[str] = None,
    physics: str = "strict",
    lambda_distance: float = 0.55,
    energy: str = "mechanical",
    audit_timestep: bool = False,
    trajectory: bool = False,
) -> Tuple[str, Optional[str]]:
    """(the JSON of ``evaluate --json``, the CSV of ``evaluate --trajectory`` if asked for)."""

def batch(
    *,
    header: Optional[List[str]] = None,
    rows: Optional[List[List[Any]]] = None,
    designs_json: Optional[List[str]] = None,
    names: Optional[List[str]] = None,
    origin: str = "designs",
    threads: Optional[int] = None,
    physics: str = "strict",
    lambda_distance: float = 0.55,
    energy: str = "mechanical",
    audit_timestep: bool = False,
) -> List[Column]:
    """The result columns of ``fivebar batch`` of a table (``header`` and ``rows`` of cells,
    read as a designs CSV with those cells) or of design-file JSON texts."""

def actuator_table_json() -> str:
    """The reference Stage-1 table's rows as JSON."""

def actuator_json(motor: str, gear_ratio: float) -> str:
    """One row of the table, as a design with ``motor`` at ``gear_ratio`` resolves it, as JSON."""

def space_names(case: str = "C") -> List[str]:
    """The free variables of ``case``'s search space, in column order."""

def batch_array(
    x: List[List[float]],
    *,
    case: str = "C",
    bounds: str = "paper",
    threads: Optional[int] = None,
    physics: str = "strict",
    lambda_distance: float = 0.55,
    energy: str = "mechanical",
    audit_timestep: bool = False,
) -> List[Column]:
    """The result columns of the normalised points ``x`` of ``case``'s search space."""

def toml_to_json(text: str) -> str:
    """A TOML text as JSON."""

def run_search(
    kind: str,
    keys_json: str,
    *,
    out: Optional[str] = None,
    resume: Optional[str] = None,
    reference: bool = False,
    threads: Optional[int] = None,
    quiet: bool = False,
    again: str = "",
) -> str:
    """Start (``out``) or continue (``resume``) an ``optimize`` or ``front`` run from its
    configuration keys (JSON); returns the run directory."""

def robustness_study(
    designs: List[str],
    *,
    out: Optional[str] = None,
    samples: int = 1000,
    seed: int = 1,
    perturb: Optional[str] = None,
    lambda_distance: float = 0.55,
    energy: str = "mechanical",
    threads: Optional[int] = None,
    quiet: bool = False,
) -> str:
    """Run a robustness study of design files; returns its directory."""

def decode_json(x: List[float], *, case: str = "C", bounds: str = "paper") -> str:
    """The design file, as JSON, of a normalised point of ``case``'s search space."""
