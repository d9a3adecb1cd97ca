"""Simulation and flight control (issue 11): invariants, stop events, linear vs nonlinear, the holds,
the LQR's eigenvalues, the Earth-effect ratios, CVODES vs RK4, the scenario files and the CLI."""
import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import ghv_casadi as ghv
from ghv_casadi.analysis.closed_loop import ClosedLoop, Limit
from ghv_casadi.analysis.earth_effects import earth_effects
from ghv_casadi.analysis.inputs import Doublet, Multistep3211, Step, Table, Tables
from ghv_casadi.analysis.simulate import Simulator, simulate
from ghv_casadi.control import LQR, PitchNDI
from ghv_casadi.control.lqr import design_lqr
from ghv_casadi.core.data import scenarios_dir
from ghv_casadi.core.model import Model
from ghv_casadi.core.signals import Signal
from ghv_casadi.interface import scenario_file
from ghv_casadi.interface.cli import main
from ghv_casadi.physics.earth import SphericalEarth
from ghv_casadi.physics.eom import point_mass as pm
from ghv_casadi.physics.eom import rigid_body as rb
from ghv_casadi.physics.frames import quaternion_from_euler
from ghv_casadi.units import DEG, G0_FT_S2

J = np.array([[8.0e5, 0.0, -2.0e4], [0.0, 8.0e6, 0.0], [-2.0e4, 0.0, 8.2e6]])


def _spherical_body(earth):
    """A drag-free, unpowered rigid body over a spherical Earth; outputs: specific energy (Earth-relative
    speed = inertial on a non-rotating Earth), |J w| and the rotational kinetic energy."""
    x = ca.SX.sym("x", 13)
    xdot, _, _ = rb.spherical_earth(x, ca.DM.zeros(3), ca.DM.zeros(3), 1e4, ca.DM(J), earth, 0.0)
    r = earth.radius_ft + x[12]
    w = x[7:10]
    y = ca.vertcat(0.5 * ca.sumsqr(x[0:3]) - earth.mu_ft3_s2 / r, ca.norm_2(ca.mtimes(ca.DM(J), w)),
                   0.5 * ca.dot(w, ca.mtimes(ca.DM(J), w)), x[12])
    f = ca.Function("body", [x, ca.SX.sym("u", 0), ca.SX.sym("p", 0)], [xdot, y], ["x", "u", "p"], ["xdot", "y"])
    states = [Signal(n, "-", 1, -np.inf, np.inf, n) for n in rb.SPHERICAL_STATES]
    states[12] = Signal("altitude", "ft", 1e5, -np.inf, np.inf, "altitude")
    outs = [Signal(n, "-", 1, -np.inf, np.inf, n) for n in ("energy", "H", "rot_energy", "alt")]
    return Model("body", f, states, [], [], outs, [], {})


def test_unpowered_flight_conserves_energy_and_angular_momentum():
    model = _spherical_body(SphericalEarth(rotation_rad_s=0.0))
    q = np.asarray(quaternion_from_euler(0.1, 0.05, 1.2)).ravel()
    x0 = np.concatenate([[15000.0, 300.0, -800.0], q, [0.2, -0.05, 0.1], [0.1, 0.3, 200000.0]])
    sim = simulate(model, x0, [], 100.0, 0.01, compile=False)
    E, H, K = sim.output("energy"), sim.output("H"), sim.output("rot_energy")
    assert np.ptp(sim.output("alt")) > 1e4                   # the motion is not trivial
    assert np.max(np.abs(E / E[0] - 1)) < 1e-8
    assert np.max(np.abs(H / H[0] - 1)) < 1e-8
    assert np.max(np.abs(K / K[0] - 1)) < 1e-8


def _fall_model():
    """Vertical free fall: x = [h, v], h_dot = v, v_dot = -g; outputs h and a NaN past h < -100."""
    x = ca.SX.sym("x", 2)
    f = ca.Function("fall", [x, ca.SX.sym("u", 0), ca.SX.sym("p", 0)],
                    [ca.vertcat(x[1], -G0_FT_S2), ca.vertcat(x[0], ca.sqrt(x[0] + 100.0))], ["x", "u", "p"],
                    ["xdot", "y"])
    return Model("fall", f, [Signal("altitude", "ft", 1e3, -np.inf, np.inf, "h"),
                             Signal("vz", "ft/s", 1e2, -np.inf, np.inf, "v")], [],
                 [], [Signal("h", "ft", 1e3, -np.inf, np.inf, "h"), Signal("root", "-", 1, -np.inf, np.inf, "r")],
                 [], {})


def test_stop_events_fire_within_one_step():
    m = _fall_model()
    h0 = 1000.0
    impact = np.sqrt(2 * h0 / G0_FT_S2)
    for method, dt in (("rk4", 0.01), ("cvodes", 0.01)):
        sim = simulate(m, [h0, 0.0], [], 20.0, dt, method=method)
        assert sim.status == "stopped" and "altitude reached 0 ft" in sim.stop_reason
        # the run ends on the crossing, linear between the two samples around it (the chord of the
        # parabola crosses within g dt^2 / 8 of the impact)
        assert sim.final_time_s == pytest.approx(impact, abs=G0_FT_S2 * dt ** 2 / 8 / np.sqrt(2 * G0_FT_S2 * h0) + 1e-9)
        assert sim.state("altitude")[-1] == pytest.approx(0.0, abs=1e-9) and sim.state("altitude")[-2] > 0
    # an output limit, with its value and bound in the reason
    sim = simulate(m, [h0, 0.0], [], 20.0, 0.01, limits=[Limit("vz", -100.0, np.inf)])
    t_lim = 100.0 / G0_FT_S2
    assert sim.final_time_s == pytest.approx(t_lim, abs=1e-9) and "vz" in sim.stop_reason     # vz is linear in t
    assert sim.state("vz")[-1] == pytest.approx(-100.0, abs=1e-9)
    # the run returns the trajectory up to the event, not an exception; a NaN ends it too
    m2 = _fall_model()
    sim = Simulator(m2, [h0, 0.0], [], validity=False).run(20.0)
    assert sim.t[-1] < 20.0


