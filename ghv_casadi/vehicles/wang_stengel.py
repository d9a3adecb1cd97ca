"""The Wang-Stengel longitudinal winged-cone model (Wang & Stengel 2000; Marrison & Stengel 1998).

Constants and sources in ``models/wang_stengel/constants.json``::

    dV/dt     = (T cos a - D)/m - mu sin g / r^2
    dgamma/dt = (L + T sin a)/(m V) - (mu - V^2 r) cos g / (V r^2)
    dh/dt     = V sin g
    dalpha/dt = q - dgamma/dt
    dq/dt     = M_yy / I_yy
    d2beta/dt2 = -2 zeta w beta' - w^2 beta + w^2 beta_c       (beta: throttle setting)

with r = h + R_E, L = qbar S C_L, D = qbar S C_D, T = qbar S C_T, M_yy = qbar S c [C_M(a) +
C_M(d_e) + C_M(q)] and the Mach-dependent coefficients (Wang eqs. A8-A13, angles in rad)::

    C_L = a (0.493 + 1.91/M)
    C_D = 0.0082 (171 a^2 + 1.15 a + 1)(0.0012 M^2 - 0.054 M + 1)
    C_M(a) = 1e-4 (0.06 - exp(-M/3)) (-6565 a^2 + 6875 a + 1)
    C_M(q) = (c/2V) q (-0.025 M + 1.37)(-6.83 a^2 + 0.303 a - 0.23)
    C_M(d_e) = c_e (d_e - a)
    C_T = 0.0105 (1 + 17/M)(1.15) beta  (beta < 1);  0.0105 (1 + 17/M)(1 + 0.15 beta)  (beta >= 1)

Atmosphere: rho = 0.00238 exp(-h/24000) slug/ft^3, a = 8.99e-9 h^2 - 9.16e-4 h + 996 ft/s.
"""
import casadi as ca
import numpy as np

from ..core.data import load_json, models_dir, number, require
from ..core.model import Model
from ..core.signals import Signal as _S
from ..core.vehicle import DEFAULT_RANGES, Vehicle
from ..errors import GHVInputError
from ..units import DEG, RAD2DEG

INF = np.inf
_LON = "longitudinal"
MACH_RANGE = (1.0, 30.0)     # the range of Wang & Stengel's Mach fits (hypersonic: M >= 1)
ALPHA_BOUNDS_RAD = (-1.0 * DEG, 12.0 * DEG)
STATES = [
    _S("velocity", "ft/s", 1e4, 1.0, INF, "speed", _LON, typical=100.0),
    _S("gamma", "rad", 0.1, -np.pi / 2, np.pi / 2, "flight-path angle", _LON),
    _S("altitude", "ft", 1e5, 0.0, INF, "altitude", _LON, typical=1000.0),
    _S("alpha", "rad", 0.1, -INF, INF, "angle of attack", _LON),
    _S("q", "rad/s", 0.1, -INF, INF, "pitch rate", _LON),
    _S("engine_setting", "-", 1.0, 0.0, INF, "engine throttle setting beta (second-order engine state)", "engine"),
    _S("engine_setting_rate", "1/s", 1.0, -INF, INF, "d(beta)/dt", "engine"),
]
CONTROLS = [
    _S("throttle", "-", 1.0, 0.0, 2.0, "throttle command beta_c", _LON, "throttle"),
    _S("elevator", "rad", 0.1, -20 * DEG, 20 * DEG, "elevator deflection", _LON, "surface"),
]
OUTPUTS = [
    _S("mach", "-", 10.0, 0, INF, "Mach number (Wang eq. A5 speed of sound)"),
    _S("dynamic_pressure", "lbf/ft^2", 1e3, 0, INF, "dynamic pressure"),
    _S("airspeed", "ft/s", 1e4, 0, INF, "speed relative to the air (= velocity: no wind)", _LON),
    _S("theta", "rad", 0.1, -INF, INF, "pitch angle alpha + gamma", _LON),
    _S("weight", "lbf", 1e5, 0, INF, "weight m g (constant mass)"),
    _S("lift", "lbf", 1e5, -INF, INF, "lift"),
    _S("drag", "lbf", 1e5, -INF, INF, "drag"),
    _S("thrust", "lbf", 1e5, 0, INF, "thrust"),
    _S("pitch_moment", "ft lbf", 1e6, -INF, INF, "pitching moment"),
    _S("CL", "-", 0.01, -INF, INF, "lift coefficient"),
    _S("CD", "-", 0.01, -INF, INF, "drag coefficient"),
    _S("CT", "-", 0.01, -INF, INF, "thrust coefficient"),
    _S("CM", "-", 0.01, -INF, INF, "pitching-moment coefficient (total)"),
    _S("load_factor", "-", 1.0, -INF, INF, "(L + T sin alpha) / (m g)"),
]


def _air(h):
    """Wang & Stengel's density [slug/ft^3] and speed of sound [ft/s] (their eqs. A4-A5)."""
    return 0.00238 * ca.exp(-h / 24000.0), 8.99e-9 * h * h - 9.16e-4 * h + 996.0


