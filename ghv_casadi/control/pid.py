"""Pitch-attitude (theta) or angle-of-attack (alpha) hold: PID on the pitch axis with anti-windup.

    e     = command(t) - v                  v = theta or alpha [rad]
    delta = s (kp e + ki I - kd q)          the pitch-axis increment over the feed-forward [rad]
    I_dot = e + (sat(delta) - delta) / (s ki T_t)      back-calculation anti-windup

``s`` is the sign of the pitch effectiveness dq_dot/d(delta) at the initial condition (so a positive
gain always pitches towards the command), ``sat`` the range the surfaces' limits leave around the
feed-forward, ``T_t`` the tracking time constant.  The integrator starts so that delta(0) = 0
(bumpless engagement).
"""
import casadi as ca
import numpy as np

from ..analysis.closed_loop import Controller, Parameter, reported_signal, signal_value
from ..analysis.inputs import Constant, InputSignal
from ..core.signals import Signal
from ..errors import GHVInputError
from .axes import axis_command, axis_limits, effectiveness

VARIABLES = ("theta", "alpha")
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
    )

    def __init__(self, variable="theta", command=0.0, kp=1.0, ki=0.2, kd=1.0, tracking_s=1.0):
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

    def _error(self, model, x, y, t):
        return self.command.expr(t) - signal_value(model, x, y, self.variable)

    def initial_state(self, model, x0, u0, p):
        if self.ki == 0:
            return np.zeros(1)
        _, y = model(x0, u0, p)
        v = y[model.outputs.index(self.variable)]
        e = float(self.command(0.0)[0]) - v
        q = x0[model.states.index("q")]
        return np.array([-(self.kp * e - self.kd * q) / self.ki])

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        e = self._error(model, x, y, t)
        q = x[model.states.index("q")]
        delta = self.sign * (self.kp * e + self.ki * c[0] - self.kd * q)
        lo, hi = axis_limits(model, "pitch", u_ff)
        sat = ca.fmin(ca.fmax(delta, lo), hi)
        idot = e + ((sat - delta) / (self.sign * self.ki * self.tracking_s) if self.ki > 0 else 0)
        return (axis_command(model, "pitch", u_ff, sat), [idot],
                {f"{self.variable}_command": self.command.expr(t), "pitch_increment": sat})

    def describe(self):
        return {"controller": self.name, "kp": self.kp, "ki": self.ki, "kd": self.kd, "tracking_s": self.tracking_s,
                "effectiveness_sign": self.sign}
