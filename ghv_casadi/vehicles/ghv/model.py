"""The winged-cone Generic Hypersonic Vehicle as a :class:`~ghv_casadi.core.model.Model`.

Composition (all CasADi SX graphs): US76 atmosphere (smooth form), the Keshmiri polynomial
aerodynamics (or their NASA-breakpoint tables) with the NASA TM-102610 canard (a control, deployed
below Mach 0.9), one of the engine models of :mod:`ghv_casadi.vehicles.ghv.propulsion` (``keshmiri``, the
default, or the ``tm102610`` deck; the engine's controls join the model's), the TM Fig. 33 mass
properties, and one of three equation sets:

* ``'flat'``: flat-Earth 6-DOF (Keshmiri et al., AIAA 2006-6694 and 2006-8087): body velocity,
  quaternion, body rates, north/east/altitude, weight;
* ``'spherical'``: spherical rotating-Earth 6-DOF (Wang, Liu, Li, APISAT 2014): inverse-square
  gravity, Coriolis and centrifugal terms; latitude/longitude/altitude;
* ``'point_mass'``: 3-DOF over the spherical rotating Earth (altitude, longitude, latitude, speed,
  flight-path angle, heading, weight) with alpha, bank, throttle and a symmetric elevon as controls.

Forces (NASA TM-102610 pp. 9-10): lift and drag act in the stability axes,
X = -D cos(alpha) + L sin(alpha), Z = -D sin(alpha) - L cos(alpha), Y = q S CY; the coefficients
are about the moment reference centre (MRC) and transferred to the c.g., which lies x_cg aft of
it on the body x-axis: M_cg = M_mrc - x_cg Z, N_cg = N_mrc + x_cg Y (no rolling-moment transfer).
Thrust acts along body x through the c.g.  Weight falls by the propellant flow (fuel and, for a
rocket, its oxidiser).

Heating rate: :func:`~ghv_casadi.physics.heating.stagnation_heating_rate` with R_n = 1 ft (an
assumption: the sources give no nose radius).

Everything else the generic analysis needs (air data, states at a flight condition, the trim modes,
the linearization sets of Keshmiri et al., AIAA 2006-6694, the validity ranges of the data and the
500-2260 psf corridor of AIAA 2006-8087) is the :class:`GHVVehicle` on each model.
"""
import hashlib
from pathlib import Path

import casadi as ca
import numpy as np

from ...core.admissibility import Rule
from ...core.cache import cached_function
from ...core.data import load_json, models_dir, number, require
from ...core.model import Model
from ...core.signals import Signal
from ...core.vehicle import DEFAULT_RANGES, Vehicle
from ...errors import GHVInputError
from ...physics import orbit
from ...physics.actuators import Actuator
from ...physics.atmosphere import ALT_MAX_FT, US76
from ...physics.earth import FlatEarth, SphericalEarth
from ...physics.eom import point_mass as pm
from ...physics.eom import rigid_body as rb
from ...physics.frames import dcm_body_to_ned, euler_from_quaternion, euler_rates, wind_angles
from ...physics.heating import stagnation_heating_rate
from ...units import DEG
from ..templates import RigidBodyTemplates
from .aero import (
    ALPHA_RANGE_DEG,
    COEFFICIENTS,
    LOW_SPEED_SCALED,
    MACH_RANGE,
    REGIMES,
    AeroOptions,
    KeshmiriAero,
    low_speed_factor,
)
from .aero_tables import TabulatedAero
from .canard import DEFLECTION_RANGE_DEG as CANARD_RANGE_DEG
from .canard import Canard
from .mass import MassModel
from .propulsion import PropulsionOptions, build_engine

INF = np.inf
EOMS = ("flat", "spherical", "point_mass")
AEROS = ("polynomial", "tables")
MAX_DEFL = 20 * DEG

_S = Signal
_LON, _LAT = "longitudinal", "lateral"
_CANARD = _S("canard", "rad", 0.1, CANARD_RANGE_DEG[0] * DEG, CANARD_RANGE_DEG[1] * DEG,
             "canard deflection, trailing edge down positive (deployed below Mach 0.9, retracted above 1.1)", _LON,
             "surface")
_SURFACES_6DOF = [
    _S("right_elevon", "rad", 0.1, -MAX_DEFL, MAX_DEFL, "right elevon deflection, trailing edge up positive",
       role="surface"),
    _S("left_elevon", "rad", 0.1, -MAX_DEFL, MAX_DEFL, "left elevon deflection, trailing edge up positive",
       role="surface"),
    _S("rudder", "rad", 0.1, -MAX_DEFL, MAX_DEFL, "rudder deflection, trailing edge left positive", _LAT, "surface"),
    _CANARD,
]
_RB_COMMON = [
    _S("u", "ft/s", 1e4, -INF, INF, "body-x velocity relative to the Earth", _LON, typical=100.0),
    _S("v", "ft/s", 1e2, -INF, INF, "body-y velocity relative to the Earth", _LAT, typical=10.0),
    _S("w", "ft/s", 1e3, -INF, INF, "body-z velocity relative to the Earth", _LON, typical=10.0),
    _S("q0", "-", 1.0, -1.0, 1.0, "attitude quaternion (NED -> body), scalar part"),
    _S("q1", "-", 1.0, -1.0, 1.0, "attitude quaternion, x part"),
    _S("q2", "-", 1.0, -1.0, 1.0, "attitude quaternion, y part"),
    _S("q3", "-", 1.0, -1.0, 1.0, "attitude quaternion, z part"),
    _S("p", "rad/s", 0.1, -INF, INF, "body roll rate (relative to inertial space)", _LAT),
    _S("q", "rad/s", 0.1, -INF, INF, "body pitch rate (relative to inertial space)", _LON),
    _S("r", "rad/s", 0.1, -INF, INF, "body yaw rate (relative to inertial space)", _LAT),
]
WEIGHT_RANGE_LBF = (140000.0, 300000.0)     # the mass data: empty to gross (models/ghv/mass_properties.json)
_WEIGHT = _S("weight", "lbf", 1e5, *WEIGHT_RANGE_LBF,
             "vehicle weight (mass x g0); falls by the fuel flow; bounds: the mass data (empty to gross)", _LON,
             typical=1e3)
