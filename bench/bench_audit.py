"""What the admissibility audit costs, against the solve it audits (target: <= 5 % of the solve).

For each problem the whole run (``optimal_control.driver.run``: continuation, solve, mesh
refinement) is timed once, then the audit of its solution (``Solution.audit()``: the samples at the
nodes and 10 an interval between them, the model's outputs there, every check) five times; the
figure is the median audit over the run.  Also one simulation (``ghv simulate``'s audit of the
NDI-held reentry, 6-DOF).

Usage: ``python bench/bench_audit.py [--out bench/results] [--problems a.toml,b.toml]``; writes
``audit.json`` and ``audit.png``.
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

PROBLEMS = ("shuttle_reentry_heating.toml", "reentry.toml", "ascent_full.toml", "reentry_full.toml")


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    names = [k[:-len("_audit_share_pct")] for k in res if k.endswith("_audit_share_pct")]
    fig, ax = plt.subplots(figsize=(6.4, 3.2))
    ax.barh(names, [res[f"{n}_audit_share_pct"] for n in names], color="tab:blue")
    ax.axvline(5.0, color="k", ls="--", lw=0.8, label="target 5 %")
    ax.set_xlabel("audit time / run time [%]")
    ax.set_title("cost of the admissibility audit", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    save(fig, path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    args = ap.parse_args()
    from ghv_casadi.interface import problem_file, scenario_file
    from ghv_casadi.optimal_control.driver import run
    res = {}
    for name in args.problems.split(","):
        r = run(problem_file.load_problem(name))
        times, audit = [], None
        for _ in range(5):
            t0 = time.perf_counter()
            audit = r.solution.audit()
            times.append(time.perf_counter() - t0)
        key = name.removesuffix(".toml")
        res[f"{key}_run_s"] = r.wall_s
        res[f"{key}_audit_s"] = statistics.median(times)
        res[f"{key}_audit_samples"] = audit.samples
        res[f"{key}_audit_checks"] = len(audit.checks)
        res[f"{key}_audit_passed"] = int(audit.passed)
        res[f"{key}_audit_share_pct"] = 100.0 * res[f"{key}_audit_s"] / r.wall_s
    from ghv_casadi.analysis.audit import simulation_audit
    sc = scenario_file.load(scenario_file.resolve("reentry_pitch_hold_ndi.toml"))
    t0 = time.perf_counter()
    sim = sc.run()
    res["simulation_ndi_run_s"] = time.perf_counter() - t0
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        simulation_audit(sim, sc.name)
        times.append(time.perf_counter() - t0)
    res["simulation_ndi_audit_s"] = statistics.median(times)
    res["simulation_ndi_audit_share_pct"] = 100.0 * res["simulation_ndi_audit_s"] / res["simulation_ndi_run_s"]
    write_results(res, args.out, "audit", _plot)


if __name__ == "__main__":
    main()
