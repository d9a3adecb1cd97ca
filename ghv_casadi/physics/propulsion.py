"""The GHV combined-cycle engine: turbojet, ramjet, rocket, blended smoothly in Mach.

Sources and every reading of the garbled formulas of the papers are in ``models/ghv/propulsion.json``
beside the numbers (Keshmiri et al., AIAA 2006-6694 and 2006-8087, for thrust, K05 for the cycle ranges, NASA TM-102610
Fig. 35 for the specific impulse).  Summary:

* T_turbojet = PLA * max(0, 2.99e5 - 10 h + 1.33e-4 h^2 - 6.48e-10 h^3 + 3750 M)
* T_ramjet   = PLA * max(0, 3.94e5 M - 6.97e5 M^2 + ... + 753 M^7)
* T_rocket   = max(0, -5.43e4 + 0.664 h + (3.24e5 + 0.374 h) PLA) below 57,000 ft,
  max(0, -1.64e4 + 345,295 PLA) above, the branches blended over +-1,000 ft
* T = w_tj T_turbojet + w_ram T_ramjet + w_rk T_rocket with C2 Mach weights over 1.75-2.25 and
  3.75-4.25; thrust acts along body x through the c.g. (TM p. 11)
* fuel (weight) flow = T / Isp(M) [lbf/s], Isp from TM Fig. 35 (or ``rocket_isp_s`` for the rocket
  share)

"max(0, .)" is the smooth, strictly positive 0.5 (x + sqrt(x^2 + eps^2)) with eps = 2,000 lbf
(error below 7 lbf where the thrust exceeds 150,000 lbf; 1,000 lbf at the zero crossing), so
thrust is non-negative, continuous and C-infinity apart from the C2 blends.  Altitude h in ft,
PLA (throttle) in [0, 1], thrust in lbf.
"""
from dataclasses import dataclass

import casadi as ca

from ..core.data import load_json, models_dir, number, numbers, require
from ..core.smooth import smooth_max0, smootherstep
from ..errors import DataFileError, GHVInputError

DEFAULT_FILE = "ghv/propulsion.json"
MODES = ("turbojet", "ramjet", "rocket")


@dataclass(frozen=True)
class PropulsionOptions:
    """Options of the engine model.

    Attributes
    ----------
    rocket_isp_s : float or None
        Isp [s] of the rocket cycle; None (default): the TM Fig. 35 air-breather Isp for all cycles.
    engine_lag_s : float or None
        Time constant [s] of a first-order lag of thrust behind its command (a ``thrust`` state in
        the equations of motion); None (default): no lag.
    turbojet_to_ramjet_mach, ramjet_to_rocket_mach : (float, float) or None
        Mach window of the C2 blend from one cycle to the next; None (default): the windows of
        ``models/ghv/propulsion.json`` (1.75-2.25 and 3.75-4.25, from the papers' M 2 and K05's M 4).
    """

    rocket_isp_s: float | None = None
    engine_lag_s: float | None = None
    turbojet_to_ramjet_mach: tuple | None = None
    ramjet_to_rocket_mach: tuple | None = None

    def __post_init__(self):
        for name in ("rocket_isp_s", "engine_lag_s"):
            v = getattr(self, name)
            if v is not None and not (v > 0):
                raise GHVInputError(f"{name}: must be positive (or None), got {v!r}")
        for name in ("turbojet_to_ramjet_mach", "ramjet_to_rocket_mach"):
            v = getattr(self, name)
            if v is not None:
                if len(v) != 2 or not 0 < v[0] < v[1]:
                    raise GHVInputError(f"{name}: expected (start, end) Mach with 0 < start < end, got {v!r}")
                object.__setattr__(self, name, (float(v[0]), float(v[1])))

    def as_dict(self):
        return {"rocket_isp_s": self.rocket_isp_s, "engine_lag_s": self.engine_lag_s,
                "turbojet_to_ramjet_mach": self.turbojet_to_ramjet_mach,
                "ramjet_to_rocket_mach": self.ramjet_to_rocket_mach}