_THRUST = _S("thrust_state", "lbf", 1e5, 0.0, INF, "engine thrust (state of the first-order engine lag)", "engine",
             typical=1e4)
#: dispersion parameters (Monte Carlo, sensitivity), nominal 1 (0 for the offsets) so the nominal
#: model is unchanged: the six coefficients scaled (``CL_scale``) and offset (``CL_offset``) in every
#: Mach regime, and in one regime (``CL_scale_hypersonic``, ``CL_offset_hypersonic``: the regime terms
#: are blended with the database's own regime weights, so they act where their regime's fits do), the
#: air density and the inertia scaled.  ``Cm_offset`` keeps its place; the other offsets follow.
DISPERSIONS = {**{f"{c}_scale": 1.0 for c in COEFFICIENTS},
               **{f"{c}_scale_{r}": 1.0 for c in COEFFICIENTS for r in REGIMES},
               "Cm_offset": 0.0, "density_scale": 1.0, "inertia_scale": 1.0,
               **{f"{c}_offset": 0.0 for c in COEFFICIENTS if c != "Cm"},
               **{f"{c}_offset_{r}": 0.0 for c in COEFFICIENTS for r in REGIMES}}


def _dispersion_signal(n):
    if "_offset" in n:
        what, _, regime = n.partition("_offset")
        where = f" in the {regime[1:]} regime (blended with the regime weights)" if regime else ""
        return _S(n, "-", 1.0, -1.0, 1.0, f"additive offset on the total {what}{where} (dispersions; 0 nominal)")
    what, _, regime = n.partition("_scale")
    where = f" in the {regime[1:]} regime (blended with the regime weights)" if regime else ""
    subject = f"total {what}" if what[0] == "C" else what
    return _S(n, "-", 1.0, 0.0, 10.0, f"factor on the {subject}{where} (dispersions; 1 nominal)")


_PARAMS = [_S("xcg_offset", "ft", 1.0, -10.0, 10.0, "c.g. shift aft of the TM Fig. 33 schedule")] + [
    _dispersion_signal(n) for n in DISPERSIONS]
_PARAM_DEFAULTS = [0.0] + list(DISPERSIONS.values())
#: the 6-DOF's own parameters: a steady wind (air velocity over the ground, NED components), which the
#: aerodynamics, Mach and dynamic pressure see through the air-relative velocity; 0 nominal
WIND = rb.WIND_PARAMS
_PARAMS_6DOF = _PARAMS + [_S(n, "ft/s", 100.0, -1000.0, 1000.0,
                             f"steady wind, {n.split('_')[1]} component of the air's velocity over the ground "
                             + ("above the surface layer (it fades to 0 at the ground: "
                                "rigid_body.steady_wind_ned) " if n == "wind_down" else "")
                             + "(6-DOF; 0 nominal)") for n in WIND]
_PARAM_DEFAULTS_6DOF = _PARAM_DEFAULTS + [0.0] * len(WIND)
_OUT_AIR = [
    _S("mach", "-", 10.0, 0, INF, "Mach number"),
    _S("dynamic_pressure", "lbf/ft^2", 1e3, 0, INF, "dynamic pressure 1/2 rho V^2"),
    _S("airspeed", "ft/s", 1e4, 0, INF, "speed relative to the air (the air moves with the Earth; in the 6-DOF "
       "also with its steady wind)"),
    _S("density", "slug/ft^3", 1e-4, 0, INF, "air density (US76)"),
    _S("speed_of_sound", "ft/s", 1e3, 0, INF, "speed of sound (US76)"),
]
_OUT_FORCES = [
    _S("lift", "lbf", 1e5, -INF, INF, "lift, normal to the velocity in the plane of symmetry"),
    _S("drag", "lbf", 1e5, -INF, INF, "drag"),
    _S("thrust", "lbf", 1e5, 0, INF, "thrust acting now"),
    _S("fuel_flow", "lbf/s", 1e2, 0, INF, "propellant weight flow (fuel and any rocket oxidiser), T / Isp"),
    _S("oxidiser_flow", "lbf/s", 1e2, 0, INF, "the rocket's liquid-oxygen share of the propellant flow"),
    _S("isp", "s", 1e3, 0, INF, "effective specific impulse, thrust / propellant weight flow"),
    _S("isp_limit", "s", 1e3, 0, INF, "the physical bound on isp here (first law for the air-breathers, "
       "480 s for a rocket); isp <= isp_limit by construction"),
    _S("load_factor", "-", 1.0, -INF, INF, "normal load factor: -Z_body / weight (1 in level flight)"),
    _S("lift_over_drag", "-", 1.0, -INF, INF, "L/D"),
    _S("heating_rate", "BTU/(ft^2 s)", 1e2, 0, INF, "stagnation heating rate (Chapman, R_n = nose radius)"),
]
_OUT_COEFF = [_S(c, "-", 0.01, -INF, INF, f"{c} about the moment reference centre", _LAT if c in "CY Cl Cn" else _LON)
              for c in ("CL", "CD", "CY", "Cl", "Cm", "Cn")]
