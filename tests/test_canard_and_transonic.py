"""The canard (NASA TM-102610 Figs. 6, 10, 25), the transonic drag rise and the TM supersonic elevon set:
the physics each fixes, checked against the data and against the trims that failed without them."""
import dataclasses

import casadi as ca
import numpy as np
import pytest

from ghv_casadi.analysis import trim
from ghv_casadi.core.data import load_json, models_dir
from ghv_casadi.vehicles.ghv.aero import AeroOptions, KeshmiriAero
from ghv_casadi.vehicles.ghv.canard import Canard

D = np.pi / 180


@pytest.fixture(scope="module")
def canard():
    return Canard()


def test_canard_reproduces_the_tm_readings(canard):
    """Every value of Figs. 6, 10, 25 (increments taken from the 0-deg curve, which reads 0 within a
    pixel or two) at the TM's Mach, alpha and deflections: the pitching moment (the canard's use)
    within its reading uncertainty; lift and drag within 3x theirs (7e-5, 8e-5): the rounded corners
    of the interpolation (15 % of each spacing) shift these curved, tiny increments by up to 1.7e-4."""
    doc = load_json(models_dir() / "ghv/aero_tm102610_canard.json")
    unc = doc["uncertainty"]
    for coeff in ("CL", "CD", "Cm"):
        raw = np.asarray(doc[f"{coeff}_dc"])
        for i, m in enumerate(doc["mach"]):
            for j, d in enumerate(doc["canard_deflection_deg"]):
                for k, a in enumerate(doc["alpha_deg"]):
                    want = raw[i, j, k] - raw[i, 2, k]
                    got = float(canard.symbolic(m, a * D, d * D)[coeff])
                    factor = 1.0 if coeff == "Cm" else 3.0
                    assert abs(got - want) <= factor * unc[f"{coeff}_dc"], (coeff, m, d, a, got, want)


def test_canard_pitches_the_nose_up_and_retracts(canard):
    """Trailing edge down gives nose-up moment (+0.0035/deg at Mach 0.3, +0.0050 at 0.9, TM); the
    increments fade over Mach 0.9-1.1 and are exactly zero above."""
    for m, slope in ((0.3, 0.0035), (0.9, 0.0050)):
        cm = float(canard.symbolic(m, 4 * D, 10 * D)["Cm"]) / 10.0
        assert cm == pytest.approx(slope, rel=0.15)
    assert 0.0 < float(canard.symbolic(1.0, 4 * D, 10 * D)["Cm"]) < float(canard.symbolic(0.9, 4 * D, 10 * D)["Cm"])
    for m in (1.1, 1.5, 6.0):
        assert all(float(v) == 0.0 for v in canard.symbolic(m, 4 * D, 10 * D).values())
    assert all(float(v) == 0.0 for v in canard.symbolic(0.5, 4 * D, 0.0).values())


def test_subsonic_and_transonic_trims_that_need_the_canard(flat):
    """Without the canard (fixed at 0) these do not trim; with it they do: Mach 0.6 at 20,000 ft at
    250,000 lb (lift ran out at alpha 12 deg), and lift-off, Mach 0.45 at sea level and 300,000 lb."""
    for mach, alt, weight in ((0.6, 20000.0, None), (0.45, 0.0, 300000.0)):
        spec = trim.level(flat, mach, alt, weight_lbf=weight)
        with_canard = trim.solve_trim(flat, spec, raise_on_failure=False)
        without = trim.solve_trim(flat, dataclasses.replace(spec, fixed={**spec.fixed, "canard": 0.0}),
                                  raise_on_failure=False)
        assert with_canard.success and not without.success, (mach, alt)
        assert with_canard.control("canard") > 2 * D                 # trailing edge down: nose up


@pytest.mark.slow
def test_transonic_trims():
    """With the drag rise, the TM elevons and the canard's fade, the vehicle trims in pitch through
    Mach 1.05-1.1 (no pitch trim existed there with the K05 fits alone); on the TM engine, which has
    the thrust there that the Keshmiri turbojet lacks."""
    from ghv_casadi.vehicles import build
    tm = build("ghv", propulsion={"model": "tm102610"})
    for mach in (1.0, 1.05, 1.1, 1.2):
        r = trim.solve_trim(tm, trim.level(tm, mach, 30000.0), raise_on_failure=False)
        assert r.success, (mach, r.reasons)


@pytest.mark.slow
def test_transonic_drag_rise_has_no_trough():
    """C_D(M) at fixed alpha between Mach 0.9 and 1.25: no interior local minimum, and within the
    values at the two ends (the subsonic set held at its end of validity, the supersonic at its)."""
    aero = KeshmiriAero()
    m = ca.SX.sym("m")
    for alpha in (-1.0, 0.0, 2.0, 4.0, 8.0, 12.0):
        f = ca.Function("cd", [m], [aero.symbolic(m, alpha * D, 0.0, 0.0, 0.0, 0.0)["CD"]]).map(351)
        mach = np.linspace(0.9, 1.25, 351)
        cd = np.asarray(f(mach[None, :])).ravel()
        d = np.diff(cd)
        assert np.all(d >= -1e-12) or np.all(d <= 1e-12), alpha          # monotone: no local minimum
        lo, hi = sorted((cd[0], cd[-1]))
        assert lo - 1e-12 <= cd.min() and cd.max() <= hi + 1e-12
    # the old blend had the trough: below its own Mach 0.9 value near Mach 1.085 at alpha 0
    old = KeshmiriAero(AeroOptions(transonic_drag="blend"))
    assert old(1.085, 0.0)["CD"] < old(0.98, 0.0)["CD"] - 0.01


@pytest.mark.slow
def test_te_up_elevon_reduces_lift_at_every_supersonic_mach():
    """TM Figs. 8-9: trailing-edge-up elevon lowers the lift (odd in deflection), per elevon at alpha 4
    deg Mach 1.5 -0.040 / +0.054, Mach 2.5 -0.0136 / +0.0136; the K05 supersonic fit adds lift."""
    aero = KeshmiriAero()
    k05 = KeshmiriAero(AeroOptions(supersonic_elevons="k05"))
    for mach in np.linspace(1.25, 4.0, 12):
        for alpha in (0.0, 4.0, 8.0, 12.0):
            base = aero(mach, alpha * D)["CL"]
            for d in (5.0, 10.0, 20.0):
                assert aero(mach, alpha * D, 0.0, d * D, d * D)["CL"] < base, (mach, alpha, d)
                assert aero(mach, alpha * D, 0.0, -d * D, -d * D)["CL"] > base, (mach, alpha, d)
    assert k05(2.0, 4 * D, 0.0, 20 * D, 20 * D)["CL"] > k05(2.0, 4 * D)["CL"] + 0.05     # the published fit
    # the supersonic set at the TM panels reproduces the TM increments (both elevons), to within the
    # rounding of the Mach corner at 2.5, where C_L,delta drops fourfold from Mach 1.5 (~6e-4)
    inc = aero.tm_elevons["supersonic"]
    assert float(inc.increment("CL", 2.5, 4.0, 20.0)) == pytest.approx(-0.0136, abs=7e-4)
    assert float(inc.increment("CL", 1.5, 4.0, -20.0)) == pytest.approx(0.0539, abs=1.5e-3)
    assert float(inc.increment("Cm", 2.5, 4.0, 20.0)) == pytest.approx(0.0094, abs=7e-4)
