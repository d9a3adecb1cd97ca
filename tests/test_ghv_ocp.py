"""The GHV trajectory problems of ocp/ (ascent in the corridor, pitch-trimmed reentry), the problem-file
keys they use, and the two findings that shape them (no transonic trim, no turbojet acceleration)."""
from pathlib import Path

import numpy as np
import pytest

from ghv_casadi.analysis.performance import excess_power_map, excess_thrust
from ghv_casadi.core.data import ocp_dir
from ghv_casadi.interface import problem_file
from ghv_casadi.optimal_control.driver import relaxed_problem, run
from ghv_casadi.physics.earth import SphericalEarth
from ghv_casadi.units import DEG
from ghv_casadi.vehicles import ghv
from ghv_casadi.vehicles.ghv.propulsion import CombinedCycleEngine, PropulsionOptions

TOL = 1e-6
pytestmark = pytest.mark.slow          # each problem solves in seconds; the module takes about a minute

#: Regression values: this project's own results, pinned so that a change is seen (not literature
#: values: no published optimum exists for these problems).  docs/trajectories.md reports them.
# the shipped optima (December 2026, with the admissible aero and engines, the heating, load-factor and
# control-margin limits of models/ghv/limits.json; docs/admissibility.md gives the figures before)
REGRESSION = {"ascent_fuel_lbf": 144742.0, "ascent_time_s": 353.5, "ascent_tm_fuel_lbf": 47509.0,
              "ascent_tm_time_s": 291.3, "ascent_full_fuel_lbf": 58657.0, "reentry_longitude_deg": 22.32,
              "reentry_time_s": 1160.5, "crossrange_latitude_deg": 12.19}


def _outputs(ps):
    """Outputs (by name), states and controls at every collocation point."""
    x, u, y = ps.at(ps.t)
    return {name: y[i] for i, name in enumerate(ps.model.outputs.names)}, x, u


def _assert_admissible(solution):
    """The optimum passes its admissibility audit (ghv_casadi.analysis.audit): no negative drag, no
    Isp above the first law, inside the aero data's box, the surfaces inside their margins, the
    vehicle's and the problem's limits at the nodes and between them, the weight never rising."""
    audit = solution.audit()
    assert audit.passed, [(c.name, c.worst, c.bound, c.where) for c in audit.failed]
    return audit


def _check_trimmed_path(ps, lower=(), upper=()):
    """At every collocation point of ``ps``: pitch trimmed (|Cm_cg| < 1e-7) with the elevons within
    +-20 deg, and each output of ``lower`` / ``upper`` (``{name: bound}``) within its bound.
    Returns (outputs by name, states, controls)."""
    y, x, u = _outputs(ps)
    assert np.abs(y["Cm_cg"]).max() < 1e-7                                          # pitch trimmed
    assert np.abs(u[ps.model.controls.index("elevon")]).max() <= 20 * DEG + 1e-9     # with the elevons in limits
    for name, lo in dict(lower).items():
        assert np.all(y[name] >= lo * (1 - TOL)), name
    for name, hi in dict(upper).items():
        assert np.all(y[name] <= hi * (1 + TOL)), name
    return y, x, u


REENTRY_LIMITS = {"dynamic_pressure": 2260, "heating_rate": 120, "load_factor": 3}


@pytest.fixture(scope="module")
def ascent():
    return run(problem_file.load(ocp_dir() / "ascent.toml"))


@pytest.fixture(scope="module")
def ascent_tm():
    return run(problem_file.load(ocp_dir() / "ascent.toml", options={"propulsion": {"model": "tm102610"}}))


@pytest.fixture(scope="module")
def ascent_full():
    return run(problem_file.load(ocp_dir() / "ascent_full.toml"))


