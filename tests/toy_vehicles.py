"""Two made-up vehicles defined here alone, through the public API, touching no package file.

* :func:`glider`: a point-mass glider over a non-rotating spherical Earth (states altitude,
  longitude, latitude, velocity, gamma, heading; controls alpha and bank), a parabolic drag polar
  C_D = C_D0 + k C_L^2 with C_L = C_La alpha, and one trim mode of its own, ``glide`` (steady
  speed and flight-path angle, wings level).
* :func:`toy_6dof`: a light aeroplane on the library's flat-Earth quaternion 6-DOF with linear
  stability derivatives of a typical four-seat trainer (made-up, not a real type), trimmed with the
  library's rigid-body templates.

``ghv trim --vehicle tests/toy_vehicles.py:toy_6dof ...`` and ``model = "toy_vehicles.py:glider"``
in a problem file load them.
"""
import casadi as ca
import numpy as np

import ghv_casadi as ghv
from ghv_casadi.physics.eom.point_mass import point_mass
from ghv_casadi.physics.eom.rigid_body import flat_earth
from ghv_casadi.physics.frames import euler_from_quaternion, euler_rates, wind_angles

S = ghv.Signal
INF = np.inf
D = np.pi / 180
LON, LAT = "longitudinal", "lateral"
G = 32.174

# ------------------------------------------------------------------------------------ the glider
GLIDER = {"mass_slug": 30.0, "area_ft2": 60.0, "CLa": 5.0, "CD0": 0.02, "k": 0.08}
GLIDER_EARTH = ghv.SphericalEarth(rotation_rad_s=0.0)


def glider_lift_over_drag_max():
    """(L/D)max = 1 / (2 sqrt(C_D0 k)) of the polar."""
    return 1.0 / (2.0 * np.sqrt(GLIDER["CD0"] * GLIDER["k"]))


class GliderVehicle(ghv.Vehicle):
    name = "toy glider"
    trim_modes = ("glide",)
    ranges = {"mach": (0.05, 0.8), "altitude_ft": (0.0, 60000.0)}

    def __init__(self, atmosphere):
        self.atmosphere = atmosphere          # the default air_data evaluates it

    def state_at(self, model, mach, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None):
        return model.state({"altitude": altitude_ft, "velocity": mach * self.speed_of_sound(altitude_ft),
                            "heading": np.pi / 2})

    def trim_template(self, model, mode, speed_ft_s, mach, altitude_ft, **kw):
        return {"fixed": {"altitude": altitude_ft, "longitude": 0.0, "latitude": 0.0, "heading": np.pi / 2,
                          "bank": 0.0},
                "bounds": {"alpha": (-5 * D, 15 * D)},
                "derivatives": {"velocity": 0.0, "gamma": 0.0},
                "outputs": {"mach": mach},
                "guess": {"velocity": speed_ft_s, "gamma": -0.05, "alpha": 0.05},
                "links": {}, "condition": {"mach": mach, "altitude_ft": altitude_ft, "mode": mode}}


def glider():
    """The toy glider as a Model."""
    states = [S("altitude", "ft", 1e4, 0.0, INF, "altitude", LON, typical=100.0),
              S("longitude", "rad", 0.01, -INF, INF, "longitude"),
              S("latitude", "rad", 0.01, -np.pi / 2, np.pi / 2, "latitude"),
              S("velocity", "ft/s", 100.0, 1.0, INF, "speed", LON, typical=10.0),
              S("gamma", "rad", 0.1, -np.pi / 2, np.pi / 2, "flight-path angle", LON),
              S("heading", "rad", 1.0, -INF, INF, "heading", LAT)]
    controls = [S("alpha", "rad", 0.1, -5 * D, 15 * D, "angle of attack", LON),
                S("bank", "rad", 1.0, -np.pi / 2, np.pi / 2, "bank angle", LAT)]
    outputs = [S("mach", "-", 1.0, 0, INF, "Mach number"),
               S("dynamic_pressure", "lbf/ft^2", 10.0, 0, INF, "dynamic pressure"),
               S("lift", "lbf", 100.0, -INF, INF, "lift"),
               S("drag", "lbf", 10.0, -INF, INF, "drag"),
               S("lift_over_drag", "-", 10.0, -INF, INF, "L/D")]
    atm = ghv.US76(smooth=True)
    x, u, p = ca.SX.sym("x", 6), ca.SX.sym("u", 2), ca.SX.sym("p", 0)
    air = atm.symbolic(x[0])
    qbar = 0.5 * air["density"] * x[3] ** 2
    CL = GLIDER["CLa"] * u[0]
    CD = GLIDER["CD0"] + GLIDER["k"] * CL ** 2
    L, Dr = qbar * GLIDER["area_ft2"] * CL, qbar * GLIDER["area_ft2"] * CD
    xdot = point_mass(x, -Dr, L, u[1], GLIDER["mass_slug"], GLIDER_EARTH)
    y = ca.vertcat(x[3] / air["speed_of_sound"], qbar, L, Dr, L / Dr)
    f = ca.Function("toy_glider", [x, u, p], [xdot, y], ["x", "u", "p"], ["xdot", "y"])
    return ghv.Model("toy_glider", f, states, controls, [], outputs, [], {"vehicle": "toy glider"},
                     GliderVehicle(atm))


