"""Six-degree-of-freedom rigid-body equations, generic in the forces and moments.

Both forms take the applied (aerodynamic + propulsive) force F_b [lbf] and moment about the
c.g. M_b [ft lbf] in body axes, the mass [slug] and the inertia matrix J [slug ft^2], and return
the state derivative.  Variable mass enters through the current mass and inertia only; the
dJ/dt omega and jet-damping terms are neglected (as in NASA TM-102610 and AIAA 2006-6694).

Rotational dynamics (Euler): J domega/dt = M - omega x (J omega), with omega the body rate
relative to inertial space (Stevens & Lewis eq. 1.7-3).
"""
import casadi as ca
import numpy as np

from ..frames import cross, dcm_body_to_ned, quaternion_rates

#: The rigid-body state layouts.
FLAT_STATES = ("u", "v", "w", "q0", "q1", "q2", "q3", "p", "q", "r", "north", "east", "altitude")
SPHERICAL_STATES = ("u", "v", "w", "q0", "q1", "q2", "q3", "p", "q", "r", "latitude", "longitude", "altitude")
#: what makes a model a rigid body: body velocities, the attitude quaternion and body rates
RIGID_BODY_STATES = FLAT_STATES[:10]
#: the parameters by which a rigid-body model takes a steady wind: the NED components of the air's
#: velocity over the ground [ft/s] (its aerodynamics see the body velocity minus the wind)
WIND_PARAMS = ("wind_north", "wind_east", "wind_down")
#: the height over which the ground takes a steady vertical wind away [ft]: the vertical component at
#: altitude h is the drawn one times 1 - exp(-h / VERTICAL_WIND_HEIGHT_FT) (an assumption of the
#: order of the surface layer; see :func:`steady_wind_ned`)
VERTICAL_WIND_HEIGHT_FT = 1000.0


def steady_wind_ned(wind_ned, altitude_ft):
    """The steady wind at ``altitude_ft`` [ft] of a wind whose NED components above the surface layer
    are ``wind_ned`` [ft/s] (the :data:`WIND_PARAMS`): the horizontal components as given, the
    vertical one times 1 - exp(-h / :data:`VERTICAL_WIND_HEIGHT_FT`).  The ground is impermeable, so a
    vertical wind vanishes there, and by mass continuity (dw/dz = -div of the horizontal wind, finite)
    it grows linearly with height from it: a downdraft that reaches the runway unweakened is not
    physical (the downburst models of Oseguera and Bowles, NASA TM-100632, 1988, and of Vicroy, NASA
    Langley 1991, NTRS 19910011819, shape theirs so).  The height scale is an assumption: 5 % of the
    wind at 50 ft, 63 % at 1,000 ft, 95 % at 3,000 ft.  The horizontal wind is kept to the ground (a
    surface wind is reported at 10 m, 33 ft, above it).  CasADi symbols (a column) or numbers (an
    array) in, the same out."""
    h = altitude_ft
    if isinstance(wind_ned, (ca.SX, ca.MX)) or isinstance(h, (ca.SX, ca.MX)):
        f = 1.0 - ca.exp(-ca.fmax(h, 0.0) / VERTICAL_WIND_HEIGHT_FT)
        return ca.vertcat(wind_ned[0], wind_ned[1], wind_ned[2] * f)
    w = np.array(wind_ned, float).reshape(3)
    w[2] *= 1.0 - np.exp(-max(float(h), 0.0) / VERTICAL_WIND_HEIGHT_FT)
    return w


def is_rigid_body(model):
    """True for a 6-DOF model whose states include :data:`RIGID_BODY_STATES` (body velocities u, v, w
    [ft/s], the quaternion q0..q3, body rates p, q, r [rad/s]): the convention the analysis, control
    and simulation code asks by, instead of probing for a state named ``q0``."""
    return set(RIGID_BODY_STATES) <= set(model.states.names)


def angular_acceleration(omega, J, M):
    """domega/dt = J^-1 (M - omega x J omega) [rad/s^2]."""
    return ca.solve(J, M - cross(omega, ca.mtimes(J, omega)))


