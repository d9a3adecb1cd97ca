"""The runway: the aerodynamics below Mach 0.3, the tail-strike angle, the ground-roll model and the
take-off roll, checked against hand calculations and the work-energy balance."""
import json
import math

import casadi as ca
import numpy as np
import pytest

from ghv_casadi.analysis import ground_roll as T
from ghv_casadi.interface.cli import main
from ghv_casadi.units import DEG, FT_S_PER_KT, G0_FT_S2
from ghv_casadi.vehicles import build_cached
from ghv_casadi.vehicles.ghv.aero import MACH_RANGE, low_speed_factor
from ghv_casadi.vehicles.ghv.runway import landing_gear, tail_strike_angle


@pytest.fixture(scope="module")
def roll():
    return build_cached("ghv_ground_roll", {})


@pytest.fixture(scope="module")
def run(roll):
    return T.takeoff(roll, 300000.0, {"throttle": 1.0})


def _y(model, v, alpha=0.0, weight=300000.0, **u):
    x = model.state({"distance": 0.0, "velocity": v, "weight": weight})
    uu = model.controls.vector({"alpha": alpha, "throttle": 1.0, **u}, default=np.zeros(len(model.controls)))
    xdot, y = model.f(x, uu, model.default_params)
    return np.asarray(xdot).ravel(), model.outputs.as_dict(np.asarray(y).ravel())


# ------------------------------------------------------------------ aerodynamics below Mach 0.3
def test_the_low_speed_factor_is_prandtl_glauert_below_mach_03_and_exactly_one_above():
    assert float(low_speed_factor(0.0)) == pytest.approx(math.sqrt(1 - 0.3 ** 2), rel=1e-15)
    assert float(low_speed_factor(0.2)) == pytest.approx(math.sqrt(1 - 0.09) / math.sqrt(1 - 0.04), rel=1e-15)
    for m in (MACH_RANGE[0], 0.5, 2.0, 24.0):
        assert float(low_speed_factor(m)) == 1.0
    assert low_speed_factor(0.1, "hold") == 1.0


def test_below_mach_03_lift_follows_the_rule_drag_is_held_and_both_are_continuous(roll):
    a = roll.vehicle.speed_of_sound(0.0)
    alpha = 8 * DEG
    _, at = _y(roll, 0.3 * a, alpha)
    _, just_below = _y(roll, (0.3 - 1e-9) * a, alpha)
    for c in ("CL", "CD", "Cm"):
        assert just_below[c] == pytest.approx(at[c], rel=1e-7, abs=1e-10)
    _, low = _y(roll, 0.1 * a, alpha)
    assert low["CD"] == pytest.approx(at["CD"], rel=1e-12)
    assert low["CL"] == pytest.approx(at["CL"] * math.sqrt(0.91) / math.sqrt(0.99), rel=1e-10)
    assert low["Cm"] == pytest.approx(at["Cm"] * math.sqrt(0.91) / math.sqrt(0.99), rel=1e-10)


# ------------------------------------------------------------------ geometry
def test_the_tail_strike_angle_is_the_hand_geometry_of_the_tm_fuselage():
    """Main wheels at 150 ft, 5 ft below the 12.87-ft cylinder: the base's underside (200 ft; radius
    12.87 - 40 tan 9 deg) is the first to touch: atan((17.87 - r_base) / 50)."""
    gear = landing_gear()
    r_base = 12.87 - 40 * math.tan(9 * DEG)
    hand = math.atan((12.87 + 5.0 - r_base) / (200.0 - 150.0))
    assert gear["main_gear_from_nose_ft"] == 150.0 and gear["ground_clearance_ft"] == 5.0
    assert tail_strike_angle(gear) == pytest.approx(hand, rel=1e-9)
    assert 12.0 < math.degrees(hand) < 13.0


