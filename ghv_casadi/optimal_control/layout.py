"""Where each phase's unknowns sit in the NLP's variable vector, and how the vector is read back.

The variables of a phase, in order: its states at the transcription's state points (``ix``: nx x
points), its controls at the control points (``iu``: nu x control points), then its start and end
times (``it0``, ``itf``).  All are scaled: a state or control by its signal's nominal scale, the
times by ``t_scale``.  The NLP's parameters are the phases' model parameters, one phase after
the other (:func:`parameter_vector`, :func:`parameter_symbols`).  Used by the NLP assembly
(:mod:`.nlp`), the exact derivatives (:mod:`.derivatives`) and the solutions (:mod:`.solution`).
"""
from dataclasses import dataclass

import numpy as np

from . import transcription as tr
from .problem import Phase


@dataclass
class PhaseLayout:
    """The variable indices of one phase (see the module docstring)."""

    phase: Phase
    tr: tr.Transcription
    nx: int
    nu: int
    npts: int
    nupts: int
    ix: np.ndarray
    iu: np.ndarray
    it0: int
    itf: int
    t_scale: float


def layouts(problem):
    """The :class:`PhaseLayout` of every phase of ``problem`` and the total number of variables."""
    out, n = [], 0
    for ph in problem.phases:
        t = tr.make(ph)
        nx, nu = len(ph.model.states), len(ph.model.controls)
        npts, nupts = len(t.tau_x), len(t.with_u)
        ix = (n + np.arange(nx * npts)).reshape(npts, nx).T
        n += nx * npts
        iu = (n + np.arange(nu * nupts)).reshape(nupts, nu).T
        n += nu * nupts
        t_scale = max(1.0, abs(ph.final_time_s[1]) if np.isfinite(ph.final_time_s[1]) else
                      ph.guess.get("final_time_s", 1000.0))
        out.append(PhaseLayout(ph, t, nx, nu, npts, nupts, ix, iu, n, n + 1, t_scale))
        n += 2
    return out, n


def parameter_symbols(sym, layouts):
    """The NLP's parameter vector as a symbol of type ``sym`` (``casadi.MX`` or ``casadi.SX``), and
    its slice holding each phase's model parameters (the order of :func:`parameter_vector`)."""
    sizes = [lay.phase.model.f.size1_in(2) for lay in layouts]
    p = sym.sym("p", sum(sizes))
    ends = np.cumsum([0] + sizes)
    return p, [p[int(a):int(b)] for a, b in zip(ends[:-1], ends[1:])]


def parameter_vector(problem):
    """The NLP's parameters for ``problem``: its phases' model parameters, one after the other."""
    return np.concatenate([np.asarray(ph.params, float).ravel() for ph in problem.phases] or [np.zeros(0)])


def decode(layout, w):
    """(t at the state points [s], x (nx x points), t at the control points, u) of one phase, in
    library units, from the scaled variable vector ``w``."""
    m = layout.phase.model
    x = w[layout.ix] * m.states.scales[:, None]
    u = w[layout.iu] * m.controls.scales[:, None]
    t0, tf = w[layout.it0] * layout.t_scale, w[layout.itf] * layout.t_scale
    t = t0 + (tf - t0) * layout.tr.tau_x
    return t, x, t[layout.tr.with_u], u


def constraint_violation(g, lbg, ubg):
    """Per-constraint violation of ``lbg <= g <= ubg`` (zero where satisfied)."""
    return np.maximum(np.maximum(lbg - g, g - ubg), 0.0)
