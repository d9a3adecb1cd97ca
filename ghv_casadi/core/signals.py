"""The one table of named signals a model reads.

Every state, control, parameter and output of a model is a :class:`Signal` with a unit, a nominal
scale (used to scale NLP variables), bounds and a description.  Vectors are built from names here,
so the NLP scaling, the LTI names and units, the exports, the CLI help and the plots all read the
same list.

Results are :class:`Table` s: rows of values in library units (angles in rad) whose columns are
Signals.  The edge -- files, JSON, the command line, the figures -- asks a table for
:meth:`Table.edge_columns` and :meth:`Table.edge_rows` (names with their units, angles in deg), so
the conversion is written once, here (:meth:`Signal.edge`), and no layer below the interface
formats a number.
"""
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import GHVInputError

GROUPS = ("longitudinal", "lateral", "engine", None)
ROLES = ("surface", "throttle", None)
#: the unit of a column of text (a status, a reason): no number, no unit in its name
TEXT = "text"


@dataclass(frozen=True)
class Signal:
    """A named scalar signal.

    Attributes
    ----------
    name : str
        Identifier, unique within its table.
    unit : str
        Unit of the value as stored inside the library (US customary, angles in rad).
    scale : float
        Nominal magnitude, for scaling optimisation variables.
    lower, upper : float
        Bounds (``-inf``/``inf`` when unbounded).
    description : str
        What the signal is, with its sign convention.
    group : {'longitudinal', 'lateral', 'engine'} or None
        The motion it belongs to: linear models are partitioned and modes grouped by it (None:
        both, e.g. an elevon that acts in pitch and roll, or neither, e.g. latitude).
    role : {'surface', 'throttle'} or None
        For controls: a control surface (deflection) or an engine throttle.  Trim minimises the
        surface deflections and explains a failure by the control that saturates.
    typical : float or None
        A typical perturbation size in the signal's unit, for ranking the states that dominate a
        mode (None: 0.1).
    """

    name: str
    unit: str
    scale: float
    lower: float
    upper: float
    description: str
    group: Literal["longitudinal", "lateral", "engine"] | None = None
    role: Literal["surface", "throttle"] | None = None
    typical: float | None = None

    def __post_init__(self):
        if self.group not in GROUPS:
            raise ValueError(f"signal {self.name}: group {self.group!r} is not one of {GROUPS}")
        if self.role not in ROLES:
            raise ValueError(f"signal {self.name}: role {self.role!r} is not one of {ROLES}")

    def edge(self):
        """(name at the edge, factor from the library unit): ``('gamma_deg', 57.29...)``,
        ``('altitude_ft', 1.0)``, ``('dynamic_pressure_psf', 1.0)``, ``('mach', 1.0)``."""
        return edge_name(self), edge_unit(self)[1]

    def to_edge(self, value):
        """``value`` (library unit) in the edge unit; None and NaN as None, text and flags as they
        are, a count (an integer in a unit without a factor) as an integer."""
        if value is None or isinstance(value, (str, bool, np.bool_)):
            return value
        f = edge_unit(self)[1]
        if isinstance(value, (int, np.integer)) and f == 1.0:
            return int(value)
        v = float(value)
        return v * f if np.isfinite(v) else None


def column(name, unit, description="", role=None, group=None):
    """A :class:`Signal` for a column of a result table (no bounds; scale 1)."""
    return Signal(name, unit, 1.0, -np.inf, np.inf, description, group=group, role=role)


#: units shown in degrees at the edge (files, JSON, the command line): unit -> (edge unit, factor)
_EDGE_UNITS = {"rad": ("deg", 180.0 / 3.141592653589793), "rad/s": ("deg/s", 180.0 / 3.141592653589793),
               "rad/s^2": ("deg/s^2", 180.0 / 3.141592653589793)}


def edge_unit(signal_or_unit):
    """(unit at the edge, factor from the library unit): angles and their rates in degrees, every
    other unit as it is (factor 1)."""
    unit = getattr(signal_or_unit, "unit", signal_or_unit)
    return _EDGE_UNITS.get(unit, (unit, 1.0))


#: edge units spelt otherwise in a column name (a dimensionless or text column has none)
_NAME_UNITS = {"lbf/ft^2": "psf", "-": "", TEXT: "", "": ""}


def edge_name(signal):
    """The signal's name with its unit at the edge, as files and JSON keys carry it: angles in deg
    (``gamma_deg``, ``p_deg_s``), ``altitude_ft``, ``fuel_flow_lbf_s``, ``dynamic_pressure_psf``; a
    dimensionless or text signal bare (``mach``, ``status``)."""
    unit = edge_unit(signal)[0]
    unit = _NAME_UNITS.get(unit, unit)
    unit = unit.replace("/", "_").replace("^", "").replace(" ", "_").replace("(", "").replace(")", "")
    return signal.name + (f"_{unit}" if unit else "")