def _check_budget(solution, rocket_phases=()):
    """The independent checks of a fuel figure (ghv_casadi.analysis.budget): per phase, the effective
    Isp (impulse / propellant) is no higher than the highest the engine shows on the path, that Isp is
    within the engine's physical class (at most the air-breathers' highest, the TM data's 3,725 s; in a
    rocket phase <= 480 s wherever the rocket alone burns, beyond the ramjet-to-rocket window, with
    most of the propellant oxidiser), the ideal velocity gain obeys the rocket equation for that Isp,
    and the vehicle's energy gain is below the heat of the hydrogen burned (first law: efficiency < 1)."""
    from ghv_casadi.analysis.budget import trajectory_budget
    from ghv_casadi.vehicles.ghv.propulsion import HYDROGEN_LHV_BTU_PER_LBM, ROCKET_ISP_LIMIT_S
    engine = solution.phases[0].model.vehicle.engine
    limit = max(c["isp_max_s"] for c in engine.cycles.values())
    budget = trajectory_budget(solution, HYDROGEN_LHV_BTU_PER_LBM)
    for b in budget[:-1]:
        assert b.propellant_lbf > 0 and b.fuel_lbf > 0
        assert b.effective_isp_s <= b.max_isp_s * (1 + 1e-3), b
        assert b.max_isp_s <= limit * (1 + 1e-6), b
        if b.phase in rocket_phases:
            ps = next(p for p in solution.phases if p.phase.name == b.phase)
            y, _, _ = _outputs(ps)
            alone = y["mach"] >= engine.windows["ramjet_to_rocket"][1]
            assert alone.any() and np.max(y["isp"][alone]) <= ROCKET_ISP_LIMIT_S, b
            assert b.oxidiser_lbf > 0.8 * b.propellant_lbf, b
        assert b.ideal_delta_v_ft_s <= b.rocket_equation_delta_v_ft_s * (1 + 1e-3), b
        assert 0 < b.efficiency < 1.0, b
    total = budget[-1]
    assert total.propellant_lbf == pytest.approx(sum(b.propellant_lbf for b in budget[:-1]))
    assert 0 < total.efficiency < 1.0
    return budget


@pytest.fixture(scope="module")
def reentry():
    return run(problem_file.load(ocp_dir() / "reentry.toml"))


def test_ascent_meets_every_constraint(ascent):
    s = ascent.solution
    assert s.converged and ascent.rounds[-1].max_error <= 1e-3
    _assert_admissible(s)
    m = s.phases[0].model
    for ps in s.phases:
        y, x, u = _check_trimmed_path(ps, lower={"dynamic_pressure": 500}, upper={"dynamic_pressure": 2260})
        assert np.all(np.diff(x[m.states.index("weight")]) <= 1e-6)               # fuel only burns
    last, _, _ = _outputs(s.phases[-1])
    fs = s.final_state()
    assert last["mach"][-1] >= 12 - TOL and fs["altitude"] >= 100000 - 1e-3 and abs(fs["gamma"]) < 1e-9
    fuel = 290000 - fs["weight"]
    assert 0 < fuel <= 160000
    # the ramjet -> rocket switch: the phase boundary at Mach 4, the centre of the engine's blend window
    first, _, _ = _outputs(s.phases[0])
    assert first["mach"][-1] == pytest.approx(4.0, abs=1e-6)
    assert fuel == pytest.approx(REGRESSION["ascent_fuel_lbf"], rel=2e-3)              # regression
    assert s.final_time_s == pytest.approx(REGRESSION["ascent_time_s"], abs=1.0)       # regression


