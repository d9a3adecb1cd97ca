"""Corrected subsonic and supersonic elevon sets for the Keshmiri aerodynamic model, from the NASA
TM-102610 data.

Why.  In the supersonic regime of the K05 fits (Keshmiri et al., AIAA 2005-6257) the elevon lift
increment has no linear term and a large even one (+2.72e-4 delta^2): trailing-edge-up deflection
*adds* lift below Mach ~3.5 (Mach 2, alpha 4 deg: C_L 0.115 at +20/+20, 0.131 at -20/-20, 0.046
undeflected; checked term by term against the paper: the transcription is faithful).  The TM's
own elevon data (Figs. 8-9) are odd in deflection with lift falling for trailing edge up (per elevon
at alpha 4 deg, +20 / -20 deg: Mach 1.5 -0.040 / +0.054, Mach 2.5 -0.0136 / +0.0136, Mach 4.0
-0.0085 / +0.0099), and the K05 supersonic C_m,delta is 20-60 % of the TM's below Mach 4.

What.  :class:`TMSupersonicElevons` gives the per-elevon C_L, C_D and C_m increments of the TM
(Figs. 8/9, 3/4, 22/23; ``models/ghv/aero_tm102610_elevons.json``) at the panels Mach 0.9, 1.5, 2.5
and 4.0, which bracket the supersonic regime of the fits (its blend weight is non-zero from Mach 0.9
to 4.0).  The right- and left-elevon figures agree within their reading uncertainty (symmetry), so
one table serves both surfaces: their mean.  Values that could not be read (four C_D points at
Mach 1.5, alpha -1..0, inside clusters of overlapping markers) are filled by linear interpolation
along alpha from their neighbours.  Interpolation is the rounded-linear
:class:`~ghv_casadi.core.interpolation.SmoothTable` in Mach, alpha and deflection.

Subsonic.  The K05 subsonic elevon drag fit has the wrong sign at Mach 0.3 and is 2.3 times too
negative at Mach 0.9 against the TM's Fig. 3 (both elevons +20 deg trailing edge up at alpha 12 deg
drove the total C_D to -0.003 near Mach 0.9).  :class:`TMElevons` with the panels
:data:`SUBSONIC_PANELS` (Mach 0.3, 0.7, 0.9 and, for the transonic blend window, 1.5) gives the
subsonic set's elevon C_L, C_D and C_m the same way (``AeroOptions.subsonic_elevons``).

What is missing.  The TM figures digitised here cover lift, drag and pitching moment; the elevons'
side-force, rolling- and yawing-moment increments of the supersonic set stay the K05 fits.
The TM data step between Mach 1.5 (panel code) and 2.5 (hypersonic code): C_L,delta drops fourfold;
the table interpolates across that step as the TM prescribes (linearly).
"""
import numpy as np

from ...core.data import load_json, models_dir, require
from ...core.interpolation import SmoothTable
from ...errors import DataFileError

DEFAULT_FILE = "ghv/aero_tm102610_elevons.json"
#: the TM panels used for the supersonic regime
MACH_PANELS = (0.9, 1.5, 2.5, 4.0)
#: the TM panels used for the subsonic regime (its blend weight is non-zero up to Mach 1.1)
SUBSONIC_PANELS = (0.3, 0.7, 0.9, 1.5)
CORNER = 0.15
_FIGURES = {"CL": ("CL_delta_a", "CL_delta_e"), "CD": ("CD_delta_a", "CD_delta_e"), "Cm": ("Cm_delta_a", "Cm_delta_e")}


def _fill_along_alpha(values, alpha):
    """NaNs of ``values[mach][deflection][alpha]`` filled by linear interpolation (extrapolation at
    the ends) along alpha."""
    out = values.copy()
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            row = out[i, j]
            bad = np.isnan(row)
            if bad.any():
                good = ~bad
                a, v = np.asarray(alpha)[good], row[good]
                slope = (v[1] - v[0]) / (a[1] - a[0])
                row[bad] = np.where(np.asarray(alpha)[bad] < a[0], v[0] + slope * (np.asarray(alpha)[bad] - a[0]),
                                    np.interp(np.asarray(alpha)[bad], a, v))
    return out


class TMElevons:
    """Per-elevon ``{CL, CD, Cm}`` increments of the TM on the Mach panels ``panels`` (see the module
    docstring), held flat outside them.

    Parameters
    ----------
    path : str or Path, optional
        Data file (default ``models/ghv/aero_tm102610_elevons.json``).
    remove_residuals : bool
        Subtract the zero-deflection readings (0 within a pixel or two), so an undeflected elevon
        adds nothing (the meaning of an increment).
    panels : tuple of float
        The TM Mach panels to interpolate over (default :data:`MACH_PANELS`, the supersonic set's).
    """

    def __init__(self, path=None, remove_residuals=True, panels=MACH_PANELS):
        self.path = path or (models_dir() / DEFAULT_FILE)
        doc = load_json(self.path)
        self.source = require(doc, "source", self.path, str)
        self.remove_residuals = remove_residuals
        self.tables, self.data = {}, {}
        for coeff, (right_key, left_key) in _FIGURES.items():
            right, left = require(doc, right_key, self.path, dict), require(doc, left_key, self.path, dict)
            mach = list(require(right, "mach", self.path, list))
            alpha = list(require(right, "alpha_deg", self.path, list))
            delta = list(require(right, "deflection_deg", self.path, list))
            try:
                rows = [mach.index(m) for m in panels]
            except ValueError:
                raise DataFileError(self.path, f"{right_key}.mach", f"needs the panels {panels}") from None
            vals = []
            for fig in (right, left):
                v = np.array([[[np.nan if x is None else x for x in a] for a in d] for d in fig["values"]], float)
                vals.append(v[rows])
            r, lft = vals
            both = np.where(np.isnan(r), lft, np.where(np.isnan(lft), r, 0.5 * (r + lft)))
            both = _fill_along_alpha(both, alpha)
            if remove_residuals:
                both = both - both[:, [delta.index(0)], :]
            self.data[coeff] = both
            self.tables[coeff] = SmoothTable([list(panels), delta, alpha], both, CORNER,
                                             ["mach", "elevon deflection", "alpha"])

    def increment(self, coeff, mach, alpha_deg, delta_deg):
        """One elevon's increment of ``coeff`` ('CL', 'CD' or 'Cm'); angles in degrees (zero at zero
        deflection exactly when residuals are removed: the rounded corner at 0 deg is subtracted too)."""
        t = self.tables[coeff]
        out = t(mach, delta_deg, alpha_deg)
        return out - t(mach, 0.0, alpha_deg) if self.remove_residuals else out


class TMSupersonicElevons(TMElevons):
    """:class:`TMElevons` on the supersonic panels Mach 0.9-4.0 (:data:`MACH_PANELS`)."""

    def __init__(self, path=None, remove_residuals=True):
        super().__init__(path, remove_residuals, MACH_PANELS)
