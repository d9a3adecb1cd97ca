"""Optimal-control problem statements: phases over the project's models, and objectives.

Everything is in library units (ft, lbf, s, rad); problem files (:mod:`.problem_file`) convert at
the edge.  A bound is a ``(lower, upper)`` pair (``lower == upper`` fixes the value; infinities
leave it free).
"""
from dataclasses import dataclass, field

import numpy as np

from ..core.model import Model
from ..errors import GHVInputError
from .transcription import TRANSCRIPTIONS

#: the most mesh intervals a phase may have (the NLP's own size limit usually binds first)
MAX_INTERVALS = 1_000_000


@dataclass
class Phase:
    """One phase of a trajectory.

    Attributes
    ----------
    model : Model
        Its states and controls (with their units, scales and bounds) are the phase's.
    intervals : int
        Number of mesh intervals.
    transcription : str
        A name in :data:`~.transcription.TRANSCRIPTIONS` (built in: 'trapezoidal',
        'hermite_simpson', 'radau').
    degree : int
        Collocation points per interval (for the transcriptions that have a degree: Radau).
    initial_time_s, final_time_s : (float, float)
        Bounds of the phase's start and end times; equal bounds fix them.
    initial, final : dict
        ``{state name: (lower, upper)}`` at the phase's start and end.
    initial_outputs, final_outputs : dict
        ``{output name: (lower, upper)}`` at the phase's start and end (e.g. a final Mach number, or
        the Mach number where a phase hands over to the next).  With Radau collocation the start has
        no control of its own; the first collocation point's control is used there.
    state_bounds, control_bounds : dict
        ``{name: (lower, upper)}`` over the whole phase (intersected with the signal table's).
    path : dict
        ``{output name: (lower, upper)}`` at every collocation point.
    guess : dict
        ``{'initial': {state: value}, 'final': {state: value}, 'controls': {control: value or
        (start, end)}, 'final_time_s': value, 'trajectory': TrajectoryGuess}``; the trajectory's
        histories give the signals the other entries do not name; missing values are taken from
        the bounds.
    mesh : sequence of float, optional
        Interval boundaries in [0, 1] (default uniform); set by mesh refinement.
    params : array, optional
        The model's parameters the phase is solved with (default the model's).
    vehicle_params : array, optional
        Where ``params`` hold *design margins* (a problem file's ``design_margins``: the plan made for
        a vehicle with, e.g., a supersonic drag 15 % above the data's, so that a draggier vehicle can
        follow it), the parameters of the vehicle itself, which a flight of the plan flies and a
        dispersion is drawn about; None: ``params`` (:attr:`flown_params`).
    """

    model: Model
    name: str = "phase"
    intervals: int = 50
    transcription: str = "hermite_simpson"
    degree: int = 3
    initial_time_s: tuple = (0.0, 0.0)
    final_time_s: tuple = (1.0, 1e5)
    initial: dict = field(default_factory=dict)
    final: dict = field(default_factory=dict)
    state_bounds: dict = field(default_factory=dict)
    control_bounds: dict = field(default_factory=dict)
    path: dict = field(default_factory=dict)
    guess: dict = field(default_factory=dict)
    params: object = None
    mesh: object = None
    initial_outputs: dict = field(default_factory=dict)
    final_outputs: dict = field(default_factory=dict)
    vehicle_params: object = None

    @property
    def flown_params(self):
        """The vehicle's parameters: :attr:`vehicle_params`, or ``params`` where the phase has no
        design margins."""
        return self.params if self.vehicle_params is None else self.vehicle_params

    @property
    def design_margins(self):
        """``{parameter name: (the plan's value, the vehicle's)}`` where they differ (library units)."""
        if self.vehicle_params is None:
            return {}
        a, b = np.asarray(self.params, float), np.asarray(self.vehicle_params, float)
        return {n: (float(a[i]), float(b[i])) for i, n in enumerate(self.model.params.names) if a[i] != b[i]}

    def __post_init__(self):
        if self.transcription not in TRANSCRIPTIONS:
            raise GHVInputError(f"transcription: {self.transcription!r} is not one of {', '.join(TRANSCRIPTIONS)}")
        if int(self.intervals) < 1:
            raise GHVInputError(f"intervals: must be >= 1, got {self.intervals}")
        if int(self.intervals) > MAX_INTERVALS:
            raise GHVInputError(f"intervals: {self.intervals:,} is more than the limit of {MAX_INTERVALS:,} a phase")
        if not 1 <= int(self.degree) <= 9:
            raise GHVInputError(f"degree: must be 1..9, got {self.degree}")
        m = self.model
        for where, table, names in (("initial", m.states, self.initial), ("final", m.states, self.final),
                                    ("state_bounds", m.states, self.state_bounds),
                                    ("control_bounds", m.controls, self.control_bounds),
                                    ("path", m.outputs, self.path),
                                    ("initial_outputs", m.outputs, self.initial_outputs),
                                    ("final_outputs", m.outputs, self.final_outputs)):
            for name, (lo, hi) in names.items():
                table.index(name)
                if lo > hi:
                    raise GHVInputError(f"{where}.{name}: lower bound {lo:g} > upper bound {hi:g} (phase {self.name})")
        for name, (lo, hi) in (("initial_time_s", self.initial_time_s), ("final_time_s", self.final_time_s)):
            if lo > hi:
                raise GHVInputError(f"{name}: lower bound {lo:g} > upper bound {hi:g} (phase {self.name})")
        if self.final_time_s[1] <= 0 or self.final_time_s[1] <= self.initial_time_s[0]:
            raise GHVInputError(f"final_time_s: the phase would end (at most {self.final_time_s[1]:g} s) before it "
                                f"starts (at least {self.initial_time_s[0]:g} s) (phase {self.name})")
        if self.initial_time_s[1] < 0:
            raise GHVInputError(f"initial_time_s: a phase cannot start before t = 0 (phase {self.name})")
        if self.mesh is None:
            self.mesh = np.linspace(0.0, 1.0, int(self.intervals) + 1)
        self.mesh = np.asarray(self.mesh, dtype=float)
        self.intervals = len(self.mesh) - 1
        if self.params is None:
            self.params = m.default_params
        if self.vehicle_params is not None and np.shape(self.vehicle_params) != np.shape(self.params):
            raise GHVInputError(f"vehicle_params: {np.shape(self.vehicle_params)} values for the "
                                f"{np.shape(self.params)} parameters (phase {self.name})")

    def bounds(self, kind):
        """Lower and upper bound vectors of the states or controls over the phase."""
        table = self.model.states if kind == "states" else self.model.controls
        extra = self.state_bounds if kind == "states" else self.control_bounds
        lo, hi = table.lower.copy(), table.upper.copy()
        for name, (a, b) in extra.items():
            i = table.index(name)
            lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
        return lo, hi


