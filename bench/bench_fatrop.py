"""Measurement: fatrop (CasADi's bundled structure-exploiting interior-point solver) against IPOPT on a
stagewise transcription of a GHV problem (issue 23, item 6: measured, not shipped).

Usage: ``python bench/bench_fatrop.py [--out bench/results] [--stages 100 200 400] [--repeat 3]``.
Writes ``fatrop.json`` and ``fatrop.png``.

fatrop needs an NLP laid out stage by stage with an explicit step x[k+1] = F(x[k], u[k]) (its Riccati
recursion eliminates x[k+1]); the library's collocation defects are implicit (Hermite-Simpson's
x[k+1] appears inside f at the interval's end), so fatrop cannot take the library's NLP.  This script
builds, with CasADi's Opti, the same problem as ``ocp/reentry_untrimmed.toml`` (the GHV point-mass
glide, its bounds, path limits, boundary conditions and objective, read from the problem file) as a
multiple-shooting NLP: one RK4 step of the model a stage, the free final time a state carried stage
to stage, the variables and constraints in stage order (``structure_detection = "auto"``).  The very
same NLP is then solved by IPOPT (MUMPS) and by fatrop from the same start: the library's own optimum
on the same number of intervals, sampled at the stage times (a warm start), and a linear guess
between the boundary values (a cold start).  Each figure is the median of ``repeat`` solves; the
objectives are compared with the library's Hermite-Simpson optimum.
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

EXPAND = True        # the stage functions as SX (without, IPOPT took 174 iterations for 102 at 40 stages)


def stagewise(problem, N, start):
    """(solve(solver_name) -> dict) for the one phase of ``problem`` on N RK4 stages; ``start`` is
    (X [nx x N+1], U [nu x N], T) in library units."""
    ph = problem.phases[0]
    m = ph.model
    nx, nu = len(m.states), len(m.controls)
    sx, su = np.asarray(m.states.scales, float), np.asarray(m.controls.scales, float)
    p = ca.DM(np.asarray(ph.params, float))
    xlo, xhi = ph.bounds("states")
    ulo, uhi = ph.bounds("controls")
    out = {n: m.outputs.index(n) for n in ph.path}
    X0, U0, T0 = start
    tscale = float(T0)

    # the stage step: one RK4 step of h = T/N of the scaled model
    xs, us, Ts = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("T")

    def f(xsc, usc):
        return m.f(xsc * sx, usc * su, p)[0] / sx

    h = Ts * tscale / N
    k1 = f(xs, us)
    k2 = f(xs + h / 2 * k1, us)
    k3 = f(xs + h / 2 * k2, us)
    k4 = f(xs + h * k3, us)
    F = ca.Function("F", [xs, us, Ts], [xs + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    Y = ca.Function("Y", [xs, us], [m.f(xs * sx, us * su, p)[1]])

    opti = ca.Opti()
    X, U, T = [], [], []
    for k in range(N + 1):                       # stage order: x_k (with T_k), then u_k
        X.append(opti.variable(nx))
        T.append(opti.variable())
        if k < N:
            U.append(opti.variable(nu))
    lo_x, hi_x = xlo / sx, xhi / sx
    for k in range(N + 1):
        if k < N:
            opti.subject_to(X[k + 1] == F(X[k], U[k], T[k]))     # the gap closing of stage k
            opti.subject_to(T[k + 1] == T[k])
        if k == 0:
            for n, (a, b) in ph.initial.items():
                i = m.states.index(n)
                opti.subject_to(X[0][i] == a / sx[i]) if a == b else opti.subject_to(opti.bounded(a / sx[i], X[0][i],
                                                                                                  b / sx[i]))
            opti.subject_to(opti.bounded(ph.final_time_s[0] / tscale, T[0], ph.final_time_s[1] / tscale))
        for i in range(nx):
            if np.isfinite(lo_x[i]) or np.isfinite(hi_x[i]):
                opti.subject_to(opti.bounded(lo_x[i], X[k][i], hi_x[i]))
        if k < N:
            y = Y(X[k], U[k])
            for i in range(nu):
                if ulo[i] == uhi[i]:
                    opti.subject_to(U[k][i] == ulo[i] / su[i])
                else:
                    opti.subject_to(opti.bounded(ulo[i] / su[i], U[k][i], uhi[i] / su[i]))
            for n, (a, b) in ph.path.items():
                sc = max(abs(a) if np.isfinite(a) else 0, abs(b) if np.isfinite(b) else 0, 1.0)
                if np.isfinite(a) and np.isfinite(b):
                    opti.subject_to(opti.bounded(a / sc, y[out[n]] / sc, b / sc))
                elif np.isfinite(b):
                    opti.subject_to(y[out[n]] / sc <= b / sc)
                else:
                    opti.subject_to(y[out[n]] / sc >= a / sc)
        if k == N:
            yN = Y(X[N], U[N - 1])
            for n, (a, b) in ph.final.items():
                i = m.states.index(n)
                opti.subject_to(X[N][i] == a / sx[i]) if a == b else opti.subject_to(opti.bounded(a / sx[i], X[N][i],
                                                                                                  b / sx[i]))
            for n, (a, b) in ph.final_outputs.items():
                j = m.outputs.index(n)
                opti.subject_to(yN[j] == a) if a == b else opti.subject_to(opti.bounded(a, yN[j], b))
    obj = problem.objective
    i_obj = m.states.index(obj.name)
    opti.minimize((-1 if obj.sense == "max" else 1) * X[N][i_obj])
    for k in range(N + 1):
        opti.set_initial(X[k], X0[:, k] / sx)
        opti.set_initial(T[k], 1.0)
        if k < N:
            opti.set_initial(U[k], U0[:, k] / su)

    def solve(name):
        """Build the solver and solve once (build_s: that wall time less the second's), then solve
        again from the same start: the figures are the second solve's."""
        common = {"expand": EXPAND, "print_time": False}
        if name == "ipopt":
            opts = {**common, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-8, "ipopt.max_iter": 3000,
                    "ipopt.mu_strategy": "adaptive"}
        else:
            opts = {**common, "structure_detection": "auto", "debug": False, "fatrop.print_level": 0,
                    "fatrop.tol": 1e-8, "fatrop.max_iter": 3000}
        opti.solver(name, opts)
        walls = []
        for _ in range(2):
            t0 = time.perf_counter()
            try:
                sol = opti.solve()
                stats, ok = sol.stats(), True
                J = float(sol.value(X[N][i_obj])) * sx[i_obj]
                tf = float(sol.value(T[0])) * tscale
            except RuntimeError:
                stats, ok, J, tf = opti.stats(), False, float("nan"), float("nan")
            walls.append(time.perf_counter() - t0)
        evals = sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_"))
        it = int(stats.get("iter_count", -1))
        return {"build_s": walls[0] - walls[1], "solve_s": walls[1], "evaluations_s": evals,
                "internal_s": walls[1] - evals, "internal_per_iteration_s": (walls[1] - evals) / max(it, 1),
                "iterations": it, "ok": ok and bool(stats.get("success")),
                "status": str(stats.get("return_status", "")),
                "objective": J, "final_time_s": tf}
    return solve


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--stages", type=int, nargs="+", default=[100, 200, 400])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run

    path = problem_file.resolve("reentry_untrimmed.toml")
    res = {"problem": "reentry_untrimmed.toml", "transcription": "multiple shooting, one RK4 step a stage",
           "repeat": args.repeat, "cases": []}
    for N in args.stages:
        problem = problem_file.load(path, {"intervals": N})
        t0 = time.perf_counter()
        ours = run(problem, mesh_tolerance=0).solution
        ours_s = time.perf_counter() - t0
        ps = ours.phases[0]
        t = np.linspace(ps.t[0], ps.t[-1], N + 1)
        Xw, Uw = ps.sample(t)
        warm = (Xw, Uw[:, :-1], ps.t[-1] - ps.t[0])
        m = ps.model
        x_a = m.states.vector({**{n: a for n, (a, b) in problem.phases[0].initial.items()}}, default=Xw[:, 0])
        x_b = np.array(x_a)
        for n, (a, b) in problem.phases[0].final.items():
            x_b[m.states.index(n)] = 0.5 * (a + b)
        x_b[m.states.index("velocity")] = Xw[m.states.index("velocity"), -1]
        x_b[m.states.index("longitude")] = Xw[m.states.index("longitude"), -1]
        s = np.linspace(0, 1, N + 1)
        cold = (x_a[:, None] + (x_b - x_a)[:, None] * s, np.tile(Uw[:, :1], (1, N)), warm[2])
        case = {"stages": N, "ours_hs_objective": float(ours.objective), "ours_hs_s": ours_s,
                "ours_hs_iterations": ours.iterations}
        for start_name, start in (("warm", warm), ("cold", cold)):
            solve = stagewise(problem, N, start)
            runs = {"ipopt": [], "fatrop": []}
            for _ in range(args.repeat):
                for name in ("ipopt", "fatrop"):
                    runs[name].append(solve(name))
            for name, rs in runs.items():
                case[f"{start_name}_{name}"] = {
                    **{k: statistics.median(r[k] for r in rs) for k in ("build_s", "solve_s", "evaluations_s",
                                                                          "internal_s", "internal_per_iteration_s")},
                    **{k: rs[-1][k] for k in ("iterations", "ok", "status", "objective", "final_time_s")}}
                print(N, start_name, name, case[f"{start_name}_{name}"], flush=True)
        res["cases"].append(case)
        write_results(res, args.out, "fatrop", _plot)       # after every case: a long run keeps what it measured


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for start, mk in (("warm", "o"), ("cold", "s")):
        for name, c in (("ipopt", "C0"), ("fatrop", "C3")):
            key = f"{start}_{name}"
            pts = [(cs["stages"], cs[key]["internal_per_iteration_s"] * 1e3) for cs in res["cases"] if cs[key]["ok"]]
            if pts:
                ax.plot(*zip(*pts), marker=mk, color=c, ls="-" if start == "warm" else "--",
                        label=f"{name}, {start} start")
    ax.set_xlabel("stages (RK4 multiple shooting)")
    ax.set_ylabel("solver time an iteration, less evaluations [ms]")
    ax.set_yscale("log")
    ax.set_title("GHV reentry_untrimmed: fatrop vs IPOPT, same stagewise NLP", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
