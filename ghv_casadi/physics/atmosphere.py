"""Atmosphere models: the U.S. Standard Atmosphere 1976 (0-86 km) and an exponential atmosphere.

One implementation, written with CasADi operations, gives both forms: ``atm.symbolic(h)`` returns
expressions for a CasADi symbol, and ``atm(h)`` evaluates numerically (floats or arrays).

Source: *U.S. Standard Atmosphere, 1976*, NOAA-S/T 76-1562 (NOAA, NASA, USAF), section 1.2:
geopotential altitude H = r0 z / (r0 + z) with r0 = 6,356,766 m; the seven layers of molecular-scale
temperature T_M of its Table 4; hydrostatic pressure for linear and isothermal layers; density
rho = P M0 / (R* T_M); speed of sound (gamma R* T_M / M0)^1/2; Sutherland viscosity
beta T^1.5 / (T + S).  Between 80 and 86 km the kinetic temperature is T = T_M (M / M0); the
molecular-weight ratio of the standard's Table 8 (1 at 80 km, 0.999579 at 86 km) is represented by
1 - 1.169e-5 (z_km - 80)^2, within 3.6e-5 of the table.

Smooth form.  T_M is piecewise linear in H, so T, rho and a have corners at the layer boundaries.
With ``smooth=True`` (the form used inside NLPs) each corner of T_M is replaced by a parabola over
+-``smooth_half_width_m`` of geopotential altitude (default 250 m'), making T, rho and a C1; the
pressure is the exact hydrostatic one, which is already C1.  Outside the windows the two forms are
identical; inside, T differs by at most |dL| w / 4 (0.41 K at the tropopause).

Units at the interface (the library's system): altitude in ft (geometric), temperature in degR,
pressure in lbf/ft^2, density in slug/ft^3, speed of sound in ft/s, dynamic viscosity in
slug/(ft s).

Range: 0-282,152 ft (86 km).  The numeric call refuses altitudes outside it.  The symbolic form
continues below 0 with the first layer and, above 86 km, **isothermal at T(86 km) = 186.87 K** (exact
hydrostatic pressure, scale height 5.47 km', the molecular-weight ratio held at its 86-km value): an
extension of ghv_casadi for trajectories that leave the atmosphere (a rocket burn, a coast, an entry
from above it), not part of the standard, whose upper tables (86-1,000 km) have a thermosphere that
warms.  Against those tables (US76 Table 1) the extension's density is +3 % at 100 km, -24 % at
120 km and a factor 24 low at 150 km, where it no longer matters: 2e-9 kg/m^3 at orbital speed is a
dynamic pressure of 6e-5 Pa (1e-6 lbf/ft^2).  Continuing the 71-86 km lapse instead (the form before
this extension) would bring the temperature to zero near 183 km.
"""
import math

import casadi as ca
import numpy as np

from ..core.smooth import smooth_ramp
from ..errors import GHVInputError
from ..units import FT_PER_M, KG_PER_SLUG, M_PER_FT, PA_PER_PSF

# --- constants of US76 (SI) ---
G0 = 9.80665          # m/s^2
R_STAR = 8314.32      # J/(kmol K)
M0 = 28.9644          # kg/kmol
R0 = 6356766.0        # m, effective Earth radius for geopotential altitude
GAMMA = 1.40
BETA_SUTH = 1.458e-6  # kg/(s m K^1/2)
S_SUTH = 110.4        # K
H_BASE = (0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 84852.0)  # m'
#: K/m'; the last, above 84,852 m' (86 km), is ghv_casadi's isothermal extension (module docstring)
LAPSE = (-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3, 0.0)
T_SL, P_SL = 288.15, 101325.0
Z_MAX_M = 86000.0
ALT_MAX_FT = Z_MAX_M * FT_PER_M
_K_MW = 1.169e-5      # 1/km^2, molecular-weight ratio above 80 km (see module docstring)
_GMR = G0 * M0 / R_STAR

FIELDS = ("temperature", "pressure", "density", "speed_of_sound", "viscosity")
UNITS = {"temperature": "degR", "pressure": "lbf/ft^2", "density": "slug/ft^3",
         "speed_of_sound": "ft/s", "viscosity": "slug/(ft s)"}


def _layer_bases():
    tb, pb = [T_SL], [P_SL]
    for i, lapse in enumerate(LAPSE[:-1]):
        dh = H_BASE[i + 1] - H_BASE[i]
        t1 = tb[i] + lapse * dh
        if lapse == 0.0:
            p1 = pb[i] * math.exp(-_GMR * dh / tb[i])
        else:
            p1 = pb[i] * (tb[i] / t1) ** (_GMR / lapse)
        tb.append(t1)
        pb.append(p1)
    return tb, pb


T_BASE, P_BASE = _layer_bases()


def geopotential_m(z_m):
    """Geopotential altitude [m'] from geometric altitude [m]."""
    return R0 * z_m / (R0 + z_m)