@dataclass(frozen=True, eq=False)
class TrajectoryGuess:
    """A phase's guess as histories (e.g. read from an earlier solution's file): times ``t`` [s],
    increasing, and ``{name: values}`` of states and controls at them (library units); the phase's
    guess is their linear interpolation in the normalised time (t - t[0]) / (t[-1] - t[0])."""

    t: np.ndarray
    states: dict
    controls: dict
    source: str = ""

    def __post_init__(self):
        t = np.asarray(self.t, float)
        if t.ndim != 1 or len(t) < 2 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) >= 0) or t[-1] <= t[0]:
            raise GHVInputError(f"guess trajectory{' ' + self.source if self.source else ''}: need two or more "
                                "finite, non-decreasing times spanning a positive duration")
        for name, v in {**self.states, **self.controls}.items():
            v = np.asarray(v, float)
            if v.shape != t.shape or not np.all(np.isfinite(v)):
                raise GHVInputError(f"guess trajectory{' ' + self.source if self.source else ''}: {name}: need "
                                    f"{len(t)} finite values, one a time")

    def at(self, tau, kind):
        """``{name: values}`` of the ``kind`` ('states' or 'controls') at the normalised times ``tau``."""
        t = np.asarray(self.t, float)
        s = (t - t[0]) / (t[-1] - t[0])
        return {k: np.interp(tau, s, np.asarray(v, float)) for k, v in getattr(self, kind).items()}


