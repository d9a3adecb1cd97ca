"""Rolls on the runway: the take-off from rest to lift-off (:func:`takeoff`), the landing from
touchdown to a stop (:func:`landing_roll`).

A model of the ground roll (e.g. ``ghv_ground_roll``: states ``distance`` [ft], ``velocity`` [ft/s],
``weight`` [lbf]; controls with ``alpha``, the pitch attitude, and ``brake``; the output
``normal_force`` [lbf]) is integrated in time by SciPy's ``solve_ivp`` (DOP853, relative tolerance
1e-10), restarted at every kink of the control schedule, the trajectory sampled every
:data:`SAMPLE_S` from the dense output.

Take-off, from rest: the roll at the ground attitude with the other controls as given (full
throttle); at the rotation speed V_R the attitude rises at ``rotation_rate_rad_s`` to
``rotation_alpha_rad`` and is held; the run ends at lift-off, where the normal force on the wheels
reaches zero (an event of the integrator), or at the runway's end, a standstill or ``t_max_s``.  The
default V_R is the speed from which the rotation, at its rate, reaches its attitude as the vehicle
reaches the lowest speed at which it lifts off there (:func:`liftoff_speed`, V_LO): V_R = V_LO - a
t_rot, with a the acceleration on the ground at V_LO and t_rot the rotation's duration, so the
vehicle leaves the runway at about the attitude limit and V_LO (a later rotation lifts off faster).

Landing, from touchdown: the attitude held, the nose lowered to the ground attitude, then the brakes;
the engine idle; the run ends at the stop.

Results are data (:class:`Takeoff`, :class:`Landing`).  Checks of the physics in
``tests/test_takeoff.py``: the distances against the classical integral over speed (Anderson,
*Aircraft Performance and Design*, 1999, sec. 6.7, :func:`distance_by_quadrature`) and the
work-energy balance of each trajectory (:func:`energy_balance`).
"""
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..core.interrupt import check
from ..errors import GHVInputError
from ..units import FT_S_PER_KT, G0_FT_S2

#: the spacing [s] of the returned trajectory (from the integrator's dense output)
SAMPLE_S = 0.05


@dataclass(frozen=True)
class Takeoff:
    """A take-off ground roll.

    Attributes
    ----------
    lifted_off : bool
        The normal force reached zero on the runway.
    end : str
        Why the run ended: 'lift-off', 'runway end', 'standstill', 'time limit'.
    distance_ft, time_s : float
        At the end (the ground roll's length and duration).
    rotation_speed_ft_s, liftoff_speed_ft_s : float
        V_R, and the speed at the end.
    propellant_lbf : float
        Propellant used on the runway.
    rotation_alpha_rad, rotation_rate_rad_s : float
    t, x, u, y : arrays
        The trajectory: times [s] (n), states (n, nx), controls (n, nu), outputs (n, ny), in
        library units.
    """

    model: object
    lifted_off: bool
    end: str
    distance_ft: float
    time_s: float
    rotation_speed_ft_s: float
    liftoff_speed_ft_s: float
    propellant_lbf: float
    rotation_alpha_rad: float
    rotation_rate_rad_s: float
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)

    def summary(self):
        """The headline figures, edge units named (with the vehicle's tyre speed rating, where it
        gives one, and whether the roll stayed below it)."""
        return {**_tyre(self.model, self.liftoff_speed_ft_s), "lifted_off": self.lifted_off, "end": self.end,
                "ground_roll_ft": self.distance_ft,
                "time_s": self.time_s, "rotation_speed_kt": self.rotation_speed_ft_s / FT_S_PER_KT,
                "liftoff_speed_kt": self.liftoff_speed_ft_s / FT_S_PER_KT,
                "liftoff_speed_ft_s": self.liftoff_speed_ft_s,
                "propellant_lbf": self.propellant_lbf, "rotation_alpha_deg": np.degrees(self.rotation_alpha_rad)}


def _tyre(model, speed_ft_s):
    """The vehicle's tyre speed rating [kt] and whether ``speed_ft_s`` is within it (none if the
    vehicle gives no rating)."""
    rating = getattr(model.vehicle, "tyre_speed_rating_ft_s", None)
    if rating is None:
        return {}
    return {"tyre_speed_rating_kt": rating / FT_S_PER_KT, "within_tyre_rating": bool(speed_ft_s <= rating)}


