"""The model is physics wherever the optimiser can go: no negative drag, no Isp above the first law.

The optimiser goes wherever the bounds allow, so these are property tests over the whole box the
problems may visit (Mach 0.3-24.2, alpha -1..12 deg, both elevons and the rudder +-20 deg, the
canard +-10 deg; the engines over Mach 0-25, q 0-5,000 psf and phi 0-10), not spot checks.
References: NASA TM-102610 (Shaughnessy et al., 1990) Figs. 3 and 8-9 (elevon increments) and 35
(Isp); the first law for an air-breather (jet kinetic energy <= captured air's + heat of the fuel
that can burn; hydrogen LHV 119.96 MJ/kg, f_st = 0.02916).
"""
import itertools
import json

import casadi as ca
import numpy as np
import pytest

from ghv_casadi.core.data import models_dir
from ghv_casadi.vehicles.ghv import GHVComponents
from ghv_casadi.vehicles.ghv.aero import AeroOptions, KeshmiriAero
from ghv_casadi.vehicles.ghv.engine_deck import first_law_flags
from ghv_casadi.vehicles.ghv.propulsion import (
    BTU_PER_LBM_FT2_S2,
    G0_FT_S2,
    HYDROGEN_LHV_BTU_PER_LBM,
    HYDROGEN_STOICHIOMETRIC_FAR,
    PropulsionOptions,
    air_breathing_isp_limit,
    build_engine,
)

D = np.pi / 180


def _total_drag_function(comp):
    """(mach, alpha, right, left, rudder, canard) [rad] -> (total C_D with the canard, floored as the
    model flies it; the undeflected C_D at alpha = 0)."""
    m, a, d1, d2, dr, dc = (ca.SX.sym(n) for n in ("m", "a", "d1", "d2", "dr", "dc"))
    coef = comp.aero.symbolic(m, a, 0.0, d1, d2, dr)
    cd = comp.aero.floor_drag(m, coef["CD"] + comp.canard.symbolic(m, a, dc)["CD"])
    cd0 = comp.aero.symbolic(m, 0.0, 0.0, 0.0, 0.0, 0.0)["CD"]
    return ca.Function("cd", [m, a, d1, d2, dr, dc], [cd, cd0])


@pytest.mark.slow
def test_total_drag_positive_and_above_zero_alpha_drag_over_the_whole_box():
    """Total C_D > 0 and >= the basic C_D at alpha = 0, over a dense grid of every Mach, alpha and
    surface combination (before: -0.0068 at Mach 0.9, alpha 12 deg, both elevons +20 deg, canard
    -10 deg; 26,000 points below the zero-alpha drag)."""
    comp = GHVComponents()
    f = _total_drag_function(comp)
    machs = np.r_[np.arange(0.3, 1.3, 0.025), np.arange(1.3, 4.6, 0.15), np.arange(5.0, 24.21, 1.0), 24.2]
    alphas = np.r_[np.arange(-1.0, 12.01, 1.0), 0.5, 11.5]
    defl, canard = (-20.0, -10.0, 0.0, 10.0, 20.0), (-10.0, 0.0, 10.0)
    grid = np.array(list(itertools.product(machs, alphas, defl, defl, (-20.0, 0.0, 20.0), canard))).T
    cd, cd0 = (np.asarray(v).ravel() for v in f.map(grid.shape[1])(grid[0], *(grid[1:] * D)))
    assert grid.shape[1] > 100_000
    assert cd.min() > 0.003, grid[:, np.argmin(cd)]
    assert np.all(cd >= cd0 - 1e-12), grid[:, np.argmin(cd - cd0)]


