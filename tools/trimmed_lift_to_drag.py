"""Trimmed maximum lift-to-drag ratio of the GHV vs Mach (pitch-trimmed on the elevons, no thrust).

For each Mach number, at a dynamic pressure and weight (defaults 1,000 psf, 250,000 lb, the TM
Fig. 33 c.g.), every alpha of the aerodynamic data's range is trimmed in pitch (Cm about the c.g.
= 0) by the symmetric elevon, within its travel, and the largest L/D of the trimmed points is kept.
The wind tunnel's (L/D)max is below 2.7 at supersonic and hypersonic speeds (Keshmiri et al.,
AIAA 2005-6257); the numbers this prints are how far the fits are from it, and the drag factor the
``hypersonic_drag_calibration = 'wind_tunnel'`` option (models/ghv/aero_calibration_wind_tunnel.json)
applies.  Run: ``python tools/trimmed_lift_to_drag.py [--write]``.
"""
import argparse
import json

import numpy as np
from scipy.optimize import brentq

from ghv_casadi.core.data import models_dir
from ghv_casadi.units import DEG
from ghv_casadi.vehicles import build as build_vehicle

MACHS = (4.0, 4.5, 5.0, 5.5, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.5, 15.0, 16.5, 18.0, 19.5, 21.0, 22.5, 24.2)
TARGET = 2.7


def trimmed_ld_max(model, mach, qbar_psf=1000.0, weight_lbf=250000.0):
    """(L/D max, alpha [deg], elevon [deg]) of the pitch-trimmed vehicle at ``mach`` and ``qbar_psf``."""
    h = brentq(lambda z: model.vehicle.dynamic_pressure_psf(mach, z) - qbar_psf, 0.0, 250000.0)
    v = mach * model.vehicle.speed_of_sound(h)
    x = model.state({"altitude": h, "velocity": v, "weight": weight_lbf})
    iy, il = model.outputs.index("Cm_cg"), model.outputs.index("lift_over_drag")
    best = (-np.inf, None, None)
    for a in np.arange(-1.0, 12.001, 0.25):
        def cm(d, a=a):
            return float(model(x, model.control({"alpha": a * DEG, "elevon": d * DEG}))[1][iy])
        lo, hi = cm(-20.0), cm(20.0)
        if lo * hi > 0:
            continue
        d = brentq(cm, -20.0, 20.0, xtol=1e-6)
        ld = float(model(x, model.control({"alpha": a * DEG, "elevon": d * DEG}))[1][il])
        if ld > best[0]:
            best = (ld, a, d)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write the calibration file")
    ap.add_argument("--calibrated", action="store_true", help="evaluate the calibrated model")
    args = ap.parse_args(argv)
    opts = {"calibration": "wind_tunnel"} if args.calibrated else {}
    model = build_vehicle("ghv_point_mass", **opts)
    rows = []
    for m in MACHS:
        ld, a, d = trimmed_ld_max(model, m)
        rows.append((m, ld, a, d))
        print(f"Mach {m:5.1f}: trimmed (L/D)max {ld:5.2f} at alpha {a:5.2f} deg, elevon {d:6.2f} deg")
    if args.write:
        factors = [max(1.0, ld / TARGET) for _, ld, _, _ in rows]
        doc = {"schema": "ghv_casadi.aero_calibration/1", "name": "aero_calibration_wind_tunnel",
               "source": ("ghv_casadi calibration (tools/trimmed_lift_to_drag.py): a factor on the hypersonic set's "
                          "C_D vs Mach that brings the pitch-trimmed (L/D)max of the Keshmiri fits (q = 1,000 psf, "
                          "250,000 lb, TM Fig. 33 c.g.) down to 2.7, the wind tunnel's bound (Keshmiri et al., AIAA "
                          "2005-6257: (L/D)max < 2.7 at supersonic and hypersonic speeds; STARS CFD C_D about half "
                          "of APAS and a third of the wind tunnel's). Factor 1 where the fits are already below."),
               "target_lift_to_drag": TARGET, "mach": [r[0] for r in rows],
               "trimmed_lift_to_drag_max": [round(r[1], 4) for r in rows],
               "alpha_deg_at_max": [r[2] for r in rows], "drag_factor": [round(f, 4) for f in factors]}
        path = models_dir() / "ghv" / "aero_calibration_wind_tunnel.json"
        path.write_text("{\n" + ",\n".join(f" {json.dumps(k)}: {json.dumps(v)}" for k, v in doc.items()) + "\n}\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