# ------------------------------------------------------------------------------------ the 6-DOF
PLANE = {"mass_slug": 75.0, "S": 174.0, "b": 36.0, "c": 4.9, "Ixx": 950.0, "Iyy": 1400.0, "Izz": 2200.0,
         "thrust_max_lbf": 600.0,
         "CL0": 0.28, "CLa": 4.6, "CLq": 3.9, "CLde": 0.43, "CD0": 0.03, "k": 0.05,
         "CYb": -0.4, "CYdr": 0.19, "Clb": -0.09, "Clp": -0.47, "Clr": 0.1, "Clda": -0.18, "Cldr": 0.015,
         "Cm0": 0.02, "Cma": -0.9, "Cmq": -12.0, "Cmde": -1.3,
         "Cnb": 0.065, "Cnp": -0.03, "Cnr": -0.1, "Cnda": -0.005, "Cndr": -0.07}
SIXDOF_TEMPLATES = ghv.RigidBodyTemplates(wings_level_zero=("aileron", "rudder"),
                                          control_guess={"throttle": 0.5, "elevator": -2 * D},
                                          alpha_bounds_rad=(-5 * D, 15 * D), alpha_note="of the toy's linear aero")


class PlaneVehicle(ghv.Vehicle):
    name = "toy plane"
    trim_modes = ("level", "climb", "turn", "pullup")
    ranges = {"mach": (0.1, 0.6), "altitude_ft": (0.0, 20000.0), "gamma_deg": (-10.0, 10.0),
              "bank_deg": (-60.0, 60.0), "turn_rate_deg_s": (-20.0, 20.0), "load_factor": (-1.0, 3.8)}
    linearization = {"states": ["airspeed", "alpha", "theta", "q", "beta", "phi", "p", "r"],
                     "inputs": None, "outputs": ["alpha", "load_factor"]}

    def __init__(self, atmosphere):
        self.atmosphere = atmosphere          # the default air_data evaluates it

    def state_at(self, model, mach, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None):
        return SIXDOF_TEMPLATES.state_at(model, mach * self.speed_of_sound(altitude_ft), altitude_ft, alpha_rad,
                                         beta_rad)

    def trim_template(self, model, mode, speed_ft_s, mach, altitude_ft, weight_lbf=None, **kw):
        return SIXDOF_TEMPLATES.template(model, mode, speed_ft_s, mach, altitude_ft, None, **kw)


