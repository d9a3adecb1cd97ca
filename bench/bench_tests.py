"""How long the test suite's inner loop takes (``pytest -m "not slow"``), so that the README's
claim for it is measured rather than remembered.

Runs the fast set ``--repeats`` times in a subprocess (the first run may compile models into the
cache; the figure is the best of the repeats, a warm cache), and with ``--all`` the whole suite
once.  Writes ``tests.json`` and ``tests.png``.

Usage: ``python bench/bench_tests.py [--out bench/results] [--repeats 2] [--all]``.
"""
import argparse
import re
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def _pytest(marker):
    args = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"] + (["-m", marker] if marker else [])
    t0 = time.perf_counter()
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    m = re.search(r"(\d+) passed", r.stdout)
    return wall, int(m.group(1)) if m else 0, r.returncode


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(figsize=(6, 2.8))
    bars = [("fast set, best", res["fast_best_s"])]
    bars += [(f"fast run {k + 1}", v) for k, v in enumerate(res["fast_runs_s"])]
    if "all_s" in res:
        bars.append(("whole suite", res["all_s"]))
    ax.barh([b[0] for b in bars], [b[1] for b in bars], color="tab:blue")
    ax.axvline(60.0, color="r", ls="--", lw=0.8, label="target: one minute")
    ax.set_xlabel("wall time [s]")
    ax.set_title(f"pytest -m 'not slow': {res['fast_tests']} tests", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "bench" / "results"))
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--all", action="store_true")
    args = ap.parse_args()
    runs, count = [], 0
    for _ in range(args.repeats):
        wall, count, code = _pytest("not slow")
        if code != 0:
            raise SystemExit(f"the fast set failed (exit {code})")
        runs.append(wall)
    res = {"fast_runs_s": runs, "fast_best_s": min(runs), "fast_tests": count}
    if args.all:
        res["all_s"], res["all_tests"], _ = _pytest(None)
    write_results(res, args.out, "tests", _plot)


if __name__ == "__main__":
    main()
