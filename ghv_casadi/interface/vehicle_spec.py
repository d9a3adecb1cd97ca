"""One vehicle spec for every file and command: a model name and its builder's options.

Problem, scenario and Monte Carlo files name their vehicle the same way::

    model = "ghv"                        # a built-in vehicle, module:function, or path/to/file.py:function
                                         # (a path relative to the file)
    options = { eom = "flat", propulsion = { model = "tm102610" } }

(``[problem] model`` with ``[problem.options]``; ``[scenario] model`` with ``options``;
``[montecarlo] model`` with ``options``.)  The options are the vehicle builder's own keyword
arguments; this module knows none of them.  Their values are read generically: numbers, strings,
booleans, lists of numbers (passed as tuples), ``{ value, unit }`` tables (converted to the library
unit of their unit), nested tables (a dict of options, read the same way), and ``"file:PATH"``
strings (a file relative to the file that names it, which must exist).  A vehicle refuses an
option it does not take, and its error is reported at the option's key.

At the command line the same options are given by ``--option KEY=VALUE`` (repeated; a dotted KEY
sets a nested option, VALUE is read as TOML, a bare word as a string), see :func:`parse_cli_option`.
"""
import tomllib
import warnings
from pathlib import Path

from ..errors import GHVDeprecationWarning, GHVInputError, VehicleOptionError
from ..units import UNITS
from .toml_reader import ProblemFileError, TomlReader


def model_name(name, base):
    """``name`` with a relative ``path/to/file.py`` made relative to the folder ``base`` (a file's
    folder; the working directory at the command line)."""
    where, sep, func = name.rpartition(":")
    if sep and where.endswith(".py") and not Path(where).is_absolute():
        return f"{Path(base) / where}:{func}"
    return name


def read_options(r, table, where, base):
    """The builder options of a file's ``options`` table ``table`` (at key ``where``), read as the
    module docstring says; ``base``: the folder ``file:`` paths are relative to."""
    r.table(table, where)
    out = {}
    for k, v in table.items():
        key = f"{where}.{k}"
        if isinstance(v, dict) and ("value" in v or "unit" in v):
            r.check_keys(v, {"value", "unit"}, key)
            lib = next((lib for lib, units in UNITS.items() if v.get("unit") in units), None)
            if lib is None:
                known = ", ".join(u for t in UNITS.values() for u in t if u)
                r.fail(key, f"unit {v.get('unit')!r} is not known; give value and a unit ({known})")
            out[k] = r.convert(v.get("value"), v.get("unit"), lib, key, allow_list=True)
        elif isinstance(v, dict):
            out[k] = read_options(r, v, key, base)
        elif isinstance(v, list):
            out[k] = tuple(x if isinstance(x, str) else r.number(x, f"{key}[{i}]") for i, x in enumerate(v))
        elif isinstance(v, str):
            out[k] = _file_option(r, v, key, base)
        elif isinstance(v, bool):
            out[k] = v
        else:
            out[k] = r.number(v, key)
    return out


def _file_option(r, value, key, base):
    if not value.startswith("file:"):
        return value
    f = Path(value[5:])
    f = f if f.is_absolute() else Path(base) / f
    if not f.is_file():
        r.fail(key, f"no file {str(f)!r}")
    return f"file:{f}"


def deprecated(r, table, aliases, where):
    """Options given by a file's former keys: ``aliases`` maps each former key of ``table`` to its
    option name.  Each one found gives a :class:`~ghv_casadi.errors.GHVDeprecationWarning` naming
    its new spelling; returns ``({option: raw value}, {option: the former key})``."""
    found, keys = {}, {}
    for old, option in aliases.items():
        if old in table:
            warnings.warn(f"{r.path}: '{where}.{old}' is deprecated; write it as '{where}.options.{option}' "
                          "(docs/cli.md#vehicle-options)", GHVDeprecationWarning, stacklevel=2)
            found[option], keys[option] = table[old], f"{where}.{old}"
    return found, keys


def refused_option(exc, options):
    """(option, reason) when the builder's error ``exc`` is about one of the ``options`` given (a
    :class:`~ghv_casadi.errors.VehicleOptionError`, or its own ``"option: reason"``), else None."""
    if isinstance(exc, VehicleOptionError):
        return exc.option, exc.reason
    option, _, reason = str(exc).partition(": ")
    return (option, reason) if reason and option.partition(".")[0] in options else None


def build(r, name, options, model_key, option_keys=None, options_key="options", cached=False):
    """The model ``name`` built with ``options``; a refused option (a
    :class:`~ghv_casadi.errors.VehicleOptionError`, or the builder's error ``"option: reason"`` for
    an option given) is reported at its key (``option_keys[option]``, else
    ``<options_key>.<option>``), any other error at ``model_key``.
    ``cached``: once per process for each name and options (:func:`ghv_casadi.vehicles.build_cached`)."""
    from ..vehicles import build as build_vehicle
    from ..vehicles import build_cached
    option_keys = option_keys or {}
    name = model_name(name, r.path.parent)
    try:
        return build_cached(name, options) if cached else build_vehicle(name, **options)
    except GHVInputError as exc:
        refused = refused_option(exc, options)
        if refused is None:
            r.fail(model_key, str(exc))
        option, reason = refused
        top = option.partition(".")[0]
        key = option_keys.get(top, f"{options_key}.{top}")
        r.fail(key + option[len(top):], reason)


def merged(base, override):
    """``base`` with ``override`` laid over it, nested tables key by key (the command line's options
    over a file's: ``{'propulsion': {'model': ...}}`` keeps the file's other propulsion options); a
    None in ``override`` is an option not given (the base's stays)."""
    out = dict(base)
    for k, v in override.items():
        if v is None:
            continue
        out[k] = merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


class _CommandLine(TomlReader):
    """The reader of ``--option`` values: its errors name the flag, not a file."""

    def __init__(self):
        super().__init__(".")

    def fail(self, key, reason):
        raise GHVInputError(f"--option {key.removeprefix('.')}: {reason}")


def parse_cli_option(text, options=None):
    """``KEY=VALUE`` from ``--option`` into ``options`` (a dict, returned): a dotted key sets a
    nested option (``propulsion.model=tm102610``); VALUE is TOML (``3``, ``true``, ``[1, 2]``,
    ``{ value = 450, unit = "s" }``) or else a bare string; ``file:PATH`` is relative to the working
    directory.  Setting one option twice with different values is an error."""
    options = {} if options is None else options
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or any(not part.strip() for part in key.split(".")):
        raise GHVInputError(f"--option: expected KEY=VALUE (e.g. eom=spherical), got {text!r}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    parts = [p.strip() for p in key.split(".")]
    value = read_options(_CommandLine(), {parts[-1]: value}, "." + ".".join(parts[:-1]) if parts[:-1] else "",
                         Path.cwd())[parts[-1]]
    node = options
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise GHVInputError(f"--option {key}: {'.'.join(parts[:-1])} is already set to a value, not a table")
    if parts[-1] in node and node[parts[-1]] != value:
        raise GHVInputError(f"--option {key}: set twice ({node[parts[-1]]!r} and {value!r})")
    node[parts[-1]] = value
    return options


__all__ = ["model_name", "read_options", "deprecated", "refused_option", "build", "merged", "parse_cli_option",
           "ProblemFileError"]
