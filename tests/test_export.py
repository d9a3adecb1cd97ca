"""Export: .mat round trip, Octave ss() with names, python-control, grid export, JSON, atomic writes."""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest
import scipy.io as sio

from ghv_casadi.analysis import trim
from ghv_casadi.analysis.linearize import linearize
from ghv_casadi.interface.export import (
    linear_model_dict,
    save_grid_mat,
    save_mat,
    write_json,
)

OCTAVE = shutil.which("octave-cli") or shutil.which("octave")


@pytest.fixture(scope="module")
def lin(flat):
    return linearize(trim.solve_trim(flat, trim.level(flat, 5.0, 65000.0)))


def test_mat_round_trip(lin, tmp_path):
    path = save_mat(lin, tmp_path / "ghv_m5.mat")
    d = sio.loadmat(path, simplify_cells=True)
    np.testing.assert_array_equal(d["A"], lin.A)
    np.testing.assert_array_equal(d["B"], lin.B)
    np.testing.assert_array_equal(np.atleast_2d(d["C"]), lin.C)
    assert list(d["StateName"]) == lin.state_names and list(d["InputName"]) == lin.input_names
    assert list(d["OutputName"]) == lin.output_names and list(d["StateUnit"]) == lin.state_units
    np.testing.assert_allclose(d["x0"], lin.x0)
    op = d["OperatingPoint"]
    assert op["mach"] == pytest.approx(5.0) and op["trim_mode"] == "level" and op["max_residual"] < 1e-9
    assert op["solver_status"] == "Solve_Succeeded" and op["xcg_ft"] > 9
    meta = d["Metadata"]
    assert meta["package_version"] and meta["control_residuals"] == "remove" and meta["vehicle"] == "ghv"
    assert list(meta["blend_super_hyper"]) == [3.6, 4.0]


def test_atomic_write_leaves_no_partial_file(lin, tmp_path):
    from ghv_casadi.errors import GHVInputError
    with pytest.raises(GHVInputError, match="does not exist"):
        save_mat(lin, tmp_path / "missing" / "x.mat")
    bad = {"not serialisable": object()}
    with pytest.raises(TypeError):
        write_json(bad, tmp_path / "x.json")
    assert not list(tmp_path.iterdir())


@pytest.mark.slow
def test_python_control_loads_with_names(lin, tmp_path):
    control = pytest.importorskip("control")
    d = sio.loadmat(save_mat(lin, tmp_path / "m.mat"), simplify_cells=True)
    sys = control.ss(d["A"], d["B"], d["C"], d["D"], states=list(d["StateName"]), inputs=list(d["InputName"]),
                     outputs=list(d["OutputName"]))
    assert sys.state_labels == lin.state_names and sys.input_labels == lin.input_names
    np.testing.assert_allclose(np.sort_complex(control.poles(sys)), np.sort_complex(lin.eigenvalues()), rtol=1e-9)


@pytest.mark.slow
def test_octave_loads_and_builds_ss(lin, tmp_path):
    if OCTAVE is None:
        if os.environ.get("CI"):
            pytest.fail("CI must provide GNU Octave with the control package (.ci/run installs them)")
        pytest.skip("GNU Octave is not installed here (.ci/run installs it)")
    path = save_mat(lin, tmp_path / "ghv_m5.mat")
    script = (f"load('{path}'); pkg load control; sys = ss(A, B, C, D, 'stname', StateName, 'inname', InputName, "
              "'outname', OutputName); p = sort(abs(pole(sys))); printf('%d %d %d\\n', size(A,1), size(B,2), "
              "size(C,1)); printf('%s\\n', sys.stname{3}); printf('%.12g\\n', p); "
              "printf('%.6g\\n', OperatingPoint.mach);")
    r = subprocess.run([OCTAVE, "--no-gui", "--quiet", "--eval", script], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.split()
    assert lines[:3] == [str(lin.A.shape[0]), str(lin.B.shape[1]), str(lin.C.shape[0])]
    assert lines[3] == "alpha"
    poles = np.array([float(v) for v in lines[4:4 + lin.A.shape[0]]])
    np.testing.assert_allclose(poles, np.sort(np.abs(lin.eigenvalues())), rtol=1e-8)
    assert float(lines[-1]) == pytest.approx(5.0)


def test_grid_export(flat, tmp_path):
    lins, machs = [], [4.0, 6.0, 8.0]
    for m in machs:
        lins.append(linearize(trim.solve_trim(flat, trim.level(flat, m, 75000.0))))
    path = save_grid_mat(lins, {"mach": machs, "altitude_ft": [75000.0] * 3}, tmp_path / "grid.mat")
    d = sio.loadmat(path, simplify_cells=True)
    assert d["A"].shape == (9, 9, 3) and d["B"].shape == (9, 5, 3)
    np.testing.assert_array_equal(d["A"][:, :, 2], lins[2].A)
    np.testing.assert_allclose(d["Grid"]["mach"], machs)


def test_json_of_linear_model_and_trim(lin, tmp_path):
    d = linear_model_dict(lin)
    write_json(d, tmp_path / "lin.json")
    back = json.loads((tmp_path / "lin.json").read_text())
    np.testing.assert_array_equal(np.array(back["A"]), lin.A)
    assert back["state_names"] == lin.state_names and {m["name"] for m in back["modes"]} >= {"phugoid", "spiral"}


def test_result_tables_convert_at_the_edge_once_and_read_back():
    """A Table holds library units; its edge view names each column with its unit (angles and their
    rates in deg, psf for a dynamic pressure, nothing for a dimensionless or text column) and
    converts by the Signal's factor; a file's rows read back to the same values."""
    import math

    from ghv_casadi.core.signals import TEXT, Record, Table, column
    cols = [column("alpha", "rad"), column("q", "rad/s"), column("dynamic_pressure", "lbf/ft^2"),
            column("mach", "-"), column("status", TEXT), column("iterations", "-"), column("fuel_flow", "lbf/s")]
    t = Table(cols, [{"alpha": 0.05, "q": -0.01, "dynamic_pressure": 1500.0, "mach": 6.0, "status": "trimmed",
                      "iterations": 7, "fuel_flow": float("nan")}, {"status": "failed", "iterations": 40}])
    assert t.edge_columns() == ["alpha_deg", "q_deg_s", "dynamic_pressure_psf", "mach", "status", "iterations",
                                "fuel_flow_lbf_s"]
    e = t.edge_rows()
    assert e[0]["alpha_deg"] == pytest.approx(np.degrees(0.05), rel=1e-15)
    assert e[0]["q_deg_s"] == pytest.approx(np.degrees(-0.01), rel=1e-15)
    assert e[0]["iterations"] == 7 and isinstance(e[0]["iterations"], int)
    assert e[0]["fuel_flow_lbf_s"] is None and e[1]["alpha_deg"] is None and e[1]["status"] == "failed"
    back = t.from_edge(e)
    assert back.rows[0]["alpha"] == pytest.approx(0.05, rel=1e-15) and back.rows[1]["alpha"] is None
    assert len(t.where("status", "trimmed")) == 1 and np.isnan(t.column("alpha")[1])
    r = Record(cols[:2], {"alpha": 0.1})
    assert r.value("alpha") == 0.1 and math.isnan(r.value("q")) and math.isnan(r.value("nosuch"))
    assert list(r.extended([column("mode", TEXT)], {"mode": "level"}).edge()) == ["alpha_deg", "q_deg_s", "mode"]