#: the two-body orbit of the point mass's inertial state (:mod:`ghv_casadi.physics.orbit`)
_OUT_ORBIT = [
    _S("orbital_energy", "ft^2/s^2", 1e8, -INF, INF, "specific orbital energy v^2/2 - mu/r of the inertial velocity "
       "(two-body; a circular orbit at 100 nmi is -3.27e8)"),
    _S("inertial_velocity", "ft/s", 1e4, 0, INF, "speed in the Earth-centred inertial frame"),
    _S("perigee_altitude", "ft", 1e5, -INF, INF, "the two-body orbit's perigee above the sphere (negative: "
       "a suborbital arc)"),
    _S("apogee_altitude", "ft", 1e5, -INF, INF, "the two-body orbit's apogee above the sphere (a bound orbit "
       "only: infinite or negative when orbital_energy >= 0)"),
]
_OUT_MASS = [
    _S("mass", "slug", 1e4, 0, INF, "mass"),
    _S("xcg", "ft", 10.0, -INF, INF, "c.g. position aft of the moment reference centre"),
    _S("Ixx", "slug ft^2", 1e6, 0, INF, "roll moment of inertia"),
    _S("Iyy", "slug ft^2", 1e7, 0, INF, "pitch moment of inertia"),
    _S("Izz", "slug ft^2", 1e7, 0, INF, "yaw moment of inertia"),
]


def _data_files():
    """The bytes of every GHV data file, hashed: any edit rebuilds the cached model Function."""
    import hashlib
    h = hashlib.sha256()
    for path in sorted((models_dir() / "ghv").glob("*.json")):
        h.update(path.read_bytes())
    return h.hexdigest()


def _geometry(path=None):
    path = path or (models_dir() / "ghv/geometry.json")
    doc = load_json(path)
    keys = ("reference_area_ft2", "mean_aerodynamic_chord_ft", "span_ft", "nose_radius_ft")
    out = {k: number(doc, k, path) for k in keys}
    out["source"] = require(doc, "source", path, str)
    return out