# ------------------------------------------------------------------ the model
def test_the_ground_roll_model_is_the_force_balance_on_the_wheels(roll):
    xdot, y = _y(roll, 400.0, alpha=6 * DEG, brake=0.5)
    N = 300000.0 - y["lift"] - y["thrust"] * math.sin(6 * DEG)
    mu = 0.025 + 0.5 * (0.4 - 0.025)
    assert y["normal_force"] == pytest.approx(N, rel=1e-12)
    assert y["friction"] == pytest.approx(mu * N, rel=1e-12)
    m = 300000.0 / G0_FT_S2
    assert xdot[1] == pytest.approx((y["thrust"] * math.cos(6 * DEG) - y["drag"] - mu * N) / m, rel=1e-12)
    assert xdot[0] == 400.0 and xdot[2] == pytest.approx(-y["fuel_flow"], rel=1e-12)
    assert y["thrust"] > 2.5e5            # the turbojet's static thrust (Keshmiri et al.): a roll needs it


def test_the_ground_roll_jacobians_are_exact(roll):
    from ghv_casadi.analysis.linearize import fd_jacobian
    x0 = roll.state({"distance": 100.0, "velocity": 350.0, "weight": 280000.0})
    u0 = roll.controls.vector({"alpha": 5 * DEG, "throttle": 0.9, "elevon": 2 * DEG, "canard": 3 * DEG,
                               "brake": 0.2})
    p = roll.default_params
    xs, us = ca.SX.sym("x", len(x0)), ca.SX.sym("u", len(u0))
    xdot, y = roll.f(xs, us, p)
    J = ca.Function("J", [xs, us], [ca.jacobian(ca.vertcat(xdot, y), ca.vertcat(xs, us))])
    exact = np.asarray(J(x0, u0))
    z0 = np.concatenate([x0, u0])
    fd, _ = fd_jacobian(lambda z: np.concatenate([np.asarray(a).ravel() for a in roll.f(z[:3], z[3:], p)]), z0)
    scale = np.maximum(np.abs(exact), 1e-6 * np.abs(exact).max(axis=1, keepdims=True) + 1e-9)
    assert np.max(np.abs(exact - fd) / scale) < 1e-4


# ------------------------------------------------------------------ the take-off
def test_the_roll_ends_where_the_wheels_unload(run, roll):
    assert run.lifted_off and run.end == "lift-off"
    n = run.y[:, roll.outputs.index("normal_force")]
    assert abs(n[-1]) < 1.0 and np.all(n[:-1] > 0)
    alpha = run.u[:, roll.controls.index("alpha")]
    assert alpha.max() <= roll.vehicle.tail_strike_rad and alpha.max() <= 12 * DEG
    assert np.all(np.diff(run.x[:, roll.states.index("weight")]) <= 0)


def test_the_roll_length_is_the_hand_integral_over_speed(roll):
    """Before rotation (alpha 0 to a runway end at 3,000 ft): the distance integrated in time equals
    s = integral m V dV / F(V) (Anderson 1999, sec. 6.7) to 0.3 % at the roll's mean mass (the hand
    calculation holds the mass), and the constant-force estimate V^2 / (2 a(0.7 V)) to 3 %."""
    r = T.takeoff(roll, 300000.0, {"throttle": 1.0}, rotation_speed_ft_s=1e9, runway_ft=3000.0)
    assert r.end == "runway end" and r.distance_ft == pytest.approx(3000.0, rel=1e-9)
    v = r.liftoff_speed_ft_s
    s_mean = T.distance_by_quadrature(roll, 300000.0 - r.propellant_lbf / 2, v, 0.0, {"throttle": 1.0})
    assert s_mean == pytest.approx(r.distance_ft, rel=3e-3)
    xdot, _ = _y(roll, 0.7 * v, weight=300000.0 - r.propellant_lbf / 2)
    assert v ** 2 / (2 * xdot[1]) == pytest.approx(r.distance_ft, rel=3e-2)


def test_the_kinetic_energy_at_lift_off_is_the_work_done(run):
    ke, work = T.energy_balance(run)
    assert ke > 1e9 and work == pytest.approx(ke, rel=2e-5)


def test_the_propellant_is_the_integral_of_the_fuel_flow(run, roll):
    flow = run.y[:, roll.outputs.index("fuel_flow")]
    assert run.propellant_lbf == pytest.approx(np.trapezoid(flow, run.t), rel=1e-4)


