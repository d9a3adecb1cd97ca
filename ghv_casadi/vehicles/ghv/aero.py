"""The three-regime polynomial aerodynamic database of the winged-cone GHV as CasADi expressions.

Source: Keshmiri, Colgren & Mirmirani, AIAA 2005-6257 (the database of AIAA 2006-6694 and 2006-8087), stored
in ``models/ghv/aero_keshmiri2005.json`` with its provenance.  Build-up (NASA TM-102610 pp. 8-10,
K05 section IV), about the moment reference centre (MRC, 124.01 ft from the nose)::

    CL = CL_a + CL_da + CL_de
    CD = CD_a + CD_da + CD_de + CD_dr
    CY = CY_b beta + CY_da + CY_de + CY_dr
    Cl = Cl_b beta + Cl_da + Cl_de + Cl_dr + Cl_p pb/2V + Cl_r rb/2V
    Cm = Cm_a + Cm_da + Cm_de + Cm_dr + Cm_q qc/2V
    Cn = Cn_b beta + Cn_da + Cn_de + Cn_dr + Cn_p pb/2V + Cn_r rb/2V

with alpha and the deflections in degrees inside the fits, beta in rad (K05), da = right elevon,
de = left elevon, dr = rudder, elevons trailing edge up positive, rudder trailing edge left
positive (TM p. 6).  The public interface takes radians.

Modelling choices (each recorded in :meth:`AeroOptions.as_dict`, and so in every result):

* **Regime blend.**  K05 does not print its Mach boundaries; implementations switch at 1.25 and
  4.0.  A switch is discontinuous (CL doubles across M = 4), so the regimes are blended with the C2
  quintic :func:`~ghv_casadi.core.smooth.smootherstep` over two Mach windows, default 0.90-1.10 and
  3.60-4.00, chosen from the fits themselves: the subsonic set's CD at alpha = 12 deg falls from
  0.094 at M 1.0 to -0.078 at M 1.1, so its weight must reach zero by M 1.10, while the supersonic
  set extrapolated down to M 0.9 stays physical (CD 0.040-0.149, CL 0.25 at 6 deg); above M 4 the
  supersonic set extrapolates badly (CL at 6 deg rises from 0.050 at M 4.0 to 0.130 at M 4.5)
  while the hypersonic set extrapolated down to M 3.5 stays flat (CL 0.097-0.099), so the second
  window lies below the M = 4.0 breakpoint, where the hypersonic data begin.
* **Validity box.**  Mach 0.3-24.2 (the NASA breakpoints), alpha -1..12 deg, each deflection
  +-20 deg.  Policy ``'clip'`` (default): the fit arguments are clipped to the box, so the
  coefficients are held at the boundary values outside it (and their derivative with respect to the
  clipped argument is zero there); ``'extrapolate'``: the polynomials are evaluated anywhere.
  :meth:`AeroModel.check_validity` refuses out-of-box numeric input (the CLI uses it).
* **Below Mach 0.3** (``low_speed``), where the data end (the runway: take-off, landing).
  ``'prandtl_glauert'`` (default): the vehicle's coefficients are those at Mach 0.3 (the clip above)
  with the lift-type ones (C_L, C_Y, C_l, C_m, C_n) scaled by the Prandtl-Glauert ratio
  sqrt(1 - 0.3^2) / sqrt(1 - M^2) (:func:`low_speed_factor`; 0.954 at Mach 0, exactly 1 from Mach 0.3
  up: continuous in value, with a kink in slope at 0.3), C_D held at its Mach-0.3 value (the
  zero-lift drag is mostly friction, which the rule does not scale; holding it over-estimates the
  induced part by at most the same 4.6 %).  Linearised subsonic theory: the pressure coefficients of
  a thin body scale as 1/sqrt(1 - M^2) (Anderson, Modern Compressible Flow, ch. 9).  No polynomial
  is evaluated below Mach 0.3.  ``'hold'``: every coefficient held at its Mach-0.3 value.
* **Zero-deflection residuals.**  The control-increment fits do not vanish at zero deflection (fit
  residuals; the rudder C_m fit has Mach-only terms reaching +0.05 at M 24).  ``'remove'``
  (default) subtracts each increment's value at zero deflection; ``'keep'`` uses the fits as
  printed.  Evidence for the default: the TM defines control increments as the change from the
  undeflected vehicle (so they are zero at zero deflection by construction), and with the residuals
  kept the vehicle cannot be trimmed within +-20 deg of elevon above Mach ~ 20 (a property of the fits, tested).
* **Transonic drag** (``transonic_drag``).  The subsonic set runs away above Mach 0.9 (its C_D at
  alpha = 0 has a +0.0549 M^5 term: 0.044 at M 0.9, 0.094 at 1.085, 0.18 at 1.25) while the
  supersonic set gives ~0.041 near M 1.1, so any blend of the two between Mach 0.9 and 1.1 has a
  drag peak near M 0.98 and a trough near 1.085 below the Mach 0.9 value (unphysical and
  optimistic).  ``'rise'`` (default): C_D is the subsonic set held at its Mach 0.88 value (valid to
  ~0.9) and the supersonic set held at its Mach 1.27 value (valid from ~1.25), joined by the C2
  quintic over Mach 0.9-1.25: a drag rise with no local minimum, between the two sets' values
  (the holds are reached smoothly over +-0.02 Mach).  C_L and C_m keep the regime blend.
  ``'blend'``: the regime blend for C_D too (as before).
* **Transonic lift and moment** (``transonic_lift``).  ``'hold'`` (default): C_L and C_m are joined
  like C_D under ``'rise'`` (each set held at the end of its validity, Mach 0.88 and 1.27, joined by
  the C2 quintic over Mach 0.9-1.25), so the three coefficients change together and the drag at a
  fixed C_L rises through the transonic pass (with the regime blend of C_L and C_m the drag at fixed
  C_L fell 12 % from Mach 0.9 to 1.03-1.05: the supersonic set's C_L, extrapolated down to Mach 1,
  is higher than at its own Mach 1.25); ``'blend'``: the regime blend (as before).
* **Supersonic elevons** (``supersonic_elevons``).  ``'tm102610'`` (default): the supersonic set's
  elevon C_L, C_D and C_m increments are the TM-102610 data (:mod:`.elevons`: the K05 supersonic
  C_L,delta adds lift for trailing edge up, contradicting the TM); ``'k05'``: the fits as published.
* **Subsonic elevons** (``subsonic_elevons``).  ``'tm102610'`` (default): the subsonic set's elevon
  C_L, C_D and C_m increments are the TM-102610 data at Mach 0.3, 0.7, 0.9 (and 1.5 for the blend
  window): the K05 subsonic C_D,delta has the wrong sign at Mach 0.3 and is 2.3 times too negative at
  0.9 against the TM's Fig. 3, which let the total C_D go negative (-0.003 near Mach 0.9 at alpha
  12 deg, both elevons +20 deg); ``'k05'``: the fits as published.
* **Hypersonic drag at negative alpha** (``hypersonic_drag``).  ``'even'`` (default): the hypersonic
  set's basic C_D is evaluated at a smoothed |alpha| (:func:`~ghv_casadi.core.smooth.smooth_abs`,
  exact for |alpha| >= 0.5 deg, C1 at 0), so it is even in alpha like the TM's drag data: the fit
  falls steeply below 0 deg (Mach 8: 0.0006 at -1 deg against 0.0056 at +1 deg), a drag the
  optimiser found and flew at alpha = -1 deg; ``'fit'``: the polynomial as published.
* **Hypersonic drag calibration** (``hypersonic_drag_calibration``).  ``'none'`` (default): the fits.
  ``'wind_tunnel'``: the hypersonic set's C_D (every part) times a factor k(Mach) of
  ``models/ghv/aero_calibration_wind_tunnel.json`` (smooth piecewise-linear in Mach, held outside
  Mach 4-24.2), which brings the pitch-trimmed (L/D)max of the fits (2.0-4.7 at Mach 4-24) down to
  2.7, the wind tunnel's bound (K05: (L/D)max < 2.7 at supersonic and hypersonic speeds); k = 1 where
  the fits are already below it (Mach 19.5-24.2), at most 1.73 (Mach 7).  Computed by
  ``tools/trimmed_lift_to_drag.py``.
* **Drag floor** (``drag_floor``).  ``'zero_alpha'`` (default): the total C_D (with the canard) is
  floored, smoothly (:func:`~ghv_casadi.core.smooth.rounded_ramp` over :data:`DRAG_FLOOR_ZONE`,
  exact above it), at the undeflected vehicle's C_D at alpha = 0 and that Mach.  The surface
  increments were measured one surface at a time; summed at high alpha with every surface trailing
  edge up (each lowers the drag with the lift) they fall up to 0.0036 below the vehicle's zero-lift
  drag (Mach 0.3, alpha 12 deg, both elevons +20 deg, canard -10 deg), a superposition outside what
  the data represent.  Near Mach 20 the hypersonic fit's own minimum lies at alpha ~ 1 deg, 2 %
  below its alpha = 0 value; the floor lifts it to that value.  ``'none'``: no floor.
"""
from dataclasses import asdict, dataclass
from typing import Literal

