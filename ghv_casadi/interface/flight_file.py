"""Flight files (TOML): a plan flown in 6-DOF, the file ``ghv fly`` reads besides a problem file.

A flight file names the problem whose plan is flown and how (the guidance, its clock, its altitude
loop, the RK4 step); the conventions (units, unknown keys, errors naming the file and the key) are the
problem files'.  ``[flight]`` is the table a Monte Carlo file's flight study has too
(:func:`flight_options` reads both)::

    [fly]
    name = "fly_ascent_guided"
    description = "..."
    problem = "ascent_guided.toml"     # a problem file's path, or a name in the installed ocp/ folder

    [flight]
    guidance = "tvlqr"                 # or "none": the alpha hold alone
    schedule = "time"                  # or "energy": the plan's clock paced by the vehicle's energy
    altitude = "geometric"             # or "density": the altitude loop flies the plan's air density
    step = { value = 0.01, unit = "s" }

The shipped ones are ``scenarios/fly_*.toml``.
"""
from dataclasses import dataclass

from ..control.tracking import SCHEDULES
from ..errors import GHVInputError
from ..optimal_control.flight import ALTITUDES, GUIDANCE
from . import problem_file
from .scenario_file import resolve
from .toml_reader import TomlReader

#: the RK4 step a flown plan may take [s]
STEP_RANGE_S = (1e-4, 0.05)
#: each [flight] choice: (valid values, default)
CHOICES = {"guidance": (GUIDANCE, "tvlqr"), "schedule": (SCHEDULES, "time"), "altitude": (ALTITUDES, "geometric")}
DEFAULT_STEP_S = 0.01


@dataclass(frozen=True)
class FlightFile:
    """A flight file read: ``problem`` the resolved problem file's path; ``guidance``, ``schedule``,
    ``altitude`` as :func:`~ghv_casadi.optimal_control.flight.fly_solution` takes them (``'none'`` for
    no guidance); ``dt_s`` the RK4 step [s]."""

    name: str
    description: str
    path: str
    problem: str
    guidance: str
    schedule: str
    altitude: str
    dt_s: float


def is_flight_file(path):
    """Whether the TOML file at ``path`` is a flight file (has a top-level ``[fly]`` table)."""
    return "fly" in TomlReader(path).read()


def defaults():
    """The settings of a flight no file or flag chooses: ``{'guidance', 'schedule', 'altitude', 'dt_s'}``."""
    return {**{key: default for key, (_, default) in CHOICES.items()}, "dt_s": DEFAULT_STEP_S}


def check_choices(chosen, fail):
    """Check guidance/schedule/altitude/step ``chosen`` ({key: value}); ``fail(key, reason)`` raises."""
    for key, (valid, _) in CHOICES.items():
        if chosen[key] not in valid:
            fail(key, f"{chosen[key]!r} is not one of {', '.join(valid)}")
    if chosen["guidance"] == "none" and (chosen["schedule"] != "time" or chosen["altitude"] != "geometric"):
        fail("guidance", "'none' flies the plan's time table: no schedule or altitude to choose")
    lo, hi = STEP_RANGE_S
    step = chosen["dt_s"]
    if not lo <= step <= hi:                            # NaN fails both comparisons
        fail("step", f"{step:g} s is outside {lo:g}..{hi:g} s (the RK4 step)")


def flight_options(r, doc):
    """The ``[flight]`` table of ``doc`` (read by :class:`TomlReader` ``r``) -> ``{'guidance', 'schedule',
    'altitude', 'dt_s'}``, each checked, the defaults where a key is missing."""
    fl = r.table(doc["flight"], "flight") if "flight" in doc else {}
    r.check_keys(fl, {"guidance", "step", "schedule", "altitude"}, "flight")
    chosen = {**defaults(), **{key: fl[key] for key in CHOICES if key in fl}}
    if "step" in fl:
        chosen["dt_s"] = r.bound(fl["step"], "s", "flight.step")[0]

    def fail(key, reason):
        r.fail(f"flight.{key}", reason)
    check_choices(chosen, fail)
    return chosen


def load(path):
    """Read a flight file (a path or the name of a shipped one in ``scenarios/``) -> :class:`FlightFile`
    (errors name the file and the key; the problem file is resolved and read, not solved)."""
    path = resolve(path)
    r = TomlReader(path)
    doc = r.read()
    r.check_keys(doc, {"fly", "flight"}, "")
    fly = r.table(doc.get("fly") or r.fail("fly", "missing"), "fly")
    r.check_keys(fly, {"name", "description", "problem"}, "fly")
    if not isinstance(fly.get("name"), str):
        r.fail("fly.name", "missing (a string)")
    if not isinstance(fly.get("description", ""), str):
        r.fail("fly.description", "a string is required")
    if not isinstance(fly.get("problem"), str):
        r.fail("fly.problem", "a problem file's path or built-in name (a string) is required")
    try:
        problem = str(problem_file.resolve(fly["problem"]))
        problem_file.load(problem)
    except GHVInputError as exc:
        r.fail("fly.problem", str(exc))
    return FlightFile(fly["name"], fly.get("description", ""), str(path), problem, **flight_options(r, doc))
