"""Transcription of the Keshmiri (AIAA 2005-6257) polynomial database.

Three independent checks:
1. each stored polynomial against the reference text of [K05] section IV (``tests/data/
   keshmiri2005_polynomials.md``, with its source), parsed here by a different method (the text
   turned into a Python expression) at random points;
2. published / independently computed values: each regime's fit at zero deflection at three angles
   of attack, and the hypersonic trim table derived from the same fits;
3. a digest of every polynomial, so that any later edit of a single coefficient is caught.
"""
import hashlib
import json
import re
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize as so

from ghv_casadi.core.data import models_dir

D = np.pi / 180
REFERENCE = Path(__file__).resolve().parent / "data" / "keshmiri2005_polynomials.md"
KEYMAP = {"C_L,a": ("CL", "basic"), "C_L,δa": ("CL", "right_elevon"), "C_D,a": ("CD", "basic"),
          "C_D,δa": ("CD", "right_elevon"), "C_D,δr": ("CD", "rudder"), "C_Yβ": ("CY", "beta"),
          "C_Y,δa": ("CY", "right_elevon"), "C_Y,δr": ("CY", "rudder"), "C_lβ": ("Cl", "beta"),
          "C_l,δa": ("Cl", "right_elevon"), "C_l,δr": ("Cl", "rudder"), "C_lr": ("Cl", "r"),
          "C_lp": ("Cl", "p"), "C_m,a": ("Cm", "basic"), "C_m,δa": ("Cm", "right_elevon"),
          "C_m,δr": ("Cm", "rudder"), "C_mq": ("Cm", "q"), "C_nβ": ("Cn", "beta"),
          "C_n,δa": ("Cn", "right_elevon"), "C_n,δr": ("Cn", "rudder"), "C_np": ("Cn", "p"), "C_nr": ("Cn", "r")}


def _reference_expressions():
    regime, out = None, {}
    for line in REFERENCE.read_text(encoding="utf-8").splitlines():
        h = re.match(r"#### (\w+) set", line)
        if h:
            regime = h.group(1).lower()
        if line.startswith("### 2.5"):     # the end of the tables
            break
        m = re.match(r"- \*\*(\S+)[^*]*\*\* = (.*)", line.strip())
        if regime and m and m.group(1) in KEYMAP and not m.group(2).startswith(("identical", "−(")):
            expr = m.group(2)
            for a, b in (("−", "-"), ("·", "*"), ("^", "**"), ("C_La", "CLa"), ("δa", "d"), ("δr", "d"), ("α", "A")):
                expr = expr.replace(a, b)
            out[(regime,) + KEYMAP[m.group(1)]] = expr
    return out


def test_every_polynomial_matches_the_reference_text(aero_keep):
    ref = _reference_expressions()
    assert len(ref) == 3 * 22
    rng = np.random.default_rng(1)
    for (regime, coeff, part), expr in ref.items():
        sign, poly = aero_keep.fits[regime][coeff][part]
        assert sign == 1
        for _ in range(5):
            A, M, d, CLa = rng.uniform(-1, 12), rng.uniform(0.3, 24), rng.uniform(-20, 20), rng.uniform(-0.05, 0.3)
            expected = eval(expr, {}, {"A": A, "M": M, "d": d, "CLa": CLa})  # noqa: S307 - our own reference text
            got = poly(alpha=A, mach=M, delta=d, CLa=CLa)
            assert got == pytest.approx(expected, rel=1e-9, abs=1e-13), (regime, coeff, part)


# each regime's [K05] fit at zero deflection, (CL, CD, Cm_mrc) at alpha 2, 6, 10 deg, as evaluated independently
# from the paper's tables (a regression check of the transcription at the regime boundaries)
BOUNDARY_TABLE = {
    ("subsonic", 1.20): [(0.0549, 0.1536, -0.0258), (0.1484, 0.1735, -0.0432), (0.2535, -0.1396, -0.2997)],
    ("supersonic", 1.25): [(0.0888, 0.0490, -0.0403), (0.1677, 0.0652, -0.0565), (0.2729, 0.0974, -0.0760)],
    ("supersonic", 3.99): [(0.0142, 0.0246, 0.0017), (0.0493, 0.0290, 0.0023), (0.0980, 0.0428, 0.0052)],
    ("hypersonic", 4.00): [(0.0349, 0.0188, -0.0031), (0.0986, 0.0301, -0.0097), (0.1582, 0.0503, -0.0156)],
}


@pytest.mark.parametrize("regime,mach", BOUNDARY_TABLE)
def test_regime_boundary_coefficient_table(aero_keep, regime, mach):
    zero = {"right_elevon": 0.0, "left_elevon": 0.0, "rudder": 0.0}
    for alpha, (cl, cd, cm) in zip((2.0, 6.0, 10.0), BOUNDARY_TABLE[(regime, mach)]):
        parts = aero_keep.regime_parts(regime, mach, alpha, zero)
        total = {c: float(sum(v for k, v in parts[c].items() if k not in ("beta", "p", "q", "r"))) for c in parts}
        assert total["CL"] == pytest.approx(cl, abs=6e-5)
        assert total["CD"] == pytest.approx(cd, abs=6e-5)
        assert total["Cm"] == pytest.approx(cm, abs=6e-5)


