"""Benchmark of a plan flown in 6-DOF under dispersions (issue 25, item 4, serial): the fraction of
samples that complete and stay in the corridor, with and without the path-tracking guidance, which
dispersion drives the failures, and the cost a sample.

Usage: ``python bench/bench_flown_montecarlo.py [--out bench/results] [--samples 10] [--plan ascent_guided.toml]``.
Writes ``flown_montecarlo.json`` and ``.png``.  The dispersions: those of ``scenarios/montecarlo_ascent.toml``
(C_L and C_D of the supersonic and hypersonic regimes 10 %, density 5 %, weight 3,000 lb, 1 sigma).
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
    ap.add_argument("--samples", type=int, default=10)
    ap.add_argument("--plan", default="ascent_guided.toml")
    args = ap.parse_args()
    import ghv_casadi as ghv
    from ghv_casadi.interface import montecarlo_file
    from ghv_casadi.scale.flown import fly_dispersed
    mc = montecarlo_file.load("montecarlo_ascent.toml")
    sol = ghv.run(ghv.load_problem(args.plan)).solution
    m6 = ghv.flight_model_for(sol.phases[0].model)
    res = {"samples": args.samples, "seed": mc.seed}
    for guidance in ("tvlqr", None):
        t0 = time.perf_counter()
        out = fly_dispersed(sol, m6, mc.dispersions, args.samples, mc.seed, guidance=guidance)
        tag = guidance or "alpha_hold"
        res[f"{tag}_fraction_completed"] = out.fraction_completed
        res[f"{tag}_fraction_in_corridor"] = out.fraction_in_corridor
        res[f"{tag}_s_per_sample"] = (time.perf_counter() - t0) / args.samples
        res[f"{tag}_altitude_dev_ft"] = [r["altitude_dev_ft"] for r in out.rows]
        res[f"{tag}_drivers"] = out.drivers
    write_results(res, args.out, "flown_montecarlo", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(figsize=(6, 3.4))
    for tag, colour, label in (("alpha_hold", "0.5", "alpha hold only"), ("tvlqr", "tab:blue", "TV-LQR guidance")):
        dev = res.get(f"{tag}_altitude_dev_ft", [])
        ax.semilogy(range(len(dev)), [max(d, 1.0) for d in dev], "o", color=colour,
                    label=f"{label}: {res[f'{tag}_fraction_completed']:.0%} complete")
    ax.axhline(1000.0, color="r", ls="--", lw=0.8)
    ax.set_xlabel("sample")
    ax.set_ylabel("largest altitude deviation [ft]")
    ax.set_title(f"the plan flown under dispersions ({res['samples']} samples); red: 1,000 ft", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
