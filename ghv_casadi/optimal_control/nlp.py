"""Transcribe a :class:`~.problem.Problem` into one sparse NLP and solve it with IPOPT.

Variables are scaled by the signal table's nominal scales and laid out by :mod:`.layout`; state
and control bounds, fixed and bounded boundary conditions are native variable bounds; defects, path
constraints and phase links are constraints, built by :func:`assemble` from the point values.  The
dynamics at all points of a phase are evaluated by one ``Function.map`` call, and by default IPOPT
gets exact derivatives assembled from per-point blocks (:mod:`.derivatives`).
"""
import time

import casadi as ca
import numpy as np

from ..core.interrupt import check, in_solver, watch
from ..core.progress import ProgressEvent, close, reporter
from ..core.stop import StopCallback
from ..errors import GHVInputError
from .assembly import ModelValues, assemble, rate_penalty
from .layout import constraint_violation, layouts, parameter_symbols, parameter_vector
from .solution import Solution
from .transcription import TRANSCRIPTIONS


class OCPError(GHVInputError):
    """The NLP did not converge; ``report`` names the violated constraints, the active bounds and the
    IPOPT status; ``solution`` is the last iterate (marked as not converged)."""

    def __init__(self, report, solution):
        self.report, self.solution = report, solution
        super().__init__(f"optimisation failed ({report['status']}): " + "; ".join(report["violations"][:3]))


class _Progress(StopCallback):
    """IPOPT iteration callback: an ``'iteration'`` :class:`~ghv_casadi.core.progress.ProgressEvent`
    every 5 iterations to ``progress`` (anything :func:`~ghv_casadi.core.progress.reporter` takes;
    None: none), and the stop when a signal is pending (:class:`~ghv_casadi.core.stop.StopCallback`)."""

    def __init__(self, nx, ng, lbg, ubg, progress=None):
        self.lbg, self.ubg = lbg, ubg
        self.start(progress)
        StopCallback.__init__(self, nx, ng, "progress")

    def start(self, progress):
        """Begin a solve (the callback of a kept solver serves every solve of it)."""
        self.k, self.t0 = 0, time.perf_counter()
        self.emit = None if progress in (None, False) else reporter(progress, every_s=0.0)

    def report(self, arg):
        if self.emit is not None and self.k % 5 == 0:
            g = np.asarray(arg[ca.nlpsol_out().index("g")]).ravel()
            viol = float(constraint_violation(g, self.lbg, self.ubg).max()) if g.size else 0.0
            f = float(arg[ca.nlpsol_out().index("f")])
            wall = time.perf_counter() - self.t0
            self.emit(ProgressEvent("iteration", f"  IPOPT iteration {self.k:4d}  objective {f: .6e}  max violation "
                                    f"{viol:.2e}  ({wall:.1f} s)", self.k, None,
                                    data={"objective": f, "max_violation": viol, "wall_s": wall}))
        self.k += 1
        return [0]

    def close(self):
        if self.emit is not None:
            close(self.emit)


#: the largest NLP built unless told otherwise (``allow_large``): variables (states and controls at
#: every point); the GHV ascent on 400 nodes has 4,400 and solves in seconds
MAX_VARIABLES = 200_000


def variable_count(problem):
    """The number of NLP variables ``problem`` will have, computed without building anything."""
    n = 0
    for ph in problem.phases:
        points = TRANSCRIPTIONS[ph.transcription].point_count(int(ph.intervals), ph.degree)
        n += (len(ph.model.states) + len(ph.model.controls)) * points + 2
    return n


def check_size(problem, allow_large=False, override="allow_large"):
    """Refuse a problem whose NLP would have more than :data:`MAX_VARIABLES` variables, before anything
    is built (``override`` names the way to lift the limit in the message)."""
    n = variable_count(problem)
    if n > MAX_VARIABLES and not allow_large:
        raise GHVInputError(f"intervals: the NLP would have {n:,} variables, more than the limit of "
                            f"{MAX_VARIABLES:,} (fewer intervals, or {override})")


