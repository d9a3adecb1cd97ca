"""Solutions of a transcribed problem: dense sampling, outputs, files, plots, forward simulation."""
import csv
import io
from dataclasses import dataclass

import numpy as np

from ..export import _atomic_write, write_json
from ..units import RAD2DEG

#: CSV columns named with units, from the signal names (the issue's names where they apply)
COLUMN_NAMES = {"altitude": "altitude_ft", "velocity": "velocity_ft_s", "mach": "mach",
                "dynamic_pressure": "dynamic_pressure_psf", "weight": "weight_lbf"}


def _lagrange(tnodes, values, t):
    """Evaluate the Lagrange polynomial through (tnodes, values[:, j]) at t."""
    out = np.zeros((values.shape[0], len(t)))
    for j, tj in enumerate(tnodes):
        L = np.ones_like(t)
        for k, tk in enumerate(tnodes):
            if k != j:
                L *= (t - tk) / (tj - tk)
        out += values[:, j:j + 1] * L
    return out


@dataclass
class PhaseSolution:
    """One phase: ``t`` [s] at the state points, ``x`` (nx x points), ``t_u`` and ``u`` at the control
    points, in library units."""

    phase: object
    transcription: object
    t: np.ndarray
    x: np.ndarray
    t_u: np.ndarray
    u: np.ndarray

    @property
    def model(self):
        return self.phase.model

    def _interval_points(self, k):
        tr = self.transcription
        name = tr.name
        if name == "trapezoidal":
            ix = [k, k + 1]
            iu = [k, k + 1]
        elif name == "hermite_simpson":
            ix = [2 * k, 2 * k + 1, 2 * k + 2]
            iu = ix
        else:
            d = tr.d
            ix = list(range(k * d, (k + 1) * d + 1))
            iu = list(range(k * d, (k + 1) * d))          # collocation points (control indices)
        return ix, iu

    def sample(self, times):
        """States and controls at ``times`` [s] (interpolated as the transcription represents them)."""
        times = np.asarray(times, float)
        t0, tf = self.t[0], self.t[-1]
        tau = (times - t0) / (tf - t0) if tf > t0 else np.zeros_like(times)
        mesh = self.transcription.mesh
        k_of = np.clip(np.searchsorted(mesh, tau, side="right") - 1, 0, len(mesh) - 2)
        X = np.zeros((self.x.shape[0], len(times)))
        U = np.zeros((self.u.shape[0], len(times)))
        for k in np.unique(k_of):
            sel = k_of == k
            ix, iu = self._interval_points(k)
            X[:, sel] = _lagrange(self.t[ix], self.x[:, ix], times[sel])
            tu = self.t_u[iu]
            U[:, sel] = _lagrange(tu, self.u[:, iu], times[sel]) if len(iu) > 1 else self.u[:, iu]
        lo, hi = self.phase.bounds("controls")
        U = np.clip(U, lo[:, None], hi[:, None])
        return X, U

    def at(self, times):
        """(x, u, y) at ``times`` [s]: the sampled states and controls and the model's outputs there."""
        times = np.asarray(times, float)
        x, u = self.sample(times)
        P = np.tile(np.asarray(self.phase.params, float)[:, None], (1, len(times)))
        y = np.asarray(self.model.f.map(len(times))(x, u, P)[1])
        return x, u, y

    def dense(self, per_interval=10):
        """(t, x, u, y) on ``per_interval`` samples a mesh interval."""
        mesh = self.transcription.mesh
        tau = np.unique(np.concatenate([np.linspace(a, b, per_interval + 1) for a, b in zip(mesh[:-1], mesh[1:])]))
        t = self.t[0] + (self.t[-1] - self.t[0]) * tau
        return (t, *self.at(t))

    def final_state(self):
        return self.model.states.as_dict(self.x[:, -1])

    def end_outputs(self, names=("mach", "dynamic_pressure")):
        """``{name: (value at the start, value at the end)}`` of the outputs the model has."""
        y = self.at([self.t[0], self.t[-1]])[2]
        return {n: (float(y[i, 0]), float(y[i, 1]))
                for n in names if n in self.model.outputs for i in [self.model.outputs.index(n)]}


