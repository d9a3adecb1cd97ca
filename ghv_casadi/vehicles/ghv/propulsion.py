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
from ...units import G0_FT_S2  # noqa: F401 (standard gravity, the weight unit of Isp; re-exported)
from .propulsion_base import (  # noqa: F401 (the package's interface)
    BTU_PER_LBM_FT2_S2,
    HYDROGEN_LHV_BTU_PER_LBM,
    HYDROGEN_STOICHIOMETRIC_FAR,
    ISP_CLIP_ZONE_S,
    MODELS,
    ROCKET_ISP_LIMIT_S,
    Engine,
    PropulsionOptions,
    _min,
    air_breathing_isp_limit,
    clip_isp,
)


def build_engine(options=None):
    """The engine model that ``options`` (:class:`PropulsionOptions`) names."""
    options = options or PropulsionOptions()
    if options.model == "tm102610":
        from .engine_deck import EngineDeck
        return EngineDeck(options)
    from .combined_cycle import CombinedCycleEngine
    return CombinedCycleEngine(options)


def __getattr__(name):          # the engine classes, imported on first use
    if name == "CombinedCycleEngine":
        from .combined_cycle import CombinedCycleEngine
        return CombinedCycleEngine
    if name == "EngineDeck":
        from .engine_deck import EngineDeck
        return EngineDeck
    raise AttributeError(name)