class _AtmosphereBase:
    """Shared numeric front end: ``atm(alt_ft)`` -> dict of numpy arrays (see :data:`FIELDS`)."""

    name = "atmosphere"

    @property
    def function(self):
        """``casadi.Function`` altitude_ft -> FIELDS (built on first use)."""
        if getattr(self, "_function", None) is None:
            h = ca.SX.sym("altitude_ft")
            out = self.symbolic(h)
            self._function = ca.Function(self.name, [h], [out[k] for k in FIELDS], ["altitude_ft"], list(FIELDS))
        return self._function

    def __call__(self, altitude_ft):
        h = np.asarray(altitude_ft, dtype=float)
        if not np.all(np.isfinite(h)):
            raise GHVInputError("altitude_ft: non-finite value")
        if np.any(h < -1e-9) or np.any(h > ALT_MAX_FT + 1e-6):
            raise GHVInputError(f"altitude_ft: {h.min():.6g}..{h.max():.6g} ft is outside the valid "
                                f"range 0..{ALT_MAX_FT:.0f} ft (0-86 km) of {self.name}")
        flat = h.reshape(1, -1)
        res = self.function.map(flat.shape[1])(flat) if flat.shape[1] > 1 else self.function(flat)
        return {k: np.asarray(v).reshape(h.shape) if h.shape else float(v) for k, v in zip(FIELDS, res)}


class US76(_AtmosphereBase):
    """U.S. Standard Atmosphere 1976, 0-86 km (see the module docstring for sources and units).

    Parameters
    ----------
    smooth : bool
        True (default): C1 form with the layer corners rounded over +-``smooth_half_width_m``.
        False: the exact piecewise standard.
    smooth_half_width_m : float
        Half width of the rounding window in geopotential metres (default 250).
    """

    def __init__(self, smooth=True, smooth_half_width_m=250.0):
        self.smooth = bool(smooth)
        self.smooth_half_width_m = float(smooth_half_width_m)
        self.name = "us76_smooth" if self.smooth else "us76"

    def options(self):
        return {"model": "US76", "smooth": self.smooth, "smooth_half_width_m": self.smooth_half_width_m}

    def _select(self, hgp, values):
        out = values[0]
        for i in range(1, len(values)):
            out = ca.if_else(hgp >= H_BASE[i], values[i], out)
        return out

    def symbolic(self, altitude_ft):
        """Expressions of :data:`FIELDS` (library units) for geometric altitude ``altitude_ft``."""
        z = altitude_ft * M_PER_FT
        hgp = geopotential_m(z)
        n = len(LAPSE)
        # exact molecular-scale temperature and pressure, layer by layer
        t_layer, p_layer = [], []
        for i in range(n):
            dh = hgp - H_BASE[i]
            t_i = T_BASE[i] + LAPSE[i] * dh
            if LAPSE[i] == 0.0:
                p_i = P_BASE[i] * ca.exp(-_GMR * dh / T_BASE[i])
            else:
                p_i = P_BASE[i] * (T_BASE[i] / t_i) ** (_GMR / LAPSE[i])
            t_layer.append(t_i)
            p_layer.append(p_i)
        p = self._select(hgp, p_layer)
        if self.smooth:
            # T_M as a sum of ramps, each corner rounded: exact outside the windows, C1 everywhere
            tm = T_SL + LAPSE[0] * hgp
            for i in range(1, n):
                tm += (LAPSE[i] - LAPSE[i - 1]) * smooth_ramp(hgp - H_BASE[i], self.smooth_half_width_m)
        else:
            tm = self._select(hgp, t_layer)
        zk = ca.fmin(z / 1000.0, Z_MAX_M / 1000.0) - 80.0       # the ratio held above 86 km
        ratio = 1.0 - _K_MW * ca.if_else(zk > 0, zk * zk, 0.0)
        t_kin = tm * ratio
        rho = p * M0 / (R_STAR * tm)
        a = ca.sqrt(GAMMA * R_STAR * tm / M0)
        mu = BETA_SUTH * t_kin ** 1.5 / (t_kin + S_SUTH)
        return {
            "temperature": t_kin * 1.8,
            "pressure": p / PA_PER_PSF,
            "density": rho / KG_PER_SLUG * M_PER_FT ** 3,
            "speed_of_sound": a * FT_PER_M,
            "viscosity": mu / KG_PER_SLUG * M_PER_FT,
        }


class ExponentialAtmosphere(_AtmosphereBase):
    """Exponential density rho = rho0 exp(-h / scale_height); the other fields from US76.

    Parameters
    ----------
    rho0_slug_ft3 : float
        Sea-level density [slug/ft^3] (default 0.002378, Betts' shuttle benchmark).
    scale_height_ft : float
        Density scale height [ft] (default 23,800, Betts' shuttle benchmark).

    Temperature, pressure, speed of sound and viscosity come from the smooth US76, so that Mach
    numbers stay meaningful; only the density differs.
    """

    def __init__(self, rho0_slug_ft3=0.002378, scale_height_ft=23800.0):
        if not (rho0_slug_ft3 > 0 and scale_height_ft > 0):
            raise GHVInputError("rho0_slug_ft3 and scale_height_ft must be positive")
        self.rho0 = float(rho0_slug_ft3)
        self.scale_height_ft = float(scale_height_ft)
        self._us76 = US76(smooth=True)
        self.name = "exponential"

    def options(self):
        return {"model": "exponential", "rho0_slug_ft3": self.rho0, "scale_height_ft": self.scale_height_ft}

    def symbolic(self, altitude_ft):
        out = dict(self._us76.symbolic(altitude_ft))
        out["density"] = self.rho0 * ca.exp(-altitude_ft / self.scale_height_ft)
        return out
