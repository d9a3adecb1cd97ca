"""Engine models of the GHV, named and selectable (``PropulsionOptions.model``).

* ``'keshmiri'`` (:mod:`.keshmiri`): the turbojet, ramjet and rocket thrust polynomials of Keshmiri
  et al. (AIAA 2006-6694, 2006-8087), blended in Mach; the air-breathing cycles burn hydrogen at the
  NASA TM-102610 Fig. 35 specific impulse, the rocket burns LOX/LH2 at a rocket's (:mod:`.rocket`).
  Throttle: PLA in [0, 1].  Option: rocket augmentation (a second throttle for a rocket that runs
  beside the air-breathing cycles).
* ``'tm102610'`` (:mod:`.tm102610`): the NASA TM-102610 hydrogen engine deck, thrust coefficient
  C_T(M, q, phi) = thrust / q and Isp(M, q, phi) from its Figs. 34-35.  Throttle: the fuel
  equivalence ratio phi.

Every engine has the same interface (:class:`Engine`): its controls as
:class:`~ghv_casadi.core.signals.Signal` objects, ``symbolic(u, mach, altitude_ft, qbar_psf,
pressure_psf)`` returning thrust [lbf], propellant weight flow [lbf/s] (fuel plus oxidiser),
oxidiser weight flow [lbf/s] and the effective Isp [s], the physical class of each cycle (for the
Isp checks) and ``describe()``, the options record kept in every result.
"""
from dataclasses import dataclass

from ...core.data import load_json, models_dir, require
from ...errors import GHVInputError

MODELS = ("keshmiri", "tm102610")
#: lower heating value of hydrogen, the fuel of every engine here [BTU/lbm]: 119.96 MJ/kg (US DOE
#: Hydrogen Program, Hydrogen Data Book); the energy checks of the trajectories bound by it
HYDROGEN_LHV_BTU_PER_LBM = 51574.0
#: the upper bound on a chemical rocket's specific impulse [s] that this library accepts: LOX/LH2,
#: the best flown propellant pair, reaches ~465 s in vacuum with a large nozzle (RL10B-2)
ROCKET_ISP_LIMIT_S = 480.0


@dataclass(frozen=True)
class PropulsionOptions:
    """Options of the engine model.

    Attributes
    ----------
    model : {'keshmiri', 'tm102610'}
        The engine model (see the package docstring).
    engine_lag_s : float or None
        Time constant [s] of a first-order lag of thrust behind its command (a ``thrust_state``
        state in the equations of motion); None (default): no lag.
    turbojet_to_ramjet_mach, ramjet_to_rocket_mach : (float, float) or None
        ``keshmiri`` only: Mach window of the C2 blend from one cycle to the next; None (default):
        the windows of ``models/ghv/propulsion.json`` (1.75-2.25 and 3.75-4.25).
    rocket_isp_vacuum_s, rocket_isp_sea_level_s : float or None
        ``keshmiri`` only: the rocket's Isp [s] in vacuum and at sea level (between them it varies
        linearly with the ambient pressure); None: the LOX/LH2 values of the data file (RS-25:
        452 s and 366 s).  At most :data:`ROCKET_ISP_LIMIT_S`.
    rocket_augmentation : bool
        ``keshmiri`` only: a second control ``rocket_throttle`` (0..1) runs the rocket beside the
        air-breathing cycles (its thrust fades out through the ramjet-to-rocket window, where the
        main throttle takes the rocket over).
    max_equivalence_ratio : float or None
        ``tm102610`` only: upper bound of the throttle phi (default 10, the TM's range).
    """

    model: str = "keshmiri"
    engine_lag_s: float | None = None
    turbojet_to_ramjet_mach: tuple | None = None
    ramjet_to_rocket_mach: tuple | None = None
    rocket_isp_vacuum_s: float | None = None
    rocket_isp_sea_level_s: float | None = None
    rocket_augmentation: bool = False
    max_equivalence_ratio: float | None = None

    KESHMIRI_ONLY = ("turbojet_to_ramjet_mach", "ramjet_to_rocket_mach", "rocket_isp_vacuum_s",
                     "rocket_isp_sea_level_s")

    def __post_init__(self):
        if self.model not in MODELS:
            raise GHVInputError(f"model: {self.model!r} is not one of {', '.join(MODELS)}")
        for name in ("engine_lag_s", "rocket_isp_vacuum_s", "rocket_isp_sea_level_s", "max_equivalence_ratio"):
            v = getattr(self, name)
            if v is not None and not (v > 0):
                raise GHVInputError(f"{name}: must be positive (or None), got {v!r}")
        for name in ("rocket_isp_vacuum_s", "rocket_isp_sea_level_s"):
            v = getattr(self, name)
            if v is not None and v > ROCKET_ISP_LIMIT_S:
                raise GHVInputError(f"{name}: {v:g} s is above what a chemical rocket can reach "
                                    f"(<= {ROCKET_ISP_LIMIT_S:g} s; LOX/LH2 ~450 s in vacuum)")
        if not isinstance(self.rocket_augmentation, bool):
            raise GHVInputError(f"rocket_augmentation: expected true or false, got {self.rocket_augmentation!r}")
        for name in ("turbojet_to_ramjet_mach", "ramjet_to_rocket_mach"):
            v = getattr(self, name)
            if v is not None:
                if len(v) != 2 or not 0 < v[0] < v[1]:
                    raise GHVInputError(f"{name}: expected (start, end) Mach with 0 < start < end, got {v!r}")
                object.__setattr__(self, name, (float(v[0]), float(v[1])))
        if self.model != "keshmiri":
            for name in self.KESHMIRI_ONLY + ("rocket_augmentation",):
                if getattr(self, name):
                    raise GHVInputError(f"{name}: applies to the 'keshmiri' engine only, not {self.model!r}")
        if self.model != "tm102610" and self.max_equivalence_ratio is not None:
            raise GHVInputError(f"max_equivalence_ratio: applies to the 'tm102610' engine only, not {self.model!r}")

    def as_dict(self):
        return {"propulsion_model": self.model, "engine_lag_s": self.engine_lag_s,
                "turbojet_to_ramjet_mach": self.turbojet_to_ramjet_mach,
                "ramjet_to_rocket_mach": self.ramjet_to_rocket_mach,
                "rocket_isp_vacuum_s": self.rocket_isp_vacuum_s,
                "rocket_isp_sea_level_s": self.rocket_isp_sea_level_s,
                "rocket_augmentation": self.rocket_augmentation,
                "max_equivalence_ratio": self.max_equivalence_ratio}


