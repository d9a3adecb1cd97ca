"""Fly a trajectory solution with the rigid body: is the plan flyable?

The trajectory problems optimise a point mass whose controls are the angle of attack and the bank
(the pitch trim a path constraint).  :func:`fly_solution` hands the solution to a quaternion 6-DOF
model of the same vehicle and flies it closed loop:

* the angle of attack of the solution as the command of a dynamic-inversion alpha hold on the pitch
  axis (:class:`~ghv_casadi.control.PitchNDI`: the elevons are found in flight, not taken from the plan);
* the bank of the solution as the roll command of the lateral stability augmentation
  (:class:`~ghv_casadi.control.LateralSAS`, designed at points along the plan and scheduled on
  Mach; the velocity bank of the plan is flown as the body roll
  angle, equal at zero sideslip and small alpha);
* every other control of the solution the 6-DOF model also has (throttle, canard) as feed-forward,
  a piecewise-linear table of time.

The 6-DOF starts at the solution's first point (speed, altitude, flight-path angle, heading,
position, weight; alpha and bank of the plan; body rates zero), with the pitch axis balanced
(q_dot = 0).  The result compares the flown path with the plan at the plan's samples.
"""
from dataclasses import dataclass

import numpy as np

from ..analysis.initial import flight_state, trim_axis
from ..analysis.inputs import Table
from ..analysis.simulate import Simulator
from ..control import LateralSAS, PitchNDI
from ..control.tracking import PlanTracker, design_tracking
from ..errors import GHVInputError
from ..physics.eom.rigid_body import is_rigid_body

#: the guidance's alpha commands stay this far inside the point-mass model's alpha range (the aerodynamic
#: data's, whose edge ends a flight)
ALPHA_COMMAND_MARGIN_RAD = 0.5 * np.pi / 180


@dataclass
class FlightCheck:
    """The plan flown in 6-DOF.

    Attributes
    ----------
    simulation : Simulation
    t_s : samples of the plan [s]; ``plan`` / ``flown``: ``{name: array}`` at those times (internal
    units: altitude ft, dynamic_pressure lbf/ft^2, mach, alpha rad);
    deviations : ``{name: max |flown - plan|}``; peak_surface_rad : the largest surface deflection;
    saturation_s : the first time a surface reaches its limit (within 0.1 deg), or None;
    deviations_before_saturation : the deviations up to then;
    corridor : ``{'lower_psf', 'upper_psf', 'min_psf', 'max_psf', 'inside'}`` or None.
    """

    simulation: object
    t_s: np.ndarray
    plan: dict
    flown: dict
    deviations: dict
    peak_surface_rad: float
    corridor: dict
    saturation_s: float = None
    deviations_before_saturation: dict = None
    tracker: object = None

    def summary(self):
        s = self.simulation
        out = {"status": s.status, "stop_reason": s.stop_reason, "flown_s": s.final_time_s,
               "plan_s": float(self.t_s[-1]),
               "max_deviation": {"altitude_ft": self.deviations["altitude"], "mach": self.deviations["mach"],
                                 "dynamic_pressure_psf": self.deviations["dynamic_pressure"],
                                 "alpha_deg": float(np.degrees(self.deviations["alpha"]))},
               "peak_surface_deg": float(np.degrees(self.peak_surface_rad)), "corridor": self.corridor,
               "surface_saturation_s": self.saturation_s,
               "max_deviation_before_saturation": {
                   "altitude_ft": self.deviations_before_saturation["altitude"],
                   "mach": self.deviations_before_saturation["mach"],
                   "dynamic_pressure_psf": self.deviations_before_saturation["dynamic_pressure"],
                   "alpha_deg": float(np.degrees(self.deviations_before_saturation["alpha"]))},
               "wall_s": s.info["wall_s"], "build_s": s.info["build_s"], "compile_s": s.info["compile_s"]}
        return out


