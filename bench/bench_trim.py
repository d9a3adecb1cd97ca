"""Benchmark of trim, linearization and sweeps against their targets.

Usage: ``python bench/bench_trim.py [--out bench/results]``.  Writes ``trim.json`` and ``trim.png``.
Process timings run the installed ``ghv`` command and a bare ``python -c "import casadi, numpy,
scipy"`` alternately, 15 times each (medians), after one warm-up run that fills the model cache.
"""
import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np
from _common import write_results  # noqa: E402

TARGETS = {"cli_trim_over_bare_import": 2.0, "trim_solve_warm_ms": 20.0, "linearize_ms": 5.0,
           "sweep_trims_per_s": 50.0, "ad_vs_fd_relative_difference": 1e-6}


def _run(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    from ghv_casadi.analysis import trim
    from ghv_casadi.analysis.linearize import linearize, linearize_fd
    from ghv_casadi.analysis.sweep import sweep
    from ghv_casadi.vehicles.ghv import build

    ghv = shutil.which("ghv") or str(Path(sys.executable).with_name("ghv"))
    cli = [ghv, "trim", "--mach", "5", "--alt", "65000"]
    bare = [sys.executable, "-c", "import casadi, numpy, scipy"]
    _run(cli)
    t_cli, t_bare = [], []
    for _ in range(15):
        t_cli.append(_run(cli))
        t_bare.append(_run(bare))
    res = {"cli_trim_s": statistics.median(t_cli), "bare_import_s": statistics.median(t_bare)}
    res["cli_trim_over_bare_import"] = res["cli_trim_s"] / res["bare_import_s"]

    model = build("flat")
    spec = trim.level(model, 5.0, 65000.0)
    t0 = time.perf_counter()
    problem = trim.TrimProblem(model, spec)
    res["trim_nlp_build_s"] = time.perf_counter() - t0
    first = problem.solve(spec)
    res["trim_solve_cold_ms"] = 1e3 * statistics.median([problem.solve(spec).solve_wall_s for _ in range(20)])
    res["trim_iterations_cold"] = first.iterations
    warm = [problem.solve(trim.level(model, 5.0 + 0.01 * k, 65000.0), warm=first) for k in range(1, 21)]
    res["trim_solve_warm_ms"] = 1e3 * statistics.median([w.solve_wall_s for w in warm])
    res["trim_iterations_warm"] = statistics.median([w.iterations for w in warm])

    lin = linearize(first)
    times = []
    for _ in range(50):
        t0 = time.perf_counter()
        lin = linearize(first)
        times.append(time.perf_counter() - t0)
    res["linearize_ms"] = 1e3 * statistics.median(times)
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        A, B, evals = linearize_fd(first)
        times.append(time.perf_counter() - t0)
    res["linearize_fd_ms"] = 1e3 * statistics.median(times)
    res["fd_function_evaluations"] = evals
    res["fd_over_ad_time"] = res["linearize_fd_ms"] / res["linearize_ms"]
    res["ad_vs_fd_relative_difference"] = float(max(np.linalg.norm(A - lin.A) / np.linalg.norm(lin.A),
                                                    np.linalg.norm(B - lin.B) / np.linalg.norm(lin.B)))

    machs = np.linspace(3.0, 13.0, 100)
    sw = sweep(model, machs, qbars_psf=np.linspace(1500.0, 2260.0, 10))
    res["sweep_points"] = len(sw.rows)
    res["sweep_trimmed"] = sw.trimmed
    res["sweep_wall_s"] = sw.wall_s
    res["sweep_trims_per_s"] = len(sw.rows) / sw.wall_s
    res["targets"] = TARGETS
    write_results(res, args.out, "trim", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [("ghv trim / bare import", res["cli_trim_over_bare_import"], TARGETS["cli_trim_over_bare_import"], False),
            ("trim solve, warm [ms]", res["trim_solve_warm_ms"], TARGETS["trim_solve_warm_ms"], False),
            ("linearization [ms]", res["linearize_ms"], TARGETS["linearize_ms"], False),
            ("sweep [trims/s]", res["sweep_trims_per_s"], TARGETS["sweep_trims_per_s"], True),
            ("|A_FD - A_AD| / |A_AD|", res["ad_vs_fd_relative_difference"],
             TARGETS["ad_vs_fd_relative_difference"], False)]
    ratio = [(t / v if higher else v / t) for _, v, t, higher in rows]
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    ax.barh([r[0] for r in rows], ratio, color=["tab:green" if q <= 1 else "tab:red" for q in ratio])
    ax.axvline(1.0, color="k", lw=1)
    for i, (_, v, t, higher) in enumerate(rows):
        ax.text(ratio[i] * 1.05 if ratio[i] > 0 else 0.01, i, f"{v:.3g} (target {'>=' if higher else '<='} {t:g})",
                va="center", fontsize=8)
    ax.set_xscale("log")
    ax.set_xlim(1e-4, 10)
    ax.invert_yaxis()
    ax.set_xlabel("relative to target (< 1 meets it; log scale)")
    ax.set_title(f"trim and linearization (FD is {res['fd_over_ad_time']:.0f}x slower than AD)", fontsize=10)
    fig.tight_layout()
    from ghv_casadi.interface.plots import save
    save(fig, path)


if __name__ == "__main__":
    main()
