"""Benchmark of the Dask scale-out of sweeps (issue 13, first part).

Usage: ``python bench/bench_scale.py [--out bench/results] [--points 10000]``.  Writes ``scale.json``
and ``scale.png``.  A Mach x altitude trim grid (Mach 4-12, 60,000-110,000 ft, mostly trimmable), in
chunks of 25 neighbouring points: serially in this process (``workers=1``: the same chunks), then on
a 2-worker ``LocalCluster`` (started by the run: its start-up is in the figure).  Target: >= 1.7x on
2 workers for 10,000 points.  The scheduling overhead a task: the 2-worker wall time minus the
serial time over 2, over the tasks (an upper bound: it includes the cluster start and the model build
on each worker).
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

TARGETS = {"speedup_2_workers": 1.7}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--points", type=int, default=10000)
    args = ap.parse_args()
    from ghv_casadi.scale.sweep import distributed_sweep
    n = int(round(np.sqrt(args.points)))
    machs = np.linspace(4.0, 12.0, n)
    alts = np.linspace(60000.0, 110000.0, n)
    res = {"targets": TARGETS, "points": n * n, "chunk_size": 25}
    for workers in (1, 2):
        t0 = time.perf_counter()
        _, rows, stats = distributed_sweep("ghv", {}, machs, alts, workers=workers, chunk_size=25, progress=True)
        wall = time.perf_counter() - t0
        res[f"workers{workers}_wall_s"] = wall
        res[f"workers{workers}_trims_per_s"] = n * n / wall
        res[f"workers{workers}_trimmed"] = sum(r["status"] == "trimmed" for r in rows)
        res["tasks"] = stats["chunks"]
    res["speedup_2_workers"] = res["workers1_wall_s"] / res["workers2_wall_s"]
    res["overhead_per_task_s"] = max(0.0, res["workers2_wall_s"] - res["workers1_wall_s"] / 2) / res["tasks"]
    write_results(res, args.out, "scale", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    ax.bar(["serial", "2 workers"], [res["workers1_trims_per_s"], res["workers2_trims_per_s"]])
    ax.set_ylabel("trims / s")
    ax.set_title(f"{res['points']:,}-point trim grid: {res['speedup_2_workers']:.2f}x on 2 workers", fontsize=10)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
