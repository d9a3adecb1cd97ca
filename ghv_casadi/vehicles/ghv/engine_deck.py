"""The NASA TM-102610 hydrogen engine deck of the winged cone: thrust coefficient and Isp vs Mach,
dynamic pressure and fuel equivalence ratio.

Source: Shaughnessy et al., NASA TM-102610 (1990), Fig. 34 (C_T = thrust / q, ft^2) and Fig. 35
(Isp, s), digitised with their uncertainty into ``models/ghv/engine_tm102610.json`` (how each value
was read is in the file).  The engine is one hydrogen-fuelled air-breathing propulsion system over
Mach 0-25 (the TM models no separate cycles and no rocket); its throttle is the fuel equivalence
ratio phi (1: stoichiometric, the best economy; the TM's data run to phi = 10, fuel-rich, where the
thrust is large and the Isp small).

    thrust = q C_T(M, q, phi),   propellant (hydrogen) weight flow = thrust / Isp(M, q, phi)

so thrust vanishes at q = 0 (no air, no thrust) and at phi = 0 (no fuel).  Thrust acts along body x
through the c.g. (TM p. 11).

**Interpolation.**  The TM prescribes linear interpolation between its breakpoints.  The deck uses
:class:`~ghv_casadi.core.interpolation.SmoothTable`: linear interpolation with each corner rounded
over 15 % of the shorter neighbouring spacing (10 % in Mach, with the values corrected so the deck
passes through the breakpoints exactly; C2, exact derivatives in the CasADi graph), in phi
on each panel's own breakpoints, then in q over each panel's legend values, then in Mach over the
panels.  Why not a cubic B-spline (``casadi.interpolant``): the data have sharp changes (C_T halves
from Mach 0.3 to 0.5; Isp falls from 3,725 s to 42 s between phi 0.7 and 3 at Mach 2), where a
spline rings: it overshoots the data, goes non-monotone in phi and can go negative.  The rounded
linear interpolant is (nearly) a convex combination of the data, so it stays within their range
(Isp never above the TM's largest), is monotone in phi wherever the data are (thrust rises with
fuel), and passes through every breakpoint read (each axis's values are corrected for the corner
rounding); all three are tested, against the stated reading uncertainty.
Outside the data (Mach > 25, q > 5,000 psf, phi > 10 or 100) the tables are held flat.

**The first law.**  Fuel-rich, at Mach 5-7.75 and phi >~ 2, the deck's Isp exceeds what the fuel
that can burn allows (:func:`~ghv_casadi.vehicles.ghv.propulsion.air_breathing_isp_limit`: Mach 6, phi 2:
2,780 s against 2,617 s; phi 3: 2,713 s against 1,797 s).  The Isp is clipped smoothly at that bound
(:func:`~ghv_casadi.vehicles.ghv.propulsion.clip_isp`), so the propellant flow is never below what the
thrust costs in energy; the data points above the bound are listed, with the reason, in the data
file's ``flagged_points`` (:func:`first_law_flags`).  ``max_overall_efficiency`` adds a knock-down.
"""
import casadi as ca
import numpy as np

from ...core.data import require
from ...core.interpolation import SmoothLinear
from ...core.signals import Signal
from ...core.smooth import rounded_ramp
from ...errors import DataFileError, GHVInputError
from .propulsion_base import Engine, clip_isp
from .propulsion_base import _min as smooth_min

DEFAULT_FILE = "ghv/engine_tm102610.json"
#: the corner half-width of the interpolation, as a fraction of the shorter neighbouring spacing
#: (narrower in Mach, where the data change fastest: C_T falls by half from Mach 0.3 to 0.5)
CORNER, CORNER_MACH = 0.15, 0.1
#: the TM's range of the equivalence ratio (Figs. 34-35)
PHI_RANGE = (0.0, 10.0)
#: the least Isp the deck gives [s]: the smallest value read (Mach 0.3, phi 100)
ISP_FLOOR_S = 3.0
#: the rounding [s] of the cap at the data's highest Isp (exact more than this below it)
ISP_CAP_ZONE_S = 5.0


