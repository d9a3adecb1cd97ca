"""The GHV on the runway: its landing gear, the tail-strike angle, and the ground-roll model.

The sources give no landing gear; ``models/ghv/landing_gear.json`` holds the assumptions (main-gear
station and ground clearance, friction coefficients), each with what it rests on.  The tail-strike
angle follows from them and the TM-102610 fuselage (:func:`tail_strike_angle`).

The model ``ghv_ground_roll`` (:func:`build`) joins the GHV's aerodynamics (below Mach 0.3 the data's
low-speed extension, :func:`~ghv_casadi.vehicles.ghv.aero.low_speed_factor`), engine and mass
properties to the ground-roll equations of :mod:`ghv_casadi.physics.eom.ground_roll` on a sea-level
runway (US76 standard day, no wind).  States: ``distance`` [ft], ``velocity`` [ft/s], ``weight``
[lbf]; controls: ``alpha`` (the pitch attitude, rad), the engine's throttle, ``elevon``, ``canard``,
``brake`` (0: rolling friction, 1: full braking); outputs: the point-mass model's, with
``normal_force`` [lbf] (lift-off where it reaches 0), ``friction`` [lbf] and ``Cm_cg``.  The pitch
attitude is a control (a point mass on wheels: the rotation's own dynamics, the elevon moment about
the main wheels, are not modelled; ``Cm_cg`` says what trimming the attitude would take).
"""
import math

import casadi as ca
import numpy as np

from ...core.admissibility import Rule
from ...core.data import load_json, models_dir, number, require
from ...core.model import Model
from ...core.vehicle import DEFAULT_RANGES
from ...physics.eom.ground_roll import ground_roll
from ...units import DEG, FT_S_PER_KT
from . import model as M
from .aero import ALPHA_RANGE_DEG, LOW_SPEED_MACH, MACH_RANGE

GEAR_FILE = "ghv/landing_gear.json"
#: the runway's altitude [ft]: sea level
RUNWAY_ALTITUDE_FT = 0.0


def landing_gear(path=None):
    """The landing-gear data of ``models/ghv/landing_gear.json``: ``{main_gear_from_nose_ft,
    ground_clearance_ft, fuselage: {...}, ground_attitude_rad, rolling_friction, braking_friction,
    tyre_speed_rating_ft_s, source}``."""
    path = path or (models_dir() / GEAR_FILE)
    doc = load_json(path)
    out = {k: number(doc, k, path) for k in ("main_gear_from_nose_ft", "ground_clearance_ft", "rolling_friction",
                                             "braking_friction")}
    fus = require(doc, "fuselage", path, dict)
    out["fuselage"] = {k: number(fus, k, path) for k in ("cone_half_angle_deg", "cylinder_radius_ft",
                                                         "cylinder_length_ft", "boattail_half_angle_deg",
                                                         "boattail_length_ft", "length_ft")}
    out["ground_attitude_rad"] = number(doc, "ground_attitude_deg", path) * DEG
    out["tyre_speed_rating_ft_s"] = number(doc, "tyre_speed_rating_kt", path) * FT_S_PER_KT
    out["source"] = require(doc, "source", path, str)
    return out


def fuselage_radius(x_ft, fus):
    """The radius [ft] of the TM-102610 axisymmetric fuselage at ``x_ft`` from the nose: the 5-deg
    cone, the cylinder, the 9-deg boattail."""
    r = fus["cylinder_radius_ft"]
    cone_len = r / math.tan(fus["cone_half_angle_deg"] * DEG)
    boattail_start = fus["length_ft"] - fus["boattail_length_ft"]
    if x_ft <= cone_len:
        return x_ft * math.tan(fus["cone_half_angle_deg"] * DEG)
    if x_ft <= boattail_start:
        return r
    return r - (x_ft - boattail_start) * math.tan(fus["boattail_half_angle_deg"] * DEG)


def tail_strike_angle(gear=None, samples=2001):
    """The pitch attitude [rad] about the main wheels at which the fuselage's underside aft of them
    first touches the runway: the smallest atan(h / d) over the underside's points, h their height
    above the runway and d their distance aft of the wheels at zero attitude (the wheels are
    ``ground_clearance_ft`` below the underside at the gear)."""
    gear = gear or landing_gear()
    fus = gear["fuselage"]
    xg = gear["main_gear_from_nose_ft"]
    depth = fuselage_radius(xg, fus) + gear["ground_clearance_ft"]     # wheels below the body axis
    xs = np.linspace(xg, fus["length_ft"], samples)[1:]
    angles = [math.atan2(depth - fuselage_radius(x, fus), x - xg) for x in xs]
    return float(min(angles))


def _admissibility():
    """The flight model's rules with the Mach rule down to the low-speed extension's 0, and the
    wheels pressing on the runway (normal force not negative)."""
    rules = [r for r in M.ADMISSIBILITY if r.signal != "mach"]
    rules.append(Rule("Mach inside the aerodynamic data or its low-speed extension", "mach", LOW_SPEED_MACH,
                      MACH_RANGE[1], kind="data", tolerance=1e-6))
    rules.append(Rule("the wheels press on the runway (normal force not negative)", "normal_force", lower=0.0,
                      tolerance=1e-3))
    return tuple(rules)


