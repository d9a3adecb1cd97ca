"""Client memory of a large Dask trim grid (issue 13): a 100,000-point Mach x altitude grid on a
2-worker LocalCluster, written to Parquet with its parts, as ``ghv sweep ... -o grid.parquet`` runs it.

Usage: ``python bench/bench_scale_memory.py [--out bench/results] [--points 100000]``.  Writes
``scale_memory.json`` and ``scale_memory.png``.  The run is a child process, so its peak resident
set (``VmHWM`` of ``/proc/self/status``, Linux) is the client's alone: the workers are processes of
their own.  Target: <= 2 GB.
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

TARGETS = {"client_peak_rss_mb": 2048}

CHILD = r"""
import json, sys, time
import numpy as np
from ghv_casadi.scale.sweep import distributed_sweep

def hwm_mb():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024

if __name__ == "__main__":
    n, out = int(sys.argv[1]), sys.argv[2]
    before = hwm_mb()
    t0 = time.perf_counter()
    _, rows, stats = distributed_sweep("ghv", {}, np.linspace(4.0, 12.0, n), np.linspace(60000.0, 110000.0, n),
                                       workers=2, chunk_size=25, out=out, progress=True)
    print(json.dumps({"points": len(rows), "trimmed": sum(r["status"] == "trimmed" for r in rows),
                      "wall_s": time.perf_counter() - t0, "tasks": stats["chunks"],
                      "client_rss_before_run_mb": before, "client_peak_rss_mb": hwm_mb()}))
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--points", type=int, default=100000)
    args = ap.parse_args()
    n = int(round(args.points ** 0.5))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "grid.parquet"
        proc = subprocess.run([sys.executable, "-c", CHILD, str(n), str(out)], stdout=subprocess.PIPE, check=True)
        res = json.loads(proc.stdout.decode().strip().splitlines()[-1])
        res["parquet_mb"] = out.stat().st_size / 2 ** 20
    res["targets"] = TARGETS
    res["trims_per_s"] = res["points"] / res["wall_s"]
    write_results(res, args.out, "scale_memory", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    ax.bar(["before the run", "peak"], [res["client_rss_before_run_mb"], res["client_peak_rss_mb"]])
    ax.axhline(TARGETS["client_peak_rss_mb"], color="k", ls=":", lw=1, label="target 2 GB")
    ax.set_ylabel("client resident memory [MB]")
    ax.set_title(f"{res['points']:,}-point grid on 2 workers ({res['wall_s']:.0f} s)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
