"""The ``ghv`` command line: outputs, units, exit codes, one-line errors."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ghv_casadi.interface.cli import main


def run(*args):
    """Run the installed CLI in a fresh process, as a user would."""
    exe = Path(sys.executable).with_name("ghv")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=120)


def run_here(capsys, *args):
    """Run the CLI's ``main`` in this process (fast): (exit code, stdout, stderr)."""
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.slow
def test_aero_json_keys_and_values(aero):
    r = run("aero", "--mach", "15", "--alpha", "2", "--right-elevon", "-5", "--left-elevon", "-5", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
        assert isinstance(out[key], float)
    import numpy as np
    ref = aero(15.0, np.radians(2.0), 0.0, np.radians(-5.0), np.radians(-5.0), 0.0)
    assert out["CL"] == pytest.approx(ref["CL"], rel=1e-12)
    assert out["options"]["control_residuals"] == "remove"
    assert out["inputs"]["alpha_deg"] == 2.0


@pytest.mark.slow
def test_aero_human_output_and_options():
    r = run("aero", "--mach", "6", "--alpha", "4", "--residuals", "keep", "--tables")
    assert r.returncode == 0, r.stderr
    assert "CL" in r.stdout and "control_residuals=keep" in r.stdout and "keshmiri2005_tables" in r.stdout


@pytest.mark.slow
def test_model_command_reports_forces_and_mass_properties():
    r = run("model", "--mach", "5", "--alt", "65000", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    y = out["outputs"]
    for key in ("lift", "drag", "thrust", "fuel_flow", "pitch_moment", "xcg", "Ixx", "Iyy", "Izz", "mass"):
        assert key in y and key in out["units"]
    assert y["mach"] == pytest.approx(5.0, rel=1e-9)
    assert out["units"]["lift"] == "lbf" and out["units"]["fuel_flow"] == "lbf/s"
    assert out["options"]["control_residuals"] == "remove"
    human = run("model", "--mach", "5", "--alt", "20km")
    assert human.returncode == 0 and "lbf/ft^2" in human.stdout and "65,617 ft" in human.stdout


@pytest.mark.parametrize("args,needle", [
    (["aero", "--mach", "15", "--alpha", "15"], "alpha = 15 deg is outside"),
    (["aero", "--mach", "30", "--alpha", "2"], "mach = 30 is outside"),
    (["aero", "--mach", "x", "--alpha", "2"], "'x' is not a number"),
    (["aero", "--mach", "nan", "--alpha", "2"], "must be finite"),
    (["aero", "--alpha", "2"], "required: --mach"),
    (["aero", "--mach", "5", "--alpha", "2", "--rudder", "25"], "rudder = 25 deg"),
    (["model", "--mach", "5", "--alt", "90km"], "--alt = 295276 ft is outside the valid range [0, 282152] ft"),
    (["model", "--mach", "5", "--alt", "3furlong"], "unknown unit 'furlong'"),
    (["model", "--mach", "5", "--alt", "65000", "--weight", "50000"], "--weight = 50000 lbf"),
    (["model", "--mach", "5", "--alt", "65000", "--throttle", "2"], "--throttle = 2 is outside"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_exits_2_with_one_line(capsys, args, needle):
    code, out, err = run_here(capsys, *args)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ghv: error:"), err
    assert needle in lines[0]


def test_bad_input_in_a_real_process_has_no_traceback():
    r = run("aero", "--mach", "15", "--alpha", "15")
    assert r.returncode == 2 and r.stdout == "" and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines() == ["ghv: error: --alpha = 15 deg is outside the valid range [-1, 12] deg"]


@pytest.mark.slow
def test_signals_lists_units():
    r = run("signals", "--eom", "point_mass")
    assert r.returncode == 0
    assert "velocity" in r.stdout and "ft/s" in r.stdout and "controls (5)" in r.stdout and "canard" in r.stdout
    r = run("signals", "--vehicle", "wang-stengel")
    assert r.returncode == 0 and "engine_setting" in r.stdout


@pytest.mark.slow
def test_main_returns_codes(capsys):
    assert main(["aero", "--mach", "5", "--alpha", "1"]) == 0
    assert main(["aero", "--mach", "5", "--alpha", "-3"]) == 2
    assert "outside" in capsys.readouterr().err


def test_version():
    r = run("--version")
    assert r.returncode == 0 and "ghv_casadi" in r.stdout


def test_data_found_from_the_installed_package(tmp_path):
    """From a neutral directory the package finds its data; when installed, inside the package."""
    code = ("import ghv_casadi, ghv_casadi.core.data as d, pathlib; import ghv_casadi.vehicles.ghv as g; "
            "g.build('flat');"
            "print(pathlib.Path(ghv_casadi.__file__).parent); print(d.models_dir()); print(d.ocp_dir())")
    installed = "site-packages" in __import__("ghv_casadi").__file__
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} if installed else None
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    pkg, models, ocp = (Path(p) for p in r.stdout.split())
    assert (models / "ghv" / "aero_keshmiri2005.json").exists() and (ocp / "README.md").exists()
    if "site-packages" in str(pkg):
        assert models.is_relative_to(pkg) and ocp.is_relative_to(pkg)


TRIM_KEYS = ("status", "mach", "altitude_ft", "velocity_ft_s", "dynamic_pressure_psf", "alpha_deg", "theta_deg",
             "throttle", "right_elevon_deg", "left_elevon_deg", "rudder_deg", "lift_lbf", "drag_lbf", "thrust_lbf",
             "weight_lbf", "max_residual", "solve_wall_s")


def test_trim_json(tmp_path):
    r = run("trim", "--mach", "5", "--alt", "65000", "--json", "-o", str(tmp_path / "t.json"))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in TRIM_KEYS:
        assert key in out, key
    assert out["status"] == "trimmed" and out["mach"] == pytest.approx(5.0)
    assert json.loads((tmp_path / "t.json").read_text())["alpha_deg"] == pytest.approx(out["alpha_deg"])


@pytest.mark.slow
def test_trim_units_on_altitude():
    a = json.loads(run("trim", "--mach", "6", "--alt", "24km", "--json").stdout)
    b = json.loads(run("trim", "--mach", "6", "--alt", "78740.157ft", "--json").stdout)
    assert a["altitude_ft"] == pytest.approx(78740.157, abs=1e-3)
    assert a["alpha_deg"] == pytest.approx(b["alpha_deg"], rel=1e-6)


@pytest.mark.slow
def test_trim_human_table_and_modes():
    r = run("trim", "--mach", "5", "--alt", "65000", "--mode", "turn", "--bank", "30")
    assert r.returncode == 0 and "TRIMMED" in r.stdout and "deg" in r.stdout and "lbf/ft^2" in r.stdout
    r = run("trim", "--mach", "15", "--alt", "110000", "--vehicle", "wang-stengel", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["throttle"] == pytest.approx(0.1762, abs=2e-4)


@pytest.mark.slow
def test_no_trim_exits_3_and_writes_nothing(tmp_path):
    out = tmp_path / "t.json"
    r = run("trim", "--mach", "10", "--alt", "50000", "-o", str(out))
    assert r.returncode == 3
    assert "thrust" in r.stdout and "why:" in r.stdout
    assert r.stderr.strip().startswith("ghv: no trim: thrust")
    assert not out.exists() and not list(tmp_path.iterdir())
    r = run("linearize", "--mach", "10", "--alt", "50000", "-o", str(tmp_path / "x.mat"))
    assert r.returncode == 3 and not list(tmp_path.iterdir())


@pytest.mark.parametrize("args,needle", [
    (["trim", "--mach", "30", "--alt", "65000"], "--mach = 30 is outside the valid range [0.3, 24.2]"),
    (["trim", "--mach", "5", "--alt", "-5"], "--alt = -5 ft is outside"),
    (["trim", "--mach", "5", "--alt", "65000", "--mode", "turn"], "turn: give exactly one"),
    (["trim", "--mach", "5", "--alt", "65000", "--gamma", "3"], "only the 'climb' mode"),
    (["linearize", "--mach", "5", "--alt", "65000", "-o", "x.txt"], "must end in .mat or .json"),
    (["linearize", "--mach", "5", "--alt", "65000", "--states", "speed"], "unknown state 'speed'"),
    (["sweep", "--mach", "4:12:2"], "give --alt"),
    (["sweep", "--mach", "4:x", "--qbar", "1500"], "--mach: '4:x' is not a list"),
])
def test_trim_bad_input(capsys, args, needle):
    code, out, err = run_here(capsys, *args)
    assert code == 2, out + err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]


@pytest.mark.slow
def test_linearize_writes_mat(tmp_path):
    import scipy.io as sio
    out = tmp_path / "ghv_m5.mat"
    r = run("linearize", "--mach", "5", "--alt", "65000", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "short period" in r.stdout and "Dutch roll" in r.stdout
    d = sio.loadmat(out, simplify_cells=True)
    assert d["A"].shape == (9, 9) and list(d["InputName"])[0] == "throttle"
    r = run("linearize", "--mach", "5", "--alt", "65000", "--json")
    assert json.loads(r.stdout)["linear_model"]["state_names"][0] == "airspeed"


@pytest.mark.slow
def test_sweep_csv_and_plot(tmp_path):
    r = run("sweep", "--mach", "4:10:2", "--qbar", "1500,2260", "-o", str(tmp_path / "s.csv"),
            "--plot", str(tmp_path / "s.png"))
    assert r.returncode == 0, r.stderr
    lines = (tmp_path / "s.csv").read_text().splitlines()
    assert lines[0].startswith("mach,altitude_ft,dynamic_pressure_psf") and len(lines) == 9
    assert (tmp_path / "s.png").stat().st_size > 1000
    assert "trim 8/8" in r.stderr


@pytest.mark.slow
def test_trim_on_the_spherical_earth():
    a = json.loads(run("trim", "--mach", "15", "--alt", "110000", "--json").stdout)
    b = json.loads(run("trim", "--mach", "15", "--alt", "110000", "--earth", "spherical", "--json").stdout)
    assert b["status"] == "trimmed" and b["alpha_deg"] < a["alpha_deg"] - 0.5
    assert b["options"]["earth"] == "spherical"
    r = run("trim", "--mach", "5", "--alt", "65000", "--earth", "spherical", "--mode", "turn", "--bank", "20")
    assert r.returncode == 2 and "is not one of level, climb" in r.stderr


@pytest.mark.slow
def test_a_control_named_like_a_flag_takes_that_flag(capsys):
    """The point-mass GHV's control ``alpha`` is the command's ``--alpha`` (the flags clashed and
    argparse died with a traceback): ``ghv model`` flies it, ``ghv aero`` evaluates at it."""
    assert main(["model", "--vehicle", "ghv_point_mass", "--mach", "5", "--alt", "65000", "--alpha", "3",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["inputs"]["alpha_deg"] == 3.0
    assert main(["model", "--vehicle", "ghv_point_mass", "--mach", "5", "--alt", "65000", "--alpha", "6",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["outputs"]["CL"] > doc["outputs"]["CL"] + 0.02   # the control moved
    assert main(["aero", "--vehicle", "ghv_point_mass", "--mach", "5", "--alpha", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["inputs"]["alpha_deg"] == 2.0

