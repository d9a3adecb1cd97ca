"""GHV ascent (ocp/ascent.toml): the solve as ``ghv optimize`` runs it, and how it grows with the nodes.

Usage: ``python bench/bench_ascent.py [--out bench/results]``; writes ``ascent.json`` and ``ascent.png``.

1. The file as shipped (30 intervals per phase, mesh refinement to 1e-3): total wall time, IPOPT
   iterations of every solve, final nodes, fuel used.
2. Fixed uniform meshes of about 50, 100, 200 and 400 nodes (Hermite-Simpson: 2 N + 1 points per
   phase of N intervals), each solved from the file's default guess: wall time, iterations and time
   per iteration.
"""
import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import plot_cost_vs_nodes, write_results  # noqa: E402

SIZES = (50, 100, 200, 400)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    from ghv_casadi.core.data import ocp_dir
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run
    from ghv_casadi.optimal_control.nlp import CollocationNLP, OCPError
    path = ocp_dir() / "ascent.toml"
    res = {}
    t0 = time.perf_counter()
    r = run(problem_file.load(path))
    res["file_total_s"] = time.perf_counter() - t0
    s = r.solution
    res["file_final_nodes"] = s.nodes
    res["file_rounds"] = len(r.rounds)
    res["file_iterations_last_solve"] = s.iterations
    summary = s.summary()
    res["file_fuel_used_lbf"] = summary["fuel_used_lbf"]
    res["file_final_time_s"] = s.final_time_s
    res["file_mode_change_mach"] = summary["phases"][0]["mach_end"]     # where the ramjet phase hands over
    res["file_mode_change_time_s"] = summary["phases"][0]["tf_s"]
    for n in SIZES:
        per_phase = max(1, round((n / 2 - 1) / 2))
        p = problem_file.load(path)
        p = replace(p, mesh_tolerance=None, phases=[replace(ph, intervals=per_phase, mesh=None) for ph in p.phases])
        t1 = time.perf_counter()
        try:
            sol = CollocationNLP(p).solve()
            ok, it, nodes, wall = True, sol.iterations, sol.nodes, sol.solve_wall_s
            fuel = sol.summary()["fuel_used_lbf"]
        except OCPError as exc:
            ok, it, nodes = False, exc.report["iterations"], exc.solution.nodes
            wall, fuel = exc.solution.solve_wall_s, float("nan")
        res[f"n{n}_nodes"] = nodes
        res[f"n{n}_converged"] = ok
        res[f"n{n}_total_s"] = time.perf_counter() - t1
        res[f"n{n}_iterations"] = it
        res[f"n{n}_s_per_iteration"] = wall / max(it, 1)
        res[f"n{n}_fuel_used_lbf"] = fuel
        print(f"nodes {nodes}: converged {ok}, {it} iterations, {res[f'n{n}_total_s']:.2f} s", flush=True)
    write_results(res, args.out, "ascent", _plot)


def _plot(res, path):
    plot_cost_vs_nodes(res, SIZES, path, "nodes (Hermite-Simpson, two phases)",
                       f"GHV ascent (ascent.toml): cost vs nodes; as shipped {res['file_total_s']:.1f} s",
                       linear_reference=True)


if __name__ == "__main__":
    main()