class GHVComponents:
    """The physics models the GHV equations use, built once and shared by the three equation sets."""

    def __init__(self, aero="polynomial", aero_options=None, propulsion_options=None, atmosphere=None):
        aero_options = aero_options or AeroOptions()
        if isinstance(aero, str) and aero.startswith("file:"):
            # a coefficient file in the schema of models/ghv/aero_keshmiri2005.json (e.g. from 'ghv fit')
            self.aero = KeshmiriAero(aero_options, path=aero[len("file:"):])
        elif aero in AEROS:
            self.aero = KeshmiriAero(aero_options) if aero == "polynomial" else TabulatedAero(aero_options)
        else:
            raise GHVInputError(f"aero: {aero!r} is not one of {', '.join(AEROS)} or file:PATH")
        self.aero_kind = aero if aero in AEROS else "file"
        self.engine = build_engine(propulsion_options or PropulsionOptions())
        self.canard = Canard()
        self.mass = MassModel()
        self.atmosphere = atmosphere or US76(smooth=True)
        self.geometry = _geometry()

    def info(self):
        extra = {}
        if self.aero_kind == "file":     # the file's content, not only its name, keys the model cache
            extra = {"aero_path": str(self.aero.path),
                     "aero_sha256": hashlib.sha256(Path(self.aero.path).read_bytes()).hexdigest()[:16]}
        return {"vehicle": "ghv", "aero_kind": self.aero_kind, **extra,
                **self.aero.describe(), **self.canard.describe(), **self.engine.describe(),
                "atmosphere": self.atmosphere.options(),
                "mass_source": self.mass.source, "geometry_source": self.geometry["source"],
                "nose_radius_ft": self.geometry["nose_radius_ft"]}

    def controls_6dof(self):
        """The 6-DOF controls: the engine's throttle, the surfaces, then any further engine control."""
        eng = list(self.engine.controls)
        return eng[:1] + _SURFACES_6DOF + eng[1:]

    def loads(self, altitude, speed, alpha, beta, weight, thrust_state, controls, rates, xcg_offset, disp=None):
        """Air data, aerodynamic and propulsive forces and moments (body axes, about the c.g.);
        ``controls``: ``{name: expression}`` of the surfaces and the engine's controls; ``disp``: the
        dispersion parameters (:data:`DISPERSIONS`, default nominal)."""
        disp = {**DISPERSIONS, **(disp or {})}
        g = self.geometry
        S, cbar, b = g["reference_area_ft2"], g["mean_aerodynamic_chord_ft"], g["span_ft"]
        atm = self.atmosphere.symbolic(altitude)
        rho, a = atm["density"] * disp["density_scale"], atm["speed_of_sound"]
        mach = speed / a
        qbar = 0.5 * rho * speed * speed
        v_safe = ca.fmax(speed, 1.0)
        p, q, r = rates
        coef = dict(self.aero.symbolic(mach, alpha, beta, controls["right_elevon"], controls["left_elevon"],
                                       controls["rudder"], p * b / (2 * v_safe), q * cbar / (2 * v_safe),
                                       r * b / (2 * v_safe)))
        canard = self.canard.symbolic(mach, alpha, controls["canard"])
        for c, inc in canard.items():
            coef[c] = coef[c] + inc
        if self.aero.options.out_of_range == "clip":      # below Mach 0.3: the data's low-speed extension
            k = low_speed_factor(mach, self.aero.options.low_speed)
            coef.update({c: coef[c] * k for c in LOW_SPEED_SCALED})
        coef["CD"] = self.aero.floor_drag(mach, coef["CD"])
        weights = self.aero.regime_weights(mach)
        coef = {c: v * disp[f"{c}_scale"] * sum(w * disp[f"{c}_scale_{r}"] for w, r in zip(weights, REGIMES))
                + disp[f"{c}_offset"] + sum(w * disp[f"{c}_offset_{r}"] for w, r in zip(weights, REGIMES))
                for c, v in coef.items()}
        lift, drag, side = qbar * S * coef["CL"], qbar * S * coef["CD"], qbar * S * coef["CY"]
        X = -drag * ca.cos(alpha) + lift * ca.sin(alpha)
        Z = -drag * ca.sin(alpha) - lift * ca.cos(alpha)
        mp = dict(self.mass.symbolic(weight))
        for k in ("ixx_slug_ft2", "iyy_slug_ft2", "izz_slug_ft2"):
            mp[k] = mp[k] * disp["inertia_scale"]
        xcg = mp["xcg_aft_of_mrc_ft"] + xcg_offset
        moments = ca.vertcat(qbar * S * b * coef["Cl"], qbar * S * cbar * coef["Cm"] - xcg * Z,
                             qbar * S * b * coef["Cn"] + xcg * side)
        prop = self.engine.symbolic({c.name: controls[c.name] for c in self.engine.controls}, mach, altitude, qbar,
                                    atm["pressure"], speed)
        thrust = prop["thrust_lbf"] if thrust_state is None else thrust_state
        flow = prop["fuel_flow_lbf_s"] if thrust_state is None else thrust / prop["isp_s"]
        oxidiser = prop["oxidiser_flow_lbf_s"]
        if thrust_state is not None:         # the lagged flow, split as the commanded one
            oxidiser = oxidiser * flow / (prop["fuel_flow_lbf_s"] + 1e-9)
        heating = stagnation_heating_rate(rho, speed, g["nose_radius_ft"])
        return {
            "force_b": ca.vertcat(X + thrust, side, Z), "moment_b": moments, "coef": coef,
            "mass": mp, "xcg": xcg, "thrust_cmd": prop["thrust_lbf"], "thrust": thrust, "fuel_flow": flow,
            "oxidiser_flow": oxidiser, "isp": prop["isp_s"], "isp_limit": prop["isp_limit_s"],
            "mach": mach, "qbar": qbar, "rho": rho, "a": a,
            "lift": lift, "drag": drag,
            "side": side, "Z": Z, "heating": heating,
        }


def build(eom="flat", aero="polynomial", aero_options=None, propulsion_options=None, atmosphere=None,
          earth=None, quaternion_gain=1.0):
    """Build the GHV model.

    Parameters
    ----------
    eom : {'flat', 'spherical', 'point_mass'}
        Equation set (see the module docstring).
    aero : {'polynomial', 'tables'} or 'file:PATH'
        The polynomial database, its tabulated form at the NASA breakpoints, or a coefficient file in
        the same schema (e.g. fitted by ``ghv fit``: :mod:`ghv_casadi.vehicles.ghv.aero_fitting`).
    aero_options : AeroOptions, optional
    propulsion_options : PropulsionOptions, optional
        ``engine_lag_s`` adds a ``thrust`` state (6-DOF and point mass alike).
    atmosphere : atmosphere model, optional
        Default: smooth US76.
    earth : FlatEarth or SphericalEarth, optional
        Default: FlatEarth() for 'flat', SphericalEarth() otherwise.
    quaternion_gain : float
        Gain of the quaternion norm-keeping term [1/s] (6-DOF only).

    Returns
    -------
    Model
    """
    if eom not in EOMS:
        raise GHVInputError(f"eom: {eom!r} is not one of {', '.join(EOMS)}")
    comp = GHVComponents(aero, aero_options, propulsion_options, atmosphere)
    if earth is None:
        earth = FlatEarth() if eom == "flat" else SphericalEarth()
    if (eom == "flat") != isinstance(earth, FlatEarth):
        raise GHVInputError(f"earth: {type(earth).__name__} does not fit eom={eom!r}")
    lag = comp.engine.options.engine_lag_s
    if eom == "point_mass":
        return _build_point_mass(comp, earth, lag)
    return _build_6dof(comp, eom, earth, lag, quaternion_gain)


