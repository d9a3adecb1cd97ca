"""The GHV combined-cycle engine of Keshmiri et al.: turbojet, ramjet, rocket, blended smoothly in Mach.

Sources and every reading of the garbled formulas of the papers are in ``models/ghv/propulsion.json``
beside the numbers (Keshmiri et al., AIAA 2006-6694 and 2006-8087, for thrust, K05 for the cycle
ranges, NASA TM-102610 Fig. 35 for the air-breathing specific impulse, the RS-25 for the rocket's).
Summary:

* T_turbojet = PLA * max(0, 2.99e5 - 10 h + 1.33e-4 h^2 - 6.48e-10 h^3 + 3750 M)
* T_ramjet   = PLA * max(0, 3.94e5 M - 6.97e5 M^2 + ... + 753 M^7)
* T_rocket   = max(0, -5.43e4 + 0.664 h + (3.24e5 + 0.374 h) PLA) below 57,000 ft,
  max(0, -1.64e4 + 345,295 PLA) above, the branches blended over +-1,000 ft
* T = w_tj T_turbojet + w_ram T_ramjet + w_rk T_rocket with C2 Mach weights over 1.75-2.25 and
  3.75-4.25; thrust acts along body x through the c.g. (TM p. 11)
* propellant weight flow = (w_tj T_turbojet + w_ram T_ramjet) / Isp_air(M) + T_rocket,total / Isp_rocket(p):
  the air-breathers burn hydrogen at the TM Fig. 35 Isp (1,500-3,500 s); the rocket burns LOX/LH2
  at Isp_vac - (Isp_vac - Isp_sl) p / p_sl (452.3 s in vacuum, 366 s at sea level), 6/7 of its flow
  liquid oxygen
* with ``rocket_augmentation``: a second throttle ``rocket_throttle`` adds (1 - w_rk) rocket_throttle
  T_rocket(PLA = 1), a rocket burning beside the air-breathers wherever the main throttle does not
  already run it (thrust in proportion to its throttle: no dead band, nothing at zero).

"max(0, .)" is the smooth, strictly positive 0.5 (x + sqrt(x^2 + eps^2)) with eps = 2,000 lbf
(error below 7 lbf where the thrust exceeds 150,000 lbf; 1,000 lbf at the zero crossing), so
thrust is non-negative, continuous and C-infinity apart from the C2 blends.  The rocket's smooth
max leaves ~61 lbf at PLA = 0; (1 - PLA) times that residual is subtracted, so every cycle gives
exactly zero thrust and propellant flow at zero throttle (a glider burns nothing).  Altitude h in ft,
PLA (throttle) in [0, 1], thrust in lbf.
"""
import casadi as ca

from ...core.data import number, numbers, require
from ...core.signals import Signal
from ...core.smooth import smooth_max0, smootherstep
from ...errors import DataFileError, GHVInputError
from .propulsion_base import ROCKET_ISP_LIMIT_S, Engine, clip_isp
from .rocket import Rocket

DEFAULT_FILE = "ghv/propulsion.json"
MODES = ("turbojet", "ramjet", "rocket")
THROTTLE = Signal("throttle", "-", 1.0, 0.0, 1.0, "engine throttle (PLA) command, 0..1", "longitudinal", "throttle")
ROCKET_THROTTLE = Signal("rocket_throttle", "-", 1.0, 0.0, 1.0,
                         "throttle of the augmenting rocket beside the air-breathers, 0..1", "longitudinal",
                         "throttle")


