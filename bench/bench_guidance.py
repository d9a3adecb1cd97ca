"""Benchmark of the path-tracking guidance (issue 25, item 1): a plan flown in 6-DOF with and without it.

Usage: ``python bench/bench_guidance.py [--out bench/results] [--plans ascent_flyable.toml,...]``.  Writes
``guidance.json`` and ``guidance.png``.  For each plan (solved first, its time left out): the flight
with the alpha hold alone and with the time-varying LQR guidance (``fly_solution(..., guidance='tvlqr')``)
on the plan's time and paced by energy (``schedule='energy'``),
each: its status, the largest deviations from the plan (altitude, Mach, dynamic pressure), the surface
saturation, and the wall time of the run itself (the integration and the outputs, RK4 at 10 ms,
compiled) beside the construction (graph, designs, compile).  Issue 25's numbers: altitude within
1,000 ft and Mach within 0.1 of the plan; a 350-s flown ascent in <= 2 s.
"""
import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--plans", default="ascent_flyable.toml,ascent_guided.toml,ascent_full_guided.toml,"
                                       "reentry_full.toml,reentry_guided.toml")
    args = ap.parse_args()
    import ghv_casadi as ghv
    from ghv_casadi.optimal_control.flight import fly_solution
    res = {}
    for name in args.plans.split(","):
        sol = ghv.run(ghv.load_problem(name)).solution
        m6 = ghv.flight_model_for(sol.phases[0].model)
        key = name.removesuffix(".toml")
        for guidance, schedule, label in ((None, "time", "alpha_hold"), ("tvlqr", "time", "tvlqr"),
                                          ("tvlqr", "energy", "tvlqr_energy")):
            t0 = time.perf_counter()
            chk = fly_solution(sol, m6, guidance=guidance, schedule=schedule)
            total = time.perf_counter() - t0
            s = chk.summary()
            tag = f"{key}_{label}"
            res[tag + "_flown_s"] = s["flown_s"]
            res[tag + "_plan_s"] = s["plan_s"]
            res[tag + "_completed"] = s["status"] == "completed"
            res[tag + "_altitude_dev_ft"] = s["max_deviation"]["altitude_ft"]
            res[tag + "_mach_dev"] = s["max_deviation"]["mach"]
            res[tag + "_qbar_dev_psf"] = s["max_deviation"]["dynamic_pressure_psf"]
            res[tag + "_saturated_s"] = chk.saturated_time_s
            res[tag + "_run_s"] = s["wall_s"]
            res[tag + "_build_s"] = s["build_s"]
            res[tag + "_total_s"] = total
            if chk.tracker is not None:
                res[tag + "_max_real_eigenvalue_1_s"] = chk.tracker.design.max_real_eigenvalue
    write_results(res, args.out, "guidance", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    plans = sorted({k.split("_alpha_hold")[0] for k in res if "_alpha_hold_" in k})
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2))
    for ax, (what, unit) in zip(axes, (("altitude_dev_ft", "ft"), ("mach_dev", "-"), ("run_s", "s"))):
        for dx, g, colour, label in ((-0.27, "alpha_hold", "0.6", "alpha hold only"),
                                     (0.0, "tvlqr", "tab:blue", "TV-LQR guidance"),
                                     (0.27, "tvlqr_energy", "tab:green", "TV-LQR, paced by energy")):
            ax.bar([i + dx for i in range(len(plans))], [res.get(f"{p}_{g}_{what}", float("nan")) for p in plans],
                   width=0.25, color=colour, label=label)
        ax.set_xticks(range(len(plans)), plans, fontsize=8)
        ax.set_title(f"{what} [{unit}]", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8)
    fig.suptitle("plans flown in 6-DOF: the largest deviation from the plan, and the run's wall time", fontsize=10)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
