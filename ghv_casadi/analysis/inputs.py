"""Input signals of time for simulation: constants, tables, steps, doublets and 3-2-1-1 sequences.

Each signal is a CasADi expression of time ``t`` [s], so a signal is part of the simulation graph
(no Python call per step).  Values are in the unit of the control they drive, as stored inside the
library (angles in rad, throttle as a fraction); the scenario files convert degrees at the edge.

A signal added to a base value (the trim or a controller's feed-forward) is a *perturbation*: every
test signal here is zero outside its window, so ``base + Doublet(...)`` starts and ends at the base.

The 3-2-1-1 sequence is the standard system-identification input (pulses of 3, 2, 1 and 1 units of
``pulse_s``, alternating sign; Koehler, DFVLR 1977, as used in flight-test practice).
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import GHVInputError


def _finite(name, value, positive=False):
    v = float(value)
    if not np.isfinite(v) or (positive and v <= 0):
        raise GHVInputError(f"{name}: {'a positive' if positive else 'a finite'} number is required, got {value!r}")
    return v


def _window(t, start, end):
    """1 for start <= t < end, else 0 (a CasADi expression)."""
    return ca.if_else(ca.logic_and(t >= start, t < end), 1.0, 0.0)


class InputSignal:
    """A scalar function of time; ``expr(t)`` is its CasADi expression, ``breakpoints`` the times where
    it jumps or kinks (a variable-step integrator is restarted there)."""

    def expr(self, t):
        raise NotImplementedError

    @property
    def breakpoints(self):
        return ()

    def __call__(self, t_s):
        """Numeric values at times ``t_s`` [s]."""
        t = ca.SX.sym("t")
        f = ca.Function("signal", [t], [self.expr(t)])
        return np.asarray(f.map(np.size(t_s))(np.atleast_1d(np.asarray(t_s, float)).reshape(1, -1))).ravel()

    def __add__(self, other):
        return Sum((self, other if isinstance(other, InputSignal) else Constant(other)))

    __radd__ = __add__


@dataclass(frozen=True)
class Constant(InputSignal):
    value: float

    def __post_init__(self):
        _finite("value", self.value)

    def expr(self, t):
        return ca.SX(self.value) + 0 * t


@dataclass(frozen=True)
class Sum(InputSignal):
    parts: tuple

    def expr(self, t):
        return sum((p.expr(t) for p in self.parts), ca.SX(0))

    @property
    def breakpoints(self):
        return tuple(sorted({b for p in self.parts for b in p.breakpoints}))


@dataclass(frozen=True)
class Step(InputSignal):
    """``amplitude`` from ``start_s`` on (0 before)."""

    amplitude: float
    start_s: float = 0.0

    def __post_init__(self):
        _finite("amplitude", self.amplitude)
        _finite("start_s", self.start_s)

    def expr(self, t):
        return self.amplitude * ca.if_else(t >= self.start_s, 1.0, 0.0)

    @property
    def breakpoints(self):
        return (self.start_s,)


@dataclass(frozen=True)
class Pulses(InputSignal):
    """Consecutive pulses from ``start_s``: ``amplitude * signs[k]`` for ``widths[k] * pulse_s`` each."""

    amplitude: float
    pulse_s: float
    start_s: float
    widths: tuple
    signs: tuple

    def __post_init__(self):
        _finite("amplitude", self.amplitude)
        _finite("pulse_s", self.pulse_s, positive=True)
        _finite("start_s", self.start_s)

    def _edges(self):
        edges = [self.start_s]
        for w in self.widths:
            edges.append(edges[-1] + w * self.pulse_s)
        return edges

    def expr(self, t):
        e = self._edges()
        return self.amplitude * sum((s * _window(t, e[k], e[k + 1]) for k, s in enumerate(self.signs)), ca.SX(0))

    @property
    def breakpoints(self):
        return tuple(self._edges())


def Doublet(amplitude, pulse_s, start_s=0.0):
    """+amplitude for ``pulse_s``, then -amplitude for ``pulse_s``, from ``start_s``."""
    return Pulses(amplitude, pulse_s, start_s, (1, 1), (1, -1))


def Multistep3211(amplitude, pulse_s, start_s=0.0):
    """The 3-2-1-1 sequence: +3, -2, +1, -1 pulse units (widths in ``pulse_s``), from ``start_s``."""
    return Pulses(amplitude, pulse_s, start_s, (3, 2, 1, 1), (1, -1, 1, -1))


class Tables:
    """Piecewise linear tables of one argument on one grid, evaluated together, held constant
    outside the grid.

    ``grid``: (n,) strictly increasing; ``values``: (m, n), one row a table.  :meth:`expr` is one
    CasADi ``'linear'`` interpolant call: a binary search for the interval, then one interpolation
    per table, so its cost grows with the logarithm of the breakpoints, not with them (as a sum of
    hinge functions would: on a 122-sample plan with 28 guidance tables, about 16,000 SX operations
    an evaluation of the closed loop, against a few hundred).  The call is a node of the SX graph,
    differentiable (piecewise constant slope) and compiled with it.
    """

    def __init__(self, grid, values, name="tables"):
        g = np.asarray(grid, float)
        v = np.atleast_2d(np.asarray(values, float))
        if g.ndim != 1 or g.size < 2 or v.ndim != 2 or v.shape[1] != g.size:
            raise GHVInputError("table: times and values must be 1-D, of equal length >= 2")
        if not (np.all(np.isfinite(g)) and np.all(np.isfinite(v))):
            raise GHVInputError("table: times and values must be finite")
        if np.any(np.diff(g) <= 0):
            raise GHVInputError("table: times must increase strictly")
        self.grid, self.values = g, v
        self._f = ca.interpolant(name, "linear", [g], v.ravel(order="F"))

    def expr(self, t):
        """The (m, 1) CasADi column of the tables at ``t`` (clamped to the grid)."""
        return self._f(ca.fmin(ca.fmax(t, self.grid[0]), self.grid[-1]))

    def __call__(self, t):
        """Numeric: the (m, len(t)) values at the times ``t``."""
        t = np.atleast_1d(np.asarray(t, float))
        return np.vstack([np.interp(t, self.grid, row) for row in self.values])


@dataclass(frozen=True)
class Table(InputSignal):
    """Piecewise linear through ``(times_s[k], values[k])``, held constant outside the table (one
    :class:`Tables` row)."""

    times_s: tuple
    values: tuple

    def __post_init__(self):
        Tables(self.times_s, [self.values])        # the checks

    def expr(self, t):
        return Tables(self.times_s, [self.values], "table").expr(t)[0]

    @property
    def breakpoints(self):
        return tuple(float(t) for t in self.times_s)


SIGNALS = ("constant", "step", "doublet", "3211", "table")


def make_signal(kind, **kw):
    """A signal by name (the scenario files' ``signal = ...``): 'constant' (value), 'step'
    (amplitude, start_s), 'doublet' / '3211' (amplitude, pulse_s, start_s), 'table' (times_s, values)."""
    makers = {"constant": Constant, "step": Step, "doublet": Doublet, "3211": Multistep3211, "table": Table}
    if kind not in makers:
        raise GHVInputError(f"signal: {kind!r} is not one of {', '.join(SIGNALS)}")
    try:
        return makers[kind](**kw)
    except TypeError as exc:
        raise GHVInputError(f"signal {kind!r}: {exc}") from None
