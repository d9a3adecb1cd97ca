"""Pitch axis by feedback linearization (nonlinear dynamic inversion), as Wang, Liu & Li (APISAT 2014).

Outer loop (attitude or alpha, proportional-integral) -> commanded pitch rate; inner loop: the
desired pitch acceleration, inverted through the model's own graph::

    q_cmd     = k_outer (command - v) + k_i I + (q - v_dot)   I_dot = command - v
    qdot_des  = k_q (q_cmd - q)
    delta     = (qdot_des - qdot(x, u_now)) / B(x, u_now)      B = d qdot / d delta, by AD

The term ``q - v_dot`` (v_dot from the model's own xdot by AD) inverts the outer loop as well: for
alpha it is the flight path's turn rate, the pitch rate an alpha hold must fly to stay put while
the path curves (``feedforward=False`` drops it).

``u_now`` holds the surfaces where the actuators have them, so the inversion is an exact Newton step
on the model's pitch acceleration (incremental form: the increment is added to the pitch component
of the surfaces' present positions; their other components come from the feed-forward, so a roll
increment another controller adds to the same elevons is not integrated by the actuators).
``|B|`` is kept above ``min_effectiveness`` so a vanishing dynamic pressure saturates the surfaces
instead of dividing by zero.
"""
import casadi as ca
import numpy as np

from ..analysis.closed_loop import Controller, Parameter, reported_signal, signal_rate, signal_value
from ..analysis.inputs import Constant, InputSignal
from ..core.signals import Signal
from ..errors import GHVInputError
from .axes import axis_map, axis_perturbed, axis_position, effectiveness
from .pid import HOLD_PARAMETERS, VARIABLES, _gain


class PitchNDI(Controller):
    """Dynamic-inversion hold of ``variable`` ('theta' or 'alpha') at ``command`` [rad].

    ``k_outer`` [1/s], ``k_i`` [1/s^2], ``k_q`` [1/s]: the bandwidths of the attitude and rate loops;
    ``min_effectiveness`` [1/s^2].
    """

    kind = "pitch_ndi"
    parameters = HOLD_PARAMETERS + (
        Parameter("k_outer", unit="1/s", default=0.5, description="attitude-loop bandwidth"),
        Parameter("k_i", unit="1/s^2", default=0.05, description="attitude-loop integral gain"),
        Parameter("k_q", unit="1/s", default=2.0, description="rate-loop bandwidth"),
    )

    def __init__(self, variable="theta", command=0.0, k_outer=0.5, k_i=0.05, k_q=2.0, min_effectiveness=1e-4,
                 feedforward=True):
        if variable not in VARIABLES:
            raise GHVInputError(f"variable: {variable!r} is not one of {', '.join(VARIABLES)}")
        self.variable = variable
        self.command = command if isinstance(command, InputSignal) else Constant(float(command))
        self.k_outer, self.k_i, self.k_q = _gain("k_outer", k_outer, True), _gain("k_i", k_i), _gain("k_q", k_q, True)
        self.min_effectiveness = _gain("min_effectiveness", min_effectiveness, True)
        self.feedforward = bool(feedforward)
        self.name = f"{variable}_hold_ndi"
        self.states = (Signal(f"{variable}_error_integral", "rad s", 0.1, -np.inf, np.inf,
                              f"integral of the {variable} error"),)
        self.outputs = (reported_signal(f"{variable}_command", "rad", f"commanded {variable}"),
                        reported_signal("pitch_rate_command", "rad/s", "commanded pitch rate"),
                        reported_signal("pitch_effectiveness", "1/s^2", "d q_dot / d delta_pitch, by AD"))

    def prepare(self, model, x0, u0, p):
        effectiveness(model, "pitch", x0, u0, p)     # refuses a vehicle without pitch authority

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        axis = axis_map(model, "pitch")
        cmd = self.command.expr(t)
        e = cmd - signal_value(model, x, y, self.variable)
        iq = model.states.index("q")
        q = x[iq]
        # a Newton step on the model's pitch acceleration from where the surfaces are now
        d = ca.SX.sym("d")
        xdot = model.f(x, axis_perturbed(model, "pitch", u_now, d), p)[0]
        qdot = xdot[iq]
        B = ca.jacobian(qdot, d)
        qdot0, B0, xdot0 = ca.substitute([qdot, B, xdot], [d], [0.0])
        q_cmd = self.k_outer * e + self.k_i * c[0]
        if self.feedforward:
            # the outer loop inverted too: the part of v_dot that is not q (the path's turn rate for
            # alpha, the Euler-rate coupling for theta), from the model's own xdot, by AD
            q_cmd = q_cmd + q - signal_rate(model, x, y, xdot0, self.variable)
        qdot_des = self.k_q * (q_cmd - q)
        Bs = ca.if_else(B0 >= 0, ca.fmax(B0, self.min_effectiveness), ca.fmin(B0, -self.min_effectiveness))
        delta = (qdot_des - qdot0) / Bs
        # the pitch component of the surfaces' positions plus the step; their other components (e.g. a
        # differential, the roll axis's) from the feed-forward, so that another controller's increment
        # on the same surfaces is not integrated through the actuators
        pitch_now, pitch_ff = axis_position(model, "pitch", u_now), axis_position(model, "pitch", u_ff)
        cmds = {name: u_ff[model.controls.index(name)] + w * (pitch_now + delta - pitch_ff) for name, w in axis.items()}
        return cmds, [e], {f"{self.variable}_command": cmd, "pitch_rate_command": q_cmd, "pitch_effectiveness": B0}

    def describe(self):
        return {"controller": self.name, "k_outer": self.k_outer, "k_i": self.k_i, "k_q": self.k_q,
                "feedforward": self.feedforward}