class WangStengelVehicle(Vehicle):
    """The Wang-Stengel model's answers to the generic analysis: its own atmosphere, the level and
    climb trims of a longitudinal model, and all states and controls linearized."""

    name = "wang-stengel"
    trim_modes = ("level", "climb")
    linearization = {"states": [s.name for s in STATES], "inputs": None, "outputs": ["alpha", "q", "load_factor"]}
    ranges = {**DEFAULT_RANGES, "mach": MACH_RANGE, "altitude_ft": (0.0, 282152.0)}

    def air_data(self, altitude_ft):
        rho, a = _air(altitude_ft)
        return float(rho), float(a)

    def state_at(self, model, mach, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None):
        if beta_rad:
            raise GHVInputError("beta: the Wang-Stengel model is longitudinal (no sideslip)")
        if weight_lbf is not None:
            raise GHVInputError("weight: the Wang-Stengel model has a fixed mass")
        return model.state({"velocity": mach * self.speed_of_sound(altitude_ft), "altitude": altitude_ft,
                            "alpha": alpha_rad})

    def trim_template(self, model, mode, speed_ft_s, mach, altitude_ft, weight_lbf=None, gamma_rad=0.0, **kw):
        if weight_lbf is not None:
            raise GHVInputError("weight: the Wang-Stengel model has a fixed mass; give no weight")
        cond = {"mach": mach, "altitude_ft": altitude_ft, "mode": mode, "gamma_deg": gamma_rad * RAD2DEG}
        return {"fixed": {"altitude": altitude_ft, "gamma": gamma_rad, "q": 0.0, "engine_setting_rate": 0.0},
                "bounds": {"alpha": ALPHA_BOUNDS_RAD},
                "bound_notes": {"alpha": "of the model's aerodynamic fits; lift cannot balance the weight"},
                "derivatives": {"velocity": 0.0, "gamma": 0.0, "q": 0.0, "engine_setting_rate": 0.0},
                "outputs": {"mach": mach},
                "guess": {"velocity": speed_ft_s, "alpha": 0.03, "engine_setting": 0.2, "throttle": 0.2,
                          "elevator": -0.005},
                "links": {}, "condition": cond}


def build(path=None):
    """Build the Wang-Stengel model as a :class:`~ghv_casadi.core.model.Model` (no parameters)."""
    path = path or (models_dir() / "wang_stengel/constants.json")
    doc = load_json(path)
    c = {k: number(doc, k, path) for k in ("mu_ft3_s2", "earth_radius_ft", "mass_slug", "iyy_slug_ft2",
                                           "reference_area_ft2", "mean_aerodynamic_chord_ft", "c_e",
                                           "engine_damping", "engine_natural_frequency_rad_s", "g_ft_s2")}
    x = ca.SX.sym("x", len(STATES))
    u = ca.SX.sym("u", len(CONTROLS))
    p = ca.SX.sym("p", 0)
    V, gam, h, a, q, beta, beta_dot = (x[i] for i in range(7))
    beta_c, de = u[0], u[1]
    rho, sound = _air(h)
    M = V / sound
    qbar = 0.5 * rho * V * V
    S, cbar, m = c["reference_area_ft2"], c["mean_aerodynamic_chord_ft"], c["mass_slug"]
    CL = a * (0.493 + 1.91 / M)
    CD = 0.0082 * (171 * a * a + 1.15 * a + 1) * (0.0012 * M * M - 0.054 * M + 1)
    CT = ca.if_else(beta < 1, 0.0105 * (1 + 17 / M) * 1.15 * beta, 0.0105 * (1 + 17 / M) * (1 + 0.15 * beta))
    CMa = 1e-4 * (0.06 - ca.exp(-M / 3)) * (-6565 * a * a + 6875 * a + 1)
    CMq = cbar / (2 * V) * q * (-0.025 * M + 1.37) * (-6.83 * a * a + 0.303 * a - 0.23)
    CMd = c["c_e"] * (de - a)
    L, D, T = qbar * S * CL, qbar * S * CD, qbar * S * CT
    Myy = qbar * S * cbar * (CMa + CMq + CMd)
    r = h + c["earth_radius_ft"]
    mu = c["mu_ft3_s2"]
    Vdot = (T * ca.cos(a) - D) / m - mu * ca.sin(gam) / r ** 2
    gdot = (L + T * ca.sin(a)) / (m * V) - (mu - V * V * r) * ca.cos(gam) / (V * r ** 2)
    z, w = c["engine_damping"], c["engine_natural_frequency_rad_s"]
    xdot = ca.vertcat(Vdot, gdot, V * ca.sin(gam), q - gdot, Myy / c["iyy_slug_ft2"], beta_dot,
                      -2 * z * w * beta_dot - w * w * beta + w * w * beta_c)
    y = ca.vertcat(M, qbar, V, a + gam, m * c["g_ft_s2"], L, D, T, Myy, CL, CD, CT, CMa + CMq + CMd,
                   (L + T * ca.sin(a)) / (m * c["g_ft_s2"]))
    f = ca.Function("wang_stengel", [x, u, p], [xdot, y], ["x", "u", "p"], ["xdot", "y"])
    info = {"vehicle": "wang-stengel", "source": require(doc, "source", path, str),
            "mass_slug": c["mass_slug"], "g_ft_s2": c["g_ft_s2"],
            "engine_damping": c["engine_damping"],
            "engine_natural_frequency_rad_s": c["engine_natural_frequency_rad_s"]}
    return Model("wang_stengel", f, STATES, CONTROLS, [], OUTPUTS, [], info, WangStengelVehicle())
