"""Benchmark of the vehicle model against its targets.

Usage: ``python bench/bench_model.py [--out bench/results]``.  Writes ``model.json`` (the figures)
and ``model.png`` (each figure against its target).  Timings are medians over repeated runs on
this machine; the startup figures are fresh interpreter processes.
"""
import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np
from _common import write_results  # noqa: E402

TARGETS = {  # the speed targets of the model
    "flat_f_call_us": 50.0,
    "flat_jacobian_call_us": 200.0,
    "flat_map_10000_ms": 50.0,
    "import_and_build_s": 1.5,
}


def _median_time(fn, repeat, number):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def _startup(code, runs=5):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    import casadi as ca

    from ghv_casadi.core.model import compiled
    from ghv_casadi.vehicles.ghv import build

    res = {"machine": {"python": sys.version.split()[0], "casadi": ca.__version__, "cpus": os.cpu_count()}}
    res["bare_import_casadi_numpy_scipy_s"] = _startup("import casadi, numpy, scipy")
    res["import_and_build_s"] = _startup("import ghv_casadi; from ghv_casadi.vehicles.ghv import build; build('flat')")
    res["cli_model_command_s"] = _startup("from ghv_casadi.interface.cli import main; "
                                          "main(['model','--mach','5','--alt','65000'])")

    for eom in ("flat", "spherical", "point_mass"):
        t0 = time.perf_counter()
        m = build(eom)
        res[f"{eom}_build_s"] = time.perf_counter() - t0
        res[f"{eom}_instructions"] = int(m.f.n_instructions())
        if eom != "point_mass":
            x = m.state({"u": 4830, "w": 170, "q0": np.cos(0.0175), "q2": np.sin(0.0175), "altitude": 65000,
                         "weight": 250000, **({"latitude": 0.5} if eom == "spherical" else {})})
            u = m.control({"throttle": 0.5, "right_elevon": -0.1, "left_elevon": -0.1})
        else:
            x = m.state({"altitude": 65000, "velocity": 4840, "weight": 250000})
            u = m.control({"alpha": 0.035, "throttle": 0.5, "elevon": -0.1})
        p = m.default_params
        f, J = m.f, m.jacobians
        J(x, u, p)
        res[f"{eom}_f_call_us"] = 1e6 * _median_time(lambda: f(x, u, p), 7, 500)
        res[f"{eom}_jacobian_call_us"] = 1e6 * _median_time(lambda: J(x, u, p), 7, 200)
        n = 10000
        X, U, P = np.tile(x[:, None], (1, n)), np.tile(u[:, None], (1, n)), np.tile(p[:, None], (1, n))
        F = f.map(n)
        F(X, U, P)
        res[f"{eom}_map_10000_ms"] = 1e3 * _median_time(lambda: F(X, U, P), 5, 1)
        t0 = time.perf_counter()
        fast = compiled(m)
        res[f"{eom}_compile_s"] = time.perf_counter() - t0
        Fc = fast.f.map(n)
        Fc(X, U, P)
        res[f"{eom}_compiled_map_10000_ms"] = 1e3 * _median_time(lambda: Fc(X, U, P), 5, 1)
        res[f"{eom}_compiled_f_call_us"] = 1e6 * _median_time(lambda: fast.f(x, u, p), 7, 500)

    res["targets"] = TARGETS
    write_results(res, args.out, "model", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [("f call (VM) [us]", res["flat_f_call_us"], TARGETS["flat_f_call_us"]),
            ("f call (compiled) [us]", res["flat_compiled_f_call_us"], TARGETS["flat_f_call_us"]),
            ("Jacobian call [us]", res["flat_jacobian_call_us"], TARGETS["flat_jacobian_call_us"]),
            ("f map 10k (VM) [ms]", res["flat_map_10000_ms"], TARGETS["flat_map_10000_ms"]),
            ("f map 10k (compiled) [ms]", res["flat_compiled_map_10000_ms"], TARGETS["flat_map_10000_ms"]),
            ("import + build [s]", res["import_and_build_s"], TARGETS["import_and_build_s"])]
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    names = [r[0] for r in rows]
    ratio = [r[1] / r[2] for r in rows]
    colors = ["tab:green" if q <= 1 else "tab:red" for q in ratio]
    ax.barh(names, ratio, color=colors)
    ax.axvline(1.0, color="k", lw=1)
    for i, (_, v, t) in enumerate(rows):
        ax.text(ratio[i] + 0.02, i, f"{v:.3g} (target {t:g})", va="center", fontsize=8)
    ax.set_xlabel("measured / target (flat-Earth 6-DOF GHV; < 1 meets the target)")
    ax.set_xlim(0, max(2.0, max(ratio) * 1.35))
    ax.invert_yaxis()
    ax.set_title("ghv_casadi model speed", fontsize=10)
    fig.tight_layout()
    from ghv_casadi.interface.plots import save
    save(fig, path)


if __name__ == "__main__":
    main()