class CombinedCycleEngine:
    """Thrust and fuel flow of the GHV engine as CasADi expressions (see the module docstring)."""

    def __init__(self, options=None, path=None):
        self.options = options or PropulsionOptions()
        self.path = path or (models_dir() / DEFAULT_FILE)
        doc = load_json(self.path)
        p = self.path
        self.source = require(doc, "source", p, str)
        tj = require(require(doc, "turbojet", p, dict), "thrust_lbf_per_pla", p, dict)
        self._tj = {k: number(tj, k, p) for k in ("constant", "h", "h^2", "h^3", "mach")}
        self._ram = numbers(require(doc, "ramjet", p, dict), "thrust_lbf_per_pla_mach_powers", p)
        rk = require(doc, "rocket", p, dict)
        self._rk_h = number(rk, "low_altitude_ft", p)
        below, above = require(rk, "below", p, dict), require(rk, "above", p, dict)
        self._rk_below = {k: number(below, k, p) for k in ("constant", "h", "pla", "h_pla")}
        self._rk_above = {k: number(above, k, p) for k in ("constant", "pla")}
        win = require(doc, "mode_windows_mach", p, dict)
        self.windows = {k: tuple(numbers(win, k, p, length=2)) for k in ("turbojet_to_ramjet", "ramjet_to_rocket")}
        for k in self.windows:
            override = getattr(self.options, k + "_mach")
            if override is not None:
                self.windows[k] = override
        (a, b), (c, d) = self.windows["turbojet_to_ramjet"], self.windows["ramjet_to_rocket"]
        if not a < b <= c < d:
            if options is not None and (options.turbojet_to_ramjet_mach or options.ramjet_to_rocket_mach):
                raise GHVInputError(f"mode windows: turbojet->ramjet {self.windows['turbojet_to_ramjet']} and "
                                    f"ramjet->rocket {self.windows['ramjet_to_rocket']} must be increasing and "
                                    "not overlap")
            raise DataFileError(p, "mode_windows_mach", "windows must be increasing and not overlap")
        self._isp = numbers(doc, "isp_s_mach_powers", p)
        self._eps = number(doc, "floor_smoothing_lbf", p)

    @staticmethod
    def _horner(coeffs, x):
        out = coeffs[-1]
        for c in reversed(coeffs[:-1]):
            out = out * x + c
        return out

    def mode_weights(self, mach):
        """(turbojet, ramjet, rocket) weights in [0, 1], summing to one."""
        s1 = smootherstep(mach, *self.windows["turbojet_to_ramjet"])
        s2 = smootherstep(mach, *self.windows["ramjet_to_rocket"])
        return (1.0 - s1, s1 * (1.0 - s2), s2)

    def isp_air_breathing(self, mach):
        """Isp [s] of the hydrogen air-breather vs Mach (TM Fig. 35 fit; Mach clipped to 0-25)."""
        return self._horner(self._isp, ca.fmin(ca.fmax(mach, 0.0), 25.0))

    def cycle_thrust(self, throttle, mach, altitude_ft):
        """Thrust [lbf] of each cycle alone at this throttle: ``{turbojet, ramjet, rocket}``."""
        h = ca.fmax(altitude_ft, 0.0)
        c = self._tj
        tj = c["constant"] + h * (c["h"] + h * (c["h^2"] + h * c["h^3"])) + c["mach"] * mach
        ram = self._horner(self._ram, mach)
        lo, hi = self._rk_below, self._rk_above
        rk_lo = lo["constant"] + lo["h"] * h + (lo["pla"] + lo["h_pla"] * h) * throttle
        rk_hi = hi["constant"] + hi["pla"] * throttle
        s = smootherstep(h, self._rk_h - 1000.0, self._rk_h + 1000.0)
        eps = self._eps
        return {"turbojet": throttle * smooth_max0(tj, eps), "ramjet": throttle * smooth_max0(ram, eps),
                "rocket": smooth_max0((1.0 - s) * rk_lo + s * rk_hi, eps)}

    def symbolic(self, throttle, mach, altitude_ft):
        """``{thrust_lbf, fuel_flow_lbf_s, isp_s, w_turbojet, w_ramjet, w_rocket}`` expressions."""
        cyc = self.cycle_thrust(throttle, mach, altitude_ft)
        w = self.mode_weights(mach)
        parts = [wi * cyc[m] for wi, m in zip(w, MODES)]
        thrust = parts[0] + parts[1] + parts[2]
        isp_ab = self.isp_air_breathing(mach)
        if self.options.rocket_isp_s is None:
            isp = isp_ab
        else:
            # thrust share of the rocket; the 1-lbf terms keep it defined (the mode weight) at zero thrust
            share = (parts[2] + w[2]) / (thrust + 1.0)
            isp = 1.0 / ((1.0 - share) / isp_ab + share / self.options.rocket_isp_s)
        return {"thrust_lbf": thrust, "fuel_flow_lbf_s": thrust / isp, "isp_s": isp,
                "w_turbojet": w[0], "w_ramjet": w[1], "w_rocket": w[2]}

    def describe(self):
        return {"propulsion_model": "combined_cycle", "propulsion_source": self.source,
                "mode_windows_mach": {k: list(v) for k, v in self.windows.items()}, **self.options.as_dict()}
