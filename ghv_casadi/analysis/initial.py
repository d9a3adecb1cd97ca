"""Initial conditions for simulation: a flight condition as a 6-DOF state, and a pitch trim.

:func:`flight_state` builds the state of a quaternion 6-DOF model from flight-mechanics quantities
(Mach, altitude, alpha, flight-path angle, heading, bank...), through the exact map of
:class:`~ghv_casadi.analysis.linearize.FlightCoordinates` (pitch = gamma + alpha wings level).

:func:`trim_axis` sets one control axis (``Vehicle.control_axes``: the GHV's symmetric elevons for
'pitch') so that its body rate does not change at that state (q_dot = 0): the trim of the moment
alone, for a state that is not in equilibrium (a descending glider at 60 km has no level trim but
can be started balanced in pitch).
"""
import casadi as ca
import numpy as np

from ..errors import GHVInputError
from ..physics.eom.rigid_body import is_rigid_body
from .closed_loop import axis_map
from .linearize import flight_coordinates

RATE = {"pitch": "q", "roll": "p", "yaw": "r"}


def flight_state(model, mach, altitude_ft, alpha_rad=0.0, gamma_rad=0.0, heading_rad=np.pi / 2, beta_rad=0.0,
                 bank_rad=0.0, weight_lbf=None, latitude_rad=0.0, longitude_rad=0.0, rates_rad_s=(0.0, 0.0, 0.0)):
    """The model's state vector at a flight condition (speed = Mach x the atmosphere's speed of sound,
    relative to the Earth and the air; pitch = gamma + alpha, wings level when bank = 0)."""
    if not is_rigid_body(model):
        raise GHVInputError(f"{model.name}: flight_state needs a quaternion 6-DOF model")
    for name, v in (("mach", mach), ("altitude_ft", altitude_ft)):
        if not np.isfinite(v) or v < 0:
            raise GHVInputError(f"{name}: a finite number >= 0 is required, got {v!r}")
    fc = flight_coordinates(model)
    speed = mach * model.speed_of_sound(altitude_ft)
    base = model.state_at(mach, altitude_ft, alpha_rad, beta_rad, weight_lbf)
    xe = np.asarray(fc.from_model(base)).ravel()
    values = {"airspeed": speed, "alpha": alpha_rad, "beta": beta_rad, "phi": bank_rad,
              "theta": gamma_rad + alpha_rad, "psi": heading_rad, "p": rates_rad_s[0], "q": rates_rad_s[1],
              "r": rates_rad_s[2], "altitude": altitude_ft, "latitude": latitude_rad, "longitude": longitude_rad}
    for k, v in values.items():
        if k in fc.names:
            xe[fc.names.index(k)] = v
    if weight_lbf is not None and "weight" in fc.names:
        xe[fc.names.index("weight")] = weight_lbf
    return np.asarray(fc.to_model(xe)).ravel()


def trim_axis(model, x, u, p=None, axis="pitch"):
    """Controls ``u`` with ``axis`` set so the axis' body rate derivative is zero at state ``x``.

    Raises :class:`GHVInputError` when the surfaces' limits cannot balance the moment (saying how
    large the residual acceleration is at the nearer limit).
    """
    p = model.default_params if p is None else np.asarray(p, float)
    spread = axis_map(model, axis)
    d = ca.SX.sym("d")
    uu = ca.SX(ca.DM(np.asarray(u, float)))
    for c, w in spread.items():
        uu[model.controls.index(c)] = w * d
    rate = model.f(ca.DM(np.asarray(x, float)), uu, ca.DM(p))[0][model.states.index(RATE[axis])]
    f = ca.Function("axis_rate", [d], [rate])
    lo = max(model.controls[c].lower / w if w > 0 else model.controls[c].upper / w for c, w in spread.items())
    hi = min(model.controls[c].upper / w if w > 0 else model.controls[c].lower / w for c, w in spread.items())
    flo, fhi = float(f(lo)), float(f(hi))
    if np.sign(flo) == np.sign(fhi):
        near = lo if abs(flo) < abs(fhi) else hi
        raise GHVInputError(f"{axis} trim: the surfaces cannot balance the {axis} moment here; at their limit "
                            f"{np.degrees(near):+.1f} deg the {RATE[axis]} acceleration is still "
                            f"{np.degrees(min(abs(flo), abs(fhi))):.3g} deg/s^2")
    a, b = lo, hi
    for _ in range(80):                     # bisection: the rate is monotone in the surface here
        mid = 0.5 * (a + b)
        fm = float(f(mid))
        if np.sign(fm) == np.sign(flo):
            a, flo = mid, fm
        else:
            b = mid
    out = np.asarray(u, float).copy()
    for c, w in spread.items():
        out[model.controls.index(c)] = w * 0.5 * (a + b)
    return out