def test_ascent_budget_on_both_engines(ascent, ascent_tm):
    """The corridor ascent's fuel on the Keshmiri engine (its rocket on LOX/LH2 above Mach 4) and on the
    TM deck, each through the budget checks; the rocket phase burns at 366-452 s (the ramjet's share in
    the first quarter Mach of the phase, inside the blend window, lifts its effective Isp by < 1 %)."""
    kb = _check_budget(ascent.solution, rocket_phases=("rocket",))
    rocket = next(b for b in kb if b.phase == "rocket")
    assert 366.0 <= rocket.effective_isp_s <= 452.3 * 1.01
    tb = _check_budget(ascent_tm.solution)
    assert ascent_tm.solution.converged and ascent_tm.rounds[-1].max_error <= 1e-3
    _assert_admissible(ascent_tm.solution)
    assert tb[-1].propellant_lbf == pytest.approx(REGRESSION["ascent_tm_fuel_lbf"], rel=3e-3)      # regression
    assert ascent_tm.solution.final_time_s == pytest.approx(REGRESSION["ascent_tm_time_s"], abs=1.5)
    for ps in ascent_tm.solution.phases:
        _check_trimmed_path(ps, lower={"dynamic_pressure": 500}, upper={"dynamic_pressure": 2260})
    # the rocket needs three times the TM air-breather's propellant for the same climb
    assert kb[-1].propellant_lbf > 2.5 * tb[-1].propellant_lbf


def test_ascent_full_from_lift_off_on_the_tm_deck(ascent_full):
    """The whole ascent: lift-off at Mach 0.45 at sea level, 300,000 lb, through the transonic pass to
    Mach 12 above 100,000 ft, trimmed at every node (the canard below Mach 0.9), inside the budget."""
    s = ascent_full.solution
    assert s.converged
    _assert_admissible(s)
    for ps in s.phases:
        lower = {"dynamic_pressure": 500} if ps.phase.name == "corridor" else {}
        _check_trimmed_path(ps, lower=lower, upper={"dynamic_pressure": 2260})
    fs = s.final_state()
    assert fs["altitude"] >= 100000 - 1e-3 and abs(fs["gamma"]) < 1e-9
    b = _check_budget(s)
    assert b[-1].propellant_lbf == pytest.approx(REGRESSION["ascent_full_fuel_lbf"], rel=5e-3)    # regression
    y, _, u = _outputs(s.phases[0])
    assert np.max(u[s.phases[0].model.controls.index("canard")]) > 1 * DEG        # the canard trims subsonic


def test_ascent_obeys_the_rocket_equation_bound(ascent):
    """Velocity gained <= the ideal g0 Isp_max ln(W0/W1) of the fuel burnt (drag and gravity only take
    away; the Earth's rotation adds at most omega*r*(1 - cos) ~ 0, the path staying on the equator)."""
    s = ascent.solution
    isp = max(float(np.max(_outputs(ps)[0]["isp"])) for ps in s.phases)
    x0 = s.phases[0].x[:, 0]
    m = s.phases[0].model
    fs = s.final_state()
    dv = fs["velocity"] - x0[m.states.index("velocity")]
    assert 0 < dv < 32.174 * isp * np.log(x0[m.states.index("weight")] / fs["weight"])


def test_ascent_survives_forward_simulation(ascent):
    _, worst = ascent.solution.simulate()
    assert worst < 0.1


def test_reentry_trimmed_meets_every_constraint(reentry):
    s = reentry.solution
    assert s.converged and reentry.rounds[-1].max_error <= 1e-3
    _assert_admissible(s)
    m = s.phases[0].model
    sched = ghv.build("point_mass")
    for ps in s.phases:
        y, x, u = _check_trimmed_path(ps, upper=REENTRY_LIMITS)
        assert np.all(u[m.controls.index("throttle")] == 0)                       # a glide
        # the file's c.g. shift is in force: 4 ft forward of the TM Fig. 33 schedule
        w = x[m.states.index("weight"), 0]
        y0 = sched.evaluate(sched.state({"altitude": 1e5, "velocity": 5e3, "weight": w}), sched.control({}))["y"]
        assert y["xcg"][0] == pytest.approx(y0["xcg"] - 4.0, abs=1e-9)
    last, _, _ = _outputs(s.phases[-1])
    fs = s.final_state()
    assert last["mach"][-1] == pytest.approx(3.0, abs=1e-6) and fs["altitude"] == pytest.approx(80000, abs=1e-3)
    first, _, _ = _outputs(s.phases[0])
    assert first["mach"][0] == pytest.approx(10.0, abs=1e-6)
    assert np.degrees(s.objective) == pytest.approx(REGRESSION["reentry_longitude_deg"], abs=0.02)  # regression
    assert s.final_time_s == pytest.approx(REGRESSION["reentry_time_s"], abs=2.0)                  # regression
    # the phases hand over where one ends: time and state continuity at the junction
    assert s.phases[1].t[0] == pytest.approx(s.phases[0].t[-1], abs=1e-9)
    np.testing.assert_allclose(s.phases[1].x[:, 0], s.phases[0].x[:, -1], rtol=1e-9, atol=1e-9)
    _, worst = s.simulate()
    assert worst < 0.1


