"""A liquid-propellant rocket's specific impulse and propellant split.

Isp(p) = Isp_vac - (Isp_vac - Isp_sl) p / p_sl: at a fixed propellant flow the thrust of a nozzle is
its vacuum thrust less the ambient pressure times the exit area, so Isp falls linearly with the
ambient pressure p from its vacuum value to its sea-level value at p_sl = 2116.2 lbf/ft^2.  The
propellant weight flow T / Isp is oxidiser and fuel in the mixture ratio r (oxidiser share
r / (1 + r)).  Default values: the LOX/LH2 RS-25 (``models/ghv/propulsion.json``).
"""
from dataclasses import dataclass

from ...core.data import number, require
from ...errors import DataFileError, GHVInputError
from .propulsion_base import ROCKET_ISP_LIMIT_S

#: US76 sea-level pressure [lbf/ft^2]
SEA_LEVEL_PRESSURE_PSF = 2116.22


@dataclass(frozen=True)
class Rocket:
    """Isp [s] vs ambient pressure and the propellant split of a rocket (see the module docstring)."""

    isp_vacuum_s: float
    isp_sea_level_s: float
    mixture_ratio: float
    propellants: str = ""
    source: str = ""

    def __post_init__(self):
        if not 0 < self.isp_sea_level_s <= self.isp_vacuum_s <= ROCKET_ISP_LIMIT_S:
            raise GHVInputError(f"rocket Isp: need 0 < sea level ({self.isp_sea_level_s:g} s) <= vacuum "
                                f"({self.isp_vacuum_s:g} s) <= {ROCKET_ISP_LIMIT_S:g} s (a chemical rocket)")
        if not self.mixture_ratio > 0:
            raise GHVInputError(f"rocket mixture ratio: must be positive, got {self.mixture_ratio!r}")

    @classmethod
    def from_data(cls, doc, path, isp_vacuum_s=None, isp_sea_level_s=None):
        vac = isp_vacuum_s or number(doc, "isp_vacuum_s", path)
        sl = isp_sea_level_s or number(doc, "isp_sea_level_s", path)
        if isp_vacuum_s and not isp_sea_level_s:
            sl = min(sl, vac)
        if isp_sea_level_s and not isp_vacuum_s:
            vac = max(vac, sl)
        try:
            return cls(vac, sl, number(doc, "mixture_ratio_oxidiser_to_fuel", path),
                       require(doc, "propellants", path, str), require(doc, "source", path, str))
        except GHVInputError as exc:
            if isp_vacuum_s or isp_sea_level_s:
                raise
            raise DataFileError(path, "rocket_propellant", str(exc)) from None

    @property
    def oxidiser_share(self):
        """Oxidiser weight per weight of propellant, r / (1 + r)."""
        return self.mixture_ratio / (1.0 + self.mixture_ratio)

    def isp(self, pressure_psf=None):
        """Isp [s] at the ambient pressure [lbf/ft^2] (None: vacuum); symbolic or numeric."""
        if pressure_psf is None:
            return self.isp_vacuum_s
        return self.isp_vacuum_s - (self.isp_vacuum_s - self.isp_sea_level_s) * pressure_psf / SEA_LEVEL_PRESSURE_PSF

    def describe(self):
        return {"rocket_propellants": self.propellants, "rocket_isp_vacuum_s": self.isp_vacuum_s,
                "rocket_isp_sea_level_s": self.isp_sea_level_s, "rocket_mixture_ratio": self.mixture_ratio}
