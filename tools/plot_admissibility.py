"""The figure of docs/admissibility.md: what the admissible model changed, in three panels.

(a) the total C_D with every surface trailing edge up at alpha 12 deg (both elevons +20 deg, canard
-10 deg) vs Mach, the model before (the K05 subsonic elevons, no floor) against the default model,
and the undeflected C_D at alpha 0; (b) the TM deck's Isp at Mach 6 vs phi against the first-law
bound and the clipped Isp the model burns; (c) the pitch-trimmed (L/D)max vs Mach of the fits and with the wind-tunnel
calibration, against the wind tunnel's 2.7.  Run: ``python tools/plot_admissibility.py [OUT.png]``.
"""
import json
import sys

import casadi as ca
import numpy as np

from ghv_casadi.core.data import models_dir
from ghv_casadi.vehicles.ghv import GHVComponents
from ghv_casadi.vehicles.ghv.aero import AeroOptions
from ghv_casadi.vehicles.ghv.propulsion import PropulsionOptions, air_breathing_isp_limit, build_engine

D = np.pi / 180


def _drag(comp, machs):
    m = ca.SX.sym("m")
    c = comp.aero.symbolic(m, 12 * D, 0.0, 20 * D, 20 * D, 0.0)
    cd = comp.aero.floor_drag(m, c["CD"] + comp.canard.symbolic(m, 12 * D, -10 * D)["CD"])
    cd0 = comp.aero.symbolic(m, 0.0, 0.0, 0.0, 0.0, 0.0)["CD"]
    f = ca.Function("f", [m], [cd, cd0]).map(len(machs))
    return [np.asarray(v).ravel() for v in f(machs)]


def main(out="docs/admissibility.png"):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    machs = np.linspace(0.3, 1.3, 201)
    before = AeroOptions(subsonic_elevons="k05", hypersonic_drag="fit", transonic_lift="blend", drag_floor="none")
    old, _ = _drag(GHVComponents(aero_options=before), machs)
    new, cd0 = _drag(GHVComponents(), machs)
    ax[0].plot(machs, old, "r-", label="before (K05 subsonic elevons)")
    ax[0].plot(machs, new, "b-", label="default model")
    ax[0].plot(machs, cd0, "k:", label="undeflected, alpha 0 (the floor)")
    ax[0].axhline(0.0, color="0.5", lw=0.8)
    ax[0].set(xlabel="Mach", ylabel="total C_D", title="(a) alpha 12 deg, elevons +20 deg, canard -10 deg")
    ax[0].legend(fontsize=8)
    engine = build_engine(PropulsionOptions(model="tm102610"))
    phi = np.linspace(0.05, 5.0, 200)
    v = 6 * 968.08
    deck = [float(engine.isp(6.0, 1000.0, p)) for p in phi]
    bound = [float(air_breathing_isp_limit(v, p)) for p in phi]
    burnt = [float(engine.symbolic({"throttle": p}, 6.0, 80000.0, 1000.0, 58.0, v)["isp_s"]) for p in phi]
    ax[1].plot(phi, deck, "r-", label="TM-102610 deck as read")
    ax[1].plot(phi, bound, "k--", label="first-law bound")
    ax[1].plot(phi, burnt, "b-", label="the model (clipped)")
    ax[1].set(xlabel="equivalence ratio phi", ylabel="Isp [s]", title="(b) Mach 6, 1,000 psf", ylim=(0, 6000))
    ax[1].legend(fontsize=8)
    doc = json.loads((models_dir() / "ghv" / "aero_calibration_wind_tunnel.json").read_text())
    m = np.asarray(doc["mach"])
    fits = np.asarray(doc["trimmed_lift_to_drag_max"])
    ax[2].plot(m, fits, "ro-", ms=3, label="fits (trimmed)")
    from trimmed_lift_to_drag import trimmed_ld_max

    from ghv_casadi.vehicles import build as build_vehicle
    calibrated = build_vehicle("ghv_point_mass", calibration="wind_tunnel")
    grid = np.linspace(4.0, 24.2, 41)
    ax[2].plot(grid, [trimmed_ld_max(calibrated, g)[0] for g in grid], "b-", label="calibrated ('wind_tunnel')")
    ax[2].axhline(doc["target_lift_to_drag"], color="k", ls="--", lw=0.8, label="wind tunnel (L/D)max < 2.7")
    ax[2].set(xlabel="Mach", ylabel="trimmed (L/D)max", title="(c) 1,000 psf, 250,000 lb")
    ax[2].legend(fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
