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
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ..analysis.closed_loop import Limit, axis_map
from ..analysis.initial import flight_state, trim_axis
from ..analysis.inputs import Table
from ..analysis.simulate import Simulator
from ..control import LateralSAS, PitchNDI
from ..control.axes import pitch_trim_slope
from ..control.tracking import SCHEDULES, PlanTracker, design_tracking
from ..errors import GHVInputError
from ..physics.eom.rigid_body import WIND_PARAMS, is_rigid_body, steady_wind_ned
from ..physics.frames import dcm_body_to_ned

#: a surface this close to its limit is saturated [rad]
SATURATION_MARGIN_RAD = 0.1 * np.pi / 180
#: the guidance's alpha commands stay this far inside the point-mass model's alpha range (the aerodynamic
#: data's, whose edge ends a flight)
ALPHA_COMMAND_MARGIN_RAD = 1.5 * np.pi / 180


@dataclass
class FlightCheck:
    """The plan flown in 6-DOF.

    Attributes
    ----------
    simulation : Simulation
    t_s : the times compared [s]: the plan's samples (on an energy schedule, as many flight times);
    ``plan`` / ``flown``: ``{name: array}`` there (internal units: altitude ft, dynamic_pressure
    lbf/ft^2, mach, alpha rad; on an energy schedule the plan at the guidance's paced clock);
    deviations : ``{name: max |flown - plan|}``; peak_surface_rad : the largest surface deflection;
    saturation_s : the first time a surface reaches its limit (within :data:`SATURATION_MARGIN_RAD`), or
    None; saturated_time_s : how long the surfaces spend there [s];
    deviations_before_saturation : the deviations up to then;
    corridor : ``{'lower_psf', 'upper_psf', 'min_psf', 'max_psf', 'inside'}`` or None (the floor and
        ``min_psf`` where the plan's phase bounds the dynamic pressure from below: :func:`_plan`;
        ``min_psf`` None where the flight never got there);
    plan_duration_s : the plan's duration [s]; floor_held : at each flight sample, whether the
    corridor's floor holds there (the plan's phase bounds q from below), or None (no corridor).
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
    plan_duration_s: float = None
    saturated_time_s: float = 0.0
    floor_held: np.ndarray = None

    def summary(self):
        s = self.simulation
        out = {"status": s.status, "stop_reason": s.stop_reason, "flown_s": s.final_time_s,
               "plan_s": self.plan_duration_s,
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
    """The plan's samples over all its phases -> (model, t, x, u, y, free controls, floor): ``floor``
    is true where the sample's phase bounds the dynamic pressure from below (the corridor's floor
    holds there; a runway climb-out below it has only the ceiling)."""
    ts, xs, us, ys, free, floor = [], [], [], [], [], []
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
        floor.append(np.full(len(t), ps.phase.path.get("dynamic_pressure", (-np.inf, np.inf))[0] > 0))
    m = solution.phases[0].model
    return (m, np.concatenate(ts), np.hstack(xs), np.hstack(us), np.hstack(ys), np.vstack(free),
            np.concatenate(floor))


#: how far the guidance may take each control from the plan's (library units): a larger alpha correction
#: buys drag faster than lift where the drag rises steeply (at Mach 3.6-4 on the ascent), and a vehicle
#: that cannot gain energy stalls an energy-scheduled plan
CORRECTION_LIMITS = {"alpha": 3.0 * np.pi / 180}
#: the guidance keeps the pitch surfaces this far inside their travel (PlanTracker's pitch-authority protection)
PITCH_MARGIN_RAD = 6.0 * np.pi / 180
#: where the plan itself flies its pitch surfaces closer to a stop than PITCH_MARGIN_RAD (reentry_full.toml's
#: hypersonic glide trims at -19 of -20 deg), the guidance keeps the plan's own margin less a slack, this
#: at the stop and shrinking linearly to none at PITCH_MARGIN_RAD: a margin the plan does not have would
#: shift alpha off the plan all along (by 1.5 deg, 2,000 ft low on that glide)
PLAN_MARGIN_SLACK_RAD = 0.5 * np.pi / 180
#: what the guidance's altitude loop flies: the plan's geometric altitude or its air density
ALTITUDES = ("geometric", "density")
#: the guidance a flight may have, by the names of the files and the command line: the path-tracking
#: TV-LQR, or none (the alpha hold flies the plan's alpha)
GUIDANCE = ("tvlqr", "none")
#: on an energy schedule, how much longer than the plan a flight may take to reach its end
ENERGY_OVERRUN = 1.5
#: the initial-state errors a flight can start with (:meth:`PlanFlight.fly`'s ``initial_errors``):
#: ``{name: unit}``, offsets on the plan's first point
INITIAL_ERRORS = {"initial_altitude": "ft", "initial_airspeed": "ft/s", "initial_gamma": "rad",
                  "initial_heading": "rad"}


def flight_params(model, plan_model, plan_params):
    """The 6-DOF ``model``'s parameter vector for a plan solved with ``plan_model`` at ``plan_params``:
    each parameter the two models share by name takes the plan's value, the others (the 6-DOF's own,
    e.g. a wind) their defaults."""
    p = np.array(model.default_params, float)
    for i, name in enumerate(model.params.names):
        if name in plan_model.params:
            p[i] = float(plan_params[plan_model.params.index(name)])
    return p


def in_the_wind(model, x, params):
    """``x`` (a rigid-body state whose body velocity is the plan's, relative to still air) moved into the
    steady wind of ``params`` (:data:`~ghv_casadi.physics.eom.rigid_body.WIND_PARAMS`): the wind added
    to the velocity over the ground, so the velocity relative to the air (airspeed, alpha, beta) is
    the plan's — a vehicle that has been flying in the air mass, not one hit by a gust at t = 0.
    Unchanged for a model without wind parameters or in still air."""
    if not all(n in model.params for n in WIND_PARAMS):
        return x
    wind = np.array([params[model.params.index(n)] for n in WIND_PARAMS], float)
    if not wind.any():
        return x
    x = np.array(x, float)
    wind = steady_wind_ned(wind, x[model.states.index("altitude")])     # the wind where the vehicle is
    iu, iq = model.states.index("u"), model.states.index("q0")
    C_nb = np.asarray(ca.evalf(dcm_body_to_ned(ca.DM(x[iq:iq + 4]))), float)
    x[iu:iu + 3] += C_nb.T @ wind
    return x


class PlanFlight:
    """A trajectory solution made ready to fly in 6-DOF: the plan sampled, the inner loops (and the
    guidance) designed on the nominal vehicle along it, the closed loop built once
    (:class:`~ghv_casadi.analysis.simulate.Simulator`).  :meth:`fly` flies it, as often as needed, with
    the nominal vehicle or a dispersed one (other parameters, weight, initial state): the same graph
    and compiled code every time.  Arguments as :func:`fly_solution`'s."""

    def __init__(self, solution, model, dt_s=0.01, per_interval=10, k_outer=0.5, k_i=0.1, k_q=2.0, compile="auto",
                 lateral_designs=12, guidance=None, guidance_options=None, schedule="time", correction_limits=None,
                 altitude="geometric", protect=True):
        if guidance not in (None, "tvlqr"):
            raise GHVInputError(f"fly_solution: guidance {guidance!r} is not None or 'tvlqr'")
        if schedule not in SCHEDULES:
            raise GHVInputError(f"fly_solution: schedule {schedule!r} is not one of {', '.join(SCHEDULES)}")
        if schedule == "energy" and guidance is None:
            raise GHVInputError("fly_solution: schedule 'energy' needs the guidance (guidance='tvlqr')")
        if altitude not in ALTITUDES:
            raise GHVInputError(f"fly_solution: altitude {altitude!r} is not one of {', '.join(ALTITUDES)}")
        self.schedule, self.altitude = schedule, altitude
        pm, t, x, u, y, free, floor = _plan(solution, per_interval)
        self._floor = floor
        for name in ("alpha", "bank"):
            if name not in pm.controls:
                raise GHVInputError(f"fly_solution: the solution's model has no control {name!r}")
        if not is_rigid_body(model):
            raise GHVInputError(f"fly_solution: {model.name} is not a quaternion 6-DOF model")
        self.solution, self.model, self.plan_model, self.dt_s = solution, model, pm, dt_s
        self._t, self._x, self._u, self._y = t, x, u, y
        xs, us, ys = self._xs, self._us, self._ys
        t0 = t[0]
        tt = tuple(float(v) for v in t - t0)
        plan_params = np.asarray(solution.phases[0].phase.params, float)    # the plan's (its margins)
        # the vehicle flown: the plan's parameters without its design margins
        self.params = flight_params(model, pm, np.asarray(solution.phases[0].phase.flown_params, float))
        plan_weight = float(xs("weight")[0]) if "weight" in pm.states else None
        self.plan_weight_lbf = plan_weight
        self._base = np.zeros(len(model.controls))
        inputs = {}
        for name in pm.controls.names:
            if name in model.controls and name not in ("alpha", "bank"):
                self._base[model.controls.index(name)] = float(us(name)[0])
                inputs[name] = Table(tt, tuple(float(v) for v in us(name) - us(name)[0]))
        x0, u0 = self.start(self.params)
        alpha_cmd = Table(tt, tuple(float(v) for v in us("alpha")))
        bank_cmd = Table(tt, tuple(float(v) for v in us("bank")))
        # the lateral SAS designed at points along the plan, scheduled on Mach, on the nominal vehicle
        # (the plan's weight and parameters: a dispersed flight is the nominal's graph with other inputs)
        points = []
        for k in np.unique(np.linspace(0, len(t) - 1, lateral_designs).round().astype(int)):
            xk = flight_state(model, float(ys("mach")[k]), float(xs("altitude")[k]), float(us("alpha")[k]),
                              float(xs("gamma")[k]), float(xs("heading")[k]), 0.0, float(us("bank")[k]),
                              float(xs("weight")[k]) if plan_weight is not None else None,
                              float(xs("latitude")[k]), float(xs("longitude")[k]))
            uk = np.zeros(len(model.controls))
            for name in inputs:
                uk[model.controls.index(name)] = float(us(name)[k])
            try:
                points.append((xk, trim_axis(model, xk, uk, self.params, "pitch")))
            except GHVInputError:
                continue            # no pitch balance there: no design point
        controllers = [PitchNDI("alpha", alpha_cmd, k_outer=k_outer, k_i=k_i, k_q=k_q),
                       LateralSAS(roll_command=bank_cmd, design_points=points, design_params=self.params)]
        self.tracker = None
        if guidance == "tvlqr":
            names = [c for c in ("alpha", "bank", "throttle") if c in pm.controls]
            active = free[:, [pm.controls.index(c) for c in names]]
            design = design_tracking(pm, t, x, u, plan_params, active=active, controls=tuple(names),
                                     **(guidance_options or {}))
            margin = {"alpha": ALPHA_COMMAND_MARGIN_RAD}
            limits = {c: (pm.controls[c].lower + margin.get(c, 0.0), pm.controls[c].upper - margin.get(c, 0.0))
                      for c in names}
            self.tracker = PlanTracker(design, {"alpha": controllers[0], "bank": controllers[1]}, t0_s=t0,
                                       command_limits=limits, schedule=schedule,
                                       correction_limits=dict(CORRECTION_LIMITS, **(correction_limits or {})),
                                       density_plan=ys("density") if altitude == "density" else None,
                                       pitch_margin_rad=self._pitch_margins(model) if protect else None,
                                       full_margin_rad=PITCH_MARGIN_RAD,
                                       pitch_slope=_pitch_slopes(model, points, self.params) if protect else None,
                                       corridor_psf=solution.problem.corridor_psf if protect else None,
                                       corridor_floor=floor)
            for name in self.tracker.direct_controls:
                inputs.pop(name, None)            # the guidance commands it (plan + correction): no table as well
            controllers = [self.tracker] + controllers
        # on an energy schedule the flight ends where the paced clock reaches the plan's end, given
        # ENERGY_OVERRUN times the plan's duration to get there
        span = (t[-1] - t0) * (ENERGY_OVERRUN if schedule == "energy" else 1.0)
        self.duration_s = float(np.floor(span / dt_s) * dt_s)
        self.plan_duration_s = float(t[-1] - t0)
        limits = [Limit("plan_time", -np.inf, self.tracker.end_s, "end")] if schedule == "energy" else []
        self.simulator = Simulator(model, x0, u0, self.params, inputs=inputs, controllers=controllers, actuators=None,
                                   dt_s=dt_s, output_dt_s=dt_s, validity=True, compile=compile, limits=limits)

    def _pitch_margins(self, model):
        """The pitch surfaces' margin the guidance keeps at each plan sample [rad]: :data:`PITCH_MARGIN_RAD`,
        or where the plan's own pitch axis (its model's ``control_axes['pitch']``, if it has one) is
        nearer a stop, that distance less a slack (:data:`PLAN_MARGIN_SLACK_RAD` at the stop, none at
        :data:`PITCH_MARGIN_RAD`), at least :data:`SATURATION_MARGIN_RAD`."""
        margin = np.full(len(self._t), PITCH_MARGIN_RAD)
        pm = self.plan_model
        if "pitch" in pm.vehicle.control_axes:
            own = margin.copy()
            for name, w in axis_map(pm, "pitch").items():
                c, pos = pm.controls[name], self._us(name)
                own = np.minimum(own, np.minimum(pos - c.lower, c.upper - pos) / abs(w))
            margin = np.maximum(own - PLAN_MARGIN_SLACK_RAD * (1.0 - own / PITCH_MARGIN_RAD), SATURATION_MARGIN_RAD)
        return margin

    def _xs(self, name):
        return self._x[self.plan_model.states.index(name)]

    def _us(self, name):
        return self._u[self.plan_model.controls.index(name)]

    def _ys(self, name):
        return self._y[self.plan_model.outputs.index(name)]

    def start(self, params, weight_offset_lbf=0.0, initial_errors=None):
        """The 6-DOF's initial state and pitch-balanced controls at the plan's first point -> (x0, u0),
        for a vehicle with ``params``, ``weight_offset_lbf`` added to the plan's weight and
        ``initial_errors`` (``{name: offset}`` of :data:`INITIAL_ERRORS`, internal units)."""
        xs, us, ys = self._xs, self._us, self._ys
        err = dict(initial_errors or {})
        for name in err:
            if name not in INITIAL_ERRORS:
                raise GHVInputError(f"initial_errors: {name!r} is not one of {', '.join(INITIAL_ERRORS)}")
        weight = self.plan_weight_lbf + float(weight_offset_lbf) if self.plan_weight_lbf is not None else None
        alt = float(xs("altitude")[0]) + err.get("initial_altitude", 0.0)
        mach = float(ys("mach")[0])
        if err.get("initial_altitude") or err.get("initial_airspeed"):
            speed = float(ys("airspeed")[0]) + err.get("initial_airspeed", 0.0)
            mach = speed / float(self.model.speed_of_sound(alt))
        x0 = flight_state(self.model, mach, alt, float(us("alpha")[0]),
                          float(xs("gamma")[0]) + err.get("initial_gamma", 0.0),
                          float(xs("heading")[0]) + err.get("initial_heading", 0.0), 0.0, float(us("bank")[0]),
                          weight, float(xs("latitude")[0]), float(xs("longitude")[0]))
        params = np.asarray(params, float)
        x0 = in_the_wind(self.model, x0, params)
        return x0, trim_axis(self.model, x0, self._base.copy(), params, "pitch")

    def fly(self, params=None, weight_offset_lbf=0.0, initial_errors=None, progress=None):
        """Fly the plan -> :class:`FlightCheck`.  ``params``: the 6-DOF's parameters (default the
        plan's; a dispersed vehicle flies the nominal plan, its guidance and SAS designed on the
        nominal); ``weight_offset_lbf`` [lbf] is added to the plan's initial weight;
        ``initial_errors``: offsets of the start (:data:`INITIAL_ERRORS`, internal units: ft, ft/s, rad)."""
        params = self.params if params is None else np.asarray(params, float)
        x0, u0 = self.start(params, weight_offset_lbf, initial_errors)
        sim = self.simulator.run(self.duration_s, progress=progress, x0=x0, params=params, controls=u0)
        if self.schedule == "energy" and sim.status == "completed" and not sim.stop_reason:
            sim = replace(sim, status="stopped", stop_reason=f"the plan's end not reached in "
                                                               f"{ENERGY_OVERRUN:g} x its duration")
        return _check(self.solution, self.model, self._t, self._x, self._u, self._y, sim, self.tracker, self._floor)


def _pitch_slopes(model, points, params):
    """(Mach, d(pitch trim)/d(alpha)) at the SAS's design points along the plan, sorted by Mach."""
    rows = sorted((float(model(x, u, params)[1][model.outputs.index("mach")]), pitch_trim_slope(model, x, u, params))
                  for x, u in points)
    keep = [k for k in range(len(rows)) if k == 0 or rows[k][0] > rows[k - 1][0] + 1e-6]
    return tuple(rows[k][0] for k in keep), tuple(rows[k][1] for k in keep)


def fly_solution(solution, model, dt_s=0.01, per_interval=10, k_outer=0.5, k_i=0.1, k_q=2.0, compile="auto",
                 progress=None, lateral_designs=12, guidance=None, guidance_options=None, params=None,
                 weight_offset_lbf=0.0, initial_errors=None, schedule="time", altitude="geometric", protect=True):
    """Fly ``solution`` (a point-mass trajectory) with ``model`` (a quaternion 6-DOF model of the same
    vehicle) -> :class:`FlightCheck`.  ``dt_s``: the RK4 step [s]; ``k_outer``, ``k_i``, ``k_q``: the
    alpha hold's bandwidths (:class:`~ghv_casadi.control.PitchNDI`); ``lateral_designs``: how many
    points of the plan the lateral SAS is designed at (scheduled on Mach between them).

    ``guidance``: None (the plan's alpha and bank flown open loop in the outer sense: drift is not
    corrected) or ``'tvlqr'``: the path-tracking guidance of :mod:`ghv_casadi.control.tracking`, its
    gains designed at the plan's samples on the solution's point-mass model, turning the errors in
    altitude, speed, flight-path angle and heading into the alpha, bank (and, where the plan is
    powered, throttle) commands; ``guidance_options``: :func:`~ghv_casadi.control.tracking.design_tracking`'s
    keywords (``error_scales``, ``control_scales``); ``schedule``: the guidance's tables on ``'time'``
    or ``'energy'`` (:mod:`ghv_casadi.control.tracking`: the plan's clock paced by the vehicle's energy,
    the flight ending where that clock reaches the plan's end, within :data:`ENERGY_OVERRUN` times the
    plan's duration; the deviations are then measured against the plan at the guidance's paced
    clock); ``altitude``: what the guidance's altitude loop flies, ``'geometric'`` or ``'density'``
    (the plan's air density, :class:`~ghv_casadi.control.tracking.PlanTracker`); ``protect``: the
    guidance shifts its alpha command to keep the pitch surfaces :data:`PITCH_MARGIN_RAD` off their
    stops, and near an edge of the problem's dynamic-pressure corridor flies towards its inside.

    ``params``: the 6-DOF's parameters (default the plan's, by name: :func:`flight_params`; a
    dispersed vehicle flies the nominal plan, its guidance and SAS designed on the nominal);
    ``weight_offset_lbf``: added to the plan's initial weight (a dispersed weight);
    ``initial_errors``: ``{name: offset}`` of the start (:data:`INITIAL_ERRORS`).  To fly one plan
    many times, build a :class:`PlanFlight` once and call its :meth:`~PlanFlight.fly`."""
    flight = PlanFlight(solution, model, dt_s, per_interval, k_outer, k_i, k_q, compile, lateral_designs, guidance,
                        guidance_options, schedule, altitude=altitude, protect=protect)
    return flight.fly(params, weight_offset_lbf, initial_errors, progress)


def _check(solution, model, t, x, u, y, sim, tracker, floor=None):
    """The flight ``sim`` against the plan (samples ``t``, ``x``, ``u``, ``y``; ``floor``: where the
    corridor's floor holds, :func:`_plan`) -> :class:`FlightCheck`."""
    pm = solution.phases[0].model
    t0 = t[0]
    plan = {"altitude": x[pm.states.index("altitude")], "mach": y[pm.outputs.index("mach")],
            "dynamic_pressure": y[pm.outputs.index("dynamic_pressure")],
            "alpha": u[pm.controls.index("alpha")], "gamma": x[pm.states.index("gamma")]}
    # the plan time the guidance flies at each flight sample: its paced clock, or the flight's own
    paced = tracker is not None and tracker.schedule == "energy"
    plan_time = sim.reported[:, sim.reported_names.index("plan_time")] if paced else sim.t
    if paced:
        # the plan at the guidance's own (paced) plan time, at as many flight times as the plan has samples
        tp = np.linspace(0.0, sim.final_time_s, len(t))
        plan = {k: np.interp(np.interp(tp, sim.t, plan_time), t - t0, v) for k, v in plan.items()}
    else:
        keep = (t - t0) <= sim.final_time_s + 1e-9
        tp = t[keep] - t0
        plan = {k: v[keep] for k, v in plan.items()}
    flown = {k: np.interp(tp, sim.t, sim.signal(k)) for k in plan}
    dev = {k: float(np.max(np.abs(flown[k] - plan[k]))) for k in plan}
    surfaces = [s for s in model.controls if s.role == "surface"]
    pos = np.column_stack([sim.control(s.name) for s in surfaces])
    peak = float(np.max(np.abs(pos)))
    at_limit = np.any((pos <= np.array([s.lower for s in surfaces]) + SATURATION_MARGIN_RAD)
                      | (pos >= np.array([s.upper for s in surfaces]) - SATURATION_MARGIN_RAD), axis=1)
    sat = float(sim.t[np.argmax(at_limit)]) if at_limit.any() else None
    saturated = float(np.sum(np.diff(sim.t, append=sim.t[-1])[at_limit]))
    before = tp <= (sat if sat is not None else np.inf)
    dev_sat = {k: float(np.max(np.abs(flown[k][before] - plan[k][before]))) if before.any() else 0.0 for k in plan}
    corridor, held = None, None
    lo_hi = solution.problem.corridor_psf
    if lo_hi:
        q = sim.output("dynamic_pressure")
        held = np.ones(len(sim.t), bool)
        if floor is not None and not floor.all():
            held = np.interp(plan_time, t - t0, floor.astype(float)) > 0.5     # where the plan's phase holds it
        q_min = float(q[held].min()) if held.any() else None        # None: the flight never reached the floor
        corridor = {"lower_psf": float(lo_hi[0]), "upper_psf": float(lo_hi[1]), "min_psf": q_min,
                    "max_psf": float(q.max()),
                    "inside": bool((q_min is None or q_min >= lo_hi[0]) and q.max() <= lo_hi[1])}
    return FlightCheck(sim, tp + t0, plan, flown, dev, peak, corridor, sat, dev_sat, tracker, float(t[-1] - t0),
                       saturated, held)
