"""The canard of the winged cone: lift, drag and pitching-moment increments, deployed at subsonic speed.

Source: NASA TM-102610 Figs. 6 (C_D,dc), 10 (C_L,dc) and 25 (C_m,dc), APAS data at Mach 0.3, 0.7
and 0.9, alpha -1 ... 12 deg, canard deflection -10 ... 10 deg (positive trailing edge down, TM
p. 6), digitised into ``models/ghv/aero_tm102610_canard.json`` with their uncertainty.  C_m about
the moment reference centre, on S = 3603 ft^2 and c = 80 ft, like the rest of the build-up: the
increments add to C_L, C_D and C_m.

Interpolation: :class:`~ghv_casadi.core.interpolation.SmoothTable` (rounded linear, C2, within the
data's range) in Mach, alpha and deflection, held flat outside the data (below Mach 0.3 the Mach 0.3
values).

**Retraction.**  The TM gives canard data only up to Mach 0.9 and the vehicle flies supersonic
without it.  The increments are multiplied by a retraction factor that falls from 1 at Mach 0.9 to
0 at Mach 1.1 (the C2 :func:`~ghv_casadi.core.smooth.smootherstep`), an assumption of this library:
the canard is deployed below Mach 0.9, retracts through the transonic pass and has no effect above
Mach 1.1, where the vehicle trims on its elevons alone.

The published data hold one surprise (the digitisation checked the marker identification): at
low alpha, +10 deg (trailing edge down) gives a negative lift increment and -10 deg a positive one,
perhaps through the canard's downwash on the wing.  The pitching moment is the canard's use: about
+0.0035 per deg at Mach 0.3, +0.0050 at 0.9 (nose up for trailing edge down).
"""
import numpy as np

from ...core.data import load_json, models_dir, numbers, require
from ...core.interpolation import SmoothTable
from ...core.smooth import smootherstep
from ...errors import DataFileError
from ...units import RAD2DEG

DEFAULT_FILE = "ghv/aero_tm102610_canard.json"
#: Mach window of the retraction (an assumption; see the module docstring)
RETRACTION_MACH = (0.9, 1.1)
#: the canard's deflection range in the data [deg]
DEFLECTION_RANGE_DEG = (-10.0, 10.0)
CORNER = 0.15


class Canard:
    """Canard increments ``{CL, CD, Cm}`` as CasADi expressions (see the module docstring).

    Parameters
    ----------
    path : str or Path, optional
        Data file (default ``models/ghv/aero_tm102610_canard.json``).
    """

    def __init__(self, path=None):
        self.path = path or (models_dir() / DEFAULT_FILE)
        doc = load_json(self.path)
        p = self.path
        self.source = require(doc, "source", p, str)
        self.mach = numbers(doc, "mach", p)
        self.alpha_deg = numbers(doc, "alpha_deg", p)
        self.deflection_deg = numbers(doc, "canard_deflection_deg", p)
        self.tables = {}
        for coeff in ("CL", "CD", "Cm"):
            raw = np.asarray(require(doc, f"{coeff}_dc", p, list), dtype=float)   # [mach][deflection][alpha]
            if raw.shape != (len(self.mach), len(self.deflection_deg), len(self.alpha_deg)):
                raise DataFileError(p, f"{coeff}_dc", "expected [mach][deflection][alpha] values")
            # zero deflection is zero increment by definition; the readings there are 0 within 1-2 px
            raw = raw - raw[:, [self.deflection_deg.index(0.0)], :]
            self.tables[coeff] = SmoothTable([self.mach, self.deflection_deg, self.alpha_deg], raw, CORNER,
                                             ["mach", "canard deflection", "alpha"])
        self.uncertainty = require(doc, "uncertainty", p, dict)

    @staticmethod
    def deployed(mach):
        """The retraction factor: 1 below Mach 0.9, 0 above 1.1 (C2 between)."""
        return 1.0 - smootherstep(mach, *RETRACTION_MACH)

    def symbolic(self, mach, alpha_rad, canard_rad):
        """``{CL, CD, Cm}`` increments (Cm about the moment reference centre)."""
        f = self.deployed(mach)
        a, d = alpha_rad * RAD2DEG, canard_rad * RAD2DEG
        # minus the value at zero deflection: exactly no increment undeflected (the corner of the
        # rounded interpolant at 0 deg is not quite the reading there)
        return {c: f * (t(mach, d, a) - t(mach, 0.0, a)) for c, t in self.tables.items()}

    def describe(self):
        return {"canard_source": self.source, "canard_retraction_mach": list(RETRACTION_MACH)}