def test_no_pitch_trim_exists_at_mach_1_05_to_1_1():
    """The finding that keeps the transonic leg out of ocp/ascent.toml: at Mach 1.05-1.1 the pitching
    moment about the c.g. has the same sign at -20 and +20 deg of elevon for every alpha of the fits'
    box and every weight, with the TM Fig. 33 c.g. and with it 4 ft forward: the K05 fits alone (as published:
    their supersonic elevons and the regime blend of the drag; no canard, the canard control at 0).
    The default model trims there (tests/test_canard_and_transonic.py)."""
    from ghv_casadi.vehicles.ghv.aero import AeroOptions
    m = ghv.build("point_mass", aero_options=AeroOptions(supersonic_elevons="k05", subsonic_elevons="k05",
                                                          transonic_drag="blend", transonic_lift="blend"))
    iy = m.outputs.index("Cm_cg")
    for mach in (1.05, 1.08, 1.1):
        for w in (150000, 225000, 300000):
            for off in (-4.0, 0.0):
                for a in np.arange(-1.0, 12.01, 0.5):
                    x = m.state({"altitude": 40000, "velocity": mach * 968.08, "weight": w})
                    c = [m(x, m.control({"alpha": a * DEG, "elevon": d * DEG}), {"xcg_offset": off})[1][iy]
                         for d in (-20, 20)]
                    assert c[0] * c[1] > 0, (mach, w, off, a)


def test_turbojet_cannot_accelerate_between_mach_1_2_and_1_75():
    """The finding that keeps the subsonic start out of ocp/ascent.toml: at 290,000 lb the specific
    excess power in level flight is negative at every altitude (0-60,000 ft) from Mach 1.2 to 1.75, and
    from Mach 1.5 even the best angle of attack (any load factor) leaves T cos(alpha) - D < 0 up to
    50,000 ft: the energy height can only fall there (Rutowski's energy-state argument)."""
    m = ghv.build("point_mass")
    ps = excess_power_map(m, np.array([1.2, 1.35, 1.5, 1.65, 1.75]), np.arange(0.0, 60001.0, 5000.0), 290000)
    assert np.all(np.isfinite(ps[0]))                  # lift is available at sea level
    assert np.nanmax(ps) < 0
    for h in np.arange(0.0, 50001.0, 10000.0):
        a = m.speed_of_sound(h)
        for mach in (1.5, 1.6, 1.75):
            x = m.state({"altitude": h, "velocity": mach * a, "weight": 290000})
            best = -np.inf
            for al in np.arange(-1.0, 12.01, 0.25):
                y = m.evaluate(x, m.control({"alpha": al * DEG, "throttle": 1.0}))["y"]
                best = max(best, y["thrust"] * np.cos(al * DEG) - y["drag"])
            assert best < 0, (h, mach, best)
    # and it is positive subsonic (the climb-out works) and on the ramjet at Mach 2.5, 50,000 ft
    assert excess_thrust(m, 0.8, 10000, 290000)[0] > 0 and excess_thrust(m, 2.5, 50000, 290000)[0] > 0


