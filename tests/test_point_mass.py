"""The 3-DOF point mass over a spherical rotating Earth."""
import casadi as ca
import numpy as np
import pytest

from ghv_casadi.physics.atmosphere import US76
from ghv_casadi.physics.earth import SphericalEarth
from ghv_casadi.physics.eom.point_mass import point_mass


def _fn(earth):
    x = ca.SX.sym("x", 6)
    fa, fn, bank, m = ca.SX.sym("fa"), ca.SX.sym("fn"), ca.SX.sym("bank"), ca.SX.sym("m")
    return ca.Function("pm", [x, fa, fn, bank, m], [point_mass(x, fa, fn, bank, m, earth)])


def test_matches_betts_equations_without_rotation():
    """Betts, Practical Methods (2010), Example 6.1 equations (shuttle reentry), non-rotating Earth."""
    earth = SphericalEarth(mu_ft3_s2=0.14076539e17, radius_ft=20902900.0, rotation_rad_s=0.0)
    f = _fn(earth)
    rng = np.random.default_rng(7)
    for _ in range(30):
        h, lon, lat = rng.uniform(0, 3e5), rng.uniform(-1, 1), rng.uniform(-1.2, 1.2)
        v, gam, psi = rng.uniform(1e3, 2.5e4), rng.uniform(-0.5, 0.5), rng.uniform(-3, 3)
        D, L, beta, m = rng.uniform(0, 1e5), rng.uniform(0, 3e5), rng.uniform(-1.5, 1.5), 6000.0
        r = earth.radius_ft + h
        g = earth.mu_ft3_s2 / r ** 2
        betts = [v * np.sin(gam),
                 v / r * np.cos(gam) * np.sin(psi) / np.cos(lat),
                 v / r * np.cos(gam) * np.cos(psi),
                 -D / m - g * np.sin(gam),
                 L / (m * v) * np.cos(beta) + np.cos(gam) * (v / r - g / v),
                 L * np.sin(beta) / (m * v * np.cos(gam))
                 + v / (r * np.cos(lat)) * np.cos(gam) * np.sin(psi) * np.sin(lat)]
        ours = np.array(f([h, lon, lat, v, gam, psi], -D, L, beta, m)).ravel()
        np.testing.assert_allclose(ours, betts, rtol=1e-10, atol=1e-12)


def test_centrifugal_to_gravity_ratio_wang_liu_li():
    """Wang, Liu, Li, APISAT 2014 Fig. 2: the Earth-radius centrifugal term V^2/r reaches ~100 % of
    gravity near Mach 25."""
    earth = SphericalEarth(rotation_rad_s=0.0)
    f = _fn(earth)
    atm = US76()
    h = 60000.0 / 0.3048
    for mach in (5.0, 10.0, 15.0, 25.0):
        V = mach * atm(h)["speed_of_sound"]
        r = earth.radius_ft + h
        g = earth.mu_ft3_s2 / r ** 2
        gdot = float(f([h, 0, 0, V, 0.0, 1.0], 0.0, 0.0, 0.0, 5000.0)[4])
        ratio = 1.0 + V * gdot / g                         # V gamma_dot = V^2/r - g at zero lift
        assert ratio == pytest.approx(V * V / (g * r), rel=1e-12)
        if mach == 25.0:
            assert 0.95 < ratio < 1.1
        if mach == 10.0:
            assert 0.1 < ratio < 0.2


def test_rotation_terms_eastward_at_equator():
    """Coriolis 2 Omega V and centrifugal Omega^2 r relieve gravity for eastward flight at the equator."""
    earth = SphericalEarth()
    f = _fn(earth)
    V, h = 5000.0, 100000.0
    r = earth.radius_ft + h
    g = earth.mu_ft3_s2 / r ** 2
    W = earth.rotation_rad_s
    east = float(f([h, 0, 0, V, 0.0, np.pi / 2], 0.0, 0.0, 0.0, 5000.0)[4])
    west = float(f([h, 0, 0, V, 0.0, -np.pi / 2], 0.0, 0.0, 0.0, 5000.0)[4])
    assert V * east == pytest.approx(V * V / r - g + 2 * W * V + W * W * r, rel=1e-10)
    assert V * west == pytest.approx(V * V / r - g - 2 * W * V + W * W * r, rel=1e-10)
    # Wang, Liu, Li, APISAT 2014: the rotation terms are of the order of 1 % of gravity or less
    assert 2 * W * V / g < 0.03 and W * W * r / g < 0.004
