"""Extension points that declare themselves: a controller and a transcription added from this test
folder alone (no edit of the library), found by the scenario reader, the problem check, the NLP
size check and the command line."""
import shutil
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import ghv_casadi as ghv
from ghv_casadi.analysis.closed_loop import reported_signal
from ghv_casadi.control import CONTROLLERS, Controller, Parameter
from ghv_casadi.interface import scenario_file
from ghv_casadi.interface.toml_reader import ProblemFileError
from ghv_casadi.optimal_control import transcription as tr
from ghv_casadi.optimal_control.layout import layouts
from ghv_casadi.optimal_control.nlp import variable_count

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))
from test_architecture import _glide_problem  # noqa: E402


class SurfaceHold(Controller):
    """Holds one control at a fixed value (a test controller: no feedback)."""

    kind = "test_surface_hold"
    parameters = (Parameter("control", "names", required=True, description="the held control"),
                  Parameter("angle", unit="rad", required=True, description="its value"),
                  Parameter("ramp", unit="s", argument="ramp_s", default=0.0, description="a linear ramp time"))

    def __init__(self, control, angle, ramp_s=0.0):
        if ramp_s < 0:
            raise ghv.GHVInputError(f"ramp_s: must be >= 0, got {ramp_s}")
        self.control, self.angle, self.ramp_s = control[0], float(angle), float(ramp_s)
        self.name = "surface_hold"
        self.outputs = (reported_signal("held_angle", "rad", "the held value"),)

    def build(self, model, t, x, y, c, u_ff, p, u_now):
        v = self.angle * (ca.fmin(t / self.ramp_s, 1.0) if self.ramp_s > 0 else 1.0)
        return {self.control: v}, [], {"held_angle": v}


class BackwardEuler(tr.Trapezoidal):
    """x_{k+1} - x_k = h f_{k+1}: first order, states and controls at the mesh points (the
    trapezoidal rule's points; its own name, order, defects and quadrature)."""

    name = "test_backward_euler"
    order = 1

    def defects(self, X, F, T):
        h = ca.repmat(ca.DM(self.h).T * T, X.shape[0], 1)
        return X[:, 1:] - X[:, :-1] - h * F[:, 1:]

    def quadrature(self):
        w = np.zeros(len(self.tau_x))
        w[1:] = self.h
        return w


def test_defining_a_controller_and_a_transcription_registers_them():
    assert CONTROLLERS["test_surface_hold"] is SurfaceHold
    assert {"pitch_pid", "pitch_ndi", "lqr", "lateral_sas"} <= set(CONTROLLERS)
    assert tr.TRANSCRIPTIONS["test_backward_euler"] is BackwardEuler
    assert {"trapezoidal", "hermite_simpson", "radau"} <= set(tr.TRANSCRIPTIONS)
    with pytest.raises(ValueError, match="already defined"):
        type("Other", (Controller,), {"kind": "pitch_pid"})
    with pytest.raises(ValueError, match="already defined"):
        type("Other", (tr.Transcription,), {"name": "radau"})


def _scenario(tmp_path, controller):
    (tmp_path / "toy_vehicles.py").write_text((HERE / "toy_vehicles.py").read_text())
    path = tmp_path / "hold.toml"
    path.write_text(f'''
[scenario]
name = "hold"
model = "toy_vehicles.py:toy_6dof"
duration = {{ value = 2, unit = "s" }}
[initial]
trim = "level"
mach = 0.25
altitude = {{ value = 5000, unit = "ft" }}
[[controller]]
{controller}
[actuators]
enabled = false
[integrator]
step = {{ value = 0.01, unit = "s" }}
''')
    return path


def test_a_scenario_file_flies_a_controller_defined_in_the_test_folder(tmp_path):
    path = _scenario(tmp_path, 'type = "test_surface_hold"\ncontrol = ["rudder"]\n'
                               'angle = { value = 2, unit = "deg" }\nramp = { value = 1, unit = "s" }')
    sc = scenario_file.load(path)
    assert isinstance(sc.controllers[0], SurfaceHold) and sc.controllers[0].angle == pytest.approx(np.radians(2))
    sim = sc.run()
    rudder = sim.control("rudder")
    assert rudder[0] == pytest.approx(0.0, abs=1e-12)
    assert rudder[-1] == pytest.approx(np.radians(2), rel=1e-9)
    i = int(np.argmin(np.abs(sim.t - 0.5)))
    assert rudder[i] == pytest.approx(np.radians(1), rel=1e-6)      # half-way up the ramp
    # the rudder yaws the toy: the held deflection is what the airframe felt
    assert abs(sim.state("r")[-1]) > 1e-4
    # the file names the reported signal by its declared unit (rad -> deg), no guess from its name
    from ghv_casadi.interface.export import simulation_table
    names, data = simulation_table(sim)
    assert "held_angle_deg" in names and "held_angle" not in names
    assert data[-1, names.index("held_angle_deg")] == pytest.approx(2.0, rel=1e-9)
    assert data[-1, names.index("rudder_deg")] == pytest.approx(2.0, rel=1e-9)


