"""Benchmark of the aerodynamic database fit (issue 12).

Usage: ``python bench/bench_fit.py [--out bench/results]``.  Writes ``fit.json`` and ``fit.png``.
The database: every table of the three regimes of the K05 polynomials (66 tables, 36,288 points:
the NASA alpha and deflection breakpoints, 12 + the NASA Machs of each regime), fitted with the
published structure and with automatic selection (cross-validation, AICc) up to 7th order; and the
shipped NASA-breakpoint tables (the blended database). Medians of 3 runs.
Targets: automatic selection <= 30 s, the published structure <= 2 s.
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

TARGETS = {"cv_fit_s": 30.0, "published_fit_s": 2.0}


def _time(fn, n=3):
    walls = []
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    from ghv_casadi.core.data import models_dir
    from ghv_casadi.vehicles.ghv.aero_database import read_breakpoint_json, tables_from_polynomials
    from ghv_casadi.vehicles.ghv.aero_fitting import fit_tables

    t0 = time.perf_counter()
    tabs = tables_from_polynomials()
    res = {"targets": TARGETS, "tables": len(tabs.points), "points": len(tabs),
           "generate_tables_s": time.perf_counter() - t0}
    for select in ("published", "aic", "cv"):
        wall, (_, reps) = _time(lambda s=select: fit_tables(tabs, s))
        res[f"{select}_fit_s"] = wall
        res[f"{select}_max_rms"] = max(r.rms for r in reps)
        res[f"{select}_max_condition"] = max(r.condition for r in reps)
    nasa = read_breakpoint_json(models_dir() / "ghv" / "aero_tables_nasa_breakpoints.json")
    wall, (_, reps) = _time(lambda: fit_tables(nasa, "cv"))
    res["nasa_tables_cv_fit_s"] = wall
    res["nasa_tables_points"] = len(nasa)
    write_results(res, args.out, "fit", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(figsize=(6, 3.2))
    names = ["published", "aic", "cv", "nasa_tables_cv"]
    ax.bar(names, [res[f"{n}_fit_s"] for n in names])
    ax.axhline(TARGETS["cv_fit_s"], color="k", ls=":", lw=0.8, label="target, automatic (30 s)")
    ax.axhline(TARGETS["published_fit_s"], color="r", ls=":", lw=0.8, label="target, published (2 s)")
    ax.set_yscale("log")
    ax.set_ylabel("wall time [s]")
    ax.set_title(f"fitting the whole database ({res['tables']} tables, {res['points']:,} points)", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
