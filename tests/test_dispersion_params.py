"""The GHV's dispersion parameters act as their docstrings say: each factor scales its coefficient
(in every regime, or in one regime through the database's own Mach blend weights), the offset adds
to C_m, and the density and inertia factors scale those quantities; the nominal values change nothing."""
import numpy as np
import pytest

from ghv_casadi.analysis.initial import flight_state
from ghv_casadi.units import DEG
from ghv_casadi.vehicles import ghv


@pytest.fixture(scope="module")
def model():
    return ghv.build("flat")


def outputs(model, mach, overrides):
    x = flight_state(model, mach, 80000.0, alpha_rad=3 * DEG, weight_lbf=250000.0)
    u = np.zeros(len(model.controls))
    u[model.controls.index("right_elevon")] = u[model.controls.index("left_elevon")] = -5 * DEG
    p = np.array(model.default_params, float)
    for k, v in overrides.items():
        p[model.params.index(k)] = v
    return model.evaluate(x, u, p)["y"]


def test_nominal_parameters_are_the_unperturbed_model(model):
    assert model.params.names[0] == "xcg_offset"
    assert len(model.params) == 1 + 6 + 18 + 3 + 5 + 18 + 3          # ... and the 6-DOF's steady wind
    for name, v in zip(model.params.names, model.default_params):
        assert v == (0.0 if "_offset" in name or name.startswith("wind_") else 1.0), name


def test_a_steady_wind_is_seen_through_the_air_relative_velocity(model):
    """The 6-DOF's wind (NED components of the air's velocity over the ground): a head wind adds to the
    airspeed and the dynamic pressure goes as its square, a vertical wind turns the air-relative velocity
    (alpha changes by atan(w / V)), a cross wind makes sideslip; the path over the ground (gamma, track)
    does not see it."""
    x = flight_state(model, 6.0, 80000.0, alpha_rad=3 * DEG, heading_rad=0.0, weight_lbf=250000.0)   # level, north
    u = np.zeros(len(model.controls))

    def y(**wind):
        p = np.array(model.default_params, float)
        for k, v in wind.items():
            p[model.params.index(k)] = v
        return model.evaluate(x, u, p)["y"]
    y0 = y()
    V = y0["airspeed"]
    head = y(wind_north=-200.0)
    assert head["airspeed"] == pytest.approx(V + 200.0, rel=1e-12)
    assert head["dynamic_pressure"] / y0["dynamic_pressure"] == pytest.approx((head["airspeed"] / V) ** 2, rel=1e-12)
    assert head["gamma"] == pytest.approx(y0["gamma"], abs=1e-12)
    assert head["track"] == pytest.approx(y0["track"], abs=1e-12)
    up = y(wind_down=-100.0)                                           # the air rising: alpha grows
    assert up["alpha"] - y0["alpha"] == pytest.approx(np.arctan(100.0 / V), rel=2e-3)
    cross = y(wind_east=100.0)                                         # air moving east: it comes from the left
    assert cross["beta"] == pytest.approx(-np.arcsin(100.0 / cross["airspeed"]), rel=2e-3)
    tail = y(wind_north=V / 2)                                         # half the speed with the air
    assert tail["airspeed"] == pytest.approx(V / 2, rel=1e-12)
    assert tail["mach"] == pytest.approx(y0["mach"] / 2, rel=1e-12)


def test_a_steady_vertical_wind_fades_to_nothing_at_the_ground(model):
    """The ground is impermeable: the 6-DOF's vertical wind is the drawn one times 1 - exp(-h / 1,000 ft)
    (linear in h near the ground, as mass continuity has it; rigid_body.steady_wind_ned), so at 50 ft
    a 100-ft/s updraft turns alpha by atan(4.9 / V), at 1e-3 ft by nothing; at 100,000 ft by all of it.
    The horizontal wind is not faded (a surface wind is reported at 33 ft)."""
    from ghv_casadi.physics.eom.rigid_body import VERTICAL_WIND_HEIGHT_FT
    u = np.zeros(len(model.controls))
    for h in (1e-3, 50.0, 1000.0, 100000.0):
        x = flight_state(model, 0.5 if h < 5e4 else 6.0, h, alpha_rad=3 * DEG, heading_rad=0.0, weight_lbf=250000.0)
        p = np.array(model.default_params, float)
        y0 = model.evaluate(x, u, p)["y"]
        p[model.params.index("wind_down")] = -100.0
        up = model.evaluate(x, u, p)["y"]
        w = 100.0 * (1.0 - np.exp(-h / VERTICAL_WIND_HEIGHT_FT))
        assert up["alpha"] - y0["alpha"] == pytest.approx(np.arctan(w / y0["airspeed"]), rel=5e-3, abs=1e-9), h
        p[model.params.index("wind_down")] = 0.0
        p[model.params.index("wind_north")] = -100.0                       # a head wind, kept to the ground
        assert model.evaluate(x, u, p)["y"]["airspeed"] == pytest.approx(y0["airspeed"] + 100.0, rel=1e-9), h
    assert 100.0 * (1.0 - np.exp(-50.0 / VERTICAL_WIND_HEIGHT_FT)) == pytest.approx(4.88, abs=0.01)


