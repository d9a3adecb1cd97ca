"""Exact first and second derivatives of the transcribed NLP, assembled from per-point blocks.

The constraints and the objective of a transcription are cheap (linear or bilinear) functions
g~(w, Phi) of the decision variables w and of "atoms" Phi: the dynamics and the used outputs at each
point, Phi_k = phi(z_k) with z_k = (x_k, u_k).  So, with Phi_w the block-diagonal Jacobian of the
atoms and mu = dL~/dPhi,

    jac_g = g~_w + g~_Phi Phi_w
    hess L = L~_ww + L~_wPhi Phi_w + Phi_w' L~_Phiw + Phi_w' L~_PhiPhi Phi_w + sum_k d2(mu_k' phi)(z_k)

Each per-point block comes from one small SX function (phi, its Jacobian, the Hessian of mu' phi),
mapped over the points; the cheap parts are one SX function of (w, Phi); everything is assembled
with sparse products in an MX graph.  Evaluation then runs at SX speed while the NLP builds in
tens of milliseconds, instead of a symbolic Hessian of the whole expanded graph.
"""
import contextvars
import os
from contextlib import contextmanager
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.cache import compile_function
from ..errors import GHVInputError
from .assembly import assemble, final_output_objective
from .layout import parameter_symbols

#: per-point Hessians at least this large (SX instructions) get their point functions (the atoms
#: with their Jacobian, and the Hessian) compiled natively (cached on disk by their code; the
#: parameters are inputs, so once per machine and model graph).  Measured on ``ocp/reentry.toml``
#: (the Keshmiri GHV, a 34,700-instruction Hessian): 500 points' Hessian in 100 ms in CasADi's
#: virtual machine, 25-35 ms at -O0 (a 2-s compile), 8-16 ms at -O1 (15 s); the whole run 8.5 s in
#: the VM, 8.1 s at -O0 with its compile, 3.1-3.4 s with a cached build.  The shuttle (1,400) stays
#: in the VM: its whole solve takes 0.3 s.  ``GHV_CASADI_NO_COMPILE=1`` turns compilation off.
COMPILE_ABOVE_INSTRUCTIONS = 10000
#: the compiler flags of the builds at each level (:func:`compile_level`)
QUICK_FLAGS = ("-O0",)
OPTIMIZED_FLAGS = ("-O1",)
COMPILE_LEVELS = ("quick", "optimized", "off")
_LEVEL = contextvars.ContextVar("ghv_compile_level", default="quick")


@contextmanager
def compile_level(level):
    """Within the block, the NLPs built compile their per-point functions at ``level``:

    * ``'quick'`` (the default): a -O0 build now (seconds), and a -O1 build in the background that
      the next runs use (:func:`~ghv_casadi.core.cache.compile_function`'s ``upgrade``);
    * ``'optimized'``: a -O1 build now, for work that evaluates them many times (a Monte Carlo of
      optima: each sample's iterations pay for it);
    * ``'off'``: CasADi's virtual machine.

    Every level gives bit-identical results (:mod:`ghv_casadi.core.cache`): only the speed changes."""
    if level not in COMPILE_LEVELS:
        raise GHVInputError(f"compile: {level!r} is not one of {', '.join(COMPILE_LEVELS)}")
    token = _LEVEL.set(level)
    try:
        yield
    finally:
        _LEVEL.reset(token)


def _level():
    return "off" if os.environ.get("GHV_CASADI_NO_COMPILE") else _LEVEL.get()


