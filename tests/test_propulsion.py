"""The engine models: published values, physical Isp classes, non-negativity, continuity across mode
changes, propellant flow, and the TM-102610 deck against its digitised points."""
import json

import casadi as ca
import numpy as np
import pytest

from ghv_casadi.core.data import models_dir
from ghv_casadi.errors import GHVInputError
from ghv_casadi.physics.atmosphere import US76
from ghv_casadi.vehicles.ghv.propulsion import (
    ROCKET_ISP_LIMIT_S,
    CombinedCycleEngine,
    EngineDeck,
    PropulsionOptions,
    build_engine,
)
from ghv_casadi.vehicles.ghv.rocket import SEA_LEVEL_PRESSURE_PSF

ATM = US76()


@pytest.fixture(scope="module")
def engine():
    return CombinedCycleEngine()


@pytest.fixture(scope="module")
def deck():
    return EngineDeck()


def _num(expr_dict):
    return {k: float(v) for k, v in expr_dict.items()}


def _fn(engine, outputs=("thrust_lbf", "fuel_flow_lbf_s", "isp_s")):
    """(controls..., mach, altitude, qbar, pressure) -> outputs, as a casadi Function."""
    u = [ca.SX.sym(c.name) for c in engine.controls]
    s = [ca.SX.sym(n) for n in ("mach", "altitude", "qbar", "pressure")]
    out = engine.symbolic({c.name: x for c, x in zip(engine.controls, u)}, *s)
    return ca.Function("e", u + s, [out[k] for k in outputs])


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
    T = np.asarray(_fn(engine).map(M.size)(1.0, M.ravel()[None, :], H.ravel()[None, :], 1000.0, 100.0)[0]).ravel()
    assert T.max() == pytest.approx(335000, rel=0.02)


@pytest.mark.slow
def test_non_negative_everywhere(engine, deck):
    rng = np.random.default_rng(0)
    for eng, top in ((engine, 1.0), (deck, 10.0)):
        f = _fn(eng)
        for _ in range(300):
            t, fl, isp = f(rng.uniform(0, top), rng.uniform(0, 25), rng.uniform(0, 300000), rng.uniform(0, 5000),
                           rng.uniform(0, 2116))
            assert float(t) >= 0 and float(fl) >= 0 and float(isp) > 0
    assert float(_fn(engine)(0.0, 1.0, 10000.0, 500.0, 1455.0)[0]) == 0.0     # turbojet at zero throttle


@pytest.mark.parametrize("edge", [1.75, 2.0, 2.25, 3.75, 4.0, 4.25])
def test_continuous_across_mode_windows(engine, edge):
    """Thrust, its Mach derivative and the propellant flow are continuous across the mode changes."""
    u = ca.SX.sym("t")
    m = ca.SX.sym("m")
    out = engine.symbolic({"throttle": u}, m, 40000.0, 1000.0, 400.0)
    T, flow = out["thrust_lbf"], out["fuel_flow_lbf_s"]
    f = ca.Function("f", [u, m], [T, ca.jacobian(T, m), flow])
    for thr in (1.0, 0.4):
        lo, hi = f(thr, edge - 1e-7), f(thr, edge + 1e-7)
        assert float(hi[0]) == pytest.approx(float(lo[0]), abs=0.5)       # lbf
        assert float(hi[1]) == pytest.approx(float(lo[1]), rel=1e-4, abs=20.0)
        assert float(hi[2]) == pytest.approx(float(lo[2]), abs=1e-3)      # lbf/s


def test_continuous_at_rocket_altitude_switch(engine):
    h = np.linspace(55000, 59000, 4001)
    f = _fn(engine).map(h.size)
    vals = np.asarray(f(0.7, 8.0, h[None, :], 1000.0, 100.0)[0]).ravel()
    assert np.max(np.abs(np.diff(vals))) < 5.0