@pytest.mark.slow
def test_derived_cross_checks_against_nasa_figures(aero):
    """The hypersonic fits at M 15 against NASA TM-102610 figure read-offs ([K05] transcription check)."""
    parts = aero.parts_function()
    at = lambda a_deg: {k: float(v) for k, v in parts(mach=15, alpha_rad=a_deg * D, right_elevon_rad=0,  # noqa: E731
                                                       left_elevon_rad=0, rudder_rad=0).items()}
    p0, p12 = at(0.0), at(12.0)
    assert p0["CY.beta"] == pytest.approx(-0.371, abs=2e-3)      # TM Fig. 11 (the 'x M' reading)
    assert p0["Cm.q"] == pytest.approx(-0.22, abs=0.01)          # TM Fig. 26: about -0.2 ...
    assert p12["Cm.q"] == pytest.approx(-0.44, abs=0.01)         # ... to -0.45 at 12 deg
    assert p0["Cn.beta"] == pytest.approx(-0.061, abs=2e-3)      # TM Fig. 27: about -0.07
    assert p0["Cn.r"] == pytest.approx(-0.42, abs=0.01)          # TM Fig. 32: about -0.4
    # Wang-Stengel C_L = alpha (0.493 + 1.91/M): 0.0433 at 4 deg (fit 0.0431)
    assert at(4.0)["CL.basic"] == pytest.approx(0.0431, abs=2e-4)


def test_elevon_effectiveness_and_rudder_residual(aero_keep):
    """Derived from the [K05] fits: dCm/d(delta) = 2.13e-4 and dCL/d(delta) = -2.95e-4 per deg and elevon at
    M 15, alpha 2 deg; the Mach-only residual of C_m,dr is -5.76e-4 there."""
    parts = aero_keep.parts_function()
    f = lambda d: {k: float(v) for k, v in parts(mach=15, alpha_rad=2 * D, right_elevon_rad=d * D,  # noqa: E731
                                                 left_elevon_rad=0, rudder_rad=0).items()}
    hi, lo = f(1.0), f(-1.0)
    assert (hi["Cm.right_elevon"] - lo["Cm.right_elevon"]) / 2 == pytest.approx(2.13e-4, rel=0.01)
    assert (hi["CL.right_elevon"] - lo["CL.right_elevon"]) / 2 == pytest.approx(-2.95e-4, rel=0.01)
    assert f(0.0)["Cm.rudder"] == pytest.approx(-5.76e-4, rel=1e-3)


def test_published_hypersonic_trim_table(aero_keep):
    """Derived from the [K05] fits: the trim at M 15, 110,000 ft (Wang-Stengel atmosphere), level flight with
    centrifugal relief, thrust neglected, symmetric elevons, residuals kept.  That computation keeps the
    C_m,dr residual but not the C_D,dr fit, as is reproduced here (its C_D is 0.00014 above ours)."""
    parts = aero_keep.parts_function()
    mu, re_ft, h = 1.39e16, 20903500.0, 110000.0
    rho, a = 0.00238 * np.exp(-h / 24000), 8.99e-9 * h * h - 9.16e-4 * h + 996
    V = 15 * a
    qbar, r = 0.5 * rho * V * V, re_ft + h

    def coeffs(alpha, d):
        o = {k: float(v) for k, v in parts(mach=15, alpha_rad=alpha * D, right_elevon_rad=d * D,
                                          left_elevon_rad=d * D, rudder_rad=0).items()}
        cl = o["CL.basic"] + o["CL.right_elevon"] + o["CL.left_elevon"]
        cd = o["CD.basic"] + o["CD.right_elevon"] + o["CD.left_elevon"]
        cm = o["Cm.basic"] + o["Cm.right_elevon"] + o["Cm.left_elevon"] + o["Cm.rudder"]
        return cl, cd, cm

    for W, xcg, alpha_ref, d_ref, cd_ref in [(300000, 9.5, 1.474, -7.93, 0.00618), (300000, 0.0, 1.738, -2.57, 0.00488),
                                             (200000, 12.2, 0.984, -6.83, 0.00581)]:
        lift_needed = W / 32.174 * (mu / r ** 2 - V * V / r)

        def res(z):
            cl, cd, cm = coeffs(*z)
            Z = -cd * np.sin(z[0] * D) - cl * np.cos(z[0] * D)
            return [-Z * qbar * 3603 - lift_needed, cm - xcg / 80 * Z]

        alpha, d = so.fsolve(res, [2.0, -5.0], xtol=1e-12)
        assert alpha == pytest.approx(alpha_ref, abs=0.015)
        assert d == pytest.approx(d_ref, abs=0.05)
        assert coeffs(alpha, d)[1] == pytest.approx(cd_ref, rel=3e-3)


def _digest(doc):
    out = {}
    for regime, coeffs in doc["regimes"].items():
        for coeff, parts in coeffs.items():
            for part, entry in parts.items():
                blob = json.dumps(entry, sort_keys=True).encode()
                out[f"{regime}.{coeff}.{part}"] = hashlib.sha256(blob).hexdigest()[:12]
    return out


DIGEST_FILE = Path(__file__).with_name("aero_keshmiri2005.digest.json")


def test_polynomial_digest_is_unchanged():
    """Any edit of a single coefficient changes its polynomial's digest (tests/aero_keshmiri2005.digest.json,
    recorded once the checks above passed)."""
    doc = json.loads((models_dir() / "ghv" / "aero_keshmiri2005.json").read_text())
    assert _digest(doc) == json.loads(DIGEST_FILE.read_text())