_OUTPUTS_6DOF = _OUT_AIR + [_S("alpha", "rad", 0.1, -INF, INF, "angle of attack", _LON),
                 _S("beta", "rad", 0.1, -INF, INF, "sideslip angle", _LAT),
                 _S("phi", "rad", 1.0, -INF, INF, "roll (bank) angle, 3-2-1 Euler", _LAT),
                 _S("theta", "rad", 1.0, -INF, INF, "pitch angle, 3-2-1 Euler", _LON),
                 _S("psi", "rad", 1.0, -INF, INF, "heading (yaw) angle, 3-2-1 Euler", _LAT),
                 _S("gamma", "rad", 0.1, -INF, INF, "flight-path angle (of the velocity over the ground)", _LON),
                 _S("track", "rad", 1.0, -INF, INF, "track angle: the heading of the Earth-relative velocity, from "
                    "north towards east (-pi..pi)", _LAT),
                 _S("phi_dot", "rad/s", 0.1, -INF, INF, "roll-angle rate (3-2-1 Euler)", _LAT),
                 _S("theta_dot", "rad/s", 0.1, -INF, INF, "pitch-angle rate (3-2-1 Euler)", _LON),
                 _S("psi_dot", "rad/s", 0.1, -INF, INF, "heading rate (turn rate, 3-2-1 Euler)", _LAT),
                 _S("normal_accel", "ft/s^2", 32.0, -INF, INF, "normal acceleration -Z_body/m (up positive)", _LON),
                 _S("side_force", "lbf", 1e4, -INF, INF, "side force", _LAT),
                 _S("roll_moment", "ft lbf", 1e6, -INF, INF, "rolling moment about the c.g.", _LAT),
                 _S("pitch_moment", "ft lbf", 1e6, -INF, INF, "pitching moment about the c.g.", _LON),
                 _S("yaw_moment", "ft lbf", 1e6, -INF, INF, "yawing moment about the c.g.", _LAT),
                 _S("quaternion_norm", "-", 1.0, 0, INF, "|q| (1 on the unit sphere)")] \
        + _OUT_FORCES + _OUT_COEFF + _OUT_MASS


#: The dynamic-pressure corridor of the air-breathing ascent (Keshmiri et al., AIAA 2006-8087), lbf/ft^2.
CORRIDOR_PSF = (500.0, 2260.0)
#: The linearization sets of Keshmiri et al. (AIAA 2006-6694), with the TM's canard as an input (its
#: column is zero above Mach 1.1, where it is retracted); 'thrust_state' joins with the engine lag.
LINEARIZATION_6DOF = {
    "states": ["airspeed", "altitude", "alpha", "theta", "q", "thrust_state", "beta", "phi", "p", "r"],
    "inputs": ["throttle", "right_elevon", "left_elevon", "rudder", "canard"],
    "outputs": ["alpha", "q", "normal_accel"],
}
ALPHA_BOUNDS_RAD = (ALPHA_RANGE_DEG[0] * DEG, ALPHA_RANGE_DEG[1] * DEG)
#: Surface actuators.  No GHV actuator data are published; the values are those of the F-16's
#: elevator, aileron and rudder actuators (first-order lag 20.2/(s + 20.2), i.e. 0.0495 s, rate limit
#: 60 deg/s; Stevens, Lewis and Johnson, Aircraft Control and Simulation, 3rd ed., 2016), with the
#: GHV's +-20 deg deflection limits of the aerodynamic data.
ACTUATOR_SOURCE = "F-16 actuators (Stevens, Lewis & Johnson 2016), GHV deflection limits"
ACTUATORS = tuple(Actuator(c, -MAX_DEFL, MAX_DEFL, 60 * DEG, 1 / 20.2, ACTUATOR_SOURCE)
                  for c in ("right_elevon", "left_elevon", "rudder"))
#: How a flight controller's pitch, roll and yaw commands drive the surfaces: symmetric elevons in
#: pitch, differential elevons in roll, the rudder in yaw.
CONTROL_AXES = {"pitch": {"right_elevon": 1.0, "left_elevon": 1.0},
                "roll": {"right_elevon": 1.0, "left_elevon": -1.0},
                "yaw": {"rudder": 1.0}}
#: the point mass's: its symmetric elevon deflection is the pitch axis (trimmed in the trajectory problems;
#: a flight of a plan reads the plan's own pitch margin from it)
POINT_MASS_CONTROL_AXES = {"pitch": {"elevon": 1.0}}


_UNITS = {"psf": "lbf/ft^2"}


def _limits(path=None):
    """The flight limits and control margins of ``models/ghv/limits.json`` in library units:
    ``({name: {signal, lower, upper, unit, source}}, {control: margin [rad]})``."""
    path = path or (models_dir() / "ghv/limits.json")
    doc = load_json(path)
    limits = {}
    for name, entry in require(doc, "limits", path, dict).items():
        limits[name] = {"signal": entry.get("signal", name), "lower": entry.get("lower"), "upper": entry.get("upper"),
                        "unit": _UNITS.get(entry["unit"], entry["unit"]), "source": require(entry, "source", path, str)}
    margins = require(doc, "control_margins", path, dict)
    return limits, {k: v * DEG for k, v in require(margins, "deg", path, dict).items()}