def test_excess_thrust_is_taken_where_lift_carries_the_weight():
    m = ghv.build("point_mass")
    d, alpha = excess_thrust(m, 6.0, 90000, 250000)
    x = m.state({"altitude": 90000, "velocity": 1.0, "weight": 250000})
    a = m.evaluate(x, m.control({}))["y"]["speed_of_sound"]
    x = m.state({"altitude": 90000, "velocity": 6.0 * a, "weight": 250000, "heading": 90 * DEG})
    ev = m.evaluate(x, m.control({"alpha": alpha * DEG, "throttle": 1.0}))
    assert abs(ev["xdot"]["gamma"]) < 1e-9                          # level: gamma-dot = 0
    y = ev["y"]
    # heading east on the equator the rotation terms have no along-path part: m dV/dt = T cos(alpha) - D
    assert d == pytest.approx(y["thrust"] * np.cos(alpha * DEG) - y["drag"], rel=1e-9)
    # and lift plus the thrust's normal part carry m (g - V^2/r - 2 omega V - omega^2 r): gravity less the
    # centrifugal relief and, flying east, the upward Coriolis and Earth-rotation centrifugal terms
    e = SphericalEarth()
    r = e.radius_ft + 90000
    v, om, mass = 6.0 * a, e.rotation_rad_s, 250000 / 32.174048556430446
    need = mass * (e.mu_ft3_s2 / r ** 2 - v * v / r - 2 * om * v - om * om * r)
    assert y["lift"] + y["thrust"] * np.sin(alpha * DEG) == pytest.approx(need, rel=1e-9)
    assert np.isnan(excess_thrust(m, 0.5, 60000, 300000)[0])     # no lift enough: reported, not guessed


def test_engine_mode_windows_option():
    e = CombinedCycleEngine(PropulsionOptions(turbojet_to_ramjet_mach=(1.1, 1.5)))
    w = [float(v) for v in e.mode_weights(1.3)]
    assert w == pytest.approx([0.5, 0.5, 0.0])
    assert e.describe()["mode_windows_mach"]["turbojet_to_ramjet"] == [1.1, 1.5]
    with pytest.raises(Exception, match="turbojet_to_ramjet_mach"):
        PropulsionOptions(turbojet_to_ramjet_mach=(2.0, 1.0))
    with pytest.raises(Exception, match="must be increasing"):
        CombinedCycleEngine(PropulsionOptions(turbojet_to_ramjet_mach=(3.0, 5.0)))


BASE = (ocp_dir() / "reentry_untrimmed.toml").read_text()


def _write(tmp_path, text):
    p = Path(tmp_path) / "p.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("insert,key,reason", [
    ('[parameters]\nxcg_offset = { value = 30, unit = "ft" }\n', "parameters.xcg_offset", "outside the valid range"),
    ('[parameters]\nballast = { value = 3, unit = "ft" }\n', "parameters.ballast", "unknown key"),
    ('[parameters]\nxcg_offset = { value = 3 }\n', "parameters.xcg_offset", "missing unit"),
])
def test_parameters_table_errors(tmp_path, insert, key, reason):
    with pytest.raises(problem_file.ProblemFileError) as info:
        problem_file.load(_write(tmp_path, BASE + "\n" + insert))
    assert f"key '{key}'" in str(info.value) and reason in str(info.value)


def test_parameters_propulsion_and_relax_first_keys(tmp_path):
    text = BASE.replace("mesh_tolerance = 1e-3", 'mesh_tolerance = 1e-3\nrelax_first = ["load_factor"]\n'
                        'options = { propulsion = { turbojet_to_ramjet_mach = [1.2, 1.6] } }')
    p = problem_file.load(_write(tmp_path, text + '\n[parameters]\nxcg_offset = { value = -2, unit = "ft" }\n'))
    ph = p.phases[0]
    assert ph.params[ph.model.params.index("xcg_offset")] == -2.0
    assert ph.model.info["mode_windows_mach"]["turbojet_to_ramjet"] == [1.2, 1.6]
    assert p.relax_first == ["load_factor"] and "load_factor" not in relaxed_problem(p, p.relax_first).phases[0].path
    bad = BASE.replace("mesh_tolerance = 1e-3", 'mesh_tolerance = 1e-3\nrelax_first = ["Cm_cg"]')
    with pytest.raises(problem_file.ProblemFileError, match="'Cm_cg' is not a path constraint"):
        problem_file.load(_write(tmp_path, bad))
    bad = BASE.replace("mesh_tolerance = 1e-3",
                       'mesh_tolerance = 1e-3\noptions = { propulsion = { turbojet_to_ramjet_mach = [5, 6] } }')
    with pytest.raises(problem_file.ProblemFileError, match="problem.options.propulsion"):
        problem_file.load(_write(tmp_path, bad))


