"""How the GHV glide (ocp/reentry_untrimmed.toml) scales with the number of nodes.

Usage: ``python bench/bench_reentry.py [--out bench/results]``; writes ``reentry.json`` and ``reentry.png``.
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import plot_cost_vs_nodes, write_results  # noqa: E402

SIZES = (25, 50, 100)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    from ghv_casadi.core.data import ocp_dir
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.nlp import CollocationNLP
    res = {}
    for n in SIZES:
        t0 = time.perf_counter()
        s = CollocationNLP(problem_file.load(ocp_dir() / "reentry_untrimmed.toml", {"intervals": n})).solve()
        res[f"n{n}_nodes"] = s.nodes
        res[f"n{n}_total_s"] = time.perf_counter() - t0
        res[f"n{n}_iterations"] = s.iterations
        res[f"n{n}_s_per_iteration"] = s.solve_wall_s / s.iterations
        res[f"n{n}_downrange_deg"] = float(np.degrees(s.objective))
    write_results(res, args.out, "reentry", _plot)


def _plot(res, path):
    plot_cost_vs_nodes(res, SIZES, path, "nodes (Hermite-Simpson)",
                       "GHV glide (reentry_untrimmed.toml): cost vs nodes")


if __name__ == "__main__":
    main()
