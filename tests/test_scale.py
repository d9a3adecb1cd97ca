"""Scale-out of sweeps on Dask (issue 13, first part): the same results serially and on 2 or 3 workers,
resuming an interrupted run, the Parquet table and its metadata, an unreachable scheduler."""
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ghv_casadi.interface.cli import main
from ghv_casadi.scale.results import Parts
from ghv_casadi.scale.sweep import chunks, distributed_sweep, fingerprint

pq = pytest.importorskip("pyarrow.parquet")        # the 'scale' extra: Parquet and Dask
pytest.importorskip("dask.distributed")

MACHS = [4.0, 5.0, 6.0, 7.0, 8.0]
ALTS = [70000.0, 90000.0]


def _strip(rows):
    """The rows without the solve's wall time (a timing, not a result)."""
    return [{k: v for k, v in r.items() if k != "solve_wall_s"} for r in rows]


@pytest.fixture(scope="module")
def serial():
    return distributed_sweep("ghv", {}, MACHS, ALTS, workers=1, chunk_size=2, progress=False)


@pytest.mark.slow
def test_local_cluster_gives_bit_identical_results_to_serial(serial):
    """Every chunk starts cold, so a point's trim depends only on its chunk: the rows of 2 and 3
    worker processes equal the serial rows exactly (every float to the bit), in grid order."""
    cols, rows, stats = serial
    assert stats["chunks"] == len(ALTS) * 3 and len(rows) == len(MACHS) * len(ALTS)
    assert sum(r["status"] == "trimmed" for r in rows) >= 8
    for workers in (2, 3):
        c2, r2, _ = distributed_sweep("ghv", {}, MACHS, ALTS, workers=workers, chunk_size=2, progress=False)
        assert c2 == cols and _strip(r2) == _strip(rows)


def test_resume_runs_only_the_missing_chunks(serial, tmp_path):
    cols, rows, _ = serial
    out = tmp_path / "sweep.parquet"
    parts = Path(f"{out}.parts")
    done, start = [0, 3], 0
    left = Parts(out, fingerprint=fingerprint("ghv", {}, MACHS, {"altitude_ft": ALTS}, "level", None, 2))
    for i, ms, _ in chunks(MACHS, ALTS, 2):           # an interrupted run left chunks 0 and 3
        if i in done:
            left.write(i, rows[start:start + len(ms)], cols)
        start += len(ms)
    with pytest.raises(Exception, match="--resume"):
        distributed_sweep("ghv", {}, MACHS, ALTS, workers=1, chunk_size=2, out=out, progress=False)
    c, r, stats = distributed_sweep("ghv", {}, MACHS, ALTS, workers=1, chunk_size=2, out=out, resume=True,
                                    progress=False)
    assert stats["run_chunks"] == stats["chunks"] - len(done)
    assert _strip(r) == _strip(rows) and not parts.exists()
    table = pq.read_table(out)
    assert table.num_rows == len(rows) and "alpha_deg" in table.column_names
    meta = json.loads(table.schema.metadata[b"ghv_casadi"])
    assert meta["grid"]["mach"] == MACHS and meta["grid"]["altitude_ft"] == ALTS
    assert meta["model_info"]["vehicle"] == "ghv" and "propulsion_model" in meta["model_info"]


