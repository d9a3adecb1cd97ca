"""Figures of the vehicle model (matplotlib, imported only when a plot is asked for).

Each function returns the matplotlib Figure; ``save(fig, path)`` writes it atomically.
"""
import os
from pathlib import Path

import numpy as np

from .units import DEG


def _plt():
    import matplotlib.pyplot as plt
    return plt


def save(fig, path):
    """Write ``fig`` to ``path`` atomically (a temporary file renamed into place)."""
    path = Path(path)
    tmp = path.with_name(path.stem + ".tmp" + path.suffix)
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def aero_maps(aero=None, mach=None, alphas_deg=(0, 2, 4, 6, 8, 10, 12)):
    """CL, CD, Cm (about the MRC) and L/D vs Mach at several angles of attack, zero deflections.

    The shaded bands are the regime-blend windows.
    """
    from .aero.keshmiri import KeshmiriAero
    aero = aero or KeshmiriAero()
    mach = np.linspace(0.3, 24.2, 800) if mach is None else np.asarray(mach)
    F = aero.function.map(len(mach))
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for a in alphas_deg:
        out = F(mach[None, :], a * DEG, 0, 0, 0, 0, 0, 0, 0)
        cl, cd, cm = (np.asarray(out[i]).ravel() for i in (0, 1, 4))
        for ax, v in zip(axes.flat, (cl, cd, cm, cl / cd)):
            ax.plot(mach, v, label=f"α = {a}°")
    for ax, title in zip(axes.flat, ("C_L", "C_D", "C_m about the MRC", "L/D")):
        ax.set_title(title)
        ax.grid(alpha=0.3)
        for lo, hi in (aero.options.blend_sub_super, aero.options.blend_super_hyper):
            ax.axvspan(lo, hi, color="0.85", zorder=0)
        ax.set_xscale("log")
    for ax in axes[1]:
        ax.set_xlabel("Mach")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(f"GHV aerodynamics ({aero.name}, residuals {aero.options.control_residuals}); "
                 "grey: regime-blend windows", fontsize=10)
    fig.tight_layout()
    return fig


def propulsion_curves(engine=None, altitudes_ft=(0, 30000, 60000, 90000, 120000), throttle=1.0):
    """Thrust vs Mach at several altitudes, and Isp vs Mach, with the mode-change windows."""
    import casadi as ca

    from .propulsion import CombinedCycleEngine
    engine = engine or CombinedCycleEngine()
    mach = np.linspace(0.0, 24.0, 600)
    s = [ca.SX.sym(n) for n in "tmh"]
    out = engine.symbolic(*s)
    F = ca.Function("e", s, [out["thrust_lbf"], out["isp_s"], out["fuel_flow_lbf_s"]]).map(len(mach))
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for h in altitudes_ft:
        T, isp, _ = (np.asarray(v).ravel() for v in F(throttle, mach[None, :], h))
        a1.plot(mach, T / 1e3, label=f"{h / 1000:.0f} kft")
    a2.plot(mach, np.asarray(F(throttle, mach[None, :], 60000)[1]).ravel())
    for ax in (a1, a2):
        for lo, hi in engine.windows.values():
            ax.axvspan(lo, hi, color="0.85", zorder=0)
        ax.grid(alpha=0.3)
        ax.set_xlabel("Mach")
    a1.set_ylabel(f"thrust at throttle {throttle:g} [1000 lbf]")
    a1.legend(fontsize=8)
    a1.set_title("thrust: turbojet | ramjet | rocket (grey: mode windows)")
    a2.set_ylabel("Isp [s]")
    a2.set_title("specific impulse (NASA TM-102610 Fig. 35 fit)")
    fig.tight_layout()
    return fig