def check_ipopt_options(options):
    """Refuse unknown IPOPT options and values of the wrong type, by name: ``GHVInputError("name: reason")``."""
    x = ca.SX.sym("x")
    for name, value in options.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise GHVInputError(f"{name}: expected a number or a string, got {value!r}")
        try:
            ca.nlpsol("check", "ipopt", {"x": x, "f": x * x}, {"ipopt.print_level": 0, "print_time": False,
                                                                "ipopt.sb": "yes", f"ipopt.{name}": value})
        except RuntimeError as exc:
            text = str(exc)
            if "No such IPOPT option" in text:
                raise GHVInputError(f"{name}: no such IPOPT option") from None
            if "type mismatch" in text:
                want = "an integer" if "is_int" in text else "a number" if "is_double" in text else "a string"
                raise GHVInputError(f"{name}: IPOPT wants {want}, got {value!r}") from None
            raise GHVInputError(f"{name}: refused by IPOPT ({text.splitlines()[-1][:120]})") from None


#: IPOPT options of every trajectory solve (a problem's own ``[ipopt]`` options win):
#: ``mumps_permuting_scaling = 0`` (MUMPS' ICNTL(6): no maximum-matching column permutation and
#: scaling, IPOPT's default 7 chooses one; IPOPT options reference, coin-or.github.io/Ipopt/OPTIONS.html).
#: With it, MUMPS stops delaying the defect pivots into a dense root front on the GHV's KKT
#: systems: measured (single runs of the new tree with and without it, one machine)
#: ``reentry_untrimmed.toml`` 21.5-28.8 s -> 3.0-3.9 s, ``reentry_full.toml`` 17.8 -> 6.8-9.6 s, the
#: cold 201-node untrimmed glide 14 s (without it the run was stopped at 600 s on a loaded machine;
#: 64 s before this change on a quiet one), the slow Monte Carlo samples 300-800 ms -> 20 ms an
#: iteration; the same
#: optima to 1e-9, the shuttle, ``reentry.toml`` and ``ascent.toml`` within the timing noise;
#: ``ascent_full.toml`` ~20 % slower, so its file sets 7 back.
SOLVER_DEFAULTS = {"ipopt.mumps_permuting_scaling": 0}

#: IPOPT options of a solve that starts from carried-over multipliers (``solve(lam=...)``): begin
#: near the earlier solution's barrier parameter and keep the start close to the bounds, where the
#: earlier solution's active constraints put it (a problem's own ipopt options still win).
WARM_START_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-4,
                      "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6,
                      "ipopt.warm_start_slack_bound_push": 1e-6}


#: the IPOPT solvers (one per set of options) a :class:`CollocationNLP` keeps for its next solves
_SOLVERS_KEEP = 4