def test_a_heavier_vehicle_needs_a_longer_roll_and_a_faster_lift_off(roll, run):
    light = T.takeoff(roll, 200000.0, {"throttle": 1.0})
    assert light.distance_ft < run.distance_ft and light.liftoff_speed_ft_s < run.liftoff_speed_ft_s
    # at one attitude the wings carry W - T sin(alpha): V_LO^2 scales as that (CL and T nearly fixed)
    a = 11.5 * DEG
    v200 = T.liftoff_speed(roll, 200000.0, a, {"throttle": 1.0})
    v300 = T.liftoff_speed(roll, 300000.0, a, {"throttle": 1.0})
    t200, t300 = (_y(roll, v, a, w)[1]["thrust"] for v, w in ((v200, 200000.0), (v300, 300000.0)))
    hand = math.sqrt((300000.0 - t300 * math.sin(a)) / (200000.0 - t200 * math.sin(a)))
    assert v300 / v200 == pytest.approx(hand, rel=0.03)


def test_too_little_thrust_stops_on_the_runway_not_in_the_air(roll):
    r = T.takeoff(roll, 300000.0, {"throttle": 0.02}, rotation_speed_ft_s=300.0, runway_ft=20000.0)
    assert not r.lifted_off and r.end in ("standstill", "runway end", "time limit")


def test_bad_inputs_are_refused_naming_them(roll):
    from ghv_casadi.errors import GHVInputError
    with pytest.raises(GHVInputError, match="weight: 1e\\+06 lbf is outside"):
        T.takeoff(roll, 1e6)
    with pytest.raises(GHVInputError, match="rotation_alpha: 15 deg is outside"):
        T.takeoff(roll, 300000.0, rotation_alpha_rad=15 * DEG)
    with pytest.raises(GHVInputError, match="rotation_rate"):
        T.takeoff(roll, 300000.0, rotation_rate_rad_s=0.0)


