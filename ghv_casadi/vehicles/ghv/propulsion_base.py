"""What every engine model shares (:class:`Engine`, :class:`PropulsionOptions`) and the first-law
bounds of the specific impulse (:func:`air_breathing_isp_limit`, :func:`clip_isp`,
:data:`ROCKET_ISP_LIMIT_S`).  The engine models (:mod:`.keshmiri`, :mod:`.tm102610`, :mod:`.rocket`)
import this module, and the package re-exports it: no import cycle inside the package.
"""
from dataclasses import dataclass

from ...core.data import load_json, models_dir, require
from ...errors import GHVInputError
from ...units import G0_FT_S2  # standard gravity, the weight unit of Isp

MODELS = ("keshmiri", "tm102610")
#: lower heating value of hydrogen, the fuel of every engine here [BTU/lbm]: 119.96 MJ/kg (US DOE
#: Hydrogen Program, Hydrogen Data Book); the energy checks of the trajectories bound by it
HYDROGEN_LHV_BTU_PER_LBM = 51574.0
#: the upper bound on a chemical rocket's specific impulse [s] that this library accepts: LOX/LH2,
#: the best flown propellant pair, reaches ~465 s in vacuum with a large nozzle (RL10B-2)
ROCKET_ISP_LIMIT_S = 480.0
#: stoichiometric fuel-air mass ratio of hydrogen in air: H2 + 1/2 O2 takes 7.937 kg of oxygen a kg of
#: hydrogen, 34.3 kg of air at its oxygen mass fraction 0.2314
HYDROGEN_STOICHIOMETRIC_FAR = 0.02916
#: 1 BTU/lbm in ft^2/s^2 (778.169 ft lbf/BTU x 32.174 lbm ft/(lbf s^2))
BTU_PER_LBM_FT2_S2 = 25037.0
#: the smoothing half-width [s] of the Isp limits (the clipped Isp is <= the limit everywhere)
ISP_CLIP_ZONE_S = 20.0


def _min(a, b, zone):
    """A smooth min(a, b) that never exceeds either: a - rounded_ramp(a - b) (exact where |a - b| > zone)."""
    from ...core.smooth import rounded_ramp
    return a - rounded_ramp(a - b, zone)


def air_breathing_isp_limit(speed_ft_s, phi, lhv_btu_per_lbm=HYDROGEN_LHV_BTU_PER_LBM,
                            stoichiometric_far=HYDROGEN_STOICHIOMETRIC_FAR, max_overall_efficiency=None):
    """The first-law bound on an air-breather's specific impulse [s] at flight speed ``speed_ft_s``
    and equivalence ratio ``phi`` (CasADi expression or float).

    Per unit mass of captured air, the fuel added is f = phi f_st; the heat released counts only the
    fuel that can burn, min(phi, 1) f_st LHV (beyond stoichiometric the fuel only adds mass).  The
    jet's kinetic energy cannot exceed the captured air's plus that heat::

        (1 + f) V_e^2 / 2 <= V^2 / 2 + min(phi, 1) f_st LHV
        Isp <= ((1 + f) V_e - V) / (f g0)

    (pressure thrust and the fuel's own kinetic energy neglected).  With ``max_overall_efficiency``
    (eta0 = T V / (fuel flow x LHV), e.g. 0.5), also Isp <= eta0 LHV / (g0 V).  The bound is
    infinite at phi = 0 (no fuel); phi is floored at 1e-4 to keep it finite.
    """
    import casadi as ca

    from ...core.smooth import rounded_ramp
    lhv = lhv_btu_per_lbm * BTU_PER_LBM_FT2_S2
    phi = ca.fmax(phi, 1e-4)
    burnt = phi - rounded_ramp(phi - 1.0, 0.05)          # min(phi, 1), smooth
    f = phi * stoichiometric_far
    v = ca.fmax(speed_ft_s, 1.0)
    v_jet = ca.sqrt((v * v + 2.0 * burnt * stoichiometric_far * lhv) / (1.0 + f))
    bound = ((1.0 + f) * v_jet - v) / (f * G0_FT_S2)
    if max_overall_efficiency is not None:
        bound = _min(bound, max_overall_efficiency * lhv / (G0_FT_S2 * v), ISP_CLIP_ZONE_S)
    return bound


def clip_isp(isp_s, limit_s):
    """``isp_s`` clipped smoothly (C3) below ``limit_s``: never above it, exact more than
    :data:`ISP_CLIP_ZONE_S` below it."""
    return _min(isp_s, limit_s, ISP_CLIP_ZONE_S)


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
    max_overall_efficiency : float or None
        A knock-down of the air-breathing cycles: their overall efficiency eta0 = Isp g0 V / LHV is
        held at or below this (e.g. 0.5), on top of the first-law bound
        (:func:`air_breathing_isp_limit`); None (default): the first law only.  Above Mach 18 the TM
        deck reaches eta0 = 0.60-0.67, an ideal cycle's level.
    """

    model: str = "keshmiri"
    engine_lag_s: float | None = None
    turbojet_to_ramjet_mach: tuple | None = None
    ramjet_to_rocket_mach: tuple | None = None
    rocket_isp_vacuum_s: float | None = None
    rocket_isp_sea_level_s: float | None = None
    rocket_augmentation: bool = False
    max_equivalence_ratio: float | None = None
    max_overall_efficiency: float | None = None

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
        eta = self.max_overall_efficiency
        if eta is not None and not (isinstance(eta, (int, float)) and 0.05 <= eta <= 1.0):
            raise GHVInputError(f"max_overall_efficiency: must be in [0.05, 1] (or None), got {eta!r}")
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
                "max_equivalence_ratio": self.max_equivalence_ratio,
                "max_overall_efficiency": self.max_overall_efficiency}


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

    def symbolic(self, u, mach, altitude_ft, qbar_psf, pressure_psf, speed_ft_s=None):
        """``{thrust_lbf, fuel_flow_lbf_s, oxidiser_flow_lbf_s, isp_s, isp_limit_s}`` (and
        model-specific parts) as expressions; ``u``: ``{control name: expression}``;
        ``fuel_flow_lbf_s`` is the whole propellant weight flow (the weight state falls by it);
        ``isp_limit_s`` the physical bound on ``isp_s`` there (the first law for the air-breathing
        cycles, :data:`ROCKET_ISP_LIMIT_S` for a rocket); ``speed_ft_s`` the airspeed (None: Mach
        times the US76 speed of sound at ``altitude_ft``)."""
        raise NotImplementedError

    @staticmethod
    def _speed(mach, altitude_ft, speed_ft_s):
        if speed_ft_s is not None:
            return speed_ft_s
        from ...physics.atmosphere import US76
        return mach * US76(smooth=True).symbolic(altitude_ft)["speed_of_sound"]

    def isp_limit(self, speed_ft_s, phi):
        """:func:`air_breathing_isp_limit` with this engine's efficiency option."""
        return air_breathing_isp_limit(speed_ft_s, phi, self.fuel_heating_value_btu_per_lbm,
                                       max_overall_efficiency=self.options.max_overall_efficiency)

    def evaluate(self, u, mach, altitude_ft, qbar_psf, pressure_psf):
        """Numeric :meth:`symbolic` (floats)."""
        import casadi as ca
        out = self.symbolic({k: ca.DM(v) for k, v in u.items()}, ca.DM(mach), ca.DM(altitude_ft),
                            ca.DM(qbar_psf), ca.DM(pressure_psf))
        return {k: float(ca.evalf(v)) for k, v in out.items()}

    def describe(self):
        raise NotImplementedError
