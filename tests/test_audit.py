"""The admissibility audit (ghv_casadi.analysis.audit): it finds what is wrong, where and by how much.

Synthetic trajectories of the GHV point-mass model with a known fault planted in one sample (a
negative drag, an Isp above its bound, the weight rising, Mach below the data, an elevon inside its
margin, a path limit exceeded between nodes by more than the interpolation tolerance), each of which
the audit must find at that sample; a clean one must pass.  Then the command line: ``--strict``
makes a failed audit exit 4, and ``--json`` carries it.
"""
import json
import subprocess
import sys

import numpy as np
import pytest

import ghv_casadi as ghv
from ghv_casadi.analysis.audit import Segment, audit
from ghv_casadi.core.admissibility import Rule
from ghv_casadi.units import DEG


@pytest.fixture(scope="module")
def model():
    return ghv.ghv_model("point_mass")


def _segment(model, n=41, limits=None, **plant):
    """A level glide at Mach 6, 100,000 ft with a planted fault: ``plant = {signal: (index, value)}``."""
    t = np.linspace(0.0, 40.0, n)
    x = np.tile(model.state({"altitude": 100000.0, "velocity": 6 * 968.0, "weight": 250000.0})[:, None], (1, n))
    x[model.states.index("weight")] -= 10.0 * t                   # burning fuel
    u = np.tile(model.control({"alpha": 4 * DEG, "elevon": -5 * DEG, "throttle": 0.5})[:, None], (1, n))
    y = np.asarray(model.f.map(n)(x, u, np.tile(model.default_params[:, None], (1, n)))[1])
    node = np.zeros(n, bool)
    node[::4] = True
    for name, (i, value) in plant.items():
        for table, data in ((model.states, x), (model.controls, u), (model.outputs, y)):
            if name in table:
                data[table.index(name), i] = value
    return Segment("glide", model, t, x, u, y, node, limits or {})


@pytest.mark.slow
def test_a_clean_trajectory_passes(model):
    a = audit([_segment(model)])
    assert a.passed, [(c.name, c.worst, c.bound) for c in a.failed]
    names = {c.name for c in a.checks}
    assert {"drag is not negative", "weight never rises", "Mach inside the aerodynamic data",
            "elevon inside its margin", "heating_rate within the vehicle's limit"} <= names
    assert any("Isp" in n for n in names)
    assert a.samples == 41


@pytest.mark.parametrize("signal, value, rule", [
    ("drag", -500.0, "drag is not negative"),
    ("isp", 9000.0, "Isp within its physical bound (first law; rocket limit)"),
    ("weight", 260000.0, "weight never rises"),
    ("mach", 0.25, "Mach inside the aerodynamic data"),
    ("elevon", -19.5 * DEG, "elevon inside its margin"),
    ("heating_rate", 250.0, "heating_rate within the vehicle's limit"),
])
def test_a_planted_fault_is_found_where_it_is(model, signal, value, rule):
    a = audit([_segment(model, **{signal: (17, value)})])
    failed = {c.name: c for c in a.failed}
    assert rule in failed, [c.name for c in a.failed]
    c = failed[rule]
    assert c.where["segment"] == "glide" and c.where["time_s"] == pytest.approx(17.0)
    assert c.excess > 0
    assert len(a.failed) == 1 or signal == "mach"       # Mach is also an output other checks read


def test_between_nodes_a_limit_holds_within_the_interpolation_tolerance(model):
    """A problem limit exceeded by 0.5 % between nodes passes (the interpolant's error); by 2 % it
    fails; at a node 0.5 % fails."""
    seg = _segment(model)
    q = seg.y[model.outputs.index("dynamic_pressure")]
    lim = float(q.max())
    between = 5                                  # not a node (every 4th sample is)
    for excess, at, ok in ((1.005, between, True), (1.02, between, False), (1.005, 8, False)):
        s = _segment(model, limits={"dynamic_pressure": (None, lim)}, dynamic_pressure=(at, lim * excess))
        c = next(c for c in audit([s]).checks if c.name == "dynamic_pressure within the problem's limit")
        assert c.passed is ok, (excess, at)
        if not ok:
            assert c.at_node is (at % 4 == 0) and c.where["time_s"] == pytest.approx(float(at))