def test_non_finite_state_stops_the_run():
    x = ca.SX.sym("x")
    f = ca.Function("blow", [x, ca.SX.sym("u", 0), ca.SX.sym("p", 0)], [ca.sqrt(1.0 - x) + 0.5, x],
                    ["x", "u", "p"], ["xdot", "y"])        # crosses x = 1, where sqrt(1 - x) is NaN
    sig = [Signal("s", "-", 1, -np.inf, np.inf, "s")]
    m = Model("blow", f, sig, [], [], [Signal("y", "-", 1, -np.inf, np.inf, "y")], [], {})
    sim = simulate(m, [0.0], [], 10.0, 0.01)
    assert sim.status == "stopped" and "non-finite" in sim.stop_reason
    assert np.all(np.isfinite(sim.x))


def test_input_signals():
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.2, 4.5, 5.5, 6.5, 7.5, 8.0])
    d = Doublet(2.0, 1.0, 1.0)(t)
    np.testing.assert_allclose(d, [0, 0, 2, 2, -2, -2, 0, 0, 0, 0, 0, 0])
    s3211 = Multistep3211(1.0, 1.0, 0.0)(np.arange(8) + 0.5)
    np.testing.assert_allclose(s3211, [1, 1, 1, -1, -1, 1, -1, 0])
    tab = Table((0.0, 1.0, 3.0), (0.0, 2.0, -2.0))
    np.testing.assert_allclose(tab([-1.0, 0.5, 2.0, 5.0]), [0.0, 1.0, 0.0, -2.0])
    np.testing.assert_allclose((Step(1.5, 2.0) + 0.5)([1.0, 2.0]), [0.5, 2.0])
    with pytest.raises(ghv.GHVInputError, match="pulse_s"):
        Doublet(1.0, 0.0)


def test_table_sets_are_the_piecewise_linear_tables_at_a_cost_that_does_not_grow_with_the_breakpoints():
    """Tables (one interpolant lookup for every table on a grid, as the guidance's plan schedules):
    the values of np.interp held constant outside the grid, the slope of the segment (AD against a
    central difference), and a graph whose size does not grow with the breakpoints (a sum of hinge
    functions grows by three operations a breakpoint and a table)."""
    rng = np.random.default_rng(7)
    t = ca.SX.sym("t")
    sizes = []
    for n in (20, 2000):
        grid = np.cumsum(rng.uniform(0.1, 2.0, n))
        vals = rng.normal(size=(5, n))
        tabs = Tables(grid, vals)
        f = ca.Function("f", [t], [tabs.expr(t), ca.jacobian(tabs.expr(t), t)])
        ts = np.concatenate([[grid[0] - 3.0], rng.uniform(grid[0], grid[-1], 50), [grid[-1] + 3.0]])
        for tk in ts:
            v, dv = (np.asarray(o).ravel() for o in f(tk))
            np.testing.assert_allclose(v, [np.interp(tk, grid, row) for row in vals], atol=1e-12)
            if grid[0] < tk < grid[-1]:
                h = min(1e-7 * (1 + abs(tk)), 0.25 * np.min(np.abs(grid - tk)))     # not across a kink
                fd = ([np.interp(tk + h, grid, row) for row in vals] - np.array([np.interp(tk - h, grid, row)
                                                                              for row in vals])) / (2 * h)
                np.testing.assert_allclose(dv, fd, rtol=1e-5, atol=1e-6)
            else:
                np.testing.assert_allclose(dv, 0.0)
        np.testing.assert_allclose(tabs(ts), [[np.interp(tk, grid, row) for tk in ts] for row in vals])
        sizes.append(f.n_instructions())
    assert sizes[1] == sizes[0]
    with pytest.raises(ghv.GHVInputError, match="increase strictly"):
        Tables([0.0, 1.0, 1.0], [[1.0, 2.0, 3.0]])


@pytest.fixture(scope="module")
def m5():
    """The GHV (flat Earth) trimmed level at Mach 5, 65,000 ft (Keshmiri et al., AIAA 2006-6694), and its
    exact linear model with the weight as a state (the throttle also drives the fuel flow)."""
    m = ghv.ghv_model("flat")
    r = ghv.solve_trim(m, ghv.trim(m, "level", mach=5.0, altitude_ft=65000.0))
    states = ["airspeed", "altitude", "alpha", "theta", "q", "beta", "phi", "p", "r", "weight"]
    return m, r, ghv.linearize(r, states=states)


def _linear_response(lin, inputs, t_final, dt=0.01):
    """RK4 of the linear model with the same input signals (perturbations on the named inputs)."""
    A, B = lin.A, lin.B
    idx = {n: lin.input_names.index(n) for n in inputs}

    def du(t):
        d = np.zeros(B.shape[1])
        for n, s in inputs.items():
            d[idx[n]] = float(s(t)[0])
        return d

    def f(t, x):
        return A @ x + B @ du(t)

    x, out = np.zeros(A.shape[0]), []
    for k in range(int(round(t_final / dt))):
        out.append(x.copy())
        tk = k * dt
        k1 = f(tk, x)
        k2 = f(tk + dt / 2, x + dt / 2 * k1)
        k3 = f(tk + dt / 2, x + dt / 2 * k2)
        k4 = f(tk + dt, x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    out.append(x)
    return np.array(out)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["doublet", "throttle"])