class CollocationNLP:
    """The NLP of a problem: build once, solve (with warm starts), and read solutions back.

    The phases' model parameters are the NLP's parameters (:func:`~.layout.parameter_vector`), and
    each IPOPT solver built is kept (one per set of options): a problem that differs from the
    built one only in its parameters and its variable bounds (a Monte Carlo sample, a continuation
    step: :meth:`solve`'s ``problem``) is solved by the same NLP, with nothing rebuilt.

    ``allow_large`` lifts the :data:`MAX_VARIABLES` limit. ``symbolic='exact'`` (default) hands
    IPOPT the Jacobian and Lagrangian Hessian assembled from per-point blocks (:mod:`.derivatives`);
    ``'MX'`` keeps the dynamics as one mapped SX Function in an MX graph and lets CasADi
    differentiate it (fast to build, ~1.5x slower per iteration); ``'SX'`` expands everything and
    builds the exact Hessian symbolically (0.67 s for the shuttle at 100 Hermite-Simpson intervals).
    """

    def __init__(self, problem, symbolic="exact", allow_large=False):
        if symbolic not in ("exact", "MX", "SX"):
            raise GHVInputError(f"symbolic: {symbolic!r} is not 'exact', 'MX' or 'SX'")
        check_size(problem, allow_large)
        self.problem = problem
        self.symbolic = symbolic
        self.layouts, self.nvar = layouts(problem)
        self._build()

    # ----------------------------------------------------------------------------- NLP
    def _build(self):
        self.derivative_options = {}
        self._solvers, self._callback = {}, None
        if self.symbolic == "exact":
            from .derivatives import exact_derivative_functions
            jac_g, hess, grad_f, w, p, g, f, self.lbg, self.ubg, self.g_info = exact_derivative_functions(
                self.problem, self.layouts, self.nvar)
            self.g, self.f = g, f
            self.derivative_options = {"jac_g": jac_g, "hess_lag": hess, "grad_f": grad_f}
        else:
            sym = ca.MX if self.symbolic == "MX" else ca.SX
            w = sym.sym("w", self.nvar)
            p, phase_params = parameter_symbols(sym, self.layouts)
            self.g, self.f, self.lbg, self.ubg, self.g_info = assemble(self.layouts, self.problem, w,
                                                                       ModelValues(phase_params))
        self.w, self.p = w, p
        self.nlp = {"x": w, "p": p, "f": self.f, "g": self.g}

    def check_same(self, problem):
        """Refuse (GHVInputError) a ``problem`` this NLP does not represent: one that differs from the
        built one in anything but its phases' model parameters, state and control bounds, boundary
        conditions on the states and time bounds (the NLP's parameters and native bounds)."""
        a, b = self.problem, problem
        if b is a:
            return
        if len(a.phases) != len(b.phases) or a.objective != b.objective or a.link_controls != b.link_controls \
                or a.jettison != b.jettison:
            raise GHVInputError("problem: its phases or objective differ from the NLP's (build a new CollocationNLP)")
        new_layouts, nvar = layouts(b)
        for pi, (pa, pb, la, lb) in enumerate(zip(a.phases, b.phases, self.layouts, new_layouts)):
            same = (pa.model is pb.model and pa.transcription == pb.transcription and pa.degree == pb.degree
                    and np.array_equal(pa.mesh, pb.mesh) and pa.path == pb.path
                    and pa.initial_outputs == pb.initial_outputs and pa.final_outputs == pb.final_outputs
                    and np.shape(pa.params) == np.shape(pb.params) and la.t_scale == lb.t_scale)
            if not same:
                raise GHVInputError(f"problem: phase {pi} ({pb.name}) differs from the NLP's in more than its "
                                    "parameters and bounds (build a new CollocationNLP)")
        if nvar != self.nvar:
            raise GHVInputError("problem: its NLP would have other variables (build a new CollocationNLP)")

    def bounds(self, problem=None):
        """(lbw, ubw): the native bounds of the scaled variables (signal bounds, phase bounds, boundary
        conditions, phase times) of ``problem`` (default the built one; see :meth:`check_same`)."""
        problem = self.problem if problem is None else problem
        lbw = np.full(self.nvar, -np.inf)
        ubw = np.full(self.nvar, np.inf)
        for lay, ph in zip(self.layouts, problem.phases):
            m = ph.model
            slo, shi = ph.bounds("states")
            clo, chi = ph.bounds("controls")
            sx, su = m.states.scales, m.controls.scales
            for i in range(lay.nx):
                lbw[lay.ix[i]], ubw[lay.ix[i]] = slo[i] / sx[i], shi[i] / sx[i]
            for i in range(lay.nu):
                lbw[lay.iu[i]], ubw[lay.iu[i]] = clo[i] / su[i], chi[i] / su[i]
            for where, col in (("initial", 0), ("final", -1)):
                for name, (lo, hi) in getattr(ph, where).items():
                    i = m.states.index(name)
                    k = lay.ix[i, col]
                    lbw[k], ubw[k] = max(lbw[k], lo / sx[i]), min(ubw[k], hi / sx[i])
            lbw[lay.it0], ubw[lay.it0] = ph.initial_time_s[0] / lay.t_scale, ph.initial_time_s[1] / lay.t_scale
            lbw[lay.itf], ubw[lay.itf] = ph.final_time_s[0] / lay.t_scale, ph.final_time_s[1] / lay.t_scale
        bad = np.flatnonzero(lbw > ubw + 1e-12)
        if bad.size:
            raise GHVInputError(f"bounds: lower > upper for variable {self._name(bad[0])}")
        return lbw, ubw

    def _name(self, k):
        for pi, lay in enumerate(self.layouts):
            m = lay.phase.model
            hit = np.argwhere(lay.ix == k)
            if hit.size:
                return f"phase {pi} ({lay.phase.name}) state {m.states.names[hit[0][0]]} at point {hit[0][1]}"
            hit = np.argwhere(lay.iu == k)
            if hit.size:
                return f"phase {pi} ({lay.phase.name}) control {m.controls.names[hit[0][0]]} at point {hit[0][1]}"
            if k == lay.it0:
                return f"phase {pi} ({lay.phase.name}) initial time"
            if k == lay.itf:
                return f"phase {pi} ({lay.phase.name}) final time"
        return f"variable {k}"

    # ----------------------------------------------------------------------------- guesses
    def default_guess(self):
        """Linear state histories between the initial and final guesses (or bounds), constant controls."""
        w0 = np.zeros(self.nvar)
        for lay in self.layouts:
            ph, m = lay.phase, lay.phase.model
            g = ph.guess
            slo, shi = ph.bounds("states")
            traj = g.get("trajectory")
            t_f = g.get("final_time_s", float(traj.t[-1]) if traj else _mid(*ph.final_time_s, 1000.0))
            t_0 = g.get("initial_time_s", float(traj.t[0]) if traj and ph.initial_time_s[0] < ph.initial_time_s[1]
                        else _mid(*ph.initial_time_s, 0.0))
            tau = lay.tr.tau_x
            tu = tau[lay.tr.with_u]
            xs = traj.at(tau, "states") if traj else {}
            us = traj.at(tu, "controls") if traj else {}
            named = set(g.get("initial", {})) | set(g.get("final", {}))
            for i, name in enumerate(m.states.names):
                if name in xs and name not in named:           # the trajectory's history
                    w0[lay.ix[i]] = xs[name] / m.states.scales[i]
                    continue
                a = g.get("initial", {}).get(name, _mid(*ph.initial.get(name, (slo[i], shi[i])), m.states[name].scale))
                b = g.get("final", {}).get(name, _mid(*ph.final.get(name, (a, a)), a))
                w0[lay.ix[i]] = (a + (b - a) * tau) / m.states.scales[i]
            clo, chi = ph.bounds("controls")
            for i, name in enumerate(m.controls.names):
                if name in us and name not in g.get("controls", {}):
                    w0[lay.iu[i]] = np.clip(us[name], clo[i], chi[i]) / m.controls.scales[i]
                    continue
                v = g.get("controls", {}).get(name, _mid(clo[i], chi[i], 0.0))
                a, b = (v, v) if np.isscalar(v) else v
                w0[lay.iu[i]] = (a + (b - a) * tu) / m.controls.scales[i]
            w0[lay.it0], w0[lay.itf] = t_0 / lay.t_scale, t_f / lay.t_scale
        return w0

    def guess_from(self, solution):
        """Initial point interpolated from an earlier (e.g. coarser) solution of the same phases."""
        w0 = np.zeros(self.nvar)
        for lay, ps in zip(self.layouts, solution.phases):
            m = lay.phase.model
            t0, tf = ps.t[0], ps.t[-1]
            tx = t0 + (tf - t0) * lay.tr.tau_x
            xs, us = ps.sample(tx)
            w0[lay.ix] = (xs / m.states.scales[:, None])
            w0[lay.iu] = (us[:, lay.tr.with_u] / m.controls.scales[:, None])
            w0[lay.it0], w0[lay.itf] = t0 / lay.t_scale, tf / lay.t_scale
        return w0

    def multipliers_from(self, solution):
        """(lam_x, lam_g) carried over from an earlier solution of the same phases on other meshes
        (a mesh-refinement round, a continuation stage), or None if it has none or its constraints
        differ in kind.

        Multipliers of constraints that hold along the phase (variable bounds at the points, path
        constraints) approximate a density times the points' share of the phase, so their density
        (multiplier / quadrature weight) is interpolated in normalised time and multiplied by the
        new points' weights; defect multipliers approximate the costate and are interpolated as
        such (:meth:`~.transcription.Transcription.defect_layout`); the bounds of the end points
        (the boundary conditions) and the boundary, link and duration constraints are taken over
        one for one.
        """
        if solution.lam is None or solution.g_labels is None or len(solution.phases) != len(self.layouts):
            return None
        old_lays, nold = layouts(solution.problem)
        lam_x_old, lam_g_old = (np.asarray(v, float).ravel() for v in solution.lam)
        if nold != len(lam_x_old):
            return None
        lam_x = np.zeros(self.nvar)
        for new, old in zip(self.layouts, old_lays):
            if (new.nx, new.nu) != (old.nx, old.nu):
                return None
            pairs = ((new.ix, old.ix, _state_weights(new.tr), _state_weights(old.tr)),
                     (new.iu, old.iu, _control_weights(new.tr), _control_weights(old.tr)))
            for idx_new, idx_old, (tn, wn), (to, wo) in pairs:
                for i in range(idx_new.shape[0]):
                    v = lam_x_old[idx_old[i]]
                    # the end points carry the boundary conditions (point multipliers): one for one
                    lam_x[idx_new[i]] = np.interp(tn, to[1:-1], v[1:-1] / wo[1:-1]) * wn if len(to) > 2 else 0.0
                    lam_x[idx_new[i][[0, -1]]] = v[[0, -1]]
            for k in ("it0", "itf"):
                lam_x[getattr(new, k)] = lam_x_old[getattr(old, k)]
        groups_old = _groups(solution.g_labels)
        groups_new = _groups(self.g_info)
        if groups_old.keys() != groups_new.keys():
            return None
        lam_g = np.zeros(len(self.g_info))
        for key, rows in groups_new.items():
            rows_old = groups_old[key]
            pi, kind, _ = key
            new, old = self.layouts[pi], old_lays[pi]
            v = lam_g_old[rows_old]
            if kind == "defects":
                (tn, hn, pn), (to, ho, _) = new.tr.defect_layout(new.nx), old.tr.defect_layout(old.nx)
                if len(rows) != len(tn) * len(pn) or len(rows_old) != len(to) * len(pn):
                    return None
                V = v.reshape(len(to), -1).T                               # rows x columns (vec order)
                out = np.array([np.interp(tn, to, V[r] / ho ** pn[r]) * hn ** pn[r] for r in range(V.shape[0])])
                lam_g[rows] = out.T.ravel()
            elif kind == "path":
                (tn, wn), (to, wo) = _control_weights(new.tr), _control_weights(old.tr)
                lam_g[rows] = np.interp(tn, to, v / wo) * wn
            elif len(rows) == len(rows_old):
                lam_g[rows] = v
            else:
                return None
        return lam_x, lam_g

    # ----------------------------------------------------------------------------- solving
    def _solver(self, opts):
        """The IPOPT solver with ``opts`` (built on first use, then kept: :data:`_SOLVERS_KEEP`)."""
        key = tuple(sorted(opts.items()))
        if key not in self._solvers:
            if self._callback is None:
                # always a callback: it stops IPOPT at the next iteration once Ctrl-C or SIGTERM is pending
                self._callback = _Progress(self.nvar, self.g.shape[0], self.lbg, self.ubg)
            if len(self._solvers) >= _SOLVERS_KEEP:
                self._solvers.pop(next(iter(self._solvers)))
            self._solvers[key] = ca.nlpsol("ocp", "ipopt", self.nlp, {**opts, "iteration_callback": self._callback,
                                                                      **self.derivative_options})
        return self._solvers[key]

    def solve(self, w0=None, progress=None, max_iter=3000, tol=1e-8, lam=None, problem=None):
        """Solve; returns :class:`~.solution.Solution` or raises :class:`OCPError`.

        ``problem``: solve that problem instead of the built one, when it differs from it only in
        what the NLP takes as parameters and bounds (:meth:`check_same`; e.g. a Monte Carlo sample):
        nothing is rebuilt.  ``w0`` is the scaled start (default :meth:`default_guess`), ``lam``
        (lam_x, lam_g) multipliers to warm-start from (:data:`WARM_START_OPTIONS`)."""
        problem = self.problem if problem is None else problem
        self.check_same(problem)
        lbw, ubw = self.bounds(problem)
        w0 = self.default_guess() if w0 is None else w0
        w0 = np.clip(w0, lbw, ubw)
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": max_iter,
                "ipopt.tol": tol, "ipopt.mu_strategy": "adaptive", "ipopt.nlp_scaling_method": "gradient-based",
                **SOLVER_DEFAULTS, **(WARM_START_OPTIONS if lam is not None else {}),
                **{f"ipopt.{k}": v for k, v in problem.ipopt_options.items()}}
        t0 = time.perf_counter()
        solver = self._solver(opts)
        build = time.perf_counter() - t0
        cb = self._callback
        cb.start(progress)
        args = {"x0": w0, "p": parameter_vector(problem), "lbx": lbw, "ubx": ubw, "lbg": self.lbg, "ubg": self.ubg}
        if lam is not None:
            args.update(lam_x0=lam[0], lam_g0=lam[1])
        t1 = time.perf_counter()
        with watch(), in_solver():
            sol = solver(**args)
        wall = time.perf_counter() - t1
        cb.close()
        stats = solver.stats()
        w = np.asarray(sol["x"]).ravel()
        g = np.asarray(sol["g"]).ravel()
        penalty = float(rate_penalty(self.layouts, problem.objective.rate_penalty, ca.DM(w)))
        result = Solution.from_vector(problem, self.layouts, w, constraint_violation(g, self.lbg, self.ubg),
                                      float(sol["f"]) - penalty, stats, wall, build,
                                      (np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel()))
        result.g_labels, result.rate_penalty = self.g_info, penalty
        check(f"at IPOPT iteration {result.iterations}", partial=result)     # Ctrl-C is not "infeasible"
        if not result.converged:
            raise OCPError(self.report(w, g, stats, lbw, ubw), result)
        return result

    def report(self, w, g, stats, lbw, ubw):
        """Violated constraints (by name and node), active bounds and the IPOPT status."""
        viol = constraint_violation(g, self.lbg, self.ubg)
        order = np.argsort(-viol)
        out = []
        for k in order[:10]:
            if viol[k] <= 1e-6:
                break
            (pi, kind, name), node = self.g_info[k]
            lay = self.layouts[pi]
            what = {"defects": "dynamics defect", "path": f"path constraint {name}", "link": f"phase link {name}",
                    "control link": f"phase link of the control {name}",
                    "duration": "phase duration > 0", "initial output": f"initial {name}",
                    "final output": f"final {name}"}[kind]
            out.append(f"phase {pi} ({lay.phase.name}): {what} at node {node}: violated by {viol[k]:.3g} (scaled)")
        active = []
        for k in range(self.nvar):
            if lbw[k] < ubw[k] and (abs(w[k] - lbw[k]) < 1e-7 or abs(w[k] - ubw[k]) < 1e-7):
                active.append(self._name(k))
        return {"status": stats["return_status"], "iterations": int(stats["iter_count"]),
                "max_violation": float(viol.max()) if viol.size else 0.0, "violations": out or ["none above 1e-6"],
                "active_bounds": active[:20], "active_bound_count": len(active)}