def test_linked_controls_are_continuous_across_the_junction_and_cost_no_more_than_they_must(tmp_path):
    """The two-phase trimmed glide (ocp/reentry.toml, one solve on its first mesh): free controls step
    at the Mach-4 junction; with link_controls they are equal there, and the optimum (a maximum) can
    only be lower or equal, since the linked problem is the free one with more constraints."""
    from dataclasses import replace
    p = problem_file.load(ocp_dir() / "reentry.toml")
    free = run(p, mesh_tolerance=0).solution
    linked = run(replace(p, link_controls=["alpha", "bank"]), mesh_tolerance=0).solution
    ia = p.phases[0].model.controls.index("alpha")
    step = lambda s: s.phases[1].u[ia, 0] - s.phases[0].u[ia, -1]      # noqa: E731
    assert abs(step(free)) > 0.05 * DEG and abs(step(linked)) < 1e-9
    assert linked.objective <= free.objective + 1e-9
    text = (ocp_dir() / "reentry.toml").read_text().replace('mesh_tolerance = 1e-3',
                                                            'mesh_tolerance = 1e-3\nlink_controls = ["alpha"]')
    assert problem_file.load(_write(tmp_path, text)).link_controls == ["alpha"]
    for bad, why in (('link_controls = "alpha"', "expected a list of names"),
                     ('link_controls = ["flaps"]', "'flaps' is not a control of two phases")):
        text = (ocp_dir() / "reentry.toml").read_text().replace('mesh_tolerance = 1e-3',
                                                                'mesh_tolerance = 1e-3\n' + bad)
        with pytest.raises(problem_file.ProblemFileError, match=why):
            problem_file.load(_write(tmp_path, text))


def test_later_phases_start_at_a_free_time():
    """The first phase starts at t = 0; a later one at a free time (the link to the previous phase's
    end, checked on the solved reentry above, fixes it)."""
    p = problem_file.load(ocp_dir() / "reentry.toml")
    assert p.phases[0].initial_time_s == (0.0, 0.0) and p.phases[1].initial_time_s == (0.0, np.inf)


def test_relax_first_solves_the_relaxed_problem_then_the_full_one():
    """Shuttle with the heating limit, stage 1 without it: the stage-1 optimum is the unconstrained
    benchmark (34.1412 deg), the final one the heating-limited optimum of a direct solve."""
    p = problem_file.load(ocp_dir() / "shuttle_reentry_heating.toml", {"intervals": 50})
    direct = run(p).solution
    staged = run(replace_relax(p, ["heating_rate"]))
    assert np.degrees(staged.relaxed.objective) == pytest.approx(34.1412, abs=0.01)
    assert staged.solution.objective == pytest.approx(direct.objective, rel=1e-6)
    assert staged.solution.objective < staged.relaxed.objective


def replace_relax(p, names):
    from dataclasses import replace
    return replace(p, relax_first=names)