def toy_6dof():
    """The toy aeroplane as a Model (flat Earth, constant mass)."""
    c = PLANE
    rb = [("u", "ft/s", 100.0, LON), ("v", "ft/s", 10.0, LAT), ("w", "ft/s", 10.0, LON),
          ("q0", "-", 1.0, None), ("q1", "-", 1.0, None), ("q2", "-", 1.0, None), ("q3", "-", 1.0, None),
          ("p", "rad/s", 0.1, LAT), ("q", "rad/s", 0.1, LON), ("r", "rad/s", 0.1, LAT),
          ("north", "ft", 1e3, LON), ("east", "ft", 1e3, LAT), ("altitude", "ft", 1e3, LON)]
    states = [S(n, unit, sc, -1.0 if n[0] == "q" and n[1:].isdigit() else (0.0 if n == "altitude" else -INF),
                1.0 if n[0] == "q" and n[1:].isdigit() else INF, n, g) for n, unit, sc, g in rb]
    controls = [S("throttle", "-", 1.0, 0.0, 1.0, "throttle", LON, "throttle"),
                S("elevator", "rad", 0.1, -25 * D, 25 * D, "elevator, trailing edge down positive", LON, "surface"),
                S("aileron", "rad", 0.1, -20 * D, 20 * D, "aileron", LAT, "surface"),
                S("rudder", "rad", 0.1, -25 * D, 25 * D, "rudder", LAT, "surface")]
    names = [("mach", "-", LON), ("dynamic_pressure", "lbf/ft^2", LON), ("airspeed", "ft/s", LON),
             ("alpha", "rad", LON),
             ("beta", "rad", LAT), ("phi", "rad", LAT), ("theta", "rad", LON), ("psi", "rad", LAT),
             ("gamma", "rad", LON), ("phi_dot", "rad/s", LAT), ("theta_dot", "rad/s", LON),
             ("psi_dot", "rad/s", LAT), ("quaternion_norm", "-", None), ("load_factor", "-", LON),
             ("lift", "lbf", LON), ("drag", "lbf", LON), ("thrust", "lbf", LON), ("CD", "-", LON)]
    outputs = [S(n, unit, 1.0, -INF, INF, n, g) for n, unit, g in names]
    atm = ghv.US76(smooth=True)
    x, u, p = ca.SX.sym("x", 13), ca.SX.sym("u", 4), ca.SX.sym("p", 0)
    air = atm.symbolic(x[12])
    V, alpha, beta = wind_angles(x[0:3])
    qbar = 0.5 * air["density"] * V * V
    pr, qr, rr = x[7], x[8], x[9]
    th, de, da, dr = u[0], u[1], u[2], u[3]
    ph, qh, rh = pr * c["b"] / (2 * V), qr * c["c"] / (2 * V), rr * c["b"] / (2 * V)
    CL = c["CL0"] + c["CLa"] * alpha + c["CLq"] * qh + c["CLde"] * de
    CD = c["CD0"] + c["k"] * CL ** 2
    CY = c["CYb"] * beta + c["CYdr"] * dr
    Cl = c["Clb"] * beta + c["Clp"] * ph + c["Clr"] * rh + c["Clda"] * da + c["Cldr"] * dr
    Cm = c["Cm0"] + c["Cma"] * alpha + c["Cmq"] * qh + c["Cmde"] * de
    Cn = c["Cnb"] * beta + c["Cnp"] * ph + c["Cnr"] * rh + c["Cnda"] * da + c["Cndr"] * dr
    qS = qbar * c["S"]
    L, Dr, Y = qS * CL, qS * CD, qS * CY
    T = th * c["thrust_max_lbf"]
    X = -Dr * ca.cos(alpha) + L * ca.sin(alpha) + T
    Z = -Dr * ca.sin(alpha) - L * ca.cos(alpha)
    F = ca.vertcat(X, Y, Z)
    M = ca.vertcat(qS * c["b"] * Cl, qS * c["c"] * Cm, qS * c["b"] * Cn)
    J = ca.diag(ca.vertcat(c["Ixx"], c["Iyy"], c["Izz"]))
    xdot, v_ned, omega = flat_earth(x, F, M, c["mass_slug"], J, G)
    phi, theta, psi = euler_from_quaternion(x[3:7])
    rates = euler_rates(phi, theta, omega)
    gamma = ca.asin(-v_ned[2] / V)
    y = ca.vertcat(V / air["speed_of_sound"], qbar, V, alpha, beta, phi, theta, psi, gamma, *rates,
                   ca.norm_2(x[3:7]), -Z / (c["mass_slug"] * G), L, Dr, T, CD)
    f = ca.Function("toy_6dof", [x, u, p], [xdot, y], ["x", "u", "p"], ["xdot", "y"])
    return ghv.Model("toy_6dof", f, states, controls, [], outputs, [], {"vehicle": "toy plane"}, PlaneVehicle(atm))