def _admissibility():
    (m0, m1), (a0, a1), (d0, d1) = MACH_RANGE, ALPHA_BOUNDS_RAD, (-MAX_DEFL, MAX_DEFL)
    box = [Rule("Mach inside the aerodynamic data", "mach", m0, m1, kind="data", tolerance=1e-6),
           Rule("alpha inside the aerodynamic data", "alpha", a0, a1, kind="data", tolerance=1e-8)]
    box += [Rule(f"{s} inside the aerodynamic data", s, d0, d1, kind="data", tolerance=1e-8)
            for s in ("elevon", "right_elevon", "left_elevon", "rudder")]
    box.append(Rule("canard inside the aerodynamic data", "canard", _CANARD.lower, _CANARD.upper, kind="data",
                    tolerance=1e-8))
    return tuple([Rule("drag is not negative", "drag", lower=0.0, tolerance=1e-6),
                  Rule("Isp within its physical bound (first law; rocket limit)", "isp", upper_signal="isp_limit",
                       active=("fuel_flow", 1e-3), tolerance=1e-6),
                  # 1e-8 of the weight's scale (1e5 lbf): IPOPT's bound relaxation (bound_relax_factor 1e-8),
                  # which an inequality link (a jettison) may use, rising by 1e-3 lbf at a junction
                  Rule("weight never rises", "weight", monotone="non_increasing", tolerance=1e-8)] + box)


class GHVVehicle(Vehicle):
    """The GHV's answers to the generic analysis (see :mod:`ghv_casadi.core.vehicle`).

    Trim modes: those of :class:`~ghv_casadi.vehicles.templates.RigidBodyTemplates` with the elevons
    linked and the rudder at zero in wings-level flight, within the aerodynamic data's alpha range
    (the point-mass model has none: it is trimmed in pitch inside the trajectory problems instead).
    """

    name = "ghv"
    corridor_psf = CORRIDOR_PSF
    default_weight_lbf = 250000.0
    TEMPLATES = RigidBodyTemplates(
        links={"left_elevon": "right_elevon"}, wings_level_zero=("rudder",),
        control_guess={"throttle": 0.5, "right_elevon": -5 * DEG, "left_elevon": -5 * DEG},
        alpha_bounds_rad=ALPHA_BOUNDS_RAD, alpha_note="of the aerodynamic data; lift cannot balance the weight")

    def __init__(self, comp, eom):
        self.comp, self.eom = comp, eom
        self.limits, self.control_margins = _limits()
        self.admissibility = ADMISSIBILITY
        self.trim_modes = {"flat": ("level", "climb", "turn", "pullup"), "spherical": ("level", "climb")}.get(eom, ())
        self.linearization = LINEARIZATION_6DOF if eom != "point_mass" else Vehicle.linearization
        self.ranges = {**DEFAULT_RANGES, "mach": MACH_RANGE, "altitude_ft": (0.0, ALT_MAX_FT),
                       "weight_lbf": WEIGHT_RANGE_LBF, "alpha_deg": ALPHA_RANGE_DEG, "beta_deg": (-10.0, 10.0)}
        self.atmosphere = comp.atmosphere
        if eom != "point_mass":
            self.actuators, self.control_axes = ACTUATORS, CONTROL_AXES
            self.validity = {"alpha": ALPHA_BOUNDS_RAD, "mach": MACH_RANGE}
        else:
            self.control_axes = POINT_MASS_CONTROL_AXES

    @property
    def aero(self):
        """The aerodynamic database (:class:`~ghv_casadi.vehicles.ghv.aero.KeshmiriAero` or its tables)."""
        return self.comp.aero

    @property
    def engine(self):
        """The combined-cycle engine (:class:`~ghv_casadi.vehicles.ghv.propulsion.CombinedCycleEngine`)."""
        return self.comp.engine

    @property
    def mass(self):
        """The mass properties vs weight (:class:`~ghv_casadi.vehicles.ghv.mass.MassModel`)."""
        return self.comp.mass

    def state_at(self, model, mach, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None):
        weight = self.default_weight_lbf if weight_lbf is None else weight_lbf
        speed = mach * self.speed_of_sound(altitude_ft)
        if self.eom == "point_mass":
            return model.state({"altitude": altitude_ft, "velocity": speed, "weight": weight, "heading": np.pi / 2})
        return self.TEMPLATES.state_at(model, speed, altitude_ft, alpha_rad, beta_rad, weight)

    def trim_template(self, model, mode, speed_ft_s, mach, altitude_ft, weight_lbf=None, **kw):
        weight = self.default_weight_lbf if weight_lbf is None else weight_lbf
        return self.TEMPLATES.template(model, mode, speed_ft_s, mach, altitude_ft, weight, **kw)

    def aero_coefficients(self, mach, alpha_rad, beta_rad, surfaces):
        s = {"right_elevon": 0.0, "left_elevon": 0.0, "rudder": 0.0, "canard": 0.0, **surfaces}
        self.comp.aero.check_validity(mach, alpha_rad / DEG, s["right_elevon"] / DEG, s["left_elevon"] / DEG,
                                      s["rudder"] / DEG)
        out = self.comp.aero(mach, alpha_rad, beta_rad, s["right_elevon"], s["left_elevon"], s["rudder"])
        for c, inc in self.comp.canard.symbolic(mach, alpha_rad, s["canard"]).items():
            out[c] += float(ca.evalf(inc))
        out["CD"] = float(ca.evalf(self.comp.aero.floor_drag(mach, out["CD"])))
        return out

    def aero_description(self):
        return (f"GHV aerodynamic coefficients about the moment reference centre ({self.comp.aero.name})",
                self.comp.aero.describe())

    def fit_aero(self, paths, **options):
        """Aerodynamic tables fitted into a coefficient file of this database's schema
        (:func:`ghv_casadi.vehicles.ghv.aero_fitting.fit_files`; ``ghv fit``)."""
        from .aero_fitting import fit_files
        return fit_files(paths, **options)


