"""Benchmark of the 6-DOF simulation (issue 11): closed-loop flight, RK4 and CVODES.

Usage: ``python bench/bench_simulation.py [--out bench/results]``.  Writes ``simulation.json`` and
``simulation.png``.  The case: ``scenarios/reentry_pitch_hold_ndi.toml`` (GHV at 60 km and Mach 10,
alpha hold by dynamic inversion, lateral SAS, the F-16-class actuators: 18 simulation states), and
the PID variant.  Targets: 100 s at 100 Hz output with RK4 at 10 ms <= 0.3 s; with CVODES at rtol 1e-8 <= 2 s.

For each run: the construction (closed-loop graph, controller design at the start, the RK4 step's
native compilation into a fresh cache folder: cold = compiled, warm = the same again, loaded from that
cache) and the run
itself (integration and the outputs at every sample), medians of 3 runs of one Simulator.
"""
import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

TARGETS = {"rk4_100s_run_s": 0.3, "cvodes_100s_run_s": 2.0}


def _runs(sim, duration, n=3):
    walls = []
    for _ in range(n):
        r = sim.run(duration)
        walls.append(r.info["wall_s"])
    return statistics.median(walls), r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    from ghv_casadi.analysis.simulate import Simulator
    from ghv_casadi.interface import scenario_file

    res = {"targets": TARGETS}
    cold_cache = tempfile.mkdtemp(prefix="ghv_bench_cache_")
    for label, name in (("ndi", "reentry_pitch_hold_ndi.toml"), ("pid", "reentry_pitch_hold_pid.toml")):
        sc = scenario_file.load(name)
        base = {"inputs": sc.inputs, "controllers": sc.controllers, "actuators": None, "validity": True}
        old = os.environ.get("GHV_CASADI_CACHE")
        os.environ["GHV_CASADI_CACHE"] = os.path.join(cold_cache, label)
        for cache in ("cold", "warm"):
            t0 = time.perf_counter()
            sim = Simulator(sc.model, sc.x0, sc.u0, sc.params, method="rk4", dt_s=0.01, compile=True, **base)
            sim._maybe_compile(10000)
            res[f"{label}_rk4_construct_{cache}_s"] = time.perf_counter() - t0
            res[f"{label}_rk4_compile_{cache}_s"] = sim.compile_s
        if old is None:
            os.environ.pop("GHV_CASADI_CACHE", None)
        else:
            os.environ["GHV_CASADI_CACHE"] = old
        for duration in (10.0, 30.0, 100.0):
            wall, r = _runs(sim, duration)
            res[f"{label}_rk4_{duration:.0f}s_run_s"] = wall
            res[f"{label}_rk4_{duration:.0f}s_us_per_step"] = 1e6 * wall / r.info["steps"]
        assert r.status == "completed", r.stop_reason
        vm = Simulator(sc.model, sc.x0, sc.u0, sc.params, method="rk4", dt_s=0.01, compile=False, **base)
        res[f"{label}_rk4_vm_100s_run_s"], _ = _runs(vm, 100.0, 1)
        for lmm in ("bdf", "adams"):
            t0 = time.perf_counter()
            cv = Simulator(sc.model, sc.x0, sc.u0, sc.params, method="cvodes", output_dt_s=0.01, rtol=1e-8,
                           atol=1e-8, lmm=lmm, **base)
            res[f"{label}_cvodes_{lmm}_construct_s"] = time.perf_counter() - t0
            wall, r = _runs(cv, 100.0, 2)
            res[f"{label}_cvodes_{lmm}_100s_run_s"] = wall
            res[f"{label}_cvodes_{lmm}_100s_steps"] = r.info["steps"]
            assert r.status == "completed", r.stop_reason
        res["states"] = len(sim.z0)
    res["rk4_100s_run_s"] = res["ndi_rk4_100s_run_s"]
    res["cvodes_100s_run_s"] = min(res["ndi_cvodes_bdf_100s_run_s"], res["ndi_cvodes_adams_100s_run_s"])
    write_results(res, args.out, "simulation", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for label in ("ndi", "pid"):
        d = [10, 30, 100]
        axes[0].plot(d, [res[f"{label}_rk4_{x}s_run_s"] for x in d], "o-", label=f"{label}: RK4 10 ms, compiled")
        axes[1].plot(d, [res[f"{label}_rk4_{x}s_us_per_step"] for x in d], "o-", label=label)
    axes[0].axhline(TARGETS["rk4_100s_run_s"], color="k", ls=":", lw=0.8, label="target (100 s)")
    axes[0].set_xlabel("simulated time [s]")
    axes[0].set_ylabel("run wall time [s]")
    axes[1].set_xlabel("simulated time [s]")
    axes[1].set_ylabel("cost per RK4 step [us]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("GHV 6-DOF closed loop (23 states): run time vs duration", fontsize=10)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
