"""A gain schedule: LQR designs over a Mach grid, gains and trims interpolated linearly in Mach.

:func:`lqr_schedule` trims the vehicle at each grid Mach (level flight at the given altitude, or at
the altitude of a constant dynamic pressure), linearizes it exactly and designs an LQR there;
:class:`GainSchedule` flies ``u = u_trim(M) + M_axis(-K(M) (z - z_trim(M)))`` with every entry of
K, z_trim and u_trim a CasADi linear interpolant of the measured Mach number (held constant beyond
the grid's ends).
"""
import casadi as ca
import numpy as np

from ..analysis.closed_loop import Controller, reported_signal
from ..analysis.inputs import Tables
from ..analysis.linearize import linearize
from ..analysis.trim import make_spec, solve_trim
from ..errors import GHVInputError
from .lqr import coordinates_expr, design_lqr, spread_increments


def lqr_schedule(model, machs, states, inputs, Q, R, altitude_ft=None, qbar_psf=None, weight_lbf=None):
    """Trims, linear models and LQR designs at each Mach of ``machs`` -> (designs, trims)."""
    machs = np.asarray(machs, float)
    if machs.ndim != 1 or machs.size < 2 or np.any(np.diff(machs) <= 0):
        raise GHVInputError("machs: at least two increasing Mach numbers are required")
    if (altitude_ft is None) == (qbar_psf is None):
        raise GHVInputError("lqr_schedule: give altitude_ft or qbar_psf (one of them)")
    designs, trims, warm = [], [], None
    for mach in machs:
        alt = altitude_ft if altitude_ft is not None else _altitude_for_qbar(model, mach, qbar_psf)
        spec = make_spec(model, "level", mach=float(mach), altitude_ft=float(alt), weight_lbf=weight_lbf)
        r = solve_trim(model, spec, warm=warm)
        warm = r
        lin = linearize(r)
        designs.append(design_lqr(lin, states, inputs, Q, R, model))
        trims.append(r)
    return designs, trims


def _altitude_for_qbar(model, mach, qbar):
    lo, hi = 0.0, 250000.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if model.vehicle.dynamic_pressure_psf(mach, mid) > qbar:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


class GainSchedule(Controller):
    """Fly LQR ``designs`` made at Mach numbers ``machs``; ``u_trims`` the trims' full control vectors."""

    def __init__(self, machs, designs, u_trims, name="lqr_schedule"):
        self.machs = np.asarray(machs, float)
        self.designs, self.u_trims = list(designs), np.asarray(u_trims, float)
        if len(self.designs) != self.machs.size or self.u_trims.shape[0] != self.machs.size:
            raise GHVInputError("gain schedule: one design and one trim per Mach")
        d0 = self.designs[0]
        for d in self.designs:
            if d.states != d0.states or d.inputs != d0.inputs:
                raise GHVInputError("gain schedule: every design needs the same states and inputs")
        self.name = name
        self.outputs = tuple(reported_signal(f"{n}_lqr", "-", f"scheduled LQR increment on {n}") for n in d0.inputs)

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        d0 = self.designs[0]
        mach = y[model.outputs.index("mach")]
        K = ca.reshape(_interp(self.machs, np.stack([d.K.ravel() for d in self.designs]), mach), d0.K.shape[1],
                       d0.K.shape[0]).T
        z0 = _interp(self.machs, np.stack([d.z_trim for d in self.designs]), mach)
        ut = _interp(self.machs, self.u_trims, mach)
        du = -ca.mtimes(K, coordinates_expr(model, x, d0.states) - z0)
        return spread_increments(model, d0.inputs, du, ut), [], {f"{n}_lqr": du[k] for k, n in enumerate(d0.inputs)}

    def describe(self):
        return {"controller": self.name, "machs": self.machs.tolist(), "states": self.designs[0].states,
                "inputs": self.designs[0].inputs}


def _interp(grid, values, s):
    """Piecewise-linear interpolation of the rows of ``values`` (n_grid x m) at symbolic ``s`` (SX),
    held constant beyond the grid's ends: an (m, 1) column (one :class:`~ghv_casadi.analysis.inputs.Tables`
    lookup)."""
    return Tables(grid, np.asarray(values, float).reshape(len(grid), -1).T, "schedule").expr(s)