def flat_earth(x, F_b, M_b, mass, J, gravity, quaternion_gain=1.0):
    """Flat-Earth 6-DOF (Keshmiri et al., AIAA 2006-6694 and 2006-8087, section III; Stevens & Lewis
    eqs. 1.7-18..21 with quaternions).

    State ``x`` = [u, v, w (ft/s, body-axis velocity relative to the Earth), q0..q3 (NED -> body),
    p, q, r (rad/s), north, east (ft), altitude (ft)].  Gravity ``gravity`` [ft/s^2] acts along NED
    down.  Returns dx/dt, the NED velocity and the body rate relative to NED (here the body rate).
    """
    v_b, quat, omega = x[0:3], x[3:7], x[7:10]
    C_nb = dcm_body_to_ned(quat)
    g_b = ca.mtimes(C_nb.T, ca.vertcat(0, 0, gravity))
    vdot = F_b / mass + g_b - cross(omega, v_b)
    qdot = quaternion_rates(quat, omega, quaternion_gain)
    wdot = angular_acceleration(omega, J, M_b)
    v_ned = ca.mtimes(C_nb, v_b)
    pos = ca.vertcat(v_ned[0], v_ned[1], -v_ned[2])
    return ca.vertcat(vdot, qdot, wdot, pos), v_ned, omega


def spherical_earth(x, F_b, M_b, mass, J, earth, quaternion_gain=1.0):
    """Spherical rotating-Earth 6-DOF (Wang, Liu, Li, APISAT 2014; Stevens & Lewis sec. 1.6, eqs. 1.6-22..26).

    State ``x`` = [u, v, w (ft/s, body-axis velocity relative to the rotating Earth), q0..q3 (local
    NED -> body), p, q, r (rad/s, body rate relative to inertial space), latitude, longitude
    (rad, geocentric), altitude (ft above the sphere)].

    Translational: dv/dt|_body = F/m + g - (omega_bi + omega_ie) x v - omega_ie x (omega_ie x r),
    with inverse-square gravity g = mu / r^2 towards the centre (the Coriolis term is the
    omega_ie x v part, the centrifugal term the last one).  Attitude: the quaternion is propagated
    with omega_bn = omega_bi - C_bn (omega_ie + omega_en), omega_en the transport rate.
    Returns dx/dt, the NED velocity and omega_bn (body rate relative to the local NED frame).
    """
    v_b, quat, omega = x[0:3], x[3:7], x[7:10]
    lat, h = x[10], x[12]
    r = earth.radius_ft + h
    C_nb = dcm_body_to_ned(quat)
    C_bn = C_nb.T
    v_ned = ca.mtimes(C_nb, v_b)
    w_ie_n = earth.rotation_rad_s * ca.vertcat(ca.cos(lat), 0, -ca.sin(lat))
    w_en_n = ca.vertcat(v_ned[1] / r, -v_ned[0] / r, -v_ned[1] * ca.tan(lat) / r)
    r_n = ca.vertcat(0, 0, -r)
    g_n = ca.vertcat(0, 0, earth.mu_ft3_s2 / (r * r))
    w_ie_b = ca.mtimes(C_bn, w_ie_n)
    centrifugal_b = ca.mtimes(C_bn, cross(w_ie_n, cross(w_ie_n, r_n)))
    vdot = F_b / mass + ca.mtimes(C_bn, g_n) - cross(omega + w_ie_b, v_b) - centrifugal_b
    omega_bn = omega - ca.mtimes(C_bn, w_ie_n + w_en_n)
    qdot = quaternion_rates(quat, omega_bn, quaternion_gain)
    wdot = angular_acceleration(omega, J, M_b)
    pos = ca.vertcat(v_ned[0] / r, v_ned[1] / (r * ca.cos(lat)), -v_ned[2])
    return ca.vertcat(vdot, qdot, wdot, pos), v_ned, omega_bn