def test_linear_and_nonlinear_agree_for_small_inputs_and_part_for_large(m5, kind):
    """Open loop at Mach 5, 65,000 ft.  The airframe is unstable (a real pole near +1.9 1/s), so 3 s.
    Responses are taken against the unforced nonlinear run (the trim burns fuel).  Bounds: a 0.01 deg
    elevon doublet, or a 0.001 throttle step, within 1 % of the linear response (alpha, airspeed);
    a 1 deg doublet more than 10 % off in alpha; a 0.5 throttle step (thrust is linear in the
    throttle, so the channel stays nearly linear) at least twice as far off in altitude as the small one."""
    m, r, lin = m5
    T = 3.0
    base = simulate(m, r.x, r.u, T, 0.01)
    errs = {}
    for amp in ((0.01 * DEG, 1.0 * DEG) if kind == "doublet" else (0.001, 0.5)):
        if kind == "doublet":
            inp = {"right_elevon": Doublet(amp, 0.5, 0.5), "left_elevon": Doublet(amp, 0.5, 0.5)}
        else:
            inp = {"throttle": Step(amp, 0.5)}
        sim = simulate(m, r.x, r.u, T, 0.01, inputs=inp)
        lr = _linear_response(lin, inp, T)
        for name in ("alpha", "airspeed", "altitude"):
            nl = sim.signal(name) - base.signal(name)
            li = lr[:, lin.state_names.index(name)]
            errs[amp, name] = np.max(np.abs(nl - li)) / np.max(np.abs(li))
    small, large = sorted({a for a, _ in errs})
    assert errs[small, "alpha"] < 0.01 and (kind == "doublet" or errs[small, "airspeed"] < 0.01)
    if kind == "doublet":
        assert errs[large, "alpha"] > 0.1
    else:
        assert errs[large, "altitude"] > 2 * errs[small, "altitude"]


def test_lqr_closed_loop_has_the_designed_eigenvalues(m5):
    """Designed on the whole longitudinal set (with the weight: the throttle drives the fuel flow, which
    changes the mass the dynamics see), the closed loop's Jacobian, by AD through the closed-loop graph
    in the model's own (quaternion) states, has every designed eigenvalue."""
    m, r, lin = m5
    states = ["airspeed", "alpha", "theta", "q", "altitude", "weight"]
    design = design_lqr(lin, states, ["pitch", "throttle"], [1e-4, 100.0, 100.0, 10.0, 1e-6, 1e-8], [10.0, 1.0], m)
    assert np.all(design.eigenvalues.real < 0)
    loop = ClosedLoop(m, r.u, controllers=[LQR(design)], actuators=(), validity=False)
    z0 = loop.initial(r.x, r.p)
    loop.build()
    z, t = ca.SX.sym("z", len(z0)), ca.SX.sym("t")
    A_cl = np.asarray(ca.Function("j", [z], [ca.jacobian(loop.F(t, z, loop.loop_params(r.p)), z)])(z0))
    eig = np.linalg.eigvals(A_cl)
    for lam in design.eigenvalues:
        assert np.min(np.abs(eig - lam)) < 1e-6 * max(1.0, abs(lam))


@pytest.mark.slow
def test_lqr_rejects_a_doublet_that_diverges_open_loop(m5):
    """The LQR on the exact linear model stabilises the unstable airframe: a 1 deg doublet dies out (the
    run with it ends within 0.001 deg of alpha of the run without, which drifts slowly with the fuel burn),
    while open loop the same doublet drives alpha out of the data within 20 s."""
    m, r, lin = m5
    design = design_lqr(lin, ["airspeed", "alpha", "theta", "q", "altitude"], ["pitch", "throttle"],
                        [1e-4, 100.0, 100.0, 10.0, 1e-6], [10.0, 1.0], m)
    inp = {"right_elevon": Doublet(1 * DEG, 0.5, 0.5), "left_elevon": Doublet(1 * DEG, 0.5, 0.5)}
    kw = {"controllers": [LQR(design)], "actuators": None}
    hit = simulate(m, r.x, r.u, 20.0, 0.01, inputs=inp, **kw)
    calm = simulate(m, r.x, r.u, 20.0, 0.01, **kw)
    assert hit.status == calm.status == "completed"
    assert np.max(np.abs(hit.output("alpha") - calm.output("alpha"))) > 0.1 * DEG
    assert abs(hit.output("alpha")[-1] - calm.output("alpha")[-1]) < 1e-3 * DEG
    free = simulate(m, r.x, r.u, 20.0, 0.01, inputs=inp, validity=True)
    assert free.status == "stopped" and "alpha" in free.stop_reason


def _scenario_alpha_error(name, window):
    sc = scenario_file.load(name)
    sim = sc.run()
    # to the end, or to where the vehicle's limits end the flight (the hold descends into 2,260 psf)
    assert sim.status == "completed" or "reached the vehicle's limit" in sim.stop_reason
    sel = (sim.t >= window[0]) & (sim.t <= window[1])
    err = np.max(np.abs(sim.output("alpha")[sel] - sim.signal("alpha_command")[sel])) / DEG
    surf = np.max(np.abs(np.c_[sim.control("right_elevon"), sim.control("left_elevon")])) / DEG
    np.testing.assert_array_equal(sim.signal("right_elevon"), sim.control("right_elevon"))   # controls by name too
    return sim, err, surf


@pytest.mark.slow
def test_ndi_alpha_hold_holds_its_command_at_60_km():
    """reentry_pitch_hold_ndi.toml: alpha held within 0.1 deg after the first 10 s, from 32 psf until the
    dynamic pressure reaches the vehicle's 2,260-psf limit at 98.4 s (of the 100 s of Wang, Liu & Li's
    reentry case on the GHV), the elevons inside +-20 deg."""
    sim, err, surf = _scenario_alpha_error("reentry_pitch_hold_ndi.toml", (10.0, 100.0))
    assert 95.0 < sim.final_time_s < 100.0 and "dynamic_pressure" in sim.stop_reason
    assert sim.output("dynamic_pressure")[-1] == pytest.approx(2260.0, rel=1e-9)
    assert err < 0.1 and surf <= 20.0 + 1e-9
    assert sim.output("dynamic_pressure")[-1] > 30 * sim.output("dynamic_pressure")[0]
    assert np.max(np.abs(sim.output("beta"))) < 0.01 * DEG           # the lateral SAS keeps it symmetric


