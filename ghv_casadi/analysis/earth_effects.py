"""How much the Earth's curvature and rotation matter: three accelerations as fractions of gravity.

After Wang, Liu & Li (APISAT 2014, Fig. 2), for a vehicle at altitude h flying at Mach M (speed
V = M a(h) relative to the rotating Earth, a from the atmosphere model) on a spherical Earth of
radius R, gravitational parameter mu and rotation rate Omega, with r = R + h and g(r) = mu / r^2:

* (a) the centrifugal term of flight over a curved Earth:       V^2 / r
* (b) the Coriolis term, its vertical component:                2 Omega V cos(lat) sin(heading)
* (c) the centrifugal term of the Earth's rotation, vertical:   Omega^2 r cos^2(lat)

each divided by g(r), in percent.  The defaults, latitude 0 and heading east (90 deg), make (b)
and (c) their largest: on the equator, flying east, both act straight up.  They are the terms of
the rotating-Earth equations of motion in :mod:`ghv_casadi.physics.eom` (the tests check the
closed forms against the equations' own terms).
"""
import numpy as np

from ..errors import GHVInputError
from ..physics.atmosphere import US76
from ..physics.earth import SphericalEarth

COLUMNS = ("mach", "altitude_ft", "speed_ft_s", "gravity_ft_s2", "centrifugal_radius_pct", "coriolis_pct",
           "centrifugal_rotation_pct")


def earth_effects(machs, altitudes_ft, latitude_rad=0.0, heading_rad=np.pi / 2, earth=None, atmosphere=None):
    """Rows ``{mach, altitude_ft, speed_ft_s, gravity_ft_s2, centrifugal_radius_pct, coriolis_pct,
    centrifugal_rotation_pct}``, altitude by altitude, Mach by Mach.

    Parameters
    ----------
    machs : sequence of float (>= 0)
    altitudes_ft : sequence of float
        Within the atmosphere model's range.
    latitude_rad, heading_rad : float
        Geocentric latitude and heading (0 north, pi/2 east) [rad].
    earth : SphericalEarth, optional
    atmosphere : atmosphere model, optional (default smooth US76)
    """
    earth = earth or SphericalEarth()
    atmosphere = atmosphere or US76()
    machs = np.asarray(machs, float).ravel()
    alts = np.asarray(altitudes_ft, float).ravel()
    if machs.size == 0 or alts.size == 0:
        raise GHVInputError("earth_effects: give at least one Mach number and one altitude")
    if not np.all(np.isfinite(machs)) or np.any(machs < 0):
        raise GHVInputError("mach: finite values >= 0 are required")
    for name, v in (("latitude_rad", latitude_rad), ("heading_rad", heading_rad)):
        if not np.isfinite(v):
            raise GHVInputError(f"{name}: a finite number is required, got {v!r}")
    if abs(latitude_rad) > np.pi / 2:
        raise GHVInputError(f"latitude_rad: {latitude_rad} is outside -pi/2..pi/2")
    a = np.atleast_1d(atmosphere(alts)["speed_of_sound"])
    om = earth.rotation_rad_s
    rows = []
    for h, ah in zip(alts, a):
        r = earth.radius_ft + h
        g = earth.mu_ft3_s2 / r ** 2
        for m in machs:
            v = m * ah
            rows.append({"mach": float(m), "altitude_ft": float(h), "speed_ft_s": float(v), "gravity_ft_s2": float(g),
                         "centrifugal_radius_pct": 100 * v ** 2 / r / g,
                         "coriolis_pct": 100 * 2 * om * v * np.cos(latitude_rad) * np.sin(heading_rad) / g,
                         "centrifugal_rotation_pct": 100 * om ** 2 * r * np.cos(latitude_rad) ** 2 / g})
    return rows
