"""The whole solution procedure of a problem file: continuation, solve, mesh refinement.

``run(problem)`` is what ``ghv optimize`` does:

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

from ..core.progress import ProgressEvent, reporter
from .mesh import interval_errors, refine, solve_record
from .nlp import CollocationNLP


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


def run(problem, mesh_tolerance=None, progress=None, allow_large=False, **solve_kw):
    """Solve ``problem`` as described in the module docstring; returns :class:`RunResult`.

    ``mesh_tolerance`` overrides ``problem.mesh_tolerance`` (0 or None with no problem tolerance: no
    refinement); ``allow_large`` lifts the size limit of the NLPs; ``solve_kw`` go to
    :meth:`.nlp.CollocationNLP.solve` (``max_iter``, ``tol``).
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
        relaxed = _record(solves, "relaxed", CollocationNLP(rp, allow_large=allow_large).solve(progress=progress,
                                                                                              **solve_kw))
        if tol:
            relaxed, rounds = refine(rp, solution=relaxed, tol=tol, progress=progress, allow_large=allow_large,
                                     **solve_kw)
            solves.extend(r.solve for r in rounds[1:])
        problem = replace(problem, phases=[replace(ph, mesh=rph.mesh, intervals=rph.intervals)
                                           for ph, rph in zip(problem.phases, relaxed.problem.phases)])
        if progress:
            _say(progress, "stage 2: the full problem, from the stage-1 solution")
    tx = CollocationNLP(problem, allow_large=allow_large)
    if relaxed is not None:
        w0 = tx.guess_from(relaxed)
    solution = _record(solves, "full", tx.solve(w0, progress=progress, **solve_kw))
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
