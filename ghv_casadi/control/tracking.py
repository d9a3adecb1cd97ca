"""Path-tracking guidance around an optimal plan: a time-varying LQR designed on the point mass.

**Design** (:func:`design_tracking`).  At every sample ``k`` of the plan (its collocation nodes or
denser samples: ``t_k, x_k, u_k``) the exact Jacobians ``A_k = df/dx``, ``B_k = df/du`` of the
point-mass model (automatic differentiation through its graph) are restricted to the tracked states
(altitude, speed, flight-path angle, heading) and the guidance controls the plan leaves free there
(alpha, bank, and the throttle where the plan is powered), and the algebraic Riccati equation with
Bryson's weights ``Q = diag(1 / dx_max^2)``, ``R = diag(1 / du_max^2)`` gives
``K_k = R^-1 B_k^T P_k``: the frozen-time (pointwise) approximation of the time-varying LQR, good
where the plan changes slowly against the loop's time constants.  Its check: the eigenvalues of
``A_k - B_k K_k`` at every sample (:attr:`TrackingDesign.eigenvalues`) have negative real parts.
(The longitude, latitude and weight are left out: the first two have no restoring dynamics, the
third is not a guidance variable; their coupling into the tracked rows is kept in ``A_k``'s rows
for the tracked states only.)

**Law** (:class:`PlanTracker`): ``u_cmd(t) = u_plan(t) + K(t) (x_plan(t) - x(t))`` with the plan and
the gains piecewise linear in time, the heading error wrapped to (-pi, pi]. Paced by energy
(``schedule='energy'``) the tables are read at a *plan time* tau of the tracker's own, a state with
``dtau/dt = 1 + s (E - E_plan(tau)) / ENERGY_PACE_FT`` (within :data:`PACE_RANGE`; s = +1 where the
plan gains energy, -1 where it sheds it, a glide), E = h + V^2 / (2 g0) the specific energy: a
vehicle that gains energy slower than the plan (more drag, less thrust) is flown along the plan's
path at its own pace instead of being asked for a speed it cannot reach — where the time schedule
pulls alpha to hold the altitude and the drag that buys stalls the acceleration (on the guided
ascent a supersonic drag 7-19 % high did that: the flight ended Mach 11 short). A clock, not the
energy itself, indexes the plan because the plan's energy can stay nearly constant for tens of
seconds (the ascent's zoom at Mach 3.7, where thrust about equals drag) while its altitude changes
by thousands of feet: a table of energy is ill-posed there and a vehicle a little short of energy
never passes it. The clock may stop; where the vehicle is far behind the plan's energy and the
throttle correction asks for more than the engine's travel, the excess is asked of alpha instead
(less alpha, less drag: :data:`THRUST_OVERFLOW_ENERGY_FT`) -- the ascent starts at Mach 2 in the
turbojet-to-ramjet blend, where the thrust falls ~50,000 lbf a 0.05 of Mach, and a start 20-45 ft/s
slow stalls below that knee unless it unloads first. In the 6-DOF the alpha and bank commands go to the inner loops (the
dynamic-inversion alpha hold and the lateral augmentation,
:mod:`ghv_casadi.optimal_control.flight`), the throttle to the engine. Measured: the altitude, the
airspeed (the Earth-relative speed in a still atmosphere), the flight-path angle and the track angle
of the Earth-relative velocity.
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.linalg

from ..analysis.closed_loop import Controller, reported_signal
from ..analysis.inputs import Tables
from ..core.signals import Signal
from ..errors import GHVInputError
from ..units import DEG, G0_FT_S2
from .axes import axis_limits, axis_position
from .schedule import _interp

#: what a tracker's plan time is: the flight's clock, or a clock paced by the vehicle's energy
SCHEDULES = ("time", "energy")
#: the scale height the density altitude's error is read with [ft] (US 1976: 20,800 ft in the isothermal
#: layer 36,000-66,000 ft, rising to about 23,600 ft at 150,000 ft; a 10 % error in it is a 10 % error
#: in the altitude loop's gain, not in where it settles)
DENSITY_SCALE_HEIGHT_FT = 22000.0
#: the guidance's corridor protection acts this far inside the dynamic-pressure corridor's edges [lbf/ft^2]
CORRIDOR_MARGIN_PSF = 25.0
#: ... with this gain on its altitude offset (times the scale height and the log of q past the margin)
CORRIDOR_GAIN = 4.0
#: the largest shift of the alpha command the pitch-authority protection makes [rad]
PROTECTION_MAX_RAD = 6.0 * DEG
#: the paced clock runs at 1 +- (E - E_plan) / ENERGY_PACE_FT (E - E_plan: its specific-energy error,
#: ft; + where the plan gains energy) ... (1,000 ft ran the clock at twice the flight's rate for a start
#: 20 ft/s fast, 1 sigma of the dispersions, through the ascent's pull-up: alpha overshot the data in 6
#: of 200 dispersed ascents, 1 at 3,000 ft)
ENERGY_PACE_FT = 3000.0
#: ... within this range of rates: the clock may stop (a vehicle 3,000 ft of energy behind waits for
#: the plan where it is; with a floor of 0.25 the plan's pull-up came anyway and a start 30 ft/s slow,
#: below the engine's thrust knee at Mach 2, never got back: 10 of 200 dispersed ascents)
PACE_RANGE = (0.0, 2.0)
#: how the guidance asks alpha for the thrust the engine cannot give (at its travel's end): at most this
#: much alpha off the command ...
THRUST_OVERFLOW_MAX_RAD = 3.0 * DEG
#: ... and only on an energy schedule, faded in from this far behind the plan's energy to twice as far [ft]
#: (acting at any energy error it fought the altitude loop all along: 29 of 200 dispersed ascents
#: more dipped under the corridor or ran dry)
THRUST_OVERFLOW_ENERGY_FT = 1000.0

#: the point-mass states the guidance tracks
TRACKED = ("altitude", "velocity", "gamma", "heading")
#: the tracked states left out where the plan is unpowered (no free thrust control): a glide cannot add
#: energy, so alpha alone cannot hold both the altitude and the speed; the frozen-time Riccati gain on
#: the speed then passes through a pole and changes sign where the slow energy mode's controllability
#: through alpha crosses zero (reentry_full.toml near Mach 4.8: 180 deg of alpha per 100 ft/s, then
#: -26).  Paced by energy (schedule 'energy'), the clock takes up the speed error instead
UNPOWERED_UNTRACKED = ("velocity",)
#: Bryson's rule: the error of each tracked state [library units] that costs as much as ...
ERROR_SCALES = {"altitude": 1000.0, "velocity": 100.0, "gamma": 1.0 * DEG, "heading": 2.0 * DEG}
#: ... this much of each guidance control
CONTROL_SCALES = {"alpha": 1.0 * DEG, "bank": 10.0 * DEG, "throttle": 0.1}
#: what the 6-DOF measures for each tracked state (a state or an output of the rigid-body model)
MEASURED = {"altitude": "altitude", "velocity": "airspeed", "gamma": "gamma", "heading": "track"}


@dataclass(frozen=True)
class TrackingDesign:
    """The gains along a plan (see the module docstring).

    Attributes
    ----------
    t : (n,) plan samples [s]
    states, controls : names of the tracked states and the guidance controls
    K : (n, n_controls, n_states) gains [control unit per state unit]; zero rows where the plan
        fixes a control
    x_plan : (n_states, n) and u_plan : (n_controls, n): the plan at the samples
    eigenvalues : (n, n_states) complex: eig(A_k - B_k K_k) [1/s] of the states the free controls
        reach there (NaN for a state none reaches: its gains are zero)
    thrust_to_alpha : (n,) [rad per unit of the thrust control] or None: the alpha decrement that
        buys the speed's rate a unit of thrust control would, -(dV/dt / d thrust) / (dV/dt / d alpha)
        from the same Jacobians (0 where alpha does not slow the vehicle); the tracker asks it of
        alpha for the thrust its engine cannot give (:data:`THRUST_OVERFLOW_MAX_RAD`)
    thrust : the thrust control's name, where ``thrust_to_alpha`` is given
    """

    t: np.ndarray
    states: tuple
    controls: tuple
    K: np.ndarray
    x_plan: np.ndarray
    u_plan: np.ndarray
    eigenvalues: np.ndarray
    thrust_to_alpha: np.ndarray = None
    thrust: str = None

    @property
    def max_real_eigenvalue(self):
        """The largest real part of the closed-loop eigenvalues over the plan [1/s] (< 0: stable at
        every sample)."""
        return float(np.nanmax(self.eigenvalues.real))


def design_tracking(model, t, x, u, p, active=None, states=TRACKED, controls=("alpha", "bank", "throttle"),
                    error_scales=None, control_scales=None, unpowered_untracked=UNPOWERED_UNTRACKED, thrust="throttle"):
    """:class:`TrackingDesign` of the point-mass ``model`` along the plan ``(t, x, u)`` (arrays of its
    states and controls at the times ``t`` [s], library units) with parameters ``p``.

    ``active``: (n, len(controls)) booleans, the controls the plan leaves free at each sample (default
    all); ``error_scales`` / ``control_scales``: Bryson's maxima by name over :data:`ERROR_SCALES` and
    :data:`CONTROL_SCALES`; ``unpowered_untracked``: the states given no loop at the samples where the
    thrust control ``thrust`` is not free (not among ``controls``, or fixed by the plan there):
    :data:`UNPOWERED_UNTRACKED`."""
    t = np.asarray(t, float)
    x, u = np.asarray(x, float), np.asarray(u, float)
    n = len(t)
    for name in states:
        model.states.index(name)
    for name in controls:
        model.controls.index(name)
    es = {**ERROR_SCALES, **(error_scales or {})}
    cs = {**CONTROL_SCALES, **(control_scales or {})}
    active = np.ones((n, len(controls)), bool) if active is None else np.asarray(active, bool)
    if active.shape != (n, len(controls)):
        raise GHVInputError(f"design_tracking: active must be {n} x {len(controls)} booleans")
    ix = [model.states.index(s) for s in states]
    iu = [model.controls.index(c) for c in controls]
    gliding = [k for k, s in enumerate(states) if s in tuple(unpowered_untracked)]
    powered = active[:, controls.index(thrust)] if thrust in controls else np.zeros(n, bool)
    jac = model.jacobians.map(n)
    P = np.repeat(np.asarray(p, float).reshape(-1, 1), n, axis=1)
    A_all, B_all = (np.asarray(v) for v in jac(x, u, P)[:2])
    nx, nxf = len(states), len(model.states)
    nuf = len(model.controls)
    Q = np.diag([1.0 / es[s] ** 2 for s in states])
    sx = np.array([es[s] for s in states])
    su = np.array([cs[c] for c in controls])
    K = np.zeros((n, len(controls), nx))
    eig = np.zeros((n, nx), complex)
    overflow = None
    if thrust in controls and "alpha" in controls and "velocity" in model.states:
        iv = model.states.index("velocity")
        dv_thrust = np.array([B_all[iv, k * nuf + model.controls.index(thrust)] for k in range(n)])
        dv_alpha = np.array([B_all[iv, k * nuf + model.controls.index("alpha")] for k in range(n)])
        # where more alpha slows the vehicle (dV/dt falls with alpha), the alpha that stands for thrust
        overflow = np.where((dv_alpha < 0) & (dv_thrust > 0), dv_thrust / np.maximum(-dv_alpha, 1e-12), 0.0)
    for k in range(n):
        A = A_all[:, k * nxf:(k + 1) * nxf][np.ix_(ix, ix)]
        B = B_all[:, k * nuf:(k + 1) * nuf][np.ix_(ix, iu)]
        on = np.flatnonzero(active[k])
        keep = _reachable(A, B[:, on], sx, su[on])       # e.g. no heading loop where the plan fixes the bank
        if not powered[k]:
            keep = np.array([i for i in keep if i not in gliding], int)
        Ak, Bk = A[np.ix_(keep, keep)], B[np.ix_(keep, on)]
        R = np.diag([1.0 / cs[controls[j]] ** 2 for j in on])
        try:
            S = scipy.linalg.solve_continuous_are(Ak, Bk, Q[np.ix_(keep, keep)], R)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise GHVInputError(f"design_tracking: no stabilising gain at t = {t[k]:.2f} s ({exc})") from None
        K[k][np.ix_(on, keep)] = np.linalg.solve(R, Bk.T @ S)
        eig[k] = np.full(nx, np.nan, complex)
        eig[k][keep] = np.linalg.eigvals(Ak - Bk @ K[k][np.ix_(on, keep)])
    return TrackingDesign(t, tuple(states), tuple(controls), K, x[ix], u[iu], eig, overflow,
                          thrust if overflow is not None else None)


def _reachable(A, B, sx, su, tol=1e-9):
    """The tracked states the active controls reach (rows of the scaled reachability matrix
    [B, AB, ..., A^(n-1) B] not zero to ``tol`` of its largest): a state no control moves (the
    heading with the bank fixed) has no loop to close."""
    As = A * (1.0 / sx)[:, None] * sx[None, :]
    Bs = B * (1.0 / sx)[:, None] * su[None, :]
    blocks, M = [], Bs
    for _ in range(len(sx)):
        blocks.append(M)
        M = As @ M
    rows = np.linalg.norm(np.hstack(blocks), axis=1) if blocks and Bs.size else np.zeros(len(sx))
    keep = np.flatnonzero(rows > tol * max(rows.max(), 1e-300))
    if not len(keep):
        raise GHVInputError("design_tracking: no tracked state is reached by the free controls")
    return keep


def plan_energy(design):
    """The plan's specific energy h + V^2 / (2 g0) [ft] at the design's samples."""
    h = design.x_plan[list(design.states).index("altitude")]
    V = design.x_plan[list(design.states).index("velocity")]
    return h + V * V / (2 * G0_FT_S2)


class PlanTracker(Controller):
    """The guidance law of :func:`design_tracking`'s gains in a 6-DOF flight.

    ``inner``: ``{control: controller}``: the inner loop that flies each guidance control's command
    (e.g. ``{'alpha': PitchNDI, 'bank': LateralSAS}``): its command signal is pointed at the
    guidance's command, so the tracker must come before those controllers in the closed loop's list
    (:func:`ghv_casadi.optimal_control.flight.fly_solution` puts it there); a guidance control without
    an inner loop (the throttle) is commanded directly, within its limits.  ``t0_s``: the plan time
    at the flight's t = 0.  ``command_limits``: ``{control: (lower, upper)}`` the commands are held
    within (library units; e.g. alpha inside the aerodynamic data with a margin).  ``schedule``:
    ``'time'`` or ``'energy'`` (see the module docstring); on energy the tracker has a state, its
    paced plan clock, and reports it (``plan_time``, from the flight's t = 0, which a
    :class:`~ghv_casadi.analysis.closed_loop.Limit` at :attr:`end_s` ends the flight on) and
    ``energy_error`` [ft].  ``pitch_margin_rad``: keep the pitch surfaces this far inside their
    travel (a number, or one a plan sample: the plan's own margin where it flies closer; of
    ``full_margin_rad``, default their largest) by shifting the alpha command
    (:meth:`_authority_shift`; reported as ``alpha_protection``)
    with ``pitch_slope = (machs, slopes)``, d(pitch trim)/d(alpha) along the plan; None: no
    protection.  ``corridor_psf``: (lower, upper) dynamic pressure [lbf/ft^2]: within
    :data:`CORRIDOR_MARGIN_PSF` of an edge the altitude error is offset towards the inside (by the
    scale height times the log of how far past the margin q is); ``corridor_floor``: one boolean a plan
    sample, where the plan holds the corridor's floor (default everywhere: a runway climb-out below it
    has only the ceiling).  ``density_plan``: the plan's air
    density at its samples [slug/ft^3]: the altitude
    loop then flies the plan's *density* (the air-data altitude: where a denser or thinner
    atmosphere than the plan's puts the plan's dynamic pressure and heating) instead of its geometric
    altitude; the model must have a ``density`` output.
    ``correction_limits``: ``{control: largest |K (x_plan - x)|}`` (library units): how far the
    guidance may take a control from the plan's."""

    name = "plan_tracker"

    def __init__(self, design, inner, t0_s=0.0, command_limits=None, schedule="time", correction_limits=None,
                 density_plan=None, pitch_margin_rad=None, pitch_slope=None, corridor_psf=None, full_margin_rad=None,
                 corridor_floor=None):
        if schedule not in SCHEDULES:
            raise GHVInputError(f"schedule: {schedule!r} is not one of {', '.join(SCHEDULES)}")
        self.design = design
        self.inner = dict(inner)
        self.t0_s = float(t0_s)
        self.schedule = schedule
        self.command_limits = dict(command_limits or {})
        self.correction_limits = dict(correction_limits or {})
        self.pitch_margin_rad = None
        if pitch_margin_rad is not None:
            margin = np.broadcast_to(np.asarray(pitch_margin_rad, float), design.t.shape)
            if not np.all(np.isfinite(margin)) or np.any(margin < 0):
                raise GHVInputError("plan tracker: pitch_margin_rad must be >= 0 rad (a number, or one a plan sample)")
            self.pitch_margin_rad = margin.copy()
        if self.pitch_margin_rad is not None and not pitch_slope:
            raise GHVInputError("plan tracker: pitch_margin_rad needs pitch_slope (Mach points, d(trim)/d(alpha))")
        self.pitch_slope = pitch_slope
        self.corridor = None
        if corridor_psf is not None:
            lo, hi = (float(v) for v in corridor_psf)
            lo, hi = lo + CORRIDOR_MARGIN_PSF, hi - CORRIDOR_MARGIN_PSF
            if not 0 < lo < hi:
                raise GHVInputError(f"plan tracker: corridor_psf {corridor_psf} leaves no room inside "
                                    f"its {CORRIDOR_MARGIN_PSF:g}-psf margins")
            self.corridor = (lo, hi)
        tt = design.t - self.t0_s
        self._t_end = float(tt[-1])
        if density_plan is not None:
            rho = np.asarray(density_plan, float)
            if rho.shape != design.t.shape or not np.all(rho > 0):
                raise GHVInputError("plan tracker: density_plan must be positive, one value a plan sample")
            rho_rows = {"log_density": np.log(rho)}     # where the altitude loop flies the plan's density
        else:
            rho_rows = {}
        self._full_margin = None
        if self.pitch_margin_rad is not None:
            full = float(np.max(self.pitch_margin_rad)) if full_margin_rad is None else float(full_margin_rad)
            if not full >= float(np.max(self.pitch_margin_rad)) or full <= 0:
                raise GHVInputError("plan tracker: full_margin_rad must be positive and >= every pitch_margin_rad")
            self._full_margin = full
        # every schedule of the plan in one table set: one lookup an evaluation
        rows = {**{("x", i): design.x_plan[i] for i in range(len(design.states))},
                **{("u", j): design.u_plan[j] for j in range(len(design.controls))},
                **{("K", j, i): design.K[:, j, i] for j in range(len(design.controls))
                   for i in range(len(design.states))}, **rho_rows}
        if self.pitch_margin_rad is not None:
            rows["margin"] = self.pitch_margin_rad
        self._floor = corridor_floor is not None and not np.all(corridor_floor)
        if self._floor:
            floor = np.asarray(corridor_floor, float)
            if floor.shape != design.t.shape:
                raise GHVInputError("plan tracker: corridor_floor must have one value a plan sample")
            rows["corridor_floor"] = floor
        # (thrust_to_alpha is the design's where it has alpha and its thrust control among its controls)
        self._overflow = (schedule == "energy" and design.thrust_to_alpha is not None
                          and design.thrust in self.command_limits)
        if self._overflow:
            rows["thrust_to_alpha"] = design.thrust_to_alpha
        self._direct = [j for j, c in enumerate(design.controls) if c not in self.inner and np.any(design.K[:, j])]
        self.outputs = tuple(reported_signal(f"{c}_guidance_command", "-" if c == "throttle" else "rad",
                                             f"the guidance's {c} command") for c in design.controls)
        if self.pitch_margin_rad is not None:
            self.outputs += (reported_signal("alpha_protection", "rad", "the alpha command's shift that keeps the "
                                                                        "pitch surfaces off their stops"),)
        if schedule == "energy":
            E_plan = plan_energy(design)
            rows["energy"] = E_plan
            self._energy_sign = 1.0 if E_plan[-1] >= E_plan[0] else -1.0
            self.states = (Signal("plan_clock", "s", 100.0, -np.inf, np.inf,
                                  "the plan time the guidance flies, paced by the vehicle's energy"),)
            self.outputs += (reported_signal("plan_time", "s", "the plan time the guidance flies (its paced clock)"),
                             reported_signal("energy_error", "ft", "the vehicle's specific energy minus the "
                                                                   "plan's at the plan time"))
        if self._overflow:
            self.outputs += (reported_signal("alpha_thrust_overflow", "rad", "the alpha the guidance takes off "
                                             "for the thrust the engine cannot give, far behind the plan's energy"),)
        self._keys = {k: n for n, k in enumerate(rows)}
        self._plan = Tables(tt, np.vstack([np.asarray(v, float) for v in rows.values()]), "plan_schedules")

    def plan_at(self, t):
        """``{key: expression}``: the plan's schedules at the plan time ``t`` [s] from the flight's start
        (one lookup): ``('x', i)`` the states, ``('u', j)`` the controls, ``('K', j, i)`` the gains,
        ``'log_density'``, ``'margin'``, ``'energy'`` where used."""
        v = self._plan.expr(t)
        return {k: v[n] for k, n in self._keys.items()}

    @property
    def end_s(self):
        """The plan time at the plan's end, from the flight's t = 0 [s]."""
        return self._t_end

    @property
    def direct_controls(self):
        """The controls this tracker commands itself (no inner loop: the throttle)."""
        return tuple(self.design.controls[j] for j in self._direct)

    def energy(self, model, x, y):
        """The specific energy h + V^2 / (2 g0) [ft] of the measured altitude and airspeed."""
        V = self._measured(model, x, y, "velocity")
        return self._measured(model, x, y, "altitude") + V * V / (2 * G0_FT_S2)

    def prepare(self, model, x0, u0, p):
        for name in MEASURED.values():
            if name not in model.states and name not in model.outputs:
                raise GHVInputError(f"plan tracker: {model.name} has no state or output {name!r} to measure")

    def _measured(self, model, x, y, name):
        m = MEASURED[name]
        return x[model.states.index(m)] if m in model.states else y[model.outputs.index(m)]

    def commands(self, model, t, x, y, at=None, energy_error=None, report=None):
        """``{guidance control: expression}``: u_plan(s) + K(s) (x_plan(s) - x) at the plan time ``t``
        (``at``: :meth:`plan_at` there, if already looked up), within the limits; ``energy_error``
        [ft] (the paced clock's, on an energy schedule): where it is more than
        :data:`THRUST_OVERFLOW_ENERGY_FT` behind, the throttle asked beyond its travel is asked of
        alpha, ``thrust_to_alpha`` per unit (:class:`TrackingDesign`), within
        :data:`THRUST_OVERFLOW_MAX_RAD` (put in ``report``, a dict, as ``alpha_thrust_overflow``
        [rad], the alpha taken off)."""
        at = self.plan_at(t) if at is None else at
        err = []
        for i, s in enumerate(self.design.states):
            if s == "altitude" and "log_density" in at:
                # the density altitude's error: where the air has the plan's density, h_plan - h =
                # H ln(rho / rho_plan) with the scale height H (exact for an isothermal layer)
                rho = y[model.outputs.index("density")]
                err.append(DENSITY_SCALE_HEIGHT_FT * (ca.log(rho) - at["log_density"]))
                continue
            e = at["x", i] - self._measured(model, x, y, s)
            if s == "heading":
                e = ca.atan2(ca.sin(e), ca.cos(e))
            err.append(e)
        if self.corridor is not None and "altitude" in self.design.states:
            # near an edge of the dynamic-pressure corridor the altitude error is offset towards its
            # inside: H ln(q_floor / q) lower below the floor, H ln(q / q_ceiling) higher above the ceiling
            lo, hi = self.corridor
            q = y[model.outputs.index("dynamic_pressure")]
            H = DENSITY_SCALE_HEIGHT_FT
            k = list(self.design.states).index("altitude")
            below = ca.fmax(ca.log(lo / q), 0.0)
            if self._floor:
                below = below * at["corridor_floor"]        # no floor where the plan's phase has none
            err[k] = err[k] + CORRIDOR_GAIN * H * (ca.fmax(ca.log(q / hi), 0.0) - below)
        out, wanted = {}, {}
        for j, c in enumerate(self.design.controls):
            du = sum(at["K", j, i] * err[i] for i in range(len(err)))
            if c in self.correction_limits:
                du = ca.fmin(ca.fmax(du, -self.correction_limits[c]), self.correction_limits[c])
            v = wanted[c] = at["u", j] + du
            if c in self.command_limits:
                lo, hi = self.command_limits[c]
                v = ca.fmin(ca.fmax(v, lo), hi)
            out[c] = v
        if self._overflow and energy_error is not None:
            # far behind the plan's energy, the thrust asked beyond the engine's travel is asked of
            # alpha: less alpha, less drag (a start slow below the thrust knee unloads and accelerates)
            thrust = self.design.thrust
            unmet = ca.fmax(wanted[thrust] - self.command_limits[thrust][1], 0.0)
            shift = ca.fmin(at["thrust_to_alpha"] * unmet, THRUST_OVERFLOW_MAX_RAD)
            g = THRUST_OVERFLOW_ENERGY_FT
            shift = shift * ca.fmin(ca.fmax((-energy_error - g) / g, 0.0), 1.0)
            a = out["alpha"] - shift
            if "alpha" in self.command_limits:
                lo, hi = self.command_limits["alpha"]
                a = ca.fmin(ca.fmax(a, lo), hi)
            out["alpha"] = a
            if report is not None:
                report["alpha_thrust_overflow"] = shift
        return out

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        cdot, rep = [], {}
        if self.schedule == "energy":
            tau = c[0]
            at = self.plan_at(tau)
            e_E = self.energy(model, x, y) - at["energy"]
            # ahead of the plan's energy (more than it on an ascent, less on a glide): the clock runs faster
            cdot = [ca.fmin(ca.fmax(1.0 + self._energy_sign * e_E / ENERGY_PACE_FT, PACE_RANGE[0]), PACE_RANGE[1])]
            rep = {"plan_time": tau, "energy_error": e_E}
            t = tau
        else:
            at = self.plan_at(t)
        cmd = self.commands(model, t, x, y, at, rep.get("energy_error"), rep)
        if self.pitch_margin_rad is not None and "alpha" in cmd:
            shift = self._authority_shift(model, at["margin"], y, u_now, cmd["alpha"])
            cmd["alpha"] = cmd["alpha"] + shift
            if "alpha" in self.command_limits:
                lo, hi = self.command_limits["alpha"]
                cmd["alpha"] = ca.fmin(ca.fmax(cmd["alpha"], lo), hi)
            rep["alpha_protection"] = shift
        for control, inner in self.inner.items():
            _set_command(inner, control, cmd[control])
        out = {}
        for j in self._direct:
            control = self.design.controls[j]
            if control in model.controls:
                lo, hi = model.controls[control].lower, model.controls[control].upper
                out[control] = ca.fmin(ca.fmax(cmd[control], lo), hi)
        rep.update({f"{k}_guidance_command": v for k, v in cmd.items()})
        return out, cdot, rep

    def _authority_shift(self, model, m, y, u_now, alpha_cmd):
        """The alpha command's shift that keeps the pitch surfaces ``m`` (:attr:`pitch_margin_rad` at the
        plan time) inside their travel.  Where the plan leaves the full margin (``full_margin_rad``),
        the surface's position now is kept inside it; where the plan flies
        nearer a stop, the surface the command ``alpha_cmd`` will need is predicted, in the share s of the
        full margin the plan does not leave: delta + s slope (alpha_cmd - alpha), with slope =
        d(delta_trim)/d(alpha) (:func:`~ghv_casadi.control.axes.pitch_trim_slope`, designed along the plan
        and scheduled on Mach: ``pitch_slope``).  Where that goes past the margin, the command moves by
        the excess over the slope, towards the alpha that needs less surface, within
        :data:`PROTECTION_MAX_RAD`.  An airframe unstable in pitch departs once its surfaces saturate,
        and to take alpha back it first needs surface towards the stop: with a thin margin the
        protection must act on the alpha asked for, before the surface gets there (acting on the
        position now, on the dispersed glides of montecarlo_flown_reentry.toml 2 of the first 11
        completed, against 6 predicted; predicted with the ascent's full 6-deg margin, the dispersed
        ascents lost 3 points, more of them running dry).  It gives up some of the path to keep the
        surfaces off their stops."""
        pitch_now = axis_position(model, "pitch", u_now)
        lo, hi = axis_limits(model, "pitch", [0.0] * len(model.controls))
        machs, slopes = self.pitch_slope
        slope = _interp(np.asarray(machs, float), np.asarray(slopes, float).reshape(-1, 1),
                        y[model.outputs.index("mach")]) if len(machs) > 1 else ca.SX(float(slopes[0]))
        slope = ca.if_else(slope >= 0, ca.fmax(slope, 0.05), ca.fmin(slope, -0.05))
        # predicted in the share of the full margin the plan does not leave there (none where it leaves it all)
        share = 1.0 - m / self._full_margin
        needed = pitch_now + share * slope * (alpha_cmd - y[model.outputs.index("alpha")])
        excess = ca.fmax(needed - (hi - m), 0.0) - ca.fmax((lo + m) - needed, 0.0)
        return ca.fmin(ca.fmax(-excess / slope, -PROTECTION_MAX_RAD), PROTECTION_MAX_RAD)

    def describe(self):
        return {"controller": self.name, "schedule": self.schedule, "states": list(self.design.states),
                "controls": list(self.design.controls),
                "samples": len(self.design.t), "max_real_eigenvalue_1_s": self.design.max_real_eigenvalue}


class _Expression:
    """An input signal that is a given expression (the guidance's command inside the same graph)."""

    def __init__(self, expr, at_zero):
        self._expr, self._at_zero = expr, float(at_zero)

    def expr(self, t):
        return self._expr

    breakpoints = ()

    def __call__(self, t_s):
        return np.full(np.size(t_s), self._at_zero)


def _set_command(controller, control, expr):
    """Point ``controller``'s command of ``control`` (alpha: a pitch hold's, bank: a roll hold's) at ``expr``."""
    if hasattr(controller, "command") and control == "alpha":
        controller.command = _Expression(expr, controller.command(0.0)[0])
    elif hasattr(controller, "roll_command") and control == "bank":
        controller.roll_command = _Expression(expr, controller.roll_command(0.0)[0])
    else:
        raise GHVInputError(f"plan tracker: {type(controller).__name__} cannot take the {control} command")