def _plan(solution, per_interval):
    ts, xs, us, ys, free = [], [], [], [], []
    for ps in solution.phases:
        t, x, u, y = ps.dense(per_interval)
        if ts and abs(t[0] - ts[-1][-1]) < 1e-9:
            t, x, u, y = t[1:], x[:, 1:], u[:, 1:], y[:, 1:]
        ts.append(t)
        xs.append(x)
        us.append(u)
        ys.append(y)
        lo, hi = ps.phase.bounds("controls")
        free.append(np.repeat((hi > lo)[None, :], len(t), axis=0))      # the controls this phase leaves free
    m = solution.phases[0].model
    return m, np.concatenate(ts), np.hstack(xs), np.hstack(us), np.hstack(ys), np.vstack(free)


def fly_solution(solution, model, dt_s=0.01, per_interval=10, k_outer=0.5, k_i=0.1, k_q=2.0, compile="auto",
                 progress=None, lateral_designs=12, guidance=None, guidance_options=None, params=None,
                 weight_offset_lbf=0.0):
    """Fly ``solution`` (a point-mass trajectory) with ``model`` (a quaternion 6-DOF model of the same
    vehicle) -> :class:`FlightCheck`.  ``dt_s``: the RK4 step [s]; ``k_outer``, ``k_i``, ``k_q``: the
    alpha hold's bandwidths (:class:`~ghv_casadi.control.PitchNDI`); ``lateral_designs``: how many
    points of the plan the lateral SAS is designed at (scheduled on Mach between them).

    ``guidance``: None (the plan's alpha and bank flown open loop in the outer sense: drift is not
    corrected) or ``'tvlqr'``: the path-tracking guidance of :mod:`ghv_casadi.control.tracking`, its
    gains designed at the plan's samples on the solution's point-mass model, turning the errors in
    altitude, speed, flight-path angle and heading into the alpha, bank (and, where the plan is
    powered, throttle) commands; ``guidance_options``: :func:`~ghv_casadi.control.tracking.design_tracking`'s
    keywords (``error_scales``, ``control_scales``).

    ``params``: the 6-DOF's parameters (default the plan's: a dispersed vehicle flies the nominal
    plan, its guidance designed on the nominal point mass); ``weight_offset_lbf``: added to the
    plan's initial weight (a dispersed weight)."""
    if guidance not in (None, "tvlqr"):
        raise GHVInputError(f"fly_solution: guidance {guidance!r} is not None or 'tvlqr'")
    pm, t, x, u, y, free = _plan(solution, per_interval)
    for name in ("alpha", "bank"):
        if name not in pm.controls:
            raise GHVInputError(f"fly_solution: the solution's model has no control {name!r}")
    if not is_rigid_body(model):
        raise GHVInputError(f"fly_solution: {model.name} is not a quaternion 6-DOF model")

    def xs(name):
        return x[pm.states.index(name)]

    def us(name):
        return u[pm.controls.index(name)]

    def ys(name):
        return y[pm.outputs.index(name)]

    t0 = t[0]
    tt = tuple(float(v) for v in t - t0)
    plan_params = np.asarray(solution.phases[0].phase.params, float)
    if params is None:
        params = plan_params if len(model.params) else np.zeros(0)
    params = np.asarray(params, float)
    weight = float(xs("weight")[0]) + float(weight_offset_lbf) if "weight" in pm.states else None
    x0 = flight_state(model, float(ys("mach")[0]), float(xs("altitude")[0]), float(us("alpha")[0]),
                      float(xs("gamma")[0]), float(xs("heading")[0]), 0.0, float(us("bank")[0]), weight,
                      float(xs("latitude")[0]), float(xs("longitude")[0]))
    u0 = np.zeros(len(model.controls))
    inputs = {}
    for name in pm.controls.names:
        if name in model.controls and name not in ("alpha", "bank"):
            u0[model.controls.index(name)] = float(us(name)[0])
            inputs[name] = Table(tt, tuple(float(v) for v in us(name) - us(name)[0]))
    u0 = trim_axis(model, x0, u0, params, "pitch")
    alpha_cmd = Table(tt, tuple(float(v) for v in us("alpha")))
    bank_cmd = Table(tt, tuple(float(v) for v in us("bank")))
    # the lateral SAS designed at points along the plan, scheduled on Mach
    points = []
    for k in np.unique(np.linspace(0, len(t) - 1, lateral_designs).round().astype(int)):
        xk = flight_state(model, float(ys("mach")[k]), float(xs("altitude")[k]), float(us("alpha")[k]),
                          float(xs("gamma")[k]), float(xs("heading")[k]), 0.0, float(us("bank")[k]), weight,
                          float(xs("latitude")[k]), float(xs("longitude")[k]))
        uk = np.zeros(len(model.controls))
        for name in inputs:
            uk[model.controls.index(name)] = float(us(name)[k])
        try:
            points.append((xk, trim_axis(model, xk, uk, plan_params if len(model.params) else params, "pitch")))
        except GHVInputError:
            continue            # no pitch balance there: no design point
    controllers = [PitchNDI("alpha", alpha_cmd, k_outer=k_outer, k_i=k_i, k_q=k_q),
                   LateralSAS(roll_command=bank_cmd, design_points=points)]
    tracker = None
    if guidance == "tvlqr":
        names = [c for c in ("alpha", "bank", "throttle") if c in pm.controls]
        active = free[:, [pm.controls.index(c) for c in names]]
        design = design_tracking(pm, t, x, u, plan_params, active=active, controls=tuple(names),
                                 **(guidance_options or {}))
        margin = {"alpha": ALPHA_COMMAND_MARGIN_RAD}
        limits = {c: (pm.controls[c].lower + margin.get(c, 0.0), pm.controls[c].upper - margin.get(c, 0.0))
                  for c in names}
        tracker = PlanTracker(design, {"alpha": controllers[0], "bank": controllers[1]}, t0_s=t0,
                              command_limits=limits)
        if "throttle" in inputs and np.any(design.K[:, names.index("throttle")]):
            del inputs["throttle"]                # the guidance commands it (plan + correction): no table as well
        controllers = [tracker] + controllers
    duration = float(np.floor((t[-1] - t0) / dt_s) * dt_s)
    sim = Simulator(model, x0, u0, params, inputs=inputs, controllers=controllers, actuators=None, dt_s=dt_s,
                    output_dt_s=dt_s, validity=True, compile=compile).run(duration, progress=progress)
    keep = (t - t0) <= sim.final_time_s + 1e-9
    tp = t[keep] - t0
    plan = {"altitude": xs("altitude")[keep], "mach": ys("mach")[keep],
            "dynamic_pressure": ys("dynamic_pressure")[keep], "alpha": us("alpha")[keep], "gamma": xs("gamma")[keep]}
    flown = {k: np.interp(tp, sim.t, sim.signal(k)) for k in plan}
    dev = {k: float(np.max(np.abs(flown[k] - plan[k]))) for k in plan}
    surfaces = [s for s in model.controls if s.role == "surface"]
    pos = np.column_stack([sim.control(s.name) for s in surfaces])
    peak = float(np.max(np.abs(pos)))
    at_limit = np.any((pos <= np.array([s.lower for s in surfaces]) + 0.1 * np.pi / 180)
                      | (pos >= np.array([s.upper for s in surfaces]) - 0.1 * np.pi / 180), axis=1)
    sat = float(sim.t[np.argmax(at_limit)]) if at_limit.any() else None
    before = tp <= (sat if sat is not None else np.inf)
    dev_sat = {k: float(np.max(np.abs(flown[k][before] - plan[k][before]))) if before.any() else 0.0 for k in plan}
    corridor = None
    lo_hi = solution.problem.corridor_psf
    if lo_hi:
        q = sim.output("dynamic_pressure")
        corridor = {"lower_psf": float(lo_hi[0]), "upper_psf": float(lo_hi[1]), "min_psf": float(q.min()),
                    "max_psf": float(q.max()), "inside": bool(q.min() >= lo_hi[0] and q.max() <= lo_hi[1])}
    return FlightCheck(sim, tp + t0, plan, flown, dev, peak, corridor, sat, dev_sat, tracker)
