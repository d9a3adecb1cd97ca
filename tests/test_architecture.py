"""The architecture holds: layers import only downwards, generic code names no vehicle, a new vehicle
defined outside the package (tests/toy_vehicles.py) trims, linearizes, sweeps, simulates and is
optimized through the public API and the CLI, and the public API is flat and lazy."""
import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ghv_casadi as ghv

PKG = Path(ghv.__file__).resolve().parent
HERE = Path(__file__).resolve().parent
TOY = HERE / "toy_vehicles.py"
sys.path.insert(0, str(HERE))
import toy_vehicles as tv  # noqa: E402

#: the layers, lowest first; a module may import its own layer and those below it
LAYERS = ["base", "core", "physics", "vehicles", "analysis", "control", "optimal_control", "scale", "interface",
          "entry"]
BASE = {"errors", "units", "_version"}
ENTRY = {"__main__"}             # ``python -m ghv_casadi``: the top
#: generic modules: no vehicle may be named in them
GENERIC = ["core", "physics", "vehicles/templates.py", "analysis", "control", "optimal_control", "scale",
           "interface"]
#: what names a vehicle in code: a built-in vehicle's name as a string, or a word of one of their
#: own signal or module names (in a string or an identifier); docstrings and comments may cite
#: sources and give examples
VEHICLE_NAMES = {"ghv", "ghv_point_mass", "ghv_ground_roll", "wang-stengel", "shuttle"}
VEHICLE_WORDS = re.compile(r"wang|stengel|shuttle|keshmiri|winged|elevon|elevator|throttle_command|thrust_out",
                           re.IGNORECASE)
VEHICLE_MODULES = ("vehicles.ghv", "vehicles.wang_stengel", "vehicles.shuttle")


def _layer(module):
    parts = module.split(".")
    if parts[0] in BASE or module == "":
        return "base"
    if parts[0] in ENTRY:
        return "entry"
    return parts[0]


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield path, ".".join(parts)


