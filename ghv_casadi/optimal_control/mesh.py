"""Mesh refinement driven by an error estimate between the nodes.

The error of interval k is the largest scaled difference, over the states, between the collocated
state at the interval's end and an RK4 integration (``substeps`` steps) of the dynamics across the
interval from the collocated state at its start with the solution's interpolated controls.  Intervals
above ``tol`` are split (into 2, or more where the error is far above it: the count grows with
(err/tol)^(1/order)), and the problem is solved again, warm-started from the interpolated solution.
"""
from dataclasses import dataclass, replace

import numpy as np

from .solve import Transcribed

ORDER = {"trapezoidal": 2, "hermite_simpson": 4, "radau": 5}


def interval_errors(phase_solution, substeps=8):
    """Scaled end-of-interval error of each mesh interval of a phase solution."""
    ps = phase_solution
    m, mesh = ps.model, ps.transcription.mesh
    f = lambda xx, uu: np.asarray(m.f(xx, uu, ps.phase.params)[0]).ravel()  # noqa: E731
    t0, tf = ps.t[0], ps.t[-1]
    err = np.zeros(len(mesh) - 1)
    for k in range(len(mesh) - 1):
        ta, tb = t0 + (tf - t0) * mesh[k], t0 + (tf - t0) * mesh[k + 1]
        ts = np.linspace(ta, tb, substeps + 1)
        xs, us = ps.sample(ts)
        mids = ps.sample(0.5 * (ts[:-1] + ts[1:]))[1]
        x = xs[:, 0].copy()
        for j in range(substeps):
            h = ts[j + 1] - ts[j]
            k1 = f(x, us[:, j])
            k2 = f(x + h / 2 * k1, mids[:, j])
            k3 = f(x + h / 2 * k2, mids[:, j])
            k4 = f(x + h * k3, us[:, j + 1])
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        err[k] = np.max(np.abs(x - xs[:, -1]) / m.states.scales)
    return err


@dataclass
class RefinementRound:
    intervals: list
    max_error: float
    objective: float
    iterations: int


def refine(problem, solution=None, tol=1e-6, max_rounds=6, max_intervals=2000, progress=None, **solve_kw):
    """Solve ``problem`` and refine its mesh until every interval's error is below ``tol``.

    Returns (solution, rounds); the solution's problem carries the refined meshes.
    """
    rounds = []
    if solution is None:
        solution = Transcribed(problem).solve(progress=progress, **solve_kw)
    for _ in range(max_rounds):
        errs = [interval_errors(ps) for ps in solution.phases]
        worst = max(float(e.max()) for e in errs)
        rounds.append(RefinementRound([len(e) for e in errs], worst, solution.objective, solution.iterations))
        if worst <= tol:
            break
        phases = []
        for ph, e in zip(problem.phases, errs):
            mesh = ph.mesh
            new = [mesh[0]]
            order = ORDER[ph.transcription]
            for k, ek in enumerate(e):
                pieces = 1 if ek <= tol else int(min(8, max(2, np.ceil((ek / tol) ** (1.0 / order)))))
                new.extend(np.linspace(mesh[k], mesh[k + 1], pieces + 1)[1:])
            if len(new) - 1 > max_intervals:
                new = list(mesh)
            phases.append(replace(ph, mesh=np.array(new), intervals=len(new) - 1))
        if all(len(p.mesh) == len(q.mesh) for p, q in zip(phases, problem.phases)):
            break
        problem = replace(problem, phases=phases)
        tx = Transcribed(problem)
        solution = tx.solve(tx.guess_from(solution), progress=progress, **solve_kw)
    return solution, rounds
