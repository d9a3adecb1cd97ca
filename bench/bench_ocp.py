"""Benchmark of the trajectory optimiser: the shuttle reentry against a plain Opti script.

Usage: ``python bench/bench_ocp.py [--out bench/results] [--repeat 5]``.  Writes ``ocp.json`` and
``ocp.png``.  The Opti baseline (bench/opti_shuttle_baseline.py) and ghv_casadi's Hermite-Simpson
transcription of the same problem (100 intervals) run alternately, ``repeat`` times each; the
figures are medians.  "total" includes transcribing and building the NLP (as the Opti time does).  Three forms of ours:
the default (exact derivatives assembled from per-point blocks), plain MX, and fully expanded SX.
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import opti_shuttle_baseline  # noqa: E402
from _common import write_results  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from ghv_casadi.core.data import ocp_dir
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.nlp import CollocationNLP

    path = ocp_dir() / "shuttle_reentry.toml"
    opti, ours_ex, ours_mx, ours_sx = [], [], [], []
    for _ in range(args.repeat):
        theta_o, tf_o, wall = opti_shuttle_baseline.solve(100)
        opti.append(wall)
        for store, sym in ((ours_ex, "exact"), (ours_mx, "MX"), (ours_sx, "SX")):
            t0 = time.perf_counter()
            s = CollocationNLP(problem_file.load(path), sym).solve()
            store.append((time.perf_counter() - t0, s.solve_wall_s, s.build_wall_s, s))
    res = {"opti_hs100_s": statistics.median(opti), "opti_theta_deg": theta_o, "opti_tf_s": tf_o}
    for label, store in (("exact", ours_ex), ("mx", ours_mx), ("sx", ours_sx)):
        res[f"ours_{label}_total_s"] = statistics.median([r[0] for r in store])
        res[f"ours_{label}_ipopt_solve_s"] = statistics.median([r[1] for r in store])
        res[f"ours_{label}_nlp_build_s"] = statistics.median([r[2] for r in store])
        res[f"ours_{label}_over_opti_total"] = res[f"ours_{label}_total_s"] / res["opti_hs100_s"]
        res[f"ours_{label}_over_opti_solve"] = res[f"ours_{label}_ipopt_solve_s"] / res["opti_hs100_s"]
    s = ours_ex[-1][3]
    res["ours_theta_deg"] = float(np.degrees(s.objective))
    res["ours_tf_s"] = s.final_time_s
    res["ours_iterations"] = s.iterations
    for tr, n in (("trapezoidal", 100), ("radau", 30)):
        t0 = time.perf_counter()
        st = CollocationNLP(problem_file.load(path, {"transcription": tr, "intervals": n})).solve()
        res[f"{tr}_{n}_theta_deg"] = float(np.degrees(st.objective))
        res[f"{tr}_{n}_tf_s"] = st.final_time_s
        res[f"{tr}_{n}_total_s"] = time.perf_counter() - t0
    res["targets"] = {"ours_over_opti": 1 / 3, "theta_deg": 34.1412, "tf_s": 2008.59}
    write_results(res, args.out, "ocp", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    rows = [("Opti script (build + solve)", res["opti_hs100_s"]),
            ("ghv_casadi (default): build + solve", res["ours_exact_total_s"]),
            ("ghv_casadi (default): IPOPT solve", res["ours_exact_ipopt_solve_s"]),
            ("ghv_casadi MX: build + solve", res["ours_mx_total_s"]),
            ("ghv_casadi MX: IPOPT solve", res["ours_mx_ipopt_solve_s"]),
            ("ghv_casadi SX: build + solve", res["ours_sx_total_s"]),
            ("ghv_casadi SX: IPOPT solve", res["ours_sx_ipopt_solve_s"])]
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    ax.barh([r[0] for r in rows], [r[1] for r in rows],
            color=["0.5", "tab:red", "salmon", "tab:blue", "tab:cyan", "tab:green", "tab:olive"])
    ax.axvline(res["opti_hs100_s"] / 3, color="r", ls="--", lw=1, label="target: 1/3 of Opti")
    for i, (_, v) in enumerate(rows):
        ax.text(v * 1.02, i, f"{v:.3f} s", va="center", fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("wall time [s] (shuttle reentry, Hermite-Simpson, 100 intervals)")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
