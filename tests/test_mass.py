"""Mass properties vs weight (NASA TM-102610 Fig. 33 readings)."""
import casadi as ca
import numpy as np
import pytest

from ghv_casadi.vehicles.ghv.mass import MassModel


@pytest.fixture(scope="module")
def mass():
    return MassModel()


def test_fits_within_reading_accuracy(mass):
    d = mass.data
    for w, xcg, ixx, iyy in zip(d["weight_lbf"], d["xcg_aft_of_mrc_ft"], d["ixx_slug_ft2"], d["iyy_slug_ft2"]):
        p = mass(w)
        assert p.xcg_aft_of_mrc_ft == pytest.approx(xcg, abs=0.1)      # read to +-0.1 ft
        assert p.ixx_slug_ft2 == pytest.approx(ixx, rel=0.05)          # read to +-5 %
        assert p.iyy_slug_ft2 == pytest.approx(iyy, rel=0.05)
        assert p.izz_slug_ft2 == pytest.approx(iyy, rel=0.05)


def test_end_points_and_fuel(mass):
    full, empty = mass(300000), mass(140000)
    assert full.mass_slug == pytest.approx(9324.3, abs=0.5)            # 300,000 lb / g0
    assert 9.3 < full.xcg_aft_of_mrc_ft < 9.6                          # TM 9.47 @ 298k; GHV_open 9.51
    assert 14.6 < empty.xcg_aft_of_mrc_ft < 15.1                       # TM 14.86 @ 142k; GHVo-doc 14.66
    assert empty.iyy_slug_ft2 == pytest.approx(4.5e6, rel=0.12)        # GHVo-doc Jy at 63,500 kg
    assert mass.fuel_capacity_lbf == 160000


def test_smooth_and_monotonic(mass):
    w = ca.SX.sym("w")
    out = mass.symbolic(w)
    props = ca.vertcat(out["xcg_aft_of_mrc_ft"], out["iyy_slug_ft2"], out["ixx_slug_ft2"])
    f = ca.Function("f", [w], [ca.jacobian(props, w)])
    for wi in np.linspace(140000, 300000, 33):
        dx, diyy, dixx = np.array(f(wi)).ravel()
        assert dx < 0 and diyy > 0                 # c.g. moves forward and inertia grows with fuel
        # the Ixx readings level off at the heavy end (8.3e5, 8.4e5, 8.4e5): the fit may flatten there
        assert dixx > (0 if wi < 280000 else -0.5)