import casadi as ca

from ...core.data import load_json, models_dir, require
from ...core.smooth import rounded_ramp, smooth_abs, smootherstep
from ...errors import DataFileError, GHVInputError
from ...physics.aero.polynomial import Polynomial, Powers
from ...units import RAD2DEG

COEFFICIENTS = ("CL", "CD", "CY", "Cl", "Cm", "Cn")
REGIMES = ("subsonic", "supersonic", "hypersonic")
CONTROL_PARTS = ("right_elevon", "left_elevon", "rudder")
PARTS = ("basic", "beta") + CONTROL_PARTS + ("p", "q", "r")
#: The validity box of the fits: Mach, alpha [deg], each deflection [deg].
MACH_RANGE = (0.3, 24.2)
ALPHA_RANGE_DEG = (-1.0, 12.0)
DEFLECTION_RANGE_DEG = (-20.0, 20.0)
DEFAULT_FILE = "ghv/aero_keshmiri2005.json"
#: the transonic drag rise: the Mach window of the join, and the Mach values each set is held at
TRANSONIC_DRAG_MACH = (0.90, 1.25)
_HOLD_SUB, _HOLD_SUPER, _HOLD_ZONE = 0.88, 1.27, 0.02
#: the half-width [deg] of the smoothed |alpha| of the even hypersonic drag
EVEN_DRAG_ZONE_DEG = 0.5
#: the half-width of the smooth drag floor's corner (C_D)
DRAG_FLOOR_ZONE = 2e-4
#: the coefficients the low-speed Prandtl-Glauert rule scales (the lift-type, pressure-born ones)
LOW_SPEED_SCALED = ("CL", "CY", "Cl", "Cm", "Cn")
#: the lowest Mach of the runway speeds the low-speed extension covers (a vehicle at rest)
LOW_SPEED_MACH = 0.0


