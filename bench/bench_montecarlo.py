"""Benchmark of the trajectory Monte Carlo on Dask (issue 13): ``ocp/reentry.toml`` under the
dispersions of ``scenarios/montecarlo_reentry.toml``.

Usage: ``python bench/bench_montecarlo.py [--out bench/results] [--samples 200] [--file NAME]
[--workers 1,2]``.  Writes ``montecarlo.json``, ``montecarlo.png`` and the samples,
``montecarlo_reentry.parquet`` (the figure of docs/scale.md is drawn from it:
``python tools/make_scale_figures.py``); another file (``--file montecarlo_ascent.toml``) writes
``<its name>.json``, ``.png`` and ``.parquet``.  ``--workers 2`` runs the 2-worker case only.

The nominal problem is solved once (with its mesh refinement; its time is reported apart), then
every sample is re-optimised on the nominal's final mesh from the nominal solution: serially in
this process, then on a 2-worker ``LocalCluster`` (started by the run: its start-up and each
worker's problem build are in the figure).  The two runs must agree bit for bit.  A sample starts
from the nominal's point; one that fails from there is solved again from its point and multipliers,
then by continuation (``montecarlo.continuation`` steps): the samples that continuation converted
are counted.  Per-sample cost: the solve time of each sample (median, mean, 95th percentile) and the
wall time over the samples.
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--file", default="montecarlo_reentry.toml")
    ap.add_argument("--workers", default="1,2", help="the worker counts to run, e.g. 1,2 or 2")
    args = ap.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    from ghv_casadi.interface import montecarlo_file
    from ghv_casadi.optimal_control.driver import run
    from ghv_casadi.scale.montecarlo import run_montecarlo, trajectory_row
    mc = montecarlo_file.load(args.file)
    mc.samples = args.samples
    t0 = time.perf_counter()
    nominal = run(mc.loader(mc.problem))
    res = {"file": args.file, "samples": mc.samples, "nominal_s": time.perf_counter() - t0,
           "nominal_iterations": nominal.total_iterations}
    runs = {}
    for workers in counts:
        t0 = time.perf_counter()
        rows, stats = run_montecarlo(mc, workers=workers, nominal_solution=nominal, progress=True)
        runs[workers] = rows
        res[f"workers{workers}_wall_s"] = time.perf_counter() - t0
        res[f"workers{workers}_s_per_sample"] = res[f"workers{workers}_wall_s"] / mc.samples
    if len(runs) == 2:
        res["speedup_2_workers"] = res["workers1_wall_s"] / res["workers2_wall_s"]
        strip = [{k: v for k, v in r.items() if k != "solve_s"} for r in runs[1]]
        res["bit_identical"] = strip == [{k: v for k, v in r.items() if k != "solve_s"} for r in runs[2]]
    rows = runs[counts[0]]
    ok = [r for r in rows if r["status"] == "converged"]
    solve = np.array([r["solve_s"] for r in rows if r["status"] != "invalid"])
    its = np.array([r["iterations"] for r in rows if r["status"] != "invalid"])
    key = next(k for k in rows[0] if k.startswith("objective_")) if ok else None
    res["objective"] = key
    res["nominal_objective"] = nominal_value = trajectory_row(nominal.solution)[key] if key else None
    dr = np.array([r[key] for r in ok])
    res.update(converged=len(ok), failed=sum(r["status"] == "failed" for r in rows),
               converged_by_continuation=sum(r.get("continuation_steps", 0) > 0 for r in ok),
               failed_statuses=sorted({r["solver_status"] for r in rows if r["status"] == "failed"}),
               invalid=sum(r["status"] == "invalid" for r in rows),
               sample_solve_s={"median": float(np.median(solve)), "mean": float(solve.mean()),
                               "p95": float(np.percentile(solve, 95)), "max": float(solve.max())},
               sample_iterations={"median": float(np.median(its)), "mean": float(its.mean()),
                                  "p95": float(np.percentile(its, 95)), "max": int(its.max())},
               objective_stats={"mean": float(dr.mean()), "std": float(dr.std(ddof=1)) if dr.size > 1 else 0.0,
                                "p05": float(np.percentile(dr, 5)), "p95": float(np.percentile(dr, 95)),
                                "nominal": nominal_value},
               max_interval_error_p95=float(np.percentile([r["max_interval_error"] for r in ok], 95)))
    res["_solve_s"] = solve.tolist()
    from ghv_casadi.scale.results import write_parquet
    write_parquet(rows, list(dict.fromkeys(k for r in rows for k in r)), Path(args.out) / f"{mc.name}.parquet",
                  mc.metadata())
    write_results(res, args.out, "montecarlo" if mc.name == "montecarlo_reentry" else mc.name, _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.4))
    counts = [w for w in (1, 2) if f"workers{w}_wall_s" in res]
    a.bar(["serial" if w == 1 else f"{w} workers" for w in counts], [res[f"workers{w}_wall_s"] for w in counts])
    a.set_ylabel("wall time [s]")
    speed = f": {res['speedup_2_workers']:.2f}x on 2 workers" if "speedup_2_workers" in res else ""
    a.set_title(f"{res['samples']} samples of {res['file']}{speed}", fontsize=10)
    b.hist(res["_solve_s"], bins=40)
    b.set_xlabel("solve time of a sample [s]")
    b.set_ylabel("samples")
    b.set_yscale("log")
    b.set_title(f"median {res['sample_solve_s']['median']:.2f} s, p95 {res['sample_solve_s']['p95']:.1f} s",
                fontsize=10)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
