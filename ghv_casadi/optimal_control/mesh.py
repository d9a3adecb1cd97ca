"""Mesh refinement driven by an error estimate between the nodes.

The error of interval k is the largest scaled difference, over the states, between the collocated
state at the interval's end and an RK4 integration (``substeps`` steps) of the dynamics across the
interval from the collocated state at its start with the solution's interpolated controls.  Intervals
above ``tol`` are split (into 2, or more where the error is far above it: the count grows with
(err/tol)^(1/order)), and the problem is solved again, warm-started from the interpolated solution.
"""
from dataclasses import dataclass, replace

import numpy as np

from ..analysis.simulate import rk4_chain
from . import transcription as tr
from .nlp import CollocationNLP


def interval_errors(phase_solution, substeps=8):
    """Scaled end-of-interval error of each mesh interval of a phase solution (all intervals
    integrated in one mapped call)."""
    ps = phase_solution
    m, mesh = ps.model, ps.transcription.mesh
    t0, tf = ps.t[0], ps.t[-1]
    N = len(mesh) - 1
    frac = np.linspace(0.0, 1.0, substeps + 1)
    ts = t0 + (tf - t0) * (mesh[:-1, None] + np.diff(mesh)[:, None] * frac[None, :])   # N x (substeps + 1)
    xs, us = ps.sample(ts.ravel())
    xs = xs.reshape(len(m.states), N, substeps + 1)
    us = us.reshape(len(m.controls), N, substeps + 1)
    um = ps.sample(0.5 * (ts[:, :-1] + ts[:, 1:]).ravel())[1]
    X = rk4_chain(m, xs[:, :, 0], us[:, :, :-1].reshape(len(m.controls), -1), um,
                  us[:, :, 1:].reshape(len(m.controls), -1), ps.phase.params, np.diff(ts, axis=1).ravel(), chains=N)
    ends = X.reshape(len(m.states), N, substeps)[:, :, -1]
    return np.max(np.abs(ends - xs[:, :, -1]) / m.states.scales[:, None], axis=0)


def path_excess(phase_solution, substeps=8):
    """The largest relative excess of each mesh interval's samples beyond the phase's inequality
    path limits (``(y - upper) / |upper|`` or ``(lower - y) / |lower|``; 0 where they hold): what the
    admissibility audit (:mod:`ghv_casadi.analysis.audit`) checks between the nodes."""
    ps = phase_solution
    m, mesh = ps.model, ps.transcription.mesh
    N = len(mesh) - 1
    limits = [(m.outputs.index(n), lo, hi) for n, (lo, hi) in ps.phase.path.items() if lo != hi]
    if not limits:
        return np.zeros(N)
    frac = np.linspace(0.0, 1.0, substeps + 1)
    ts = ps.t[0] + (ps.t[-1] - ps.t[0]) * (mesh[:-1, None] + np.diff(mesh)[:, None] * frac[None, :])
    y = ps.at(ts.ravel())[2].reshape(len(m.outputs), N, substeps + 1)
    worst = np.zeros(N)
    for i, lo, hi in limits:
        for bound, sign in ((hi, 1.0), (lo, -1.0)):
            if np.isfinite(bound) and bound != 0:
                worst = np.maximum(worst, np.max(sign * (y[i] - bound), axis=1) / abs(bound))
    return worst


def refinement_errors(phase_solution, tol):
    """Each interval's error for refinement: the scaled state error (:func:`interval_errors`), or,
    where larger, ``tol`` times the path excess between the nodes (:func:`path_excess`) in units of
    the audit's between-node tolerance, so an interval whose samples break a path limit by more than
    the audit allows is split like one whose states are inaccurate."""
    from ..analysis.audit import BETWEEN_TOLERANCE
    return np.maximum(interval_errors(phase_solution), tol * path_excess(phase_solution) / BETWEEN_TOLERANCE)


def solve_record(stage, sol):
    """What one NLP solve cost: ``{'stage', 'intervals', 'iterations', 'solve_wall_s', 'build_wall_s'}``."""
    return {"stage": stage, "intervals": [len(ps.transcription.mesh) - 1 for ps in sol.phases],
            "iterations": sol.iterations, "solve_wall_s": sol.solve_wall_s, "build_wall_s": sol.build_wall_s}


@dataclass
class RefinementRound:
    """One round: the intervals of each phase, the largest interval error, the objective reached and
    the solve that reached it (``{'stage', 'intervals', 'iterations', 'solve_wall_s', 'build_wall_s'}``)."""

    intervals: list
    max_error: float
    objective: float
    iterations: int
    solve: dict = None


def refine(problem, solution=None, tol=1e-6, max_rounds=6, max_intervals=2000, progress=None, allow_large=False,
           multipliers=False, **solve_kw):
    """Solve ``problem`` and refine its mesh until every interval's error is below ``tol``
    (:func:`refinement_errors`: the states' error, and the path limits between the nodes).

    Each round starts from the previous solution interpolated onto the new mesh; with
    ``multipliers`` its multipliers are carried over too (:meth:`.nlp.CollocationNLP.multipliers_from`)
    and IPOPT warm-starts from them (:data:`.nlp.WARM_START_OPTIONS`).  That is off by default: it
    saves 2-4 of 8 iterations a round on the shuttle reentry, but from the GHV ascent_full's first
    refinement round (trimmed, with control jumps in the transonic phase) IPOPT did not converge in
    3,000 iterations at mu_init 1e-4 or 1e-6, where the primal start converges in 184 (December 2026).
    Returns (solution, rounds); the solution's problem carries the refined meshes.
    """
    rounds = []
    if solution is None:
        solution = CollocationNLP(problem, allow_large=allow_large).solve(progress=progress, **solve_kw)
    for k in range(max_rounds):
        errs = [refinement_errors(ps, tol) for ps in solution.phases]
        worst = max(float(e.max()) for e in errs)
        rounds.append(RefinementRound([len(e) for e in errs], worst, solution.objective, solution.iterations,
                                      solve_record(f"mesh round {k}", solution)))
        if worst <= tol:
            break
        phases = []
        for ph, e in zip(problem.phases, errs):
            mesh = ph.mesh
            new = [mesh[0]]
            order = tr.make(ph).order
            for k, ek in enumerate(e):
                pieces = 1 if ek <= tol else int(min(8, max(2, np.ceil((ek / tol) ** (1.0 / order)))))
                new.extend(np.linspace(mesh[k], mesh[k + 1], pieces + 1)[1:])
            if len(new) - 1 > max_intervals:
                new = list(mesh)
            phases.append(replace(ph, mesh=np.array(new), intervals=len(new) - 1))
        if all(len(p.mesh) == len(q.mesh) for p, q in zip(phases, problem.phases)):
            break
        problem = replace(problem, phases=phases)
        tx = CollocationNLP(problem, allow_large=allow_large)
        lam = tx.multipliers_from(solution) if multipliers else None
        solution = tx.solve(tx.guess_from(solution), progress=progress, lam=lam, **solve_kw)
    return solution, rounds