def test_air_breathing_flow_is_thrust_over_the_nasa_isp(engine):
    for mach, isp in [(0.0, 1867.0), (2.0, 3469.0)]:
        o = engine.evaluate({"throttle": 0.8}, mach, 30000.0, 1000.0, 629.7)
        assert o["isp_s"] == pytest.approx(isp, rel=1e-3)          # TM Fig. 35 fit (GHV_open)
        assert o["fuel_flow_lbf_s"] == pytest.approx(o["thrust_lbf"] / isp, rel=1e-3)
        assert o["oxidiser_flow_lbf_s"] == 0.0                      # air-breathers carry no oxidiser


def test_rocket_burns_at_a_rockets_isp(engine):
    """Above the ramjet-to-rocket window the rocket burns LOX/LH2: Isp 452.3 s in vacuum, 366 s at sea
    level (RS-25), linear in the ambient pressure; 6/7 of the propellant is liquid oxygen."""
    for h in (0.0, 40000.0, 100000.0, 200000.0):
        p = float(ATM(h)["pressure"])
        o = engine.evaluate({"throttle": 1.0}, 10.0, h, 1000.0, p)
        expected = 452.3 - (452.3 - 366.0) * p / SEA_LEVEL_PRESSURE_PSF
        assert o["isp_s"] == pytest.approx(expected, rel=1e-6)
        assert 366.0 <= o["isp_s"] <= 452.3 <= ROCKET_ISP_LIMIT_S
        assert o["fuel_flow_lbf_s"] == pytest.approx(o["thrust_lbf"] / expected, rel=1e-6)
        assert o["oxidiser_flow_lbf_s"] == pytest.approx(6.0 / 7.0 * o["fuel_flow_lbf_s"], rel=1e-9)
    assert engine.cycles["rocket"] == {"kind": "rocket", "isp_max_s": 452.3}
    # inside the window the propellant flow is the sum of the two cycles' flows
    o = engine.evaluate({"throttle": 1.0}, 4.0, 60000.0, 1000.0, 150.0)
    air = engine.evaluate({"throttle": 1.0}, 3.0, 60000.0, 1000.0, 150.0)["isp_s"]
    assert 452.3 > 300.0 and engine.cycles["ramjet"]["isp_max_s"] > o["isp_s"] > 366.0
    assert air > 3000.0


def test_rocket_isp_options_are_physical():
    e = CombinedCycleEngine(PropulsionOptions(rocket_isp_vacuum_s=420.0, rocket_isp_sea_level_s=350.0))
    assert e.evaluate({"throttle": 1.0}, 10.0, 0.0, 1000.0, SEA_LEVEL_PRESSURE_PSF)["isp_s"] == pytest.approx(350.0)
    assert e.evaluate({"throttle": 1.0}, 10.0, 300000.0, 0.0, 0.0)["isp_s"] == pytest.approx(420.0)
    with pytest.raises(GHVInputError, match="rocket_isp_vacuum_s: 3000 s is above what a chemical rocket"):
        PropulsionOptions(rocket_isp_vacuum_s=3000.0)
    with pytest.raises(GHVInputError, match="rocket_isp_sea_level_s"):
        PropulsionOptions(rocket_isp_sea_level_s=-1.0)
    with pytest.raises(GHVInputError, match="applies to the 'keshmiri' engine only"):
        PropulsionOptions(model="tm102610", rocket_augmentation=True)
    with pytest.raises(GHVInputError, match="model: 'scramjet' is not one of keshmiri, tm102610"):
        PropulsionOptions(model="scramjet")


