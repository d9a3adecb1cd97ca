"""The Space Shuttle reentry point mass of Betts' benchmark (Practical Methods for Optimal Control
and Estimation Using Nonlinear Programming, 2nd ed., SIAM 2010, Example 6.1).

States altitude h [ft], longitude [rad], latitude [rad], velocity v [ft/s], flight-path angle
gamma [rad], heading psi [rad]; controls angle of attack alpha [rad] and bank [rad].  Constants as in
Betts (2010), Example 6.1: weight 203,000 lb (m = w / 32.174), S = 2690 ft^2,
rho = 0.002378 exp(-h/23800) slug/ft^3, R_e = 20,902,900 ft, mu = 0.14076539e17 ft^3/s^2,
cL = -0.20704 + 0.029244 a, cD = 0.07854 - 0.61592e-2 a + 0.621408e-3 a^2 with a = alpha in deg;
heating q = (c0 + c1 a + c2 a^2 + c3 a^3) 17700 sqrt(rho) (1e-4 v)^3.07 BTU/(ft^2 s).
The equations are the library's point mass (non-rotating Earth here), which reduce to Betts' form.
The benchmark has no speed of sound, hence no Mach number: the model does not trim or sweep.
"""
import casadi as ca
import numpy as np

from ..core.model import Model
from ..core.signals import Signal as _S
from ..core.vehicle import Vehicle
from ..physics.earth import SphericalEarth
from ..physics.eom.point_mass import point_mass
from ..physics.heating import stagnation_heating_rate
from ..units import RAD2DEG

INF = np.inf
EARTH = SphericalEarth(mu_ft3_s2=0.14076539e17, radius_ft=20902900.0, rotation_rad_s=0.0)
MASS_SLUG = 203000.0 / 32.174


class ShuttleVehicle(Vehicle):
    """Betts' shuttle: a trajectory benchmark only (no Mach number, no trim templates)."""

    name = "shuttle"
    ranges = {}


def build():
    """Betts' shuttle reentry point mass as a :class:`~ghv_casadi.core.model.Model` (no parameters)."""
    states = [_S("altitude", "ft", 1e5, 0.0, INF, "altitude"),
              _S("longitude", "rad", 1.0, -INF, INF, "longitude"),
              _S("latitude", "rad", 1.0, -np.pi / 2, np.pi / 2, "latitude (the crossrange)"),
              _S("velocity", "ft/s", 1e4, 1.0, INF, "speed"),
              _S("gamma", "rad", 0.1, -np.pi / 2, np.pi / 2, "flight-path angle"),
              _S("heading", "rad", 1.0, -INF, INF, "heading (azimuth from north)")]
    controls = [_S("alpha", "rad", 0.3, -np.pi / 2, np.pi / 2, "angle of attack"),
                _S("bank", "rad", 1.0, -89 * np.pi / 180, 1 * np.pi / 180, "bank angle")]
    outputs = [_S("dynamic_pressure", "lbf/ft^2", 1e2, 0, INF, "dynamic pressure"),
               _S("heating_rate", "BTU/(ft^2 s)", 10.0, 0, INF, "stagnation heating rate (Betts)"),
               _S("lift", "lbf", 1e5, -INF, INF, "lift"),
               _S("drag", "lbf", 1e5, -INF, INF, "drag"),
               _S("density", "slug/ft^3", 1e-4, 0, INF, "air density"),
               _S("load_factor", "-", 1.0, -INF, INF, "lift / weight")]
    x = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 2)
    p = ca.SX.sym("p", 0)
    h, v = x[0], x[3]
    a = u[0] * RAD2DEG
    rho = 0.002378 * ca.exp(-h / 23800.0)
    qbar = 0.5 * rho * v * v
    cl = -0.20704 + 0.029244 * a
    cd = 0.07854 - 0.61592e-2 * a + 0.621408e-3 * a * a
    L, D = qbar * 2690.0 * cl, qbar * 2690.0 * cd
    xdot = point_mass(x, -D, L, u[1], MASS_SLUG, EARTH)
    qa = 1.0672181 - 0.19213774e-1 * a + 0.21286289e-3 * a * a - 0.10117249e-5 * a * a * a
    heat = qa * stagnation_heating_rate(rho, v, 1.0)
    y = ca.vertcat(qbar, heat, L, D, rho, L / 203000.0)
    f = ca.Function("shuttle", [x, u, p], [xdot, y], ["x", "u", "p"], ["xdot", "y"])
    info = {"vehicle": "shuttle", "source": "Betts (2010), Example 6.1", **EARTH.as_dict()}
    return Model("shuttle", f, states, controls, [], outputs, [], info, ShuttleVehicle())
