"""Issue 25's item 2: the receding-horizon guidance (NMPC on fatrop) along a plan, on the plan's point
mass, against the TV-LQR tracker's law (ghv_casadi.control.receding_horizon)."""
import numpy as np
import pytest

import ghv_casadi as ghv
from ghv_casadi.control.receding_horizon import LqrLaw, RecedingHorizon, track_point_mass
from ghv_casadi.control.tracking import design_tracking
from ghv_casadi.errors import GHVInputError
from ghv_casadi.optimal_control.flight import ALPHA_COMMAND_MARGIN_RAD, _plan


@pytest.fixture(scope="module")
def plan():
    """The first 60 s of ascent_guided.toml's plan (Mach 2 to 4.5, full throttle, alpha 3-9 deg)."""
    sol = ghv.run(ghv.load_problem("ascent_guided.toml")).solution
    pm, t, x, u, y, free, _ = _plan(sol, 4)
    n = int(np.searchsorted(t, t[0] + 60.0)) + 1
    a = pm.controls["alpha"]
    bounds = {"alpha": (a.lower + ALPHA_COMMAND_MARGIN_RAD, a.upper - ALPHA_COMMAND_MARGIN_RAD)}
    return pm, np.asarray(sol.phases[0].phase.params, float), t[:n], x[:, :n], u[:, :n], free[:n], bounds


def _law(plan, **kw):
    pm, p, t, x, u, _, bounds = plan
    return RecedingHorizon(pm, p, t, x, u, controls=("alpha", "throttle"), bounds=bounds,
                           **{"stages": 10, "stage_s": 2.0, **kw})


@pytest.mark.slow
def test_the_nmpc_brings_a_displaced_start_back_to_the_plan_and_fatrop_agrees_with_ipopt(plan):
    """Started 300 ft high, the NMPC (the plan's model, 10 stages of 2 s) brings the vehicle back:
    at 60 s within 250 ft of the plan (measured: 127 ft; the TV-LQR 71), while the plan's own
    controls flown open loop leave it further off (636 ft); every fatrop solve converges and
    every command lies inside the bounds. The same NLP solved by IPOPT gives the same first
    control (the stagewise structure fatrop detects is the NLP's). On the plan's own start the
    NMPC stays within 100 ft of it (measured: 62 ft; with stages of 4 s, the controls held 4 s in
    its model, 231 ft). (A start 20 ft/s slow is lost by every law on this full-throttle plan
    below the Mach-2 thrust knee: 5,000-10,000 ft low at 60 s, the open loop, the LQR and the
    NMPC alike.)"""
    pm, p, t, x, u, _, bounds = plan
    ih = pm.states.index("altitude")
    x0 = x[:, 0].copy()
    x0[ih] += 300.0
    law = _law(plan)
    r = track_point_mass(pm, p, t, x, u, law, period_s=1.0, dt_s=0.1, x0=x0)
    assert r["t_s"][-1] == pytest.approx(t[-1], abs=0.11)
    dh = r["x"][ih] - np.interp(r["t_s"], t, x[ih])
    assert all(s.success for s in r["steps"]), [s.iterations for s in r["steps"]]
    ua = np.array([s.u for s in r["steps"]])
    assert np.all(ua[:, 0] >= bounds["alpha"][0] - 1e-9) and np.all(ua[:, 0] <= bounds["alpha"][1] + 1e-9)
    assert np.all(ua[:, 1] >= -1e-9) and np.all(ua[:, 1] <= pm.controls["throttle"].upper + 1e-9)

    class PlanControls:                                  # no feedback: the plan's alpha and throttle
        controls = ("alpha", "throttle")

        def step(self, t_s, x_now):
            from ghv_casadi.control.receding_horizon import HorizonSolve
            return HorizonSolve(np.array([np.interp(t_s, t, u[pm.controls.index(c)]) for c in self.controls]),
                                0, 0.0, True)
    open_loop = track_point_mass(pm, p, t, x, u, PlanControls(), period_s=1.0, dt_s=0.1, x0=x0)
    dh_open = open_loop["x"][ih] - np.interp(open_loop["t_s"], t, x[ih])
    assert abs(dh[-1]) < 250.0 < abs(dh_open[-1]), (dh[-1], dh_open[-1])
    nominal = track_point_mass(pm, p, t, x, u, _law(plan), period_s=1.0, dt_s=0.1)
    assert np.abs(nominal["x"][ih] - np.interp(nominal["t_s"], t, x[ih])).max() < 100.0
    one, two = _law(plan), _law(plan, solver="ipopt")
    a, b = one.step(t[0] + 10.0, x0), two.step(t[0] + 10.0, x0)
    assert a.success and b.success
    assert a.u == pytest.approx(b.u, abs=1e-4)


@pytest.mark.slow
def test_the_lqr_law_on_the_point_mass_is_the_trackers(plan):
    """LqrLaw: u = u_plan + K (x_plan - x) at the plan time, within the bounds: zero error gives the
    plan's controls; a 1,000-ft altitude error moves alpha by K_alpha,h x 1,000 ft (the design's gain)."""
    pm, p, t, x, u, free, bounds = plan
    names = ("alpha", "throttle")
    d = design_tracking(pm, t, x, u, p, active=free[:, [pm.controls.index(c) for c in names]], controls=names)
    law = LqrLaw(d, pm, bounds)
    k = 20
    s = law.step(t[k], x[:, k])
    assert s.u[0] == pytest.approx(u[pm.controls.index("alpha"), k], abs=1e-12)
    low = x[:, k].copy()
    low[pm.states.index("altitude")] -= 1000.0
    shifted = law.step(t[k], low).u[0]
    want = np.clip(u[pm.controls.index("alpha"), k] + d.K[k, 0, d.states.index("altitude")] * 1000.0, *bounds["alpha"])
    assert shifted == pytest.approx(want, rel=1e-9, abs=1e-12) and shifted != s.u[0]


def test_bad_settings_are_refused_by_name():
    pm = ghv.model("ghv_point_mass")
    t = np.array([0.0, 1.0])
    x = np.ones((len(pm.states), 2))
    u = np.zeros((len(pm.controls), 2))
    with pytest.raises(GHVInputError, match="solver"):
        RecedingHorizon(pm, pm.default_params, t, x, u, solver="snopt")
    with pytest.raises(GHVInputError, match="stages"):
        RecedingHorizon(pm, pm.default_params, t, x, u, stages=0)
    with pytest.raises(GHVInputError, match="period_s"):
        track_point_mass(pm, pm.default_params, t, x, u, None, period_s=0.25, dt_s=0.1)
