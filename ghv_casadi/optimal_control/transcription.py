"""Direct transcriptions of a phase: trapezoidal, Hermite-Simpson (separated), Legendre-Gauss-Radau.

Each transcription is one class that owns everything specific to it: its state and control points
on the phase's mesh (in normalised time tau in [0, 1]), the defect constraints and quadrature
weights for symbolic point values, its order of accuracy (for mesh refinement), which points
belong to a mesh interval, how many variable points a mesh gives it, and how the solution is
interpolated between them.  A new transcription is one subclass with a ``name``: defining it
registers it in :data:`TRANSCRIPTIONS`, which the problem check, the NLP size check, the problem
file and the command line's ``--transcription`` read (no other file names a transcription).

References: Betts, *Practical Methods* (2010) sec. 4.5 (trapezoidal, separated
Hermite-Simpson); Garg et al., Automatica 46 (2010) and the CasADi direct-collocation example
(Radau points, Lagrange-polynomial differentiation).
"""
import casadi as ca
import numpy as np

from ..core.registry import register


def lagrange(tnodes, values, t):
    """Evaluate the Lagrange polynomial through (tnodes, values[:, j]) at the times t."""
    out = np.zeros((values.shape[0], len(t)))
    for j, tj in enumerate(tnodes):
        L = np.ones_like(t)
        for k, tk in enumerate(tnodes):
            if k != j:
                L *= (t - tk) / (tj - tk)
        out += values[:, j:j + 1] * L
    return out


#: the transcriptions by name, filled as each subclass with a ``name`` is defined
TRANSCRIPTIONS = {}


class Transcription:
    """Base: ``tau_x`` (the state points in normalised time) and ``with_u`` (the indices of the
    state points that carry the controls, in control order).

    Subclasses set ``name`` (which registers them in :data:`TRANSCRIPTIONS`) and ``order`` (the
    order of accuracy of the state between nodes), and implement :meth:`defects`,
    :meth:`quadrature`, :meth:`interval_points` and :meth:`point_count`; one that takes more than
    the mesh from its phase (e.g. a degree) overrides :meth:`from_phase`.
    """

    name = ""
    order = 1

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("name"):
            register(TRANSCRIPTIONS, cls.name, cls, "transcription")

    def __init__(self, mesh):
        self.mesh = np.asarray(mesh, float)
        self.N = len(self.mesh) - 1
        self.h = np.diff(self.mesh)

    @classmethod
    def from_phase(cls, phase):
        """The transcription of a :class:`~.problem.Phase` (its mesh; a subclass may read more)."""
        return cls(phase.mesh)

    @staticmethod
    def point_count(intervals, degree):
        """The number of state points on ``intervals`` mesh intervals (``degree``: the phase's
        collocation degree, for the transcriptions that have one), without building anything."""
        raise NotImplementedError

    def interval_points(self, k):
        """(state point indices, control point indices) of mesh interval ``k``."""
        raise NotImplementedError

    def defect_layout(self, nx):
        """Where the columns of :meth:`defects` sit and how their multipliers scale, for carrying
        multipliers over to another mesh: (tau of each column, its width in tau, the power of that
        width that each of its rows' multipliers scales with).  Here: one column a mesh interval,
        at its middle, whose multipliers approximate the costate (power 0)."""
        return 0.5 * (self.mesh[:-1] + self.mesh[1:]), self.h, np.zeros(nx)

    def interpolate(self, t_x, x, t_u, u, times):
        """States and controls at ``times`` from their values at the state points (times ``t_x``) and
        control points (``t_u``): per interval, the Lagrange polynomial through that interval's points."""
        times = np.asarray(times, float)
        t0, tf = t_x[0], t_x[-1]
        tau = (times - t0) / (tf - t0) if tf > t0 else np.zeros_like(times)
        k_of = np.clip(np.searchsorted(self.mesh, tau, side="right") - 1, 0, self.N - 1)
        X = np.zeros((x.shape[0], len(times)))
        U = np.zeros((u.shape[0], len(times)))
        for k in np.unique(k_of):
            sel = k_of == k
            ix, iu = self.interval_points(k)
            X[:, sel] = lagrange(t_x[ix], x[:, ix], times[sel])
            U[:, sel] = lagrange(t_u[iu], u[:, iu], times[sel]) if len(iu) > 1 else u[:, iu]
        return X, U


class Trapezoidal(Transcription):
    """States and controls at the N+1 mesh points; x_{k+1} - x_k = h/2 (f_k + f_{k+1})."""

    name = "trapezoidal"
    order = 2

    def __init__(self, mesh):
        super().__init__(mesh)
        self.tau_x = self.mesh.copy()
        self.with_u = np.arange(len(self.tau_x))

    def interval_points(self, k):
        return [k, k + 1], [k, k + 1]

    @staticmethod
    def point_count(intervals, degree):
        return intervals + 1

    def defects(self, X, F, T):
        """X, F: nx x points (states and their time derivatives at the control-carrying points); T = duration."""
        h = ca.DM(self.h).T * T
        return X[:, 1:] - X[:, :-1] - 0.5 * (F[:, :-1] + F[:, 1:]) * ca.repmat(h, X.shape[0], 1)

    def quadrature(self):
        w = np.zeros(len(self.tau_x))
        w[:-1] += self.h / 2
        w[1:] += self.h / 2
        return w


