"""Reading the project's TOML files (problems, scenarios, Monte Carlo studies): a regular UTF-8
text file of at most :data:`MAX_FILE_BYTES`, nested at most 64 levels, read into plain dicts; every
error a :class:`ProblemFileError` naming the file, the key and the reason.  :class:`TomlReader`
also checks keys, tables, numbers and quantities with units (converted to library units).
"""
import tomllib
from pathlib import Path

import numpy as np

from ..core.files import load_toml_text
from ..errors import DataFileError, GHVInputError
from ..units import UNITS


class ProblemFileError(DataFileError):
    """A malformed problem file; the message names the file, the key and the reason."""


#: the largest problem file read (the shipped ones are under 5 kB)
MAX_FILE_BYTES = 1_000_000


class TomlReader:
    """Reads one file: errors name the file, the key and the reason."""

    def __init__(self, path):
        self.path = Path(path)

    def read(self):
        """The TOML document: a regular UTF-8 text file of at most :data:`MAX_FILE_BYTES`."""
        if not self.path.exists():
            self.fail("<file>", "file not found")
        if not self.path.is_file():
            self.fail("<file>", "not a regular file (a problem file is a TOML text file)")
        size = self.path.stat().st_size
        if size > MAX_FILE_BYTES:
            self.fail("<file>", f"{size:,} bytes: larger than a problem file can be ({MAX_FILE_BYTES:,} bytes)")
        raw = self.path.read_bytes()
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            self.fail("<file>", f"not UTF-8 text (byte {exc.start}); TOML files are UTF-8")
        if "\x00" in text:
            self.fail("<file>", "binary data (a NUL byte); TOML files are text")
        try:
            return load_toml_text(text, str(self.path))
        except tomllib.TOMLDecodeError as exc:
            self.fail("<syntax>", str(exc))
        except GHVInputError as exc:
            self.fail("<file>", str(exc).partition(": ")[2])

    def build(self, keys, cls, *args, **kw):
        """``cls(*args, **kw)``: the class validates its arguments itself, and its error ``"field:
        reason"`` is reported here at the file's key ``keys(field)``."""
        try:
            return cls(*args, **kw)
        except ProblemFileError:
            raise
        except GHVInputError as exc:
            field, sep, reason = str(exc).partition(": ")
            if not sep:
                field, reason = "", str(exc)
            raise ProblemFileError(self.path, keys(field), reason) from None

    def fail(self, key, reason):
        raise ProblemFileError(self.path, key, reason)

    def table(self, value, where):
        """``value`` if it is a TOML table, else the error naming ``where``."""
        if not isinstance(value, dict):
            self.fail(where, f"expected a table, got {type(value).__name__}")
        return value

    def check_keys(self, table, allowed, where):
        if not isinstance(table, dict):
            self.fail(where, f"expected a table, got {type(table).__name__}")
        for k in table:
            if k not in allowed:
                self.fail(f"{where}.{k}" if where else k, f"unknown key; valid: {', '.join(sorted(allowed))}")

    def convert(self, value, unit, lib_unit, key, allow_list=False):
        if unit is not None and not isinstance(unit, str):
            self.fail(key, f"unit: expected a string, got {unit!r}")
        if unit is None:
            self.fail(key, f"missing unit (the value is in {lib_unit!r}; give unit = ...)")
        table = UNITS.get(lib_unit, {lib_unit: 1.0})
        if unit not in table:
            self.fail(key, f"unit {unit!r} does not fit {lib_unit!r}; use one of {', '.join(u for u in table if u)}")
        f = table[unit]
        if isinstance(value, list):
            if not allow_list:
                self.fail(key, f"expected a number, got a list {value!r}")
            return [self.number(v, key) * f for v in value]
        return self.number(value, key) * f

    def number(self, v, key):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            self.fail(key, f"expected a finite number, got {v!r}")
        return float(v)

    def bound(self, entry, lib_unit, key, allow_guess=False):
        """``{value}`` or ``{lower, upper}`` -> (lo, hi) in library units (and the guess)."""
        allowed = {"value", "lower", "upper", "unit"} | ({"guess"} if allow_guess else set())
        self.check_keys(entry, allowed, key)
        unit = entry.get("unit")
        if lib_unit == "-" and unit is None:
            unit = "-"

        def conv(k):
            return self.convert(entry[k], unit, lib_unit, f"{key}.{k}")

        if "value" in entry:
            if "lower" in entry or "upper" in entry:
                self.fail(key, "give value, or lower/upper, not both")
            v = conv("value")
            out = (v, v)
        else:
            if "lower" not in entry and "upper" not in entry and "guess" not in entry:
                self.fail(key, "give value, lower or upper")
            lo = conv("lower") if "lower" in entry else -np.inf
            hi = conv("upper") if "upper" in entry else np.inf
            if lo > hi:
                self.fail(key, f"lower bound {entry['lower']} > upper bound {entry['upper']}")
            out = (lo, hi)
        if allow_guess:
            return out, (conv("guess") if "guess" in entry else None)
        return out