def _controls(model, controls, alpha):
    """The control vector of ``{name: value}`` (unnamed ones 0), with ``alpha`` when it is given."""
    values = dict(controls) if alpha is None else {**controls, "alpha": alpha}
    return model.controls.vector(values, default=np.zeros(len(model.controls)), argname="controls")


def liftoff_speed(model, weight_lbf, alpha_rad, controls, params=None, v_max_ft_s=2000.0):
    """The lowest speed [ft/s] at which the normal force is zero at attitude ``alpha_rad``
    (``controls`` the others), or None if there is none below ``v_max_ft_s``."""
    p = model.default_params if params is None else params
    u = _controls(model, controls, alpha_rad)
    i_n = model.outputs.index("normal_force")

    def normal(v):
        x = model.state({"velocity": v, "weight": weight_lbf, "distance": 0.0})
        return float(model.f(x, u, p)[1][i_n])

    vs = np.linspace(1.0, v_max_ft_s, 400)
    ns = [normal(v) for v in vs]
    for a, b, na, nb in zip(vs[:-1], vs[1:], ns[:-1], ns[1:]):
        if na > 0 >= nb:
            return brentq(normal, a, b, xtol=1e-9)
    return None


def takeoff(model, weight_lbf, controls=None, rotation_speed_ft_s=None, rotation_alpha_rad=None,
            rotation_rate_rad_s=np.radians(3.0), ground_alpha_rad=0.0, runway_ft=30000.0, t_max_s=600.0,
            params=None):
    """The ground roll of ``model`` from rest at ``weight_lbf`` -> :class:`Takeoff` (see the module
    docstring).  ``controls``: ``{name: value}`` held through the roll (library units; unnamed ones
    0; e.g. ``{'throttle': 1}``); ``rotation_alpha_rad``: default the vehicle's
    ``rotation_limit_rad()`` less 0.5 deg; ``rotation_rate_rad_s``: the pitch rate of the rotation
    (3 deg/s by default, a transport aircraft's); ``runway_ft``: the end of the runway."""
    for name in ("distance", "velocity", "weight"):
        model.states.index(name)
    model.controls.index("alpha")
    i_n = model.outputs.index("normal_force")
    controls = dict(controls or {})
    _check_weight(model, weight_lbf)
    rotation_alpha_rad = _attitude(model, rotation_alpha_rad, "rotation_alpha")
    if not rotation_rate_rad_s > 0:
        raise GHVInputError(f"rotation_rate: must be > 0 deg/s, got {np.degrees(rotation_rate_rad_s):g}")
    p = model.default_params if params is None else np.asarray(params, float)
    if rotation_speed_ft_s is None:
        v_lo = liftoff_speed(model, weight_lbf, rotation_alpha_rad, controls, p)
        if v_lo is None:
            raise GHVInputError(f"rotation_speed: the vehicle does not lift off at alpha = "
                                f"{np.degrees(rotation_alpha_rad):.2f} deg below 2,000 ft/s; give rotation_speed")
        x_lo = model.state({"distance": 0.0, "velocity": v_lo, "weight": weight_lbf})
        accel = float(model.f(x_lo, _controls(model, controls, ground_alpha_rad), p)[0][model.states.index("velocity")])
        t_rotation = (rotation_alpha_rad - ground_alpha_rad) / rotation_rate_rad_s
        rotation_speed_ft_s = max(v_lo - max(accel, 0.0) * t_rotation, 0.5 * v_lo)
    if not rotation_speed_ft_s > 0:
        raise GHVInputError(f"rotation_speed: must be > 0 kt, got {rotation_speed_ft_s / FT_S_PER_KT:g}")

    t_rot = [None]

    def schedule(t):
        if t_rot[0] is None or t <= t_rot[0]:
            return {**controls, "alpha": ground_alpha_rad}
        return {**controls, "alpha": min(rotation_alpha_rad, ground_alpha_rad + rotation_rate_rad_s * (t - t_rot[0]))}

    def rotate(t):
        t_rot[0] = t
        return [t + (rotation_alpha_rad - ground_alpha_rad) / rotation_rate_rad_s]     # the attitude's kink

    iv = model.states.index("velocity")
    x0 = model.state({"distance": 0.0, "velocity": 0.0, "weight": weight_lbf})
    stops = {"lift-off": (lambda t, x, y: y[i_n], -1),
             "runway end": (lambda t, x, y: x[model.states.index("distance")] - runway_ft, 1),
             "standstill": (lambda t, x, y: x[iv] - 1e-3 if t > 1.0 else 1.0, -1)}
    switches = {"rotation": (lambda t, x, y: x[iv] - rotation_speed_ft_s, 1, rotate)}
    t, x, U, Y, end = _integrate(model, p, x0, schedule, t_max_s, stops, switches)
    iw = model.states.index("weight")
    return Takeoff(model, end == "lift-off", end, float(x[-1, model.states.index("distance")]), float(t[-1]),
                   float(rotation_speed_ft_s), float(x[-1, iv]), float(x[0, iw] - x[-1, iw]),
                   float(rotation_alpha_rad), float(rotation_rate_rad_s), t, x, U, Y)