class _Panel:
    """One quantity on one Mach panel: a phi interpolant per q curve, and the q interpolation."""

    def __init__(self, entry, qbar, key, path, zero_at_phi0):
        phi = np.asarray(require(entry, "phi_read", path, list), dtype=float)
        rows = np.asarray(require(entry, "values_read_per_q", path, list), dtype=float)
        if rows.shape != (len(qbar), len(phi)) or not np.all(np.isfinite(rows)):
            raise DataFileError(path, key, f"expected {len(qbar)} curves of {len(phi)} finite values")
        if zero_at_phi0:
            phi = phi.copy()
            phi[0], rows = 0.0, rows.copy()
            rows[:, 0] = 0.0
        self.phi = SmoothLinear(phi, CORNER, f"{key}.phi_read")
        # the distinct curves only: where all curves coincide, q drops out
        self.rows = rows
        self.same = bool(np.all(rows == rows[0]))
        self.qbar = None if self.same else SmoothLinear(qbar, CORNER, f"{key}.qbar")
        # the curves' values corrected for the corner rounding (exact at the breakpoints), and as
        # increments along phi: a curve is v0 + sum_i dv_i step_i(phi), the steps shared by all curves
        corrected = (self.rows[:1] if self.same else self.rows) @ self.phi.correction().T
        self.v0, self.dv = corrected[:, 0], np.diff(corrected, axis=1)

    def __call__(self, qbar, phi):
        steps = self.phi.steps(phi)
        if self.same:
            w = [1.0]
        else:
            w = self.qbar.exact_weights(qbar)
        # combine the curves' increments in q first (numbers times weights), then along phi
        v0 = sum(wk * float(self.v0[k]) for k, wk in enumerate(w))
        out = v0
        for i, s in enumerate(steps):
            coeff = sum(wk * float(self.dv[k, i]) for k, wk in enumerate(w))
            out = out + coeff * s
        return out


class EngineDeck(Engine):
    """The TM-102610 engine deck as CasADi expressions (see the module docstring).

    Parameters
    ----------
    options : PropulsionOptions, optional
        ``model='tm102610'``; ``max_equivalence_ratio`` bounds the throttle (default 10).
    path : str or Path, optional
        Data file (default ``models/ghv/engine_tm102610.json``).
    """

    name = "tm102610"

    def __init__(self, options=None, path=None):
        doc = self._load(options, path, DEFAULT_FILE)
        p = self.path
        qbar = require(doc, "qbar_psf", p, list)
        mach_ct = [float(b["mach"]) for b in require(doc, "breakpoints_read_CT", p, list)]
        mach_all = [float(m) for m in require(doc, "mach", p, list)]
        if mach_ct != mach_all or len(qbar) != len(mach_all):
            raise DataFileError(p, "breakpoints_read_CT", "one entry per Mach panel of 'mach', with 'qbar_psf'")
        q_of = dict(zip(mach_all, qbar))
        self.ct_panels = [_Panel(b, q_of[b["mach"]], f"breakpoints_read_CT[{i}]", p, True)
                          for i, b in enumerate(doc["breakpoints_read_CT"])]
        isp_entries = require(doc, "breakpoints_read_isp", p, list)
        self.isp_panels = [_Panel(b, q_of[float(b["mach"])], f"breakpoints_read_isp[{i}]", p, False)
                           for i, b in enumerate(isp_entries)]
        self.mach_ct = SmoothLinear(mach_ct, CORNER_MACH, "mach (C_T)")
        self.mach_isp = SmoothLinear([float(b["mach"]) for b in isp_entries], CORNER_MACH, "mach (Isp)")
        self.uncertainty = require(doc, "uncertainty", p, dict)
        self.data = doc
        phi_max = self.options.max_equivalence_ratio or PHI_RANGE[1]
        if phi_max > PHI_RANGE[1]:
            raise GHVInputError(f"max_equivalence_ratio: {phi_max:g} is beyond the TM data (phi <= {PHI_RANGE[1]:g})")
        self.controls = [Signal("throttle", "-", 1.0, 0.0, phi_max,
                                f"fuel equivalence ratio phi of the TM-102610 engine, 0..{phi_max:g} "
                                "(1: stoichiometric)", "longitudinal", "throttle")]
        isp_max = self._isp_max = max(float(np.max(pn.rows)) for pn in self.isp_panels)
        self.cycles = {"air-breathing": {"kind": "air-breathing", "isp_max_s": isp_max}}
        self.windows = {}

    def thrust_coefficient(self, mach, qbar_psf, phi):
        """C_T = thrust / q [ft^2], zero at phi = 0 exactly (the rounded corner there is subtracted)."""
        w = self.mach_ct.exact_weights(mach)
        return sum(wi * (pn(qbar_psf, phi) - pn(qbar_psf, 0.0)) for wi, pn in zip(w, self.ct_panels))

    def isp(self, mach, qbar_psf, phi):
        """Specific impulse [s]."""
        return sum(w * pn(qbar_psf, phi) for w, pn in zip(self.mach_isp.exact_weights(mach), self.isp_panels))

    def symbolic(self, u, mach, altitude_ft=None, qbar_psf=None, pressure_psf=None, speed_ft_s=None):
        """``{thrust_lbf, fuel_flow_lbf_s, oxidiser_flow_lbf_s, isp_s, isp_deck_s, isp_limit_s}``;
        ``u``: ``{'throttle': phi}``; ``isp_s`` is the deck's Isp clipped at the first-law bound
        ``isp_limit_s`` (the module docstring)."""
        phi = u["throttle"]
        q = ca.fmax(qbar_psf, 0.0)
        thrust = q * self.thrust_coefficient(mach, q, phi)
        # the rounded corners take the Isp slightly negative at Mach 2.0-2.02, phi 3-3.3 (-2 s; the
        # data fall from 1,657 s to 42 s between phi 1.98 and 3.05): floored at the data's least, 3 s,
        deck = ISP_FLOOR_S + rounded_ramp(self.isp(mach, q, phi) - ISP_FLOOR_S, 1.0)
        # and capped at the data's highest (3,725 s): the corner corrections overshoot it by up to
        # 3.4 s between the Mach panels near Mach 2 (a trajectory found it)
        deck = smooth_min(deck, self._isp_max, ISP_CAP_ZONE_S)
        limit = self.isp_limit(self._speed(mach, altitude_ft, speed_ft_s), phi)
        isp = clip_isp(deck, limit)
        return {"thrust_lbf": thrust, "fuel_flow_lbf_s": thrust / isp, "oxidiser_flow_lbf_s": 0.0 * thrust,
                "isp_s": isp, "isp_deck_s": deck, "isp_limit_s": limit}

    def describe(self):
        return {**self.options.as_dict(), "propulsion_source": self.source,
                "throttle": f"equivalence ratio 0..{self.controls[0].upper:g}", "interpolation_corner": CORNER}


