"""Orbits from a trajectory's state: the inertial position and velocity, the Keplerian elements, and
the ideal impulsive velocity change to a circular orbit.

Frame.  The Earth-centred inertial frame that coincides, at the instant of the state, with the
Earth-fixed one (x through longitude 0 on the equator, z through the north pole).  The elements other
than the node's longitude do not depend on which instant that is.  From the point-mass state
(altitude h, longitude, geocentric latitude, Earth-relative speed V, flight-path angle gamma, heading
psi from north towards east; :mod:`.eom.point_mass`):

    r = (R + h) e_up,   v = V (cos gamma cos psi e_north + cos gamma sin psi e_east + sin gamma e_up)
                            + Omega e_z x r

(the inertial velocity is the Earth-relative one plus the frame's rotation carried at r).

Elements (two-body, gravitational parameter mu): the specific orbital energy E = v^2/2 - mu/r, the
angular momentum h = r x v, the semi-major axis a = -mu / (2E), the eccentricity
e = (1 + 2 E |h|^2 / mu^2)^(1/2), the perigee and apogee radii |h|^2 / (mu (1 +- e)) and the
inclination acos(h_z / |h|) (e.g. Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed.,
2013, algorithm 9; Bate, Mueller & White, *Fundamentals of Astrodynamics*, 1971, ch. 1-2).  The
altitudes are the radii less the sphere's R: a perigee below the surface is a suborbital arc.  In the
symbolic form (model outputs inside NLPs) e is (e^2 + 1e-12)^(1/2), which keeps its derivative finite
at a circular orbit (e = 1e-6 there: the radii move by at most 21 ft); the numeric :func:`elements`
uses the same form, so both agree.

An apogee is a radius only for a bound orbit (E < 0): for E >= 0 the reported apogee is infinite or
negative.

Units: ft, ft/s, rad, ft^3/s^2 (the library's system).
"""
import casadi as ca
import numpy as np

from ..errors import GHVInputError
from ..units import G0_FT_S2

#: added to e^2 in the eccentricity (see the module docstring)
ECC_REGULARISATION = 1e-12

ELEMENTS = ("orbital_energy", "inertial_velocity", "semi_major_axis", "eccentricity", "perigee_altitude",
            "apogee_altitude", "inclination", "angular_momentum")
UNITS = {"orbital_energy": "ft^2/s^2", "inertial_velocity": "ft/s", "semi_major_axis": "ft", "eccentricity": "-",
         "perigee_altitude": "ft", "apogee_altitude": "ft", "inclination": "rad", "angular_momentum": "ft^2/s"}


def inertial_state(altitude_ft, longitude_rad, latitude_rad, speed_ft_s, gamma_rad, heading_rad, earth):
    """(r [ft], v [ft/s]) as 3-vectors (CasADi expressions) of the point-mass state over the spherical
    rotating ``earth`` (:class:`~ghv_casadi.physics.earth.SphericalEarth`); see the module docstring."""
    clat, slat, clon, slon = ca.cos(latitude_rad), ca.sin(latitude_rad), ca.cos(longitude_rad), ca.sin(longitude_rad)
    up = ca.vertcat(clat * clon, clat * slon, slat)
    east = ca.vertcat(-slon, clon, 0)
    north = ca.vertcat(-slat * clon, -slat * slon, clat)
    cg = ca.cos(gamma_rad)
    v_rel = speed_ft_s * (cg * ca.cos(heading_rad) * north + cg * ca.sin(heading_rad) * east + ca.sin(gamma_rad) * up)
    r = (earth.radius_ft + altitude_ft) * up
    omega = earth.rotation_rad_s
    v = v_rel + ca.vertcat(-omega * r[1], omega * r[0], 0)
    return r, v


def elements_symbolic(r, v, earth):
    """``{name: expression}`` of :data:`ELEMENTS` for inertial position ``r`` [ft] and velocity ``v``
    [ft/s] (3-vectors) about ``earth`` (its ``mu_ft3_s2``, ``radius_ft``)."""
    mu, R = earth.mu_ft3_s2, earth.radius_ft
    rn = ca.norm_2(r)
    v2 = ca.dot(v, v)
    energy = 0.5 * v2 - mu / rn
    hv = ca.cross(r, v)
    h2 = ca.dot(hv, hv)
    ecc = ca.sqrt(ca.fmax(1.0 + 2.0 * energy * h2 / mu ** 2, 0.0) + ECC_REGULARISATION)
    p = h2 / mu                                    # the semi-latus rectum
    hn = ca.sqrt(h2)
    return {"orbital_energy": energy, "inertial_velocity": ca.sqrt(v2), "semi_major_axis": -mu / (2.0 * energy),
            "eccentricity": ecc, "perigee_altitude": p / (1.0 + ecc) - R, "apogee_altitude": p / (1.0 - ecc) - R,
            "inclination": ca.acos(ca.fmin(ca.fmax(hv[2] / hn, -1.0), 1.0)), "angular_momentum": hn}


def point_mass_elements_symbolic(x, earth):
    """:func:`elements_symbolic` of a point-mass state ``x`` = [h, lon, lat, V, gamma, psi, ...]."""
    return elements_symbolic(*inertial_state(x[0], x[1], x[2], x[3], x[4], x[5], earth), earth)


_FUNCTIONS = {}