@dataclass
class Objective:
    """What to optimise.

    Attributes
    ----------
    kind : {'final', 'integral', 'final_time'}
        ``'final'``: a state or an output at the end of ``phase`` (Mayer); ``'integral'``: the integral of an
        output over every phase (Lagrange); ``'final_time'``: the end time of the last phase.
    name : str
        The state or output.
    sense : {'min', 'max'}
    phase : int
        For ``'final'``: the phase (default the last).
    rate_penalty : dict
        ``{control name: weight}``: adds ``weight * integral of (du/dtau)^2 dtau`` of each named
        control (scaled by its signal scale, tau the phase's normalised time) over every phase that
        has it to the minimised cost, discretised as ``sum (du_k)^2 / dtau_k`` between consecutive
        control points.  A small weight removes chattering on singular arcs, where the optimum
        would switch a control back and forth and mesh refinement cannot converge (1e-5 and 1e-4
        in the GHV mission files; what each costs in the objective is measured in docs/mission.md).
        The reported objective leaves the penalty out (:attr:`.solution.Solution.rate_penalty`
        holds it).
    """

    kind: str
    name: str = ""
    sense: str = "min"
    phase: int = -1
    rate_penalty: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.kind not in ("final", "integral", "final_time"):
            raise GHVInputError(f"objective: kind {self.kind!r} is not 'final', 'integral' or 'final_time'")
        if self.sense not in ("min", "max"):
            raise GHVInputError(f"objective: sense {self.sense!r} is not 'min' or 'max'")
        for name, weight in self.rate_penalty.items():
            if isinstance(weight, bool) or not isinstance(weight, (int, float)) or not 0 <= weight < np.inf:
                raise GHVInputError(f"objective.rate_penalty.{name}: expected a weight >= 0, got {weight!r}")


@dataclass
class Problem:
    """A trajectory optimisation problem: phases in sequence, linked by state and time continuity.

    Consecutive phases share the states of the same name (continuity at the junction) and time
    (the next phase starts when the previous ends), so engine-mode phases can switch at free times.
    ``link_controls``: the controls that are continuous across the junctions too (each phase's first
    control point equals the previous phase's last, where both phases have the control); the others
    may step there.  ``jettison``: the states that may drop across a junction (the next phase starts
    at or below the previous phase's end, never above): a fuel dump or a stage dropped there,
    instantaneous.
    """

    name: str
    phases: list[Phase]
    objective: Objective
    description: str = ""
    ipopt_options: dict = field(default_factory=dict)
    mesh_tolerance: float = None      # refine the mesh to this scaled interval error (None: no refinement)
    corridor_psf: list = None         # dynamic-pressure lines drawn on the plots
    source: str = ""                  # the problem file, if any
    relax_first: list = None          # path constraints left out of a first solve that warms the full one
    link_controls: list = None        # controls continuous across the phase junctions
    jettison: list = None             # states that may drop (never rise) across the junctions

    def __post_init__(self):
        if not self.phases:
            raise GHVInputError(f"phases: a problem needs at least one phase ({self.name})")
        for name in self.relax_first or ():
            if not any(name in ph.path for ph in self.phases):
                raise GHVInputError(f"relax_first: {name!r} is not a path constraint of any phase")
        for name in self.jettison or ():
            if sum(name in ph.model.states for ph in self.phases) < 2:
                raise GHVInputError(f"jettison: {name!r} is not a state of two phases or more")
        for name in self.link_controls or ():
            if sum(name in ph.model.controls for ph in self.phases) < 2:
                raise GHVInputError(f"link_controls: {name!r} is not a control of two phases or more")
        o = self.objective
        m = self.phases[o.phase].model
        if o.kind == "final" and o.name not in m.states and o.name not in m.outputs:
            raise GHVInputError(f"objective: unknown state or output {o.name!r}; valid: "
                                f"{', '.join(m.states.names + m.outputs.names)}")
        for name in o.rate_penalty:
            if not any(name in ph.model.controls for ph in self.phases):
                raise GHVInputError(f"objective.rate_penalty: {name!r} is not a control of any phase; valid: "
                                    f"{', '.join(self.phases[0].model.controls.names)}")
        if o.kind == "integral":
            for ph in self.phases:
                if o.name not in ph.model.outputs:
                    raise GHVInputError(f"objective: unknown output {o.name!r} of phase {ph.name}; valid: "
                                        f"{', '.join(ph.model.outputs.names)}")