# ------------------------------------------------------------------ the command
def test_ghv_takeoff_reports_the_roll_and_writes_its_files(tmp_path, capsys):
    out, png = tmp_path / "to.csv", tmp_path / "to.png"
    assert main(["takeoff", "-o", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "ground roll" in text and "lift-off" in text and "tail strike 12.77 deg" in text
    lines = out.read_text().splitlines()
    assert lines[0].startswith("t_s,distance_ft,velocity_kt,weight_lbf,alpha_deg,brake,mach,lift_lbf")
    assert png.stat().st_size > 10000
    assert main(["takeoff", "--weight", "250000", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["lifted_off"] and 1000 < doc["ground_roll_ft"] < 10000
    assert doc["liftoff_speed_kt"] == pytest.approx(doc["liftoff_speed_ft_s"] / FT_S_PER_KT)


@pytest.mark.parametrize("argv,needle", [
    (["takeoff", "--throttle", "2"], "--throttle = 2 is outside the valid range [0, 1]"),
    (["takeoff", "--weight", "50000"], "weight: 50000 lbf is outside the model's range [140000, 300000] lbf"),
    (["takeoff", "--rotation-alpha", "14"], "rotation_alpha: 14 deg is outside"),
    (["takeoff", "--rotation-speed", "0"], "--rotation-speed = 0 kt is outside"),
    (["takeoff", "--runway", "nan"], "must be finite"),
    (["takeoff", "-o", "x.txt"], "must end in .csv or .json"),
    (["takeoff", "--plot", "x.gif"], "must end in .png or .pdf or .svg"),
    (["takeoff", "--vehicle", "nosuch"], "unknown vehicle 'nosuch'"),
    (["landing", "--brake", "2"], "--brake = 2 is outside the valid range [0, 1]"),
    (["landing", "--weight", "1e6"], "weight: 1e+06 lbf is outside"),
    (["landing", "--touchdown-alpha", "13"], "touchdown_alpha: 13 deg is outside"),
    (["landing", "--touchdown-speed", "5000"], "--touchdown-speed = 5000 kt is outside"),
    (["landing", "--hold", "-1"], "--hold = -1 s is outside"),
    (["landing", "-o", "x.txt"], "must end in .csv or .json"),
])
def test_bad_runway_input_exits_2_with_one_line_and_no_file(tmp_path, capsys, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err
    assert not list(tmp_path.iterdir())


def test_the_report_says_whether_lift_off_stays_within_the_tyre_rating(run, roll):
    rating = roll.vehicle.tyre_speed_rating_ft_s
    assert rating == pytest.approx(263 * 5280 / 3600, rel=1e-3)       # 263 mph
    assert run.summary()["within_tyre_rating"] is (run.liftoff_speed_ft_s <= rating)
    assert T.takeoff(roll, 200000.0, {"throttle": 1.0}).summary()["within_tyre_rating"]


def test_no_lift_off_exits_3_with_the_report_and_no_file(tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["takeoff", "--throttle", "0.05", "--rotation-speed", "150", "--runway", "8000", "-o", str(out),
                 "--json"]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "failed" and not doc["lifted_off"] and doc["end"] == "runway end"
    assert not out.exists()


# ------------------------------------------------------------------ the landing
@pytest.fixture(scope="module")
def landed(roll):
    return T.landing_roll(roll, 140000.0)


def test_the_landing_rolls_to_a_stop_with_the_wheels_pressing(landed, roll):
    assert landed.stopped and landed.end == "stop"
    assert abs(landed.x[-1, roll.states.index("velocity")]) < 1e-6
    n = landed.y[:, roll.outputs.index("normal_force")]
    assert n[0] == pytest.approx(0.0, abs=1.0) and np.all(n[1:] > -1e-3)
    # braked at mu 0.4: the deceleration is the friction's plus the drag's, never more than 0.5 g
    assert 0.40 < landed.max_deceleration_g < 0.5


def test_the_braked_part_of_the_landing_is_the_hand_integral(roll, landed):
    """From the moment the brakes come on (nose down, alpha 0, engine idle) to the stop: the distance
    integrated in time equals s = integral m V dV / (D + mu_brake N) at that mass to 1e-3."""
    k = np.searchsorted(landed.t, landed.brakes_on_s)
    iv, ix = roll.states.index("velocity"), roll.states.index("distance")
    v_on, s_on = landed.x[k, iv], landed.x[k, ix]
    assert landed.t[k] == pytest.approx(landed.brakes_on_s)
    hand = T.distance_by_quadrature(roll, landed.x[k, roll.states.index("weight")], v_on, 0.0, {"brake": 1.0})
    assert hand == pytest.approx(landed.distance_ft - s_on, rel=1e-3)


def test_the_landing_dissipates_its_kinetic_energy_as_work(landed):
    ke, work = T.energy_balance(landed)
    assert ke < -1e8 and work == pytest.approx(ke, rel=2e-5)


def test_the_glides_end_weight_cannot_land_on_these_tyres_but_the_empty_vehicle_can(roll, landed):
    """The reentry glides of ocp/ end at 243,000 lb (docs/mission.md): its touchdown speed is above the
    tyres' rating; at the 140,000-lb empty weight it is within (so a fuel dump is needed)."""
    heavy = T.landing_roll(roll, 243000.0)
    assert not heavy.summary()["within_tyre_rating"] and landed.summary()["within_tyre_rating"]
    assert heavy.distance_ft > landed.distance_ft


def test_ghv_landing_reports_and_writes(tmp_path, capsys):
    out, png = tmp_path / "l.json", tmp_path / "l.png"
    assert main(["landing", "-o", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "landing roll" in text and "brakes on" in text
    doc = json.loads(out.read_text())
    assert doc["stopped"] and doc["trajectory"][-1]["velocity_kt"] == pytest.approx(0.0, abs=1e-6)
    assert png.stat().st_size > 10000
    assert main(["landing", "--brake", "0", "--runway", "3000", "--json"]) == 3
    assert json.loads(capsys.readouterr().out)["status"] == "failed"




# ------------------------------------------------------------------ the take-off as a trajectory problem
@pytest.mark.slow
def test_the_take_off_problem_rolls_lifts_off_and_climbs_to_the_screen_height(roll, run):
    """ocp/takeoff.toml: the ground roll (ghv_ground_roll) and the climb-out (ghv_point_mass) as one
    problem, minimum time to 35 ft: lift-off where the wheels unload, the controls continuous across
    it, the states of the same name linked; the roll close to the simulated one at a fixed rotation
    (same vehicle, a different attitude history) and its energy balance exact to the transcription."""
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run as solve
    res = solve(problem_file.load(problem_file.resolve("takeoff.toml")), progress=False)
    sol = res.solution
    assert sol.converged and res.max_error <= 1e-3
    ground, air = sol.phases
    t, x, u, y = ground.dense()
    n = y[ground.model.outputs.index("normal_force")]
    assert abs(n[-1]) < 1.0 and n.min() > -1.0
    for name in ("alpha", "throttle"):
        assert ground.u[ground.model.controls.index(name), -1] == pytest.approx(
            air.u[air.model.controls.index(name), 0], abs=1e-9)
    for name in ("velocity", "weight"):
        assert ground.x[ground.model.states.index(name), -1] == pytest.approx(
            air.x[air.model.states.index(name), 0], rel=1e-9)
    assert air.x[air.model.states.index("altitude"), -1] == pytest.approx(35.0, abs=1e-6)
    distance = ground.x[ground.model.states.index("distance"), -1]
    assert distance == pytest.approx(run.distance_ft, rel=0.1)
    assert sol.final_time_s < run.time_s + 10.0
    # work-energy over the roll from the transcription's own points (trapezoid on the dense samples)
    v, w = x[ground.model.states.index("velocity")], x[ground.model.states.index("weight")]
    xdot = np.array([np.asarray(ground.model.f(x[:, k], u[:, k], ground.phase.params)[0]).ravel()
                     for k in range(len(t))])
    m = w / G0_FT_S2
    work = np.trapezoid(m * xdot[:, 1] * v + 0.5 * xdot[:, 2] / G0_FT_S2 * v ** 2, t)
    assert work == pytest.approx(0.5 * m[-1] * v[-1] ** 2, rel=1e-3)


@pytest.mark.slow
def test_the_landing_problem_touches_down_within_the_limits_and_stops(roll):
    """ocp/landing.toml: the flare from 50 ft (ghv_point_mass) and the braked roll (ghv_ground_roll),
    minimum time: touchdown at altitude 0 with a sink rate <= 10 ft/s, alpha below the tail strike and
    the speed within the tyre rating; the roll ends at rest with the wheels pressing; the kinetic
    energy at touchdown is the work of drag and friction over the roll."""
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run as solve
    res = solve(problem_file.load(problem_file.resolve("landing.toml")), progress=False)
    sol = res.solution
    assert sol.converged and res.max_error <= 1e-3
    air, ground = sol.phases
    _, xa, ua, ya = air.dense()
    assert xa[air.model.states.index("altitude"), -1] == pytest.approx(0.0, abs=1e-6)
    sink = -ya[air.model.outputs.index("vertical_speed"), -1]
    assert 0.0 <= sink <= 10.0 + 1e-6
    v_td = xa[air.model.states.index("velocity"), -1]
    assert v_td <= roll.vehicle.tyre_speed_rating_ft_s + 1e-6
    assert ua[air.model.controls.index("alpha")].max() <= roll.vehicle.tail_strike_rad
    t, x, u, y = ground.dense()
    iv = ground.model.states.index("velocity")
    assert x[iv, -1] == pytest.approx(0.0, abs=1e-6) and y[ground.model.outputs.index("normal_force")].min() > -1.0
    xdot = np.array([np.asarray(ground.model.f(x[:, k], u[:, k], ground.phase.params)[0]).ravel()
                     for k in range(len(t))])
    m = x[ground.model.states.index("weight")] / G0_FT_S2
    work = np.trapezoid(m * xdot[:, iv] * x[iv], t)
    assert work == pytest.approx(-0.5 * m[0] * x[iv, 0] ** 2, rel=1e-3)


def test_a_phase_may_fly_its_own_builder_options(tmp_path):
    """[[phase]] options (over [problem.options]): the roll on the Keshmiri engine, the flight on the
    TM deck, as ocp/ascent_runway.toml; a bad phase option is reported at that phase's key."""
    from ghv_casadi.interface import problem_file
    p = problem_file.load(problem_file.resolve("ascent_runway.toml"))
    engines = [ph.model.info.get("propulsion_model") for ph in p.phases]
    assert engines == ["keshmiri", "tm102610", "tm102610", "tm102610"]
    assert p.phases[1].model is p.phases[2].model            # one model for the phases that share options
    text = problem_file.resolve("ascent_runway.toml").read_text().replace(
        'options = { propulsion = { model = "keshmiri" } }', 'options = { propulsion = { model = "warp" } }')
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(problem_file.ProblemFileError, match=r"phase\[0\]\.options\.propulsion"):
        problem_file.load(bad)


def test_a_jettisoned_state_may_drop_at_a_junction_but_never_rise(tmp_path):
    """Problem.jettison: the weight link of a two-phase problem becomes next - previous in (-inf, 0]
    (a dump), the other links stay equalities; a name no two phases have is refused, in a file too."""
    from dataclasses import replace

    from ghv_casadi.errors import GHVInputError
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.nlp import CollocationNLP
    p = problem_file.load(problem_file.resolve("landing.toml"))
    nlp = CollocationNLP(replace(p, jettison=["weight"]))
    rows = {info[2]: k for k, (info, _) in enumerate(nlp.g_info) if info[1] == "link"}
    assert nlp.lbg[rows["weight"]] == -np.inf and nlp.ubg[rows["weight"]] == 0.0
    assert nlp.lbg[rows["velocity"]] == nlp.ubg[rows["velocity"]] == 0.0
    with pytest.raises(GHVInputError, match="jettison: 'altitude' is not a state of two phases"):
        replace(p, jettison=["altitude"])
    text = problem_file.resolve("landing.toml").read_text().replace("\nlink_controls = [",
                                                                   '\njettison = "weight"\nlink_controls = [')
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(problem_file.ProblemFileError, match="key 'problem.jettison': expected a list of names"):
        problem_file.load(bad)


@pytest.mark.slow
def test_the_whole_mission_flies_runway_to_the_highest_energy_and_back_to_a_stop(roll):
    """ocp/mission.toml (ascent_runway.toml's four phases, orbit.toml's rocket burn, return.toml's six;
    it stands for those files' solves, which CI's ten minutes do not hold as well): converged on a
    refined mesh; lift-off where the wheels unload within the roll's speed cap; the handover at Mach 12
    above 100,000 ft in level flight; the propellant burnt within the 160,000 lb aboard and, on the
    air-breathing ascent, its heat above the mechanical energy gained (the first law); the burn's
    inertial speed gain within the rocket equation, its end suborbital and short of a 100-nmi orbit;
    the weight never rising, all the propellant burnt to the 145,000-lb landing weight; the
    Earth-relative mechanical energy never rising in the unpowered return; touchdown within the
    sink-rate, attitude and tyre limits; a stop."""
    from ghv_casadi import HYDROGEN_LHV_BTU_PER_LBM
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run as solve
    from ghv_casadi.physics import orbit
    from ghv_casadi.physics.earth import SphericalEarth
    res = solve(problem_file.load(problem_file.resolve("mission.toml")), progress=False)
    sol = res.solution
    assert sol.converged and res.max_error <= 1e-3
    ph = sol.phases
    assert [p.phase.name for p in ph][:5] == ["roll", "subsonic", "transonic", "corridor", "rocket burn"]
    _, x, _, y = ph[0].dense()
    assert abs(y[ph[0].model.outputs.index("normal_force"), -1]) < 1.0
    assert x[ph[0].model.states.index("velocity")].max() <= 510.0 + 1e-3      # IPOPT's bound tolerance
    top = ph[3].model.states.as_dict(ph[3].x[:, -1])
    _, _, _, y3 = ph[3].dense()
    assert y3[ph[3].model.outputs.index("mach"), -1] == pytest.approx(12.0, abs=1e-6)
    assert top["altitude"] >= 100000 - 1e-3 and top["gamma"] == pytest.approx(0.0, abs=1e-9)
    burnt = 300000.0 - top["weight"]
    assert 0 < burnt < 160000.0
    m_top = top["weight"] / G0_FT_S2
    mechanical = 0.5 * m_top * top["velocity"] ** 2 + top["weight"] * top["altitude"]
    assert 0.05 < mechanical / (burnt * HYDROGEN_LHV_BTU_PER_LBM * 778.169) < 1.0
    # the burn: within the rocket equation at the vacuum Isp, suborbital, short of a 100-nmi orbit
    earth, burn = SphericalEarth(), ph[4]
    s = burn.model.states
    el = [orbit.elements(*(burn.x[s.index(k), j] for k in ("altitude", "longitude", "latitude", "velocity", "gamma",
                                                            "heading")), earth) for j in (0, -1)]
    w0, w1 = burn.x[s.index("weight"), 0], burn.x[s.index("weight"), -1]
    gained = el[1]["inertial_velocity"] - el[0]["inertial_velocity"]
    assert 0 < gained < orbit.rocket_equation_delta_v(burn.model.vehicle.engine.rocket.isp_vacuum_s, w0, w1)
    assert el[1]["perigee_altitude"] < 0
    assert el[1]["orbital_energy"] < -earth.mu_ft3_s2 / (2 * (earth.radius_ft + 100 * 6076.115))
    assert sol.objective == pytest.approx(el[1]["orbital_energy"], rel=1e-9)
    weights = np.concatenate([p.x[p.model.states.index("weight")] for p in ph])
    assert np.diff(weights).max() <= 1e-3                     # never rises (IPOPT's bound relaxation)
    assert w1 == pytest.approx(145000.0, abs=1e-2)             # all the propellant burnt, the reserve kept
    _assert_unpowered_energy_never_rises(ph[5:-1])
    _assert_touchdown_and_stop(ph[-2], ph[-1], roll)
    # the runway: the approach ends over its threshold (66 deg E on the equator) on its heading (270 deg),
    # and the wings-level flare lands on its line, west of the threshold by the flare's ground distance
    approach, flare = ph[-3], ph[-2]
    end = approach.model.states.as_dict(approach.x[:, -1])
    assert (end["longitude"], end["latitude"], end["heading"]) == pytest.approx((66 * DEG, 0.0, 270 * DEG), abs=1e-8)
    t, x, _, _ = flare.dense(40)
    s = flare.model.states
    assert np.ptp(x[s.index("heading")]) < 1e-3 and np.abs(x[s.index("latitude")]).max() < 1e-6
    ground = np.sum(0.5 * np.diff(t) * (lambda g: g[1:] + g[:-1])(
        x[s.index("velocity")] * np.cos(x[s.index("gamma")]) / (earth.radius_ft + x[s.index("altitude")])))
    # within the transcription's accuracy (the mesh tolerance 1e-3 of the distance flown: ~5 ft)
    assert x[s.index("longitude"), -1] == pytest.approx(66 * DEG - ground, abs=1e-3 * ground)
    assert ground * earth.radius_ft > 2000.0
    summary = sol.summary()["phases"]
    assert not any("dropped_at_start_lbf" in p for p in summary)       # nothing dumped
    assert any(b["signal"] == "dynamic_pressure_psf" for b in summary[3]["binding"])


def _assert_unpowered_energy_never_rises(phases):
    """The Earth-relative mechanical energy (kinetic, inverse-square gravity, the rotation's
    centrifugal potential) along unpowered point-mass phases never rises: lift and the Coriolis
    force do no work, drag only takes."""
    from ghv_casadi.physics.earth import SphericalEarth
    earth, energy = SphericalEarth(), []
    for ps in phases:
        _, x, _, _ = ps.dense()
        s = ps.model.states
        r = earth.radius_ft + x[s.index("altitude")]
        energy.append(0.5 * x[s.index("velocity")] ** 2 - earth.mu_ft3_s2 / r
                      - 0.5 * (earth.rotation_rad_s * r * np.cos(x[s.index("latitude")])) ** 2)
    energy = np.concatenate(energy)
    assert np.diff(energy).max() <= 1e-9 * abs(energy[0])


def _assert_touchdown_and_stop(flare, ground, roll):
    """The flare ends on the runway within the sink-rate (10 ft/s), attitude (the tail strike) and
    tyre limits (IPOPT's bound tolerance allowed), and the roll after it at rest."""
    _, x, u, y = flare.dense()
    assert x[flare.model.states.index("altitude"), -1] == pytest.approx(0.0, abs=1e-6)
    assert -y[flare.model.outputs.index("vertical_speed"), -1] <= 10.0 + 1e-6
    assert x[flare.model.states.index("velocity"), -1] <= roll.vehicle.tyre_speed_rating_ft_s + 1e-4
    assert u[flare.model.controls.index("alpha")].max() <= roll.vehicle.tail_strike_rad
    assert ground.x[ground.model.states.index("velocity"), -1] == pytest.approx(0.0, abs=1e-6)
