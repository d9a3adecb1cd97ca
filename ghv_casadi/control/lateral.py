"""Lateral stability augmentation: yaw damper and roll-attitude hold, designed by LQR at the start.

At the initial condition the lateral-directional model (beta, phi, p, r; inputs: the roll and yaw
axes of ``Vehicle.control_axes``) is linearized exactly by AD -- no trim is needed, the state may
be descending -- and an LQR gives the feedback::

    [roll, yaw] increments = -(qbar_0 / qbar) K [beta, phi - phi_cmd, p, r]

The rudder row is the yaw damper (its r gain) with sideslip feedback; the roll row the roll hold.
With ``design_points`` (states along a planned path, e.g. an optimal trajectory's) the LQR is designed
at each and K is scheduled on the measured Mach number (linear between the points' Machs, held
beyond): a long flight over a wide Mach range keeps a design near where it flies (one design made at
Mach 2 drives the roll loop into an actuator limit cycle by Mach 5).  ``qbar_scaling`` multiplies
the gains by qbar_0 / qbar (clipped to [0.02, 1]) instead.
The commands are increments on top of the other controllers' (the roll axis shares the elevons
with the pitch axis).
"""
import casadi as ca
import numpy as np

from ..analysis.closed_loop import Controller, Parameter, reported_signal
from ..analysis.inputs import Constant, InputSignal
from .axes import axis_command
from .lqr import coordinates_expr, local_design

LATERAL_STATES = ("beta", "phi", "p", "r")


class LateralSAS(Controller):
    """LQR yaw damper and roll hold at ``roll_command`` [rad]; ``Q`` weights on (beta, phi, p, r)
    [1/rad^2, 1/(rad/s)^2], ``R`` on (roll, yaw) [1/rad^2].  ``design_points``: ``[(x, u)]`` to design
    at and schedule the gains on Mach between; ``design_params``: the parameters those designs assume
    (default the flown vehicle's; a dispersed vehicle flown with the nominal's SAS passes the nominal's)."""

    name = "lateral_sas"
    kind = "lateral_sas"
    additive = True
    parameters = (
        Parameter("Q", "numbers", unit="1/rad^2, 1/(rad/s)^2", default=(100.0, 10.0, 1.0, 10.0),
                  description="state weights on beta, phi, p, r"),
        Parameter("R", "numbers", unit="1/rad^2", default=(1.0, 1.0), description="input weights on roll, yaw"),
        Parameter("roll_command", unit="rad", default=0.0, description="the held roll angle"),
    )

    def __init__(self, Q=(100.0, 10.0, 1.0, 10.0), R=(1.0, 1.0), roll_command=0.0, qbar_scaling=False,
                 design_points=None, design_params=None):
        self.Q, self.R = np.asarray(Q, float), np.asarray(R, float)
        self.roll_command = roll_command if isinstance(roll_command, InputSignal) else Constant(float(roll_command))
        self.qbar_scaling = bool(qbar_scaling)
        self.outputs = (reported_signal("roll_command", "rad", "commanded roll angle"),
                        reported_signal("roll_increment", "rad", "roll-axis increment (the roll control axis)"),
                        reported_signal("yaw_increment", "rad", "yaw-axis (rudder) increment"))
        self.design = None
        self.qbar0 = None
        self.design_points = list(design_points or [])
        self.design_params = None if design_params is None else np.asarray(design_params, float)
        self.schedule = None

    def prepare(self, model, x0, u0, p):
        self.design = local_design(model, x0, u0, p, LATERAL_STATES, ("roll", "yaw"), self.Q, self.R)
        self.qbar0 = float(model(x0, u0, p)[1][model.outputs.index("dynamic_pressure")])
        if self.design_points:
            p = p if self.design_params is None else self.design_params
            pts = []
            for x, u in self.design_points:
                mach = float(model(x, u, p)[1][model.outputs.index("mach")])
                pts.append((mach, local_design(model, x, u, p, LATERAL_STATES, ("roll", "yaw"), self.Q, self.R).K))
            pts.sort(key=lambda mk: mk[0])
            machs = np.array([mk[0] for mk in pts])
            keep = np.concatenate([[True], np.diff(machs) > 1e-6])
            self.schedule = (machs[keep], np.stack([mk[1].ravel() for mk in pts])[keep])

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        cmd = self.roll_command.expr(t)
        z = coordinates_expr(model, x, LATERAL_STATES) - ca.vertcat(0, cmd, 0, 0)
        if "beta" in model.outputs:
            # the sideslip the air sees (the model's output: in a wind it is not the body velocity's over
            # the ground, which a yaw damper would otherwise hold at zero by crabbing against the wind)
            z = ca.vertcat(y[model.outputs.index("beta")], z[1:])
        scale = 1.0
        if self.qbar_scaling:
            scale = ca.fmin(ca.fmax(self.qbar0 / ca.fmax(y[model.outputs.index("dynamic_pressure")], 1e-6), 0.02), 1.0)
        if self.schedule is not None and len(self.schedule[0]) > 1:
            from .schedule import _interp
            K = ca.reshape(_interp(self.schedule[0], self.schedule[1], y[model.outputs.index("mach")]), 4, 2).T
        else:
            K = ca.DM(self.design.K)
        du = -scale * ca.mtimes(K, z)
        zero = [0.0] * len(model.controls)
        cmds = axis_command(model, "yaw", zero, du[1])
        for name, v in axis_command(model, "roll", zero, du[0]).items():
            cmds[name] = cmds.get(name, 0.0) + v
        return cmds, [], {"roll_command": cmd, "roll_increment": du[0], "yaw_increment": du[1]}

    def describe(self):
        d = {"controller": self.name, "Q": self.Q.tolist(), "R": self.R.tolist(), "qbar_scaling": self.qbar_scaling}
        if self.schedule is not None:
            d["scheduled_on_mach"] = self.schedule[0].tolist()
        if self.design is not None:
            d.update({"K": self.design.K.tolist(), "qbar0_psf": self.qbar0,
                      "eigenvalues": [[float(e.real), float(e.imag)] for e in self.design.eigenvalues]})
        return d
