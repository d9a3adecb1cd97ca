"""Trim as one NLP: modes, physics of the trimmed state, failures that say why, warm starts, sweeps."""
import numpy as np
import pytest

from ghv_casadi import wang_stengel_model
from ghv_casadi.analysis import trim
from ghv_casadi.analysis.sweep import corridor_altitude_ft, dynamic_pressure_psf, sweep
from ghv_casadi.errors import GHVInputError
from ghv_casadi.interface import plots
from ghv_casadi.interface.export import sweep_csv, trim_dict, write_sweep
from ghv_casadi.interface.report import trim_report
from ghv_casadi.vehicles.ghv import build
from ghv_casadi.vehicles.ghv.aero import AeroOptions

D = np.pi / 180
G0 = 32.174


@pytest.fixture(scope="module")
def level5(flat):
    return trim.solve_trim(flat, trim.level(flat, 5.0, 65000.0))


def test_level_trim_is_an_equilibrium(flat, level5):
    r = level5
    assert r.success and r.max_residual < 1e-9
    for name in ("u", "v", "w", "p", "q", "r"):
        assert abs(r.xdot[flat.states.index(name)]) < 1e-8 * flat.states[name].scale
    assert r.output("mach") == pytest.approx(5.0, abs=1e-9)
    assert abs(r.output("gamma")) < 1e-12 and r.output("beta") == 0.0 and r.output("phi") == 0.0
    # force balance along the flight path: thrust balances drag (thrust along body x at alpha)
    a = r.output("alpha")
    assert r.output("thrust") * np.cos(a) == pytest.approx(r.output("drag"), rel=1e-8)
    assert r.output("lift") + r.output("thrust") * np.sin(a) == pytest.approx(250000.0, rel=1e-8)
    # symmetric controls, nothing asked of the rudder
    assert r.control("right_elevon") == r.control("left_elevon") and r.control("rudder") == 0.0
    assert 0 < r.control("throttle") < 1 and 0 < a < 12 * D


def test_climb_trim(flat):
    r = trim.solve_trim(flat, trim.climb(flat, 5.0, 65000.0, 3 * D))
    assert r.output("gamma") == pytest.approx(3 * D, abs=1e-10)
    assert r.output("theta") == pytest.approx(r.output("alpha") + 3 * D, abs=1e-10)
    a, T = r.output("alpha"), r.output("thrust")
    assert T * np.cos(a) - r.output("drag") == pytest.approx(250000.0 * np.sin(3 * D), rel=1e-6)


def test_coordinated_turn(flat):
    r = trim.solve_trim(flat, trim.turn(flat, 5.0, 65000.0, bank_rad=30 * D))
    V = r.output("airspeed")
    assert r.output("phi") == pytest.approx(30 * D, abs=1e-9)
    assert r.output("psi_dot") == pytest.approx(G0 * np.tan(30 * D) / V, rel=2e-3)   # g tan(phi) / V
    assert r.output("load_factor") == pytest.approx(1 / np.cos(30 * D), rel=2e-3)
    assert abs(r.output("beta")) < 1e-9
    r2 = trim.solve_trim(flat, trim.turn(flat, 5.0, 65000.0, turn_rate_rad_s=0.3 * D))
    assert r2.output("psi_dot") == pytest.approx(0.3 * D, abs=1e-10)


def test_pullup(flat):
    r = trim.solve_trim(flat, trim.pullup(flat, 5.0, 65000.0, 2.0))
    V, a, W = r.output("airspeed"), r.output("alpha"), r.state("weight")
    assert r.output("load_factor") == pytest.approx(2.0, abs=1e-9)
    # centripetal balance at the bottom of the pull-up: m V q = L + T sin(alpha) - W
    m = r.output("mass")
    assert m * V * r.state("q") == pytest.approx(r.output("lift") + r.output("thrust") * np.sin(a) - W, rel=1e-6)
    assert r.state("q") == pytest.approx(G0 * (2.0 - 1.0) / V, rel=0.01)   # ~ g (n - 1) / V


def test_objective_picks_among_redundant_controls(flat):
    """Differential elevons and rudder are redundant in a turn: 'min_deflection' picks the least
    deflection, 'min_fuel' the least fuel flow; each is no worse than the other on its own measure."""
    spec = trim.turn(flat, 5.0, 65000.0, bank_rad=20 * D)
    r = trim.solve_trim(flat, spec)
    fuel = trim.solve_trim(flat, trim.turn(flat, 5.0, 65000.0, bank_rad=20 * D, objective="min_fuel"))
    assert r.success and fuel.success

    def deflection(res):
        return sum(res.control(n) ** 2 for n in ("right_elevon", "left_elevon", "rudder"))

    assert deflection(r) <= deflection(fuel) + 1e-9
    assert fuel.output("fuel_flow") <= r.output("fuel_flow") + 1e-6