class HermiteSimpson(Transcription):
    """States and controls at the mesh points and interval midpoints (separated form):
    x_m = (x_k + x_{k+1})/2 + h/8 (f_k - f_{k+1}),  x_{k+1} - x_k = h/6 (f_k + 4 f_m + f_{k+1})."""

    name = "hermite_simpson"
    order = 4

    def interval_points(self, k):
        ix = [2 * k, 2 * k + 1, 2 * k + 2]
        return ix, ix

    @staticmethod
    def point_count(intervals, degree):
        return 2 * intervals + 1

    def __init__(self, mesh):
        super().__init__(mesh)
        mid = 0.5 * (self.mesh[:-1] + self.mesh[1:])
        tau = np.empty(2 * self.N + 1)
        tau[0::2] = self.mesh
        tau[1::2] = mid
        self.tau_x = tau
        self.with_u = np.arange(len(tau))

    def defects(self, X, F, T):
        nx = X.shape[0]
        h = ca.repmat(ca.DM(self.h).T * T, nx, 1)
        Xk, Xm, Xk1 = X[:, 0:-1:2], X[:, 1::2], X[:, 2::2]
        Fk, Fm, Fk1 = F[:, 0:-1:2], F[:, 1::2], F[:, 2::2]
        d1 = Xm - 0.5 * (Xk + Xk1) - h / 8 * (Fk - Fk1)
        d2 = Xk1 - Xk - h / 6 * (Fk + 4 * Fm + Fk1)
        return ca.vertcat(d1, d2)

    def defect_layout(self, nx):
        """The midpoint (interpolation) rows' multipliers scale with the interval length, the
        Simpson rows' approximate the costate."""
        return 0.5 * (self.mesh[:-1] + self.mesh[1:]), self.h, np.concatenate([np.ones(nx), np.zeros(nx)])

    def quadrature(self):
        w = np.zeros(len(self.tau_x))
        w[0:-1:2] += self.h / 6
        w[1::2] += 4 * self.h / 6
        w[2::2] += self.h / 6
        return w


class Radau(Transcription):
    """Legendre-Gauss-Radau collocation: in each interval the state is the Lagrange polynomial through
    the interval start and the d Radau points (the last one is the interval end); the dynamics hold at
    the d Radau points.  Controls live at the collocation points."""

    name = "radau"

    @property
    def order(self):
        return 2 * self.d - 1

    def interval_points(self, k):
        d = self.d
        return list(range(k * d, (k + 1) * d + 1)), list(range(k * d, (k + 1) * d))

    @classmethod
    def from_phase(cls, phase):
        return cls(phase.mesh, phase.degree)

    @staticmethod
    def point_count(intervals, degree):
        return intervals * int(degree) + 1

    def __init__(self, mesh, degree=3):
        super().__init__(mesh)
        self.d = int(degree)
        r = np.array(ca.collocation_points(self.d, "radau"))
        self.r = r
        pts = np.concatenate([[0.0], r])
        d = self.d
        # differentiation matrix C[j, i] = dL_j/dtau at pts[i], quadrature B[j] = int_0^1 L_j
        self.C = np.zeros((d + 1, d + 1))
        self.B = np.zeros(d + 1)
        for j in range(d + 1):
            coeff = np.poly1d([1.0])
            for k in range(d + 1):
                if k != j:
                    coeff *= np.poly1d([1.0, -pts[k]]) / (pts[j] - pts[k])
            der = np.polyder(coeff)
            for i in range(d + 1):
                self.C[j, i] = der(pts[i])
            integ = np.polyint(coeff)
            self.B[j] = integ(1.0) - integ(0.0)
        tau = [self.mesh[0]]
        for k in range(self.N):
            tau.extend(self.mesh[k] + self.h[k] * r)
        self.tau_x = np.array(tau)
        self.with_u = np.arange(1, len(tau))        # the collocation points

    def defects(self, X, F, T):
        """X: nx x (N d + 1) states; F: nx x (N d) derivatives at the collocation points."""
        d = self.d
        out = []
        for k in range(self.N):
            Xk = X[:, k * d:(k + 1) * d + 1]          # start + d collocation points
            Fk = F[:, k * d:(k + 1) * d]
            dX = ca.mtimes(Xk, ca.DM(self.C[:, 1:]))  # d/dtau at the collocation points
            out.append(dX - self.h[k] * T * Fk)
        return ca.horzcat(*out)

    def defect_layout(self, nx):
        """One column a collocation point; its multipliers approximate the costate times the point's
        quadrature weight in its interval (B_j, which does not scale with the interval length)."""
        return self.tau_x[self.with_u], np.tile(self.B[1:], self.N), np.ones(nx)

    def quadrature(self):
        """Weights for values at the collocation points (len N d)."""
        w = np.zeros(self.N * self.d)
        for k in range(self.N):
            w[k * self.d:(k + 1) * self.d] = self.h[k] * self.B[1:]
        return w


def make(phase):
    """The transcription object of a :class:`~.problem.Phase` (its name, mesh and, where the
    transcription has one, degree)."""
    return TRANSCRIPTIONS[phase.transcription].from_phase(phase)
