"""Reading back a solution file ``ghv optimize -o`` wrote (``.csv`` or ``.json``: the dense samples of
every phase, :func:`~ghv_casadi.interface.export.solution_table`), as the trajectory guess of a phase
of another problem (``[[phase]] guess = { file = "ascent.csv", phase = "corridor" }``): a later
problem that contains the pieces of earlier ones starts from their solutions.

The columns are the edge names (``altitude_ft``, ``gamma_deg``, ``time_s``, ``phase``): each state and
control of the guessed phase's model is taken, converted back to library units, where the file's
phase has a value for it at every sample (a column of another phase's model is left out).  The file
carries no fingerprint: a guess only starts the solver, and a stale one costs iterations, not
correctness.
"""
import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from ..optimal_control.problem import TrajectoryGuess

#: the largest solution file read as a guess (a 10-phase mission's CSV is ~2 MB)
MAX_SOLUTION_BYTES = 50_000_000


class SolutionFileError(ValueError):
    """A solution file that cannot serve as a guess; the message says why."""


def read_table(path):
    """(columns, rows) of a solution file (``.csv`` or ``.json``); raises :class:`SolutionFileError`."""
    path = Path(path)
    if not path.is_file():
        raise SolutionFileError(f"{path}: {'not a regular file' if path.exists() else 'file not found'}")
    if path.stat().st_size > MAX_SOLUTION_BYTES:
        raise SolutionFileError(f"{path}: larger than {MAX_SOLUTION_BYTES:,} bytes")
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".json"):
        raise SolutionFileError(f"{path}: expected a .csv or .json file of 'ghv optimize -o', got {suffix or 'none'}")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SolutionFileError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    if suffix == ".json":
        try:
            doc = json.loads(text)
        except ValueError as exc:
            raise SolutionFileError(f"{path}: not JSON ({exc})") from None
        if not (isinstance(doc, dict) and isinstance(doc.get("columns"), list) and isinstance(doc.get("rows"), list)):
            raise SolutionFileError(f"{path}: no 'columns' and 'rows' (not a solution written by ghv optimize)")
        return [str(c) for c in doc["columns"]], doc["rows"]
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise SolutionFileError(f"{path}: empty")
    return rows[0], rows[1:]


def _number(v):
    if v is None or v == "":
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        return math.nan
    return x


def trajectory_guess(path, phase_name, model):
    """:class:`~ghv_casadi.optimal_control.problem.TrajectoryGuess` of ``model``'s states and controls
    from the samples of phase ``phase_name`` in a solution file (see the module docstring)."""
    columns, rows = read_table(path)
    for need in ("time_s", "phase"):
        if need not in columns:
            raise SolutionFileError(f"{path}: no column {need!r} (not a solution written by ghv optimize)")
    it, ip = columns.index("time_s"), columns.index("phase")
    mine = [r for r in rows if isinstance(r, list) and len(r) == len(columns) and r[ip] == phase_name]
    if len(mine) < 2:
        names = sorted({str(r[ip]) for r in rows if isinstance(r, list) and len(r) == len(columns)})
        raise SolutionFileError(f"{path}: no samples of a phase {phase_name!r}; its phases: "
                                f"{', '.join(names) or 'none'}")
    t = np.array([_number(r[it]) for r in mine], dtype=float)
    found = {}
    for kind, table in (("states", model.states), ("controls", model.controls)):
        found[kind] = {}
        for s in table:
            col, factor = s.edge()
            if col not in columns:
                continue
            ic = columns.index(col)
            vals = [_number(r[ic]) for r in mine]
            if any(v is None for v in vals):
                continue                                      # a column of another phase's model
            v = np.array(vals, dtype=float)
            if not np.all(np.isfinite(v)):
                raise SolutionFileError(f"{path}: column {col!r} of phase {phase_name!r} has a value that is not a "
                                        "finite number")
            found[kind][s.name] = v / factor
    if not found["states"]:
        raise SolutionFileError(f"{path}: phase {phase_name!r} has none of this phase's states "
                                f"({', '.join(model.states.names)})")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0) or t[-1] <= t[0]:
        raise SolutionFileError(f"{path}: the times of phase {phase_name!r} are not finite and increasing")
    return TrajectoryGuess(t, found["states"], found["controls"], source=str(path))
