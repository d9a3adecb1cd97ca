"""The assembled vehicle models: exact Jacobians, fuel accounting, symmetry, stability, bad input."""
import numpy as np
import pytest

from ghv_casadi import ghv_model, wang_stengel_model
from ghv_casadi.analysis.simulate import simulate
from ghv_casadi.core.model import compiled
from ghv_casadi.errors import GHVInputError
from ghv_casadi.physics.frames import body_velocity, quaternion_from_euler
from ghv_casadi.vehicles.ghv.propulsion import PropulsionOptions

D = np.pi / 180


def level_state(model, mach=5.0, alt=65000.0, alpha=2 * D, weight=250000.0, beta=0.0, rates=(0, 0, 0), phi=0.0):
    from ghv_casadi.physics.atmosphere import US76
    V = mach * US76()(alt)["speed_of_sound"]
    v = np.asarray(body_velocity(V, alpha, beta)).ravel()
    q = np.asarray(quaternion_from_euler(phi, alpha, 0.0)).ravel()
    base = {"u": v[0], "v": v[1], "w": v[2], "q0": q[0], "q1": q[1], "q2": q[2], "q3": q[3],
            "p": rates[0], "q": rates[1], "r": rates[2], "altitude": alt, "weight": weight}
    if "latitude" in model.states:
        base["latitude"] = 0.5
    return model.state(base)


U0 = {"throttle": 0.6, "right_elevon": -6 * D, "left_elevon": -4 * D, "rudder": 1 * D}


def _fd_check(model, x, u, rel=1e-6):
    """AD Jacobians against central differences with step 1e-5 x the variable's magnitude or nominal
    scale; allowed error: rel x |entry| plus the round-off of a central difference, 100 eps |f_i| / h."""
    A, B, C, Dm = (np.array(m) for m in model.jacobians(x, u, model.default_params))
    f0 = np.abs(model(x, u)[0])
    cases = ((A, x, np.maximum(np.abs(x), model.states.scales), 0),
             (B, u, np.maximum(np.abs(u), model.controls.scales), 1))
    for M, vec, scale, which in cases:
        for j in range(len(vec)):
            h = 1e-5 * scale[j]
            up, dn = vec.copy(), vec.copy()
            up[j] += h
            dn[j] -= h
            args_up = (up, u) if which == 0 else (x, up)
            args_dn = (dn, u) if which == 0 else (x, dn)
            fd = (model(*args_up)[0] - model(*args_dn)[0]) / (2 * h)
            allowed = rel * np.abs(M[:, j]) + 100 * np.finfo(float).eps * (f0 + 1.0) / h
            assert np.all(np.abs(fd - M[:, j]) <= allowed), (which, j, np.max(np.abs(fd - M[:, j]) - allowed))


def test_flat_jacobians_match_central_differences(flat):
    x = level_state(flat, beta=0.02, rates=(0.01, -0.02, 0.005), phi=0.1)
    _fd_check(flat, x, flat.control(U0))


def test_spherical_jacobians_match_central_differences(spherical):
    x = level_state(spherical, mach=12.0, alt=120000.0, beta=0.01, rates=(0.001, 0.002, -0.001))
    _fd_check(spherical, x, spherical.control(U0))


def test_point_mass_jacobians_match_central_differences(point_mass):
    x = point_mass.state({"altitude": 90000, "longitude": 0.1, "latitude": 0.4, "velocity": 7000, "gamma": 0.02,
                          "heading": 1.2, "weight": 220000})
    u = point_mass.control({"alpha": 3 * D, "bank": 0.2, "throttle": 0.7, "elevon": -5 * D})
    _fd_check(point_mass, x, u)


def test_wang_stengel_jacobians_match_central_differences():
    ws = wang_stengel_model()
    x = ws.state({"velocity": 15060, "altitude": 110000, "alpha": 0.03, "q": 0.001, "engine_setting": 0.18,
                  "gamma": 0.001})
    _fd_check(ws, x, ws.control({"throttle": 0.18, "elevator": -0.007}))


def test_longitudinal_and_lateral_decouple_exactly(flat):
    """Wings level, no sideslip, no rates, symmetric elevons: the cross-coupling entries are exact zeros
    (finite differences give 1e-13..1e-24 there, Keshmiri et al., AIAA 2006-6694)."""
    x = level_state(flat)
    u = flat.control({"throttle": 0.5, "right_elevon": -5 * D, "left_elevon": -5 * D})
    A, B, _, _ = (np.array(m) for m in flat.jacobians(x, u, flat.default_params))
    lon = [flat.states.index(n) for n in ("u", "w", "q0", "q2", "q", "north", "altitude", "weight")]
    lat = [flat.states.index(n) for n in ("v", "q1", "q3", "p", "r", "east")]
    assert np.all(A[np.ix_(lat, lon)] == 0.0)
    assert np.all(A[np.ix_(lon, lat)] == 0.0)
    sym = [flat.controls.index(n) for n in ("throttle",)]
    assert np.all(B[np.ix_(lat, sym)] == 0.0)
    assert np.any(A[np.ix_(lat, lat)] != 0.0)


