"""Benchmark of a plan flown in 6-DOF under dispersions (issue 25, item 4): the fraction of flights
that complete inside the corridor with the alpha hold alone, the TV-LQR guidance on the plan's time,
and the guidance paced by energy with its altitude loop on the air density; which dispersion drives
the failures; the cost a sample; and (``--full``) the whole study of the Monte Carlo file on Dask.

Usage: ``python bench/bench_flown_montecarlo.py [--file montecarlo_flown_ascent.toml] [--out bench/results]
[--samples 20] [--full] [--workers 2]``.
Writes ``flown_montecarlo.json`` and ``.png`` (``flown_montecarlo_<file's name>`` for another file: the
spread of the flights the file's [flight] table flies around the plan over the corridor).  The
dispersions: the file's (``scenarios/montecarlo_flown_ascent.toml``: aerodynamics, density, weight, a
steady wind, errors of the start), the first ``--samples`` of its draws, serially.  A fourth variant,
the guidance on the plan's time with its altitude loop on the density, is what
``montecarlo_flown_ascent_full.toml`` (the runway ascent) flies.
"""
import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

VARIANTS = {"alpha_hold": {"guidance": None}, "tvlqr_time": {"guidance": "tvlqr"},
            "tvlqr_paced": {"guidance": "tvlqr", "schedule": "energy", "altitude": "density"},
            "tvlqr_time_density": {"guidance": "tvlqr", "schedule": "time", "altitude": "density"}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--file", default="montecarlo_flown_ascent.toml", help="a Monte Carlo file with a [flight] table")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--full", action="store_true", help="also run the whole file's study on Dask")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    import ghv_casadi as ghv
    from ghv_casadi.interface import flight_file, montecarlo_file
    from ghv_casadi.optimal_control.flight import PlanFlight
    from ghv_casadi.scale.flown import fly_dispersed
    mc = montecarlo_file.load(args.file)
    flown = {k: mc.flight[k] for k in ("schedule", "altitude")}
    flown["guidance"] = None if mc.flight["guidance"] == "none" else mc.flight["guidance"]
    sol = ghv.run(ghv.load_problem(mc.problem)).solution
    m6 = ghv.flight_model_for(sol.phases[0].model)
    res = {"file": mc.name, "flight": flown, "samples": args.samples, "seed": mc.seed,
           "dispersions": sorted(mc.dispersions)}
    global _TRACES, _PLAN, _CORRIDOR, _TITLE
    _TITLE = f"{Path(mc.problem).name} flown by {args.samples} dispersed vehicles ({flown['schedule']} schedule)"
    for tag, kw in VARIANTS.items():
        t0 = time.perf_counter()
        PlanFlight(sol, m6, **kw)                       # the build (and compile, cached) once
        res[f"{tag}_build_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        unset = {k: v for k, v in flight_file.defaults().items() if k in ("schedule", "altitude")}
        shipped = {**unset, **kw} == flown                   # the variant the file's [flight] flies
        out = fly_dispersed(sol, m6, mc.dispersions, args.samples, mc.seed, traces=shipped, **kw)
        res[f"{tag}_s_per_sample"] = (time.perf_counter() - t0) / args.samples
        res[f"{tag}_fraction_completed"] = out.fraction_completed
        res[f"{tag}_fraction_succeeded"] = out.fraction_succeeded
        res[f"{tag}_altitude_dev_ft"] = [r.get("max_altitude_deviation_ft") for r in out.rows]
        res[f"{tag}_succeeded"] = [bool(r.get("succeeded")) for r in out.rows]
        res[f"{tag}_drivers"] = out.drivers
        if shipped:                                     # the file's own flight: its spread plotted
            _TRACES = out
            _PLAN = ghv.fly_solution(sol, m6, **kw)
            _CORRIDOR = sol.problem.corridor_psf
            s = _PLAN.summary()
            res["nominal_altitude_dev_ft"] = s["max_deviation"]["altitude_ft"]
            res["nominal_mach_dev"] = s["max_deviation"]["mach"]
            res["nominal_corridor_held"] = bool(s["corridor"]["inside"])
    if args.full:
        from ghv_casadi.scale.montecarlo import run_montecarlo
        t0 = time.perf_counter()
        rows, stats = run_montecarlo(mc, workers=args.workers, progress=False)
        res.update(full_samples=mc.samples, full_workers=args.workers, full_wall_s=time.perf_counter() - t0,
                   full_fraction_completed=stats["fraction_completed"],
                   full_fraction_succeeded=stats["fraction_succeeded"], full_drivers=stats["drivers"],
                   full_stop_reasons=_reasons(rows))
    name = "flown_montecarlo" if mc.name == "montecarlo_flown_ascent" else f"flown_montecarlo_{mc.name}"
    write_results(res, args.out, name, _plot)


def _reasons(rows):
    out = {}
    for r in rows:
        if r.get("status") == "stopped":
            key = r["stop_reason"].split(" at t =")[0]
            out[key] = out.get(key, 0) + 1
    return out


_TRACES = _PLAN = _CORRIDOR = _TITLE = None


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")

    from ghv_casadi.interface.plots import flown_spread, save
    fig = flown_spread(_TRACES, _PLAN, _CORRIDOR, title=_TITLE)
    save(fig, path)


if __name__ == "__main__":
    main()
