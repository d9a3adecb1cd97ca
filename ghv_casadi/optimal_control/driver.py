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
from dataclasses import dataclass, field, replace

from .mesh import refine
from .nlp import CollocationNLP


@dataclass
class RunResult:
    """The solution and how it was reached."""

    solution: object
    relaxed: object = None                 # the stage-1 solution, if any
    rounds: list = field(default_factory=list)   # mesh refinement rounds (:class:`.mesh.RefinementRound`)


def relaxed_problem(problem, names):
    """``problem`` without the path constraints ``names`` in every phase."""
    phases = [replace(ph, path={k: v for k, v in ph.path.items() if k not in names}) for ph in problem.phases]
    return replace(problem, phases=phases, relax_first=None)


def run(problem, mesh_tolerance=None, progress=None, **solve_kw):
    """Solve ``problem`` as described in the module docstring; returns :class:`RunResult`.

    ``mesh_tolerance`` overrides ``problem.mesh_tolerance`` (0 or None with no problem tolerance: no
    refinement); ``solve_kw`` go to :meth:`.nlp.CollocationNLP.solve` (``max_iter``, ``tol``).
    """
    tol = problem.mesh_tolerance if mesh_tolerance is None else mesh_tolerance
    relaxed = None
    w0 = None
    if problem.relax_first:
        if progress:
            _say(progress, f"stage 1: without the path constraints {', '.join(problem.relax_first)}")
        rp = relaxed_problem(problem, problem.relax_first)
        relaxed = CollocationNLP(rp).solve(progress=progress, **solve_kw)
        if tol:
            relaxed, _ = refine(rp, solution=relaxed, tol=tol, progress=progress, **solve_kw)
        problem = replace(problem, phases=[replace(ph, mesh=rph.mesh, intervals=rph.intervals)
                                           for ph, rph in zip(problem.phases, relaxed.problem.phases)])
        if progress:
            _say(progress, "stage 2: the full problem, from the stage-1 solution")
    tx = CollocationNLP(problem)
    if relaxed is not None:
        w0 = tx.guess_from(relaxed)
    solution = tx.solve(w0, progress=progress, **solve_kw)
    rounds = []
    if tol:
        solution, rounds = refine(problem, solution=solution, tol=tol, progress=progress, **solve_kw)
    return RunResult(solution, relaxed, rounds)


def _say(progress, text):
    import sys
    print(text, file=sys.stderr if progress is True else progress)