def _control_weights(t):
    """(tau, quadrature weight) of a transcription's control points."""
    return t.tau_x[t.with_u], t.quadrature()


def _state_weights(t):
    """(tau, weight) of a transcription's state points: its quadrature weights where the state and
    control points coincide, else half the distance between each point's neighbours."""
    if len(t.with_u) == len(t.tau_x):
        return t.tau_x, t.quadrature()
    d = np.diff(t.tau_x)
    return t.tau_x, 0.5 * (np.concatenate([[0.0], d]) + np.concatenate([d, [0.0]]))


def _groups(labels):
    """The constraint rows of each (phase, kind, name) label, in order."""
    out = {}
    for row, (key, _) in enumerate(labels):
        out.setdefault(key, []).append(row)
    return out


def _mid(lo, hi, default):
    lo, hi = float(lo), float(hi)
    if np.isfinite(lo) and np.isfinite(hi):
        return 0.5 * (lo + hi)
    if np.isfinite(lo):
        return lo if default < lo else default
    if np.isfinite(hi):
        return hi if default > hi else default
    return default


def solve(problem, guess=None, progress=None, **kw):
    """Transcribe and solve ``problem``; ``guess`` may be an earlier :class:`~.solution.Solution`."""
    t = CollocationNLP(problem)
    w0 = t.guess_from(guess) if guess is not None else None
    return t.solve(w0, progress=progress, **kw)