def test_statically_unstable_in_pitch_at_hypersonic_speed(flat):
    """c.g. 9.5-14.9 ft aft of the moment reference: d(pitch moment about c.g.)/d(alpha) > 0 (Wang, Liu,
    Li, APISAT 2014)."""
    for mach in (6.0, 10.0, 15.0):
        ys = []
        for a in (2.0 * D - 1e-4, 2.0 * D + 1e-4):
            _, y = flat(level_state(flat, mach=mach, alt=100000.0, alpha=a), flat.control(U0))
            ys.append(y[flat.outputs.index("pitch_moment")])
        assert (ys[1] - ys[0]) / 2e-4 > 0


def test_weight_lost_equals_integrated_fuel_flow(flat):
    x0 = level_state(flat, mach=5.0, alt=65000.0)
    sim = simulate(flat, x0, flat.control({"throttle": 0.8, "right_elevon": -3 * D, "left_elevon": -3 * D}), 20.0, 0.01)
    flow = sim.output("fuel_flow")
    burned = np.trapezoid(flow, sim.t) if hasattr(np, "trapezoid") else np.trapz(flow, sim.t)
    lost = sim.state("weight")[0] - sim.state("weight")[-1]
    assert lost > 500.0
    assert lost == pytest.approx(burned, rel=1e-6)
    assert np.max(np.abs(sim.output("quaternion_norm") - 1)) < 1e-9


def test_level_flight_outputs(flat):
    _, y = flat(level_state(flat, mach=5.0, alt=65000.0), flat.control(U0))
    out = flat.outputs.as_dict(y)
    assert out["mach"] == pytest.approx(5.0, rel=1e-9)
    assert out["alpha"] == pytest.approx(2 * D, rel=1e-9)
    assert out["theta"] == pytest.approx(2 * D, rel=1e-9) and abs(out["gamma"]) < 1e-12
    assert out["dynamic_pressure"] == pytest.approx(0.5 * out["density"] * out["airspeed"] ** 2)
    assert out["lift_over_drag"] == pytest.approx(out["lift"] / out["drag"])
    assert out["lift"] == pytest.approx(out["CL"] * out["dynamic_pressure"] * 3603.0)


@pytest.mark.slow
def test_engine_lag_state():
    model = ghv_model("flat", propulsion_options=PropulsionOptions(engine_lag_s=0.5))
    assert "thrust_state" in model.states.names
    x0 = level_state(model)
    sim = simulate(model, x0, model.control({"throttle": 0.8}), 3.0, 0.005)
    T = sim.state("thrust_state")
    assert T[0] == 0.0
    cmd = sim.output("thrust")   # thrust acting now = the lagged state
    np.testing.assert_allclose(cmd, T)
    # first-order response: 63 % of the (slowly varying) command after one time constant
    from ghv_casadi.vehicles.ghv.propulsion import CombinedCycleEngine
    target = CombinedCycleEngine().evaluate({"throttle": 0.8}, 5.0, 65000.0, 0.0, 0.0)["thrust_lbf"]
    i = int(0.5 / 0.005)
    assert T[i] / target == pytest.approx(1 - np.exp(-1), rel=0.02)