#: the speed of sound [ft/s] the data file's first-law flags are computed at: the coldest of the
#: corridor's atmosphere (US76, 216.65 K, 36,089-65,617 ft), where the bound is the highest (the
#: bound falls with speed), so a flagged point is above the bound at every altitude of the corridor
FLAG_SPEED_OF_SOUND_FT_S = 968.08


def first_law_flags(deck, speed_of_sound_ft_s=FLAG_SPEED_OF_SOUND_FT_S):
    """The Isp data points read off TM Fig. 35 that exceed the first-law bound
    (:func:`~ghv_casadi.vehicles.ghv.propulsion.air_breathing_isp_limit` at Mach x ``speed_of_sound_ft_s``):
    ``[{mach, phi, qbar_psf, isp_s, limit_s, reason}]``, phi = 0 (no fuel) skipped."""
    flags = []
    qbar = dict(zip(deck.data["mach"], deck.data["qbar_psf"]))
    for entry in deck.data["breakpoints_read_isp"]:
        m = float(entry["mach"])
        for qb, row in zip(qbar[m], entry["values_read_per_q"]):
            for phi, isp in zip(entry["phi_read"], row):
                if phi <= 0:
                    continue
                limit = float(deck.isp_limit(m * speed_of_sound_ft_s, phi))
                if isp > limit:
                    flags.append({"mach": m, "phi": phi, "qbar_psf": qb, "isp_s": isp, "limit_s": round(limit, 1),
                                  "reason": f"Isp {isp:.0f} s is above the first-law bound {limit:.0f} s (the heat "
                                            f"of the min(phi, 1) = {min(phi, 1.0):g} of stoichiometric fuel that can "
                                            f"burn, the captured air's kinetic energy, at Mach {m:g} x "
                                            f"{speed_of_sound_ft_s:g} ft/s); the model clips it there"})
    return flags
