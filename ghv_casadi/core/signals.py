"""The one table of named signals a model reads.

Every state, control, parameter and output of a model is a :class:`Signal` with a unit, a nominal
scale (used to scale NLP variables), bounds and a description.  Vectors are built from names here,
so the NLP scaling, the LTI names and units, the exports, the CLI help and the plots all read the
same list.
"""
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import GHVInputError

GROUPS = ("longitudinal", "lateral", "engine", None)
ROLES = ("surface", "throttle", None)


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


#: units shown in degrees at the edge (files, JSON, the command line): unit -> (edge unit, factor)
_EDGE_UNITS = {"rad": ("deg", 180.0 / 3.141592653589793), "rad/s": ("deg/s", 180.0 / 3.141592653589793),
               "rad/s^2": ("deg/s^2", 180.0 / 3.141592653589793)}


def edge_unit(signal_or_unit):
    """(unit at the edge, factor from the library unit): angles and their rates in degrees, every
    other unit as it is (factor 1)."""
    unit = getattr(signal_or_unit, "unit", signal_or_unit)
    return _EDGE_UNITS.get(unit, (unit, 1.0))


def edge_name(signal):
    """The signal's name with its unit, as files and JSON keys carry it: angles in deg
    (``gamma_deg``), ``altitude_ft``, ``fuel_flow_lbf_s``; a dimensionless signal bare (``mach``)."""
    unit = {"rad": "deg", "-": ""}.get(signal.unit, signal.unit)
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