def test_cli_reports_fuel_and_the_mode_change_mach(tmp_path):
    import json
    import subprocess
    import sys
    exe = Path(sys.executable).with_name("ghv")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]
    r = subprocess.run(cmd + ["optimize", "ascent.toml", "--quiet", "--json", "-o", str(tmp_path / "a.csv")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["fuel_used_lbf"] == pytest.approx(290000 - out["final_state"]["weight_lbf"])
    assert [p["name"] for p in out["phases"]] == ["ramjet", "rocket"]
    assert out["phases"][0]["mach_end"] == pytest.approx(4.0, abs=1e-6) == out["phases"][1]["mach_start"]
    assert out["phases"][0]["tf_s"] == pytest.approx(out["phases"][1]["t0_s"])
    header = (tmp_path / "a.csv").read_text().splitlines()[0].split(",")
    for col in ("time_s", "altitude_ft", "velocity_ft_s", "mach", "dynamic_pressure_psf", "weight_lbf"):
        assert col in header
    r = subprocess.run(cmd + ["optimize", "ascent.toml", "--quiet"], capture_output=True, text=True, timeout=600)
    assert "fuel used" in r.stdout and "phase rocket" in r.stdout and "Mach 4 -> 12" in r.stdout


def test_reentry_crossrange_variant_trimmed():
    r = run(problem_file.load(ocp_dir() / "reentry_crossrange.toml"))
    s = r.solution
    assert s.converged and r.rounds[-1].max_error <= 1e-3
    _assert_admissible(s)
    for ps in s.phases:
        _check_trimmed_path(ps, upper=REENTRY_LIMITS)
    fs = s.final_state()
    assert fs["altitude"] == pytest.approx(80000, abs=1e-3)
    # banked turn towards the north: crossrange, and less downrange than the downrange optimum (22.2 deg)
    assert 8.0 < np.degrees(fs["latitude"]) < 20.0 and np.degrees(fs["longitude"]) < 20.0
    assert np.degrees(fs["latitude"]) == pytest.approx(REGRESSION["crossrange_latitude_deg"], abs=0.02)  # regression


def test_envelope_plot_lines_are_constant_q_and_constant_mass_flux(ascent):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface import plots
    from ghv_casadi.physics.atmosphere import US76
    from ghv_casadi.units import G0_FT_S2
    fig = plots.ascent_envelope([ascent.solution])
    ax = fig.axes[0]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    dotted = [ln for ln in ax.get_lines() if ln.get_linestyle() == ":"]
    assert len(dashed) == 2 and len(dotted) == 3
    atm = US76()
    for ln, q in zip(dashed, (500.0, 2260.0)):
        m, h = ln.get_xdata()[50], ln.get_ydata()[50] * 1e3
        a = atm(h)
        assert 0.5 * a["density"] * (m * a["speed_of_sound"]) ** 2 == pytest.approx(q, rel=1e-9)
    for ln, f in zip(dotted, (1.0, 10.0, 100.0)):
        m, h = ln.get_xdata()[50], ln.get_ydata()[50] * 1e3
        a = atm(h)
        assert a["density"] * m * a["speed_of_sound"] * G0_FT_S2 == pytest.approx(f, rel=1e-9)
    plt.close(fig)


def test_mission_plot_marks_the_canard(ascent_full):
    """The figure of the whole ascent marks where the canard is deflected: the subsonic phase (it is
    fixed at 0 from Mach 2; between Mach 1.1 and 2 it has no effect and its value is arbitrary)."""
    import matplotlib
    matplotlib.use("Agg")
    from ghv_casadi.interface import plots
    fig = plots.ascent_envelope([ascent_full.solution], highlight_controls=("canard",))
    ax = fig.axes[0]
    marks = [line for line in ax.get_lines() if line.get_label() == "canard in use"]
    assert len(marks) == 1 and np.all(marks[0].get_xdata() <= 2.0 + 1e-9)
    assert np.any(marks[0].get_xdata() < 0.9)                           # used where it acts
    assert [t.get_text() for t in ax.get_legend().get_texts()].count("canard in use") == 1


@pytest.mark.parametrize("name,figure_deg,calibration", [("reentry_full.toml", 28.16, None),
                                                        ("reentry_full_crossrange.toml", 16.76, None),
                                                        ("reentry_full.toml", 19.50, "wind_tunnel")],
                         ids=["downrange", "crossrange", "downrange-wind-tunnel-drag"])
def test_reentry_full_glides_from_the_top_of_the_ascent_to_the_approach(name, figure_deg, calibration):
    """ocp/reentry_full.toml and its crossrange variant, solved with mesh refinement to 1e-3 (with
    the control-rate penalty of the files): every node trimmed and within the limits, the approach
    reached inside the aerodynamic data, and the energy balance of a glide: the specific mechanical
    energy lost equals the work of the drag, integral of D V / m dt (the lift is normal to the
    velocity, and the Coriolis force does no work in the rotating frame).  With the hypersonic drag
    calibrated to the wind tunnel's trimmed (L/D)max of 2.7 the downrange glide is 31 % shorter."""
    from ghv_casadi.analysis.budget import specific_energy
    rr = run(problem_file.load(ocp_dir() / name, options={"calibration": calibration}))
    s = rr.solution
    assert s.converged and rr.max_error <= 1e-3
    _assert_admissible(s)
    assert 0 < s.rate_penalty < 0.05 * abs(s.objective)
    m = s.phases[0].model
    lost, work = 0.0, 0.0
    for k, ps in enumerate(s.phases):
        y, x, u = _check_trimmed_path(ps, upper={"dynamic_pressure": 2260, "load_factor": 3},
                                      lower={"mach": 0.3})
        assert np.all(u[m.controls.index("throttle")] == 0)                                   # a glide
        if k == 0:
            assert np.all(y["heating_rate"] <= 200 * (1 + TOL))
        t, xd, _, yd = ps.dense(20)
        e = specific_energy(m, xd[m.states.index("velocity")], xd[m.states.index("altitude")],
                            xd[m.states.index("latitude")])
        lost += float(e[0] - e[-1])
        p = yd[m.outputs.index("drag")] * xd[m.states.index("velocity")] / yd[m.outputs.index("mass")]
        work += float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
    assert lost == pytest.approx(work, rel=0.005)
    last, _, _ = _outputs(s.phases[-1])
    fs = s.final_state()
    assert 0.3 - 1e-6 <= last["mach"][-1] <= 0.5 + 1e-6
    assert 5000 - 1e-3 <= fs["altitude"] <= 20000 + 1e-3 and -8 - 1e-6 <= np.degrees(fs["gamma"]) <= 1e-6
    assert np.degrees(s.objective) == pytest.approx(figure_deg, abs=0.05)                     # regression


@pytest.mark.parametrize("engine,speed_ft_s", [("tm102610", 18128.0), ("keshmiri", 12520.0)])
def test_ascent_max_mach_goes_as_far_as_the_propellant(engine, speed_ft_s):
    """ocp/ascent_max_mach.toml on each engine: the top speed is where the propellant runs out (the
    weight on the 140,000-lb empty bound), inside the corridor and trimmed at every node on a mesh
    refined to 1e-3, and the speed gained passes the budget checks (rocket equation per phase with
    that phase's Isp, the rocket's Isp where it burns alone, energy below the hydrogen's heat)."""
    rr = run(problem_file.load(ocp_dir() / "ascent_max_mach.toml", options={"propulsion": {"model": engine}}))
    s = rr.solution
    assert s.converged and rr.max_error <= 1e-3
    audit = s.audit()                       # the heating limit (200 BTU/(ft^2 s)) between nodes too
    assert audit.passed, [(c.name, c.worst, c.bound, c.where) for c in audit.failed]
    assert next(c for c in audit.checks if c.signal == "heating_rate").worst <= 200 * 1.01
    for ps in s.phases:
        _check_trimmed_path(ps, lower={"dynamic_pressure": 500}, upper={"dynamic_pressure": 2260})
    fs = s.final_state()
    assert fs["weight"] == pytest.approx(140000.0, abs=1.0)
    _check_budget(s, rocket_phases=("beyond_mach_4",) if engine == "keshmiri" else ())
    assert fs["velocity"] == pytest.approx(speed_ft_s, rel=1e-3)                              # regression