class SignalTable:
    """An ordered table of :class:`Signal` s of one kind (``'state'``, ``'control'``, ...)."""

    def __init__(self, kind, signals):
        self.kind = kind
        self.signals = tuple(signals)
        self._index = {s.name: i for i, s in enumerate(self.signals)}
        if len(self._index) != len(self.signals):
            raise ValueError(f"duplicate names in the {kind} table")

    def __len__(self):
        return len(self.signals)

    def __iter__(self):
        return iter(self.signals)

    def __contains__(self, name):
        return name in self._index

    def __getitem__(self, name):
        return self.signals[self.index(name)]

    @property
    def names(self):
        return [s.name for s in self.signals]

    @property
    def units(self):
        return [s.unit for s in self.signals]

    @property
    def scales(self):
        return np.array([s.scale for s in self.signals])

    @property
    def lower(self):
        return np.array([s.lower for s in self.signals])

    @property
    def upper(self):
        return np.array([s.upper for s in self.signals])

    def with_role(self, role):
        """The signals of ``role`` (``'surface'`` or ``'throttle'``), in table order."""
        return [s for s in self.signals if s.role == role]

    def index(self, name):
        """Position of ``name``; an unknown name raises an error listing the valid ones."""
        try:
            return self._index[name]
        except KeyError:
            raise GHVInputError(f"unknown {self.kind} name {name!r}; valid: "
                                f"{', '.join(self.names) or '(none)'}") from None

    def vector(self, values=None, default=None, argname=None):
        """A float vector in table order from a mapping of names or an array.

        Parameters
        ----------
        values : mapping or array-like, optional
            ``{name: value}`` (missing names take ``default``) or a sequence of ``len(self)`` numbers.
        default : array-like, optional
            Values for names not given; required when ``values`` is a partial mapping.
        argname : str, optional
            Name used in error messages (defaults to the table's kind).
        """
        argname = argname or self.kind
        n = len(self)
        if values is None:
            values = {}
        if isinstance(values, Mapping):
            out = np.full(n, np.nan) if default is None else np.array(default, float).reshape(n).copy()
            for key, val in values.items():
                try:
                    v = float(val)
                except (TypeError, ValueError):
                    raise GHVInputError(f"{argname}[{key!r}]: expected a number, got {val!r}") from None
                out[self.index(key)] = v
            missing = [self.signals[i].name for i in np.flatnonzero(np.isnan(out))]
            if missing and default is None:
                raise GHVInputError(f"{argname}: missing values for {', '.join(missing)}")
        else:
            out = np.asarray(values, dtype=float)
            if out.size != n or (out.ndim > 1 and max(out.shape) != n):
                raise GHVInputError(f"{argname}: expected {n} values ({', '.join(self.names)}), "
                                    f"got shape {out.shape}")
            out = out.reshape(n).copy()
        bad = [self.signals[i].name for i in np.flatnonzero(~np.isfinite(out))]
        if bad:
            raise GHVInputError(f"{argname}: non-finite value for {', '.join(bad)}")
        return out

    def as_dict(self, vector):
        """``{name: float}`` from a vector in table order."""
        v = np.asarray(vector, dtype=float).reshape(-1)
        return {s.name: float(v[i]) for i, s in enumerate(self.signals)}

    def describe(self):
        """A text table of the signals (name, unit, bounds, description)."""
        rows = [f"{s.name:<22} {s.unit:<14} [{s.lower:g}, {s.upper:g}]  {s.description}" for s in self]
        return "\n".join(rows)


class Table:
    """Rows of a result, each column a :class:`Signal`, the values in library units.

    ``rows`` are dicts ``{column name: value}``: a number (library unit), None (not computed, e.g.
    the trim values of a failed point), or a string in a :data:`TEXT` column.  A column missing
    from a row reads as None.  The interface writes :meth:`edge_rows` under :meth:`edge_columns`.
    """

    def __init__(self, columns, rows=()):
        self.columns = SignalTable("column", columns)
        self.rows = [dict(r) for r in rows]

    def __len__(self):
        return len(self.rows)

    @property
    def names(self):
        return self.columns.names

    def column(self, name):
        """The values of column ``name`` as floats in its library unit (None as NaN)."""
        self.columns.index(name)
        return np.array([np.nan if r.get(name) is None else float(r[name]) for r in self.rows])

    def text(self, name):
        """The values of a text column (None as '')."""
        self.columns.index(name)
        return [r.get(name) or "" for r in self.rows]

    def where(self, name, value):
        """The rows whose text column ``name`` equals ``value``, as a table with the same columns."""
        return Table(self.columns, [r for r in self.rows if r.get(name) == value])

    def edge_columns(self):
        """The column names at the edge (with units, angles in deg)."""
        return [edge_name(s) for s in self.columns]

    def edge_row(self, row):
        """One row at the edge: ``{edge name: value in the edge unit}``, NaN as None."""
        return {edge_name(s): s.to_edge(row.get(s.name)) for s in self.columns}

    def edge_rows(self):
        return [self.edge_row(r) for r in self.rows]

    def from_edge(self, edge_rows):
        """A table of these columns from rows at the edge (a file read back): library units."""
        cols = [(s, edge_name(s), edge_unit(s)[1]) for s in self.columns]
        rows = []
        for er in edge_rows:
            row = {}
            for s, e, f in cols:
                v = er.get(e)
                row[s.name] = v if v is None or isinstance(v, str) else float(v) / f
            rows.append(row)
        return Table(self.columns, rows)


class Record(Table):
    """A table of one row (a trim's summary, an operating point): ``record.value(name)``."""

    def __init__(self, columns, values):
        super().__init__(columns, [values])

    def value(self, name, default=np.nan):
        """The value of ``name`` (library unit); ``default`` where the record has no such column or no value."""
        if name not in self.columns:
            return default
        v = self.rows[0].get(name)
        return default if v is None else v

    def edge(self):
        """The record at the edge: ``{edge name: value}``."""
        return self.edge_row(self.rows[0])

    def extended(self, columns, values):
        """This record with more columns (or new values of its own): a new record."""
        mine = [s for s in self.columns if s.name not in {c.name for c in columns}]
        return Record(mine + list(columns), {**self.rows[0], **values})
