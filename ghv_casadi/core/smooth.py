"""Smooth replacements for switches, for use inside NLPs (CasADi symbolic, also numeric).

All functions accept CasADi SX/MX/DM or Python floats and use only CasADi operations, so the
derivatives are exact and no Python ``if`` ever looks at a symbolic value.
"""
import casadi as ca


def smootherstep(x, x0, x1):
    """0 below ``x0``, 1 above ``x1``, the quintic 6t^5 - 15t^4 + 10t^3 between.

    C2: value, slope and curvature are continuous at both ends.
    """
    t = ca.fmin(ca.fmax((x - x0) / (x1 - x0), 0.0), 1.0)
    return t * t * t * (t * (6.0 * t - 15.0) + 10.0)


def smooth_max0(x, eps):
    """A C-infinity, strictly positive approximation of max(x, 0): 0.5 (x + sqrt(x^2 + eps^2)).

    The error is eps/2 at x = 0 and about eps^2 / (4|x|) far from it.
    """
    return 0.5 * (x + ca.sqrt(x * x + eps * eps))


def smooth_ramp(x, half_width):
    """max(x, 0) with the corner replaced by a parabola on [-w, w]; exact outside; C1."""
    w = half_width
    return ca.if_else(x <= -w, 0.0, ca.if_else(x >= w, x, (x + w) ** 2 / (4.0 * w)))


#: the value of :func:`rounded_ramp` at its corner, in units of the zone half-width
ROUNDED_RAMP_CORNER = 0.15625


def rounded_ramp(x, half_width):
    """max(x, 0) with the corner rounded on [-w, w] by the integral of :func:`smootherstep`; exact
    outside, C3, and ``ROUNDED_RAMP_CORNER * w`` above the corner at x = 0."""
    w = half_width
    u = ca.fmin(ca.fmax((x + w) / (2.0 * w), 0.0), 1.0)
    # 2w times the integral of 6u^5 - 15u^4 + 10u^3 from 0 to u, plus the linear part beyond the zone
    return 2.0 * w * u ** 4 * (u * (u - 3.0) + 2.5) + ca.fmax(x - w, 0.0)


def smooth_abs(x, half_width):
    """|x| with the corner rounded on [-w, w] (the sum of two :func:`rounded_ramp`): exact outside,
    even, C3, and ``2 ROUNDED_RAMP_CORNER w`` at x = 0."""
    return rounded_ramp(x, half_width) + rounded_ramp(-x, half_width)
