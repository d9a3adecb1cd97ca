"""A plan flown in 6-DOF by a dispersed vehicle (issue 25, item 4): the wind the 6-DOF starts in,
the closed loop reused across vehicles, the guidance's paced clock and density altitude against
the physics they answer (more drag: the path flown late; a denser atmosphere: the plan's dynamic
pressure kept by flying higher), and the Monte Carlo of flights on Dask, deterministic across
worker counts."""
import json

import numpy as np
import pytest

import ghv_casadi as ghv
from ghv_casadi.analysis.initial import flight_state
from ghv_casadi.control.tracking import PACE_RANGE
from ghv_casadi.optimal_control.flight import PlanFlight, flight_params, in_the_wind
from ghv_casadi.units import DEG


def test_a_flight_starts_in_the_air_mass_not_hit_by_a_gust():
    """``in_the_wind``: the body velocity over the ground gains the wind, so the velocity relative to the
    air (airspeed, alpha, beta, Mach, dynamic pressure) is the still-air state's; the path over the
    ground turns by the wind (a tail wind from the south adds its speed to the ground track)."""
    m = ghv.flight_model_for(ghv.model("ghv_point_mass"))
    x = flight_state(m, 6.0, 90000.0, alpha_rad=3 * DEG, gamma_rad=1 * DEG, heading_rad=0.0, weight_lbf=250000.0)
    u = np.zeros(len(m.controls))
    p = np.array(m.default_params, float)
    still = m.evaluate(x, u, p)["y"]
    for wind in ({"wind_north": 150.0}, {"wind_east": -80.0, "wind_down": 12.0}):
        pw = p.copy()
        for k, v in wind.items():
            pw[m.params.index(k)] = v
        xw = in_the_wind(m, x, pw)
        y = m.evaluate(xw, u, pw)["y"]
        for name in ("airspeed", "alpha", "beta", "mach", "dynamic_pressure"):
            assert y[name] == pytest.approx(still[name], rel=1e-12, abs=1e-12), (wind, name)
        ground = np.linalg.norm(xw[m.states.index("u"):m.states.index("u") + 3])
        if "wind_north" in wind:
            assert ground == pytest.approx(still["airspeed"] + 150.0 * np.cos(1 * DEG), rel=1e-6)
    assert in_the_wind(m, x, p) is x                        # still air: unchanged
    # near the ground the vertical wind the vehicle starts in is the faded one the model sees
    low = flight_state(m, 0.5, 50.0, alpha_rad=8 * DEG, gamma_rad=0.0, heading_rad=0.0, weight_lbf=250000.0)
    still = m.evaluate(low, u, p)["y"]
    pw = p.copy()
    pw[m.params.index("wind_down")] = 10.0
    y = m.evaluate(in_the_wind(m, low, pw), u, pw)["y"]
    assert y["alpha"] == pytest.approx(still["alpha"], abs=1e-12)


@pytest.fixture(scope="module")
def plan():
    sol = ghv.run(ghv.load_problem("ascent_guided.toml")).solution
    return sol, ghv.flight_model_for(sol.phases[0].model)


