"""How the GHV glide (ocp/reentry_untrimmed.toml) scales with the number of nodes, started cold
(the default guess on the fine mesh) and with grid sequencing (``run``'s default: a phase above
``driver.SEQUENCE_ABOVE_INTERVALS`` intervals first solved on a quarter of them).

Usage: ``python bench/bench_reentry.py [--out bench/results]``; writes ``reentry.json`` and ``reentry.png``.
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

SIZES = (25, 50, 100, 150)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    from ghv_casadi.core.data import ocp_dir
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run
    res = {}
    for n in SIZES:
        for label, seq in (("cold", False), ("sequenced", True)):
            problem = problem_file.load(ocp_dir() / "reentry_untrimmed.toml", {"intervals": n})
            t0 = time.perf_counter()
            r = run(problem, mesh_tolerance=0, grid_sequencing=seq)
            s = r.solution
            key = f"{label}_n{n}"
            res[f"{key}_nodes"] = s.nodes
            res[f"{key}_total_s"] = time.perf_counter() - t0
            res[f"{key}_iterations"] = r.total_iterations
            res[f"{key}_fine_iterations"] = r.solves[-1]["iterations"]
            res[f"{key}_s_per_fine_iteration"] = r.solves[-1]["solve_wall_s"] / max(1, r.solves[-1]["iterations"])
            res[f"{key}_downrange_deg"] = float(np.degrees(s.objective))
            print(key, f"{res[f'{key}_total_s']:.2f} s", [(x["stage"], x["intervals"], x["iterations"])
                                                          for x in r.solves], flush=True)
        res[f"speedup_n{n}"] = res[f"cold_n{n}_total_s"] / res[f"sequenced_n{n}_total_s"]
    write_results(res, args.out, "reentry", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.6))
    for label, marker in (("cold", "o-"), ("sequenced", "s-")):
        nodes = [res[f"{label}_n{n}_nodes"] for n in SIZES]
        a1.loglog(nodes, [res[f"{label}_n{n}_total_s"] for n in SIZES], marker, label=label)
        a2.loglog(nodes, [1e3 * res[f"{label}_n{n}_s_per_fine_iteration"] for n in SIZES], marker, label=label)
    a1.set_ylabel("build + solve [s]")
    a2.set_ylabel("fine mesh: per IPOPT iteration [ms]")
    from matplotlib.ticker import NullFormatter, ScalarFormatter
    for ax in (a1, a2):
        ax.set_xticks([res[f"cold_n{n}_nodes"] for n in SIZES])
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_major_formatter(ScalarFormatter())
        ax.set_xlabel("nodes (Hermite-Simpson)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle("GHV glide (reentry_untrimmed.toml): cold start vs grid sequencing", fontsize=10)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
