"""Solutions of a transcribed problem, as data: the states and controls at the nodes, dense sampling
and outputs, a summary, and the forward-simulation check.  Files and figures of a solution are in
:mod:`ghv_casadi.interface` (``export.write_solution``, ``plots.solution``)."""
from dataclasses import dataclass

import numpy as np

from ..analysis.simulate import rk4_chain
from ..core.signals import edge_unit
from .layout import decode
from .problem import Phase, Problem


def with_units(table, values):
    """``{name_unit: value}`` at the edge (:meth:`~ghv_casadi.core.signals.Signal.edge`: angles in
    deg; ``latitude_deg``, ``altitude_ft``, ``weight_lbf``) from ``{name: value}`` in library units."""
    return {table[name].edge()[0]: table[name].to_edge(v) for name, v in values.items()}


@dataclass
class PhaseSolution:
    """One phase: ``t`` [s] at the state points, ``x`` (nx x points), ``t_u`` and ``u`` at the control
    points, in library units."""

    phase: Phase
    transcription: object
    t: np.ndarray
    x: np.ndarray
    t_u: np.ndarray
    u: np.ndarray

    @property
    def model(self):
        return self.phase.model

    def sample(self, times):
        """States and controls at ``times`` [s], interpolated as the transcription represents them
        (controls clipped to their bounds)."""
        X, U = self.transcription.interpolate(self.t, self.x, self.t_u, self.u, times)
        lo, hi = self.phase.bounds("controls")
        return X, np.clip(U, lo[:, None], hi[:, None])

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

    def binding(self, rel=1e-3):
        """The limits this phase reaches at a node: each path constraint's and each control's finite
        bound (equalities left out) that some node comes within ``rel`` of (of the bound, or of the
        signal's scale near 0) -> ``[(signal, 'lower' | 'upper', bound in library units)]``."""
        _, u, y = self.at(self.t)
        lo_u, hi_u = self.phase.bounds("controls")
        outs, ctrls = self.model.outputs, self.model.controls
        checks = [(outs[name], y[outs.index(name)], lo, hi) for name, (lo, hi) in self.phase.path.items()]
        checks += [(sig, u[i], lo_u[i], hi_u[i]) for i, sig in enumerate(ctrls)]
        out = []
        for sig, v, lo, hi in checks:
            if not lo < hi:
                continue
            for side, bound in (("lower", lo), ("upper", hi)):
                if np.isfinite(bound) and np.min(np.abs(v - bound)) <= rel * max(abs(bound), sig.scale):
                    out.append((sig, side, float(bound)))
        return out

    def propellant_lbf(self):
        """Weight lost over the phase [lbf] (None where the model has no weight state)."""
        if "weight" not in self.model.states:
            return None
        i = self.model.states.index("weight")
        return float(self.x[i, 0] - self.x[i, -1])

    def end_outputs(self, names=("mach", "dynamic_pressure")):
        """``{name: (value at the start, value at the end)}`` of the outputs the model has."""
        y = self.at([self.t[0], self.t[-1]])[2]
        return {n: (float(y[i, 0]), float(y[i, 1]))
                for n in names if n in self.model.outputs for i in [self.model.outputs.index(n)]}


#: the two-body orbit outputs a phase summary reports at the phase's end, where its model has them
ORBIT_OUTPUTS = ("orbital_energy", "inertial_velocity", "perigee_altitude", "apogee_altitude")


def _orbit_at_end(ps):
    """``{'orbit_end': {name_unit: value}}`` of :data:`ORBIT_OUTPUTS` at the phase's end (else empty)."""
    if not all(n in ps.model.outputs for n in ORBIT_OUTPUTS):
        return {}
    ends = ps.end_outputs(ORBIT_OUTPUTS)
    return {"orbit_end": {ps.model.outputs[n].edge()[0]: ps.model.outputs[n].to_edge(ends[n][1])
                          for n in ORBIT_OUTPUTS}}