def test_design_margins_are_the_plans_not_the_vehicles(tmp_path):
    """ascent_guided.toml's ramjet phase is planned for a supersonic drag 15 % above the data's
    (design_margins): the NLP's parameters carry it, the vehicle's (what a flight flies and a
    dispersion is drawn about) do not; a Monte Carlo sample re-solves the plan for the drawn vehicle
    without it; a margin outside the parameter's range is refused naming file and key."""
    from ghv_casadi.core.data import ocp_dir
    from ghv_casadi.interface.toml_reader import ProblemFileError
    from ghv_casadi.scale.flown import flight_dispersible
    from ghv_casadi.scale.montecarlo import perturbed_problem, trajectory_nominal
    prob = ghv.load_problem("ascent_guided.toml")
    ramjet, rocket = prob.phases
    i = ramjet.model.params.index("CD_scale_supersonic")
    assert ramjet.params[i] == 1.15 and ramjet.flown_params[i] == 1.0
    assert ramjet.design_margins == {"CD_scale_supersonic": (1.15, 1.0)} and rocket.design_margins == {}
    assert np.array_equal(np.delete(ramjet.params, i), np.delete(ramjet.flown_params, i))
    assert trajectory_nominal(prob, ["CD_scale_supersonic"]) == {"CD_scale_supersonic": 1.0}
    assert flight_dispersible(prob)["CD_scale_supersonic"][0] == 1.0
    drawn = perturbed_problem(prob, {"CD_scale_supersonic": 1.0}, {"CD_scale_supersonic": 1.05})
    assert drawn.phases[0].params[i] == pytest.approx(1.05) and drawn.phases[0].design_margins == {}
    text = (ocp_dir() / "ascent_guided.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("CD_scale_supersonic = { value = 1.15", "CD_scale_supersonic = { value = 99"))
    with pytest.raises(ProblemFileError, match=r"phase\[0\]\.design_margins\.CD_scale_supersonic.*outside the valid"):
        ghv.load_problem(str(bad))


@pytest.mark.slow
def test_the_flight_flies_the_vehicle_and_the_guidance_the_plans_model(plan):
    """The 6-DOF flies the vehicle's supersonic drag (1.0), the guidance is designed on the plan's
    (1.15); the solution's summary and report say what the plan was made for."""
    from ghv_casadi.interface.report import solution_report
    sol, m6 = plan
    flight = PlanFlight(sol, m6, guidance="tvlqr")
    assert flight.params[m6.params.index("CD_scale_supersonic")] == 1.0
    ph = sol.summary()["phases"][0]
    assert ph["design_margins"] == {"CD_scale_supersonic": {"plan": 1.15, "vehicle": 1.0}}
    assert "design margins in ramjet: CD_scale_supersonic 1.15 (the vehicle's 1)" in solution_report(sol)


@pytest.mark.slow
def test_one_closed_loop_flies_every_vehicle(plan):
    """``Simulator.run`` with other parameters and base controls flies the graph built for the nominal:
    a dispersed vehicle flown by the nominal's flight equals a flight built for it (the guidance and
    SAS designed on the nominal either way)."""
    sol, m6 = plan
    nominal = PlanFlight(sol, m6, guidance="tvlqr")
    p = nominal.params.copy()
    p[m6.params.index("CD_scale_hypersonic")] = 1.07
    p[m6.params.index("density_scale")] = 0.97
    reused = nominal.fly(p, weight_offset_lbf=1500.0)
    fresh = ghv.fly_solution(sol, m6, guidance="tvlqr", params=p, weight_offset_lbf=1500.0)
    a, b = reused.simulation, fresh.simulation
    assert a.status == b.status and len(a.t) == len(b.t)
    assert np.max(np.abs(a.x - b.x) / np.maximum(np.abs(b.x), 1.0)) < 1e-9


@pytest.mark.slow
def test_more_drag_is_flown_late_on_the_paced_clock_not_lost(plan):
    """Supersonic drag 30 % above the data's (3 sigma of the shipped dispersions; 13 % above the 15 %
    the plan is made for, its design margin) with 3,000 lb more weight: on the time schedule the
    guidance demands a speed the vehicle cannot reach, pulls alpha to hold the altitude and the
    flight falls more than Mach 1 behind; with the plan's clock paced by the
    energy the same vehicle flies the path late and completes inside the corridor, the energy error at
    the end within 2,000 ft."""
    sol, m6 = plan
    kw = {"CD_scale_supersonic": 1.3}
    timed = PlanFlight(sol, m6, guidance="tvlqr")
    paced = PlanFlight(sol, m6, guidance="tvlqr", schedule="energy", altitude="density")
    p = timed.params.copy()
    for k, v in kw.items():
        p[m6.params.index(k)] = v
    lost = timed.fly(p, 3000.0)
    assert lost.deviations["mach"] > 1.0
    late = paced.fly(p, 3000.0)
    s = late.summary()
    assert s["status"] == "completed" and "plan_time" in s["stop_reason"], s["stop_reason"]
    assert s["flown_s"] > s["plan_s"] + 10.0                 # late: the drag slows the energy's rise
    assert s["corridor"]["inside"], s["corridor"]
    assert s["max_deviation"]["altitude_ft"] < 5000.0 and s["max_deviation"]["mach"] < 0.1
    sim = late.simulation
    assert abs(sim.reported[-1, sim.reported_names.index("energy_error")]) < 2000.0
    # the paced clock never ran faster than PACE_RANGE allows and ended on the plan's end
    tau = sim.reported[:, sim.reported_names.index("plan_time")]
    rate = np.diff(tau) / np.diff(sim.t)
    assert rate.min() >= PACE_RANGE[0] - 1e-9 and rate.max() <= PACE_RANGE[1] + 1e-9
    assert tau[-1] == pytest.approx(paced.tracker.end_s, abs=0.05)


@pytest.mark.slow
def test_a_slow_start_below_the_thrust_knee_unloads_alpha_and_completes(plan, monkeypatch):
    """The ascent starts at Mach 2 in the engine's turbojet-to-ramjet blend, where the thrust falls about
    50,000 lbf a 0.05 of Mach below the plan's speed.  A start 30 ft/s slow with 20 % more supersonic
    drag and 3,000 lb more weight (about 1.5, 1.3 and 1 sigma of the shipped dispersions): with the
    throttle at its stop the guidance's alpha loop alone holds the altitude, the speed never recovers
    and the flight ends with the plan's end not reached (Mach ~1 behind).  Asking alpha for the thrust
    the engine cannot give (thrust_to_alpha, far behind the plan's energy only) the same vehicle
    unloads, accelerates past the knee and completes inside the corridor.  The shift is zero wherever
    the energy error is less than THRUST_OVERFLOW_ENERGY_FT behind and never above its limit."""
    import ghv_casadi.control.tracking as tracking
    sol, m6 = plan
    flight = PlanFlight(sol, m6, guidance="tvlqr", schedule="energy", altitude="density")
    p = flight.params.copy()
    p[m6.params.index("CD_scale_supersonic")] = 1.2
    slow = {"initial_airspeed": -30.0}
    chk = flight.fly(p, 3000.0, initial_errors=slow)
    s, sim = chk.summary(), chk.simulation
    assert s["status"] == "completed" and s["corridor"]["inside"], (s["stop_reason"], s["corridor"])
    names = sim.reported_names
    shift = sim.reported[:, names.index("alpha_thrust_overflow")]
    behind = -sim.reported[:, names.index("energy_error")]
    assert shift.max() > 1.0 * DEG                                  # it acted ...
    assert np.all(shift[behind < tracking.THRUST_OVERFLOW_ENERGY_FT] == 0.0)      # ... only far behind
    assert shift.max() <= tracking.THRUST_OVERFLOW_MAX_RAD + 1e-12 and shift.min() >= 0.0
    assert np.all(flight.tracker.design.thrust_to_alpha >= 0.0)
    monkeypatch.setattr(tracking, "THRUST_OVERFLOW_MAX_RAD", 0.0)   # the same guidance without it
    stalled = PlanFlight(sol, m6, guidance="tvlqr", schedule="energy", altitude="density").fly(p, 3000.0,
                                                                                                initial_errors=slow)
    assert stalled.simulation.status == "stopped" and stalled.deviations["mach"] > 0.5


@pytest.mark.slow
def test_the_density_altitude_keeps_the_plans_dynamic_pressure(plan):
    """Air 8 % denser than the plan's at every altitude: flying the plan's geometric altitude and
    speed puts the dynamic pressure 8 % above the plan's (out of the corridor at its 2,150-psf top);
    flying the plan's density (altitude='density'; both without the corridor and surface protections,
    so the altitude loop alone is compared) the vehicle climbs by about H ln 1.08 = 1,700 ft
    (H the scale height) and keeps the plan's dynamic pressure within 4 % (its median within 1 %)."""
    sol, m6 = plan
    # the plan's own vehicle (its design margin included): only the density differs from the plan's
    p = flight_params(m6, sol.phases[0].model, sol.phases[0].phase.params)
    p[m6.params.index("density_scale")] = 1.08
    out = {}
    for altitude in ("geometric", "density"):
        chk = PlanFlight(sol, m6, guidance="tvlqr", schedule="energy", altitude=altitude, protect=False).fly(p)
        assert chk.simulation.status == "completed", (altitude, chk.simulation.stop_reason)
        out[altitude] = chk
    geo, dens = out["geometric"], out["density"]
    ratio_geo = geo.flown["dynamic_pressure"] / geo.plan["dynamic_pressure"]
    ratio_dens = dens.flown["dynamic_pressure"] / dens.plan["dynamic_pressure"]
    late = slice(len(ratio_geo) // 4, None)                   # after the start's transient
    assert np.median(ratio_geo[late]) == pytest.approx(1.08, abs=0.02)
    assert np.max(np.abs(ratio_dens[late] - 1.0)) < 0.04 and abs(np.median(ratio_dens[late]) - 1.0) < 0.01
    assert not geo.corridor["inside"] and dens.corridor["inside"]
    climb = np.median((dens.flown["altitude"] - dens.plan["altitude"])[late])
    assert climb == pytest.approx(22000.0 * np.log(1.08), rel=0.25)


@pytest.mark.slow
def test_a_flight_study_is_the_same_on_one_or_two_workers(tmp_path):
    """The shipped flight study, 3 samples: the rows are identical bit for bit on 1 and 2 Dask workers
    (each worker solves the nominal plan itself); a row's fuel lies between nothing and the propellant
    aboard; the report names the drivers."""
    from ghv_casadi.interface import montecarlo_file
    from ghv_casadi.interface.report import montecarlo_report
    from ghv_casadi.scale.montecarlo import run_montecarlo, summarize
    mc = montecarlo_file.load("montecarlo_flown_ascent.toml")
    assert mc.kind == "flight" and mc.flight == {"guidance": "tvlqr", "schedule": "energy", "altitude": "density",
                                                 "dt_s": 0.01}
    assert mc.dispersions["initial_gamma"]["sigma"] == pytest.approx(0.1 * DEG)
    mc.samples = 3
    one, stats = run_montecarlo(mc, workers=1, progress=False)
    two, _ = run_montecarlo(mc, workers=2, progress=False)
    assert json.dumps(one, default=str) == json.dumps(two, default=str)
    for r in one:
        assert r["status"] in ("completed", "stopped")
        assert 0.0 < r["fuel_used_lbf"] <= r["drawn_weight"] - 140000.0 + 1e-6
    # the run's counts: succeeded = completed (the report's verb), inside_limits = the rows' succeeded
    assert stats["succeeded"] == stats["completed"] == sum(r["status"] == "completed" for r in one)
    assert stats["inside_limits"] == sum(r["succeeded"] for r in one) <= stats["completed"]
    lines = montecarlo_report(mc, stats, summarize(one))
    assert any("completed inside the limits" in ln for ln in lines)
    assert any(ln.startswith("  drivers of failing") for ln in lines)


@pytest.mark.slow
def test_dispersed_glides_complete_on_a_plan_that_keeps_the_elevons_margin():
    """Issue 25's dispersed glide: the first samples of scenarios/montecarlo_flown_reentry.toml (aero
    10 % per regime, C_m 5 %, c.g. 0.25 ft, density, weight, wind, start errors) flown on
    reentry_guided.toml's plan, whose elevons stay within +-14 deg (6 deg inside their travel), all
    trim at the start and complete inside the heating limit with no surface at a stop for 1 s (on the
    plan with the elevons at -19 deg of -20, 13 of 50 could not be trimmed at the start and 21.6 % of the
    others completed; measured on the 200: all complete)."""
    from ghv_casadi.interface import montecarlo_file
    from ghv_casadi.scale.montecarlo import run_montecarlo
    mc = montecarlo_file.load("montecarlo_flown_reentry.toml")
    mc.samples = 4
    rows, stats = run_montecarlo(mc, workers=1, progress=False)
    assert [r["status"] for r in rows] == ["completed"] * 4, [r.get("stop_reason") or r.get("reason") for r in rows]
    assert stats["fraction_succeeded"] == 1.0
    for r in rows:
        assert r["heating_violation_s"] == 0.0 and r["saturated_s"] < 1.0
        assert r["max_altitude_deviation_ft"] < 5000.0 and r["max_mach_deviation"] < 0.2


def test_the_propellant_need_is_the_fit_of_the_completed_flights_against_what_is_aboard():
    """propellant_need on flights whose fuel is an exact linear function of the draws (500 lbf of fuel
    per 0.1 of drag scale, 0.6 lbf per lbf of start weight): the fit recovers those (R^2 1), predicts
    the need of the flights that ran dry from the completed ones, and the share short and the propellant
    to add for 95 % are those of the exact need against the propellant aboard."""
    from ghv_casadi.scale.flown import propellant_need
    rng = np.random.default_rng(3)
    rows = []
    for k in range(300):
        cd, w = 1 + 0.1 * rng.normal(), 290000 + 3000 * rng.normal()
        need, aboard = 149000 + 5000 * (cd - 1) + 0.6 * (w - 290000), w - 140000
        done = need <= aboard
        rows.append({"status": "completed" if done else "stopped", "drawn_CD": cd, "drawn_weight": w,
                     "fuel_used_lbf": need if done else aboard, "propellant_aboard_lbf": aboard})
    rows.append({"status": "invalid", "drawn_CD": 5.0, "drawn_weight": 0.0})
    out = propellant_need(rows, ["weight", "CD"])
    assert out["r2"] == pytest.approx(1.0) and out["residual_lbf"] < 1e-6
    assert out["per_unit"] == pytest.approx({"CD": 5000.0, "weight": 0.6})
    assert list(out["per_sigma"]) == ["weight", "CD"]
    valid = rows[:-1]
    short = np.array([149000 + 5000 * (r["drawn_CD"] - 1) + 0.6 * (r["drawn_weight"] - 290000)
                      - r["propellant_aboard_lbf"] for r in valid])
    assert out["short_fraction"] == pytest.approx(np.mean(short > 0)) and 0.1 < out["short_fraction"] < 0.9
    assert out["extra_for_quantile_lbf"] == pytest.approx(np.quantile(short, 0.95))
    assert propellant_need([{**r, "fuel_used_lbf": 0.0} for r in valid], ["CD"]) is None      # a glide


def test_the_pitch_trim_slope_is_the_trims_own_derivative():
    """``pitch_trim_slope`` (AD: -(dq_dot/dalpha) / (dq_dot/ddelta)) against the central difference of
    the pitch trim itself (trim_axis at alpha +- 0.05 deg) at Mach 4 and 8: the slope the guidance's
    surface protection moves alpha by."""
    from ghv_casadi.analysis.initial import trim_axis
    from ghv_casadi.control.axes import pitch_trim_slope
    m = ghv.flight_model_for(ghv.model("ghv_point_mass"))
    p = np.array(m.default_params, float)
    u = np.zeros(len(m.controls))
    u[m.controls.index("throttle")] = 0.5
    for mach, alt, alpha in ((4.0, 80000.0, 4.0), (8.0, 100000.0, 2.0)):
        def trim(a):
            x = flight_state(m, mach, alt, alpha_rad=a * DEG, weight_lbf=250000.0)
            return x, trim_axis(m, x, u, p, "pitch")
        x0, u0 = trim(alpha)
        slope = pitch_trim_slope(m, x0, u0, p)
        h = 0.05
        fd = (trim(alpha + h)[1][m.controls.index("right_elevon")]
              - trim(alpha - h)[1][m.controls.index("right_elevon")]) / (2 * h * DEG)
        assert slope == pytest.approx(fd, rel=2e-3, abs=1e-4), (mach, slope, fd)