@pytest.mark.slow
def test_pid_alpha_hold_and_the_open_loop_divergence():
    """reentry_pitch_hold_pid.toml: alpha held within 0.1 deg over the whole reentry after the first
    10 s (the NDI's standard: at 32 psf the pitch authority takes seconds to build the pitch rate the
    curving path needs), as the dynamic pressure rises 70x; the same gains with the derivative on the
    pitch rate leave a third more error (0.085 deg against 0.057, measured): the alpha-rate derivative
    is what holds it."""
    sim, err, surf = _scenario_alpha_error("reentry_pitch_hold_pid.toml", (10.0, 100.0))
    assert err < 0.1 and surf <= 20.0 + 1e-9
    assert sim.output("dynamic_pressure")[-1] > 50 * sim.output("dynamic_pressure")[0]
    sc = scenario_file.load("reentry_pitch_hold_pid.toml")
    pid = sc.controllers[0]
    assert pid.derivative == "variable"
    pid.derivative = "rate"
    on_q = sc.run()
    sel = on_q.t >= 10.0
    err_q = np.max(np.abs(on_q.output("alpha")[sel] - on_q.signal("alpha_command")[sel])) / DEG
    assert err_q > 1.3 * err
    open_loop = scenario_file.load("reentry_open_loop.toml").run()
    assert open_loop.status == "stopped" and "alpha" in open_loop.stop_reason
    assert 5.0 < open_loop.final_time_s < 30.0
    assert open_loop.output("alpha")[-1] == pytest.approx(12 * DEG, abs=1e-12)     # ends on the crossing
    assert open_loop.output("alpha")[-2] < 12 * DEG


@pytest.mark.slow
def test_cvodes_agrees_with_rk4_in_closed_loop():
    sc = scenario_file.load("reentry_pitch_hold_ndi.toml")
    kw = {"inputs": sc.inputs, "controllers": sc.controllers, "actuators": None, "validity": True,
          "output_dt_s": 0.1}
    a = Simulator(sc.model, sc.x0, sc.u0, sc.params, method="rk4", dt_s=0.005, compile=False, **kw).run(5.0)
    b = Simulator(sc.model, sc.x0, sc.u0, sc.params, method="cvodes", rtol=1e-9, atol=1e-9, **kw).run(5.0)
    assert a.t.shape == b.t.shape
    for name in ("altitude", "alpha", "q", "airspeed"):
        va, vb = a.signal(name), b.signal(name)
        assert np.max(np.abs(va - vb)) <= 1e-6 * max(1.0, np.max(np.abs(va))) + 1e-9


def test_earth_effects_closed_forms_match_the_equations_of_motion():
    """Each ratio equals the corresponding term of the rotating-Earth point-mass equations (V gamma_dot
    with no applied force at gamma = 0): (a) with rotation off, (b) + (c) heading east, (c) heading north."""
    earth, still = SphericalEarth(), SphericalEarth(rotation_rad_s=0.0)
    x = ca.SX.sym("x", 6)

    def v_gdot(e, xv):
        return float(ca.evalf(ca.substitute(xv[3] * pm.point_mass(x, 0, 0, 0, 1.0, e)[4], x, ca.DM(xv))))

    for mach, alt in ((10.0, 196850.0), (25.0, 98425.0)):
        row = earth_effects([mach], [alt])[0]
        g = row["gravity_ft_s2"]
        east = [alt, 0, 0, row["speed_ft_s"], 0, np.pi / 2]
        north = [alt, 0, 0, row["speed_ft_s"], 0, 0.0]
        assert (v_gdot(still, east) + g) / g * 100 == pytest.approx(row["centrifugal_radius_pct"], rel=1e-9)
        assert (v_gdot(earth, east) - v_gdot(still, east)) / g * 100 == pytest.approx(
            row["coriolis_pct"] + row["centrifugal_rotation_pct"], rel=1e-9)
        assert (v_gdot(earth, north) - v_gdot(still, north)) / g * 100 == pytest.approx(
            row["centrifugal_rotation_pct"], rel=1e-9)


def test_earth_effects_against_wang_et_al_fig_2():
    """Wang, Liu & Li (APISAT 2014) Fig. 2 at 60 km: (a) reaches ~100 % near Mach 25, (c) is 3.47e-3 to
    3.55e-3 of gravity over 30-60 km.  (b): the closed form gives 11.9 % at Mach 25, 60 km; the
    figure's axis tops at ~1.2, a factor of 10 (see docs/simulation.md)."""
    rows = earth_effects(np.arange(0, 26), [30000 / 0.3048, 60000 / 0.3048])
    top = [r for r in rows if r["mach"] == 25 and r["altitude_ft"] > 150000][0]
    assert top["centrifugal_radius_pct"] == pytest.approx(100.0, abs=5.0)
    assert all(0.345 < r["centrifugal_rotation_pct"] < 0.356 for r in rows)
    assert top["coriolis_pct"] == pytest.approx(11.9, abs=0.1)
    north = earth_effects([10.0], [1e5], latitude_rad=0.0, heading_rad=0.0)[0]
    assert north["coriolis_pct"] == pytest.approx(0.0, abs=1e-12)