@pytest.mark.slow
def test_drag_floor_is_off_the_data_where_they_are_physical():
    """The floor changes nothing where the drag is above the zero-alpha drag by more than its rounded
    corner: the undeflected vehicle at alpha 2-12 deg and Mach 0.5-12 flies the data (exactly, or
    within the corner's 3e-5)."""
    comp = GHVComponents()
    f = _total_drag_function(comp)
    from ghv_casadi.vehicles.ghv.aero import DRAG_FLOOR_ZONE
    for mach in (0.5, 0.8, 1.5, 3.0, 6.0, 12.0):
        for alpha in (2.0, 6.0, 12.0):
            cd, cd0 = (float(v) for v in f(mach, alpha * D, 0, 0, 0, 0))
            raw = comp.aero(mach, alpha * D)["CD"]
            if raw >= cd0 + DRAG_FLOOR_ZONE:
                assert cd == raw, (mach, alpha)
            else:               # the subsonic basic C_D is flat to 3e-6 over alpha 0-2 deg at Mach 0.5
                assert raw <= cd <= raw + 0.16 * DRAG_FLOOR_ZONE, (mach, alpha)


@pytest.mark.slow
def test_hypersonic_basic_drag_is_even_in_alpha():
    """TM-102610's hypersonic drag is even about alpha = 0; the fit was not (Mach 8: 0.0006 at -1 deg
    against 0.0056 at +1 deg).  With the default the basic C_D at -1 deg equals that at +1 deg."""
    aero, fit = KeshmiriAero(), KeshmiriAero(AeroOptions(hypersonic_drag="fit"))
    for mach in (4.5, 6.0, 8.0, 12.0, 20.0, 24.0):
        assert aero(mach, -1 * D)["CD"] == pytest.approx(aero(mach, 1 * D)["CD"], rel=1e-12)
        assert aero(mach, -0.7 * D)["CD"] == pytest.approx(aero(mach, 0.7 * D)["CD"], rel=1e-12)
        assert aero(mach, 2 * D)["CD"] == fit(mach, 2 * D)["CD"]          # exact outside the rounded corner
    assert fit(8.0, -1 * D)["CD"] < 0.2 * fit(8.0, 1 * D)["CD"]             # the published fit's unevenness


@pytest.mark.slow
def test_subsonic_elevon_increments_are_the_tm_data():
    """Both elevons at the TM panels Mach 0.3, 0.7, 0.9 reproduce TM-102610 Figs. 3, 8, 22 (the
    right-elevon readings, both surfaces together; the table is the mean of the right and left
    figures, within their reading uncertainty ~0.0012 in C_L, 0.0005 in C_D)."""
    doc = json.loads((models_dir() / "ghv" / "aero_tm102610_elevons.json").read_text())
    aero = KeshmiriAero()
    for coeff, key, tol in (("CL", "CL_delta_a", 2.5e-3), ("CD", "CD_delta_a", 1e-3), ("Cm", "Cm_delta_a", 1.2e-3)):
        fig = doc[key]
        for i_m, mach in enumerate((0.3, 0.7)):          # below the blend window: the subsonic set alone
            for i_d, d in enumerate(fig["deflection_deg"]):
                for i_a, a in enumerate(fig["alpha_deg"]):
                    v = fig["values"][fig["mach"].index(mach)][i_d][i_a]
                    v0 = fig["values"][fig["mach"].index(mach)][fig["deflection_deg"].index(0)][i_a]
                    if v is None or a in (-1, 12) and d == 0:
                        continue
                    got = aero(mach, a * D, 0.0, d * D, d * D)[coeff] - aero(mach, a * D)[coeff]
                    assert got == pytest.approx(2 * (v - v0), abs=2 * tol), (coeff, mach, d, a)
    # the K05 subsonic drag fit, against which the TM was chosen: the wrong sign at Mach 0.3
    k05 = KeshmiriAero(AeroOptions(subsonic_elevons="k05"))
    tm_inc = aero(0.3, 6 * D, 0.0, 20 * D, 20 * D)["CD"] - aero(0.3, 6 * D)["CD"]
    k05_inc = k05(0.3, 6 * D, 0.0, 20 * D, 20 * D)["CD"] - k05(0.3, 6 * D)["CD"]
    assert np.sign(tm_inc) != np.sign(k05_inc)