class GHVRunwayVehicle(M.GHVVehicle):
    """The GHV on the runway: the flight vehicle's data with the gear's (``gear``: :func:`landing_gear`;
    ``tail_strike_rad``: :func:`tail_strike_angle`; ``tyre_speed_rating_ft_s``)."""

    def __init__(self, comp):
        super().__init__(comp, "point_mass")
        self.eom = "ground_roll"
        self.gear = landing_gear()
        self.tail_strike_rad = tail_strike_angle(self.gear)
        self.tyre_speed_rating_ft_s = self.gear["tyre_speed_rating_ft_s"]
        self.admissibility = _admissibility()
        self.ranges = {**DEFAULT_RANGES, "weight_lbf": M.WEIGHT_RANGE_LBF, "alpha_deg": ALPHA_RANGE_DEG}

    def rotation_limit_rad(self):
        """The largest pitch attitude on the wheels [rad]: below the tail strike and inside the
        aerodynamic data's alpha range."""
        return min(self.tail_strike_rad, ALPHA_RANGE_DEG[1] * DEG)

    def state_at(self, model, mach, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None):
        weight = self.default_weight_lbf if weight_lbf is None else weight_lbf
        return model.state({"velocity": mach * self.speed_of_sound(RUNWAY_ALTITUDE_FT), "weight": weight})


def build(propulsion_options=None, aero_options=None):
    """The ``ghv_ground_roll`` model (see the module docstring)."""
    comp = M.GHVComponents("polynomial", aero_options, propulsion_options)
    gear = landing_gear()
    S = M._S
    states = [S("distance", "ft", 1e4, -M.INF, M.INF, "distance along the runway from the start of the roll"),
              S("velocity", "ft/s", 1e3, 0.0, M.INF, "speed along the runway (no wind: the airspeed)"),
              M._WEIGHT]
    engine = list(comp.engine.controls)
    tail = tail_strike_angle(gear)
    controls = [S("alpha", "rad", 0.1, -1.0 * DEG, min(tail, ALPHA_RANGE_DEG[1] * DEG),
                  f"pitch attitude on the runway = angle of attack (up to the tail strike, {tail / DEG:.1f} deg, "
                  "and the aero data's 12 deg)"),
                engine[0],
                S("elevon", "rad", 0.1, -M.MAX_DEFL, M.MAX_DEFL, "symmetric elevon deflection, TE up positive",
                  role="surface"),
                M._CANARD,
                S("brake", "-", 1.0, 0.0, 1.0, "wheel braking: the friction coefficient from rolling (0) to "
                  "braking (1)")] + engine[1:]
    outputs = M._OUT_AIR + M._OUT_FORCES + M._OUT_COEFF + [
        S("Cm_cg", "-", 0.01, -M.INF, M.INF, "pitching-moment coefficient about the c.g."),
        S("normal_force", "lbf", 1e5, -M.INF, M.INF, "the runway's reaction on the wheels (lift-off at 0)"),
        S("friction", "lbf", 1e4, -M.INF, M.INF, "the wheels' friction force, mu N")] + M._OUT_MASS
    info = {**comp.info(), "eom": "ground_roll", "runway_altitude_ft": RUNWAY_ALTITUDE_FT,
            "gear": {k: gear[k] for k in ("main_gear_from_nose_ft", "ground_clearance_ft", "rolling_friction",
                                          "braking_friction", "ground_attitude_rad")}}
    f = M.cached_function("ghv_ground_roll", (info, M._data_files()),
                          lambda: _graph(comp, gear, states, controls, outputs))
    return Model(f.name(), f, states, controls, M._PARAMS, outputs, M._PARAM_DEFAULTS, info, GHVRunwayVehicle(comp))


def _graph(comp, gear, states, controls, outputs):
    x = ca.SX.sym("x", len(states))
    u = ca.SX.sym("u", len(controls))
    p = ca.SX.sym("p", len(M._PARAMS))
    named = {c.name: u[i] for i, c in enumerate(controls)}
    alpha, elevon = named["alpha"], named["elevon"]
    speed, weight = x[1], x[2]
    surfaces = {"right_elevon": elevon, "left_elevon": elevon, "rudder": 0.0}
    ld = comp.loads(RUNWAY_ALTITUDE_FT, speed, alpha, 0.0, weight, None, {**named, **surfaces}, [0.0, 0.0, 0.0],
                    p[0], M._disp(p))
    mu = gear["rolling_friction"] + named["brake"] * (gear["braking_friction"] - gear["rolling_friction"])
    rates, normal = ground_roll(speed, ld["thrust"], ld["lift"], ld["drag"], alpha, weight, ld["mass"]["mass_slug"],
                                mu)
    xdot = rates + [-ld["fuel_flow"]]
    g = comp.geometry
    cm_cg = ld["moment_b"][1] / (ld["qbar"] * g["reference_area_ft2"] * g["mean_aerodynamic_chord_ft"] + 1e-9)
    y = {"mach": ld["mach"], "dynamic_pressure": ld["qbar"], "airspeed": speed, "density": ld["rho"],
         "speed_of_sound": ld["a"], **M._force_outputs(ld, weight), **dict(ld["coef"]), "Cm_cg": cm_cg,
         "normal_force": normal, "friction": mu * normal, **M._mass_outputs(ld)}
    y["load_factor"] = (ld["lift"] + ld["thrust"] * ca.sin(alpha)) / weight
    y["lift_over_drag"] = ld["lift"] / ld["drag"]
    return M._function("ghv_ground_roll", x, u, p, xdot, [y[s.name] for s in outputs])