@pytest.mark.parametrize("body, key, reason", [
    ('type = "test_surface_hold"\ncontrol = ["rudder"]', "controller[0].angle", "missing"),
    ('type = "test_surface_hold"\ncontrol = "rudder"\nangle = { value = 2, unit = "deg" }', "controller[0].control",
     "expected a non-empty list"),
    ('type = "test_surface_hold"\ncontrol = ["rudder"]\nangle = { value = 2, unit = "ft" }', "controller[0].angle",
     "ft"),
    ('type = "test_surface_hold"\ncontrol = ["rudder"]\nangle = { value = 2, unit = "deg" }\n'
     'ramp = { value = -1, unit = "s" }', "controller[0].ramp", "must be >= 0"),
    ('type = "test_surface_hold"\ncontrol = ["rudder"]\nangle = { value = 2, unit = "deg" }\ngain = 3',
     "controller[0]", "gain"),
    ('type = "nosuch"', "controller[0].type", "test_surface_hold"),
])
def test_a_registered_controllers_parameters_are_checked_as_it_declares_them(tmp_path, body, key, reason):
    with pytest.raises(ProblemFileError) as err:
        scenario_file.load(_scenario(tmp_path, body))
    assert err.value.key.startswith(key) and reason in str(err.value)


@pytest.mark.slow
def test_a_problem_is_solved_with_a_transcription_defined_in_the_test_folder(tmp_path):
    path = _glide_problem(tmp_path, intervals=40)
    problem = ghv.load_problem(path, {"transcription": "test_backward_euler"})
    assert variable_count(problem) == layouts(problem)[1]     # the size check asks the class
    euler = ghv.run(problem).solution
    trap = ghv.run(ghv.load_problem(path, {"transcription": "trapezoidal"})).solution
    assert euler.converged and trap.converged
    # a first-order method converges to the same optimum, within its larger discretisation error
    rng = [s.phases[0].x[1, -1] for s in (euler, trap)]
    assert rng[0] == pytest.approx(rng[1], rel=0.03)


@pytest.mark.slow
def test_the_command_line_takes_a_registered_transcription(tmp_path, capsys):
    """--transcription reads the registry (a name only this test folder defines is accepted)."""
    from ghv_casadi.interface.cli import main
    path = _glide_problem(tmp_path, intervals=20)
    assert main(["optimize", str(path), "--transcription", "test_backward_euler", "--json", "--quiet"]) == 0
    assert '"status": "converged"' in capsys.readouterr().out
    assert main(["optimize", str(path), "--transcription", "euler"]) == 2
    assert "--transcription: 'euler' is not one of" in capsys.readouterr().err
    shutil.rmtree(tmp_path, ignore_errors=True)


def _parameter_rows():
    rows = []
    for kind, cls in sorted(CONTROLLERS.items()):
        if not cls.__module__.startswith("ghv_casadi."):
            continue
        for p in cls.parameters:
            d = p.default
            d = ("" if d is None else ", ".join(f"{x:g}" for x in d) if isinstance(d, tuple)
                 else f"{d:g}" if isinstance(d, float) else str(d))
            kind_text = p.kind + (f" ({', '.join(p.choices)})" if p.choices else "")
            unit = p.unit if p.kind in ("quantity", "numbers") else ""
            rows.append(f"| `{kind}` | `{p.name}` | {kind_text} | {unit} | {'yes' if p.required else ''} | {d} | "
                        f"{p.description} |")
    return rows


def test_the_docs_list_every_built_in_controllers_parameters():
    """docs/simulation.md's table of [[controller]] keys is the registry's (regenerate it from
    _parameter_rows when a controller changes)."""
    docs = (HERE.parent / "docs" / "simulation.md").read_text()
    missing = [row for row in _parameter_rows() if row not in docs]
    assert not missing, "\n".join(missing)


def test_declared_defaults_are_the_constructors():
    import inspect
    for kind, cls in CONTROLLERS.items():
        sig = inspect.signature(cls.__init__).parameters
        for p in cls.parameters:
            arg = p.argument or p.name
            if cls.from_parameters.__func__ is Controller.from_parameters.__func__:
                assert arg in sig, (kind, arg)
            if p.default is not None:
                default = sig[arg].default
                assert (tuple(default) if isinstance(default, (list, tuple)) else default) == p.default, (kind, arg)