def _build_6dof(comp, eom, earth, lag, quaternion_gain):
    pos = ([_S("north", "ft", 1e5, -INF, INF, "north position", _LON, typical=1e3),
            _S("east", "ft", 1e5, -INF, INF, "east position", _LAT, typical=1e3)]
           if eom == "flat" else
           [_S("latitude", "rad", 1.0, -np.pi / 2, np.pi / 2, "geocentric latitude", typical=1e-3),
            _S("longitude", "rad", 1.0, -INF, INF, "longitude", typical=1e-3)])
    states = _RB_COMMON + pos + [_S("altitude", "ft", 1e5, 0.0, INF, "altitude above the reference surface", _LON,
                                     typical=1e3),
                                  _WEIGHT] + ([_THRUST] if lag else [])
    outputs = _OUTPUTS_6DOF
    info = {**comp.info(), "eom": f"{eom}_6dof", **earth.as_dict(), "quaternion_gain": quaternion_gain}
    f = cached_function(f"ghv_{eom}6dof", (info, _data_files()),
                         lambda: _graph_6dof(comp, eom, earth, lag, quaternion_gain, states, outputs))
    return Model(f.name(), f, states, comp.controls_6dof(), _PARAMS_6DOF, outputs, _PARAM_DEFAULTS_6DOF, info,
                 GHVVehicle(comp, eom))


def _graph_6dof(comp, eom, earth, lag, quaternion_gain, states, outputs):
    x = ca.SX.sym("x", len(states))
    controls = comp.controls_6dof()
    u = ca.SX.sym("u", len(controls))
    p = ca.SX.sym("p", len(_PARAMS_6DOF))
    v_b, quat, omega = x[0:3], x[3:7], x[7:10]
    alt, weight = x[12], x[13]
    thrust_state = x[14] if lag else None
    wind_ned = rb.steady_wind_ned(p[len(_PARAMS):len(_PARAMS) + len(WIND)], alt)   # vertical: fades to the ground
    v_air_b = v_b - ca.mtimes(dcm_body_to_ned(quat).T, wind_ned)      # the velocity relative to the air
    speed, alpha, beta = wind_angles(v_air_b)
    ld = comp.loads(alt, speed, alpha, beta, weight, thrust_state, {c.name: u[i] for i, c in enumerate(controls)},
                    [omega[0], omega[1], omega[2]], p[0], _disp(p))
    mp = ld["mass"]
    J = ca.diag(ca.vertcat(mp["ixx_slug_ft2"], mp["iyy_slug_ft2"], mp["izz_slug_ft2"]))
    if eom == "flat":
        rb_dot, v_ned, omega_bn = rb.flat_earth(x[0:13], ld["force_b"], ld["moment_b"], mp["mass_slug"], J,
                                                earth.gravity_ft_s2, quaternion_gain)
    else:
        rb_dot, v_ned, omega_bn = rb.spherical_earth(x[0:13], ld["force_b"], ld["moment_b"], mp["mass_slug"], J,
                                                     earth, quaternion_gain)
    xdot = [rb_dot, -ld["fuel_flow"]]
    if lag:
        xdot.append((ld["thrust_cmd"] - thrust_state) / lag)
    phi, theta, psi = euler_from_quaternion(quat)
    phi_dot, theta_dot, psi_dot = euler_rates(phi, theta, omega_bn)
    gamma = ca.asin(ca.fmin(ca.fmax(-v_ned[2] / ca.fmax(ca.norm_2(v_ned), 1e-6), -1.0), 1.0))    # over the ground
    c = ld["coef"]
    y = {
        "mach": ld["mach"], "dynamic_pressure": ld["qbar"], "airspeed": speed, "density": ld["rho"],
        "speed_of_sound": ld["a"], "alpha": alpha, "beta": beta, "phi": phi, "theta": theta, "psi": psi,
        "gamma": gamma, "track": ca.atan2(v_ned[1], v_ned[0]), "phi_dot": phi_dot, "theta_dot": theta_dot,
        "psi_dot": psi_dot,
        "normal_accel": -ld["Z"] / mp["mass_slug"], "side_force": ld["side"],
        "roll_moment": ld["moment_b"][0], "pitch_moment": ld["moment_b"][1], "yaw_moment": ld["moment_b"][2],
        "quaternion_norm": ca.norm_2(quat),
        **_force_outputs(ld, weight), **{k: c[k] for k in c}, **_mass_outputs(ld),
    }
    return _function(f"ghv_{eom}6dof", x, u, p, xdot, [y[s.name] for s in outputs])


def _disp(p):
    """The dispersion parameters of the symbol ``p`` by name."""
    return {n: p[1 + k] for k, n in enumerate(DISPERSIONS)}


def _function(name, x, u, p, xdot, y):
    # common-subexpression elimination: the regimes, surfaces and outputs share many powers and
    # products, which an SX graph does not merge by itself (about halves the instruction count)
    xdot, y = ca.cse([ca.vertcat(*xdot), ca.vertcat(*y)])
    return ca.Function(name, [x, u, p], [xdot, y], ["x", "u", "p"], ["xdot", "y"])