@pytest.mark.slow
def test_compiled_model_equals_vm(flat):
    fast = compiled(flat)
    x, u = level_state(flat, beta=0.01), flat.control(U0)
    np.testing.assert_allclose(fast(x, u)[0], flat(x, u)[0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fast(x, u)[1], flat(x, u)[1], rtol=1e-12, atol=1e-12)


@pytest.mark.slow
def test_tables_vehicle(flat):
    tab = ghv_model("flat", aero="tables")
    x, u = level_state(flat, mach=6.0), flat.control(U0)
    a, b = tab(x, u)[1], flat(x, u)[1]
    i = flat.outputs.index("lift")
    assert a[i] == pytest.approx(b[i], rel=1e-6)     # M 6 and alpha 2 deg are breakpoints


def test_bad_input_is_named(flat):
    x, u = level_state(flat), flat.control(U0)
    with pytest.raises(GHVInputError, match="unknown state name 'speed'"):
        flat.state({"speed": 1.0})
    with pytest.raises(GHVInputError, match=r"x: expected 14 values"):
        flat(x[:5], u)
    bad = x.copy()
    bad[12] = np.nan
    with pytest.raises(GHVInputError, match="x: non-finite value for altitude"):
        flat(bad, u)
    with pytest.raises(GHVInputError, match="u: missing values for"):
        flat(x, {"throttle": 0.5})
    with pytest.raises(GHVInputError, match="eom"):
        ghv_model("curved")
    with pytest.raises(GHVInputError, match="aero"):
        ghv_model("flat", aero="cfd")


def test_signal_tables_have_units_and_descriptions(flat, spherical, point_mass):
    for m in (flat, spherical, point_mass, wang_stengel_model()):
        for table in (m.states, m.controls, m.params, m.outputs):
            for s in table:
                assert s.unit and s.description and s.scale > 0 and s.lower <= s.upper


def test_wang_stengel_equations_give_the_published_trim_by_a_root_solve():
    """Wang & Stengel (2000) through [WAL]: V 15,060 ft/s, 110,000 ft, alpha 0.0315 rad, beta 0.183,
    delta_e -0.0066 rad.  Here the model's equations alone, by scipy's root finder (not the trim NLP,
    which test_trim.py checks against the same values): 0.03123, 0.1762, -0.00695."""
    import scipy.optimize as so
    ws = wang_stengel_model()
    base = {"velocity": 15060.0, "gamma": 0.0, "altitude": 110000.0, "q": 0.0, "engine_setting_rate": 0.0}

    def res(z):
        xd, _ = ws({**base, "alpha": z[0], "engine_setting": z[1]}, {"throttle": z[1], "elevator": z[2]})
        return [xd[0], xd[1], xd[4]]

    a, b, de = so.fsolve(res, [0.03, 0.2, -0.005], xtol=1e-12)
    assert a == pytest.approx(0.03123, abs=2e-5) and b == pytest.approx(0.1762, abs=2e-4)
    assert de == pytest.approx(-0.00695, abs=2e-5)
    assert a == pytest.approx(0.0315, abs=5e-4) and b == pytest.approx(0.183, abs=0.01)
    _, y = ws({**base, "alpha": a, "engine_setting": b}, {"throttle": b, "elevator": de})
    assert y[ws.outputs.index("mach")] == pytest.approx(15.0, abs=1e-3)
    assert y[ws.outputs.index("dynamic_pressure")] == pytest.approx(2758.7, rel=1e-4)


@pytest.mark.parametrize("kind,key,value,needle", [
    ("mass", "xcg_aft_of_mrc_ft", [1.0, 2.0], r"key 'xcg_aft_of_mrc_ft': expected 10 numbers, got 2"),
    ("mass", "ixx_slug_ft2", None, r"key 'ixx_slug_ft2': missing"),
    ("propulsion", "isp_s_mach_powers", [1867.0, "x"], r"key 'isp_s_mach_powers\[1\]': expected a finite number"),
    ("propulsion", "mode_windows_mach", {"turbojet_to_ramjet": [2.5, 2.0], "ramjet_to_rocket": [3.75, 4.25]},
     r"key 'mode_windows_mach': windows must be increasing"),
])
def test_malformed_mass_and_propulsion_files_name_file_and_key(tmp_path, kind, key, value, needle):
    import json

    from ghv_casadi.core.data import models_dir
    from ghv_casadi.errors import DataFileError
    from ghv_casadi.vehicles.ghv.mass import MassModel
    from ghv_casadi.vehicles.ghv.propulsion import CombinedCycleEngine
    name = {"mass": "mass_properties.json", "propulsion": "propulsion.json"}[kind]
    doc = json.loads((models_dir() / "ghv" / name).read_text())
    if value is None:
        del doc[key]
    else:
        doc[key] = value
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    cls = MassModel if kind == "mass" else CombinedCycleEngine
    with pytest.raises(DataFileError, match=needle) as info:
        cls(path=path)
    assert str(path) in str(info.value)


@pytest.mark.slow
def test_model_cache_is_used_and_harmless(tmp_path, monkeypatch):
    """The serialized model Function is reused; an unwritable or damaged cache only costs speed."""
    from ghv_casadi.vehicles.ghv import build
    monkeypatch.setenv("GHV_CASADI_CACHE", str(tmp_path / "c"))
    a = build("flat")
    files = list((tmp_path / "c").glob("ghv_flat6dof_*.casadi"))
    assert len(files) == 1
    b = build("flat")                                   # loaded from the cache
    x, u = level_state(a), a.control(U0)
    np.testing.assert_array_equal(a(x, u)[1], b(x, u)[1])
    files[0].write_text("garbage")                      # damaged: rebuilt
    c = build("flat")
    np.testing.assert_array_equal(a(x, u)[1], c(x, u)[1])
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("GHV_CASADI_CACHE", str(blocker / "cache"))   # cannot be created (OSError)
    d = build("flat")
    np.testing.assert_array_equal(a(x, u)[1], d(x, u)[1])
    import casadi

    def refuse(self, *args):
        raise RuntimeError("cannot write")
    monkeypatch.setenv("GHV_CASADI_CACHE", str(tmp_path / "other"))
    monkeypatch.setattr(casadi.Function, "save", refuse)           # CasADi's own write error
    e = build("flat")
    np.testing.assert_array_equal(a(x, u)[1], e(x, u)[1])
