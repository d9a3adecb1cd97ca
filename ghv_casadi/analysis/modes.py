"""Modal analysis of a linear model: eigenvalues, frequency, damping, time constant, mode names.

Each eigenvalue is assigned to the longitudinal or the lateral-directional motion by where its
eigenvector lives, by the states' groups (exact at wings-level trims, where the two blocks decouple
with exact zeros).  Roots of the engine states' own block (group ``'engine'``: an engine lag, a
second-order engine) are the **engine** modes.  The others are named by speed, as for a classical aircraft:

* longitudinal: the two fastest roots are the **short period** (a complex pair, or two real roots
  when the vehicle is statically unstable, e.g. with its c.g. aft of the neutral point), the next
  two the **phugoid**, the rest the **height mode**;
* lateral: by the physics of the eigenvector, not by speed.  Each root's *participation factors*
  (|left x right eigenvector| per state, summing to 1: scale-free, Verghese, Perez-Arriaga & Schweppe,
  IEEE Trans. PAS-101, 1982) are summed over the Dutch-roll states (sideslip ``beta`` and yaw rate
  ``r``), the roll rate ``p`` and the bank angle ``phi`` (and heading ``psi``).  A root with half or
  more of its participation in beta and r is a **Dutch roll** (a complex pair) or **Dutch roll
  (real)** (the pair split into two real roots, one of them divergent, when the vehicle is
  directionally unstable: the GHV above Mach 5.5); of the others, a real root mostly in p is the
  **roll** mode, one mostly in phi the **spiral**, and a complex pair is a coupled oscillation,
  **roll-Dutch roll (coupled)** when p outweighs phi, else **roll-spiral (coupled)** (the lateral
  phugoid).  So a root keeps its name along a sweep while its physics stays, and a Monte Carlo
  column of the Dutch roll tracks the same root at every Mach.  A model without these states has
  its lateral roots named by speed as before (complex: Dutch roll; real: roll, then spiral).

For an unstable real root the time constant is negative: minus the time to grow by e.
"""
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Mode:
    """One eigenvalue (or complex pair) with its characteristics (time in s, frequency in rad/s)."""

    name: str
    eigenvalue: complex
    natural_frequency_rad_s: float
    damping_ratio: float
    time_constant_s: float
    period_s: float
    stable: bool
    dominant_states: tuple
    group: str
    participation: tuple = ()     # (state, participation factor) pairs above 0.05, largest first

    def as_dict(self):
        d = asdict(self)
        d["eigenvalue"] = [self.eigenvalue.real, self.eigenvalue.imag]
        d["participation"] = dict(self.participation)
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in d.items()}


#: the typical perturbation size of a state whose signal gives none, for ranking dominant states
TYPICAL_DEFAULT = 0.1


def modes(lin):
    """The modes of ``lin`` (a :class:`~ghv_casadi.analysis.linearize.LinearModel`), longitudinal first."""
    names = lin.state_names
    A = np.asarray(lin.A)
    lam, vec = np.linalg.eig(A)
    try:
        left = np.linalg.inv(vec)            # rows: the left eigenvectors, normalised to left @ vec = I
    except np.linalg.LinAlgError:            # a defective matrix: the pseudo-inverse is the best there is
        left = np.linalg.pinv(vec)
    groups = lin.groups("state")
    eng = [i for i, g in enumerate(groups) if g == "engine"]
    eng_lam = np.linalg.eigvals(A[np.ix_(eng, eng)]) if eng else np.array([])
    typical = np.array([t or TYPICAL_DEFAULT for t in (lin.state_typical or [None] * len(names))])
    lat = np.array([g == "lateral" for g in groups])
    out, used = [], np.zeros(len(lam), bool)
    for k in range(len(lam)):
        if used[k] or lam[k].imag < 0:
            continue
        used[k] = True
        if lam[k].imag > 0:   # its conjugate
            mates = np.flatnonzero(~used & np.isclose(lam, np.conj(lam[k]), rtol=1e-9, atol=1e-12))
            if mates.size:
                used[mates[0]] = True
        v = np.abs(vec[:, k])
        group = "lateral" if np.linalg.norm(v[lat]) > np.linalg.norm(v[~lat]) else "longitudinal"
        w = v / typical
        w = w / (w.max() or 1.0)
        dominant = tuple(names[i] for i in np.argsort(-w)[:3] if w[i] > 0.05)
        engine = eng_lam.size and np.min(np.abs(eng_lam - lam[k])) <= 0.05 * abs(lam[k]) + 1e-9
        pf = np.abs(vec[:, k] * left[k, :])
        pf = pf / (pf.sum() or 1.0)
        part = tuple((names[i], float(pf[i])) for i in np.argsort(-pf) if pf[i] > 0.05)
        out.append(_characterise(lam[k], dominant, "engine" if engine else group, part))
    named = _name(out, names)
    order = {"longitudinal": 0, "lateral": 1, "engine": 2}
    return sorted(named, key=lambda m: (order[m.group], -m.natural_frequency_rad_s))