class _AtomValues:
    """Point values as slices of atom symbols (for building g~(w, Phi))."""

    def __init__(self, tx):
        self.tx = tx
        self.phases = []          # per phase: dict with atom layout and symbols
        obj = tx.problem.objective
        for pi, lay in enumerate(tx.layouts):
            ph = lay.phase
            final_objective = final_output_objective(obj, pi, len(tx.layouts), ph.model)
            needed = sorted(set(ph.path) | set(ph.initial_outputs) | set(ph.final_outputs)
                            | ({obj.name} if obj.kind == "integral" or final_objective else set()))
            rows = {name: lay.nx + k for k, name in enumerate(needed)}
            atoms = [(int(lay.tr.with_u[k]), k) for k in range(lay.nupts)]     # (state point, control point)
            boundary = {}
            if ph.initial_outputs:
                boundary["initial"] = len(atoms)
                atoms.append((0, 0))
            if ph.final_outputs or final_objective:
                boundary["final"] = len(atoms)
                atoms.append((lay.npts - 1, lay.nupts - 1))
            nphi = lay.nx + len(needed)
            sym = ca.MX.sym(f"phi{len(self.phases)}", nphi, len(atoms))
            self.phases.append({"needed": needed, "rows": rows, "atoms": atoms, "boundary": boundary,
                                "nphi": nphi, "sym": sym})

    def points(self, pi, lay, Xu, U):
        d = self.phases[pi]
        S = d["sym"][:, :lay.nupts]
        return S[:lay.nx, :], lambda name: S[d["rows"][name], :]

    def boundary(self, pi, lay, where, x, u):
        d = self.phases[pi]
        col = d["sym"][:, d["boundary"][where]]
        return lambda name: col[d["rows"][name]]


#: the point functions already built in this process, by (model graph, parameters, outputs, scales):
#: the phases of one problem and the NLPs of one run (continuation, mesh rounds) share them, so they
#: are built, code-generated and compiled once.  Each value keeps its model graph alive, so the
#: graph's id in the key is not reused while the entry exists.
_ATOMS = {}
_ATOMS_KEEP = 32


def _atom_functions(lay, needed):
    """phi(z, p), d phi/dz (z, p), d2(mu' phi)/dz2 (z, mu, p) of one point, z = (scaled x, scaled u),
    p the model's parameters (memoised in :data:`_ATOMS`: the parameters are an input, so one set of
    functions, compiled or not, serves every parameter value: Monte Carlo samples, continuation
    steps, variants of a model)."""
    m = lay.phase.model
    key = (id(m.f), tuple(needed), np.asarray(m.states.scales, float).tobytes(),
           np.asarray(m.controls.scales, float).tobytes(), _level())
    hit = _ATOMS.get(key)
    if hit is None:
        if len(_ATOMS) >= _ATOMS_KEEP:
            _ATOMS.pop(next(iter(_ATOMS)))
        hit = _ATOMS[key] = (m.f, _build_atom_functions(lay, needed))
    return hit[1]


def _build_atom_functions(lay, needed):
    m = lay.phase.model
    nz = lay.nx + lay.nu
    z = ca.SX.sym("z", nz)
    mu = ca.SX.sym("mu", lay.nx + len(needed))
    p = ca.SX.sym("p", m.f.size1_in(2))
    x = z[:lay.nx] * ca.DM(m.states.scales)
    u = z[lay.nx:] * ca.DM(m.controls.scales)
    xdot, y = m.f(x, u, p)
    phi = ca.vertcat(xdot, *[y[m.outputs.index(n)] for n in needed])
    jac = ca.jacobian(phi, z)
    hess = ca.hessian(ca.dot(mu, phi), z)[0]
    fphi, fjac, fhess = (ca.Function("phi", [z, p], [phi]), ca.Function("jphi", [z, p], [ca.densify(jac)]),
                         ca.Function("hphi", [z, mu, p], [ca.densify(hess)]))
    level = _level()
    if level != "off" and fhess.n_instructions() >= COMPILE_ABOVE_INSTRUCTIONS:   # all three or none
        flags, upgrade = (OPTIMIZED_FLAGS, None) if level == "optimized" else (QUICK_FLAGS, OPTIMIZED_FLAGS)
        # phi with its Jacobian: IPOPT's interface differentiates the NLP graph once at set-up
        fphi = compile_function(fphi, flags, with_jacobian=True, upgrade=upgrade)
        fjac, fhess = (compile_function(f, flags, upgrade=upgrade) for f in (fjac, fhess))
    return fphi, fjac, fhess


