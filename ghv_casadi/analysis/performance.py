"""Point performance: excess thrust and specific excess power in steady flight, of a point-mass model
(states ``altitude, velocity, gamma, heading, weight``; controls ``alpha`` and a throttle).

For a weight W at Mach M and altitude h, :func:`excess_thrust` finds, on the model's own equations
(point mass over the rotating spherical Earth, heading east at the equator by default), the angle of
attack at which the flight path stays level (gamma = 0 and d gamma/dt = 0: lift and the thrust's
normal component carry the weight less the centrifugal relief), with the throttles at ``throttle`` and
the other controls at zero, and returns the net along-path force m dV/dt [lbf] there: T cos(alpha) - D (the
Earth-rotation terms vanish for this heading).  Its sign decides whether the vehicle can accelerate
in level flight at that point; the specific excess power P_s = (m dV/dt) V / W [ft/s] is the rate
of change of the energy height h + V^2 / (2 g) (the energy-state method of Rutowski, J. Aeronaut.
Sci. 21, 1954).

Where P_s < 0 at every altitude of a Mach band, the vehicle cannot accelerate through the band in
level or climbing flight; it can only trade altitude for speed, or fly below 1 g (less lift, less
induced drag), which this level-flight figure does not cover.
"""
import numpy as np
from scipy.optimize import brentq

from ..errors import GHVInputError
from ..units import DEG, G0_FT_S2, RAD2DEG


def excess_thrust(model, mach, altitude_ft, weight_lbf, throttle=1.0, alpha_range_deg=None, params=None,
                  heading_deg=90.0):
    """Net along-path force m dV/dt [lbf] in level flight (module docstring) and the alpha [deg] used.

    ``model``: a point-mass model (e.g. the GHV's, ``vehicles.build('ghv_point_mass')``); ``throttle``
    sets every control whose role is ``'throttle'``.  Returns ``(nan, nan)`` where no alpha in
    ``alpha_range_deg`` (default: the bounds of the model's ``alpha`` control) keeps the path level.
    """
    for name in ("altitude", "velocity", "weight", "gamma", "heading"):
        model.states.index(name)
    if not 0.0 <= throttle <= 1.0:
        raise GHVInputError(f"throttle: {throttle} is outside [0, 1]")
    a = model.speed_of_sound(altitude_ft)
    x = model.state({"altitude": altitude_ft, "velocity": mach * a, "weight": weight_lbf,
                     "heading": heading_deg * DEG})
    throttles = {s.name: throttle for s in model.controls.with_role("throttle")}

    def xdot(alpha_deg):
        return model.evaluate(x, model.control({"alpha": alpha_deg * DEG, **throttles}), params)["xdot"]

    lo, hi = alpha_range_deg or (model.controls["alpha"].lower * RAD2DEG, model.controls["alpha"].upper * RAD2DEG)

    def f(al):
        return xdot(al)["gamma"]

    if f(lo) > 0 or f(hi) < 0:
        return float("nan"), float("nan")
    alpha = brentq(f, lo, hi, xtol=1e-9)
    return float(xdot(alpha)["velocity"] * weight_lbf / G0_FT_S2), float(alpha)


def excess_power_map(model, machs, altitudes_ft, weight_lbf, **kw):
    """Specific excess power P_s = (m dV/dt) V / W [ft/s] in level flight on a Mach x altitude grid
    (rows: altitudes; nan where no alpha keeps the path level)."""
    ps = np.full((len(altitudes_ft), len(machs)), np.nan)
    for i, h in enumerate(altitudes_ft):
        a = model.speed_of_sound(h)
        for j, m in enumerate(machs):
            d, _ = excess_thrust(model, m, h, weight_lbf, **kw)
            ps[i, j] = d * m * a / weight_lbf
    return ps
