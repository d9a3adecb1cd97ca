"""The whole solution procedure of a problem file: continuation, solve, mesh refinement.

``run(problem)`` is what ``ghv optimize`` does:

0. Grid sequencing: a problem with a phase of more than :data:`SEQUENCE_ABOVE_INTERVALS` uniform
   intervals is first solved on a mesh of a quarter of them (at least :data:`COARSE_INTERVALS`)
   from the default guess, and the fine problem starts from that solution (its points and
   multipliers), as mesh refinement starts each round from the one before: from a linear guess on
   a fine mesh IPOPT regularises its Hessian for half its iterations and MUMPS' fill grows, from a
   coarse solution it converges in a few iterations (``bench/bench_reentry.py``).  A coarse solve
   that fails is dropped (the fine one then starts cold); ``run(..., grid_sequencing=False)`` skips it.
1. If ``problem.relax_first`` names path constraints (e.g. ``["Cm_cg"]``, pitch trim), the problem
   is first solved without them, from the default guess, and its mesh refined (when a tolerance is
   set).  Path constraints that are hard to meet from a crude guess (an equality at every node) are
   then met from a dynamically consistent trajectory on a mesh that resolves it.  The relaxed optimum
   is a result of its own and is returned too.
2. The full problem is solved on that mesh, warm-started from stage 1 (or from the default guess).
3. If a mesh tolerance is set, the mesh is refined until every interval's error is below it
   (:func:`.mesh.refine`).

A failure at any stage raises :class:`~.nlp.OCPError` with that stage's report.
"""
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..core.progress import ProgressEvent, reporter
from .mesh import interval_errors, refine, solve_record
from .nlp import CollocationNLP, OCPError

#: a phase with more uniform mesh intervals than this starts from a coarse solution (step 0)
SEQUENCE_ABOVE_INTERVALS = 60
#: the fewest intervals of the coarse mesh of grid sequencing
COARSE_INTERVALS = 20


@dataclass
class RunResult:
    """The solution and how it was reached.

    Attributes
    ----------
    solution : Solution
    relaxed : Solution or None
        The stage-1 solution, if any.
    rounds : list of RefinementRound
        The mesh-refinement rounds (:class:`.mesh.RefinementRound`).
    solves : list of dict
        Every NLP solved on the way: ``{'stage', 'intervals', 'iterations', 'solve_wall_s', 'build_wall_s'}``.
    max_error : float
        The largest scaled interval error of the final solution (:func:`.mesh.interval_errors`).
    wall_s : float
        The whole run [s].
    """

    solution: object
    relaxed: object = None
    rounds: list = field(default_factory=list)
    solves: list = field(default_factory=list)
    max_error: float = float("nan")
    wall_s: float = 0.0

    @property
    def total_iterations(self):
        return sum(s["iterations"] for s in self.solves)

    @property
    def total_solve_s(self):
        return sum(s["solve_wall_s"] + s["build_wall_s"] for s in self.solves)


def relaxed_problem(problem, names):
    """``problem`` without the path constraints ``names`` in every phase."""
    phases = [replace(ph, path={k: v for k, v in ph.path.items() if k not in names}) for ph in problem.phases]
    return replace(problem, phases=phases, relax_first=None)


def _record(solves, stage, sol):
    solves.append(solve_record(stage, sol))
    return sol


def coarse_problem(problem):
    """``problem`` on the coarse meshes of grid sequencing, or None when no phase needs one (each
    phase above :data:`SEQUENCE_ABOVE_INTERVALS` uniform intervals gets a quarter of them, at least
    :data:`COARSE_INTERVALS`; the others keep theirs)."""
    def coarse(ph):
        uniform = np.allclose(ph.mesh, np.linspace(0.0, 1.0, ph.intervals + 1), rtol=0, atol=1e-12)
        if uniform and ph.intervals > SEQUENCE_ABOVE_INTERVALS:
            n = max(COARSE_INTERVALS, ph.intervals // 4)
            return replace(ph, intervals=n, mesh=np.linspace(0.0, 1.0, n + 1))
        return ph
    phases = [coarse(ph) for ph in problem.phases]
    if all(a is b for a, b in zip(phases, problem.phases)):
        return None
    return replace(problem, phases=phases)


def _sequenced_start(problem, tx, solves, progress, allow_large, solve_kw):
    """(w0, lam) for ``tx`` (the NLP of ``problem``) from its coarse solution, or (None, None)."""
    coarse = coarse_problem(problem)
    if coarse is None:
        return None, None
    if progress:
        _say(progress, "grid sequencing: first on " + ", ".join(str(ph.intervals) for ph in coarse.phases)
             + " intervals")
    try:
        sol = _record(solves, "coarse", CollocationNLP(coarse, allow_large=allow_large).solve(progress=progress,
                                                                                             **solve_kw))
    except OCPError:
        return None, None                    # the fine problem then starts from the default guess
    return tx.guess_from(sol), tx.multipliers_from(sol)


def run(problem, mesh_tolerance=None, progress=None, allow_large=False, grid_sequencing=True, **solve_kw):
    """Solve ``problem`` as described in the module docstring; returns :class:`RunResult`.

    ``mesh_tolerance`` overrides ``problem.mesh_tolerance`` (0 or None with no problem tolerance: no
    refinement); ``allow_large`` lifts the size limit of the NLPs; ``grid_sequencing``: step 0;
    ``solve_kw`` go to :meth:`.nlp.CollocationNLP.solve` (``max_iter``, ``tol``).
    """
    t_start = time.perf_counter()
    tol = problem.mesh_tolerance if mesh_tolerance is None else mesh_tolerance
    relaxed = None
    w0 = None
    solves = []
    if problem.relax_first:
        if progress:
            _say(progress, f"stage 1: without the path constraints {', '.join(problem.relax_first)}")
        rp = relaxed_problem(problem, problem.relax_first)
        rtx = CollocationNLP(rp, allow_large=allow_large)
        w1, lam1 = (_sequenced_start(rp, rtx, solves, progress, allow_large, solve_kw) if grid_sequencing
                    else (None, None))
        relaxed = _record(solves, "relaxed", rtx.solve(w1, progress=progress, lam=lam1, **solve_kw))
        if tol:
            relaxed, rounds = refine(rp, solution=relaxed, tol=tol, progress=progress, allow_large=allow_large,
                                     **solve_kw)
            solves.extend(r.solve for r in rounds[1:])
        problem = replace(problem, phases=[replace(ph, mesh=rph.mesh, intervals=rph.intervals)
                                           for ph, rph in zip(problem.phases, relaxed.problem.phases)])
        if progress:
            _say(progress, "stage 2: the full problem, from the stage-1 solution")
    tx = CollocationNLP(problem, allow_large=allow_large)
    lam = None
    if relaxed is not None:
        w0 = tx.guess_from(relaxed)
    elif grid_sequencing:
        w0, lam = _sequenced_start(problem, tx, solves, progress, allow_large, solve_kw)
    solution = _record(solves, "full", tx.solve(w0, progress=progress, lam=lam, **solve_kw))
    rounds = []
    if tol:
        solution, rounds = refine(problem, solution=solution, tol=tol, progress=progress, allow_large=allow_large,
                                  **solve_kw)
        solves.extend(r.solve for r in rounds[1:])
        max_error = rounds[-1].max_error if rounds else float("nan")
    else:
        max_error = max(float(interval_errors(ps).max()) for ps in solution.phases)
    return RunResult(solution, relaxed, rounds, solves, max_error, time.perf_counter() - t_start)


def _say(progress, text):
    reporter(progress)(ProgressEvent("stage", text))