def _characterise(lam, dominant, group, participation=()):
    wn = float(abs(lam))
    zeta = float(-lam.real / wn) if wn > 0 else float("nan")
    tau = float(-1.0 / lam.real) if lam.real != 0 else float("inf")
    period = float(2 * np.pi / abs(lam.imag)) if lam.imag != 0 else float("inf")
    return Mode("", complex(lam), wn, zeta, tau, period, bool(lam.real < 0), dominant, group, participation)


#: the lateral states whose participation names a root (see the module docstring)
DUTCH_ROLL_STATES, ROLL_STATES, SPIRAL_STATES = ("beta", "r"), ("p",), ("phi", "psi")


def _share(m, states):
    return sum(v for n, v in m.participation if n in states)


def _lateral_names(lat, state_names):
    """{id: name} of the lateral roots by their participation (None: the model lacks the states)."""
    if not {*DUTCH_ROLL_STATES, *ROLL_STATES} <= set(state_names):
        return None
    names = {}
    real = [m for m in lat if not m.eigenvalue.imag]
    for m in lat:
        dr, roll, spiral = (_share(m, s) for s in (DUTCH_ROLL_STATES, ROLL_STATES, SPIRAL_STATES))
        if dr >= 0.5:
            names[id(m)] = "Dutch roll" if m.eigenvalue.imag else "Dutch roll (real)"
        elif m.eigenvalue.imag:
            names[id(m)] = "roll-Dutch roll (coupled)" if roll >= spiral else "roll-spiral (coupled)"
    rest = [m for m in real if id(m) not in names]
    if rest:
        roll = max(rest, key=lambda m: (_share(m, ROLL_STATES) - _share(m, SPIRAL_STATES), abs(m.eigenvalue)))
        if _share(roll, ROLL_STATES) >= _share(roll, SPIRAL_STATES):
            names[id(roll)] = "roll"
        for m in rest:
            if id(m) not in names:
                names[id(m)] = "spiral" if _share(m, SPIRAL_STATES) >= _share(m, ROLL_STATES) else "lateral (real)"
    return names


def _name(ms, state_names=()):
    from dataclasses import replace
    names = {}

    def roots(m):
        return 2 if m.eigenvalue.imag else 1

    lon = sorted([m for m in ms if m.group == "longitudinal"], key=lambda m: -abs(m.eigenvalue))
    count = 0
    for m in lon:
        if count < 2:
            base = "short period"
        elif count < 4:
            base = "phugoid"
        else:
            base = "height mode"
        names[id(m)] = base if (m.eigenvalue.imag or base == "height mode") else f"{base} (real)"
        count += roots(m)
    lat = [m for m in ms if m.group == "lateral"]
    physical = _lateral_names(lat, state_names)
    if physical is not None:
        names.update(physical)
        lat = []
    osc = sorted([m for m in lat if m.eigenvalue.imag], key=lambda m: -abs(m.eigenvalue))
    real = sorted([m for m in lat if not m.eigenvalue.imag], key=lambda m: -abs(m.eigenvalue))
    for m in osc:
        names[id(m)] = "Dutch roll" if not any(v == "Dutch roll" for v in names.values()) else "lateral oscillation"
    roll = [m for m in real if "p" in m.dominant_states[:2]]
    if roll:
        names[id(roll[0])] = "roll"
    rest = [m for m in real if id(m) not in names]
    if rest:
        names[id(rest[-1])] = "spiral"
    for m in [m for m in real if id(m) not in names]:
        names[id(m)] = "Dutch roll (real)" if not osc else "lateral (real)"
    for m in ms:
        if m.group == "engine":
            names[id(m)] = "engine"
    return [replace(m, name=names.get(id(m), "other")) for m in ms]
