"""Unit constants and the parsing of unit-suffixed values at the edges (CLI, files).

Inside the library everything is US customary: ft, slug, lbf, s, and angles in radians.  Other
units appear only in names that say so (``alpha_deg``, ``altitude_km``) and are converted here.
"""
import math
import re

from .errors import GHVInputError

FT_PER_M = 1.0 / 0.3048          # exact by definition of the international foot
M_PER_FT = 0.3048
KG_PER_SLUG = 14.59390293720636  # 1 lbf s^2/ft in kg
PA_PER_PSF = 47.88025898033584   # 1 lbf/ft^2 in Pa
G0_FT_S2 = 32.17404855643044     # standard gravity 9.80665 m/s^2 in ft/s^2
FT_S_PER_KT = 1852.0 / 3600.0 * FT_PER_M    # 1 knot (1,852 m/h, exact) in ft/s
DEG = math.pi / 180.0
RAD2DEG = 180.0 / math.pi

_LENGTH = {"ft": 1.0, "kft": 1000.0, "m": FT_PER_M, "km": 1000.0 * FT_PER_M}
_NUM = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z]*)\s*$")


def parse_length_ft(text, name="length", default_unit="ft"):
    """Parse ``'65000'``, ``'65000ft'``, ``'65kft'``, ``'20km'`` or ``'500m'`` into feet.

    Raises :class:`GHVInputError` naming ``name`` for an unknown unit or a malformed number.
    """
    m = _NUM.match(str(text))
    if not m:
        raise GHVInputError(f"{name}: cannot read {text!r} as a number with an optional unit "
                            f"({', '.join(_LENGTH)})")
    unit = m.group(2) or default_unit
    if unit not in _LENGTH:
        raise GHVInputError(f"{name}: unknown unit {unit!r} in {text!r}; use one of {', '.join(_LENGTH)}")
    return float(m.group(1)) * _LENGTH[unit]


#: accepted units of the files (problem files, scenario files) for each library unit, with the
#: factor to the library unit
UNITS = {
    "ft": {"ft": 1.0, "m": FT_PER_M, "km": 1000 * FT_PER_M, "kft": 1000.0},
    "rad": {"rad": 1.0, "deg": DEG},
    "ft/s": {"ft/s": 1.0, "m/s": FT_PER_M, "kt": FT_S_PER_KT},
    "lbf/ft^2": {"lbf/ft^2": 1.0, "psf": 1.0},
    "lbf": {"lbf": 1.0},
    "lbf/s": {"lbf/s": 1.0},
    "s": {"s": 1.0},
    "-": {"-": 1.0, "": 1.0},
    "BTU/(ft^2 s)": {"BTU/(ft^2 s)": 1.0},
    "slug/ft^3": {"slug/ft^3": 1.0},
    "rad/s": {"rad/s": 1.0, "deg/s": DEG},
    "1/s": {"1/s": 1.0},
    "1/s^2": {"1/s^2": 1.0},
}
