"""Where the vehicle data files live, and strict loading of them.

The files under the top-level ``models/`` folder of the checkout are installed as the package
``ghv_casadi.models`` (see ``pyproject.toml``), so a non-editable install finds them through
:mod:`importlib` (the package's search location).  Running from a checkout without installing falls back to the folder
beside the package.
"""
import importlib.util
import json
import math
from pathlib import Path

from ..errors import DataFileError


def _root(sub):
    # the data folders are namespace packages (no __init__.py): take the spec's search location
    spec = importlib.util.find_spec(f"ghv_casadi.{sub}")
    if spec is not None and spec.submodule_search_locations:
        for location in spec.submodule_search_locations:
            if Path(location).is_dir():
                return Path(location)
    return Path(__file__).resolve().parents[2] / sub


def models_dir() -> Path:
    """The folder holding the vehicle data (``models/`` of the checkout)."""
    return _root("models")


def ocp_dir() -> Path:
    """The folder holding the optimal-control problem files (``ocp/`` of the checkout)."""
    return _root("ocp")


def scenarios_dir() -> Path:
    """The folder holding the simulation scenario files (``scenarios/`` of the checkout)."""
    return _root("scenarios")


def resolve_in(path, folder):
    """``path`` as given, or, when no such file exists, the file of that name in ``folder`` (a shipped
    problem, scenario or table found by its bare name)."""
    path = Path(path)
    if not path.exists() and (Path(folder) / path).is_file():
        return Path(folder) / path
    return path


def load_json(path):
    """Read a data file; a syntax error becomes a :class:`DataFileError` naming the file."""
    from .files import MAX_DEPTH, _bracket_depth
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise DataFileError(path, "<file>", "file not found") from None
    except IsADirectoryError:
        raise DataFileError(path, "<file>", "a folder, not a file") from None
    except UnicodeDecodeError as exc:
        raise DataFileError(path, "<file>", f"not UTF-8 text (byte {exc.start})") from None
    if _bracket_depth(text) > MAX_DEPTH:     # JSON nests only by brackets: this bounds its depth
        raise DataFileError(path, "<file>", f"nested more than {MAX_DEPTH} levels deep (objects or arrays)")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataFileError(path, f"<line {exc.lineno}>", f"invalid JSON: {exc.msg}") from None


def require(doc, key, path, kind=None):
    """Return ``doc[key]`` or raise :class:`DataFileError` naming ``path`` and ``key``."""
    if not isinstance(doc, dict) or key not in doc:
        raise DataFileError(path, key, "missing")
    value = doc[key]
    if kind is not None and not isinstance(value, kind):
        raise DataFileError(path, key, f"expected {getattr(kind, '__name__', kind)}, "
                            f"got {type(value).__name__}")
    return value


def number(doc, key, path):
    """A finite number at ``doc[key]``."""
    value = require(doc, key, path)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise DataFileError(path, key, f"expected a finite number, got {value!r}")
    return float(value)


def numbers(doc, key, path, length=None):
    """A list of finite numbers at ``doc[key]`` (of ``length`` if given)."""
    value = require(doc, key, path, list)
    if length is not None and len(value) != length:
        raise DataFileError(path, key, f"expected {length} numbers, got {len(value)}")
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise DataFileError(path, f"{key}[{i}]", f"expected a finite number, got {v!r}")
    return [float(v) for v in value]