def test_earth_effects_cli(tmp_path, capsys):
    assert main(["earth-effects", "--mach", "0:25:5", "--alt", "30km,60km", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["rows"]) == 12
    assert set(doc["rows"][0]) >= {"mach", "altitude_ft", "centrifugal_radius_pct", "coriolis_pct",
                                   "centrifugal_rotation_pct"}
    png = tmp_path / "ee.png"
    assert main(["earth-effects", "--plot", str(png)]) == 0 and png.stat().st_size > 1000
    assert main(["earth-effects", "--alt", "100km"]) == 2
    assert "--alt" in capsys.readouterr().err


@pytest.mark.slow
def test_simulate_cli_open_loop_is_a_result(tmp_path, capsys):
    out = tmp_path / "ol.csv"
    assert main(["simulate", "reentry_open_loop.toml", "--json", "--quiet", "-o", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "stopped" and "alpha" in doc["stop_reason"]
    assert doc["final_time_s"] < 100 and "altitude_ft" in doc["final_state"]
    header = out.read_text().splitlines()[0].split(",")
    for col in ("time_s", "mach", "altitude_ft", "alpha_deg", "theta_deg", "q_deg_s", "right_elevon_deg",
                "left_elevon_deg", "rudder_deg", "throttle"):
        assert col in header


@pytest.mark.slow
def test_simulate_cli_hold_writes_its_command(tmp_path, capsys):
    text = (scenario_file.resolve("reentry_pitch_hold_ndi.toml").read_text()
            .replace('value = 100, unit = "s"', 'value = 2, unit = "s"'))
    path = tmp_path / "short.toml"
    path.write_text(text)
    out, mat = tmp_path / "h.csv", tmp_path / "h.mat"
    assert main(["simulate", str(path), "--json", "--quiet", "-o", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "completed" and doc["stop_reason"] is None and doc["final_time_s"] == pytest.approx(2.0)
    assert "alpha_command_deg" in out.read_text().splitlines()[0].split(",")
    assert main(["simulate", str(path), "--quiet", "-o", str(mat)]) == 0
    from scipy.io import loadmat
    d = loadmat(mat)
    assert d["data"].shape[0] == 201


@pytest.mark.parametrize("edit, key", [
    (('kp = { value = 17, unit = "-" }', 'kp = nan'), "controller[0].kp"),
    (('kp = { value = 17, unit = "-" }', 'kp = { value = 17, unit = "deg" }'), "controller[0].kp"),
    (('type = "pitch_pid"', 'type = "fuzzy"'), "controller[0].type"),
    (('mach = 10', 'mach = 40'), "initial.mach"),
    (('mach = 10', 'mach = 10\nsped = 3'), "initial.sped"),
    (('duration = { value = 100, unit = "s" }', 'duration = { value = 100 }'), "scenario.duration"),
    (('duration = { value = 100, unit = "s" }', 'duration = { value = 100.005, unit = "s" }'), "scenario.duration"),
    (('variable = "alpha"', 'variable = "gamma"'), "controller[0].variable"),
    (('[integrator]', '[events]\nvehicle_limits = "yes"\n\n[integrator]'), "events.vehicle_limits"),
    (('[integrator]', '[events]\nlimits = { nose = { upper = 1 } }\n\n[integrator]'), "events.limits.nose"),
])
def test_bad_scenario_files_exit_2_naming_file_and_key(tmp_path, capsys, edit, key):
    text = scenario_file.resolve("reentry_pitch_hold_pid.toml").read_text()
    assert edit[0] in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(edit[0], edit[1], 1))
    out = tmp_path / "never.csv"
    assert main(["simulate", str(path), "--quiet", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and key in err and "Traceback" not in err
    assert not out.exists()


def test_pitch_trim_that_cannot_balance_says_so(tmp_path, capsys):
    text = scenario_file.resolve("reentry_open_loop.toml").read_text().replace(
        'alpha = { value = 3, unit = "deg" }', 'alpha = { value = 9, unit = "deg" }')
    path = tmp_path / "nine.toml"
    path.write_text(text)
    assert main(["simulate", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "initial.pitch_trim" in err and "cannot balance" in err


def test_ndi_inverts_through_the_model():
    """The NDI's effectiveness is the model's own dq_dot/d(delta) (by AD), equal to a central difference."""
    sc = scenario_file.load("reentry_pitch_hold_ndi.toml")
    ndi = [c for c in sc.controllers if isinstance(c, PitchNDI)][0]
    sim = Simulator(sc.model, sc.x0, sc.u0, sc.params, controllers=[ndi], actuators=None, compile=False).run(0.02)
    B = sim.signal("pitch_effectiveness")[0]
    m, iq = sc.model, sc.model.states.index("q")
    h = 1e-4

    def qdot(d):
        u = sc.u0.copy()
        u[m.controls.index("right_elevon")] += d
        u[m.controls.index("left_elevon")] += d
        return m(sc.x0, u, sc.params)[0][iq]

    assert B == pytest.approx((qdot(h) - qdot(-h)) / (2 * h), rel=1e-6)


@pytest.mark.slow
def test_gain_schedule_interpolates_the_designs_and_flies():
    """LQR designs at Mach 4.5, 5, 5.5 (level trims at 65,000 ft): the schedule's gains at each grid
    Mach are that design's (exact: linear interpolation through the breakpoints) and halfway between
    they are the mean; flown, the schedule stabilises the unstable airframe against a doublet."""
    from ghv_casadi.control import GainSchedule, lqr_schedule
    from ghv_casadi.control.schedule import _interp
    m = ghv.ghv_model("flat")
    machs = [4.5, 5.0, 5.5]
    states = ["airspeed", "alpha", "theta", "q", "altitude"]
    designs, trims = lqr_schedule(m, machs, states, ["pitch", "throttle"], [1e-4, 100.0, 100.0, 10.0, 1e-6],
                                  [10.0, 1.0], altitude_ft=65000.0)
    Ks = np.stack([d.K.ravel() for d in designs])
    s = ca.SX.sym("s")
    f = ca.Function("k", [s], [_interp(np.array(machs), Ks, s)])
    for mach, d in zip(machs, designs):
        np.testing.assert_allclose(np.asarray(f(mach)).ravel(), d.K.ravel(), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.asarray(f(4.75)).ravel(), 0.5 * (Ks[0] + Ks[1]), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(f(9.0)).ravel(), Ks[-1], rtol=1e-12)      # held beyond the grid
    sched = GainSchedule(machs, designs, [r.u for r in trims])
    r = trims[1]
    inp = {"right_elevon": Doublet(1 * DEG, 0.5, 0.5), "left_elevon": Doublet(1 * DEG, 0.5, 0.5)}
    sim = simulate(m, r.x, r.u, 20.0, 0.01, inputs=inp, controllers=[sched], actuators=None, validity=True)
    assert sim.status == "completed"
    assert np.max(np.abs(sim.output("alpha")[-200:] - r.output("alpha"))) < 0.05 * DEG


SCENARIO_FILES = sorted(p for p in scenarios_dir().glob("*.toml") if not p.name.startswith(("montecarlo", "fly_")))


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.name)
def test_every_shipped_scenario_file_loads(path):
    sc = scenario_file.load(path)
    assert sc.duration_s > 0 and np.all(np.isfinite(sc.x0)) and sc.name == path.stem


def _fly(name):
    from ghv_casadi.optimal_control.flight import fly_solution
    sol = ghv.run(ghv.load_problem(name)).solution
    assert sol.converged
    return sol, fly_solution(sol, ghv.flight_model_for(sol.phases[0].model))


@pytest.mark.slow
def test_the_corridor_ascent_is_flyable_only_with_an_elevon_margin():
    """ascent.toml's plan trims on the -20 deg elevon limit at its end: flown in 6-DOF (rotating Earth,
    alpha by dynamic inversion, lateral SAS) the elevons saturate and the unstable airframe departs
    before the end.  ascent_flyable.toml (the plan's elevons within +-14 deg) flies with the surfaces
    inside 20 deg, for at most 1 % more fuel, until its propellant runs out 8 s before the plan's end
    (the path drifts: only alpha is tracked, no guidance loop; the drift costs more propellant than the
    plan, which keeps none in reserve), bounded here by the numbers measured (docs/simulation.md)."""
    sol, chk = _fly("ascent.toml")
    assert chk.simulation.status == "stopped" and "alpha" in chk.simulation.stop_reason
    assert chk.saturation_s is not None and chk.simulation.final_time_s < sol.final_time_s
    assert chk.deviations_before_saturation["alpha"] < 1.0 * DEG
    sol2, chk2 = _fly("ascent_flyable.toml")
    assert sol.audit().passed and sol2.audit().passed            # both plans pass their audits
    assert chk2.simulation.status == "stopped" and "empty weight" in chk2.simulation.stop_reason
    assert chk2.simulation.final_time_s > 0.95 * sol2.final_time_s and chk2.saturation_s is None
    assert chk2.simulation.state("weight")[-1] == pytest.approx(140000.0, abs=1e-6)     # ends on the crossing
    assert chk2.peak_surface_rad < 19 * DEG
    fuel = [290000.0 - s.final_state()["weight"] for s in (sol, sol2)]
    assert fuel[0] < fuel[1] < 1.01 * fuel[0]
    assert chk2.deviations["alpha"] < 1.5 * DEG and chk2.deviations["altitude"] < 15000.0
    assert chk2.deviations["mach"] < 1.0


@pytest.mark.slow
def test_the_tracking_guidance_holds_the_flown_ascent_on_its_plan_and_in_the_corridor():
    """Issue 25, item 1: the time-varying LQR designed on the point mass at the plan's samples
    (control/tracking.py).  Its closed-loop eigenvalues along the plan are in the left half-plane, and
    at sampled points they are those of A - B K with A, B from central differences of the model (an
    independent check of the AD Jacobians the design uses).  Flown in 6-DOF, ascent_flyable.toml's
    plan with the margins guidance needs (ascent_guided.toml: 560 <= q <= 2150 psf) meets issue 25's
    numbers: altitude within 1,000 ft, Mach within 0.1, the 500-2260 corridor held (measured: 163 ft,
    0.063, q within 21 psf; ascent_flyable.toml's plan, which rides the corridor's edge, flown alike:
    205 ft, 0.123, 11 psf below the corridor; with the alpha hold alone 10,400 ft and 0.80).  The
    design's thrust_to_alpha (the alpha that buys the speed's rate a unit of throttle would) is the
    ratio of the same differences."""
    from ghv_casadi.optimal_control.flight import fly_solution
    sol = ghv.run(ghv.load_problem("ascent_guided.toml")).solution
    assert sol.converged and sol.audit().passed
    m6 = ghv.flight_model_for(sol.phases[0].model)
    chk = fly_solution(sol, m6, guidance="tvlqr")
    d = chk.tracker.design
    assert d.max_real_eigenvalue < 0
    pm = sol.phases[0].model
    ps = sol.phases[0]
    for k in (0, len(d.t) // 3):            # samples of the first phase: A, B by central differences
        x, u = ps.sample(np.array([d.t[k]]))
        x, u = x[:, 0], u[:, 0]
        ix = [pm.states.index(n) for n in d.states]
        iu = [pm.controls.index(n) for n in d.controls]
        f = lambda xx, uu: pm(xx, uu, ps.phase.params)[0]          # noqa: E731
        A, B = np.zeros((4, 4)), np.zeros((4, len(iu)))
        for j, i in enumerate(ix):
            h = 1e-6 * max(1.0, abs(x[i]))
            e = np.zeros_like(x)
            e[i] = h
            A[:, j] = (f(x + e, u) - f(x - e, u))[ix] / (2 * h)
        for j, i in enumerate(iu):
            h = 1e-6
            e = np.zeros_like(u)
            e[i] = h
            B[:, j] = (f(x, u + e) - f(x, u - e))[ix] / (2 * h)
        iv, ia, it = (d.states.index("velocity"), d.controls.index("alpha"), d.controls.index("throttle"))
        if B[iv, ia] < 0 < B[iv, it]:          # the alpha that stands for a unit of throttle, by differences
            assert d.thrust_to_alpha[k] == pytest.approx(B[iv, it] / -B[iv, ia], rel=1e-4)
        keep = np.flatnonzero(np.isfinite(d.eigenvalues[k]))
        K = d.K[k][:, keep]
        ev = np.sort_complex(np.linalg.eigvals(A[np.ix_(keep, keep)] - B[keep] @ K))
        assert np.allclose(ev, np.sort_complex(d.eigenvalues[k][keep]), rtol=1e-4, atol=1e-7)
    assert chk.simulation.status == "completed" and chk.saturation_s is None
    assert chk.deviations["altitude"] < 1000.0 and chk.deviations["mach"] < 0.1
    assert chk.corridor["inside"]
    import matplotlib
    matplotlib.use("Agg")
    fig = ghv.plots.flight_check(chk)           # the figure shows the limits: corridor, alpha data, travel
    ys = {ax.get_ylabel(): [np.unique(ln.get_ydata()) for ln in ax.get_lines()] for ax in fig.axes}
    assert any(np.allclose(y, 12.0) for y in ys["alpha [deg]"]) and any(np.allclose(y, -1.0) for y in ys["alpha [deg]"])
    assert any(np.allclose(y, -20.0) for y in ys["surfaces [deg]"]) and any(np.allclose(y, 10.0)
                                                                             for y in ys["surfaces [deg]"])
    assert any(np.allclose(y, 500.0) for y in ys["dynamic pressure [psf]"])


@pytest.mark.slow
def test_the_runway_ascent_flies_from_lift_off_to_mach_12_with_the_guidance():
    """Issue 25's fly_ascent_full.toml: ascent_full_guided.toml (the runway ascent of ascent_full.toml
    with alpha 1..10.5 deg, the elevons within +-14 deg, the start at 50 ft and Mach 0.5, the corridor
    phase inside 560-2150 psf) flown in 6-DOF from the climb-out through the transonic pass (the
    canard on the plan's schedule, the TM-102610 engine) to Mach 12: within 1,000 ft and Mach 0.1 of
    the plan, no surface at a stop, the corridor held where the plan's corridor phase holds it (the
    climb-out starts at 370 psf, below the corridor's floor: the floor is the corridor phase's, and
    the guidance's corridor protection has no floor before it).  With the alpha hold alone the same
    plan ends tens of thousands of feet off (measured: 68,100 ft, Mach 2.0).  Measured, on the plan's
    time (the file's): 178 ft, Mach 0.0058; paced by energy 191 ft, Mach 0.0034."""
    from ghv_casadi.interface import flight_file
    from ghv_casadi.optimal_control.flight import PlanFlight, _plan
    spec = flight_file.load("fly_ascent_full.toml")
    sol = ghv.run(ghv.load_problem(spec.problem)).solution
    assert sol.converged and sol.audit().passed
    *_, floor = _plan(sol, 4)
    starts = np.cumsum([0] + [len(ps.dense(4)[0]) - (k > 0) for k, ps in enumerate(sol.phases)])
    assert not floor[:starts[2]].any() and floor[starts[2]:].all()      # the corridor phase's floor only
    m6 = ghv.flight_model_for(sol.phases[0].model)
    chk = PlanFlight(sol, m6, guidance="tvlqr", schedule=spec.schedule, altitude=spec.altitude).fly()
    assert chk.simulation.status == "completed", chk.simulation.stop_reason
    assert chk.deviations["altitude"] < 1000.0 and chk.deviations["mach"] < 0.1, chk.deviations
    assert chk.saturation_s is None and chk.tracker.design.max_real_eigenvalue < 0
    q = chk.simulation.output("dynamic_pressure")
    assert q[0] < 500.0 and chk.corridor["inside"] and chk.corridor["min_psf"] >= 500.0
    assert chk.simulation.final_time_s > 0.99 * chk.plan_duration_s
    drift = PlanFlight(sol, m6, guidance=None).fly()
    assert drift.deviations["altitude"] > 10000.0
    # a flight study's row (the shipped runway study's flight: the plan's time, the density altitude):
    # the climb-out below the floor is no corridor violation; a dispersed vehicle that sinks into the
    # ground in the climb-out (sample 121: 12 % thin air, 13 % less subsonic lift, 16 ft/s slow)
    # never reaches the floor: no minimum, no violation
    from ghv_casadi.interface import montecarlo_file
    from ghv_casadi.scale.flown import flight_dispersible, flight_row, fly_sample
    from ghv_casadi.scale.montecarlo import draw
    mc = montecarlo_file.load("montecarlo_flown_ascent_full.toml")
    study = PlanFlight(sol, m6, guidance="tvlqr", schedule=mc.flight["schedule"], altitude=mc.flight["altitude"])
    assert flight_row(study, study.fly())["corridor_violation_s"] == 0.0
    known = flight_dispersible(mc.loader(mc.problem))
    drawn = draw(mc.dispersions, {n: known[n][0] for n in mc.dispersions}, 122, mc.seed)[121]
    row, _ = fly_sample(study, drawn)
    assert row["status"] == "stopped" and "ground" in row["stop_reason"], row["stop_reason"]
    assert row["min_dynamic_pressure_psf"] is None and row["corridor_violation_s"] == 0.0


@pytest.mark.slow
def test_the_tracking_guidance_flies_the_whole_glide_on_its_plan():
    """Issue 25's glide: reentry_guided.toml (the downrange glide of reentry_full.toml with alpha <= 10.5
    deg and the elevons within +-14 deg) flown in 6-DOF with the TV-LQR guidance, on the plan's time
    and paced by energy, completes its 1,586 s within 1,000 ft and Mach 0.1 of the plan with no surface
    at a stop for 1 s (measured: 114 / 112 ft, Mach 0.007 / 0.003, never at a stop).  Unpowered, the
    guidance has no loop on the speed (UNPOWERED_UNTRACKED): its gain there is zero at every sample,
    the other gains finite and the closed loop stable along the plan (with a speed loop the frozen-time
    gain passed through a pole near Mach 4.8 and changed sign, and the flight diverged)."""
    from ghv_casadi.optimal_control.flight import PlanFlight
    sol = ghv.run(ghv.load_problem("reentry_guided.toml")).solution
    assert sol.converged and sol.audit().passed
    m6 = ghv.flight_model_for(sol.phases[0].model)
    for schedule in ("time", "energy"):
        chk = PlanFlight(sol, m6, guidance="tvlqr", schedule=schedule).fly()
        d = chk.tracker.design
        assert "throttle" not in d.controls or not d.K[:, d.controls.index("throttle")].any()
        assert not d.K[:, :, d.states.index("velocity")].any()
        assert np.all(np.isfinite(d.K)) and d.max_real_eigenvalue < 0
        assert chk.simulation.status == "completed", chk.simulation.stop_reason
        assert chk.simulation.final_time_s > 0.98 * chk.plan_duration_s
        assert chk.deviations["altitude"] < 1000.0 and chk.deviations["mach"] < 0.1, chk.deviations
        assert chk.saturated_time_s < 1.0


@pytest.mark.slow
def test_the_trimmed_reentry_plan_flies_most_of_the_way_with_its_elevon_margin():
    """reentry.toml's plan keeps the elevons 1 deg inside their travel (the vehicle's control margin;
    before it, the plan started on the -20 deg limit and the airframe departed in pitch within the first
    minute).  Flown in 6-DOF the dynamic inversion still saturates them briefly at the start, but the
    flight holds the plan for over 1,000 of its 1,160 s before alpha leaves the data."""
    sol, chk = _fly("reentry.toml")
    assert chk.simulation.status == "stopped" and "alpha" in chk.simulation.stop_reason
    assert chk.saturation_s < 1.0
    assert 1000.0 < chk.simulation.final_time_s < sol.final_time_s


@pytest.mark.slow
@pytest.mark.parametrize("path", SCENARIO_FILES, ids=[p.name for p in SCENARIO_FILES])
def test_every_shipped_scenario_passes_its_audit(path):
    """Flown to its end or to its stop event (the aero data's box, the vehicle's limits: the runs end
    on the crossing), every shipped scenario stays inside the data and the vehicle's limits, its drag
    positive, its Isp within the first law (ghv_casadi.analysis.audit)."""
    from ghv_casadi.analysis.audit import simulation_audit
    sc = scenario_file.load(path)
    audit = simulation_audit(sc.run(), sc.name)
    assert audit.passed, [(c.name, c.worst, c.bound, c.where) for c in audit.failed]



def test_the_shipped_flight_files_name_their_plan_and_how_it_is_flown():
    """scenarios/fly_*.toml (ghv fly's flight files): each names a shipped problem and its settings; a
    problem file is not a flight file; a missing [flight] table takes the defaults."""
    from ghv_casadi.interface import flight_file
    files = sorted(p.name for p in scenarios_dir().glob("fly_*.toml"))
    assert files == ["fly_ascent_full.toml", "fly_ascent_guided.toml", "fly_reentry_full.toml"]
    f, a, r = (flight_file.load(name) for name in files)
    assert Path(f.problem).name == "ascent_full_guided.toml" and f.schedule == "time"
    assert Path(a.problem).name == "ascent_guided.toml" and (a.guidance, a.schedule, a.dt_s) == ("tvlqr", "time", 0.01)
    assert Path(r.problem).name == "reentry_guided.toml" and r.schedule == "energy" and r.altitude == "geometric"
    assert flight_file.is_flight_file(a.path) and not flight_file.is_flight_file(r.problem)


def test_a_flight_file_without_its_flight_table_takes_the_defaults(tmp_path):
    from ghv_casadi.interface import flight_file
    path = tmp_path / "f.toml"
    path.write_text('[fly]\nname = "f"\nproblem = "ascent_guided.toml"\n')
    f = flight_file.load(path)
    assert (f.guidance, f.schedule, f.altitude, f.dt_s, f.description) == ("tvlqr", "time", "geometric", 0.01, "")


@pytest.mark.slow
def test_ghv_fly_writes_the_flight_beside_the_plan(tmp_path, capsys):
    """ghv fly: the plan solved, flown, and written with each flown signal beside the plan's
    (altitude_ft, altitude_plan_ft, ...); the file's largest differences are the summary's deviations."""
    import csv

    from ghv_casadi.interface.cli import main
    out = tmp_path / "flown.csv"
    # the shipped flight file of that plan, its guidance and step overridden by the flags
    assert main(["fly", "fly_ascent_guided.toml", "--guidance", "none", "--step", "0.02", "-o", str(out), "--json",
                 "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["flight_file"] == "fly_ascent_guided" and summary["problem"] == "ghv_ascent_guided"
    assert summary["step_s"] == 0.02 and summary["schedule"] == "time"
    rows = list(csv.DictReader(out.open()))
    assert {"altitude_ft", "altitude_plan_ft", "mach", "mach_plan", "gamma_deg", "gamma_plan_deg"} <= set(rows[0])
    assert float(rows[0]["altitude_ft"]) == pytest.approx(float(rows[0]["altitude_plan_ft"]))
    dh = max(abs(float(r["altitude_ft"]) - float(r["altitude_plan_ft"])) for r in rows)
    dm = max(abs(float(r["mach"]) - float(r["mach_plan"])) for r in rows)
    assert dh == pytest.approx(summary["max_deviation"]["altitude_ft"], rel=1e-9)
    assert dm == pytest.approx(summary["max_deviation"]["mach"], rel=1e-9)
    assert summary["guidance"] == "none" and dh > 1000.0                          # drifts unguided ...
    assert summary["status"] == "stopped"            # ... and does not reach the end (alpha leaves the data)


@pytest.mark.slow
def test_the_plan_flown_under_dispersions_starts_from_the_nominal_flight():
    """scale/flown.py (issue 25, item 4, serial): a dispersion of zero spread flies exactly the nominal
    flight; a drawn one changes it, by the seed's draw; an unknown name is refused."""
    from ghv_casadi.errors import GHVInputError
    from ghv_casadi.optimal_control.flight import fly_solution
    from ghv_casadi.scale.flown import fly_dispersed
    from ghv_casadi.scale.montecarlo import draw
    sol = ghv.run(ghv.load_problem("ascent_guided.toml")).solution
    m6 = ghv.flight_model_for(sol.phases[0].model)
    nominal = fly_solution(sol, m6, guidance="tvlqr")
    zero = fly_dispersed(sol, m6, {"density_scale": {"distribution": "normal", "sigma": 0.0}}, 1, 7)
    assert zero.rows[0]["drawn_density_scale"] == 1.0 and zero.fraction_completed == 1.0
    assert zero.rows[0]["max_altitude_deviation_ft"] == pytest.approx(nominal.deviations["altitude"], rel=1e-9)
    spread = {"density_scale": {"distribution": "normal", "sigma": 0.05}}
    one = fly_dispersed(sol, m6, spread, 1, 7)
    assert one.rows[0]["drawn_density_scale"] == draw(spread, {"density_scale": 1.0}, 1, 7)[0]["density_scale"]
    assert one.rows[0]["max_altitude_deviation_ft"] != pytest.approx(nominal.deviations["altitude"], rel=1e-3)
    with pytest.raises(GHVInputError, match="dispersions.nosuch: not a parameter"):
        fly_dispersed(sol, m6, {"nosuch": {"distribution": "normal", "sigma": 1.0}}, 1, 7)