def _integrate(model, p, x0, schedule, t_max, stops, switches=None, breaks=()):
    """Integrate ``model`` from ``x0`` at t = 0 under the controls ``schedule(t)`` ({name: value})
    -> (t, x, u, y, why it ended).  ``stops``: ``{name: (g(t, x, y), direction)}``, the run ends where
    a g crosses zero in that direction; ``switches``: ``{name: (g, direction, on(t) -> [times])}``,
    once each: ``on`` is called at the crossing (it changes the schedule) and returns the schedule's
    next kinks; ``breaks``: the schedule's known kinks.  The integration restarts at every kink and
    switch (no step across a discontinuity); the trajectory is sampled every :data:`SAMPLE_S` from
    the integrator's dense output, with both sides of every restart (two samples at one time)."""
    switches = dict(switches or {})
    last = {}                # the model at the last (t, x) asked: the step and its events ask the same point

    def evaluate(t, x):
        key = (t, x.tobytes())
        if last.get("key") != key:
            xdot, y = model.f(x, _controls(model, schedule(t), None), p)
            last.update(key=key, xdot=np.asarray(xdot).ravel(), y=np.asarray(y).ravel())
        return last["xdot"], last["y"]

    def rhs(t, x):
        check("integrating the ground roll")
        return evaluate(t, x)[0]

    def event(g, direction):
        def fn(t, x):
            return float(g(t, x, evaluate(t, x)[1]))
        fn.terminal, fn.direction = True, direction
        return fn

    opts = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-8, "dense_output": True}
    ts, xs, us, end = [], [], [], None
    t0, xc, kinks = 0.0, np.asarray(x0, float), sorted(breaks)
    while end is None:
        names = list(stops) + list(switches)
        events = [event(*stops[n]) for n in stops] + [event(g, d) for g, d, _ in switches.values()]
        kinks = [k for k in kinks if k > t0]
        t_stop = min(kinks + [t_max])
        sol = solve_ivp(rhs, (t0, t_stop), xc, events=events, **opts)
        hits = [k for k, te in enumerate(sol.t_events) if len(te)]
        t_end = sol.t_events[hits[0]][0] if sol.status == 1 else sol.t[-1]
        x_end = sol.y_events[hits[0]][0] if sol.status == 1 else sol.y[:, -1]
        grid = np.linspace(t0, t_end, max(2, int(np.ceil((t_end - t0) / SAMPLE_S)) + 1))[1:-1]
        # the segment's start, inside and end; the end's controls are the left limit, so a switch of
        # the schedule there shows as two samples at one time (each integral of the trajectory exact)
        ts += [np.array([t0]), grid, np.array([t_end])]
        inside = sol.sol(grid).T.reshape(len(grid), -1) if len(grid) else np.zeros((0, len(xc)))
        xs += [xc[None, :], inside, x_end[None, :]]
        us += [_controls(model, schedule(tk), None)[None, :] for tk in [t0, *grid]]
        us.append(_controls(model, schedule(np.nextafter(t_end, -np.inf)), None)[None, :])
        t0, xc = t_end, x_end
        if sol.status == 1:
            name = names[hits[0]]
            if name in switches:
                kinks += list(switches.pop(name)[2](t_end))
                last.clear()                         # the schedule has changed
                continue
            end = name
        elif sol.status == 0:
            if t_end >= t_max:
                end = "time limit"
        else:
            end = f"integrator failure: {sol.message}"
    t, x, U = np.concatenate(ts), np.vstack(xs), np.vstack(us)
    Y = np.asarray(model.f.map(len(t))(x.T, U.T, np.tile(p[:, None], (1, len(t))))[1]).T
    return t, x, U, Y, end