def low_speed_factor(mach, low_speed="prandtl_glauert"):
    """The factor on the lift-type coefficients below the data's lowest Mach (``MACH_RANGE[0]``):
    sqrt(1 - M0^2) / sqrt(1 - M^2) with M held at M0 from M0 up, so exactly 1 there; 1 everywhere
    under ``low_speed='hold'``.  Works on numbers and CasADi expressions."""
    if low_speed == "hold":
        return 1.0
    m0 = MACH_RANGE[0]
    m = ca.fmin(ca.fmax(mach, LOW_SPEED_MACH), m0)
    return ca.sqrt(1.0 - m0 * m0) / ca.sqrt(1.0 - m * m)


@dataclass(frozen=True)
class AeroOptions:
    """Options of the polynomial aerodynamic model (see the module docstring).

    Attributes
    ----------
    control_residuals : 'remove' or 'keep'
        Subtract each control increment's zero-deflection value (default) or keep the fits as printed.
    blend_sub_super : (float, float)
        Mach window of the subsonic -> supersonic blend.
    blend_super_hyper : (float, float)
        Mach window of the supersonic -> hypersonic blend.
    out_of_range : 'clip' or 'extrapolate'
        Policy for fit arguments outside the validity box.
    transonic_drag : 'rise' or 'blend'
        The transonic drag rise over Mach 0.9-1.25 (default) or the regime blend for C_D too.
    supersonic_elevons : 'tm102610' or 'k05'
        The supersonic set's elevon C_L, C_D, C_m: from the TM data (default) or the K05 fits.
    subsonic_elevons : 'tm102610' or 'k05'
        The subsonic set's elevon C_L, C_D, C_m: from the TM data (default) or the K05 fits.
    hypersonic_drag : 'even' or 'fit'
        The hypersonic basic C_D even in alpha (default) or the fit as published.
    transonic_lift : 'hold' or 'blend'
        C_L and C_m joined over Mach 0.9-1.25 like the drag rise (default) or regime-blended.
    drag_floor : 'zero_alpha' or 'none'
        The total C_D floored at the undeflected vehicle's alpha = 0 value (default) or not.
    hypersonic_drag_calibration : 'none' or 'wind_tunnel'
        The hypersonic C_D as fitted (default) or scaled to the wind tunnel's (L/D)max.
    low_speed : 'prandtl_glauert' or 'hold'
        Below Mach 0.3: the Mach-0.3 coefficients with the lift-type ones Prandtl-Glauert scaled
        (default) or all held.
    """

    control_residuals: Literal["remove", "keep"] = "remove"
    blend_sub_super: tuple = (0.90, 1.10)
    blend_super_hyper: tuple = (3.60, 4.00)
    out_of_range: Literal["clip", "extrapolate"] = "clip"
    transonic_drag: Literal["rise", "blend"] = "rise"
    supersonic_elevons: Literal["tm102610", "k05"] = "tm102610"
    subsonic_elevons: Literal["tm102610", "k05"] = "tm102610"
    hypersonic_drag: Literal["even", "fit"] = "even"
    transonic_lift: Literal["hold", "blend"] = "hold"
    drag_floor: Literal["zero_alpha", "none"] = "zero_alpha"
    hypersonic_drag_calibration: Literal["none", "wind_tunnel"] = "none"
    low_speed: Literal["prandtl_glauert", "hold"] = "prandtl_glauert"

    def __post_init__(self):
        if self.control_residuals not in ("remove", "keep"):
            raise GHVInputError(f"control_residuals: {self.control_residuals!r} is not 'remove' or 'keep'")
        if self.out_of_range not in ("clip", "extrapolate"):
            raise GHVInputError(f"out_of_range: {self.out_of_range!r} is not 'clip' or 'extrapolate'")
        if self.transonic_drag not in ("rise", "blend"):
            raise GHVInputError(f"transonic_drag: {self.transonic_drag!r} is not 'rise' or 'blend'")
        for name, valid in (("supersonic_elevons", ("tm102610", "k05")), ("subsonic_elevons", ("tm102610", "k05")),
                            ("hypersonic_drag", ("even", "fit")), ("transonic_lift", ("hold", "blend")),
                            ("drag_floor", ("zero_alpha", "none")),
                            ("hypersonic_drag_calibration", ("none", "wind_tunnel")),
                            ("low_speed", ("prandtl_glauert", "hold"))):
            if getattr(self, name) not in valid:
                raise GHVInputError(f"{name}: {getattr(self, name)!r} is not {valid[0]!r} or {valid[1]!r}")
        (a, b), (c, d) = self.blend_sub_super, self.blend_super_hyper
        if not (MACH_RANGE[0] <= a < b <= c < d <= MACH_RANGE[1]):
            raise GHVInputError(f"blend windows: need {MACH_RANGE[0]} <= {a} < {b} <= {c} < {d} <= "
                                f"{MACH_RANGE[1]} (Mach)")

    @classmethod
    def as_published(cls, **overrides):
        """The options of the K05 polynomials as printed: residuals kept, the K05 elevons in both
        regimes, the plain regime blend, the hypersonic drag as fitted, no drag floor."""
        return cls(**{"control_residuals": "keep", "supersonic_elevons": "k05", "subsonic_elevons": "k05",
                      "transonic_drag": "blend", "transonic_lift": "blend", "hypersonic_drag": "fit",
                      "drag_floor": "none", **overrides})

    def as_dict(self):
        d = asdict(self)
        d["blend_sub_super"] = list(self.blend_sub_super)
        d["blend_super_hyper"] = list(self.blend_super_hyper)
        return d