def _scatter(values, rows, cols, shape):
    """A sparse MX matrix with ``values`` (MX column) at (rows, cols); duplicates are summed."""
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    keys = cols * shape[0] + rows                  # column-major order = CasADi's nonzero order
    uniq, nz = np.unique(keys, return_inverse=True)
    sp = ca.Sparsity.triplet(shape[0], shape[1], (uniq % shape[0]).tolist(), (uniq // shape[0]).tolist())
    A = ca.DM(ca.Sparsity.triplet(len(uniq), len(rows), nz.tolist(), list(range(len(rows)))), 1.0)
    return ca.MX(sp, ca.mtimes(A, values))


def _cheap_functions(tx, av):
    """The cheap parts, as SX-speed MX Functions of (w, Phi): g, f and their first derivatives; of
    (w, Phi, lam_f, lam_g): the second derivatives of the Lagrangian and mu = dL/dPhi; and, when the
    objective reads no point value, f and df/dw alone (else None)."""
    ws = ca.MX.sym("w", tx.nvar)                       # the cheap graph: matrix operations only
    g_t, f_t, lbg, ubg, g_info = assemble(tx.layouts, tx.problem, ws, av)
    phis = ca.vertcat(*[ca.vec(d["sym"]) for d in av.phases])
    lam_g = ca.MX.sym("lam_g", g_t.shape[0])
    lam_f = ca.MX.sym("lam_f")
    # separate Jacobians over w and Phi (one call over both is ~30x slower here)
    cheap = ca.Function("cheap", [ws, phis], [g_t, f_t, ca.jacobian(g_t, ws), ca.jacobian(g_t, phis),
                                              ca.jacobian(f_t, ws), ca.jacobian(f_t, phis)])
    objective = None
    if cheap.sparsity_out(5).nnz() == 0:
        # the objective reads no point value (a final state or time, a control-rate penalty): f and
        # its gradient from w alone, so neither evaluates the model at the points
        objective = ca.Function("objective", [ws, phis], [f_t, ca.jacobian(f_t, ws)])
    Lt = lam_f * f_t + ca.dot(lam_g, g_t)
    Lw, Lphi = ca.gradient(Lt, ws), ca.gradient(Lt, phis)
    cheap2 = ca.Function("cheap2", [ws, phis, lam_f, lam_g],
                         [ca.jacobian(Lw, ws), ca.jacobian(Lw, phis), ca.jacobian(Lphi, phis), Lphi])
    return cheap, cheap2, objective, g_t.shape[0], lbg, ubg, g_info


def _jacobian_blocks(tx, av, w, params):
    """Phi (the atoms at every point) and its block-diagonal Jacobian Phi_w as a sparse MX matrix,
    for the phases' model parameters ``params`` (one MX column a phase); records on each phase of
    ``av`` the point variables Z, its parameters and where its atoms sit."""
    phi_vals, jrows, jcols, jvals = [], [], [], []
    offset = 0
    for lay, d, P in zip(tx.layouts, av.phases, params):
        fphi, fjac, d["hess"] = _atom_functions(lay, d["needed"])
        zidx = np.array([np.concatenate([lay.ix[:, a], lay.iu[:, b]]) for a, b in d["atoms"]]).T   # nz x natoms
        n = zidx.shape[1]
        Z = ca.reshape(w[zidx.T.ravel().tolist()], zidx.shape[0], n)
        phi_vals.append(ca.vec(fphi.map(n)(Z, P)))             # P is the same at every point: broadcast
        # Jacobian blocks: rows offset + k*nphi + r, cols zidx[c, k]
        J = fjac.map(n)(Z, P)                                  # nphi x (nz n)
        jvals.append(ca.vec(J))
        nphi, nz = d["nphi"], zidx.shape[0]
        # J is nphi x (nz n), vec() runs down its columns: entry (r, k nz + c) -> row k nphi + r, col zidx[c, k]
        r, c, k = np.meshgrid(np.arange(nphi), np.arange(nz), np.arange(n), indexing="ij")
        order = np.argsort((k * nz + c) * nphi + r, axis=None)
        jrows.append((offset + k * nphi + r).ravel()[order])
        jcols.append(zidx[c, k].ravel()[order])
        d["Z"], d["P"], d["n"], d["offset"], d["zidx"] = Z, P, n, offset, zidx
        offset += nphi * n
    Phi = ca.vertcat(*phi_vals)
    Phi_w = _scatter(ca.vertcat(*jvals), np.concatenate(jrows), np.concatenate(jcols), (offset, tx.nvar))
    return Phi, Phi_w


def _hessian_blocks(tx, av, mu):
    """The sum over the points of d2(mu_k' phi)(z_k), as a sparse MX matrix (nvar x nvar)."""
    hrows, hcols, parts = [], [], []
    for d in av.phases:
        n, nphi, zidx = d["n"], d["nphi"], d["zidx"]
        M = ca.reshape(mu[d["offset"]:d["offset"] + nphi * n], nphi, n)
        H = d["hess"].map(n)(d["Z"], M, d["P"])                # nz x (nz n)
        nz = zidx.shape[0]
        # H is nz x (nz n): entry (r, k nz + c) -> (zidx[r, k], zidx[c, k])
        r, c, k = np.meshgrid(np.arange(nz), np.arange(nz), np.arange(n), indexing="ij")
        order = np.argsort((k * nz + c) * nz + r, axis=None)
        hrows.append(zidx[r, k].ravel()[order])
        hcols.append(zidx[c, k].ravel()[order])
        parts.append(ca.vec(H))
    return _scatter(ca.vertcat(*parts), np.concatenate(hrows), np.concatenate(hcols), (tx.nvar, tx.nvar))


@dataclass(frozen=True)
class _Transcribed:
    """What the derivatives need of a transcribed problem: the problem, its phases' layouts and the
    number of NLP variables (not the NLP object, which is built from them)."""

    problem: object
    layouts: list
    nvar: int


def exact_derivative_functions(problem, layouts, nvar):
    """(jac_g, hess_lag, grad_f) Functions for ``nlpsol`` (signatures nlp_jac_g, nlp_hess_l, nlp_grad_f), the MX
    variables, parameters and expressions of g and f, and the bounds and labels of g, for ``problem``
    transcribed as ``layouts`` (:func:`~.layout.layouts`) with ``nvar`` variables.  The parameters p
    are the phases' model parameters (:func:`~.layout.parameter_vector`): one NLP serves every value of them."""
    tx = _Transcribed(problem, layouts, nvar)
    av = _AtomValues(tx)
    cheap, cheap2, objective, ng, lbg, ubg, g_info = _cheap_functions(tx, av)
    w = ca.MX.sym("w", tx.nvar)
    p, phase_params = parameter_symbols(ca.MX, layouts)
    lf = ca.MX.sym("lam_f")
    lg = ca.MX.sym("lam_g", ng)
    Phi, Phi_w = _jacobian_blocks(tx, av, w, phase_params)
    g, f, gw, gphi, fw, fphi = cheap(w, Phi)
    jac_g = ca.Function("nlp_jac_g", [w, p], [g, gw + ca.mtimes(gphi, Phi_w)], ["x", "p"], ["g", "jac_g_x"])
    # the objective's gradient the same way (left to CasADi, it is a reverse sweep through the whole
    # NLP graph: the largest cost of an iteration with a large model)
    if objective is not None:              # it reads no point value: no model evaluation for f or its gradient
        f, grad = objective(w, ca.DM.zeros(cheap.sparsity_in(1)))
    else:
        grad = fw + ca.mtimes(fphi, Phi_w)
    grad_f = ca.Function("nlp_grad_f", [w, p], [f, ca.densify(grad.T)], ["x", "p"],
                         ["f", "grad_f_x"])            # dense: IPOPT reads every entry
    Lww, LwPhi, LPhiPhi, mu = cheap2(w, Phi, lf, lg)
    cross = ca.mtimes(LwPhi, Phi_w)
    H = Lww + cross + cross.T + ca.mtimes(ca.mtimes(Phi_w.T, LPhiPhi), Phi_w) + _hessian_blocks(tx, av, mu)
    hess = ca.Function("nlp_hess_l", [w, p, lf, lg], [ca.triu(H)], ["x", "p", "lam_f", "lam_g"],
                       ["triu_hess_gamma_x_x"])
    return jac_g, hess, grad_f, w, p, g, f, lbg, ubg, g_info