@dataclass(frozen=True)
class Landing:
    """A landing roll from touchdown to a stop.

    Attributes
    ----------
    stopped : bool
        The vehicle came to rest on the runway.
    end : str
        'stop', 'runway end' or 'time limit'.
    distance_ft, time_s : float
        From touchdown to the end.
    touchdown_speed_ft_s, touchdown_alpha_rad : float
    brakes_on_s : float
        When the brakes came on (the nose wheel down).
    max_deceleration_g : float
    t, x, u, y : arrays, as :class:`Takeoff`'s.
    """

    model: object
    stopped: bool
    end: str
    distance_ft: float
    time_s: float
    touchdown_speed_ft_s: float
    touchdown_alpha_rad: float
    brakes_on_s: float
    max_deceleration_g: float
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)

    def summary(self):
        """The headline figures, edge units named (and the tyre rating, as :meth:`Takeoff.summary`)."""
        return {**_tyre(self.model, self.touchdown_speed_ft_s), "stopped": self.stopped, "end": self.end,
                "landing_roll_ft": self.distance_ft,
                "time_s": self.time_s, "touchdown_speed_kt": self.touchdown_speed_ft_s / FT_S_PER_KT,
                "touchdown_alpha_deg": np.degrees(self.touchdown_alpha_rad), "brakes_on_s": self.brakes_on_s,
                "max_deceleration_g": self.max_deceleration_g}


def landing_roll(model, weight_lbf, touchdown_speed_ft_s=None, touchdown_alpha_rad=None, controls=None,
                 hold_s=2.0, derotation_rate_rad_s=np.radians(2.0), ground_alpha_rad=0.0, brake=1.0,
                 runway_ft=30000.0, t_max_s=600.0, params=None):
    """The landing roll of ``model`` from touchdown to a stop -> :class:`Landing`.

    At touchdown the vehicle is at ``touchdown_alpha_rad`` (default the vehicle's rotation limit less
    0.5 deg) and ``touchdown_speed_ft_s`` (default the lowest speed at which the wings alone carry
    the weight at that attitude with the engine idle: :func:`liftoff_speed`); it holds the attitude
    ``hold_s``, lowers the nose at ``derotation_rate_rad_s`` to the ground attitude, and brakes
    (``brake`` 0..1 of the braking friction) from then to the stop; ``controls`` (default all 0:
    the throttle idle) are held.  A stop is where the speed reaches 0."""
    for name in ("distance", "velocity", "weight"):
        model.states.index(name)
    i_n = model.outputs.index("normal_force")
    controls = dict(controls or {})
    _check_weight(model, weight_lbf)
    touchdown_alpha_rad = _attitude(model, touchdown_alpha_rad, "touchdown_alpha")
    if not derotation_rate_rad_s > 0:
        raise GHVInputError(f"derotation_rate: must be > 0 deg/s, got {np.degrees(derotation_rate_rad_s):g}")
    if not 0.0 <= brake <= 1.0:
        raise GHVInputError(f"brake: must be in [0, 1], got {brake:g}")
    if not hold_s >= 0:
        raise GHVInputError(f"hold: must be >= 0 s, got {hold_s:g}")
    p = model.default_params if params is None else np.asarray(params, float)
    if touchdown_speed_ft_s is None:
        touchdown_speed_ft_s = liftoff_speed(model, weight_lbf, touchdown_alpha_rad, controls, p)
        if touchdown_speed_ft_s is None:
            raise GHVInputError("touchdown_speed: the wings do not carry the weight at that attitude below "
                                "2,000 ft/s; give touchdown_speed")
    if not touchdown_speed_ft_s > 0:
        raise GHVInputError(f"touchdown_speed: must be > 0 kt, got {touchdown_speed_ft_s / FT_S_PER_KT:g}")
    t_down = hold_s + (touchdown_alpha_rad - ground_alpha_rad) / derotation_rate_rad_s

    def schedule(t):
        alpha = touchdown_alpha_rad - derotation_rate_rad_s * max(0.0, t - hold_s)
        return {**controls, "alpha": max(ground_alpha_rad, alpha), "brake": brake if t >= t_down else 0.0}

    iv, ix = model.states.index("velocity"), model.states.index("distance")
    x0 = model.state({"distance": 0.0, "velocity": touchdown_speed_ft_s, "weight": weight_lbf})
    stops = {"stop": (lambda t, x, y: x[iv], -1), "runway end": (lambda t, x, y: x[ix] - runway_ft, 1)}
    t, x, U, Y, end = _integrate(model, p, x0, schedule, t_max_s, stops, breaks=(hold_s, t_down))
    if np.any(Y[1:, i_n] < -1e-6 * weight_lbf):
        raise GHVInputError("touchdown_speed: the wings lift the vehicle off the runway again at "
                            f"{touchdown_speed_ft_s / FT_S_PER_KT:.1f} kt; touch down slower or at a lower attitude")
    decel = -np.array([np.asarray(model.f(xk, uk, p)[0]).ravel()[iv] for xk, uk in zip(x, U)]) / G0_FT_S2
    return Landing(model, end == "stop", end, float(x[-1, ix]), float(t[-1]), float(touchdown_speed_ft_s),
                   float(touchdown_alpha_rad), float(t_down), float(decel.max()), t, x, U, Y)