class Engine:
    """What every engine model gives (see the package docstring).

    Attributes
    ----------
    name : str
        The model name (one of :data:`MODELS`).
    controls : list of Signal
        The engine's controls, in order (``throttle`` first).
    cycles : dict
        ``{cycle: {'kind': 'air-breathing' | 'rocket', 'isp_max_s': float}}``: the physical class
        of each cycle and the highest Isp it can burn at (the checks of the tests and trajectories).
    windows : dict
        ``{name: (start, end)}``: Mach windows where the engine changes mode (none for a deck).
    """

    name = ""
    fuel_heating_value_btu_per_lbm = HYDROGEN_LHV_BTU_PER_LBM
    controls = ()
    cycles = {}
    windows = {}

    def _load(self, options, path, default_file):
        """Options (checked to name this engine), path and source; returns the data file's document."""
        self.options = options or PropulsionOptions(model=self.name)
        if self.options.model != self.name:
            raise GHVInputError(f"model: {type(self).__name__} is the {self.name!r} engine, not "
                                f"{self.options.model!r}")
        self.path = path or (models_dir() / default_file)
        doc = load_json(self.path)
        self.source = require(doc, "source", self.path, str)
        return doc

    def symbolic(self, u, mach, altitude_ft, qbar_psf, pressure_psf):
        """``{thrust_lbf, fuel_flow_lbf_s, oxidiser_flow_lbf_s, isp_s}`` (and model-specific parts)
        as expressions; ``u``: ``{control name: expression}``; ``fuel_flow_lbf_s`` is the whole
        propellant weight flow (the weight state falls by it)."""
        raise NotImplementedError

    def evaluate(self, u, mach, altitude_ft, qbar_psf, pressure_psf):
        """Numeric :meth:`symbolic` (floats)."""
        import casadi as ca
        out = self.symbolic({k: ca.DM(v) for k, v in u.items()}, ca.DM(mach), ca.DM(altitude_ft),
                            ca.DM(qbar_psf), ca.DM(pressure_psf))
        return {k: float(ca.evalf(v)) for k, v in out.items()}

    def describe(self):
        raise NotImplementedError


def build_engine(options=None):
    """The engine model that ``options`` (:class:`PropulsionOptions`) names."""
    options = options or PropulsionOptions()
    if options.model == "tm102610":
        from .tm102610 import EngineDeck
        return EngineDeck(options)
    from .keshmiri import CombinedCycleEngine
    return CombinedCycleEngine(options)


def __getattr__(name):          # the engine classes, imported on first use
    if name == "CombinedCycleEngine":
        from .keshmiri import CombinedCycleEngine
        return CombinedCycleEngine
    if name == "EngineDeck":
        from .tm102610 import EngineDeck
        return EngineDeck
    raise AttributeError(name)