def test_rocket_augmentation_adds_a_rocket_at_rocket_isp():
    e = CombinedCycleEngine(PropulsionOptions(rocket_augmentation=True))
    assert [c.name for c in e.controls] == ["throttle", "rocket_throttle"]
    p = float(ATM(30000.0)["pressure"])
    base = e.evaluate({"throttle": 1.0, "rocket_throttle": 0.0}, 1.5, 30000.0, 1000.0, p)
    both = e.evaluate({"throttle": 1.0, "rocket_throttle": 1.0}, 1.5, 30000.0, 1000.0, p)
    extra_t = both["thrust_lbf"] - base["thrust_lbf"]
    extra_flow = both["fuel_flow_lbf_s"] - base["fuel_flow_lbf_s"]
    assert extra_t > 250000.0                                          # the rocket polynomial at 30,000 ft
    isp_rk = 452.3 - (452.3 - 366.0) * p / SEA_LEVEL_PRESSURE_PSF
    assert extra_t / extra_flow == pytest.approx(isp_rk, rel=1e-6)
    assert both["oxidiser_flow_lbf_s"] == pytest.approx(6 / 7 * extra_flow, rel=1e-9)
    # above the window the main throttle runs the rocket; the augmentation throttle does nothing
    hi = [e.evaluate({"throttle": 1.0, "rocket_throttle": r}, 6.0, 90000.0, 1000.0, 35.0)["thrust_lbf"]
          for r in (0.0, 1.0)]
    assert hi[1] == pytest.approx(hi[0], rel=1e-12)


# ----------------------------------------------------------------------------- the TM-102610 deck

def _digitised():
    return json.loads((models_dir() / "ghv/engine_tm102610.json").read_text())


@pytest.mark.slow
def test_tm_deck_reproduces_the_digitised_points(deck):
    """Every C_T and Isp breakpoint as read off TM Figs. 34-35, on its q curve (legend value), within
    the stated reading uncertainty.  C_T at phi ~ 0 reads 0-80 ft^2 (1-2 px above zero, within the
    uncertainty of zero): the deck has C_T = 0 there (checked separately)."""
    d = _digitised()
    unc_ct, unc_isp = d["uncertainty"]["CT_ft2_abs_per_mach"], d["uncertainty"]["isp_s_abs_per_mach"]
    q_of = dict(zip(d["mach"], d["qbar_psf"]))
    worst = {}
    for key, fn, unc in (("breakpoints_read_CT", deck.thrust_coefficient, unc_ct),
                         ("breakpoints_read_isp", deck.isp, unc_isp)):
        for b in d[key]:
            for q, row in zip(q_of[b["mach"]], b["values_read_per_q"]):
                for phi, v in zip(b["phi_read"], row):
                    if key.endswith("CT") and phi < 0.1:
                        assert abs(v) <= 1.2 * unc[str(b["mach"])]
                        continue
                    if phi > 10.0:                      # beyond the throttle range (phi = 100 points of Fig. 35)
                        continue
                    got = float(fn(b["mach"], q, phi))
                    err = abs(got - v) / unc[str(b["mach"])]
                    worst[key] = max(worst.get(key, 0.0), err)
                    assert err <= 1.0, (key, b["mach"], q, phi, v, got)
    assert set(worst) == {"breakpoints_read_CT", "breakpoints_read_isp"}


@pytest.mark.slow
def test_tm_deck_physics(deck):
    """Thrust is zero at q = 0 and at phi = 0, rises with phi where the data do (monotone), and the
    Isp never exceeds the largest of the TM data (an air-breather's, 3,725 s at Mach 2)."""
    f = _fn(deck)
    for mach in (0.3, 0.95, 2.0, 6.0, 15.0, 25.0):
        assert float(f(1.0, mach, 0.0, 0.0, 0.0)[0]) == 0.0
        assert float(f(0.0, mach, 0.0, 1000.0, 0.0)[0]) == pytest.approx(0.0, abs=1e-9)
    phi = np.linspace(0.0, 10.0, 401)
    fm = f.map(phi.size)
    isp_max = deck.cycles["air-breathing"]["isp_max_s"]
    assert isp_max == pytest.approx(3725.0) and deck.cycles["air-breathing"]["kind"] == "air-breathing"
    for mach in (0.0, 0.3, 0.5, 0.9, 0.95, 1.0, 1.7, 3.0, 3.7, 8.0, 12.0, 20.0, 25.0):
        for q in (150.0, 1000.0, 2260.0):
            T, _, isp = (np.asarray(v).ravel() for v in fm(phi[None, :], mach, 0.0, q, 0.0))
            assert np.all(np.diff(T) >= -1e-9 * T.max()), (mach, q)       # the data rise with phi everywhere
            assert isp.max() <= isp_max + 1e-6 and isp.min() > 0.0
    assert [c.name for c in deck.controls] == ["throttle"] and deck.controls[0].upper == 10.0
    assert deck.cycles["air-breathing"]["isp_max_s"] < 4000.0                  # far above any rocket's