@pytest.mark.slow
def test_transonic_drag_at_fixed_lift_has_no_trough():
    """At a fixed C_L the drag through Mach 0.9-1.25 stays at or above its Mach 0.9 value (within
    0.5 %); with the regime blend of C_L it fell 12 % below it at Mach 1.03-1.05."""
    from scipy.optimize import brentq
    for option, trough in (("hold", False), ("blend", True)):
        f = KeshmiriAero(AeroOptions(transonic_lift=option)).function
        worst = 1.0
        for cl in (0.05, 0.1, 0.2):
            cds = []
            for mach in np.linspace(0.9, 1.25, 15):
                alpha = brentq(lambda a, m=mach, c=cl: float(f(m, a * D, 0, 0, 0, 0, 0, 0, 0)[0]) - c, -1, 12)
                cds.append(float(f(mach, alpha * D, 0, 0, 0, 0, 0, 0, 0)[1]))
            worst = min(worst, min(cds) / cds[0])
        assert (worst < 0.9) if trough else (worst > 0.995), (option, worst)


# ----------------------------------------------------------------------------- engines


def _energy_ratio(isp_s, speed_ft_s, phi):
    """Jet kinetic energy over (captured air's + heat of the fuel that can burn), per unit air mass,
    for an engine at this Isp (momentum thrust only): 1 at the first-law bound."""
    f = phi * HYDROGEN_STOICHIOMETRIC_FAR
    lhv = HYDROGEN_LHV_BTU_PER_LBM * BTU_PER_LBM_FT2_S2
    thrust_per_air = isp_s * G0_FT_S2 * f
    v_jet = (thrust_per_air + speed_ft_s) / (1 + f)
    return 0.5 * (1 + f) * v_jet ** 2 / (0.5 * speed_ft_s ** 2 + min(phi, 1.0) * HYDROGEN_STOICHIOMETRIC_FAR * lhv)


def test_first_law_bound_is_an_energy_balance():
    """At the bound, the jet's kinetic energy equals the captured air's plus the heat of the burnt
    fuel (an independent computation from the thrust per unit air); Mach 6, phi 2 and 3 near the
    figures of the issue that found them (2,617 s and 1,797 s at a warmer speed of sound)."""
    for speed in (500.0, 3000.0, 5808.0, 12000.0, 24000.0):
        for phi in (0.2, 0.5, 0.9, 1.1, 1.5, 2.0, 3.0, 5.0, 10.0):
            assert _energy_ratio(float(air_breathing_isp_limit(speed, phi)), speed, phi) == pytest.approx(1.0, abs=1e-9)
        # within 0.05 of stoichiometric the heat's min(phi, 1) is rounded, below the bound
        assert 0.99 < _energy_ratio(float(air_breathing_isp_limit(speed, 1.0)), speed, 1.0) <= 1.0
    assert float(air_breathing_isp_limit(6 * 968.08, 2.0)) == pytest.approx(2617, rel=0.01)
    assert float(air_breathing_isp_limit(6 * 968.08, 3.0)) == pytest.approx(1797, rel=0.01)
    # the efficiency knock-down: eta0 = Isp g0 V / LHV <= 0.5
    v = 20 * 1000.0
    lim = float(air_breathing_isp_limit(v, 1.0, max_overall_efficiency=0.5))
    assert lim * G0_FT_S2 * v / (HYDROGEN_LHV_BTU_PER_LBM * BTU_PER_LBM_FT2_S2) <= 0.5 + 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("model", ["tm102610", "keshmiri"])
