"""US Standard Atmosphere 1976 against its tabulated values, smoothness, exponential option."""
import casadi as ca
import numpy as np
import pytest

from ghv_casadi.errors import GHVInputError
from ghv_casadi.physics.atmosphere import (
    ALT_MAX_FT,
    H_BASE,
    R0,
    US76,
    ExponentialAtmosphere,
)
from ghv_casadi.units import KG_PER_SLUG, M_PER_FT, PA_PER_PSF

# U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562), Table I, geometric altitude:
# z [km]: (T [K], P [Pa], rho [kg/m^3])
US76_TABLE = {
    0: (288.150, 101325.0, 1.2250),
    1: (281.651, 89876.0, 1.1117),
    5: (255.676, 54048.0, 0.73643),
    10: (223.252, 26500.0, 0.41351),
    20: (216.650, 5529.3, 0.088910),
    30: (226.509, 1197.0, 0.018410),
    40: (250.350, 287.14, 0.0039957),
    50: (270.650, 79.779, 0.0010269),
    60: (247.021, 21.958, 3.0968e-4),
    70: (219.585, 5.2209, 8.2829e-5),
    80: (198.639, 1.0524, 1.8458e-5),
    86: (186.867, 0.37338, 6.958e-6),
}


def _si(out):
    return (out["temperature"] / 1.8, out["pressure"] * PA_PER_PSF,
            out["density"] * KG_PER_SLUG / M_PER_FT ** 3)


@pytest.mark.parametrize("smooth", [False, True])
@pytest.mark.parametrize("z_km", sorted(US76_TABLE))
def test_us76_table(z_km, smooth):
    atm = US76(smooth=smooth)
    T, P, rho = _si(atm(z_km * 1000 / M_PER_FT))
    T_ref, P_ref, rho_ref = US76_TABLE[z_km]
    hgp = R0 * z_km * 1000 / (R0 + z_km * 1000)
    in_window = smooth and min(abs(hgp - hb) for hb in H_BASE[1:]) < 250.0   # only 20 km here
    tol = 2e-3 if in_window else 1e-4
    assert pytest.approx(T_ref, rel=tol) == T
    assert pytest.approx(P_ref, rel=1e-4) == P
    assert rho == pytest.approx(rho_ref, rel=tol)


def test_sea_level_sound_and_viscosity():
    out = US76(smooth=False)(0.0)
    assert out["speed_of_sound"] * M_PER_FT == pytest.approx(340.294, rel=1e-5)   # US76 Table I
    assert out["viscosity"] * KG_PER_SLUG / M_PER_FT == pytest.approx(1.7894e-5, rel=1e-4)


def test_smooth_equals_exact_outside_windows():
    exact, smooth = US76(smooth=False), US76(smooth=True)
    h = np.linspace(0, ALT_MAX_FT, 2001)
    zm = h * M_PER_FT
    hgp = R0 * zm / (R0 + zm)
    far = np.min(np.abs(hgp[:, None] - np.array(H_BASE[1:])[None, :]), axis=1) > 260.0
    a, b = exact(h[far]), smooth(h[far])
    for key in a:
        np.testing.assert_allclose(b[key], a[key], rtol=1e-12)
    # inside the windows the smooth temperature stays within |dL| w / 4 = 0.41 K of the exact one
    dT = np.abs(smooth(h)["temperature"] - exact(h)["temperature"]) / 1.8
    assert dT.max() < 0.41 + 1e-6


def _z_ft(hgp_m):
    return R0 * hgp_m / (R0 - hgp_m) / M_PER_FT   # geometric altitude [ft] of a geopotential one


@pytest.mark.parametrize("boundary_m", H_BASE[1:7])
def test_smooth_form_is_c1_across_layer_boundaries(boundary_m):
    h = ca.SX.sym("h")
    names = ["temperature", "density", "speed_of_sound", "pressure"]
    out = US76(smooth=True).symbolic(h)
    vec = ca.vertcat(*[out[k] for k in names])
    f = ca.Function("d", [h], [vec, ca.jacobian(vec, h)])
    eps = 1e-6   # ft; a slope differs by ~eps * curvature across a window edge
    for hgp in (boundary_m - 250.0, boundary_m, boundary_m + 250.0):   # window edges and the boundary
        z = _z_ft(hgp)
        lo, hi = f(z - eps), f(z + eps)
        np.testing.assert_allclose(np.array(hi[0]), np.array(lo[0]), rtol=1e-7)
        np.testing.assert_allclose(np.array(hi[1]), np.array(lo[1]), rtol=1e-4, atol=1e-11)
    # the exact form has a slope jump in temperature at a lapse-rate change (the smoothing's reason)
    te = US76(smooth=False).symbolic(h)["temperature"]
    g = ca.Function("g", [h], [ca.jacobian(te, h)])
    z = _z_ft(boundary_m)
    assert abs(float(g(z + 1.0)) - float(g(z - 1.0))) > 1e-4


def test_exponential_atmosphere():
    atm = ExponentialAtmosphere(0.002378, 23800.0)
    out = atm(np.array([0.0, 23800.0, 100000.0]))
    np.testing.assert_allclose(out["density"], 0.002378 * np.exp(-np.array([0.0, 1.0, 100000 / 23800])))
    np.testing.assert_allclose(out["speed_of_sound"], US76()(np.array([0.0, 23800.0, 100000.0]))["speed_of_sound"])
    with pytest.raises(GHVInputError, match="positive"):
        ExponentialAtmosphere(-1.0, 23800.0)


@pytest.mark.parametrize("bad", [-100.0, ALT_MAX_FT + 100, np.nan])
def test_out_of_range_altitude_is_refused(bad):
    with pytest.raises(GHVInputError, match="altitude_ft"):
        US76()(bad)