def test_custom_spec_like_operspec(flat, level5):
    """Fix alpha instead of Mach: the trim finds the speed (custom spec)."""
    s = trim.level(flat, 5.0, 65000.0)
    outputs = {k: v for k, v in s.outputs.items() if k != "mach"}
    custom = trim.TrimSpec("custom", fixed=s.fixed, bounds={"alpha": (level5.output("alpha"),) * 2},
                           derivatives=s.derivatives, outputs=outputs, guess=s.guess, links=s.links)
    r = trim.solve_trim(flat, custom)
    assert r.output("mach") == pytest.approx(5.0, rel=1e-6)


def test_failure_names_the_cause(flat):
    with pytest.raises(trim.TrimError) as info:
        trim.solve_trim(flat, trim.level(flat, 10.0, 50000.0))
    res = info.value.result
    assert not res.success and res.status == "failed"
    assert any(r.startswith("thrust:") for r in res.reasons)
    assert any(r.startswith("corridor:") for r in res.reasons)
    assert "throttle at upper bound" in res.active_bounds
    assert "why: thrust" in trim_report(res)


@pytest.mark.slow
def test_residuals_kept_cannot_trim_at_high_mach():
    """A property of the [K05] fits: with the residuals kept, trim needs more than 20 deg of elevon near Mach 20+."""
    keep = build("flat", aero_options=AeroOptions(control_residuals="keep"))
    res = trim.solve_trim(keep, trim.level(keep, 22.0, 125000.0), raise_on_failure=False)
    assert not res.success and any(r.startswith("surface:") for r in res.reasons)
    ok = trim.solve_trim(build("flat"), trim.level(build("flat"), 22.0, 125000.0))
    assert ok.success


def test_warm_start_reuses_the_solution(flat, level5):
    spec = trim.level(flat, 5.2, 66000.0)
    cold = trim.solve_trim(flat, spec)
    warm = trim.solve_trim(flat, spec, warm=level5)
    assert warm.iterations <= cold.iterations
    np.testing.assert_allclose(warm.x, cold.x, rtol=1e-7, atol=1e-9)


def test_wang_stengel_trim_matches_published():
    """Wang & Stengel (2000) through [WAL]: alpha 0.0315 rad, throttle 0.183, elevator -0.0066 rad; an
    independent re-solve of the same equations: 0.03123, 0.1762, -0.00695."""
    ws = wang_stengel_model()
    r = trim.solve_trim(ws, trim.level(ws, 15.0, 110000.0))
    assert r.state("alpha") == pytest.approx(0.03123, abs=2e-5)
    assert r.control("throttle") == pytest.approx(0.1762, abs=2e-4)
    assert r.control("elevator") == pytest.approx(-0.00695, abs=2e-5)
    assert r.state("velocity") == pytest.approx(15060.0, rel=1e-4)


def test_bad_specs(flat):
    with pytest.raises(GHVInputError, match="mode"):
        trim.make_spec(flat, "loop", 5.0, 65000.0)
    with pytest.raises(GHVInputError, match="turn: give exactly one"):
        trim.make_spec(flat, "turn", 5.0, 65000.0)
    with pytest.raises(GHVInputError, match="not a state or control"):
        trim.solve_trim(flat, trim.TrimSpec(fixed={"flaps": 1.0}))
    with pytest.raises(GHVInputError, match=r"weight = 1e\+06 lbf is outside its valid range \[140000, 300000\]"):
        trim.solve_trim(flat, trim.level(flat, 5.0, 65000.0, weight_lbf=1e6))


def test_result_dict_has_the_cli_keys(level5):
    d = trim_dict(level5)
    for key in ("status", "mach", "altitude_ft", "velocity_ft_s", "dynamic_pressure_psf", "alpha_deg", "theta_deg",
                "throttle", "right_elevon_deg", "left_elevon_deg", "rudder_deg", "lift_lbf", "drag_lbf", "thrust_lbf",
                "weight_lbf", "max_residual", "solve_wall_s"):
        assert key in d and d[key] is not None, key
    # the edge is the summary in library units converted once: deg = rad x 180/pi, names with units
    s = level5.summary()
    assert d["alpha_deg"] == pytest.approx(np.degrees(s.value("alpha")), rel=1e-15)
    assert d["right_elevon_deg"] == pytest.approx(np.degrees(level5.control("right_elevon")), rel=1e-15)
    assert d["dynamic_pressure_psf"] == s.value("dynamic_pressure") and d["throttle"] == level5.control("throttle")
    assert d["options"]["control_residuals"] == "remove"


