"""Smooth interpolation of tabulated data for use inside NLPs (CasADi symbolic, also numeric).

:class:`SmoothLinear` is piecewise-linear interpolation on a grid (what NASA TM-102610 prescribes
for its tables) with each corner rounded over a short zone, so the result is twice continuously
differentiable and its derivatives are exact CasADi expressions.  Properties, each tested:

* **Exact away from the corners.**  Outside the zone ``|x - x_i| < w_i`` round a breakpoint the
  value is the linear interpolant's; at the breakpoint itself the error is ``0.15625 w_i`` times
  the change of slope there (``w_i`` is ``corner`` times the shorter neighbouring spacing, default
  0.2).
* **No overshoot, shape kept.**  The interpolant is a combination of the data with weights that are
  non-negative and sum to one, so it stays within the data's range, and it is monotone wherever
  the data are (no cubic-spline ringing).
* **Flat beyond the ends** (constant extrapolation, reached smoothly), so a table never
  extrapolates.  The end corners are rounded over a tenth of the interior width (``end_corner``,
  default 0.02 of the end spacing), so the end values are nearly exact too.

The rounding: each corner of the linear interpolant is replaced by the integral of the C2 quintic
:func:`~ghv_casadi.core.smooth.smootherstep` across its zone.  With zones that do not overlap
(``corner`` <= 0.5) the slope between two corners moves from one segment's slope to the next
monotonically.

``exact=True`` / :meth:`SmoothLinear.exact_weights` undo the corner errors at the breakpoints (a
near-identity linear map of the values), at the price of weights that may dip a little below zero
next to a sharp corner.

Several dimensions combine as a tensor product (:class:`SmoothTable`): the weights of each axis
multiply, so the combination is again non-negative, sums to one, and is monotone along each axis
where the data are.
"""
import numpy as np

from ..errors import GHVInputError
from .interrupt import check
from .smooth import rounded_ramp


class SmoothLinear:
    """Weights of smooth piecewise-linear interpolation on one axis (see the module docstring).

    Parameters
    ----------
    grid : sequence of float
        Strictly increasing breakpoints (two at least).
    corner : float
        Half-width of each rounding zone as a fraction of the shorter neighbouring spacing, in (0, 0.5].
    end_corner : float
        The same at the two end breakpoints (where the table turns flat).
    name : str
        The axis name, for error messages.
    """

    def __init__(self, grid, corner=0.2, name="axis", end_corner=0.02):
        g = np.asarray(grid, dtype=float)
        if g.ndim != 1 or len(g) < 2 or np.any(np.diff(g) <= 0) or not np.all(np.isfinite(g)):
            raise GHVInputError(f"{name}: breakpoints must be finite and strictly increasing, two at least; got "
                                f"{list(grid)!r}")
        if not 0.0 < corner <= 0.5:
            raise GHVInputError(f"corner: must be in (0, 0.5], got {corner!r}")
        self.grid, self.name = g, name
        h = np.diff(g)
        near = np.minimum(np.r_[h[0], h], np.r_[h, h[-1]])
        self.widths = corner * near
        self.widths[[0, -1]] = min(end_corner, corner) * near[[0, -1]]

    def steps(self, x):
        """``g_i(x)``, i = 0 .. n-2: each rises smoothly from 0 to 1 across segment i."""
        g, w = self.grid, self.widths
        out = []
        for i in range(len(g) - 1):
            h = g[i + 1] - g[i]
            out.append((rounded_ramp(x - g[i], w[i]) - rounded_ramp(x - g[i + 1], w[i + 1])) / h)
        return out

    def weights(self, x):
        """The weight of each breakpoint's value at ``x`` (non-negative, summing to one)."""
        s = self.steps(x)
        return [1.0 - s[0]] + [s[i - 1] - s[i] for i in range(1, len(s))] + [s[-1]]

    def exact_weights(self, x):
        """Weights corrected so that the interpolant passes through the values at the breakpoints
        exactly (the corner errors are undone by a near-identity linear map of the values); they
        still sum to one but may dip slightly below zero next to a sharp corner."""
        w = self.weights(x)
        c = self.correction()
        return [sum(w[j] * c[j, k] for j in range(len(w)) if c[j, k] != 0.0) for k in range(len(w))]

    def correction(self):
        """The matrix that maps values to the corrected values that :meth:`exact_weights` implies."""
        if not hasattr(self, "_correction"):
            import casadi as ca
            at = np.array([[float(ca.evalf(w)) for w in self.weights(ca.DM(g))] for g in self.grid])
            c = np.linalg.inv(at)
            # the inverse of this near-identity band matrix decays geometrically off the diagonal;
            # entries below 1e-7 change no value by more than 1e-7 of the data's range: dropped
            c[np.abs(c) < 1e-7] = 0.0
            self._correction = c
        return self._correction

    def __call__(self, x, values, exact=False):
        """The interpolated value at ``x`` of ``values`` given at the breakpoints (``exact``: through
        them exactly, see :meth:`exact_weights`)."""
        v = np.asarray(values, dtype=float)
        if v.shape != self.grid.shape:
            raise GHVInputError(f"{self.name}: {v.size} values for {self.grid.size} breakpoints")
        if exact:
            v = self.correction() @ v
        out = v[0]
        for step, dv in zip(self.steps(x), np.diff(v)):
            if dv != 0.0:
                out = out + dv * step
        return out


class SmoothTable:
    """Smooth tensor-product interpolation of an N-dimensional table.

    Parameters
    ----------
    grids : sequence of sequences of float
        The breakpoints of each axis.
    values : array_like
        The table, shape ``(len(grids[0]), len(grids[1]), ...)``; no NaN.
    corner : float
        As for :class:`SmoothLinear`.
    names : sequence of str, optional
        Axis names, for error messages.
    exact : bool
        Pass through the table values at the breakpoints exactly (each axis's corner correction,
        :meth:`SmoothLinear.exact_weights`, applied to the values).
    """

    def __init__(self, grids, values, corner=0.2, names=None, exact=False):
        names = names or [f"axis {i}" for i in range(len(grids))]
        self.axes = [SmoothLinear(g, corner, n) for g, n in zip(grids, names)]
        self.values = np.asarray(values, dtype=float)
        shape = tuple(len(a.grid) for a in self.axes)
        if self.values.shape != shape:
            raise GHVInputError(f"table: shape {self.values.shape} does not match the breakpoints {shape}")
        if not np.all(np.isfinite(self.values)):
            raise GHVInputError("table: values must be finite (no missing entries)")
        if exact:
            for i, axis in enumerate(self.axes):
                self.values = np.moveaxis(np.tensordot(axis.correction(), np.moveaxis(self.values, i, 0), axes=1), 0, i)

    def __call__(self, *x):
        """The interpolated value at the point ``x`` (one coordinate per axis; symbolic or numeric)."""
        if len(x) != len(self.axes):
            raise GHVInputError(f"table: {len(x)} coordinates for {len(self.axes)} axes")
        # contract the last axis first: one 1-D interpolation per row, then the next axis
        check("while building the model")      # building a graph of tables is long: see core.interrupt
        out = None
        for axis, xi in zip(reversed(self.axes), reversed(x)):
            w = axis.weights(xi)
            if out is None:
                flat = self.values.reshape(-1, len(axis.grid))
                out = [sum(wi * v for wi, v in zip(w, row) if v != 0.0) for row in flat]
            else:
                n = len(axis.grid)
                out = [sum(w[j] * out[k * n + j] for j in range(n)) for k in range(len(out) // n)]
        check("while building the model")
        return out[0]