@pytest.mark.slow
def test_sweep_cli_on_workers_writes_parquet(tmp_path, capsys):
    out = tmp_path / "grid.parquet"
    assert main(["sweep", "--mach", "4,5,6", "--alt", "70000,90000", "--workers", "2", "--chunk", "2", "-o", str(out),
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["points"] == 6 and doc["run"]["chunks"] == 4
    assert pq.read_table(out).num_rows == 6
    assert main(["sweep", "--mach", "4,5", "--alt", "70000", "--resume", "-o", str(tmp_path / "x.csv")]) == 2
    assert "--resume" in capsys.readouterr().err


def _ghv():
    """The installed ``ghv`` command (or ``python -m ghv_casadi`` where there is none)."""
    exe = Path(sys.executable).with_name("ghv")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]


@pytest.mark.slow
def test_unreachable_scheduler_exits_2_within_10_s():
    t0 = time.perf_counter()
    r = subprocess.run(_ghv() + ["sweep", "--mach", "5", "--alt", "70000", "--scheduler", "tcp://127.0.0.1:9"],
                       capture_output=True, text=True, timeout=60)
    wall = time.perf_counter() - t0
    assert r.returncode == 2 and "tcp://127.0.0.1:9" in r.stderr and "Traceback" not in r.stderr
    assert wall < 15.0          # 10 s to give up connecting, plus the process's start


def test_rows_are_plain_values(serial):
    _, rows, _ = serial
    for r in rows:
        for v in r.values():
            assert v is None or isinstance(v, (str, int, float)) and (not isinstance(v, float) or np.isfinite(v))


@pytest.mark.slow
def test_linear_model_family_over_the_grid(tmp_path, capsys):
    """--linear-models: the exact linear model of every trimmed point, stacked over the grid in one .mat
    with its axes; the model at a point equals the serial linearization there; Octave loads it."""
    import shutil

    import scipy.io as sio

    import ghv_casadi as ghv
    fam = tmp_path / "family.mat"
    assert main(["sweep", "--mach", "4,6", "--alt", "70000,90000", "--workers", "2", "--chunk", "2",
                 "--linear-models", str(fam), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    n = doc["run"]["linear_models_written"]
    d = sio.loadmat(fam, simplify_cells=True)
    assert d["A"].shape[2] == n == len(d["Grid"]["mach"]) >= 3
    k = [i for i in range(n) if d["Grid"]["mach"][i] == 6.0 and d["Grid"]["altitude_ft"][i] == 90000.0][0]
    m = ghv.ghv_model("flat")
    lin = ghv.linearize(ghv.solve_trim(m, ghv.trim(m, "level", mach=6.0, altitude_ft=90000.0)))
    np.testing.assert_allclose(d["A"][:, :, k], lin.A, rtol=1e-6, atol=1e-9)
    # the same models in the grid's shape (Mach x altitude), NaN where a point did not trim
    assert list(d["Axes"]["mach"]) == [4.0, 6.0] and list(d["Axes"]["altitude_ft"]) == [70000.0, 90000.0]
    nx = d["A"].shape[0]
    assert d["Agrid"].shape == (nx, nx, 2, 2) and d["x0grid"].shape == (nx, 2, 2)
    assert d["Trimmed"].sum() == n and d["Trimmed"][1, 1]
    np.testing.assert_array_equal(d["Agrid"][:, :, 1, 1], d["A"][:, :, k])
    for i, j in zip(*np.nonzero(~d["Trimmed"].astype(bool))):
        assert np.isnan(d["Agrid"][:, :, i, j]).all()
    for kk in range(n):
        i, j = [4.0, 6.0].index(d["Grid"]["mach"][kk]), [70000.0, 90000.0].index(d["Grid"]["altitude_ft"][kk])
        np.testing.assert_array_equal(d["Bgrid"][:, :, i, j], d["B"][:, :, kk])
    octave = shutil.which("octave-cli") or shutil.which("octave")
    assert octave, "GNU Octave is installed by .ci/run"
    r = subprocess.run([octave, "--no-gui", "--eval", f"load('{fam}'); disp(size(A, 3)); disp(numel(Grid.mach)); "
                        "disp(size(Agrid, 4)); disp(nnz(Trimmed))"], capture_output=True, text=True, timeout=120)
    assert r.stdout.split()[:4] == [str(n), str(n), "2", str(n)], r.stdout + r.stderr


@pytest.mark.slow
def test_a_worker_killed_mid_run_loses_nothing(tmp_path):
    """A worker process killed (SIGKILL) once the first results are in: its nanny restarts it, Dask
    re-runs the lost tasks (retries), and every chunk arrives exactly once with the serial result."""
    import os
    import signal
    import threading

    import dask.distributed as dd
    cluster = dd.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                              silence_logs=50)
    client = dd.Client(cluster)
    try:
        pids = list(client.run(os.getpid).values())
        out = tmp_path / "killed.parquet"
        parts = Path(f"{out}.parts")
        killed = []

        def kill():
            t_end = time.perf_counter() + 60
            while time.perf_counter() < t_end:
                if parts.exists() and len(list(parts.glob("part_*.parquet"))) >= 3:
                    os.kill(pids[0], signal.SIGKILL)
                    killed.append(len(list(parts.glob("part_*.parquet"))))
                    return
                time.sleep(0.01)

        machs = list(np.linspace(4.0, 8.0, 32))
        t = threading.Thread(target=kill)
        t.start()
        c, r, stats = distributed_sweep("ghv", {}, machs, ALTS, chunk_size=1, scheduler=cluster.scheduler_address,
                                        out=out, progress=False)
        t.join()
        assert killed and killed[0] < stats["chunks"]        # the kill landed while the sweep ran
        assert stats["chunks"] == len(machs) * len(ALTS) == len(r)
        assert _strip(r) == _strip(distributed_sweep("ghv", {}, machs, ALTS, workers=1, chunk_size=1,
                                                     progress=False)[1])
    finally:
        client.close()
        cluster.close()


def _mc(tmp_path, samples=24, extra=""):
    from ghv_casadi.interface import montecarlo_file
    text = montecarlo_file.resolve("montecarlo_m6_trim.toml").read_text().replace("samples = 200",
                                                                                  f"samples = {samples}")
    path = tmp_path / "mc.toml"
    path.write_text(text + extra)
    return montecarlo_file.load(path), path


@pytest.mark.slow
def test_montecarlo_is_deterministic_across_workers_and_sample_counts(tmp_path):
    """The same seed gives bit-identical samples and results serially and on 2 workers; a sample's draw
    depends on the seed and its index only (the first 8 of 24 samples = an 8-sample run's)."""
    from ghv_casadi.scale.montecarlo import run_montecarlo
    mc, _ = _mc(tmp_path)
    serial, stats = run_montecarlo(mc, workers=1, progress=False)
    assert stats["succeeded"] == 24
    par, _ = run_montecarlo(mc, workers=2, per_task=5, progress=False)
    assert par == serial
    mc8, _ = _mc(tmp_path, 8)
    short, _ = run_montecarlo(mc8, workers=1, progress=False)
    assert [{k: v for k, v in r.items() if k.startswith("drawn_")} for r in short] == \
        [{k: v for k, v in r.items() if k.startswith("drawn_")} for r in serial[:8]]


def test_montecarlo_physics_more_lift_trims_at_less_alpha(tmp_path):
    """Only the lift dispersed: the trimmed alpha falls as the lift factor rises (level flight needs the
    same lift), and the sample standard deviation of the factor matches the stated sigma."""
    from ghv_casadi.interface import montecarlo_file
    from ghv_casadi.scale.montecarlo import run_montecarlo
    text = montecarlo_file.resolve("montecarlo_m6_trim.toml").read_text()
    head = text[:text.index("[dispersions]")]
    path = tmp_path / "lift.toml"
    path.write_text(head.replace("samples = 200", "samples = 60")
                    + '[dispersions]\nCL_scale = { distribution = "normal", sigma = 0.05 }\n')
    rows, _ = run_montecarlo(montecarlo_file.load(path), workers=1, progress=False)
    s = np.array([r["drawn_CL_scale"] for r in rows])
    a = np.array([r["alpha_deg"] for r in rows])
    assert np.corrcoef(s, a)[0, 1] < -0.95
    assert 0.035 < s.std(ddof=1) < 0.065


@pytest.mark.parametrize("edit, key", [
    (("sigma = 0.10 }", "sigma = -0.1 }"), "dispersions.CL_scale.sigma"),
    (("CL_scale = {", "CQ_scale = {"), "dispersions.CQ_scale"),
    (('distribution = "normal", sigma = 0.05 }', 'distribution = "gamma", sigma = 0.05 }'),
     "dispersions.density_scale.distribution"),
    (("samples = 200", "samples = 0"), "montecarlo.samples"),
    (('weight = { value = 250000, unit = "lbf" }', 'weight = { value = 250000 }'), "condition.weight"),
])
def test_bad_montecarlo_files_exit_2(tmp_path, capsys, edit, key):
    from ghv_casadi.interface import montecarlo_file
    text = montecarlo_file.resolve("montecarlo_m6_trim.toml").read_text()
    assert edit[0] in text
    path = tmp_path / "bad_mc.toml"
    path.write_text(text.replace(edit[0], edit[1], 1))
    assert main(["montecarlo", str(path), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "bad_mc.toml" in err and key in err and "Traceback" not in err


@pytest.mark.slow
def test_montecarlo_cli(tmp_path, capsys):
    out, png = tmp_path / "mc.parquet", tmp_path / "mc.png"
    assert main(["montecarlo", "montecarlo_m6_trim.toml", "--samples", "12", "--workers", "1", "--quiet", "--json",
                 "-o", str(out), "--plot", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["run"]["samples"] == 12 and "alpha_deg" in doc["summary"]
    t = pq.read_table(out)
    assert t.num_rows == 12 and json.loads(t.schema.metadata[b"ghv_casadi"])["seed"] == 20261215
    assert png.stat().st_size > 1000


@pytest.mark.slow
def test_ctrl_c_then_resume_runs_only_the_missing_samples(tmp_path):
    """A real Ctrl-C: ``ghv montecarlo -o FILE.parquet`` on 2 workers, interrupted once a few tasks
    are in, exits 130 with no output file and says how many tasks it kept; ``--resume`` (serially)
    runs the other tasks only, keeps the interrupted run's rows bit for bit and gives every sample
    exactly once, in sample order."""
    import signal

    from ghv_casadi.scale.results import read_parquet
    cmd = _ghv()
    samples, out = 600, tmp_path / "mc.parquet"
    parts = Path(f"{out}.parts")
    args = ["montecarlo", "montecarlo_m6_trim.toml", "--samples", str(samples), "-o", str(out)]
    p = subprocess.Popen(cmd + args + ["--workers", "2"], cwd=tmp_path, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    t_end = time.perf_counter() + 120
    while time.perf_counter() < t_end and p.poll() is None and len(list(parts.glob("part_*.parquet"))) < 3:
        time.sleep(0.02)
    assert p.poll() is None, "finished before the signal"
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and "Traceback" not in err, err
    kept = sorted(parts.glob("part_*.parquet"))
    assert not out.exists() and 3 <= len(kept) < samples // 10
    assert f"of {samples // 10} tasks" in err and "--resume" in err and str(parts) in err
    before = {int(k.stem.split("_")[1]): read_parquet(k)[0] for k in kept}

    r = subprocess.run(cmd + args + ["--workers", "1", "--resume", "--quiet", "--json"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    run = json.loads(r.stdout)["run"]
    assert run["run_tasks"] == samples // 10 - len(kept) and run["tasks"] == samples // 10
    rows, _, _ = read_parquet(out)
    assert [row["sample"] for row in rows] == list(range(samples)) and not parts.exists()
    for i, part in before.items():
        assert rows[10 * i:10 * i + 10] == part