class CombinedCycleEngine(Engine):
    """Thrust and propellant flow of the GHV engine of Keshmiri et al. as CasADi expressions (see the
    module docstring).

    Parameters
    ----------
    options : PropulsionOptions, optional
    path : str or Path, optional
        Data file (default ``models/ghv/propulsion.json``).
    """

    name = "keshmiri"

    def __init__(self, options=None, path=None):
        doc = self._load(options, path, DEFAULT_FILE)
        p = self.path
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
        self.rocket = Rocket.from_data(require(doc, "rocket_propellant", p, dict), p,
                                       self.options.rocket_isp_vacuum_s, self.options.rocket_isp_sea_level_s)
        self.controls = [THROTTLE] + ([ROCKET_THROTTLE] if self.options.rocket_augmentation else [])
        self.cycles = {"turbojet": {"kind": "air-breathing", "isp_max_s": self.isp_air_breathing_max()},
                       "ramjet": {"kind": "air-breathing", "isp_max_s": self.isp_air_breathing_max()},
                       "rocket": {"kind": "rocket", "isp_max_s": self.rocket.isp_vacuum_s}}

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

    def isp_air_breathing_max(self):
        """The largest air-breathing Isp of the fit over Mach 0-25 [s]."""
        import numpy as np
        m = np.linspace(0.0, 25.0, 2501)
        return float(np.max(self._horner([float(c) for c in self._isp], m)))

    def cycle_thrust(self, throttle, mach, altitude_ft):
        """Thrust [lbf] of each cycle alone at this throttle: ``{turbojet, ramjet, rocket}``."""
        h = ca.fmax(altitude_ft, 0.0)
        c = self._tj
        tj = c["constant"] + h * (c["h"] + h * (c["h^2"] + h * c["h^3"])) + c["mach"] * mach
        ram = self._horner(self._ram, mach)
        eps = self._eps
        return {"turbojet": throttle * smooth_max0(tj, eps), "ramjet": throttle * smooth_max0(ram, eps),
                "rocket": self.rocket_thrust(throttle, altitude_ft)}

    def rocket_thrust(self, throttle, altitude_ft):
        """The rocket polynomial's thrust [lbf] at this throttle and altitude."""
        h = ca.fmax(altitude_ft, 0.0)
        lo, hi = self._rk_below, self._rk_above
        rk_lo = lo["constant"] + lo["h"] * h + (lo["pla"] + lo["h_pla"] * h) * throttle
        rk_hi = hi["constant"] + hi["pla"] * throttle
        s = smootherstep(h, self._rk_h - 1000.0, self._rk_h + 1000.0)
        rk_off = (1.0 - s) * lo["constant"] + lo["h"] * h * (1.0 - s) + s * hi["constant"]
        # minus the smooth max's residual at PLA = 0 (<= 61 lbf), scaled by (1 - PLA): an engine at
        # zero throttle gives exactly zero thrust and flow; still >= PLA * that residual >= 0
        return (smooth_max0((1.0 - s) * rk_lo + s * rk_hi, self._eps)
                - (1.0 - throttle) * smooth_max0(rk_off, self._eps))

    def symbolic(self, u, mach, altitude_ft, qbar_psf=None, pressure_psf=None, speed_ft_s=None):
        """``{thrust_lbf, fuel_flow_lbf_s, oxidiser_flow_lbf_s, isp_s, rocket_thrust_lbf, w_turbojet,
        w_ramjet, w_rocket}`` expressions; ``u``: ``{'throttle': PLA[, 'rocket_throttle': PLA]}``;
        ``pressure_psf``: ambient pressure [lbf/ft^2] (the rocket's Isp; None: vacuum)."""
        throttle = u["throttle"]
        cyc = self.cycle_thrust(throttle, mach, altitude_ft)
        w = self.mode_weights(mach)
        air = w[0] * cyc["turbojet"] + w[1] * cyc["ramjet"]
        rocket = w[2] * cyc["rocket"]
        if self.options.rocket_augmentation:
            # throttled in proportion to its flow (no dead band): nothing at zero rocket throttle
            rocket = rocket + (1.0 - w[2]) * u["rocket_throttle"] * self.rocket_thrust(1.0, altitude_ft)
        thrust = air + rocket
        isp_rk = self.rocket.isp(pressure_psf)
        rocket_flow = rocket / isp_rk
        # the air-breathers' Isp within the first law at stoichiometric (the lowest bound for phi <= 1)
        air_limit = self.isp_limit(self._speed(mach, altitude_ft, speed_ft_s), 1.0)
        isp_air = clip_isp(self.isp_air_breathing(mach), air_limit)
        flow = air / isp_air + rocket_flow
        # effective Isp; the 1e-6 lbf/s keeps it defined (the air-breather's) at zero thrust
        isp = (thrust + 1e-6 * isp_air) / (flow + 1e-6)
        limit = (thrust + 1e-6 * air_limit) / (air / air_limit + rocket / ROCKET_ISP_LIMIT_S + 1e-6)
        return {"thrust_lbf": thrust, "fuel_flow_lbf_s": flow,
                "oxidiser_flow_lbf_s": rocket_flow * self.rocket.oxidiser_share, "isp_s": isp, "isp_limit_s": limit,
                "rocket_thrust_lbf": rocket, "w_turbojet": w[0], "w_ramjet": w[1], "w_rocket": w[2]}

    def describe(self):
        return {**self.options.as_dict(), "propulsion_source": self.source,
                "mode_windows_mach": {k: list(v) for k, v in self.windows.items()}, **self.rocket.describe()}
