"""The mission problems on both engines: wall time, solves, IPOPT iterations, time per iteration, nodes,
and the figure each reports, with the per-point derivative functions compiled natively (the default,
cold: each run starts with an empty cache, so the compile time is in the figure) and in CasADi's VM.

The whole ascent (and the runway problems) also run a second time on the cache the first run filled (``..._warm``: the
compiled derivative functions are loaded, not compiled), which is what a user sees from the second
run on.  The full reentries' model is small enough to stay in the VM (no compile), so they run once.

Usage: ``python bench/bench_mission.py [--out bench/results] [--quick] [--only TEXT]``; writes
``mission.json``.  ``--quick`` leaves out the slow VM runs of the TM deck; ``--only`` runs the cases
whose key contains TEXT and keeps the other figures of an existing ``mission.json``.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

CASES = [("ascent.toml", "keshmiri"), ("ascent.toml", "tm102610"), ("ascent_full.toml", None),
         ("ascent_max_mach.toml", "keshmiri"), ("ascent_max_mach.toml", None), ("reentry_full.toml", None),
         ("reentry_full_crossrange.toml", None), ("takeoff.toml", None), ("landing.toml", None),
         ("ascent_runway.toml", None), ("orbit.toml", None), ("mission.toml", None)]
#: cases whose derivative functions stay in the VM anyway (below derivatives.COMPILE_ABOVE_INSTRUCTIONS)
VM_ONLY = {"reentry_full.toml", "reentry_full_crossrange.toml"}
#: cases run a second time on the cache the first filled (what a user sees from the second run on)
WARM_TOO = {"ascent_full.toml", "ascent_runway.toml", "takeoff.toml", "landing.toml", "orbit.toml", "mission.toml"}


def _one(name, engine, compiled, cache):
    """Run one problem in a fresh process with the cache folder ``cache``: its summary and the wall time."""
    env = {**os.environ, "GHV_CASADI_CACHE": cache}
    if not compiled:
        env["GHV_CASADI_NO_COMPILE"] = "1"
    exe = Path(sys.executable).with_name("ghv")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]
    cmd += ["optimize", name, "--json", "--quiet"] + (["--propulsion", engine] if engine else [])
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    out = json.loads(r.stdout)
    run = out.get("run", {})
    iters = run.get("total_iterations", out.get("iterations"))
    solve_s = run.get("total_solve_s", float("nan"))
    return {"status": out["status"], "wall_s": wall, "solves": len(run.get("solves", [])), "iterations": iters,
            "solve_s": solve_s, "s_per_iteration": solve_s / iters if iters else float("nan"),
            "nodes": out.get("nodes"), "fuel_used_lbf": out.get("fuel_used_lbf"),
            "final_time_s": out.get("final_time_s"), "final_mach": (out.get("phases") or [{}])[-1].get("mach_end"),
            "objective": out.get("objective"), "objective_unit": out.get("objective_unit"),
            "max_interval_error": run.get("max_interval_error")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", default="")
    args = ap.parse_args()
    old = Path(args.out) / "mission.json"
    res = json.loads(old.read_text()) if args.only and old.exists() else {}
    for name, engine in CASES:
        for compiled in (True, False):
            if not compiled and (name in VM_ONLY or (args.quick and engine != "keshmiri")):
                continue
            key = f"{name.removesuffix('.toml')}_{engine or 'file'}_{'native' if compiled else 'vm'}"
            if name in VM_ONLY:
                key = f"{name.removesuffix('.toml')}_{engine or 'file'}"
            if args.only not in key:
                continue
            cache = tempfile.mkdtemp(prefix="ghv_bench_")          # empty: a cold run
            res[key] = _one(name, engine, compiled, cache)
            print(key, res[key], flush=True)
            if name in WARM_TOO and compiled:                    # again, on the cache the first filled
                res[key + "_warm"] = _one(name, engine, compiled, cache)
                print(key + "_warm", res[key + "_warm"], flush=True)
    write_results(res, args.out, "mission", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = list(res)
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.barh(range(len(keys)), [res[k]["wall_s"] for k in keys],
            color=["tab:gray" if k.endswith("vm") else "tab:blue" for k in keys])
    ax.set_yticks(range(len(keys)), keys, fontsize=7)
    ax.axvline(60.0, color="r", ls="--", lw=1)
    ax.set_xlabel("wall time from the CLI, cold caches except '_warm' [s] (red: the 60-s target)")
    ax.set_title("mission problems: native (blue) vs VM (grey) derivative functions", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