CALIBRATION_FILE = "ghv/aero_calibration_wind_tunnel.json"


def _calibration_factor(path=None):
    """k(Mach): the hypersonic drag factor of the wind-tunnel calibration, smooth piecewise linear."""
    from ...core.interpolation import SmoothLinear
    path = path or (models_dir() / CALIBRATION_FILE)
    doc = load_json(path)
    mach = [float(m) for m in require(doc, "mach", path, list)]
    k = [float(v) for v in require(doc, "drag_factor", path, list)]
    if len(k) != len(mach) or min(k) < 1.0:
        raise DataFileError(path, "drag_factor", "one factor >= 1 per Mach")
    axis = SmoothLinear(mach, 0.2, "mach (drag calibration)")
    return lambda m: sum(w * kk for w, kk in zip(axis.exact_weights(m), k))


def _clip(x, lo, hi):
    return ca.fmin(ca.fmax(x, lo), hi)


class AeroModel:
    """What every aerodynamic database of the GHV shares: options, the data file, the CasADi Function
    of the six coefficients, the fit arguments clipped to the validity box, numeric calls, the
    validity check and the options record.  Subclasses set ``DEFAULT_FILE``, ``FUNCTION_NAME`` and
    ``box`` and implement :meth:`symbolic`.

    Attributes
    ----------
    function : casadi.Function
        ``(mach, alpha_rad, beta_rad, right_elevon_rad, left_elevon_rad, rudder_rad, p_hat, q_hat,
        r_hat) -> (CL, CD, CY, Cl, Cm, Cn)`` with p_hat = pb/2V, q_hat = qc/2V, r_hat = rb/2V.
    box : ((float, float), (float, float), (float, float))
        The validity box of the data: Mach, alpha [deg], each deflection [deg].
    """

    INPUTS = ("mach", "alpha_rad", "beta_rad", "right_elevon_rad", "left_elevon_rad", "rudder_rad",
              "p_hat", "q_hat", "r_hat")
    DEFAULT_FILE = ""
    FUNCTION_NAME = "ghv_aero"
    box = (MACH_RANGE, ALPHA_RANGE_DEG, DEFLECTION_RANGE_DEG)

    def _load(self, options, path):
        """Options, path, source and name; returns the data file's document."""
        self.options = options or AeroOptions()
        self.path = path or (models_dir() / self.DEFAULT_FILE)
        doc = load_json(self.path)
        self.source = require(doc, "source", self.path, str)
        self.name = require(doc, "name", self.path, str)
        self._function = None
        return doc

    def regime_weights(self, mach):
        """The Mach-regime blend weights (subsonic, supersonic, hypersonic); they sum to one."""
        s1 = smootherstep(mach, *self.options.blend_sub_super)
        s2 = smootherstep(mach, *self.options.blend_super_hyper)
        return (1.0 - s1, s1 * (1.0 - s2), s2)

    @property
    def function(self):
        """The ``casadi.Function`` of the six coefficients (built on first use)."""
        if self._function is None:
            sym = [ca.SX.sym(n) for n in self.INPUTS]
            out = self.symbolic(*sym)
            self._function = ca.Function(self.FUNCTION_NAME, sym, [out[c] for c in COEFFICIENTS], list(self.INPUTS),
                                         list(COEFFICIENTS))
        return self._function

    def symbolic(self, mach, alpha_rad, beta_rad, right_elevon_rad, left_elevon_rad, rudder_rad,
                 p_hat=0.0, q_hat=0.0, r_hat=0.0, breakdown=False):
        """Coefficients as expressions ``{name: expr}``; with ``breakdown`` also ``{name: {part: expr}}``."""
        raise NotImplementedError

    def _fit_arguments(self, mach, alpha_rad, right_elevon_rad, left_elevon_rad, rudder_rad):
        """(Mach, alpha [deg], {surface: deflection [deg]}) as the data take them, clipped to
        :attr:`box` under the 'clip' policy."""
        alpha = alpha_rad * RAD2DEG
        deltas = {"right_elevon": right_elevon_rad * RAD2DEG, "left_elevon": left_elevon_rad * RAD2DEG,
                  "rudder": rudder_rad * RAD2DEG}
        if self.options.out_of_range == "clip":
            (m0, m1), (a0, a1), (d0, d1) = self.box
            mach, alpha = _clip(mach, m0, m1), _clip(alpha, a0, a1)
            deltas = {k: _clip(v, d0, d1) for k, v in deltas.items()}
        return mach, alpha, deltas

    def __call__(self, mach, alpha_rad, beta_rad=0.0, right_elevon_rad=0.0, left_elevon_rad=0.0,
                 rudder_rad=0.0, p_hat=0.0, q_hat=0.0, r_hat=0.0):
        """Numeric coefficients ``{name: float}`` (no validity check; see :meth:`check_validity`)."""
        res = self.function(mach, alpha_rad, beta_rad, right_elevon_rad, left_elevon_rad, rudder_rad,
                            p_hat, q_hat, r_hat)
        return {c: float(v) for c, v in zip(COEFFICIENTS, res)}

    def check_validity(self, mach, alpha_deg, right_elevon_deg=0.0, left_elevon_deg=0.0, rudder_deg=0.0):
        """Raise :class:`GHVInputError` naming the first argument outside this database's :attr:`box`."""
        (m0, m1), (a0, a1), (d0, d1) = self.box
        checks = [("mach", mach, (m0, m1), ""), ("alpha", alpha_deg, (a0, a1), " deg"),
                  ("right-elevon", right_elevon_deg, (d0, d1), " deg"),
                  ("left-elevon", left_elevon_deg, (d0, d1), " deg"),
                  ("rudder", rudder_deg, (d0, d1), " deg")]
        for name, value, (lo, hi), unit in checks:
            if not (lo <= value <= hi):
                raise GHVInputError(f"{name} = {value:g}{unit} is outside the aerodynamic data's valid "
                                    f"range [{lo:g}, {hi:g}]{unit}")

    def floor_drag(self, mach, cd):
        """``cd`` (the total C_D of the vehicle, its canard included) floored as the ``drag_floor``
        option says (see the module docstring); ``mach`` as given to :meth:`symbolic`."""
        if self.options.drag_floor != "zero_alpha":
            return cd
        floor = self.symbolic(mach, 0.0, 0.0, 0.0, 0.0, 0.0)["CD"]
        return floor + rounded_ramp(cd - floor, DRAG_FLOOR_ZONE)

    def describe(self):
        """The options record (name, source and every option), kept in every result."""
        return {"aero_model": self.name, "aero_source": self.source, **self.options.as_dict()}


