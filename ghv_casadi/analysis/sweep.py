"""Trim sweeps over a Mach x altitude grid or along constant dynamic-pressure lines (the corridor).

Points are visited in a serpentine order and each trim is warm-started from its nearest trimmed
neighbour (continuation), so a sweep costs a few IPOPT iterations a point.  The result is a
:class:`~ghv_casadi.core.signals.Table` in library units (:data:`COLUMNS`, then the model's
controls as they are); the CSV and JSON writers (which name the columns with their units, angles in
deg: ``alpha_deg``) and the figures (a feasibility map with the vehicle's corridor, trim quantities
vs Mach along a line as in Keshmiri et al., AIAA 2006-8087 Figs. 4-8) are in
:mod:`ghv_casadi.interface`.
"""
import time
from dataclasses import dataclass

import numpy as np
import scipy.optimize as so

from ..core.interrupt import Interrupted, check, watch
from ..core.signals import TEXT, Table, column
from ..errors import GHVInputError
from .trim import make_spec, solve_trim

#: the columns of a sweep before the model's controls (library units)
COLUMNS = [column("mach", "-"), column("altitude", "ft"), column("dynamic_pressure", "lbf/ft^2"),
           column("status", TEXT, "trimmed or failed"), column("reason", TEXT, "why a point has no trim"),
           column("alpha", "rad"), column("theta", "rad"), column("thrust", "lbf"), column("drag", "lbf"),
           column("CD", "-"), column("fuel_flow", "lbf/s"), column("iterations", "-", "IPOPT iterations"),
           column("solve_wall", "s", "the point's solve time")]


def sweep_columns(model):
    """The columns of a sweep of ``model``: :data:`COLUMNS`, then its controls (a control named like
    one of them, a point-mass model's ``alpha``, is that column)."""
    fixed = {s.name for s in COLUMNS}
    return COLUMNS + [s for s in model.controls if s.name not in fixed]


def dynamic_pressure_psf(model, mach, altitude_ft):
    """Dynamic pressure [lbf/ft^2] of the model's atmosphere at ``mach`` and ``altitude_ft``."""
    return model.vehicle.dynamic_pressure_psf(mach, altitude_ft)


def corridor_altitude_ft(model, mach, qbar_psf):
    """The altitude [ft] where the model's atmosphere gives dynamic pressure ``qbar_psf`` at ``mach``."""
    lo, hi = model.vehicle.ranges.get("altitude_ft", (0.0, 280000.0))

    def f(h):
        return np.log(dynamic_pressure_psf(model, mach, h) / qbar_psf)

    if f(lo) < 0 or f(hi) > 0:
        raise GHVInputError(f"qbar: {qbar_psf:g} psf is not reached at Mach {mach:g} between {lo:,.0f} and "
                            f"{hi:,.0f} ft")
    return so.brentq(f, lo, hi, xtol=1e-3)


@dataclass
class SweepResult:
    """A sweep: its :class:`~ghv_casadi.core.signals.Table` (one row a point, library units) and the
    trim results, in visiting order; ``kind`` 'grid' or 'corridor'; ``wall_s`` [s]; ``model``."""

    table: Table
    results: list
    kind: str
    wall_s: float
    model: object = None

    @classmethod
    def from_edge_rows(cls, model, rows, kind, wall_s=0.0):
        """A sweep of ``model`` from its rows as a file holds them (``alpha_deg``, ...: a
        distributed sweep's, a Parquet or CSV file read back), in library units again."""
        return cls(Table(sweep_columns(model)).from_edge(rows), [], kind, wall_s, model)

    @property
    def trimmed(self):
        return self.table.text("status").count("trimmed")

    @property
    def rows(self):
        """The rows at the edge (names with units, angles in deg), as the files hold them."""
        return self.table.edge_rows()

    @property
    def columns(self):
        """The column names at the edge (``alpha_deg``, ``dynamic_pressure_psf``, ...)."""
        return self.table.edge_columns()


def _row(result, mach, alt, qbar):
    s = result.summary()
    return {"mach": mach, "altitude": alt, "dynamic_pressure": qbar, "status": result.status,
            "reason": "" if result.success else (result.reasons[0] if result.reasons else "failed"),
            **{n: s.value(n) for n in ("alpha", "theta", "thrust", "drag")}, "CD": result.value("CD"),
            "fuel_flow": s.value("fuel_flow"), "iterations": result.iterations, "solve_wall": result.solve_wall_s,
            **result.model.controls.as_dict(result.u)}


def sweep(model, machs, altitudes_ft=None, qbars_psf=None, mode="level", progress=None, max_iter=40,
          **spec_options):
    """Trim over ``machs`` x ``altitudes_ft`` (a grid) or ``machs`` x ``qbars_psf`` (constant-q lines).

    Parameters
    ----------
    max_iter : int
        IPOPT iteration limit a point (a trim takes 2-5 from a neighbour; points without a trim
        would otherwise spend the default 150 proving it).
    progress : callable, optional
        ``progress(done, total)`` after each point.
    spec_options
        Passed to :func:`~ghv_casadi.analysis.trim.make_spec` (weight_lbf, gamma_rad, objective...).
    """
    if (altitudes_ft is None) == (qbars_psf is None):
        raise GHVInputError("sweep: give either altitudes or dynamic pressures")
    machs = [float(m) for m in machs]
    lines = [float(v) for v in (altitudes_ft if altitudes_ft is not None else qbars_psf)]
    kind = "grid" if altitudes_ft is not None else "corridor"
    points = []
    for j, line in enumerate(lines):
        order = machs if j % 2 == 0 else machs[::-1]   # serpentine: each point next to the last one
        for m in order:
            points.append((m, line))
    rows, results = [], []
    last_ok = None
    t0 = time.perf_counter()
    with watch():
        for k, (m, line) in enumerate(points):
            try:
                alt, res = _point(model, m, line, kind, mode, max_iter, last_ok, spec_options)
            except Interrupted:
                raise Interrupted(f"after {k} of {len(points)} points") from None
            if res.success:
                last_ok = res
            rows.append(_row(res, m, alt, line if kind == "corridor" else dynamic_pressure_psf(model, m, alt)))
            results.append(res)
            check(f"after {k + 1} of {len(points)} points")
            if progress is not None:
                progress(k + 1, len(points))
    return SweepResult(Table(sweep_columns(model), rows), results, kind, time.perf_counter() - t0, model)


def _point(model, m, line, kind, mode, max_iter, last_ok, spec_options):
    """(altitude [ft], trim) of one point of a sweep, warm-started from ``last_ok`` (and cold if that
    fails); the trim NLP is built once and kept on the model (:func:`~.trim.solve_trim`)."""
    alt = line if kind == "grid" else corridor_altitude_ft(model, m, line)
    spec = make_spec(model, mode, m, alt, **spec_options)
    opts = {"ipopt_options": {"max_iter": max_iter}}
    res = solve_trim(model, spec, warm=last_ok, raise_on_failure=False, **opts)
    if not res.success and last_ok is not None:   # continuation failed: try the cold guess
        cold = solve_trim(model, spec, raise_on_failure=False, **opts)
        res = cold if cold.success else res
    return alt, res
