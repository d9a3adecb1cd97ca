"""Wall time and IPOPT's cost an iteration of the trajectory problems, for one or more source trees,
in one run (issue 23).

Usage::

    python bench/bench_speed.py --tree /old/checkout --label before --tree . --label after [--repeat 3]

Every problem is solved by ``run`` (what ``ghv optimize`` does: grid sequencing, continuation, mesh
refinement) in a fresh process with ``PYTHONPATH`` set to the tree, the trees alternately, after one
warm-up run of each (it fills the compile cache; the warm-up of a tree that starts background
builds waits for them, so every timed run sees the build a user's next run would).  Figures are
medians: the process's ``run`` wall time, the iterations over all its solves and the solve time an
iteration (IPOPT's wall time over its iterations).  Writes ``speed.json`` and ``speed.png``.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

PROBLEMS = ["shuttle_reentry.toml", "reentry.toml", "reentry_untrimmed.toml", "reentry_full.toml", "ascent_full.toml"]

CHILD = """
import json, sys, time
from ghv_casadi.interface import problem_file
from ghv_casadi.optimal_control.driver import run
prob = problem_file.load(problem_file.resolve(sys.argv[1]))
t0 = time.perf_counter()
r = run(prob)
wall = time.perf_counter() - t0
solve = sum(s["solve_wall_s"] for s in r.solves)
print(json.dumps({"wall_s": wall, "iterations": r.total_iterations, "solve_s": solve,
                  "objective": r.solution.objective}))
"""


def _once(tree, problem, cache):
    env = {**os.environ, "PYTHONPATH": str(Path(tree).resolve()), "GHV_CASADI_CACHE": cache}
    with tempfile.TemporaryDirectory() as cwd:            # not the checkout: its package would shadow the tree
        out = subprocess.run([sys.executable, "-c", CHILD, problem], capture_output=True, text=True, env=env,
                             cwd=cwd, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def _wait_for_builds(cache, limit_s=600):
    t0 = time.time()
    while list(Path(cache).glob("*.building")) and time.time() - t0 < limit_s:
        time.sleep(1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", action="append", help="a source tree (repeat for several)")
    ap.add_argument("--label", action="append")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    trees = args.tree or [str(Path(__file__).resolve().parent.parent)]
    labels = args.label or [f"tree{i}" for i in range(len(trees))]
    problems = args.problems.split(",")
    res = {"labels": labels, "problems": {}}
    with tempfile.TemporaryDirectory() as root:
        caches = {label: os.path.join(root, label) for label in labels}
        for problem in problems:
            runs = {label: [] for label in labels}
            for tree, label in zip(trees, labels):
                _once(tree, problem, caches[label])                      # warm-up: fills the cache
                _wait_for_builds(caches[label])
            for _ in range(args.repeat):
                for tree, label in zip(trees, labels):
                    runs[label].append(_once(tree, problem, caches[label]))
            row = {}
            for label in labels:
                rs = runs[label]
                row[label] = {"wall_s": statistics.median(r["wall_s"] for r in rs),
                              "iterations": statistics.median(r["iterations"] for r in rs),
                              "ms_per_iteration": statistics.median(1e3 * r["solve_s"] / r["iterations"] for r in rs),
                              "objective": rs[-1]["objective"]}
            if len(labels) == 2:
                a, b = (row[label] for label in labels)
                row["wall_ratio"] = a["wall_s"] / b["wall_s"]
                row["per_iteration_ratio"] = a["ms_per_iteration"] / b["ms_per_iteration"]
            res["problems"][problem] = row
            print(problem, json.dumps(row), flush=True)

    def plot(res, path):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np

        from ghv_casadi.interface.plots import save
        fig, ax = plt.subplots(figsize=(7, 3.6))
        x = np.arange(len(problems))
        width = 0.8 / len(labels)
        for i, label in enumerate(labels):
            ax.bar(x + i * width, [res["problems"][p][label]["ms_per_iteration"] for p in problems], width, label=label)
        ax.set_xticks(x + 0.4 - width / 2, [p.replace(".toml", "") for p in problems], rotation=15, fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel("IPOPT solve time an iteration [ms]")
        ax.set_title("trajectory problems: cost an iteration (median, warm cache)", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        save(fig, path)

    write_results(res, args.out, "speed", plot)


if __name__ == "__main__":
    main()