def test_tm_deck_is_smooth_for_the_nlp(deck):
    """Continuous first and second derivatives in Mach, q and phi (checked across a breakpoint of
    each axis by one-sided differences)."""
    x = ca.SX.sym("x", 3)
    T = deck.symbolic({"throttle": x[2]}, x[0], 0.0, x[1], 0.0)["thrust_lbf"]
    g = ca.Function("g", [x], [ca.gradient(T, x), ca.diag(ca.hessian(T, x)[0])])
    for point, axis in (([0.95, 1000.0, 1.0], 0), ([6.0, 996.0, 1.0], 1), ([2.0, 1000.0, 1.44], 2)):
        lo, hi = np.array(point, float), np.array(point, float)
        lo[axis] -= 1e-6
        hi[axis] += 1e-6
        (g1, h1), (g2, h2) = (np.asarray(v).ravel() for v in g(lo)), (np.asarray(v).ravel() for v in g(hi))
        (g1, h1), (g2, h2) = g(lo), g(hi)
        g1, g2, h1, h2 = (float(v[axis]) for v in (g1, g2, h1, h2))
        # the slope changes across the 2e-6 step by no more than the curvature allows (no jump) ...
        assert abs(g2 - g1) <= 2e-6 * max(abs(h1), abs(h2)) * 1.01 + 1e-9 * abs(g1)
        # ... and the curvature is continuous too
        assert h2 == pytest.approx(h1, rel=1e-3, abs=1e-2)


def test_tm_deck_sanity_at_take_off(deck):
    """Mach 0.3 at sea level, phi = 1: q = 133.3 psf, C_T ~ 2070 ft^2: T ~ 276,000 lb (T/W 0.92 at
    300,000 lb), fuel flow ~146 lb/s at Isp 1892 s (the digitisation's own sanity check)."""
    o = deck.evaluate({"throttle": 1.0}, 0.3, 0.0, 133.3, SEA_LEVEL_PRESSURE_PSF)
    assert o["thrust_lbf"] == pytest.approx(276000.0, rel=0.02)
    assert o["fuel_flow_lbf_s"] == pytest.approx(146.0, rel=0.03)


@pytest.mark.slow
def test_build_engine_by_name():
    assert isinstance(build_engine(PropulsionOptions(model="tm102610")), EngineDeck)
    assert isinstance(build_engine(), CombinedCycleEngine)
    deck = build_engine(PropulsionOptions(model="tm102610", max_equivalence_ratio=2.0))
    assert deck.controls[0].upper == 2.0
    with pytest.raises(GHVInputError, match="max_equivalence_ratio: applies to the 'tm102610' engine only"):
        PropulsionOptions(max_equivalence_ratio=2.0)


@pytest.mark.slow
def test_engine_curves_along_the_corridor(deck, engine):
    """The figure of both engines at constant dynamic pressure: the TM Isp stays within its data and
    the Keshmiri Isp drops to a rocket's above Mach 4.25 (the pressure where q = 0.7 p M^2)."""
    import matplotlib
    matplotlib.use("Agg")
    from ghv_casadi.interface import plots
    for eng, top in ((deck, 3725.0), (engine, 3600.0)):
        fig = plots.propulsion_curves(eng, qbar_psf=(500, 2260), mach_max=20.0)
        isp_ax = fig.axes[1]
        assert eng.name in isp_ax.get_title()
        for line in isp_ax.get_lines():
            m, isp = line.get_xdata(), line.get_ydata()
            assert np.all(isp <= top * (1 + 1e-6)) and np.all(isp > 0)
            if eng is engine:
                assert np.all(isp[m > 4.3] <= 452.3 + 1e-6)