def _force_outputs(ld, weight):
    return {"lift": ld["lift"], "drag": ld["drag"], "thrust": ld["thrust"], "fuel_flow": ld["fuel_flow"],
            "oxidiser_flow": ld["oxidiser_flow"], "isp": ld["isp"], "isp_limit": ld["isp_limit"],
            "load_factor": -ld["Z"] / weight,
            "lift_over_drag": ld["lift"] / ld["drag"], "heating_rate": ld["heating"]}


def _mass_outputs(ld):
    mp = ld["mass"]
    return {"mass": mp["mass_slug"], "xcg": ld["xcg"], "Ixx": mp["ixx_slug_ft2"], "Iyy": mp["iyy_slug_ft2"],
            "Izz": mp["izz_slug_ft2"]}


def _build_point_mass(comp, earth, lag):
    states = [
        _S("altitude", "ft", 1e5, 0.0, INF, "altitude above the sphere"),
        _S("longitude", "rad", 1.0, -INF, INF, "longitude"),
        _S("latitude", "rad", 1.0, -np.pi / 2, np.pi / 2, "geocentric latitude"),
        _S("velocity", "ft/s", 1e4, 1.0, INF, "speed relative to the rotating Earth"),
        _S("gamma", "rad", 0.1, -np.pi / 2, np.pi / 2, "flight-path angle"),
        _S("heading", "rad", 1.0, -INF, INF, "heading, from north towards east"),
        _WEIGHT] + ([_THRUST] if lag else [])
    engine = list(comp.engine.controls)
    controls = [
        _S("alpha", "rad", 0.1, *ALPHA_BOUNDS_RAD, "angle of attack (within the aero data)"),
        _S("bank", "rad", 1.0, -np.pi / 2, np.pi / 2, "bank angle about the velocity, right positive"),
        engine[0],
        _S("elevon", "rad", 0.1, -MAX_DEFL, MAX_DEFL, "symmetric elevon deflection (both surfaces), TE up positive",
           role="surface"),
        _CANARD,
    ] + engine[1:]
    outputs = _OUT_AIR + _OUT_FORCES + _OUT_COEFF + [
        _S("Cm_cg", "-", 0.01, -INF, INF, "pitching-moment coefficient about the c.g. (0 when trimmed in pitch)", _LON)
    ] + _OUT_MASS + [
        _S("vertical_speed", "ft/s", 100.0, -INF, INF, "rate of climb V sin(gamma), up positive (the sink rate at "
           "touchdown is its negative)", _LON)] + _OUT_ORBIT
    info = {**comp.info(), "eom": "point_mass_3dof", **earth.as_dict()}
    f = cached_function("ghv_point_mass", (info, _data_files()),
                        lambda: _graph_point_mass(comp, earth, lag, states, controls, outputs))
    return Model(f.name(), f, states, controls, _PARAMS, outputs, _PARAM_DEFAULTS, info,
                 GHVVehicle(comp, "point_mass"))


def _graph_point_mass(comp, earth, lag, states, controls, outputs):
    x = ca.SX.sym("x", len(states))
    u = ca.SX.sym("u", len(controls))
    p = ca.SX.sym("p", len(_PARAMS))
    named = {c.name: u[i] for i, c in enumerate(controls)}
    alpha, bank, elevon = named["alpha"], named["bank"], named["elevon"]
    thrust_state = x[7] if lag else None
    surfaces = {"right_elevon": elevon, "left_elevon": elevon, "rudder": 0.0}
    ld = comp.loads(x[0], x[3], alpha, 0.0, x[6], thrust_state, {**named, **surfaces}, [0.0, 0.0, 0.0], p[0],
                    _disp(p))
    T = ld["thrust"]
    f_along = T * ca.cos(alpha) - ld["drag"]
    f_normal = ld["lift"] + T * ca.sin(alpha)
    xdot = [pm.point_mass(x[0:6], f_along, f_normal, bank, ld["mass"]["mass_slug"], earth), -ld["fuel_flow"]]
    if lag:
        xdot.append((ld["thrust_cmd"] - thrust_state) / lag)
    g = comp.geometry
    c = ld["coef"]
    cm_cg = ld["moment_b"][1] / (ld["qbar"] * g["reference_area_ft2"] * g["mean_aerodynamic_chord_ft"] + 1e-9)
    y = {"mach": ld["mach"], "dynamic_pressure": ld["qbar"], "airspeed": x[3], "density": ld["rho"],
         "speed_of_sound": ld["a"], **_force_outputs(ld, x[6]), **{k: c[k] for k in c}, "Cm_cg": cm_cg,
         **_mass_outputs(ld)}
    y["load_factor"] = f_normal / x[6]
    y["vertical_speed"] = x[3] * ca.sin(x[4])
    y.update(orbit.point_mass_elements_symbolic(x, earth))
    return _function("ghv_point_mass", x, u, p, xdot, [y[s.name] for s in outputs])


#: the GHV's admissibility rules (:mod:`ghv_casadi.analysis.audit`): no negative drag, no Isp above its
#: bound where fuel flows, no weight rising, and the aerodynamic data's box (Mach 0.3-24.2, alpha
#: -1..12 deg, elevons and rudder +-20 deg, canard +-10 deg)
ADMISSIBILITY = _admissibility()