class KeshmiriAero(AeroModel):
    """Six aerodynamic coefficients of the GHV about the moment reference centre, from the three-regime
    polynomial database of Keshmiri et al. (AIAA 2005-6257), blended in Mach.

    Parameters
    ----------
    options : AeroOptions, optional
    path : str or Path, optional
        Data file (default ``models/ghv/aero_keshmiri2005.json``).
    """

    DEFAULT_FILE = DEFAULT_FILE
    FUNCTION_NAME = "ghv_aero"

    def __init__(self, options=None, path=None):
        doc = self._load(options, path)
        self.fits = self._parse(require(doc, "regimes", self.path, dict))
        self._parts_fn = None
        self._drag_factor = None
        if self.options.hypersonic_drag_calibration == "wind_tunnel":
            self._drag_factor = _calibration_factor()
        from .elevons import MACH_PANELS, SUBSONIC_PANELS, TMElevons
        remove = self.options.control_residuals == "remove"
        #: the regimes whose elevon C_L, C_D, C_m are the TM's: {regime: TMElevons}
        self.tm_elevons = {regime: TMElevons(remove_residuals=remove, panels=panels)
                           for regime, option, panels in (("subsonic", self.options.subsonic_elevons, SUBSONIC_PANELS),
                                                          ("supersonic", self.options.supersonic_elevons, MACH_PANELS))
                           if option == "tm102610"}

    # ------------------------------------------------------------------ data
    def _parse(self, regimes):
        fits = {}
        for regime in REGIMES:
            reg = require(regimes, regime, self.path, dict)
            fits[regime] = {}
            for coeff in COEFFICIENTS:
                parts = require(reg, coeff, self.path, dict)
                fits[regime][coeff] = {}
                for part, entry in parts.items():
                    key = f"regimes.{regime}.{coeff}.{part}"
                    if part not in PARTS:
                        raise DataFileError(self.path, key, f"unknown part; valid: {', '.join(PARTS)}")
                    if "mirror_of" in entry:
                        src = entry["mirror_of"]
                        if src not in parts or "terms" not in parts[src]:
                            raise DataFileError(self.path, key + ".mirror_of", f"no polynomial {src!r} to mirror")
                        sign = entry.get("sign")
                        if sign not in (1, -1):
                            raise DataFileError(self.path, key + ".sign", "must be 1 or -1")
                        poly = Polynomial.from_data(parts[src]["terms"], self.path,
                                                    f"regimes.{regime}.{coeff}.{src}.terms")
                    else:
                        terms = require(entry, "terms", self.path)
                        sign, poly = 1, Polynomial.from_data(terms, self.path, key + ".terms")
                    if part in CONTROL_PARTS and self.options.control_residuals == "remove":
                        # removing the zero-deflection residual = dropping the terms free of the deflection
                        poly = poly.without_constant_in("delta")
                    fits[regime][coeff][part] = (sign, poly)
                if coeff in ("CL", "CD", "Cm") and "basic" not in fits[regime][coeff]:
                    raise DataFileError(self.path, f"regimes.{regime}.{coeff}.basic", "missing")
        return fits

    # ------------------------------------------------------------ evaluation
    def regime_parts(self, regime, mach, alpha_deg, deltas_deg):
        """Each part of each coefficient of one regime (fit arguments as given, deg)."""
        fit = self.fits[regime]
        base = Powers({"alpha": alpha_deg, "mach": mach})
        cla = fit["CL"]["basic"][1](base)
        base = base.bind(CLa=cla)
        surface = {part: base.bind(delta=deltas_deg[part]) for part in CONTROL_PARTS}
        out = {}
        for coeff in COEFFICIENTS:
            parts = {}
            for part, (sign, poly) in fit[coeff].items():
                if part in CONTROL_PARTS:
                    parts[part] = sign * poly(surface[part])
                else:
                    parts[part] = cla if (coeff, part) == ("CL", "basic") else sign * poly(base)
            out[coeff] = parts
        if regime == "hypersonic" and self.options.hypersonic_drag == "even":
            sign, poly = fit["CD"]["basic"]
            out["CD"]["basic"] = sign * poly(alpha=smooth_abs(alpha_deg, EVEN_DRAG_ZONE_DEG), mach=mach)
        if regime == "hypersonic" and self._drag_factor is not None:
            k = self._drag_factor(mach)
            out["CD"] = {part: k * v for part, v in out["CD"].items()}
        tm = self.tm_elevons.get(regime)
        if tm is not None:
            for coeff in ("CL", "CD", "Cm"):
                for part in ("right_elevon", "left_elevon"):
                    out[coeff][part] = tm.increment(coeff, mach, alpha_deg, deltas_deg[part])
        return out

    def symbolic(self, mach, alpha_rad, beta_rad, right_elevon_rad, left_elevon_rad, rudder_rad,
                 p_hat=0.0, q_hat=0.0, r_hat=0.0, breakdown=False):
        """Coefficients as expressions ``{name: expr}``; with ``breakdown`` also ``{name: {part: expr}}``."""
        m, alpha_deg, deltas = self._fit_arguments(mach, alpha_rad, right_elevon_rad, left_elevon_rad, rudder_rad)
        multipliers = {"beta": beta_rad, "p": p_hat, "q": q_hat, "r": r_hat}
        weights = self.regime_weights(m)
        total = dict.fromkeys(COEFFICIENTS, 0.0)
        parts_total = {c: {} for c in COEFFICIENTS}
        # the coefficients joined over the transonic window (each set held at the end of its validity)
        held = ({"CD"} if self.options.transonic_drag == "rise" else set()) | \
            ({"CL", "Cm"} if self.options.transonic_lift == "hold" else set())
        if held:
            m_sub = m - rounded_ramp(m - _HOLD_SUB, _HOLD_ZONE)
            m_sup = _HOLD_SUPER + rounded_ramp(m - _HOLD_SUPER, _HOLD_ZONE)
            s1 = smootherstep(m, *TRANSONIC_DRAG_MACH)
            s2 = smootherstep(m, *self.options.blend_super_hyper)
            join = {"subsonic": (1.0 - s1, m_sub), "supersonic": (s1 * (1.0 - s2), m_sup), "hypersonic": (s2, m)}
        for w, regime in zip(weights, REGIMES):
            parts = self.regime_parts(regime, m, alpha_deg, deltas)
            if held and regime != "hypersonic":
                at_hold = self.regime_parts(regime, join[regime][1], alpha_deg, deltas)
                parts.update({c: at_hold[c] for c in held})
            for coeff, pdict in parts.items():
                wc = join[regime][0] if coeff in held else w
                for part, value in pdict.items():
                    contrib = wc * value * multipliers.get(part, 1.0)
                    total[coeff] = total[coeff] + contrib
                    parts_total[coeff][part] = parts_total[coeff].get(part, 0.0) + wc * value
        return (total, parts_total) if breakdown else total

    def parts_function(self):
        """A cached ``casadi.Function`` (mach, alpha_rad, right_elevon_rad, left_elevon_rad,
        rudder_rad) -> one output per part, named ``'<coeff>.<part>'`` (beta and rate parts are
        the derivatives that multiply beta and the non-dimensional rates)."""
        if self._parts_fn is None:
            names = ("mach", "alpha_rad", "right_elevon_rad", "left_elevon_rad", "rudder_rad")
            sym = [ca.SX.sym(n) for n in names]
            _, parts = self.symbolic(sym[0], sym[1], 0.0, sym[2], sym[3], sym[4], breakdown=True)
            keys = [f"{c}.{p}" for c in COEFFICIENTS for p in parts[c]]
            outs = [ca.SX(parts[c][p]) for c in COEFFICIENTS for p in parts[c]]
            self._parts_fn = ca.Function(self.name + "_parts", sym, outs, list(names), keys)
        return self._parts_fn
