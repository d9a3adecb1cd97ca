"""Every failure is a clear exit: a fuzz table of bad command lines and bad problem files (each must
exit 2 with one line on stderr naming the parameter or the file and key, no traceback, no file
left behind, within seconds), property tests of the number parsers and the problem-file reader,
Ctrl-C and SIGTERM, and the rules the solution figures follow."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import hypothesis
import hypothesis.strategies
import numpy as np
import pytest

from ghv_casadi.core.data import ocp_dir
from ghv_casadi.errors import GHVInputError
from ghv_casadi.interface import problem_file
from ghv_casadi.interface.cli import _range, main
from ghv_casadi.units import parse_length_ft

BASE = (ocp_dir() / "shuttle_reentry.toml").read_text()
TRIM = ["trim", "--mach", "5", "--alt", "65000"]


def _setup(tmp):
    """The files and folders the cases refer to."""
    (tmp / "dir.json").mkdir()
    (tmp / "d.csv").mkdir()
    (tmp / "d.png").mkdir()
    (tmp / "afile").write_text("x")
    (tmp / "probdir").mkdir()
    (tmp / "binary.toml").write_bytes(b"\x00\x01\x02\xff" * 10)
    (tmp / "utf16.toml").write_bytes(BASE.encode("utf-16"))
    (tmp / "latin1.toml").write_bytes(BASE.replace("Shuttle", "Shuttle é").encode("latin-1"))
    (tmp / "ok.toml").write_text(BASE)


def _edit(old, new, count=1):
    assert old in BASE, old
    return BASE.replace(old, new, count)


CLI_CASES = [
    ([], "required: command"),
    (["frobnicate"], "invalid choice"),
    (["trim", "--mach", "5"], "required: --alt"),
    (["trim", "--mach", "x", "--alt", "1"], "'x' is not a number"),
    (["trim", "--mach", "nan", "--alt", "1"], "must be finite"),
    (["trim", "--mach", "inf", "--alt", "1"], "must be finite"),
    (["trim", "--mach", "30", "--alt", "65000"], "--mach = 30 is outside the valid range [0.3, 24.2]"),
    (["trim", "--mach", "5", "--alt", "-5"], "--alt = -5 ft is outside"),
    (["trim", "--mach", "5", "--alt", "1e9"], "--alt = 1e+09 ft is outside"),
    (["trim", "--mach", "5", "--alt", "5furlong"], "unknown unit 'furlong'"),
    (["trim", "--mach", "5", "--alt", "abc"], "cannot read 'abc'"),
    ([*TRIM, "--mode", "loop"], "mode: 'loop' is not one of level, climb, turn, pullup"),
    ([*TRIM, "--mode", "turn"], "turn: give exactly one"),
    ([*TRIM, "--mode", "turn", "--bank", "30", "--turn-rate", "2"], "turn: give exactly one"),
    ([*TRIM, "--gamma", "3"], "only the 'climb' mode"),
    ([*TRIM, "--bank", "30"], "only the 'turn' mode"),
    ([*TRIM, "--turn-rate", "1"], "only the 'turn' mode"),
    ([*TRIM, "--load-factor", "2"], "only the 'pullup' mode"),
    ([*TRIM, "--mode", "climb", "--gamma", "45"], "--gamma = 45 deg is outside"),
    ([*TRIM, "--mode", "turn", "--bank", "89"], "--bank = 89 deg is outside"),
    ([*TRIM, "--mode", "pullup", "--load-factor", "20"], "--load-factor = 20 is outside"),
    ([*TRIM, "--weight", "50000"], "--weight = 50000 lbf is outside"),
    (["trim", "--mach", "15", "--alt", "110000", "--vehicle", "wang-stengel", "--weight", "-5"], "fixed mass"),
    ([*TRIM, "--vehicle", "nosuch"], "unknown vehicle 'nosuch'"),
    ([*TRIM, "--vehicle", "nofile.py:build"], "no file 'nofile.py'"),
    ([*TRIM, "--vehicle", "os:nope"], "has no function 'nope'"),
    ([*TRIM, "--vehicle", "no_such_module_xyz:build"], "cannot import module"),
    ([*TRIM, "--vehicle", "wang-stengel", "--earth", "spherical"], "eom: vehicle 'wang-stengel' takes no such option"),
    ([*TRIM, "--objective", "fastest"], "invalid choice"),
    ([*TRIM, "--earth", "round"], "invalid choice"),
    ([*TRIM, "-o", "out.txt"], "must end in .json"),
    ([*TRIM, "-o", "dir.json"], "'dir.json' is a folder"),
    ([*TRIM, "-o", "afile/t.json"], "'afile' is a file, not a folder"),
    ([*TRIM, "-o", "nodir/t.json"], "folder 'nodir' does not exist"),
    (["linearize", "--mach", "5", "--alt", "65000", "--states", "alpha,alpha,q"], "alpha given more than once"),
    (["linearize", "--mach", "5", "--alt", "65000", "--states", "speed"], "unknown state 'speed'"),
    (["linearize", "--mach", "5", "--alt", "65000", "--inputs", "flaps"], "unknown control name 'flaps'"),
    (["linearize", "--mach", "5", "--alt", "65000", "--outputs", "foo"], "unknown output 'foo'"),
    (["linearize", "--mach", "5", "--alt", "65000", "-o", "x.txt"], "must end in .mat or .json"),
    (["sweep", "--mach", "4:12:2"], "give --alt"),
    (["sweep", "--mach", "4:x", "--qbar", "1500"], "--mach: '4:x' is not a list"),
    (["sweep", "--mach", "3:13:1e-9", "--qbar", "1500"],
     "more than the limit of 100,000 (a coarser step, or --allow-large)"),
    (["sweep", "--mach", "3:inf:1", "--qbar", "1500"], "finite numbers"),
    (["sweep", "--mach", "3:1:1", "--qbar", "1500"], "is not a list"),
    (["sweep", "--mach", "3:4:0", "--qbar", "1500"], "is not a list"),
    (["sweep", "--mach", "3,nan", "--qbar", "1500"], "finite numbers"),
    (["sweep", "--mach", "3,4", "--qbar", "5"], "--qbar = 5 psf is outside"),
    (["sweep", "--mach", "3,4", "--alt", "40000", "--qbar", "1500"], "give --alt"),
    (["sweep", "--mach", "2:24:0.01", "--alt", "0:280000:10"], "more than the limit"),
    (["sweep", "--mach", "3,4", "--qbar", "1500", "--plot", "d.png"], "'d.png' is a folder"),
    (["sweep", "--mach", "3,4", "--qbar", "1500", "--plot", "x.gif"], "must end in .png or .pdf or .svg"),
    (["sweep", "--mach", "3,4", "--qbar", "1500", "-o", "d.csv"], "'d.csv' is a folder"),
    (["aero", "--mach", "5", "--alpha", "15"], "--alpha = 15 deg is outside"),
    (["aero", "--mach", "5", "--alpha", "2", "--rudder", "25"], "rudder = 25 deg is outside"),
    (["aero", "--mach", "5", "--alpha", "2", "--beta", "20"], "--beta = 20 deg is outside"),
    (["aero", "--mach", "5", "--alpha", "2", "--throttle", "1"], "unrecognized arguments"),
    (["model", "--mach", "5", "--alt", "65000", "--throttle", "2"], "--throttle = 2 is outside"),
    (["model", "--mach", "5", "--alt", "65000", "--elevator", "2"], "unrecognized arguments"),
    (["model", "--mach", "5", "--alt", "65000", "--alpha", "30"], "--alpha = 30 deg is outside"),
    (["signals", "--eom", "sideways"], "invalid choice"),
    (["optimize", "nosuch.toml"], "nosuch.toml: key '<file>': file not found"),
    (["optimize", "probdir"], "not a regular file"),
    (["optimize", "/dev/zero"], "not a regular file"),
    (["optimize", "binary.toml"], "not UTF-8 text"),
    (["optimize", "utf16.toml"], "not UTF-8 text"),
    (["optimize", "latin1.toml"], "not UTF-8 text"),
    (["optimize", "ok.toml", "--intervals", "0"], "--intervals: must be >= 1"),
    (["optimize", "ok.toml", "--intervals", "10000000"], "more than the limit of 1,000,000 a phase"),
    (["optimize", "ok.toml", "--intervals", "100000"],
     "more than the limit of 200,000 (fewer intervals, or --allow-large)"),
    (["optimize", "ok.toml", "--intervals", "many"], "invalid int value"),
    (["optimize", "ok.toml", "--mesh-tolerance", "-1"], "--mesh-tolerance: must be a positive number"),
    (["optimize", "ok.toml", "--mesh-tolerance", "nan"], "--mesh-tolerance: must be a positive number"),
    (["optimize", "ok.toml", "-o", "d.csv"], "'d.csv' is a folder"),
    (["optimize", "ok.toml", "--plot", "d.png"], "'d.png' is a folder"),
    (["optimize", "ok.toml", "-o", "afile/s.csv"], "'afile' is a file, not a folder"),
    (["optimize", "ok.toml", "--transcription", "euler"], "invalid choice"),
    (["optimize", "ok.toml", "--aero-calibration", "cfd"], "invalid choice"),
    (["model", "--vehicle", "shuttle", "--mach", "5", "--alt", "65000"], "does not build states from a flight"),
    (["aero", "--vehicle", "shuttle", "--mach", "5", "--alpha", "2"], "has no aerodynamic database"),
    (["optimize", "ok.toml", "--strict=yes"], "ignored explicit argument"),
    (["simulate", "nosuch.toml", "--strict"], "nosuch.toml"),
]

FILE_CASES = [
    (_edit('maximize = "latitude"', 'maximize = "latitude"\nphase = 5'), "objective.phase", "a phase index"),
    (_edit('maximize = "latitude"', 'maximize = "latitude"\nphase = "last"'), "objective.phase", "a phase index"),
    (_edit('maximize = "latitude"', 'maximize = "latitude"\nphase = []'), "objective.phase", "a phase index"),
    (_edit('maximize = "latitude"', 'maximize = 5'), "objective", "unknown state 5"),
    (BASE + "\n[ipopt]\nfoo_bar = 1\n", "ipopt.foo_bar", "no such IPOPT option"),
    (BASE + '\n[ipopt]\nmax_iter = "many"\n', "ipopt.max_iter", "IPOPT wants an integer"),
    (BASE + '\n[ipopt]\ntol = "tight"\n', "ipopt.tol", "IPOPT wants a number"),
    (BASE + "\n[ipopt]\nmax_iter = [1, 2]\n", "ipopt.max_iter", "expected a number or a string"),
    ('ipopt = 5\n' + BASE, "ipopt", "expected a table, got int"),
    (_edit("[problem]", "[problem]\npropulsion = 5"), "problem.propulsion", "expected a table, got int"),
    (_edit("[guess]", "[guess]\ninitial = 5"), "guess.initial", "expected a table"),
    (_edit('altitude = { value = 260000, unit = "ft" }', 'altitude = { value = [1, 2], unit = "ft" }'),
     "initial.altitude.value", "expected a number, got a list"),
    (_edit('final = { lower = 500, upper = 4000, guess = 2000, unit = "s" }',
           'final = { lower = -10, upper = -5, unit = "s" }'), "time.final", "before it starts"),
    (BASE + "\n[foo]\nbar = 1\n", "foo", "unknown key"),
    (_edit('name = "shuttle_reentry"', "name = 5"), "problem.name", "expected a string"),
    (_edit('model = "shuttle"', "model = 7"), "model", "expected a vehicle name"),
    (_edit('model = "shuttle"', 'model = "hovercraft"'), "problem.model", "unknown vehicle 'hovercraft'"),
    (_edit("intervals = 100", 'intervals = "many"'), "intervals", "must be an integer"),
    (_edit("intervals = 100", "intervals = 2.5"), "intervals", "must be an integer"),
    (_edit("intervals = 100", "intervals = -3"), "intervals", "must be >= 1"),
    (_edit('transcription = "hermite_simpson"', 'transcription = "radau"\ndegree = 0'), "degree", "must be 1..9"),
    (_edit('transcription = "hermite_simpson"', 'transcription = "euler"'), "transcription", "is not one of"),
    (_edit('altitude = { value = 260000, unit = "ft" }', 'altitude = { value = 260000, unit = 5 }'),
     "initial.altitude.value", "unit: expected a string"),
    (_edit('altitude = { value = 260000, unit = "ft" }', 'altitude = { value = "high", unit = "ft" }'),
     "initial.altitude.value", "expected a finite number"),
    (_edit('altitude = { value = 260000, unit = "ft" }', "altitude = 260000"), "initial.altitude",
     "expected a table"),
    (BASE + "\n[path]\nheating_rate = 5\n", "path.heating_rate", "expected a table"),
    (BASE + '\n[parameters]\nxcg_offset = { value = 1, unit = "ft" }\n', "parameters.xcg_offset", "unknown key"),
    (_edit("[problem]", "[problem]\nmesh_tolerance = 0"), "problem.mesh_tolerance", "must be positive"),
    (_edit("[problem]", '[problem]\nrelax_first = "heating"'), "problem.relax_first", "expected a list"),
    (_edit("[problem]", '[problem]\npropulsion = { rocket_isp_s = { value = 450, unit = "s" } }'),
     "problem.propulsion", "takes no such option"),
    ('limits = ["heating_rate"]\n' + BASE, "limits", "has no limit 'heating_rate'; its limits: none"),
    ('limits = "heating_rate"\n' + BASE, "limits", "expected a list of limit names"),
    ('limits = [5]\n' + BASE, "limits", "expected a list of limit names"),
    (_edit("[problem]", '[problem]\naero_calibration = "wind_tunnel"'), "problem.aero_calibration",
     "takes no such option"),
    (_edit('model = "shuttle"', 'model = "ghv_point_mass"\naero_calibration = "cfd"'), "problem.aero_calibration",
     "'cfd' is not 'none' or 'wind_tunnel'"),
    ("this is not = = toml", "<syntax>", ""),
]


def _check_exit_2(capsys, tmp_path, argv, needle):
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.perf_counter()
    code = main(argv)
    wall = time.perf_counter() - t0
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert code == 2, (argv, out.out, out.err)
    assert len(lines) == 1 and lines[0].startswith("ghv: error: ") and needle in lines[0], out.err
    assert out.out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == before            # nothing written, nothing left
    assert wall < 10.0


@pytest.mark.slow
@pytest.mark.parametrize("argv,needle", CLI_CASES, ids=[" ".join(a) or "(none)" for a, _ in CLI_CASES])
def test_bad_command_line_exits_2_naming_the_parameter(capsys, tmp_path, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    _setup(tmp_path)
    _check_exit_2(capsys, tmp_path, argv, needle)


@pytest.mark.slow
@pytest.mark.parametrize("text,key,needle", FILE_CASES, ids=[f"{k}: {n}" for _, k, n in FILE_CASES])
def test_bad_problem_file_exits_2_naming_file_and_key(capsys, tmp_path, monkeypatch, text, key, needle):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "p.toml"
    path.write_text(text)
    code = main(["optimize", str(path), "--quiet", "-o", str(tmp_path / "out.csv")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert str(path) in err[0] and f"key '{key}'" in err[0] and needle in err[0], err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


def test_the_fuzz_table_is_large():
    assert len(CLI_CASES) + len(FILE_CASES) >= 60


@pytest.mark.slow
def test_json_mode_prints_one_object_for_every_outcome(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["trim", "--mach", "50", "--alt", "65000", "--json"]) == 2
    out = capsys.readouterr()
    doc = json.loads(out.out)
    assert doc["status"] == "error" and "--mach = 50" in doc["reason"] and out.err.startswith("ghv: error:")
    assert main(["trim", "--mach", "10", "--alt", "50000", "--json"]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "failed" and doc["reasons"]
    path = tmp_path / "p.toml"
    path.write_text(BASE + '\n[path]\nheating_rate = { upper = 5, unit = "BTU/(ft^2 s)" }\n')
    assert main(["optimize", str(path), "--quiet", "--json"]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "not converged" and doc["reason"].startswith("IPOPT") and doc["violations"]


@pytest.mark.slow
def test_outputs_honour_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        assert main(["trim", "--mach", "5", "--alt", "65000", "-o", str(tmp_path / "t.json")]) == 0
    finally:
        os.umask(old)
    assert (tmp_path / "t.json").stat().st_mode & 0o777 == 0o644


@pytest.mark.slow
def test_a_write_that_fails_late_leaves_nothing(tmp_path, monkeypatch, capsys):
    """The CSV is written, then the figure fails: both are gone and the exit names the path."""
    from ghv_casadi.interface import plots

    def broken(fig, path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(plots, "save", broken)
    code = main(["sweep", "--mach", "4,5", "--qbar", "1500", "-o", str(tmp_path / "s.csv"), "--plot",
                 str(tmp_path / "s.png")])
    err = [line for line in capsys.readouterr().err.strip().splitlines() if line.startswith("ghv:")]
    assert code == 2 and err == [f"ghv: error: cannot write {tmp_path / 's.png'}: Permission denied"]
    assert not list(tmp_path.iterdir())


def test_sweep_ranges_end_exactly_where_asked():
    values = _range("0.3:24.2:0.1", "mach")
    assert values[0] == 0.3 and values[-1] == 24.2 and len(values) == 240
    assert _range("1:2:0.3", "mach")[-1] == pytest.approx(1.9)


def test_the_library_refuses_nan_with_its_own_error():
    import ghv_casadi as ghv
    m = ghv.ghv_model("flat")
    with pytest.raises(GHVInputError, match="mach: a finite number is required"):
        ghv.trim(m, "level", mach=float("nan"), altitude_ft=65000.0)


# ------------------------------------------------------------------------------------ property tests

st = hypothesis.strategies


@pytest.mark.slow
@hypothesis.settings(max_examples=300, deadline=None)
@hypothesis.given(st.text(max_size=20))
def test_length_parser_returns_feet_or_says_why(text):
    try:
        value = parse_length_ft(text, "--alt")
    except GHVInputError as exc:
        assert str(exc).startswith("--alt: ")
    else:
        assert isinstance(value, float)


@hypothesis.settings(max_examples=300, deadline=None)
@hypothesis.given(st.one_of(st.text(max_size=20), st.lists(st.floats(allow_nan=True), max_size=4).map(
    lambda v: ":".join(map(str, v))), st.lists(st.floats(), max_size=4).map(lambda v: ",".join(map(str, v)))))
@pytest.mark.slow
def test_range_parser_returns_finite_values_or_says_why(text):
    try:
        values = _range(text, "mach")
    except GHVInputError as exc:
        assert str(exc).startswith("--mach: ")
    else:
        assert values and all(np.isfinite(values)) and len(values) <= 100_000


_VALUES = st.one_of(st.integers(), st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=5),
                    st.booleans(), st.lists(st.integers(), max_size=3))
_PLACES = ['altitude = { value = 260000, unit = "ft" }', "intervals = 100", 'maximize = "latitude"',
           'final = { lower = 500, upper = 4000, guess = 2000, unit = "s" }', 'model = "shuttle"']


def _toml(v):
    return json.dumps(v) if not isinstance(v, bool) else ("true" if v else "false")


@pytest.mark.slow
@hypothesis.settings(max_examples=150, deadline=None, suppress_health_check=list(hypothesis.HealthCheck))
@hypothesis.given(place=st.sampled_from(_PLACES), value=_VALUES)
def test_problem_file_reader_refuses_wrong_types_with_its_own_error(tmp_path_factory, place, value):
    """Any value put where a problem file expects something else loads or raises ProblemFileError."""
    key = place.split(" = ")[0]
    text = BASE.replace(place, f"{key} = {_toml(value)}", 1)
    path = tmp_path_factory.mktemp("p") / "p.toml"
    path.write_text(text)
    try:
        problem_file.load(path)
    except problem_file.ProblemFileError as exc:
        assert str(path) in str(exc)


# ------------------------------------------------------------------------------------ signals

def _ghv():
    exe = Path(sys.executable).with_name("ghv")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]


def _interrupt(tmp_path, args, sig, after_s=2.0):
    p = subprocess.Popen(_ghv() + args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(after_s)
    assert p.poll() is None, "finished before the signal"
    p.send_signal(sig)
    t0 = time.perf_counter()
    out, err = p.communicate(timeout=30)
    return p.returncode, time.perf_counter() - t0, out, err


@pytest.mark.slow
@pytest.mark.parametrize("args", [["optimize", "reentry.toml", "-o", "out.csv", "--plot", "out.png"],
                                  ["sweep", "--mach", "2:24:0.05", "--alt", "40000:140000:2000", "-o", "out.csv"]],
                         ids=["optimize", "sweep"])
def test_ctrl_c_stops_within_a_second_and_writes_nothing(tmp_path, args):
    code, wall, out, err = _interrupt(tmp_path, args, signal.SIGINT)
    assert code == 130 and wall < 1.0, (code, wall, err)
    assert "ghv: interrupted" in err and "Traceback" not in err and "infeasible" not in out
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_sigterm_exits_143_and_writes_nothing(tmp_path):
    code, wall, out, err = _interrupt(tmp_path, ["optimize", "reentry.toml", "-o", "out.csv"], signal.SIGTERM)
    assert code == 143 and wall < 1.0 and "Traceback" not in err
    assert not list(tmp_path.iterdir())


def test_a_signal_inside_the_progress_callback_stops_ipopt_instead_of_escaping_into_casadi():
    # The race CI once lost: SIGTERM handled while IPOPT's progress callback runs raised SystemExit
    # inside CasADi's call, which printed a traceback. The callback must return "stop" (non-zero).
    import casadi as ca

    from ghv_casadi.core.interrupt import check, watch
    from ghv_casadi.optimal_control.nlp import _Progress

    class Stream:
        def write(self, text):
            os.kill(os.getpid(), signal.SIGTERM)     # the handler raises SystemExit in the middle of print

        def flush(self):
            pass

    cb = _Progress(2, 1, np.array([0.0]), np.array([1.0]), Stream())
    args = [ca.DM([1.0, 2.0]), ca.DM(0.5), ca.DM([2.0]), ca.DM.zeros(2), ca.DM.zeros(1), ca.DM()]
    with watch():
        assert cb.eval(args) == [1]
        assert cb.eval(args) == [1]                  # still pending: stop again, print nothing
        with pytest.raises(SystemExit) as e:
            check()
    assert e.value.code == 143


@pytest.mark.slow
def test_ctrl_c_with_keep_last_iterate_keeps_it(tmp_path):
    code, _, _, err = _interrupt(tmp_path, ["optimize", "reentry.toml", "-o", "out.csv", "--keep-last-iterate"],
                                 signal.SIGINT)
    assert code == 130 and "kept the last iterate" in err and (tmp_path / "out.csv").exists()


# ------------------------------------------------------------------------------------ figures

@pytest.fixture(scope="module")
def heating_solution():
    from ghv_casadi.optimal_control.nlp import CollocationNLP
    return CollocationNLP(problem_file.load(ocp_dir() / "shuttle_reentry_heating.toml", {"intervals": 40})).solve()


def _axes(fig, title):
    found = [ax for ax in fig.axes if ax.get_title().startswith(title)]
    assert found, [ax.get_title() for ax in fig.axes]
    return found[0]


@pytest.mark.slow
def test_solution_figure_draws_every_path_constraint_and_its_limit(heating_solution):
    import matplotlib
    matplotlib.use("Agg")
    from ghv_casadi.interface import plots
    fig = plots.solution(heating_solution)
    ax = _axes(fig, "heating_rate [BTU/(ft^2 s)]")
    limits = [line for line in ax.get_lines() if np.allclose(line.get_ydata(), 70.0)]
    assert limits and limits[0].get_linestyle() == "--"


@pytest.mark.slow
def test_multi_phase_figure_has_a_phase_legend_and_no_offset_noise():
    import matplotlib
    matplotlib.use("Agg")
    import ghv_casadi as ghv
    sol = ghv.run(ghv.load_problem("ascent.toml")).solution
    fig = ghv.plots.solution(sol)
    fig.canvas.draw()
    legend = fig.axes[0].get_legend()
    assert legend is not None and [t.get_text() for t in legend.get_texts()] == ["ramjet", "rocket"]
    for title in ("throttle", "latitude", "bank", "dynamic_pressure", "Cm_cg"):
        ax = _axes(fig, title)
        assert ax.yaxis.get_offset_text().get_text() == "", title        # a throttle at 1.0 shows 1, not 1e-8+1
    assert any(np.allclose(line.get_ydata(), 2260.0) for line in _axes(fig, "dynamic_pressure").get_lines())
    env = ghv.plots.ascent_envelope([sol])
    env.canvas.draw()
    ax = env.axes[0]
    box = ax.get_legend().get_window_extent()
    assert box.y1 <= ax.get_window_extent().y0            # the legend hides no data: it is below the axes
    panel = _axes(fig, "altitude [1000 ft] vs Mach")
    labels = [t.get_window_extent() for t in ax.texts] + [t.get_window_extent() for t in panel.texts]
    assert len(labels) >= 8
    for group in (ax.texts, panel.texts):                 # the line labels do not overlap each other
        boxes = [t.get_window_extent() for t in group]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1:]:
                assert not a.overlaps(b), (a, b)


@pytest.mark.slow
def test_linearize_prints_all_four_matrices(capsys):
    assert main(["linearize", "--mach", "5", "--alt", "65000", "--outputs", "alpha,q"]) == 0
    out = capsys.readouterr().out
    for name in ("A =", "B =", "C =", "D ="):
        assert f"\n{name}\n" in out, name