def _check_weight(model, weight_lbf):
    i = model.states.index("weight")
    lo, hi = model.states.lower[i], model.states.upper[i]
    if not lo <= weight_lbf <= hi:
        raise GHVInputError(f"weight: {weight_lbf:g} lbf is outside the model's range [{lo:g}, {hi:g}] lbf")


def _attitude(model, alpha_rad, name):
    """``alpha_rad``, or the vehicle's rotation limit less 0.5 deg; checked against the model's alpha
    bounds (the tail strike and the aero data)."""
    if alpha_rad is None:
        limit = getattr(model.vehicle, "rotation_limit_rad", None)
        if limit is None:
            raise GHVInputError(f"{name}: the vehicle gives no rotation limit; give {name}")
        alpha_rad = limit() - np.radians(0.5)
    ia = model.controls.index("alpha")
    a_lo, a_hi = model.controls.lower[ia], model.controls.upper[ia]
    if not a_lo <= alpha_rad <= a_hi:
        raise GHVInputError(f"{name}: {np.degrees(alpha_rad):g} deg is outside "
                            f"[{np.degrees(a_lo):g}, {np.degrees(a_hi):g}] deg (the tail strike and the aero data)")
    return alpha_rad


def distance_by_quadrature(model, weight_lbf, v_end_ft_s, alpha_rad, controls=None, params=None, n=4001):
    """The classical hand calculation of a roll's length between rest and ``v_end_ft_s`` at a fixed
    attitude: s = integral of m V dV / |F(V)| from 0 to ``v_end_ft_s``, F = T cos(alpha) - D - mu N the
    net force along the runway (positive all the way for a take-off, negative for a braked stop) and
    m the mass at ``weight_lbf`` (the propellant burnt on the way neglected), by Simpson's rule over
    speed -> distance [ft]."""
    from scipy.integrate import simpson
    p = model.default_params if params is None else params
    u = _controls(model, dict(controls or {}), alpha_rad)
    vs = np.linspace(0.0, v_end_ft_s, n)
    iv = model.states.index("velocity")
    X = np.array([model.state({"distance": 0.0, "velocity": v, "weight": weight_lbf}) for v in vs]).T
    xdot = np.asarray(model.f.map(n)(X, np.tile(u[:, None], (1, n)), np.tile(p[:, None], (1, n)))[0])
    accel = xdot[iv]
    if not (np.all(accel > 0) or np.all(accel < 0)):
        raise GHVInputError("the net force along the runway changes sign on the way: no hand integral")
    return float(simpson(vs / np.abs(accel), x=vs))


def energy_balance(result, params=None):
    """(kinetic energy gained, work of the net force along the runway + the kinetic energy the
    burnt propellant carried away) [ft lbf] of a :class:`Takeoff` or a :class:`Landing`: d(m V^2 / 2)/dt = F V + (dm/dt)
    V^2 / 2, integrated by the trapezoid rule over the trajectory, so the two agree to the
    quadrature's error."""
    from scipy.integrate import trapezoid
    m = result.model
    iv, iw = m.states.index("velocity"), m.states.index("weight")
    V, W = result.x[:, iv], result.x[:, iw]
    mass = W / G0_FT_S2
    p = m.default_params if params is None else np.asarray(params, float)
    xdot = np.array([np.asarray(m.f(xk, uk, p)[0]).ravel() for xk, uk in zip(result.x, result.u)])
    force = mass * xdot[:, iv]
    mdot = xdot[:, iw] / G0_FT_S2
    work = trapezoid(force * V + 0.5 * mdot * V ** 2, result.t)
    ke = 0.5 * mass[-1] * V[-1] ** 2 - 0.5 * mass[0] * V[0] ** 2
    return ke, work
