"""The transcribed problem as expressions: the constraints g, the objective f, their bounds and
labels (:func:`assemble`), for the model's values at the points (:class:`ModelValues`) or symbols
standing for them (:mod:`.derivatives`), and the control-rate penalty (:func:`rate_penalty`).

Both :mod:`.nlp` (the NLP IPOPT solves) and :mod:`.derivatives` (its exact derivatives assembled
from per-point blocks) build on this module, which imports neither: no import cycle.
"""
import casadi as ca
import numpy as np


def assemble(layouts, problem, w, values):
    """The constraints g, the objective f and the bounds and labels of g of the transcribed
    ``problem``, for the variables ``w`` (scaled, laid out as ``layouts``).

    ``values`` supplies the dynamics and outputs at the points (:class:`ModelValues`: the model
    itself; or symbols standing for them, :mod:`.derivatives`).  Returns (g, f, lbg, ubg, labels),
    a label ``((phase, kind, name), node)`` per constraint.
    """
    acc = ([], [], [], [])          # g, lbg, ubg and a (phase, kind, name) label per constraint
    J = 0.0
    obj = problem.objective
    for pi, lay in enumerate(layouts):
        ph, m, t = lay.phase, lay.phase.model, lay.tr
        sx, su = m.states.scales, m.controls.scales
        X = ca.reshape(w[lay.ix.T.ravel()], lay.nx, lay.npts) * ca.repmat(ca.DM(sx), 1, lay.npts)
        U = ca.reshape(w[lay.iu.T.ravel()], lay.nu, lay.nupts) * ca.repmat(ca.DM(su), 1, lay.nupts)
        t0 = w[lay.it0] * lay.t_scale
        tf = w[lay.itf] * lay.t_scale
        T = tf - t0
        F, Y = values.points(pi, lay, X[:, t.with_u.tolist()], U)
        D = t.defects(X, F, T)
        D = D / ca.repmat(ca.DM(np.tile(sx, D.shape[0] // lay.nx)), 1, D.shape[1])
        _add(acc, ca.vec(D), 0.0, 0.0, (pi, "defects", None))
        for name, (lo, hi) in ph.path.items():
            sc = m.outputs[name].scale
            _add(acc, Y(name).T / sc, lo / sc, hi / sc, (pi, "path", name))
        ends = (("initial", ph.initial_outputs, 0, 0), ("final", ph.final_outputs, lay.npts - 1, lay.nupts - 1))
        for where, names, kx, ku in ends:
            if not names:
                continue
            yb = values.boundary(pi, lay, where, X[:, kx], U[:, ku])
            for name, (lo, hi) in names.items():
                sc = m.outputs[name].scale
                _add(acc, yb(name) / sc, lo / sc, hi / sc, (pi, f"{where} output", name))
        _add(acc, T / lay.t_scale, 1e-6, np.inf, (pi, "duration", None))
        if obj.kind == "integral":
            J = J + ca.dot(ca.DM(t.quadrature()), Y(obj.name).T) * T
        if final_output_objective(obj, pi, len(layouts), m):
            yb = values.boundary(pi, lay, "final", X[:, -1], U[:, -1])
            J = J + yb(obj.name) / m.outputs[obj.name].scale
        elif pi == (obj.phase % len(layouts)) and obj.kind == "final":
            i = m.states.index(obj.name)
            J = J + X[i, -1] / sx[i]
        if pi > 0:   # continuity with the previous phase
            prev = layouts[pi - 1]
            pm = prev.phase.model
            for i, name in enumerate(m.states.names):
                if name in pm.states:
                    k = pm.states.index(name)
                    drop = -np.inf if name in (problem.jettison or ()) else 0.0      # may fall, never rise
                    _add(acc, (w[lay.ix[i, 0]] * sx[i] - w[prev.ix[k, -1]] * pm.states.scales[k]) / sx[i],
                         drop, 0.0, (pi, "link", name))
            _add(acc, t0 / lay.t_scale - w[prev.itf] * prev.t_scale / lay.t_scale, 0.0, 0.0, (pi, "link", "time"))
            for name in problem.link_controls or ():
                if name in m.controls and name in pm.controls:
                    i, k = m.controls.index(name), pm.controls.index(name)
                    _add(acc, (w[lay.iu[i, 0]] * su[i] - w[prev.iu[k, -1]] * pm.controls.scales[k]) / su[i],
                         0.0, 0.0, (pi, "control link", name))
    if obj.kind == "final_time":
        J = w[layouts[-1].itf]
    J = J if obj.sense == "min" else -J
    if obj.rate_penalty:
        J = J + rate_penalty(layouts, obj.rate_penalty, w)
    g, lbg, ubg, info = acc
    return ca.vertcat(*g), J, np.concatenate(lbg), np.concatenate(ubg), info


def final_output_objective(objective, pi, nphases, model):
    """Whether ``objective`` is an output (not a state) of ``model`` at the end of phase ``pi``."""
    return (objective.kind == "final" and pi == objective.phase % nphases and objective.name not in model.states
            and objective.name in model.outputs)


def rate_penalty(layouts, weights, w):
    """The control-rate penalty of :attr:`.problem.Objective.rate_penalty` for the variables ``w``
    (symbolic or numeric): per phase and named control, weight * sum (du_k)^2 / dtau_k over
    consecutive control points, u scaled (the NLP's own variables), tau the normalised time."""
    P = 0.0
    for lay in layouts:
        names = lay.phase.model.controls.names
        dtau = np.diff(lay.tr.tau_x[lay.tr.with_u])
        if not len(dtau):
            continue
        for name, c in weights.items():
            if name not in names or c == 0:
                continue
            row = lay.iu[names.index(name)]
            du = w[row[1:].tolist()] - w[row[:-1].tolist()]
            P = P + c * ca.dot(du * du, ca.DM(1.0 / dtau))
    return P


def _add(acc, expr, lo, hi, info):
    g, lbg, ubg, labels = acc
    n = expr.shape[0]
    g.append(expr)
    lbg.append(np.broadcast_to(np.asarray(lo, float), (n,)).copy())
    ubg.append(np.broadcast_to(np.asarray(hi, float), (n,)).copy())
    labels.extend([(info, k) for k in range(n)])


class ModelValues:
    """Dynamics and outputs at the points from the model (one ``Function.map`` per phase), for the
    phases' model parameters ``params`` (one column a phase: numbers or the NLP's parameter symbols)."""

    def __init__(self, params):
        self.params = params

    def points(self, pi, lay, Xu, U):
        m = lay.phase.model
        F, Y = m.f.map(lay.nupts)(Xu, U, self.params[pi])      # the same parameters at every point: broadcast
        return F, lambda name: Y[m.outputs.index(name), :]

    def boundary(self, pi, lay, where, x, u):
        m = lay.phase.model
        y = m.f(x, u, self.params[pi])[1]
        return lambda name: y[m.outputs.index(name)]