def test_rules_on_an_other_signal_and_where_active(model):
    """A rule compares against another signal only where it is active (no fuel flowing: no Isp check)."""
    seg = _segment(model, isp=(3, 9000.0), fuel_flow=(3, 0.0))
    a = audit([seg], rules=[Rule("isp", "isp", upper_signal="isp_limit", active=("fuel_flow", 1e-3))])
    assert a.passed


def _ghv():
    return [sys.executable, "-m", "ghv_casadi"]


@pytest.mark.slow
def test_strict_makes_a_failed_audit_exit_4(tmp_path):
    """The m5 elevon doublet departs open loop (the vehicle is statically unstable in pitch).  As
    shipped it stops where the load factor reaches the vehicle's 3 g and passes its audit; without
    that stop (``vehicle_limits = false``) it flies on to 5.7 g, where alpha leaves the data, and
    fails it.  Without --strict: exit 0 and a warning; with it: exit 4; --json has the audit."""
    from ghv_casadi.interface import scenario_file
    shipped = subprocess.run(_ghv() + ["simulate", "m5_elevon_doublet.toml", "--quiet", "--strict"],
                             capture_output=True, text=True, timeout=300)
    assert shipped.returncode == 0, shipped.stderr
    text = scenario_file.resolve("m5_elevon_doublet.toml").read_text()
    assert "[events]" not in text
    path = tmp_path / "free.toml"
    path.write_text(text + "\n[events]\nvehicle_limits = false\n")
    p = subprocess.run(_ghv() + ["simulate", str(path), "--quiet", "--json"], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["audit"]["passed"] is False
    assert "load_factor within the vehicle's limit" in out["audit"]["failed"]
    alpha = next(c for c in out["audit"]["checks"] if c["name"] == "alpha inside the aerodynamic data")
    assert alpha["unit"] == "deg" and alpha["bound"] == pytest.approx(12.0)       # degrees at the edge
    assert alpha["passed"] and alpha["worst"] == pytest.approx(12.0, abs=1e-9)    # the run ends on it
    assert "warning: the admissibility audit failed" in p.stderr
    p = subprocess.run(_ghv() + ["simulate", str(path), "--quiet", "--strict"], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 4
    assert p.stderr.strip().splitlines()[-1].startswith("ghv: the admissibility audit failed")
    assert "Traceback" not in p.stderr


@pytest.mark.slow
def test_an_optimum_reports_its_audit():
    """The shuttle with its heating limit: the audit checks the limit between nodes too and passes."""
    p = subprocess.run(_ghv() + ["optimize", "shuttle_reentry_heating.toml", "--quiet", "--json", "--strict"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    a = json.loads(p.stdout)["audit"]
    assert a["passed"] and a["samples"] > 500
    c = a["checks"][0]
    assert c["signal"] == "heating_rate" and c["worst"] == pytest.approx(70.0, rel=1e-3)


@pytest.mark.slow
def test_each_phase_is_audited_against_its_own_models_rules():
    """A problem of two models (ocp/landing.toml: the flare on the point mass, the roll on the ground
    model): the roll reaches Mach 0, inside its model's low-speed extension but outside the flight
    model's data; each phase is held to its own model's rules, so the audit passes, and the ground
    rule (the normal force) is checked over the roll only."""
    from ghv_casadi.analysis.audit import vehicle_rules
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run
    sol = run(problem_file.load(problem_file.resolve("landing.toml")), progress=False).solution
    audit = sol.audit()
    assert audit.passed, [c.name for c in audit.failed]
    names = {c.name for c in audit.checks}
    assert "Mach inside the aerodynamic data" in names                      # the flare's
    assert "Mach inside the aerodynamic data or its low-speed extension" in names   # the roll's
    assert "the wheels press on the runway (normal force not negative)" in names
    flight = {r.name for r in vehicle_rules(sol.phases[0].model)}
    assert "the wheels press on the runway (normal force not negative)" not in flight
