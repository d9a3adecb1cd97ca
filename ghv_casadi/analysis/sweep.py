"""Trim sweeps over a Mach x altitude grid or along constant dynamic-pressure lines (the corridor).

Points are visited in a serpentine order and each trim is warm-started from its nearest trimmed
neighbour (continuation), so a sweep costs a few IPOPT iterations a point.  Results are rows of
named values with units in the column names (:data:`COLUMNS`, then each control by its name, in
deg for an angle); the CSV and JSON writers and the figures (a feasibility map with the vehicle's
corridor, trim quantities vs Mach along a line as in Keshmiri et al., AIAA 2006-8087 Figs. 4-8)
are in :mod:`ghv_casadi.interface`.
"""
import time
from dataclasses import dataclass

import numpy as np
import scipy.optimize as so

from ..core.interrupt import Interrupted, check, watch
from ..errors import GHVInputError
from .trim import control_key, make_spec, solve_trim

COLUMNS = ["mach", "altitude_ft", "dynamic_pressure_psf", "status", "reason", "alpha_deg", "theta_deg",
           "thrust_lbf", "drag_lbf", "CD", "fuel_flow_lbf_s", "iterations", "solve_wall_s"]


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
    """Rows of a sweep (``rows``: dicts with :attr:`columns`) and the trim results, in visiting order."""

    rows: list
    results: list
    kind: str
    wall_s: float
    columns: list = None

    @property
    def trimmed(self):
        return sum(r["status"] == "trimmed" for r in self.rows)

    @property
    def model(self):
        return self.results[0].model if self.results else None


def _row(result, mach, alt, qbar):
    d = result.to_dict()
    row = {"mach": mach, "altitude_ft": alt, "dynamic_pressure_psf": qbar, "status": d["status"],
           "reason": "" if result.success else (result.reasons[0] if result.reasons else "failed"),
           "alpha_deg": d["alpha_deg"], "theta_deg": d["theta_deg"], "thrust_lbf": d["thrust_lbf"],
           "drag_lbf": d["drag_lbf"], "CD": result.value("CD"), "fuel_flow_lbf_s": d["fuel_flow_lbf_s"],
           "iterations": result.iterations, "solve_wall_s": result.solve_wall_s,
           **{control_key(s): d[control_key(s)] for s in result.model.controls}}
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in row.items()}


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
    columns = COLUMNS + [control_key(s) for s in model.controls]
    return SweepResult(rows, results, kind, time.perf_counter() - t0, columns)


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