def test_isp_within_the_first_law_over_the_deck_and_at_random_points(model):
    """Isp <= the bound at the TM deck's every breakpoint and at 4,000 random (Mach, q, phi,
    altitude) points; never above the rocket limit; equal to the data well below the bound."""
    engine = build_engine(PropulsionOptions(model=model))
    u, m, h, q, p = (ca.SX.sym(n) for n in ("u", "m", "h", "q", "p"))
    from ghv_casadi.physics.atmosphere import US76
    atm = US76(smooth=True).symbolic(h)
    out = engine.symbolic({c.name: u for c in engine.controls}, m, h, q, atm["pressure"], m * atm["speed_of_sound"])
    f = ca.Function("e", [u, m, h, q], [out["isp_s"], out["isp_limit_s"], out["thrust_lbf"], out["fuel_flow_lbf_s"]])
    rng = np.random.default_rng(20)
    n = 4000
    phi_hi = 10.0 if model == "tm102610" else 1.0
    pts = [rng.uniform(0, phi_hi, n), rng.uniform(0.0, 25.0, n), rng.uniform(0, 150000, n), rng.uniform(0, 5000, n)]
    if model == "tm102610":
        deck = engine.data
        grid = [(mach, phi) for e in deck["breakpoints_read_isp"] for mach in [e["mach"]] for phi in e["phi_read"]
                if 0 < phi <= 10]
        pts = [np.r_[pts[0], [g[1] for g in grid]], np.r_[pts[1], [g[0] for g in grid]],
               np.r_[pts[2], np.full(len(grid), 60000.0)], np.r_[pts[3], np.full(len(grid), 1000.0)]]
    isp, limit, thrust, flow = (np.asarray(v).ravel() for v in f.map(len(pts[0]))(*pts))
    assert np.all(isp <= limit + 1e-9)
    assert np.all(flow >= 0) and np.all(thrust >= 0)
    # where thrust flows, the energy check of each point against the air-breathing bound (phi known)
    if model == "tm102610":
        speed = pts[1] * np.asarray(ca.Function("a", [h], [atm["speed_of_sound"]]).map(len(pts[0]))(pts[2])).ravel()
        ok = pts[0] > 0.05
        ratios = [_energy_ratio(i, v, ph) for i, v, ph in zip(isp[ok], speed[ok], pts[0][ok])]
        assert max(ratios) <= 1.0 + 1e-9
        # phi 1 at Mach 6 is far below the bound: the deck as read
        assert float(f(1.0, 6.0, 80000, 1500)[0]) == pytest.approx(float(engine.isp(6.0, 1500, 1.0)), rel=1e-12)


def test_data_file_flags_the_points_above_the_first_law():
    """The deck's file lists every Isp point above the bound, with the reason (Mach 6, phi 3 and 5)."""
    engine = build_engine(PropulsionOptions(model="tm102610"))
    doc = json.loads((models_dir() / "ghv" / "engine_tm102610.json").read_text())
    assert doc["first_law_flags"] == json.loads(json.dumps(first_law_flags(engine)))
    assert {(f["mach"], f["phi"]) for f in doc["first_law_flags"]} == {(6.0, 3.0), (6.0, 5.0)}
    assert all("first-law bound" in f["reason"] for f in doc["first_law_flags"])


@pytest.mark.slow
def test_wind_tunnel_calibration_brings_the_trimmed_lift_to_drag_to_2_7():
    """With ``calibration = 'wind_tunnel'`` the pitch-trimmed (L/D)max of the hypersonic vehicle is at
    most 2.7 (K05: the wind tunnel's (L/D)max < 2.7) at its calibration Machs and between them; the
    fits alone reach 4.65 at Mach 6.  The factor is 1 where the fits are already below 2.7."""
    import importlib.util
    from pathlib import Path

    from ghv_casadi.vehicles import build as build_vehicle
    tool = Path(__file__).parents[1] / "tools" / "trimmed_lift_to_drag.py"
    spec = importlib.util.spec_from_file_location("tld", tool)
    tld = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tld)
    fits, calibrated = build_vehicle("ghv_point_mass"), build_vehicle("ghv_point_mass", calibration="wind_tunnel")
    assert tld.trimmed_ld_max(fits, 6.0)[0] > 4.5
    doc = json.loads((models_dir() / "ghv" / "aero_calibration_wind_tunnel.json").read_text())
    for mach, ld_fit, k in zip(doc["mach"], doc["trimmed_lift_to_drag_max"], doc["drag_factor"]):
        assert k == pytest.approx(max(1.0, ld_fit / 2.7), abs=1e-4)
    for mach in (5.25, 6.5, 7.5, 10.5, 14.0, 21.0):
        ld = tld.trimmed_ld_max(calibrated, mach)[0]
        assert ld <= 2.7 * 1.02, (mach, ld)
