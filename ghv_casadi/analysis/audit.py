"""The admissibility audit of a result: does a trajectory stay where its model is physics?

An optimiser goes wherever the bounds allow and finds the places where a model stops being physics
(negative drag, an Isp above the first law, a polynomial outside its data); a simulation can wander
there too.  The audit checks every sample of a result, at the nodes and between them, against:

* the model's own **admissibility rules** (``model.vehicle.admissibility``,
  :class:`~ghv_casadi.core.admissibility.Rule`): what the
  physics forbids (drag below zero, an Isp above its bound where fuel flows, weight rising) and where
  the data hold (the Mach, alpha and deflection box of the aerodynamic data: not clipped, not
  extrapolated);
* the vehicle's **flight limits** (``model.vehicle.limits``: heating, load factor, dynamic pressure)
  and its **control margins** (``model.vehicle.control_margins``: each surface this far inside its
  travel), wherever the result has the signal;
* the problem's own **limits** (path constraints, the corridor) passed in by the caller, per segment.

Between the nodes a collocated trajectory is an interpolant: its excursions beyond a path limit are
of the order of the interpolation error.  They are reported as they are, and pass within
``between_tolerance`` (relative to the limit; default 1 %); at the nodes the limits must hold to
``node_tolerance`` (relative; default 1e-6).  A problem's equality path constraints (lower =
upper, e.g. pitch trim Cm_cg = 0) are conditions of the collocation, not limits: they are checked at
the nodes; between them their residual is part of the interpolation error that mesh refinement
measures.  The physics rules and the data box have no tolerance beyond round-off.

Results are data (:class:`Audit`, :class:`Check`); the text and JSON are the interface's.
"""
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..core.admissibility import Rule

#: relative tolerances of a limit at the nodes and between them (see the module docstring)
NODE_TOLERANCE = 1e-6
BETWEEN_TOLERANCE = 0.01


@dataclass
class Check:
    """The outcome of one rule over a result: the worst sample and by how much it passes or fails.

    ``worst`` is the checked quantity at its worst sample (the signal's own value; for an
    ``upper_signal`` rule the margin ``signal - upper_signal``; for a monotone rule the largest
    rise), ``bound`` the bound it was held to, ``excess`` how far beyond it (<= 0: inside), and
    ``where`` the segment (phase), time [s] and Mach there (when the result has Mach).
    """

    name: str
    kind: str
    signal: str
    unit: str
    passed: bool
    worst: float
    bound: float
    excess: float
    where: dict = field(default_factory=dict)
    at_node: bool = True
    samples: int = 0

    def as_dict(self):
        return asdict(self)


@dataclass
class Audit:
    """Every check of one result; ``passed`` when all did."""

    checks: list
    samples: int
    wall_s: float = 0.0
    between: int = 0          # samples between collocation nodes (0 for a simulation)

    @property
    def passed(self):
        return all(c.passed for c in self.checks)

    @property
    def failed(self):
        return [c for c in self.checks if not c.passed]

    def as_dict(self):
        return {"passed": self.passed, "samples": self.samples, "between_nodes": self.between, "wall_s": self.wall_s,
                "failed": [c.name for c in self.failed], "checks": [c.as_dict() for c in self.checks]}


@dataclass
class Segment:
    """Samples of one piece of a result (a phase, or a whole simulation): ``t`` (n,) [s], ``x``
    (nx, n), ``u`` (nu, n), ``y`` (ny, n) in library units, ``node`` (n,) bool (a collocation node;
    all True for a simulation), and the segment's own ``limits`` ``{signal: (lower, upper)}``."""

    label: str
    model: object
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    node: np.ndarray
    limits: dict = field(default_factory=dict)
    fixed: tuple = ()          # controls held at a value over the segment (no margin to keep)

    def signal(self, name):
        m = self.model
        for table, data in ((m.states, self.x), (m.controls, self.u), (m.outputs, self.y)):
            if name in table:
                return np.asarray(data[table.index(name)], float).ravel(), table[name]
        return None, None


def vehicle_rules(model):
    """The rules of ``model``'s vehicle: its admissibility rules, its flight limits, its control
    margins (checked where a surface is free: :attr:`Segment.fixed` leaves it out)."""
    v = model.vehicle
    rules = list(getattr(v, "admissibility", ()) or ())
    for name, lim in (getattr(v, "limits", {}) or {}).items():
        if name == "corridor":           # the corridor's lower line binds where a problem applies it
            continue
        rules.append(Rule(f"{name} within the vehicle's limit", lim["signal"], lim.get("lower"), lim.get("upper"),
                          kind="limit"))
    for control, margin in (getattr(v, "control_margins", {}) or {}).items():
        if control in model.controls:
            sig = model.controls[control]
            rules.append(Rule(f"{control} inside its margin", control, sig.lower + margin, sig.upper - margin,
                              kind="margin", tolerance=1e-6 * max(1.0, abs(sig.upper))))
    return rules


def _where(seg, i):
    w = {"segment": seg.label, "time_s": float(seg.t[i])}
    mach, _ = seg.signal("mach")
    if mach is not None:
        w["mach"] = float(mach[i])
    return w


