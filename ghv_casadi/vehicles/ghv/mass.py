"""Mass properties of the GHV as smooth functions of weight (300,000 -> 140,000 lb).

Source: NASA TM-102610 Fig. 33 (read by eye; ``models/ghv/mass_properties.json``). The c.g. position
x_cg (ft, positive aft of the moment reference centre) is a least-squares cubic in weight (residuals
<= 0.06 ft, within the +-0.1 ft reading accuracy); Ixx and Iyy = Izz are least-squares quadratics of
log10(I) in weight. Products of inertia are zero (TM). Weight falls by the engine's fuel flow, dW/dt
= -T / Isp (TM p. 11); the equations of motion carry weight as a state.

All fits are smooth polynomials, usable with CasADi symbols or floats.  They are meant for the
range of the data, 140,000-300,000 lb; outside it they extrapolate the quadratics.
"""
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ...core.data import load_json, models_dir, number, numbers, require
from ...errors import DataFileError
from ...units import G0_FT_S2

DEFAULT_FILE = "ghv/mass_properties.json"


@dataclass(frozen=True)
class MassProperties:
    """Mass properties at one weight (numeric)."""

    weight_lbf: float
    mass_slug: float
    xcg_aft_of_mrc_ft: float
    ixx_slug_ft2: float
    iyy_slug_ft2: float
    izz_slug_ft2: float


class MassModel:
    """Smooth fits of c.g. and inertias vs weight.

    Parameters
    ----------
    path : str or Path, optional
        Data file (default ``models/ghv/mass_properties.json``).
    """

    def __init__(self, path=None):
        self.path = path or (models_dir() / DEFAULT_FILE)
        doc = load_json(self.path)
        self.source = require(doc, "source", self.path, str)
        self.gross_weight_lbf = number(doc, "gross_weight_lbf", self.path)
        self.empty_weight_lbf = number(doc, "empty_weight_lbf", self.path)
        w = np.array(numbers(doc, "weight_lbf", self.path))
        self.data = {"weight_lbf": w}
        for key in ("ixx_slug_ft2", "iyy_slug_ft2", "izz_slug_ft2", "xcg_aft_of_mrc_ft"):
            vals = np.array(numbers(doc, key, self.path, length=len(w)))
            if key.startswith("i") and np.any(vals <= 0):
                raise DataFileError(self.path, key, "inertias must be positive")
            self.data[key] = vals
        if not 0 < self.empty_weight_lbf < self.gross_weight_lbf:
            raise DataFileError(self.path, "empty_weight_lbf", "must be positive and below gross_weight_lbf")
        # fits in the normalised weight s = W / 1e5 (well conditioned)
        s = w / 1e5
        self._xcg = np.polyfit(s, self.data["xcg_aft_of_mrc_ft"], 3)
        self._logi = {k: np.polyfit(s, np.log10(self.data[k]), 2)
                      for k in ("ixx_slug_ft2", "iyy_slug_ft2", "izz_slug_ft2")}

    @property
    def fuel_capacity_lbf(self):
        return self.gross_weight_lbf - self.empty_weight_lbf

    @staticmethod
    def _poly(c, s):
        out = c[0]
        for ci in c[1:]:
            out = out * s + ci
        return out

    def symbolic(self, weight_lbf):
        """``{mass_slug, xcg_aft_of_mrc_ft, ixx_slug_ft2, iyy_slug_ft2, izz_slug_ft2}`` expressions."""
        s = weight_lbf / 1e5
        out = {"mass_slug": weight_lbf / G0_FT_S2, "xcg_aft_of_mrc_ft": self._poly(self._xcg, s)}
        for k, c in self._logi.items():
            out[k] = ca.exp(np.log(10.0) * self._poly(c, s))
        return out

    def __call__(self, weight_lbf):
        """Numeric :class:`MassProperties` at ``weight_lbf``."""
        out = self.symbolic(ca.DM(float(weight_lbf)))
        return MassProperties(float(weight_lbf), *(float(out[k]) for k in
                              ("mass_slug", "xcg_aft_of_mrc_ft", "ixx_slug_ft2", "iyy_slug_ft2", "izz_slug_ft2")))