def mass_properties(mass=None):
    """x_cg and inertias vs weight: the smooth fits and the TM Fig. 33 readings."""
    from .mass import MassModel
    mass = mass or MassModel()
    w = np.linspace(mass.empty_weight_lbf, mass.gross_weight_lbf, 200)
    props = [mass(wi) for wi in w]
    d = mass.data
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    a1.plot(w / 1e3, [p.xcg_aft_of_mrc_ft for p in props], label="fit")
    a1.plot(d["weight_lbf"] / 1e3, d["xcg_aft_of_mrc_ft"], "o", label="TM Fig. 33 readings")
    a1.set_ylabel("c.g. aft of the moment reference [ft]")
    for key, label in (("ixx_slug_ft2", "Ixx"), ("iyy_slug_ft2", "Iyy = Izz")):
        a2.semilogy(w / 1e3, [getattr(p, key) for p in props], label=f"{label} fit")
        a2.semilogy(d["weight_lbf"] / 1e3, d[key], "o", label=f"{label} readings")
    a2.set_ylabel("moment of inertia [slug ft²]")
    for ax in (a1, a2):
        ax.set_xlabel("weight [1000 lbf]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def eigenvalues_vs_mach(results, lins=None):
    """Eigenvalues of the linear models along a sweep, coloured by Mach, with the mode names."""
    from .linearize import linearize
    from .modes import modes
    lins = lins or [linearize(r) for r in results]
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    machs = [lin.operating_point["mach"] for lin in lins]
    cmap = plt.get_cmap("viridis")
    lo, hi = min(machs), max(machs)
    for lin, m in zip(lins, machs):
        c = cmap((m - lo) / (hi - lo + 1e-12))
        for md in modes(lin):
            ev = md.eigenvalue
            ax = a1 if md.group == "longitudinal" else a2
            ax.plot([ev.real, ev.real], [ev.imag, -ev.imag], "o", color=c, ms=4)
    for ax, title in ((a1, "longitudinal"), (a2, "lateral-directional")):
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("real part [1/s]")
        ax.set_ylabel("imaginary part [rad/s]")
        ax.set_title(f"{title} eigenvalues")
        ax.grid(alpha=0.3)
    fig.colorbar(plt.cm.ScalarMappable(norm=plt.Normalize(lo, hi), cmap=cmap), ax=(a1, a2), label="Mach")
    fig.suptitle(f"eigenvalues of the trimmed GHV, Mach {lo:g}-{hi:g}", fontsize=10)
    return fig


def envelope_lines(ax, corridor_psf=(500.0, 2260.0), mass_flux_lbm_ft2_s=(1.0, 10.0, 100.0), mach_max=14.0,
                   altitude_max_ft=160000.0):
    """Draw on ``ax`` (altitude [1000 ft] vs Mach) the lines of constant dynamic pressure (the corridor,
    red dashed) and of constant freestream mass flow per unit area rho V (grey dotted, in lbm/(ft^2 s),
    seed 001 Fig. 3: what an air-breathing inlet swallows), US76 atmosphere."""
    from .atmosphere import US76
    from .units import G0_FT_S2
    h = np.linspace(0.0, altitude_max_ft, 400)
    atm = US76()(h)
    rho, a = atm["density"], atm["speed_of_sound"]
    for q in corridor_psf or ():
        m = np.sqrt(2.0 * q / rho) / a
        keep = m <= mach_max
        ax.plot(m[keep], h[keep] / 1e3, "r--", lw=0.9)
        if keep.any():
            k = np.flatnonzero(keep)[-1]
            ax.annotate(f"q = {q:g} psf", (m[k], h[k] / 1e3), fontsize=7, color="r", ha="right", va="bottom")
    for f in mass_flux_lbm_ft2_s or ():
        m = f / G0_FT_S2 / rho / a          # rho V = f [lbm/(ft^2 s)] / g0 [slug/(ft^2 s)]
        keep = m <= mach_max
        ax.plot(m[keep], h[keep] / 1e3, ":", color="0.45", lw=0.9)
        if keep.any():
            k = np.flatnonzero(keep)[-1]
            ax.annotate(f"ρV = {f:g} lbm/(ft² s)", (m[k], h[k] / 1e3), fontsize=7, color="0.35", ha="right", va="bottom")
    ax.set_xlim(0, mach_max)
    ax.set_ylim(0, altitude_max_ft / 1e3)
    ax.set_xlabel("Mach")
    ax.set_ylabel("altitude [1000 ft]")


def ascent_envelope(solutions, labels=None, corridor_psf=(500.0, 2260.0), mass_flux_lbm_ft2_s=(1.0, 10.0, 100.0),
                    engine=None):
    """Altitude vs Mach of trajectory solutions over the corridor and constant mass-flow lines, the
    engine mode windows shaded (seed 001 Fig. 3 style): those of ``engine``, else those recorded in
    the first solution's model, else the default engine's."""
    if engine is not None:
        windows = list(engine.windows.values())
    else:
        recorded = solutions[0].phases[0].model.info.get("mode_windows_mach") if solutions else None
        if recorded:
            windows = [tuple(v) for v in recorded.values()]
        else:
            from .propulsion import CombinedCycleEngine
            windows = list(CombinedCycleEngine().windows.values())
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.6))
    top = 0.0
    mmax = 0.0
    for j, sol in enumerate(solutions):
        for ps in sol.phases:
            t, x, u, y = ps.dense()
            mach = y[ps.model.outputs.index("mach")]
            alt = x[ps.model.states.index("altitude")]
            lab = f"{labels[j] if labels else sol.problem.name}: {ps.phase.name}"
            ax.plot(mach, alt / 1e3, lw=2, label=lab)
            top, mmax = max(top, alt.max()), max(mmax, mach.max())
    for lo, hi in windows:
        ax.axvspan(lo, hi, color="0.9", zorder=0)
    envelope_lines(ax, corridor_psf, mass_flux_lbm_ft2_s, mach_max=max(4.0, np.ceil(mmax + 1)),
                   altitude_max_ft=max(60000.0, 1.25 * top))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("altitude vs Mach: corridor (red), constant rho V (grey), engine mode windows (shaded)", fontsize=9)
    fig.tight_layout()
    return fig