def _segment_rules(seg):
    """The rules of one segment's own limits: inequalities as limits, equalities (lower = upper) as
    conditions at the nodes."""
    rules = []
    for sig, (lo, hi) in seg.limits.items():
        lo = None if lo is None or not np.isfinite(lo) else lo
        hi = None if hi is None or not np.isfinite(hi) else hi
        if lo is not None and lo == hi:
            rules.append(Rule(f"{sig} = {lo:g} at the nodes (the problem's condition)", sig, lo, hi, kind="node"))
        elif lo is not None or hi is not None:
            rules.append(Rule(f"{sig} within the problem's limit", sig, lo, hi, kind="limit"))
    return rules


def _worse(a, b):
    """One check of two segments' checks of the same rule: the worse sample, both verdicts."""
    w = b if b.excess > a.excess else a
    return replace(w, passed=a.passed and b.passed, samples=a.samples + b.samples)


def audit(segments, rules=None, node_tolerance=NODE_TOLERANCE, between_tolerance=BETWEEN_TOLERANCE):
    """Audit ``segments`` (:class:`Segment`) against ``rules`` (default: each segment's model's
    :func:`vehicle_rules`, a rule checked over the segments whose models have it: phases of different
    models, e.g. a ground roll and a climb, are each held to their own) and each segment's own limits;
    returns :class:`Audit`."""
    import time
    t0 = time.perf_counter()
    if not segments:
        return Audit([], 0)
    if rules is None:
        by_rule = {}                 # rule -> the segments whose model has it, in order
        for seg in segments:
            for r in vehicle_rules(seg.model):
                by_rule.setdefault(r, []).append(seg)
        pairs = list(by_rule.items())
    else:
        pairs = [(r, segments) for r in rules]
    checks = [c for c in (_check(r, segs, node_tolerance, between_tolerance) for r, segs in pairs) if c is not None]
    own = {}                 # one check per problem limit over the segments that have it
    for seg in segments:
        for rule in _segment_rules(seg):
            c = _check(rule, [seg], node_tolerance, between_tolerance)
            if c is not None:
                own[rule.name] = c if rule.name not in own else _worse(own[rule.name], c)
    return Audit(checks + list(own.values()), int(sum(len(s.t) for s in segments)), time.perf_counter() - t0,
                 int(sum((~np.asarray(s.node, bool)).sum() for s in segments)))


def _check(rule, segments, node_tol, between_tol):
    """The :class:`Check` of one rule over the segments (None when no segment has the signal)."""
    worst = None           # (excess - tolerance, excess, value, bound, segment, index, at node)
    unit, samples, failed = "-", 0, False
    last = None            # the last sample of the previous segment, for monotone rules
    for seg in segments:
        if rule.kind == "margin" and rule.signal in seg.fixed:
            continue
        v, sig = seg.signal(rule.signal)
        if v is None:
            continue
        unit = sig.unit
        scale = float(getattr(sig, "scale", 1.0) or 1.0)
        mask = np.ones(len(v), bool)
        if rule.active:
            a, _ = seg.signal(rule.active[0])
            if a is None:
                continue
            mask = a > rule.active[1]
        found = []         # (excess, tolerance, value, bound, index)
        if rule.monotone == "non_increasing":
            series = v if last is None else np.r_[last, v]
            rise = np.diff(series)
            if rise.size:
                k = int(np.argmax(rise))
                at = k + 1 if last is None else k        # the sample that rose
                found.append((float(rise[k]), rule.tolerance * scale, float(rise[k]), 0.0, at))
            last = v[-1]
        if rule.upper_signal is not None:
            w, _ = seg.signal(rule.upper_signal)
            if w is not None and mask.any():
                d = np.where(mask, v - w, -np.inf)
                k = int(np.argmax(d))
                found.append((float(d[k]), rule.tolerance, float(d[k]), 0.0, k))
        for bound, sign in ((rule.upper, 1.0), (rule.lower, -1.0)):
            if bound is None or not mask.any():
                continue
            d = np.where(mask, sign * (v - bound), -np.inf)
            if rule.kind == "limit":
                tol = np.where(seg.node, node_tol, between_tol) * (abs(bound) if bound else scale)
            elif rule.kind == "node":        # checked at the nodes only
                d = np.where(seg.node, d, -np.inf)
                tol = np.full(len(v), node_tol * (abs(bound) if bound else scale))
            else:
                tol = np.full(len(v), rule.tolerance)
            k = int(np.argmax(d - tol))
            found.append((float(d[k]), float(tol[k]), float(v[k]), float(bound), k))
        samples += int(mask.sum())
        for excess, tol, value, bound, k in found:
            failed = failed or excess > tol
            if worst is None or excess - tol > worst[0]:
                worst = (excess - tol, excess, value, bound, seg, k, bool(seg.node[k]))
    if worst is None:
        return None
    _, excess, value, bound, seg, k, node = worst
    return Check(rule.name, rule.kind, rule.signal, unit, not failed, value, bound, excess, _where(seg, k), node,
                 samples)


def simulation_audit(sim, label="simulation", **tolerances):
    """The audit of a :class:`~ghv_casadi.analysis.simulate.Simulation` (every output sample is a
    node: a simulation is no interpolant) against its vehicle's rules and limits.  The control
    margins are not checked: they are what a plan leaves to the flight controller, which may use the
    whole travel (the actuators saturate at it)."""
    seg = Segment(label, sim.model, np.asarray(sim.t, float), np.asarray(sim.x, float).T, np.asarray(sim.u, float).T,
                  np.asarray(sim.y, float).T, np.ones(len(sim.t), bool))
    rules = [r for r in vehicle_rules(sim.model) if r.kind != "margin"]
    return audit([seg], rules, **tolerances)
