"""Pitch-attitude (theta) or angle-of-attack (alpha) hold: PID on the pitch axis with anti-windup.

    e     = command(t) - v                  v = theta or alpha [rad]
    delta = s (kp e + ki I - kd r)          the pitch-axis increment over the feed-forward [rad]
    I_dot = e + (sat(delta) - delta) / (s ki T_t)      back-calculation anti-windup

``r`` is the pitch rate q (``derivative='rate'``) or the held variable's own rate
(``derivative='variable'``: v_dot from the model's xdot by AD; for alpha q minus the flight path's
turn rate, so the hold does not fight the rotation a curving path needs).  ``s`` is the sign of the
pitch effectiveness dq_dot/d(delta) at the initial condition (so a positive
gain always pitches towards the command), ``sat`` the range the surfaces' limits leave around the
feed-forward, ``T_t`` the tracking time constant.  The integrator starts so that delta(0) = 0
(bumpless engagement).

The gains are not scheduled on the dynamic pressure, and should not be on a statically unstable
airframe such as the GHV's at 60 km: the loop holds only while kp M_delta > M_alpha, and both
effectiveness and instability grow with qbar, so the bound on kp (M_alpha / M_delta, 3.1 at Mach
10) does not move while qbar rises 70x; a constant-bandwidth schedule (kp, kd times qbar_0 / qbar)
takes kp below it near 180 psf, and the reentry hold departs (alpha at the data's edge at 72 s,
measured).  Fixed gains stiffen the loop as the instability grows, which is what it needs; the slow
error comes from the trim drifting as the vehicle descends, which the integral follows with an error
of (drift rate) / ki, and from the path's turn rate, which ``derivative='variable'`` stops fighting.
"""
import casadi as ca
import numpy as np

from ..analysis.closed_loop import Controller, Parameter, reported_signal, signal_rate, signal_value
from ..analysis.inputs import Constant, InputSignal
from ..core.signals import Signal
from ..errors import GHVInputError
from .axes import axis_command, axis_limits, effectiveness

VARIABLES = ("theta", "alpha")
#: what a PID hold's derivative term damps: the pitch rate, or the held variable's own rate (for alpha,
#: q minus the flight path's turn rate: what holding alpha on a curving path needs)
DERIVATIVES = ("rate", "variable")

#: the parameters every pitch hold shares (the PID's and the NDI's)
HOLD_PARAMETERS = (
    Parameter("variable", "choice", choices=VARIABLES, default="theta", description="the held variable"),
    Parameter("command", unit="rad", required=True, description="the held value"),
)


def _gain(name, v, positive=False):
    v = float(v)
    if not np.isfinite(v) or v < 0 or (positive and v == 0):
        raise GHVInputError(f"{name}: a finite gain {'> 0' if positive else '>= 0'} is required, got {v!r}")
    return v


class PitchPID(Controller):
    """PID hold of ``variable`` ('theta' or 'alpha') at ``command`` [rad, a number or an InputSignal].

    Gains: ``kp`` [rad/rad], ``ki`` [rad/(rad s)], ``kd`` [rad/(rad/s)], on the pitch axis
    (``Vehicle.control_axes['pitch']``); ``tracking_s``: the anti-windup time constant [s].
    """

    kind = "pitch_pid"
    parameters = HOLD_PARAMETERS + (
        Parameter("kp", unit="-", default=1.0, description="proportional gain"),
        Parameter("ki", unit="1/s", default=0.2, description="integral gain"),
        Parameter("kd", unit="s", default=1.0, description="derivative gain (on the pitch rate)"),
        Parameter("tracking", unit="s", argument="tracking_s", default=1.0,
                  description="anti-windup tracking time constant"),
        Parameter("derivative", "choice", choices=DERIVATIVES, default="rate",
                  description="the damped rate: the pitch rate q, or the held variable's own rate"),
    )

    def __init__(self, variable="theta", command=0.0, kp=1.0, ki=0.2, kd=1.0, tracking_s=1.0, derivative="rate"):
        if derivative not in DERIVATIVES:
            raise GHVInputError(f"derivative: {derivative!r} is not one of {', '.join(DERIVATIVES)}")
        self.derivative = derivative
        if variable not in VARIABLES:
            raise GHVInputError(f"variable: {variable!r} is not one of {', '.join(VARIABLES)}")
        self.variable = variable
        self.command = command if isinstance(command, InputSignal) else Constant(float(command))
        self.kp, self.ki, self.kd = _gain("kp", kp), _gain("ki", ki), _gain("kd", kd)
        self.tracking_s = _gain("tracking_s", tracking_s, positive=True)
        self.name = f"{variable}_hold_pid"
        self.states = (Signal(f"{variable}_error_integral", "rad s", 0.1, -np.inf, np.inf,
                              f"integral of the {variable} error"),)
        self.outputs = (reported_signal(f"{variable}_command", "rad", f"commanded {variable}"),
                        reported_signal("pitch_increment", "rad", "pitch-axis surface increment over the feed-forward"))
        self.sign = 1.0

    def prepare(self, model, x0, u0, p):
        self.sign = float(np.sign(effectiveness(model, "pitch", x0, u0, p)))

    def _rate(self, model, x, y, u_now, p):
        """The damped rate: q, or the held variable's rate from the model's own xdot (by AD)."""
        q = x[model.states.index("q")]
        if self.derivative == "rate":
            return q
        return signal_rate(model, x, y, model.f(x, u_now, p)[0], self.variable)

    def _error(self, model, x, y, t):
        return self.command.expr(t) - signal_value(model, x, y, self.variable)

    def initial_state(self, model, x0, u0, p):
        if self.ki == 0:
            return np.zeros(1)
        _, y = model(x0, u0, p)
        v = y[model.outputs.index(self.variable)]
        e = float(self.command(0.0)[0]) - v
        xs = ca.SX.sym("x", len(x0))
        ys = model.f(xs, ca.DM(u0), ca.DM(p))[1]
        rate = float(ca.Function("r", [xs], [self._rate(model, xs, ys, ca.DM(u0), ca.DM(p))])(x0))
        return np.array([-(self.kp * e - self.kd * rate) / self.ki])

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        e = self._error(model, x, y, t)
        rate = self._rate(model, x, y, u_now, p)
        delta = self.sign * (self.kp * e + self.ki * c[0] - self.kd * rate)
        lo, hi = axis_limits(model, "pitch", u_ff)
        sat = ca.fmin(ca.fmax(delta, lo), hi)
        idot = e + ((sat - delta) / (self.sign * self.ki * self.tracking_s) if self.ki > 0 else 0)
        return (axis_command(model, "pitch", u_ff, sat), [idot],
                {f"{self.variable}_command": self.command.expr(t), "pitch_increment": sat})

    def describe(self):
        return {"controller": self.name, "kp": self.kp, "ki": self.ki, "kd": self.kd, "tracking_s": self.tracking_s,
                "derivative": self.derivative, "effectiveness_sign": self.sign}