def _imports(path, module):
    """Modules of the package that ``module`` imports (absolute, below ghv_casadi)."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    base = module.split(".") if module else []
    if not is_pkg:
        base = base[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                root = base[:len(base) - (node.level - 1)] if node.level > 1 else base
                target = ".".join(root + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("ghv_casadi"):
                target = node.module[len("ghv_casadi"):].lstrip(".")
            else:
                continue
            if not node.module and node.level:     # from . import x: x may be a module
                for alias in node.names:
                    sub = (target + "." if target else "") + alias.name
                    is_module = (PKG / sub.replace(".", "/")).with_suffix(".py").exists() or \
                        (PKG / sub.replace(".", "/")).is_dir()
                    yield sub if is_module else target
            else:
                yield target
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("ghv_casadi."):
                    yield alias.name[len("ghv_casadi."):]


def test_layers_import_only_downwards():
    bad = []
    for path, module in _modules():
        if module == "":            # the package's lazy API may name any layer
            continue
        mine = LAYERS.index(_layer(module))
        for target in _imports(path, module):
            if LAYERS.index(_layer(target)) > mine:
                bad.append(f"{module} imports {target}")
    assert not bad, bad


def _import_graph(modules=None):
    """{module: the package's modules it imports} (function-level imports included; an imported name
    of a module is that module; the package's lazy API, module "", left out)."""
    mods = {m: p for p, m in (modules or _modules())}
    graph = {}
    for m, p in mods.items():
        if m == "":
            continue
        targets = set()
        for t in _imports(p, m):
            while t and t not in mods:
                t = t.rpartition(".")[0]
            if t and t != m:
                targets.add(t)
        graph[m] = targets
    return graph


def import_cycles(graph):
    """The strongly connected components of more than one module (Tarjan, iteratively)."""
    index, low, stack, on, cycles, counter = {}, {}, [], set(), [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        cycles.append(sorted(comp))
    return cycles


def test_no_import_cycles():
    """No two modules import each other, directly or round a ring (the review of 3dda1b7 found
    ``optimal_control.nlp <-> derivatives`` again, and the propulsion package's ``__init__`` <->
    its engines): both are opened (``optimal_control.assembly``, ``vehicles.ghv.propulsion_base``)."""
    assert import_cycles(_import_graph()) == []


def test_the_cycle_check_finds_a_ring():
    assert import_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert import_cycles({"a": {"b"}, "b": set()}) == []


def test_the_layer_test_catches_an_upward_import(tmp_path):
    """The walker sees a function-level relative import of a higher layer."""
    fake = tmp_path / "fake.py"
    fake.write_text("def f():\n    from ..interface import plots\n")
    assert list(_imports(fake, "physics.fake")) == ["interface"]


def _code_names(tree):
    """(line, text) of the string constants that are not docstrings, and of the identifiers."""
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                docs.add(id(first.value))
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            yield node.lineno, node.value
        elif isinstance(node, ast.Name):
            yield node.lineno, node.id
        elif isinstance(node, ast.Attribute):
            yield node.lineno, node.attr
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            yield node.lineno, node.name


def test_no_generic_module_names_a_vehicle():
    hits = []
    for entry in GENERIC:
        paths = [PKG / entry] if entry.endswith(".py") else sorted((PKG / entry).rglob("*.py"))
        for path in paths:
            text = path.read_text()
            lines = text.splitlines()
            module = ".".join(path.relative_to(PKG).with_suffix("").parts)
            for target in _imports(path, module):
                if target.startswith(VEHICLE_MODULES):
                    hits.append(f"{path.relative_to(PKG)}: imports {target}")
            for lineno, value in _code_names(ast.parse(text)):
                if "prog=" in lines[lineno - 1]:          # the command's name is ghv
                    continue
                if value in VEHICLE_NAMES or VEHICLE_WORDS.search(value) or re.search(r"\bGHV\b", value):
                    hits.append(f"{path.relative_to(PKG)}:{lineno}: {value!r}")
    assert not hits, "\n".join(hits)


def test_the_file_readers_speak_no_vehicle_builders_options():
    """Problem, scenario and Monte Carlo files name a vehicle by {model, options}: their readers name
    none of a builder's options (only the former [problem] keys, kept as deprecated aliases), and the
    command line's vehicle flags are declared shorthands of --option in one table."""
    import inspect

    from ghv_casadi.interface.cli.common import SHORTHANDS
    from ghv_casadi.interface.problem_file import FORMER_OPTION_KEYS
    from ghv_casadi.vehicles import BUILTIN
    options = {p for fn in BUILTIN.values() for p in inspect.signature(fn).parameters} - {"name", "model"}
    assert {"eom", "propulsion", "residuals", "calibration"} <= options
    hits = []
    for name in ("problem_file", "scenario_file", "montecarlo_file", "vehicle_spec", "toml_reader"):
        path = PKG / "interface" / f"{name}.py"
        lines = path.read_text().splitlines()
        for lineno, value in _code_names(ast.parse(path.read_text())):
            if value in options or value in FORMER_OPTION_KEYS:
                if re.search(r"FORMER_\w+ = \{", lines[lineno - 1]):
                    continue
                hits.append(f"{path.name}:{lineno}: {value!r}")
    assert not hits, "\n".join(hits)
    assert {path[0] for path, _ in SHORTHANDS.values()} <= options


def test_the_vehicle_check_catches_a_vehicle_name():
    tree = ast.parse('"""The GHV, Betts."""\nif model.info["vehicle"] == "ghv":\n    u = "right_elevon"\n')
    found = [v for _, v in _code_names(tree) if v in VEHICLE_NAMES or VEHICLE_WORDS.search(v)]
    assert found == ["ghv", "right_elevon"]


def test_the_public_api_is_flat_and_lazy():
    code = ("import sys, ghv_casadi as g; assert 'casadi' not in sys.modules; "
            "import ghv_casadi.interface.cli; assert 'casadi' not in sys.modules; "
            "f = g.solve_trim; assert 'casadi' in sys.modules; print(sorted(g.__all__)[:3])")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for name in ("trim", "solve_trim", "linearize", "modes", "simulate", "save_mat", "Problem", "Phase",
                 "load_problem", "run", "sweep", "Vehicle", "Signal", "Model"):
        assert callable(getattr(ghv, name)), name
    with pytest.raises(AttributeError):
        ghv.no_such_name  # noqa: B018


# ------------------------------------------------------------------------------------ the toy vehicles

@pytest.fixture(scope="module")
def glider():
    return tv.glider()


@pytest.fixture(scope="module")
def plane():
    return tv.toy_6dof()


def test_toy_glider_trims_on_its_own_mode(glider):
    """The steady glide: D = -W sin(gamma) and L = W cos(gamma) (1 - V^2 / (g r)) with g = mu / r^2."""
    r = ghv.solve_trim(glider, ghv.trim(glider, "glide", mach=0.3, altitude_ft=10000.0))
    W = tv.GLIDER["mass_slug"] * tv.GLIDER_EARTH.mu_ft3_s2 / (tv.GLIDER_EARTH.radius_ft + 10000.0) ** 2
    gam, V = r.state("gamma"), r.state("velocity")
    rad = tv.GLIDER_EARTH.radius_ft + 10000.0
    assert r.output("drag") == pytest.approx(-W * np.sin(gam), rel=1e-8)
    assert r.output("lift") == pytest.approx(W * np.cos(gam) * (1 - V * V * rad / tv.GLIDER_EARTH.mu_ft3_s2), rel=1e-8)
    assert r.output("mach") == pytest.approx(0.3, rel=1e-10)
    d = ghv.trim_dict(r)              # a control named alpha is the summary's alpha column, once
    assert d["alpha_deg"] == pytest.approx(np.degrees(r.control("alpha")), rel=1e-12) and "bank_deg" in d
    with pytest.raises(ghv.GHVInputError, match="not one of glide"):
        ghv.trim(glider, "level", mach=0.3, altitude_ft=10000.0)


def test_toy_plane_trims_linearizes_and_decouples(plane):
    r = ghv.solve_trim(plane, ghv.trim(plane, "level", mach=0.25, altitude_ft=5000.0))
    # level flight: lift and the thrust's normal component carry the weight, thrust balances drag
    alpha, thrust = r.output("alpha"), r.output("thrust")
    W = tv.PLANE["mass_slug"] * tv.G
    assert r.output("lift") + thrust * np.sin(alpha) == pytest.approx(W, rel=1e-8)
    assert thrust * np.cos(alpha) == pytest.approx(r.output("drag"), rel=1e-8)
    lin = ghv.linearize(r)
    assert lin.state_names == tv.PlaneVehicle.linearization["states"]
    assert lin.input_names == ["throttle", "elevator", "aileron", "rudder"]
    lon = lin.partition("longitudinal")
    lat = lin.partition("lateral")
    assert lon.state_names == ["airspeed", "alpha", "theta", "q"] and lat.state_names == ["beta", "phi", "p", "r"]
    assert lon.input_names == ["throttle", "elevator"] and lat.input_names == ["aileron", "rudder"]
    # wings level: the longitudinal-lateral coupling blocks are exact zeros
    si = [lin.state_names.index(n) for n in lon.state_names]
    sj = [lin.state_names.index(n) for n in lat.state_names]
    assert not np.any(lin.A[np.ix_(si, sj)]) and not np.any(lin.A[np.ix_(sj, si)])
    names = {m.name for m in ghv.modes(lin)}
    assert {"short period", "phugoid", "Dutch roll", "roll", "spiral"} <= names
    # AD against central differences
    A_fd, B_fd, _ = ghv.linearize_fd(r)
    np.testing.assert_allclose(lin.A, A_fd, rtol=1e-6, atol=1e-8)
    turn = ghv.solve_trim(plane, ghv.trim(plane, "turn", mach=0.25, altitude_ft=5000.0, bank_rad=0.5))
    assert turn.output("load_factor") == pytest.approx(1.0 / np.cos(0.5), rel=5e-3)  # thrust tilts it a little


def test_toy_plane_sweeps_and_simulates(plane):
    res = ghv.sweep(plane, [0.18, 0.22, 0.26], altitudes_ft=[4000.0, 8000.0])
    assert res.trimmed == 6
    assert {"throttle", "elevator_deg", "aileron_deg", "rudder_deg"} <= set(res.columns)
    trimmed = res.results[0]
    sim = ghv.simulate(plane, trimmed.x, trimmed.u, t_final_s=5.0, dt_s=0.01)
    # a trim flies straight on: altitude and speed hold to the integration error
    assert np.max(np.abs(sim.state("altitude") - trimmed.state("altitude"))) < 1e-3
    assert np.max(np.abs(sim.output("airspeed") - trimmed.output("airspeed"))) < 1e-4


def _glide_problem(tmp_path, intervals=30):
    text = f'''
[problem]
name = "toy_glide"
model = "{TOY.name}:glider"
transcription = "hermite_simpson"
intervals = {intervals}
[objective]
maximize = "longitude"
[time]
final = {{ lower = 10, upper = 3000, guess = 600, unit = "s" }}
[initial]
altitude = {{ value = 20000, unit = "ft" }}
longitude = {{ value = 0, unit = "deg" }}
latitude = {{ value = 0, unit = "deg" }}
velocity = {{ value = 400, unit = "ft/s" }}
gamma = {{ value = 0, unit = "deg" }}
heading = {{ value = 90, unit = "deg" }}
[final]
altitude = {{ value = 1000, unit = "ft" }}
[bounds]
bank = {{ value = 0, unit = "deg" }}
[guess]
final = {{ velocity = {{ value = 250, unit = "ft/s" }}, longitude = {{ value = 0.6, unit = "deg" }} }}
controls = {{ alpha = {{ value = 4, unit = "deg" }} }}
'''
    path = tmp_path / "glide.toml"
    path.write_text(text)
    (tmp_path / TOY.name).write_text(TOY.read_text())      # the model file sits beside the problem
    return path


@pytest.mark.slow
def test_toy_glider_is_optimized_within_its_energy_bound(tmp_path):
    """Maximum-range glide: range <= (L/D)max x the energy height lost (dE/ds = -D/W <= -1/(L/D)max
    with L close to W), and the optimum comes close to it."""
    sol = ghv.run(ghv.load_problem(_glide_problem(tmp_path))).solution
    assert sol.converged
    x0, x1 = sol.phases[0].x[:, 0], sol.phases[0].x[:, -1]
    rng = x1[1] * tv.GLIDER_EARTH.radius_ft
    energy = (x0[0] - x1[0]) + (x0[3] ** 2 - x1[3] ** 2) / (2 * tv.G)
    bound = tv.glider_lift_over_drag_max() * energy
    assert 0.9 * bound < rng < 1.01 * bound


@pytest.mark.slow
def test_toy_vehicles_through_the_cli(tmp_path):
    exe = Path(sys.executable).with_name("ghv")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]
    veh = f"{TOY}:toy_6dof"
    r = subprocess.run(cmd + ["trim", "--vehicle", veh, "--mach", "0.25", "--alt", "5000", "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["vehicle"] == "toy plane" and d["status"] == "trimmed" and "elevator_deg" in d
    r = subprocess.run(cmd + ["linearize", "--vehicle", veh, "--mach", "0.25", "--alt", "5000", "-o",
                              str(tmp_path / "lin.mat")], capture_output=True, text=True)
    assert r.returncode == 0 and (tmp_path / "lin.mat").exists(), r.stderr
    r = subprocess.run(cmd + ["model", "--vehicle", veh, "--mach", "0.25", "--alt", "5000", "--elevator", "-2",
                              "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["inputs"]["elevator_deg"] == -2
    r = subprocess.run(cmd + ["sweep", "--vehicle", veh, "--mach", "0.2,0.25", "--alt", "2000,8000", "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0 and json.loads(r.stdout)["trimmed"] == 4, r.stderr
    r = subprocess.run(cmd + ["trim", "--vehicle", veh, "--mach", "0.9", "--alt", "5000"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "--mach = 0.9 is outside the valid range [0.1, 0.6]" in r.stderr
    r = subprocess.run(cmd + ["trim", "--vehicle", veh, "--mach", "0.25", "--alt", "5000", "--earth", "spherical"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "--earth: vehicle" in r.stderr and "takes no such option" in r.stderr
    r = subprocess.run(cmd + ["optimize", str(_glide_problem(tmp_path, 20)), "--quiet", "--json"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["status"] == "converged"


def test_named_conventions_not_probes():
    """The model's cache is written through ``Model.cached`` only, and a rigid body is recognised by
    ``physics.eom.rigid_body.is_rigid_body``, not by probing for a state named ``q0``."""
    probe = re.compile(r"""["']q0["']\s+(not\s+)?in\b""")
    bad = []
    for path, module in _modules():
        text = path.read_text()
        if module != "core.model" and "._cache" in text:
            bad.append(f"{module} touches model._cache")
        if probe.search(text):
            bad.append(f"{module} probes for a state 'q0'")
    assert not bad, bad


def test_the_command_line_is_one_module_a_command():
    """``interface/cli/``: no module above 250 lines, every command registered by its own module."""
    folder = PKG / "interface" / "cli"
    sizes = {p.name: len(p.read_text().splitlines()) for p in folder.glob("*.py")}
    assert sizes and max(sizes.values()) <= 250, sizes
    from ghv_casadi.interface.cli import make_parser
    sub = next(a for a in make_parser()._actions if a.dest == "command")
    assert set(sub.choices) == {"aero", "model", "signals", "trim", "linearize", "sweep", "optimize", "simulate",
                                "earth-effects", "fit", "montecarlo", "takeoff", "landing", "fly"}


def test_every_package_is_installed():
    """pyproject.toml lists its packages: a new sub-package left out would be missing from a
    non-editable install (the way the README installs), though every test of a checkout passes."""
    import tomllib
    source = HERE.parent / "ghv_casadi"          # the checkout's source, not the installed package
    listed = set(tomllib.loads((HERE.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(["ghv_casadi", *p.parent.relative_to(source).parts]) for p in source.rglob("__init__.py")}
    assert found and found <= listed, sorted(found - listed)
    installed = {".".join(["ghv_casadi", *p.parent.relative_to(PKG).parts]) for p in PKG.rglob("__init__.py")}
    assert found <= installed, sorted(found - installed)        # and they are there