@dataclass
class Solution:
    """A solved (or last-iterate) trajectory.

    Attributes
    ----------
    converged : bool
    status : str       IPOPT's return status
    objective : float  in the objective's own units (sign as stated: a maximised value is positive)
    """

    problem: Problem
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
    g_labels: list = None       # the NLP's constraint labels ((phase, kind, name), node), for warm starts
    rate_penalty: float = 0.0   # the control-rate penalty in the minimised cost, left out of objective

    @classmethod
    def from_vector(cls, problem, layouts, w, violation, J, stats, wall, build, lam):
        """From the solver's variables ``w`` (laid out as ``layouts``), the constraint ``violation`` and
        the objective ``J`` (scaled, minimised)."""
        phases = [PhaseSolution(ph, lay.tr, *decode(lay, w)) for ph, lay in zip(problem.phases, layouts)]
        nodes = sum(lay.npts for lay in layouts)
        maxv = float(violation.max()) if violation.size else 0.0
        obj = problem.objective
        value = -J if obj.sense == "max" else J
        if obj.kind == "final":
            m = layouts[obj.phase % len(layouts)].phase.model
            value *= (m.states[obj.name] if obj.name in m.states else m.outputs[obj.name]).scale
        elif obj.kind == "final_time":
            value *= layouts[-1].t_scale
        return cls(problem, phases, bool(stats["success"]) and maxv < 1e-6, stats["return_status"], value,
                   int(stats["iter_count"]), wall, build, maxv, nodes, lam, w)

    @property
    def final_time_s(self):
        return float(self.phases[-1].t[-1])

    def final_state(self):
        return self.phases[-1].final_state()

    def objective_at_edge(self):
        """(value, unit) of the objective as files and the command line show it: an angle in deg
        (``self.objective`` is in library units: rad)."""
        o = self.problem.objective
        m = self.phases[o.phase if o.kind == "final" else -1].model
        if o.kind == "final_time":
            return float(self.objective), "s"
        sig = m.states[o.name] if o.kind == "final" and o.name in m.states else m.outputs[o.name]
        unit, factor = edge_unit(sig)
        return float(self.objective) * factor, unit + (" s" if o.kind == "integral" else "")

    def summary(self):
        """The JSON summary (the CLI's ``--json``), at the edge: angles in deg, names with units."""
        value, unit = self.objective_at_edge()
        return {"problem": self.problem.name, "status": "converged" if self.converged else "not converged",
                "solver_status": self.status, "objective": value, "objective_unit": unit,
                "objective_spec": vars(self.problem.objective), "final_time_s": self.final_time_s,
                "final_state": with_units(self.phases[-1].model.states, self.final_state()),
                "iterations": self.iterations, "nodes": self.nodes,
                "solve_wall_s": self.solve_wall_s, "build_wall_s": self.build_wall_s,
                "max_violation": self.max_violation, "rate_penalty": self.rate_penalty, **self.fuel_used(),
                "phases": self._phase_summaries()}

    def _phase_summaries(self):
        out = [self._phase_summary(ps) for ps in self.phases]
        for k in range(1, len(self.phases)):       # a state that dropped across the junction (a jettison)
            a, b = self.phases[k - 1], self.phases[k]
            if "weight" in a.model.states and "weight" in b.model.states:
                drop = a.x[a.model.states.index("weight"), -1] - b.x[b.model.states.index("weight"), 0]
                if drop > 0.5:
                    out[k]["dropped_at_start_lbf"] = float(drop)
        return out

    @staticmethod
    def _phase_summary(ps):
        ends = ps.end_outputs()
        binding = [{"signal": sig.edge()[0], "side": side, "bound": sig.to_edge(b)} for sig, side, b in ps.binding()]
        propellant = ps.propellant_lbf()
        return {"name": ps.phase.name, "transcription": ps.phase.transcription, "intervals": ps.phase.intervals,
                "t0_s": float(ps.t[0]), "tf_s": float(ps.t[-1]), **{f"{k}_start": v[0] for k, v in ends.items()},
                **{f"{k}_end": v[1] for k, v in ends.items()},
                **({} if propellant is None else {"propellant_lbf": propellant}),
                **_orbit_at_end(ps), "binding": binding, "final_state": with_units(ps.model.states, ps.final_state()),
                **({"design_margins": {n: {"plan": a, "vehicle": b} for n, (a, b) in ps.phase.design_margins.items()}}
                   if ps.phase.design_margins else {})}

    def fuel_used(self):
        """``{'fuel_used_lbf': ...}`` where the model carries weight as a state (else empty)."""
        first, last = self.phases[0], self.phases[-1]
        if "weight" not in first.model.states or "weight" not in last.model.states:
            return {}
        i0, i1 = first.model.states.index("weight"), last.model.states.index("weight")
        return {"fuel_used_lbf": float(first.x[i0, 0] - last.x[i1, -1])}

    # ------------------------------------------------------------------ checks and plots
    def audit(self, per_interval=10, **tolerances):
        """The admissibility audit (:func:`ghv_casadi.analysis.audit.audit`) of every phase, at the
        nodes and ``per_interval`` samples a mesh interval between them, against the vehicle's rules,
        limits and margins and each phase's path constraints; returns the
        :class:`~ghv_casadi.analysis.audit.Audit`."""
        import time

        from ..analysis.audit import Segment, audit
        t0 = time.perf_counter()
        segments = []
        for ps in self.phases:
            t, x, u, y = ps.dense(per_interval)
            node = np.isin(np.round(t, 9), np.round(ps.t, 9))
            lo, hi = ps.phase.bounds("controls")
            fixed = tuple(c.name for c, a, b in zip(ps.model.controls, lo, hi) if a == b)
            segments.append(Segment(ps.phase.name, ps.model, t, x, u, y, node, dict(ps.phase.path), fixed))
        result = audit(segments, **tolerances)
        result.wall_s = time.perf_counter() - t0         # the sampling and the model's outputs too
        return result

    def simulate(self, steps_per_interval=20):
        """Integrate the dynamics (RK4, one chained call a phase) with the optimal controls
        interpolated, from the initial state, each phase from the end of the simulation of the one
        before; returns ``[(t, x_collocated, x_simulated), ...]`` per phase and the largest deviation
        (scaled by the states' nominal scales)."""
        out, worst = [], 0.0
        x0 = None
        for ps in self.phases:
            m = ps.model
            mesh = ps.transcription.mesh
            tau = np.unique(np.concatenate([np.linspace(a, b, steps_per_interval + 1)
                                            for a, b in zip(mesh[:-1], mesh[1:])]))
            t = ps.t[0] + (ps.t[-1] - ps.t[0]) * tau
            xc, uc = ps.sample(t)
            um = ps.sample(0.5 * (t[:-1] + t[1:]))[1]
            start = xc[:, 0] if x0 is None else x0
            xs = np.column_stack([start, rk4_chain(m, start, uc[:, :-1], um, uc[:, 1:], ps.phase.params, np.diff(t))])
            worst = max(worst, float(np.max(np.abs(xs - xc) / m.states.scales[:, None])))
            out.append((t, xc, xs))
            x0 = xs[:, -1]
        return out, worst
