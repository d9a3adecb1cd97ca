"""The combined-cycle engine: published values, non-negativity, continuity across modes, fuel flow."""
import casadi as ca
import numpy as np
import pytest

from ghv_casadi.errors import GHVInputError
from ghv_casadi.physics.propulsion import CombinedCycleEngine, PropulsionOptions


@pytest.fixture(scope="module")
def engine():
    return CombinedCycleEngine()


def _num(expr_dict):
    return {k: float(v) for k, v in expr_dict.items()}


def test_published_values(engine):
    """AIAA 2006-6694/2006-8087 polynomials as read in models/ghv/propulsion.json: turbojet 2.99e5 +
    3750 M at sea level; ramjet 328k (M 2), 282k (M 3), 137k (M 4); rocket -16,452 + 345,318 PLA at
    57,000 ft (continuous reading)."""
    c = _num(engine.cycle_thrust(1.0, 1.0, 0.0))
    assert c["turbojet"] == pytest.approx(299000 + 3750, rel=1e-4)
    for mach, ref in [(2.0, 328384), (2.5, 332485), (3.0, 281811), (4.0, 137152)]:
        assert _num(engine.cycle_thrust(1.0, mach, 0.0))["ramjet"] == pytest.approx(ref, rel=1e-4)
    assert _num(engine.cycle_thrust(1.0, 8.0, 50000.0))["rocket"] == pytest.approx(
        -5.43e4 + 0.664 * 50000 + 3.24e5 + 0.374 * 50000, rel=1e-4)
    assert _num(engine.cycle_thrust(1.0, 8.0, 57000.0))["rocket"] == pytest.approx(328866, rel=1e-4)
    assert _num(engine.cycle_thrust(1.0, 8.0, 100000.0))["rocket"] == pytest.approx(-16400 + 345295, rel=1e-4)


def test_maximum_thrust_matches_k05(engine):
    """K05: the engine deck generates a maximum of 330,000 lb at 100 % PLA."""
    mach = np.linspace(0.0, 24.0, 241)
    h = np.linspace(0.0, 150000.0, 31)
    M, H = np.meshgrid(mach, h)
    s = [ca.SX.sym(n) for n in "tmh"]
    f = ca.Function("T", s, [engine.symbolic(*s)["thrust_lbf"]]).map(M.size)
    T = np.asarray(f(1.0, M.ravel()[None, :], H.ravel()[None, :])).ravel()
    assert T.max() == pytest.approx(335000, rel=0.02)


def test_non_negative_everywhere(engine):
    s = [ca.SX.sym(n) for n in "tmh"]
    out = engine.symbolic(*s)
    f = ca.Function("T", s, [out["thrust_lbf"], out["fuel_flow_lbf_s"]])
    rng = np.random.default_rng(0)
    for _ in range(500):
        t, fl = f(rng.uniform(0, 1), rng.uniform(0, 25), rng.uniform(0, 300000))
        assert float(t) >= 0 and float(fl) >= 0
    assert float(f(0.0, 1.0, 10000.0)[0]) == 0.0         # turbojet at zero throttle


@pytest.mark.parametrize("edge", [1.75, 2.0, 2.25, 3.75, 4.0, 4.25])
def test_continuous_across_mode_windows(engine, edge):
    s = [ca.SX.sym(n) for n in "tmh"]
    T = engine.symbolic(*s)["thrust_lbf"]
    f = ca.Function("f", s, [T, ca.jacobian(T, s[1])])
    for thr, h in [(1.0, 40000.0), (0.4, 70000.0)]:
        lo, hi = f(thr, edge - 1e-7, h), f(thr, edge + 1e-7, h)
        assert float(hi[0]) == pytest.approx(float(lo[0]), abs=0.5)       # lbf
        assert float(hi[1]) == pytest.approx(float(lo[1]), rel=1e-4, abs=20.0)


def test_continuous_at_rocket_altitude_switch(engine):
    s = [ca.SX.sym(n) for n in "tmh"]
    T = engine.symbolic(*s)["thrust_lbf"]
    f = ca.Function("f", s, [T])
    h = np.linspace(55000, 59000, 4001)
    vals = np.array([float(f(0.7, 8.0, hi)) for hi in h])
    assert np.max(np.abs(np.diff(vals))) < 5.0


def test_fuel_flow_is_thrust_over_isp(engine):
    for mach, isp in [(0.0, 1867.0), (2.0, 3469.0), (10.0, 1795.0), (20.0, 1213.0)]:
        o = _num(engine.symbolic(0.8, mach, 60000.0))
        assert o["isp_s"] == pytest.approx(isp, rel=1e-3)          # TM Fig. 35 fit (GHV_open)
        assert o["fuel_flow_lbf_s"] == pytest.approx(o["thrust_lbf"] / isp, rel=1e-3)


def test_rocket_isp_option():
    e = CombinedCycleEngine(PropulsionOptions(rocket_isp_s=450.0))
    o = _num(e.symbolic(1.0, 10.0, 100000.0))
    assert o["isp_s"] == pytest.approx(450.0, rel=1e-3)
    o = _num(e.symbolic(1.0, 1.0, 10000.0))
    assert o["isp_s"] == pytest.approx(float(e.isp_air_breathing(1.0)), rel=1e-6)
    assert np.isfinite(_num(e.symbolic(0.0, 1.0, 10000.0))["isp_s"])
    with pytest.raises(GHVInputError, match="rocket_isp_s"):
        PropulsionOptions(rocket_isp_s=-1.0)
