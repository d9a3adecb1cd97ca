"""Benchmark of issue 25's item 2: receding-horizon guidance (NMPC on fatrop) against the TV-LQR
tracker, for accuracy and cost a step, on the point mass of the plan.

Usage: ``python bench/bench_nmpc.py [--out bench/results] [--problem ascent_guided.toml] [--stages 10]
[--stage-s 2] [--substeps 2] [--period-s 1]``.  Writes ``nmpc.json`` and ``.png``.

The plan is solved, then flown on its own point-mass model (RK4 at 0.1 s) by each guidance law, asked
every ``--period-s`` and held between (:func:`ghv_casadi.control.receding_horizon.track_point_mass`):
on the plan's own vehicle (``plan``: its parameters, with its design margins: ``ascent_guided.toml``'s
ramjet phase is planned for 15 % more supersonic drag than the data's), on the data's (``data``: the
vehicle the 6-DOF flights fly, without the margins) and on a dispersed one (``dispersed``: the data's
with ``DISPERSED``: supersonic drag x 1.10, air density x 0.97, a start 300 ft high and 20 ft/s
slow).  Both laws know only the plan's model.  The figures: the
largest altitude and Mach deviations from the plan, a step's cost (the NMPC's fatrop solve, its
iterations; the LQR's gain lookup and product), and the same NMPC solved by IPOPT (MUMPS).
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

#: the dispersed vehicle: factors on the data's parameters and the start's offsets (library units)
DISPERSED = {"params": {"CD_scale_supersonic": 1.10, "density_scale": 0.97},
             "start": {"altitude": 300.0, "velocity": -20.0}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--problem", default="ascent_guided.toml")
    ap.add_argument("--stages", type=int, default=10)
    ap.add_argument("--stage-s", type=float, default=2.0)
    ap.add_argument("--substeps", type=int, default=2)
    ap.add_argument("--period-s", type=float, default=1.0)
    ap.add_argument("--no-ipopt", action="store_true", help="skip the IPOPT solves of the same NMPC")
    args = ap.parse_args()
    import ghv_casadi as ghv
    from ghv_casadi.control.receding_horizon import LqrLaw, RecedingHorizon, track_point_mass
    from ghv_casadi.control.tracking import design_tracking
    from ghv_casadi.optimal_control.flight import ALPHA_COMMAND_MARGIN_RAD, _plan
    sol = ghv.run(ghv.load_problem(args.problem)).solution
    pm, t, x, u, y, free, _ = _plan(sol, 4)
    pp = np.asarray(sol.phases[0].phase.params, float)
    names = tuple(c for c in ("alpha", "bank", "throttle") if c in pm.controls and free[:, pm.controls.index(c)].any())
    a = pm.controls["alpha"]
    bounds = {"alpha": (a.lower + ALPHA_COMMAND_MARGIN_RAD, a.upper - ALPHA_COMMAND_MARGIN_RAD)}
    design = design_tracking(pm, t, x, u, pp, active=free[:, [pm.controls.index(c) for c in names]], controls=names)
    data = np.asarray(sol.phases[0].phase.flown_params, float)
    truth = data.copy()
    for k, v in DISPERSED["params"].items():
        truth[pm.params.index(k)] *= v
    x0 = x[:, 0].copy()
    for k, v in DISPERSED["start"].items():
        x0[pm.states.index(k)] += v
    res = {"problem": args.problem, "plan_s": float(t[-1] - t[0]), "controls": list(names), "stages": args.stages,
           "stage_s": args.stage_s, "substeps": args.substeps, "period_s": args.period_s, "dispersed": DISPERSED}
    laws = {"lqr": lambda: LqrLaw(design, pm, bounds)}
    for solver in ("fatrop",) + (() if args.no_ipopt else ("ipopt",)):
        laws[f"nmpc_{solver}"] = (lambda s=solver: RecedingHorizon(pm, pp, t, x, u, controls=names, bounds=bounds,
                                                                   stages=args.stages, stage_s=args.stage_s,
                                                                   substeps=args.substeps, solver=s))
    ih, im = pm.states.index("altitude"), pm.outputs.index("mach")
    global _TRACES
    _TRACES = {}
    for tag, law_of in laws.items():
        for case, par, start in (("plan", pp, None), ("data", data, None), ("dispersed", truth, x0)):
            t0 = time.perf_counter()
            law = law_of()
            build = time.perf_counter() - t0
            t0 = time.perf_counter()
            r = track_point_mass(pm, par, t, x, u, law, period_s=args.period_s, x0=start)
            wall = time.perf_counter() - t0
            dh = r["x"][ih] - np.interp(r["t_s"], t, x[ih])
            dm = r["y"][im] - np.interp(r["t_s"], t, y[im])
            steps = r["steps"][1:]                     # the first solve builds the solver
            key = f"{tag}_{case}"
            res.update({f"{key}_completed": bool(r["t_s"][-1] >= t[-1] - 0.2),
                        f"{key}_altitude_dev_ft": float(np.abs(dh).max()),
                        f"{key}_final_altitude_dev_ft": float(abs(dh[-1])),
                        f"{key}_mach_dev": float(np.abs(dm).max()), f"{key}_flight_wall_s": wall,
                        f"{key}_build_s": build + r["steps"][0].solve_s,
                        f"{key}_step_s_median": float(np.median([s.solve_s for s in steps])),
                        f"{key}_step_s_p95": float(np.percentile([s.solve_s for s in steps], 95)),
                        f"{key}_iterations_median": float(np.median([s.iterations for s in steps])),
                        f"{key}_not_converged": int(sum(not s.success for s in steps))})
            _TRACES[key] = (r["t_s"], dh)
    write_results(res, args.out, "nmpc", _plot)


_TRACES = None


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, axes = plt.subplots(1, 3, figsize=(16, 4), sharey=False)
    for ax, case in zip(axes, ("plan", "data", "dispersed")):
        for key, (t, dh) in _TRACES.items():
            if key.endswith(case):
                law = key[:-len(case) - 1]
                ax.plot(t, dh, ls="--" if "ipopt" in law else "-",      # IPOPT's optimum is fatrop's: dashed over it
                        label=f"{law}: {res[f'{key}_step_s_median'] * 1e3:.3g} ms a step")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("altitude - plan [ft]")
        ax.set_title(f"{res['problem']}, the {case}'s vehicle" if case != "dispersed" else
                     f"{res['problem']}, a dispersed vehicle")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(f"NMPC ({res['stages']} x {res['stage_s']:g} s, fatrop) against the TV-LQR, guidance every "
                 f"{res['period_s']:g} s, on the point mass")
    save(fig, path)


if __name__ == "__main__":
    main()