@dataclass
class Solution:
    """A solved (or last-iterate) trajectory.

    Attributes
    ----------
    converged : bool
    status : str       IPOPT's return status
    objective : float  in the objective's own units (sign as stated: a maximised value is positive)
    """

    problem: object
    phases: list
    converged: bool
    status: str
    objective: float
    iterations: int
    solve_wall_s: float
    build_wall_s: float
    max_violation: float
    nodes: int
    lam: tuple = None
    w: np.ndarray = None

    @classmethod
    def from_vector(cls, tx, w, g, J, stats, wall, build, lam):
        """From the solver's variables ``w``, constraints ``g`` and objective ``J`` (scaled, minimised)."""
        from .solve import constraint_violation
        phases = []
        nodes = 0
        for lay in tx.layouts:
            m = lay.phase.model
            x = w[lay.ix] * m.states.scales[:, None]
            u = w[lay.iu] * m.controls.scales[:, None]
            t0, tf = w[lay.it0] * lay.t_scale, w[lay.itf] * lay.t_scale
            t = t0 + (tf - t0) * lay.tr.tau_x
            phases.append(PhaseSolution(lay.phase, lay.tr, t, x, t[lay.tr.with_u], u))
            nodes += lay.npts
        viol = constraint_violation(g, tx.lbg, tx.ubg)
        maxv = float(viol.max()) if viol.size else 0.0
        obj = tx.problem.objective
        value = -J if obj.sense == "max" else J
        if obj.kind == "final":
            m = tx.layouts[obj.phase % len(tx.layouts)].phase.model
            value *= m.states[obj.name].scale
        elif obj.kind == "final_time":
            value *= tx.layouts[-1].t_scale
        return cls(tx.problem, phases, bool(stats["success"]) and maxv < 1e-6, stats["return_status"], value,
                   int(stats["iter_count"]), wall, build, maxv, nodes, lam, w)

    @property
    def final_time_s(self):
        return float(self.phases[-1].t[-1])

    def final_state(self):
        return self.phases[-1].final_state()

    # ------------------------------------------------------------------ tables and files
    def table(self, per_interval=10):
        """Column names (with units) and rows of the dense samples of every phase."""
        first = self.phases[0].model
        names = ["time_s", "phase"]
        cols = []
        for kind, table in (("x", first.states), ("u", first.controls), ("y", first.outputs)):
            for s in table:
                col = COLUMN_NAMES.get(s.name)
                if col is None:
                    unit = {"rad": "deg", "-": ""}.get(s.unit, s.unit)
                    col = s.name + ("_" + unit.replace("/", "_").replace("^", "").replace(" ", "_")
                                    .replace("(", "").replace(")", "") if unit else "")
                if col not in names:
                    names.append(col)
                    cols.append((kind, s.name, RAD2DEG if s.unit == "rad" else 1.0))
        rows = []
        for ps in self.phases:
            t, x, u, y = ps.dense(per_interval)
            m = ps.model
            for k in range(len(t)):
                row = [float(t[k]), ps.phase.name]
                for kind, name, f in cols:
                    table = {"x": m.states, "u": m.controls, "y": m.outputs}[kind]
                    data = {"x": x, "u": u, "y": y}[kind]
                    row.append(float(data[table.index(name), k] * f) if name in table else None)
                rows.append(row)
        return names, rows

    def to_csv(self, path=None, per_interval=10):
        names, rows = self.table(per_interval)
        buf = io.StringIO()
        wr = csv.writer(buf)
        wr.writerow(names)
        wr.writerows(rows)
        text = buf.getvalue()
        if path is not None:
            _atomic_write(path, lambda fh: fh.write(text), mode="w")
        return text

    def summary(self):
        """The JSON summary (the CLI's ``--json``)."""
        o = self.problem.objective
        m = self.phases[o.phase if o.kind == "final" else -1].model
        unit = {"final": lambda: m.states[o.name].unit, "final_time": lambda: "s",
                "integral": lambda: m.outputs[o.name].unit + " s"}[o.kind]()
        return {"problem": self.problem.name, "status": "converged" if self.converged else "not converged",
                "solver_status": self.status, "objective": self.objective, "objective_unit": unit,
                "objective_spec": vars(self.problem.objective), "final_time_s": self.final_time_s,
                "final_state": self.final_state(), "iterations": self.iterations, "nodes": self.nodes,
                "solve_wall_s": self.solve_wall_s, "build_wall_s": self.build_wall_s,
                "max_violation": self.max_violation, **self._fuel(),
                "phases": [self._phase_summary(ps) for ps in self.phases]}

    @staticmethod
    def _phase_summary(ps):
        ends = ps.end_outputs()
        return {"name": ps.phase.name, "transcription": ps.phase.transcription, "intervals": ps.phase.intervals,
                "t0_s": float(ps.t[0]), "tf_s": float(ps.t[-1]), **{f"{k}_start": v[0] for k, v in ends.items()},
                **{f"{k}_end": v[1] for k, v in ends.items()}, "final_state": ps.final_state()}

    def _fuel(self):
        """``{'fuel_used_lbf': ...}`` where the model carries weight as a state (else empty)."""
        first, last = self.phases[0], self.phases[-1]
        if "weight" not in first.model.states or "weight" not in last.model.states:
            return {}
        i0, i1 = first.model.states.index("weight"), last.model.states.index("weight")
        return {"fuel_used_lbf": float(first.x[i0, 0] - last.x[i1, -1])}

    def to_json(self, path=None, per_interval=10):
        names, rows = self.table(per_interval)
        doc = {**self.summary(), "columns": names, "rows": rows}
        if path is not None:
            write_json(doc, path)
        return doc

    def to_mat(self, path, per_interval=10):
        from scipy.io import savemat
        names, rows = self.table(per_interval)
        data = {"columns": np.array(names, dtype=object).reshape(-1, 1),
                "data": np.array([[np.nan if v is None or isinstance(v, str) else v for v in r] for r in rows]),
                "phase": np.array([r[1] for r in rows], dtype=object).reshape(-1, 1),
                "objective": self.objective, "final_time_s": self.final_time_s,
                "converged": self.converged, "status": self.status}
        return _atomic_write(path, lambda fh: savemat(fh, data, do_compression=True))

    # ------------------------------------------------------------------ checks and plots
    def simulate(self, steps_per_interval=20):
        """Integrate the dynamics (RK4) with the optimal controls interpolated, from the initial state;
        returns ``[(t, x_collocated, x_simulated), ...]`` per phase and the max relative deviation."""
        out, worst = [], 0.0
        x0 = None
        for ps in self.phases:
            m = ps.model
            mesh = ps.transcription.mesh
            tau = np.unique(np.concatenate([np.linspace(a, b, steps_per_interval + 1) for a, b in zip(mesh[:-1], mesh[1:])]))
            t = ps.t[0] + (ps.t[-1] - ps.t[0]) * tau
            xc, uc = ps.sample(t)
            x = xc[:, 0].copy() if x0 is None else x0
            xs = [x.copy()]
            f = lambda xx, uu: np.asarray(m.f(xx, uu, ps.phase.params)[0]).ravel()  # noqa: E731
            for k in range(len(t) - 1):
                h = t[k + 1] - t[k]
                tm = 0.5 * (t[k] + t[k + 1])
                um = ps.sample(np.array([tm]))[1][:, 0]
                k1 = f(x, uc[:, k])
                k2 = f(x + h / 2 * k1, um)
                k3 = f(x + h / 2 * k2, um)
                k4 = f(x + h * k3, uc[:, k + 1])
                x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                xs.append(x.copy())
            xs = np.array(xs).T
            dev = np.max(np.abs(xs - xc) / m.states.scales[:, None])
            worst = max(worst, dev)
            out.append((t, xc, xs))
            x0 = x
        return out, worst

    def plot(self, path=None, corridor_psf=None):
        """States, controls, dynamic pressure (with the corridor) and altitude vs Mach."""
        import matplotlib.pyplot as plt

        from .. import plots
        m = self.phases[0].model
        n_s, n_c = len(m.states), len(m.controls)
        has_q = "dynamic_pressure" in m.outputs
        has_mach = "mach" in m.outputs
        panels = n_s + n_c + has_q + has_mach
        cols = 4
        rows = int(np.ceil(panels / cols))
        fig, axes = plt.subplots(rows, cols, figsize=(14, 2.8 * rows))
        axes = axes.ravel()
        env = (0.0, 0.0)
        for ps in self.phases:
            t, x, u, y = ps.dense()
            k = 0
            for table, data in ((ps.model.states, x), (ps.model.controls, u)):
                for i, s in enumerate(table):
                    f = RAD2DEG if s.unit == "rad" else 1.0
                    axes[k].plot(t, data[i] * f, label=ps.phase.name)
                    axes[k].set_title(f"{s.name} [{'deg' if s.unit == 'rad' else s.unit}]", fontsize=9)
                    k += 1
            if has_q:
                axes[k].plot(t, y[ps.model.outputs.index("dynamic_pressure")])
                axes[k].set_title("dynamic pressure [lbf/ft^2]", fontsize=9)
                for q in corridor_psf or ():
                    axes[k].axhline(q, color="r", ls="--", lw=0.8)
                k += 1
            if has_mach:
                mach, alt = y[ps.model.outputs.index("mach")], x[ps.model.states.index("altitude")]
                axes[k].plot(mach, alt / 1e3)
                axes[k].set_title("altitude [1000 ft] vs Mach", fontsize=9)
                env = (max(env[0], mach.max()), max(env[1], alt.max()))
        if has_mach and corridor_psf:          # the corridor and the constant mass-flow lines behind the path
            plots.envelope_lines(axes[panels - 1], corridor_psf, mach_max=np.ceil(env[0] + 0.5),
                                 altitude_max_ft=min(1.2 * env[1], 280000.0))
        for ax in axes:
            ax.grid(alpha=0.3)
        for ax in axes[panels:]:
            ax.set_visible(False)
        value, unit = self.objective, self.summary()["objective_unit"]
        if unit == "rad":
            value, unit = value * RAD2DEG, "deg"
        for ax in axes[:n_s + n_c + has_q]:
            ax.set_xlabel("t [s]", fontsize=8)
        fig.suptitle(f"{self.problem.name}: objective {value:.6g} {unit}, t_f = {self.final_time_s:.2f} s"
                     f"{'' if self.converged else ' (NOT CONVERGED)'}", fontsize=10)
        fig.tight_layout()
        if path is not None:
            plots.save(fig, path)
        return fig

