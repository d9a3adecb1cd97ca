"""Control axes: a pitch, roll or yaw command [rad] spread over the surfaces (``Vehicle.control_axes``)."""
__all__ = ["axis_map", "axis_command", "axis_limits", "axis_perturbed", "axis_position", "effectiveness",
           "pitch_trim_slope", "RATE_STATE"]
import casadi as ca
import numpy as np

from ..analysis.closed_loop import axis_map
from ..errors import GHVInputError

RATE_STATE = {"pitch": "q", "roll": "p", "yaw": "r"}


def axis_command(model, axis, u_ff, delta):
    """``{control: u_ff[control] + weight * delta}`` for the axis' surfaces."""
    return {c: u_ff[model.controls.index(c)] + w * delta for c, w in axis_map(model, axis).items()}


def axis_position(model, axis, u):
    """The axis' component of the controls ``u`` [rad]: the least-squares position along its weights
    (sum w u_c / sum w^2; for equal elevons their mean deflection)."""
    weights = axis_map(model, axis)
    return sum(w * u[model.controls.index(c)] for c, w in weights.items()) / sum(w * w for w in weights.values())


def axis_limits(model, axis, u_ff):
    """The (lower, upper) range of the axis increment allowed by the surfaces' bounds (symbolic)."""
    lo, hi = [], []
    for c, w in axis_map(model, axis).items():
        s = model.controls[c]
        a, b = (s.lower - u_ff[model.controls.index(c)]) / w, (s.upper - u_ff[model.controls.index(c)]) / w
        lo.append(ca.fmin(a, b))
        hi.append(ca.fmax(a, b))
    low, high = lo[0], hi[0]
    for a, b in zip(lo[1:], hi[1:]):
        low, high = ca.fmax(low, a), ca.fmin(high, b)
    return low, high


def axis_perturbed(model, axis, u, d):
    """The controls ``u`` (numbers or an SX column) with the axis' surfaces moved by ``d`` times their
    weights: an SX column (d symbolic: the axis' effectiveness is its derivative)."""
    uu = ca.SX(u) if isinstance(u, ca.SX) else ca.SX(ca.DM(np.asarray(u, float)))
    for c, w in axis_map(model, axis).items():
        uu[model.controls.index(c)] = uu[model.controls.index(c)] + w * d
    return uu


def effectiveness(model, axis, x, u, p):
    """d(rate_dot)/d(axis command) [1/s^2] at a point (numeric), by AD through the model."""
    d = ca.SX.sym("d")
    uu = axis_perturbed(model, axis, u, d)
    xdot = model.f(ca.DM(np.asarray(x, float)), uu, ca.DM(np.asarray(p, float)))[0]
    rate = xdot[model.states.index(RATE_STATE[axis])]
    val = float(ca.evalf(ca.substitute(ca.jacobian(rate, d), d, 0)))
    if not np.isfinite(val) or val == 0.0:
        raise GHVInputError(f"{model.name}: the {axis} axis has no control effectiveness at the initial condition")
    return val


def pitch_trim_slope(model, x, u, p):
    """d(pitch-axis trim)/d(alpha) at a point of a rigid-body model (numeric, by AD):
    ``-(dq_dot/dalpha) / (dq_dot/ddelta)``, dq_dot/dalpha with the body velocity turned at constant speed:
    how far the pitch surfaces must move to hold one more radian of alpha (its sign: which way alpha
    must go to relieve them)."""
    x, u, p = (np.asarray(v, float) for v in (x, u, p))
    d = ca.SX.sym("d")
    xs = ca.SX.sym("x", len(x))
    qdot = model.f(xs, axis_perturbed(model, "pitch", u, d), ca.DM(p))[0][model.states.index("q")]
    iu, iw = model.states.index("u"), model.states.index("w")
    J = ca.jacobian(qdot, xs)
    f = ca.Function("pitch_slope", [xs, d], [ca.jacobian(qdot, d), J[iu], J[iw]])
    B, du, dw = (float(v) for v in f(x, 0.0))
    if not np.isfinite(B) or B == 0.0:
        raise GHVInputError(f"{model.name}: the pitch axis has no control effectiveness here")
    # alpha turned at constant speed: (u, w) = V (cos alpha, sin alpha)
    dalpha = dw * x[iu] - du * x[iw]
    return -dalpha / B