@pytest.mark.parametrize("coef", ["CL", "CD", "Cm", "CY"])
def test_total_factor_scales_its_coefficient_at_every_mach(model, coef):
    for mach in (0.6, 2.0, 6.0):
        y0, y1 = outputs(model, mach, {}), outputs(model, mach, {f"{coef}_scale": 1.2})
        assert y1[coef] == pytest.approx(1.2 * y0[coef], rel=1e-12, abs=1e-15)


def test_regime_factor_acts_only_where_its_regime_does(model):
    """Mach 6 is pure hypersonic, Mach 2 pure supersonic, Mach 0.6 pure subsonic; at Mach 3.8 the
    supersonic and hypersonic fits are blended (window 3.6-4.0) and so are their factors."""
    k = {"CL_scale_hypersonic": 1.3}
    assert outputs(model, 6.0, k)["CL"] == pytest.approx(1.3 * outputs(model, 6.0, {})["CL"], rel=1e-12)
    assert outputs(model, 2.0, k)["CL"] == pytest.approx(outputs(model, 2.0, {})["CL"], rel=1e-12)
    assert outputs(model, 0.6, k)["CL"] == pytest.approx(outputs(model, 0.6, {})["CL"], rel=1e-12)
    aero = ghv.GHVComponents().aero
    w_hyp = float(aero.regime_weights(3.8)[2])
    assert 0.2 < w_hyp < 0.8
    assert outputs(model, 3.8, k)["CL"] == pytest.approx((1 + 0.3 * w_hyp) * outputs(model, 3.8, {})["CL"], rel=1e-9)
    # the subsonic factor at Mach 0.6 and the supersonic one at Mach 2 act fully
    assert outputs(model, 0.6, {"CD_scale_subsonic": 0.8})["CD"] == pytest.approx(0.8 * outputs(model, 0.6, {})["CD"])
    assert outputs(model, 2.0, {"Cm_scale_supersonic": 1.1})["Cm"] == pytest.approx(1.1 * outputs(model, 2.0, {})["Cm"])


@pytest.mark.parametrize("coef", ["CL", "CD", "CY", "Cl", "Cm", "Cn"])
def test_offsets_add_to_their_coefficient_in_every_regime_or_in_one(model, coef):
    """An additive offset on a total coefficient acts at every Mach; a regime's offset acts fully
    where its regime's fits act alone and with the database's blend weight in a transition window."""
    aero = ghv.GHVComponents().aero
    for mach in (0.6, 2.0, 3.8, 6.0):
        y0 = outputs(model, mach, {})
        assert outputs(model, mach, {f"{coef}_offset": 0.003})[coef] == pytest.approx(y0[coef] + 0.003, abs=1e-13)
        w_hyp = float(aero.regime_weights(mach)[2])
        got = outputs(model, mach, {f"{coef}_offset_hypersonic": -0.004})[coef]
        assert got == pytest.approx(y0[coef] - 0.004 * w_hyp, abs=1e-13)
    assert float(aero.regime_weights(6.0)[2]) == 1.0 and float(aero.regime_weights(2.0)[2]) == 0.0


def test_offset_density_and_inertia(model):
    y0 = outputs(model, 6.0, {})
    assert outputs(model, 6.0, {"Cm_offset": 0.002})["Cm"] == pytest.approx(y0["Cm"] + 0.002, abs=1e-14)
    yd = outputs(model, 6.0, {"density_scale": 1.1})
    assert yd["density"] == pytest.approx(1.1 * y0["density"], rel=1e-12)
    assert yd["dynamic_pressure"] == pytest.approx(1.1 * y0["dynamic_pressure"], rel=1e-12)
    assert yd["mach"] == pytest.approx(y0["mach"], rel=1e-12)          # the speed of sound is not dispersed
    yi = outputs(model, 6.0, {"inertia_scale": 0.9})
    for k in ("Ixx", "Iyy", "Izz"):
        assert yi[k] == pytest.approx(0.9 * y0[k], rel=1e-12)
    assert yi["mass"] == pytest.approx(y0["mass"], rel=1e-12)
