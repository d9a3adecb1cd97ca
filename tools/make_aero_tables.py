"""Regenerate models/ghv/aero_tables_nasa_breakpoints.json from the polynomial database.

Usage: ``python tools/make_aero_tables.py`` (from the checkout, with the package importable).
The tables hold the polynomials (default blend, residuals kept) at the NASA TM-102610 p. 7
breakpoints; tests/test_aero_tables.py checks that the file still matches.
"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ghv_casadi.units import DEG  # noqa: E402
from ghv_casadi.vehicles.ghv.aero import (  # noqa: E402  # noqa: E402
    COEFFICIENTS,
    CONTROL_PARTS,
    AeroOptions,
    KeshmiriAero,
)
from ghv_casadi.vehicles.ghv.aero_tables import TABLE_PARTS_2D  # noqa: E402

MACH = [0.3, 0.7, 0.9, 1.5, 2.5, 4.0, 6.0, 10.0, 15.0, 20.0, 24.2]
ALPHA = [-1.0, 0.0, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0]
DELTA = [-20.0, -10.0, 0.0, 10.0, 20.0]


def build():
    poly = KeshmiriAero(AeroOptions.as_published())
    tables = {c: {} for c in COEFFICIENTS}
    for coeff in COEFFICIENTS:
        for part in TABLE_PARTS_2D[coeff]:
            tables[coeff][part] = [[_part(poly, m, a, {}, coeff, part) for a in ALPHA] for m in MACH]
        for part in CONTROL_PARTS:
            if part in poly.fits["subsonic"][coeff]:
                tables[coeff][part] = [[[_part(poly, m, a, {part: d}, coeff, part) for d in DELTA]
                                        for a in ALPHA] for m in MACH]
    return {
        "schema": "ghv_casadi.aero_tables/1",
        "name": "keshmiri2005_tables",
        "source": ("Keshmiri et al. AIAA 2005-6257 polynomials (models/ghv/aero_keshmiri2005.json, default "
                   "regime blend, zero-deflection residuals kept) evaluated at the breakpoints of NASA "
                   "TM-102610 p. 7 by tools/make_aero_tables.py."),
        "units": {"alpha_deg": "deg", "deflection_deg": "deg", "beta parts": "per rad",
                  "p, r parts": "per pb/2V, rb/2V", "q part": "per qc/2V"},
        "breakpoints": {"mach": MACH, "alpha_deg": ALPHA, "deflection_deg": DELTA},
        "tables": tables,
    }


def _part(poly, mach, alpha_deg, deflection, coeff, part):
    d = {k: deflection.get(k, 0.0) * DEG for k in CONTROL_PARTS}
    out = poly.parts_function()(mach=mach, alpha_rad=alpha_deg * DEG, right_elevon_rad=d["right_elevon"],
                                left_elevon_rad=d["left_elevon"], rudder_rad=d["rudder"])
    return round(float(out[f"{coeff}.{part}"]), 15)


if __name__ == "__main__":
    out = Path(__file__).resolve().parent.parent / "models" / "ghv" / "aero_tables_nasa_breakpoints.json"
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(build(), separators=(",", ":")) + "\n")
    os.replace(tmp, out)
    print("wrote", out)
