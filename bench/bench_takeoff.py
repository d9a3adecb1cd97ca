"""Benchmark of the rolls on the runway, take-off and landing (``ghv_casadi.analysis.ground_roll``).

Usage: ``python bench/bench_takeoff.py [--out bench/results] [--repeat 5]``.  Writes ``takeoff.json``
and ``takeoff.png``.  Times the ground-roll model's build (cold, in this process), one roll at each
weight (median of ``repeat``) and the whole ``ghv takeoff`` process (median of ``repeat``, warm
cache); records the field length, the rotation and lift-off speeds and the propellant vs weight, and
the two independent checks (the hand integral over speed, the work-energy balance); the landing
roll from touchdown to a stop at each landing weight the same way.
"""
import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

WEIGHTS = (160000.0, 200000.0, 250000.0, 300000.0)
LANDING_WEIGHTS = (140000.0, 160000.0, 200000.0, 243000.0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from ghv_casadi.analysis import ground_roll as T
    from ghv_casadi.vehicles import build

    t0 = time.perf_counter()
    model = build("ghv_ground_roll")
    res = {"model_build_s": time.perf_counter() - t0, "cases": []}
    for w in WEIGHTS:
        walls, r = [], None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            r = T.takeoff(model, w, {"throttle": 1.0})
            walls.append(time.perf_counter() - t0)
        ke, work = T.energy_balance(r)
        res["cases"].append({"weight_lbf": w, "wall_s": statistics.median(walls), **r.summary(),
                             "energy_balance_relative_error": abs(ke - work) / ke})
    res["landing"] = []
    for w in LANDING_WEIGHTS:
        walls = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            r = T.landing_roll(model, w)
            walls.append(time.perf_counter() - t0)
        ke, work = T.energy_balance(r)
        res["landing"].append({"weight_lbf": w, "wall_s": statistics.median(walls), **r.summary(),
                               "energy_balance_relative_error": abs(ke - work) / abs(ke)})
    res["empty_landing_roll_ft"] = res["landing"][0]["landing_roll_ft"]
    res["empty_touchdown_kt"] = res["landing"][0]["touchdown_speed_kt"]
    straight = T.takeoff(model, 300000.0, {"throttle": 1.0}, rotation_speed_ft_s=1e9, runway_ft=3000.0)
    hand = T.distance_by_quadrature(model, 300000.0 - straight.propellant_lbf / 2, straight.liftoff_speed_ft_s, 0.0,
                                    {"throttle": 1.0})
    res["roll_to_3000_ft_hand_integral_ft"] = hand
    res["roll_to_3000_ft_relative_error"] = abs(hand - straight.distance_ft) / straight.distance_ft
    ghv = shutil.which("ghv") or str(Path(sys.executable).with_name("ghv"))
    subprocess.run([ghv, "takeoff"], check=True, capture_output=True)          # warm the model cache
    walls = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        subprocess.run([ghv, "takeoff"], check=True, capture_output=True)
        walls.append(time.perf_counter() - t0)
    res["cli_takeoff_s"] = statistics.median(walls)
    gross = res["cases"][-1]
    res["gross_ground_roll_ft"], res["gross_liftoff_kt"] = gross["ground_roll_ft"], gross["liftoff_speed_kt"]
    res["gross_roll_wall_s"] = gross["wall_s"]
    write_results(res, args.out, "takeoff", _plot)


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    cs = res["cases"]
    w = [c["weight_lbf"] / 1000 for c in cs]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.4))
    lw = [c["weight_lbf"] / 1000 for c in res["landing"]]
    a1.plot(w, [c["ground_roll_ft"] for c in cs], "o-", label="take-off ground roll")
    a1.plot(lw, [c["landing_roll_ft"] for c in res["landing"]], "^-", label="landing roll")
    a1.legend(fontsize=8)
    a1.set_xlabel("weight [1,000 lb]")
    a1.set_ylabel("distance [ft]")
    a2.plot(w, [c["liftoff_speed_kt"] for c in cs], "o-", label="lift-off")
    a2.plot(w, [c["rotation_speed_kt"] for c in cs], "s--", label="rotation")
    a2.plot(lw, [c["touchdown_speed_kt"] for c in res["landing"]], "^-", label="touchdown")
    if "tyre_speed_rating_kt" in cs[0]:
        a2.axhline(cs[0]["tyre_speed_rating_kt"], color="C3", ls=":", label="tyre rating (assumed)")
    a2.set_xlabel("weight [1,000 lb]")
    a2.set_ylabel("speed [kt]")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.suptitle("GHV on a sea-level runway (take-off at full throttle, landing braked): one take-off "
                 f"{1e3 * res['gross_roll_wall_s']:.0f} ms, "
                 f"'ghv takeoff' {res['cli_takeoff_s']:.2f} s", fontsize=10)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