def test_corridor_altitude(flat):
    h = corridor_altitude_ft(flat, 8.0, 2000.0)
    assert dynamic_pressure_psf(flat, 8.0, h) == pytest.approx(2000.0, rel=1e-6)


def test_sweep_along_the_corridor(flat):
    res = sweep(flat, np.linspace(4, 12, 9), qbars_psf=[1500.0, 2260.0])
    assert res.trimmed == 18
    qs = [r["dynamic_pressure_psf"] for r in res.rows]
    assert set(np.round(qs, 6)) == {1500.0, 2260.0}
    alphas = [r["alpha_deg"] for r in res.rows if r["dynamic_pressure_psf"] == 1500.0]
    assert all(0 < a < 12 for a in alphas)
    text = sweep_csv(res)
    assert text.splitlines()[0].startswith("mach,altitude_ft,dynamic_pressure_psf,status")


@pytest.mark.slow
def test_sweep_grid_reports_why(flat, tmp_path):
    res = sweep(flat, [2.0, 6.0, 10.0], altitudes_ft=[40000.0, 90000.0])
    bad = [r for r in res.rows if r["status"] != "trimmed"]
    assert bad and all(r["reason"] for r in bad)
    plots.save(plots.sweep_feasibility(res), tmp_path / "map.png")
    write_sweep(res, tmp_path / "sweep.json")
    assert (tmp_path / "map.png").stat().st_size > 1000 and (tmp_path / "sweep.json").exists()


def test_spherical_earth_trim_includes_centrifugal_relief(spherical, flat):
    """Eastward level flight at the equator: the body pitches down at Omega + V/r to follow the curvature,
    and lift balances gravity less the centripetal acceleration of the inertial speed V + Omega r."""
    r15 = trim.solve_trim(spherical, trim.level(spherical, 15.0, 110000.0))
    info = spherical.info
    R, mu, W = info["radius_ft"] + 110000.0, info["mu_ft3_s2"], info["rotation_rad_s"]
    V, a, m = r15.output("airspeed"), r15.output("alpha"), r15.output("mass")
    assert r15.state("q") == pytest.approx(-(W + V / R), rel=1e-9)
    assert r15.output("psi") == pytest.approx(np.pi / 2) and abs(r15.output("gamma")) < 1e-12
    lift = r15.output("lift") * np.cos(0.0) + r15.output("thrust") * np.sin(a)
    # lift + drag components normal to the flight path: at gamma = 0 the normal is vertical
    assert lift == pytest.approx(m * (mu / R ** 2 - (V + W * R) ** 2 / R), rel=1e-6)
    flat15 = trim.solve_trim(flat, trim.level(flat, 15.0, 110000.0))
    assert r15.output("alpha") < flat15.output("alpha") - 0.5 * D     # a third of the weight is relieved
    # at low speed the two Earths agree closely
    s2, f2 = (trim.solve_trim(m_, trim.level(m_, 0.8, 30000.0)) for m_ in (spherical, flat))
    # (eastward at the equator the Coriolis 2 Omega V / g and Omega^2 r / g relieve ~0.7 % of the lift, and
    # gravity is 0.3 % weaker at 30,000 ft: the spherical trim needs slightly less alpha)
    assert 0.0 < f2.output("alpha") - s2.output("alpha") < 0.1 * D
    # at Mach 0.45, 20,000 ft lift runs out at the 12 deg limit of the data: the diagnosis says so
    low = trim.solve_trim(flat, trim.level(flat, 0.45, 20000.0), raise_on_failure=False)
    assert not low.success and any(r.startswith("alpha:") for r in low.reasons)
    with pytest.raises(GHVInputError, match="is not one of level, climb"):
        trim.make_spec(spherical, "pullup", 5.0, 65000.0, load_factor=2.0)


def test_wang_stengel_result_reports_its_weight():
    ws = wang_stengel_model()
    d = trim_dict(trim.solve_trim(ws, trim.level(ws, 15.0, 110000.0)))
    assert d["weight_lbf"] == pytest.approx(9375.0 * 32.1741)
    r, V = 20903500.0 + 110000.0, d["velocity_ft_s"]
    # the gamma equation at gamma = 0: L + T sin(alpha) = m (mu / r^2 - V^2 / r), gravity less the centrifugal relief
    assert d["lift_lbf"] + d["thrust_lbf"] * np.sin(np.radians(d["alpha_deg"])) == pytest.approx(
        9375.0 * (1.39e16 / r ** 2 - V ** 2 / r), rel=1e-6)