def elements(altitude_ft, longitude_rad, latitude_rad, speed_ft_s, gamma_rad, heading_rad, earth):
    """Numeric :data:`ELEMENTS` (floats or arrays, broadcast) of point-mass states over ``earth``:
    ``{name: value}`` in the units of :data:`UNITS` (see the module docstring)."""
    args = np.broadcast_arrays(*[np.asarray(a, float) for a in (altitude_ft, longitude_rad, latitude_rad,
                                                                 speed_ft_s, gamma_rad, heading_rad)])
    if not all(np.all(np.isfinite(a)) for a in args):
        raise GHVInputError("orbit elements: non-finite state")
    if np.any(args[0] <= -earth.radius_ft) or np.any(args[3] < 0):
        raise GHVInputError("orbit elements: need altitude_ft above the Earth's centre and speed_ft_s >= 0")
    key = tuple(sorted(earth.as_dict().items()))
    f = _FUNCTIONS.get(key)
    if f is None:
        x = ca.SX.sym("x", 6)
        el = point_mass_elements_symbolic(x, earth)
        f = _FUNCTIONS[key] = ca.Function("orbit_elements", [x], [el[k] for k in ELEMENTS], ["x"], list(ELEMENTS))
    shape = args[0].shape
    flat = np.vstack([a.reshape(1, -1) for a in args])
    res = f.map(flat.shape[1])(flat) if flat.shape[1] > 1 else f(flat)
    return {k: np.asarray(v).reshape(shape) if shape else float(v) for k, v in zip(ELEMENTS, res)}


def circular_speed(radius_ft, mu_ft3_s2):
    """The speed [ft/s] of a circular orbit of ``radius_ft``: (mu / r)^(1/2)."""
    return float(np.sqrt(mu_ft3_s2 / radius_ft))


def hohmann_delta_v(radius_ft, inertial_speed_ft_s, target_radius_ft, mu_ft3_s2):
    """The ideal impulsive velocity change [ft/s] from a horizontal inertial velocity
    ``inertial_speed_ft_s`` at ``radius_ft`` to a circular orbit of ``target_radius_ft`` >= ``radius_ft``:
    ``(dv1, dv2)``, the first burn at the start raising the apogee to the target (a tangential burn
    there puts the start at the perigee of the transfer ellipse), the second circularising at that
    apogee.  A lower bound of what a real ascent needs for a transfer of this shape: no drag, no
    gravity loss, no steering loss (Hohmann 1925; Bate, Mueller & White 1971, sec. 3.3)."""
    r0, r1, v0 = float(radius_ft), float(target_radius_ft), float(inertial_speed_ft_s)
    if not (0 < r0 <= r1 and v0 >= 0):
        raise GHVInputError(f"hohmann_delta_v: need 0 < radius_ft ({r0:g}) <= target_radius_ft ({r1:g}) "
                            f"and inertial_speed_ft_s >= 0 (got {v0:g})")
    v_perigee = np.sqrt(2.0 * mu_ft3_s2 * r1 / (r0 * (r0 + r1)))
    v_apogee = v_perigee * r0 / r1
    return float(v_perigee - v0), float(circular_speed(r1, mu_ft3_s2) - v_apogee)


def rocket_equation_delta_v(isp_s, weight_lbf, burnout_weight_lbf):
    """The ideal velocity change [ft/s] of a rocket of specific impulse ``isp_s`` [s] burning from
    ``weight_lbf`` down to ``burnout_weight_lbf``: g0 Isp ln(W0 / W1) (Tsiolkovsky; no drag, no gravity)."""
    if not (isp_s > 0 and weight_lbf >= burnout_weight_lbf > 0):
        raise GHVInputError(f"rocket_equation_delta_v: need isp_s > 0 and weight_lbf >= burnout_weight_lbf > 0 "
                            f"(got {isp_s:g}, {weight_lbf:g}, {burnout_weight_lbf:g})")
    return float(G0_FT_S2 * isp_s * np.log(weight_lbf / burnout_weight_lbf))


def circular_orbit_reach(altitude_ft, inertial_speed_ft_s, target_altitude_ft, earth, isp_s, weight_lbf,
                         burnout_weight_lbf):
    """Can a rocket of ``isp_s`` take a vehicle of ``weight_lbf`` flying level at ``altitude_ft`` with
    horizontal ``inertial_speed_ft_s`` to a circular orbit at ``target_altitude_ft``, burning down to
    ``burnout_weight_lbf``?  An idealised estimate: the Hohmann transfer's two impulses
    (:func:`hohmann_delta_v`; the least velocity change of a two-burn coplanar transfer from a level
    state to a higher circular orbit, with no drag, gravity or steering loss) against the rocket
    equation's ideal velocity change (:func:`rocket_equation_delta_v`).  A real ascent needs more, so a
    ``False`` with a wide margin is strong evidence that the orbit is out of reach (an optimised burn
    confirms it: ``ocp/orbit.toml``), and a ``True`` is no proof that it is within reach.

    Returns ``{'delta_v_needed_ft_s', 'delta_v_burns_ft_s': (raise, circularise), 'delta_v_available_ft_s',
    'burnout_weight_needed_lbf', 'reachable'}``: the weight at burnout the rocket equation would need
    for the Hohmann velocity change (below ``burnout_weight_lbf`` when unreachable)."""
    r0, r1 = earth.radius_ft + altitude_ft, earth.radius_ft + target_altitude_ft
    burns = hohmann_delta_v(r0, inertial_speed_ft_s, r1, earth.mu_ft3_s2)
    need = float(sum(burns))
    have = rocket_equation_delta_v(isp_s, weight_lbf, burnout_weight_lbf)
    return {"delta_v_needed_ft_s": need, "delta_v_burns_ft_s": burns, "delta_v_available_ft_s": have,
            "burnout_weight_needed_lbf": float(weight_lbf * np.exp(-need / (G0_FT_S2 * isp_s))),
            "reachable": have >= need}
