"""Figures (matplotlib, imported only when a plot is asked for): model components, sweeps, linear
models and trajectory solutions.

Each function returns the matplotlib Figure; ``save(fig, path)`` writes it atomically.
"""
from pathlib import Path

import numpy as np

from ..core.signals import edge_unit
from ..errors import GHVInputError
from ..units import DEG, RAD2DEG
from .export import atomic_write

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def _plt():
    import matplotlib.pyplot as plt
    return plt


def save(fig, path):
    """Write ``fig`` to ``path`` (.png, .pdf or .svg) atomically (a temporary file renamed into place)."""
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if path.suffix.lower() not in FIGURE_SUFFIXES:
        raise GHVInputError(f"plot: {str(path)!r} must end in {', '.join(FIGURE_SUFFIXES)}")
    return atomic_write(path, lambda fh: fig.savefig(fh, format=fmt, dpi=110))


def aero_maps(aero, mach=None, alphas_deg=(0, 2, 4, 6, 8, 10, 12)):
    """CL, CD, Cm (about the MRC) and L/D vs Mach at several angles of attack, zero deflections, of
    a polynomial aerodynamic database (e.g. ``model.vehicle.comp.aero`` of the GHV).

    The shaded bands are the regime-blend windows.
    """
    mach = np.linspace(*aero.box[0], 800) if mach is None else np.asarray(mach)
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
    fig.suptitle(f"aerodynamics ({aero.name}, residuals {aero.options.control_residuals}); "
                 "grey: regime-blend windows", fontsize=10)
    fig.tight_layout()
    return fig


def propulsion_curves(engine, atmosphere=None, altitudes_ft=(0, 30000, 60000, 90000, 120000), throttle=1.0,
                      mach_max=24.0, qbar_psf=None):
    """Thrust and Isp vs Mach at several altitudes of an engine model (e.g. ``model.vehicle.engine``),
    at one throttle (its other controls, if any, at zero), with its mode-change windows shaded;
    dynamic and ambient pressure from ``atmosphere`` (default US76).  ``qbar_psf``: curves at these
    constant dynamic pressures instead (the corridor's lines), the altitude where q = 0.7 p M^2."""
    import casadi as ca

    from ..physics.atmosphere import US76
    atmosphere = atmosphere or US76()
    mach = np.linspace(0.0, mach_max, 600)
    s = [ca.SX.sym(n) for n in ("throttle", "mach", "h", "q", "p")]
    u = {c.name: (s[0] if i == 0 else 0.0) for i, c in enumerate(engine.controls)}
    out = engine.symbolic(u, *s[1:])
    F = ca.Function("e", s, [out["thrust_lbf"], out["isp_s"]]).map(len(mach))
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    if qbar_psf is not None:
        hs = np.linspace(0.0, 250000.0, 2501)
        ps = np.asarray(atmosphere(hs)["pressure"])
        curves = []
        for qv in qbar_psf:
            p = qv / (0.7 * np.maximum(mach, 0.05) ** 2)
            h = np.interp(-np.log(p), -np.log(ps), hs)
            curves.append((f"{qv:g} psf", h, np.full_like(mach, qv), p))
    else:
        curves = []
        for h in altitudes_ft:
            air = atmosphere(float(h))
            q = 0.5 * air["density"] * (mach * air["speed_of_sound"]) ** 2
            curves.append((f"{h / 1000:.0f} kft", np.full_like(mach, h), q, np.full_like(mach, air["pressure"])))
    for label, h, q, p in curves:
        T, isp = (np.asarray(v).ravel() for v in F(throttle, mach[None, :], h[None, :], q[None, :], p[None, :]))
        a1.plot(mach, T / 1e3, label=label)
        a2.plot(mach, isp, label=label)
    for ax in (a1, a2):
        for lo, hi in engine.windows.values():
            ax.axvspan(lo, hi, color="0.85", zorder=0)
        ax.grid(alpha=0.3)
        ax.set_xlabel("Mach")
    unit = engine.controls[0].unit
    a1.set_ylabel(f"thrust at {engine.controls[0].name} {throttle:g} {'' if unit == '-' else unit} [1000 lbf]")
    a1.legend(fontsize=8)
    a1.set_title(f"{engine.name}: thrust (grey: mode windows)")
    a2.set_ylabel("Isp [s]")
    a2.set_yscale("log")
    a2.set_title(f"{engine.name}: specific impulse")
    fig.tight_layout()
    return fig


def mass_properties(mass):
    """x_cg and inertias vs weight of a mass model: the smooth fits and the readings they fit."""
    w = np.linspace(mass.empty_weight_lbf, mass.gross_weight_lbf, 200)
    props = [mass(wi) for wi in w]
    d = mass.data
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    a1.plot(w / 1e3, [p.xcg_aft_of_mrc_ft for p in props], label="fit")
    a1.plot(d["weight_lbf"] / 1e3, d["xcg_aft_of_mrc_ft"], "o", label="readings")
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
    from ..analysis.linearize import linearize
    from ..analysis.modes import modes
    lins = lins or [linearize(r) for r in results]
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    machs = [lin.operating_point.value("mach") for lin in lins]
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
    vehicle = lins[0].metadata.get("vehicle", "vehicle") if lins else "vehicle"
    fig.suptitle(f"eigenvalues of the trimmed {vehicle}, Mach {lo:g}-{hi:g}", fontsize=10)
    return fig


def mode_spread(lins, families=("short period", "phugoid", "height mode", "roll", "Dutch roll", "spiral")):
    """The spread of each mode family's eigenvalues over a grid of linear models: the largest real
    part of the family [1/s] against Mach, one line per altitude (coloured), the band between the
    least and the most stable altitude shaded.  Above zero the mode is unstable."""
    from collections import defaultdict

    from ..analysis.modes import modes
    plt = _plt()
    by = defaultdict(dict)                          # family -> {(altitude, mach): max real part}
    for lin in lins:
        op = lin.operating_point
        key = (round(op.value("altitude"), 6), round(op.value("mach"), 6))   # a Mach differs in its last bits
        for md in modes(lin):
            fam = next((f for f in families if md.name.startswith(f)), None)
            if fam is not None:
                by[fam][key] = max(by[fam].get(key, -np.inf), md.eigenvalue.real)
    alts = sorted({round(lin.operating_point.value("altitude"), 6) for lin in lins})
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.4), layout="constrained", squeeze=False)
    for ax, fam in zip(axes.ravel(), families):
        pts = by.get(fam, {})
        machs = sorted({m for (_, m) in pts})
        if machs:
            lo = [min(v for (a, m), v in pts.items() if m == mach) for mach in machs]
            hi = [max(v for (a, m), v in pts.items() if m == mach) for mach in machs]
            ax.fill_between(machs, lo, hi, color="0.85", lw=0)
        for i, alt in enumerate(alts):
            line = sorted((m, v) for (a, m), v in pts.items() if a == alt)
            if line:
                ax.plot(*zip(*line), lw=0.9, color=cmap(i / max(1, len(alts) - 1)))
        ax.axhline(0, color="k", lw=0.8)
        ax.set_title(fam, fontsize=10)
        ax.set_xlabel("Mach")
        ax.set_ylabel("largest real part [1/s]")
        ax.grid(alpha=0.3)
    if alts:
        fig.colorbar(plt.cm.ScalarMappable(norm=plt.Normalize(alts[0] / 1e3, alts[-1] / 1e3), cmap=cmap),
                     ax=axes, label="altitude [1000 ft]")
    fig.suptitle(f"eigenvalue spread of {len(lins):,} trimmed linear models (grey: range over the altitudes)",
                 fontsize=10)
    return fig


def envelope_lines(ax, corridor_psf=(), mass_flux_lbm_ft2_s=(1.0, 10.0, 100.0), mach_max=14.0,
                   altitude_max_ft=160000.0):
    """Draw on ``ax`` (altitude [1000 ft] vs Mach) the lines of constant dynamic pressure (the corridor,
    red dashed) and of constant freestream mass flow per unit area rho V (grey dotted, in lbm/(ft^2 s),
    as Keshmiri et al., AIAA 2006-8087 Fig. 3: what an air-breathing inlet swallows), US76 atmosphere."""
    from ..physics.atmosphere import US76
    from ..units import G0_FT_S2
    h = np.linspace(0.0, altitude_max_ft, 400)
    atm = US76()(h)
    rho, a = atm["density"], atm["speed_of_sound"]
    for q in corridor_psf or ():
        m = np.sqrt(2.0 * q / rho) / a
        keep = m <= mach_max
        ax.plot(m[keep], h[keep] / 1e3, "r--", lw=0.9)
        if keep.any():
            k = np.flatnonzero(keep)[-1]
            ax.annotate(f"q = {q:g} psf", (m[k], h[k] / 1e3), fontsize=7, color="r", ha="left", va="top",
                        xytext=(3, -2), textcoords="offset points")
    for f in mass_flux_lbm_ft2_s or ():
        m = f / G0_FT_S2 / rho / a          # rho V = f [lbm/(ft^2 s)] / g0 [slug/(ft^2 s)]
        keep = m <= mach_max
        ax.plot(m[keep], h[keep] / 1e3, ":", color="0.45", lw=0.9)
        if keep.any():
            idx = np.flatnonzero(keep)
            k = idx[int(0.45 * (len(idx) - 1))]        # mid-line: clear of the corridor labels at the ends
            ax.annotate(f"ρV = {f:g} lbm/(ft² s)", (m[k], h[k] / 1e3), fontsize=7, color="0.35", ha="left",
                        va="top", xytext=(3, -2), textcoords="offset points")
    ax.set_xlim(0, mach_max)
    ax.set_ylim(0, altitude_max_ft / 1e3)
    ax.set_xlabel("Mach")
    ax.set_ylabel("altitude [1000 ft]")


def ascent_envelope(solutions, labels=None, corridor_psf=None, mass_flux_lbm_ft2_s=(1.0, 10.0, 100.0),
                    engine=None, highlight_controls=(), threshold=1e-3):
    """Altitude vs Mach of trajectory solutions over the corridor (default: the vehicle's) and the
    constant mass-flow lines, the engine mode windows shaded (as Keshmiri et al., AIAA 2006-8087
    Fig. 3): those of ``engine``, else those recorded in the first solution's model (none if it
    records none).  ``highlight_controls``: control names whose use (|value| > ``threshold``, in
    library units) is marked along the paths (e.g. a canard, or a second throttle)."""
    first = solutions[0].phases[0].model if solutions else None
    if corridor_psf is None and first is not None:
        corridor_psf = first.vehicle.corridor_psf
    if engine is not None:
        windows = list(engine.windows.values())
    else:
        recorded = first.info.get("mode_windows_mach") if first is not None else None
        windows = [tuple(v) for v in recorded.values()] if recorded else []
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 5.2))
    top = 0.0
    mmax = 0.0
    marked = set()
    for j, sol in enumerate(solutions):
        for ps in sol.phases:
            t, x, u, y = ps.dense()
            mach = y[ps.model.outputs.index("mach")]
            alt = x[ps.model.states.index("altitude")]
            lab = f"{labels[j] if labels else sol.problem.name}: {ps.phase.name}"
            ax.plot(mach, alt / 1e3, lw=2, label=lab)
            top, mmax = max(top, alt.max()), max(mmax, mach.max())
            for k, name in enumerate(highlight_controls):
                if name in ps.model.controls.names:
                    used = np.abs(u[ps.model.controls.index(name)]) > threshold
                    if used.any():
                        ax.plot(mach[used], alt[used] / 1e3, ls="none", marker="os^v"[k % 4], ms=5, mfc="none",
                                color=f"C{(k + 5) % 10}", label=None if name in marked else f"{name} in use")
                        marked.add(name)
    for lo, hi in windows:
        ax.axvspan(lo, hi, color="0.9", zorder=0)
    envelope_lines(ax, corridor_psf, mass_flux_lbm_ft2_s, mach_max=max(4.0, np.ceil(mmax + 1)),
                   altitude_max_ft=max(60000.0, 1.25 * top))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)   # below the axes: over no data
    ax.set_title("altitude vs Mach: corridor (red), constant rho V (grey), engine mode windows (shaded)", fontsize=9)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------- sweeps

_REASON_COLORS = {"trimmed": "tab:green", "thrust": "tab:red", "surface": "tab:orange", "alpha": "tab:purple",
                  "corridor": "tab:gray", "other": "k"}


def sweep_feasibility(result):
    """Mach x altitude map of a sweep: trimmed points and, for the others, what prevents trim (the
    first word of the reason); the vehicle's corridor drawn dashed."""
    from ..analysis.sweep import corridor_altitude_ft
    plt = _plt()
    rows = result.table.rows                           # library units: altitude in ft
    fig, ax = plt.subplots(figsize=(8, 5))
    for key, color in _REASON_COLORS.items():
        if key == "trimmed":
            pts = [r for r in rows if r["status"] == "trimmed"]
        elif key == "other":
            pts = [r for r in rows if r["status"] != "trimmed" and r["reason"].split(":")[0] not in _REASON_COLORS]
        else:
            pts = [r for r in rows if r["status"] != "trimmed" and r["reason"].split(":")[0] == key]
        if pts:
            ax.scatter([r["mach"] for r in pts], [r["altitude"] / 1e3 for r in pts], s=14, c=color,
                       label=key if key == "trimmed" else f"no trim: {key}")
    model = result.model
    if model is not None and model.vehicle.corridor_psf and rows:
        machs = np.linspace(min(r["mach"] for r in rows), max(r["mach"] for r in rows), 40)
        for q in model.vehicle.corridor_psf:
            pts = []
            for m in machs:
                try:
                    pts.append((m, corridor_altitude_ft(model, m, q) / 1e3))
                except GHVInputError:   # this q is not reached at this Mach
                    pass
            if pts:
                ax.plot(*zip(*pts), "--", c="0.4", lw=1)
                ax.annotate(f"{q:g} psf", pts[-1], fontsize=8)
    ax.set_xlabel("Mach")
    ax.set_ylabel("altitude [1000 ft]")
    ax.set_title(f"trim feasibility ({result.trimmed}/{len(rows)} trimmed); dashed: q̄ corridor")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def sweep_trim_lines(result):
    """Trim alpha, theta, C_D and thrust required vs Mach for each line of a sweep (as Keshmiri et
    al., AIAA 2006-8087 Figs. 4-8)."""
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    table = result.table.where("status", "trimmed")
    key = "dynamic_pressure" if result.kind == "corridor" else "altitude"
    lines = sorted({round(v, 3) for v in result.table.column(key)})
    alpha, theta = table.column("alpha"), table.column("theta")
    second, second_title = "theta", "pitch angle θ [deg]"
    if np.all(np.isfinite(theta) & (np.abs(theta - alpha) < 1e-8)):
        # level flight: theta is alpha; show the trim deflection of the first surface that moves instead
        moving = [s for s in table.columns.with_role("surface")
                  if len({round(v, 11) for v in table.column(s.name) if np.isfinite(v)}) > 1]
        if moving:
            s = moving[0]
            second, second_title = s.name, f"trim {s.name.replace('_', ' ')} [{edge_unit(s)[0]}] (θ = α: level)"
    for v in lines:
        pts = sorted([r for r in table.rows if round(r[key], 3) == v], key=lambda r: r["mach"])
        if not pts:
            continue
        m = [r["mach"] for r in pts]
        label = f"q̄ = {v:g} psf" if key == "dynamic_pressure" else f"{v / 1e3:g} kft"
        for ax, col, scale in zip(axes.flat, ("alpha", second, "CD", "thrust"), (None, None, 1.0, 1e-3)):
            s = table.columns[col]
            f = edge_unit(s)[1] if scale is None else scale
            ax.plot(m, [np.nan if r.get(col) is None else r[col] * f for r in pts], ".-", label=label)
    for ax, title in zip(axes.flat, ("trim α [deg]", second_title, "C_D", "thrust required [1000 lbf]")):
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("Mach")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------- trajectory solutions

#: path-limited outputs of the flight's air state alone (density and speed), drawn as their level line on
#: the altitude-Mach panel of a solution (:func:`solution`)
ENVELOPE_LIMITS = ("heating_rate",)


def _limit_lines(ax, sol, mach_max, altitude_max_ft):
    """On the altitude-Mach panel: the upper path limit of each output of :data:`ENVELOPE_LIMITS` a phase
    has, as the level line of that output of the phase's model over altitude and Mach (evaluated at the
    phase's first state with altitude and speed replaced, controls at their first values)."""
    done = set()
    for ps in sol.phases:
        m = ps.model
        for name in ENVELOPE_LIMITS:
            hi = ps.phase.path.get(name, (-np.inf, np.inf))[1]
            if (name, hi) in done or not np.isfinite(hi) or "mach" not in m.outputs \
                    or not {"altitude", "velocity"} <= set(m.states.names):
                continue
            done.add((name, hi))
            h, v = np.meshgrid(np.linspace(0.0, altitude_max_ft, 60), np.linspace(100.0, 1200.0 * mach_max, 90))
            X = np.repeat(ps.x[:, :1], h.size, axis=1)
            X[m.states.index("altitude")], X[m.states.index("velocity")] = h.ravel(), v.ravel()
            U = np.repeat(ps.u[:, :1], h.size, axis=1)
            P = np.repeat(np.asarray(ps.phase.params, float).reshape(-1, 1), h.size, axis=1)
            Y = np.asarray(m.f.map(h.size)(X, U, P)[1])
            mach = Y[m.outputs.index("mach")].reshape(h.shape)
            val = Y[m.outputs.index(name)].reshape(h.shape)
            sig = m.outputs[name]
            cs = ax.contour(mach, h / 1e3, val, levels=[hi], colors="darkorange", linestyles="--", linewidths=0.9)
            if cs.allsegs and len(cs.allsegs[0]):
                seg = max(cs.allsegs[0], key=len)
                k = int(0.3 * (len(seg) - 1))        # low on the line: the flights ride its upper end
                ax.annotate(f"{name} = {hi:g} {sig.unit}", tuple(seg[k]), fontsize=7, color="darkorange",
                            ha="left", va="top", xytext=(4, -2), textcoords="offset points")


def _flat(values):
    """Values whose spread is rounding noise (a throttle at 1 - 1e-9, a latitude of 1e-16) as the
    constant they are, so that the axis shows that constant and no offset."""
    v = np.asarray(values, dtype=float)
    scale = max(1.0, float(np.nanmax(np.abs(v)))) if v.size else 1.0
    if v.size and float(np.nanmax(v) - np.nanmin(v)) < 1e-7 * scale:
        return np.full_like(v, round(float(np.nanmean(v)), 6) + 0.0)
    return v


def _plain(ax):
    """No offset or scientific-notation multiplier on the axis' ticks."""
    ax.ticklabel_format(axis="y", useOffset=False, style="plain")


def solution(sol, corridor_psf=None):
    """States, controls, every path-constrained output with its limits (red dashed), dynamic pressure
    with the corridor, altitude vs Mach and the ground track (latitude vs longitude, where a model has
    both) of a trajectory solution; one colour a phase, named in the legend.  ``corridor_psf``
    defaults to the problem's."""
    plt = _plt()
    corridor_psf = sol.problem.corridor_psf if corridor_psf is None else corridor_psf
    models = [ps.model for ps in sol.phases]
    constrained = []                       # every output with a path constraint in any phase
    for ph in sol.problem.phases:
        constrained += [n for n in ph.path if n not in constrained]
    has_q = any("dynamic_pressure" in m.outputs for m in models)
    outputs = constrained + (["dynamic_pressure"] if has_q and "dynamic_pressure" not in constrained else [])
    has_mach = any("mach" in m.outputs and "altitude" in m.states for m in models)
    has_track = any("longitude" in m.states and "latitude" in m.states for m in models)
    # one panel a signal of any phase (phases of different models show what each has)
    signals = []
    for kind in ("states", "controls"):
        for m in models:
            signals += [(kind, n) for n in getattr(m, kind).names if (kind, n) not in signals]
    signals += [("outputs", n) for n in outputs]
    panels = len(signals) + has_mach + has_track
    cols = 4
    rows = int(np.ceil(panels / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(14, 2.8 * rows))
    axes = np.atleast_1d(axes).ravel()
    env = (0.0, 0.0)
    drawn_bounds = set()
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    shared = [k for k, (kind, name) in enumerate(signals) if all(name in getattr(m, kind) for m in models)]
    for j, ps in enumerate(sol.phases):
        c = colours[j % len(colours)]
        t, x, u, y = ps.dense()
        c_lo, c_hi = ps.phase.bounds("controls")
        data = {"states": x, "controls": u, "outputs": y}
        for k, (kind, name) in enumerate(signals):
            table = getattr(ps.model, kind)
            if name not in table:
                continue
            i, sg = table.index(name), table[name]
            f = RAD2DEG if sg.unit == "rad" else 1.0
            axes[k].plot(t, _flat(data[kind][i] * f), color=c, label=ps.phase.name)
            axes[k].set_title(f"{name} [{'deg' if sg.unit == 'rad' else sg.unit}]", fontsize=9)
            if kind == "controls":                      # the control's travel in this phase: where it saturates
                for bound in (c_lo[i], c_hi[i]):
                    if np.isfinite(bound):
                        axes[k].plot([t[0], t[-1]], [bound * f] * 2, color="0.35", ls=":", lw=1.0)
                        drawn_bounds.add("control")
            if kind != "outputs":
                continue
            lo, hi = ps.phase.path.get(name, (-np.inf, np.inf))
            t_span = [t[0], t[-1]]
            for bound in (lo, hi):
                if np.isfinite(bound):          # this phase's limit, over this phase
                    axes[k].plot(t_span, [bound * f] * 2, "r--", lw=0.9)
                    drawn_bounds.add("path")
            if name == "dynamic_pressure":
                for q in corridor_psf or ():
                    axes[k].axhline(q, color="r", ls=":", lw=0.8)
        k = len(signals)
        if has_mach and "mach" in ps.model.outputs and "altitude" in ps.model.states:
            mach, alt = y[ps.model.outputs.index("mach")], x[ps.model.states.index("altitude")]
            axes[k].plot(mach, alt / 1e3, color=c, label=ps.phase.name)
            axes[k].set_title("altitude [1000 ft] vs Mach", fontsize=9)
            axes[k].set_xlabel("Mach", fontsize=8)
            env = (max(env[0], mach.max()), max(env[1], alt.max()))
        if has_track and "longitude" in ps.model.states and "latitude" in ps.model.states:
            st = ps.model.states
            axes[k + has_mach].plot(x[st.index("longitude")] * RAD2DEG, x[st.index("latitude")] * RAD2DEG, color=c,
                                    label=ps.phase.name)
            axes[k + has_mach].set_title("ground track: latitude vs longitude [deg]", fontsize=9)
            axes[k + has_mach].set_xlabel("longitude [deg]", fontsize=8)
    if has_track:                           # a track along a parallel: a degree of latitude either side, not 1e-16
        ax = axes[len(signals) + has_mach]
        lo, hi = ax.get_ylim()
        if hi - lo < 1.0:
            mid = 0.5 * (lo + hi)
            ax.set_ylim(mid - 1.0, mid + 1.0)
    if has_mach and corridor_psf:          # the corridor and the constant mass-flow lines behind the path
        envelope_lines(axes[len(signals)], corridor_psf, mach_max=np.ceil(env[0] + 0.5),
                       altitude_max_ft=min(1.2 * env[1], 280000.0))
    if has_mach:                           # the heating limit on the same plane
        _limit_lines(axes[len(signals)], sol, np.ceil(env[0] + 0.5), min(1.2 * env[1], 280000.0))
    for ax in axes[:panels]:
        ax.grid(alpha=0.3)
        _plain(ax)
    for ax in axes[panels:]:
        ax.set_visible(False)
    if len(sol.phases) > 1:                  # on a panel every phase has
        axes[shared[0] if shared else 0].legend(fontsize=7, title="phase", title_fontsize=7)
    value, unit = sol.objective_at_edge()
    for ax in axes[:len(signals)]:
        ax.set_xlabel("t [s]", fontsize=8)
    legend = [text for key, text in (("path", "red dashed: path limits"), ("control", "grey dotted: control bounds"))
              if key in drawn_bounds]
    if corridor_psf and "dynamic_pressure" in outputs:
        legend.append("red dotted: the q̄ corridor")
    fig.suptitle(f"{sol.problem.name}: objective {value:.6g} {unit}, t_f = {sol.final_time_s:.2f} s"
                 f"{'' if sol.converged else ' (NOT CONVERGED)'}" + "".join(f"; {t}" for t in legend), fontsize=10)
    fig.tight_layout()
    return fig


def simulation(sim, title=None):
    """Time histories of a simulation: Mach, altitude, alpha, theta, q, beta, phi, p, r (deg and
    deg/s), the surfaces (deg) and the throttle; a hold's command dashed; the stop reason in the title."""
    plt = _plt()
    m = sim.model
    panels = [("mach", "Mach", 1.0), ("altitude", "altitude [ft]", 1.0), ("alpha", "alpha [deg]", RAD2DEG),
              ("theta", "theta [deg]", RAD2DEG), ("q", "q [deg/s]", RAD2DEG), ("beta", "beta [deg]", RAD2DEG),
              ("phi", "phi [deg]", RAD2DEG), ("p", "p [deg/s]", RAD2DEG), ("r", "r [deg/s]", RAD2DEG)]
    panels = [pn for pn in panels if pn[0] in m.outputs or pn[0] in m.states]
    if "dynamic_pressure" in m.outputs:
        panels.insert(2, ("dynamic_pressure", "q̄ [lbf/ft²]", 1.0))
    limits = dict(getattr(m.vehicle, "limits", None) or {})
    surfaces = [s.name for s in m.controls if s.role == "surface"]
    throttles = [s.name for s in m.controls if s.role == "throttle"]
    n = len(panels) + 2
    cols = 3
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(13, 2.6 * rows), sharex=True, squeeze=False)
    axes = axes.ravel()
    for ax, (name, label, f) in zip(axes, panels):
        ax.plot(sim.t, _flat(sim.signal(name) * f), lw=1.2)
        for lim in limits.values():           # the vehicle's own limits on this signal (q̄ <= 2,260 psf)
            if lim.get("signal") == name and lim.get("upper") is not None:
                ax.axhline(lim["upper"] * f, color="r", ls="--", lw=0.9, label=f"limit {lim['upper'] * f:g}")
                ax.legend(fontsize=7)
                break
        cmd = f"{name}_command"
        if cmd in sim.reported_names:
            ax.plot(sim.t, sim.signal(cmd) * RAD2DEG, "k--", lw=1, label="command")
            ax.legend(fontsize=7)
        ax.set_ylabel(label)
        _plain(ax)
    ax = axes[len(panels)]
    for s in surfaces:
        ax.plot(sim.t, sim.control(s) * RAD2DEG, lw=1.1, label=s)
    for bound in sorted({b for s in surfaces for b in (m.controls[s].lower, m.controls[s].upper) if np.isfinite(b)}):
        ax.axhline(bound * RAD2DEG, color="0.35", ls=":", lw=1.0)       # the surfaces' travel
    ax.set_ylabel("surfaces [deg]")
    ax.legend(fontsize=7)
    ax = axes[len(panels) + 1]
    for s in throttles:
        ax.plot(sim.t, _flat(sim.control(s)), lw=1.1, label=s)
    for bound in sorted({b for s in throttles for b in (m.controls[s].lower, m.controls[s].upper) if np.isfinite(b)}):
        ax.axhline(bound, color="0.35", ls=":", lw=1.0)
    ax.set_ylabel("throttle [-]")
    if throttles:
        ax.legend(fontsize=7)
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax in axes[max(0, n - cols):n]:
        ax.set_xlabel("time [s]")
    head = title or m.name
    why = "completed" if sim.stop_reason is None else f"stopped: {sim.stop_reason}"
    fig.suptitle(f"{head}\n{why}\nred dashed: the vehicle's limits; grey dotted: the controls' travel", fontsize=10)
    fig.tight_layout()
    return fig


def earth_effects(rows):
    """Wang et al.'s Fig. 2 from :func:`~ghv_casadi.analysis.earth_effects.earth_effects` rows: the three
    accelerations as % of gravity vs Mach, one line per altitude."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    alts = sorted({r["altitude_ft"] for r in rows})
    keys = (("centrifugal_radius_pct", "(a) centrifugal, Earth radius: V^2/r"),
            ("coriolis_pct", "(b) Coriolis: 2 Omega V cos(lat) sin(heading)"),
            ("centrifugal_rotation_pct", "(c) centrifugal, rotation: Omega^2 r cos^2(lat)"))
    for ax, (k, title) in zip(axes, keys):
        for h in alts:
            sel = [r for r in rows if r["altitude_ft"] == h]
            ax.plot([r["mach"] for r in sel], [r[k] for r in sel], lw=1.3, label=f"{h * 0.3048 / 1000:.0f} km")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("Mach")
        ax.set_ylabel("% of gravity")
        ax.grid(alpha=0.3)
        _plain(ax)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def takeoff(res):
    """A take-off ground roll (:class:`~ghv_casadi.analysis.ground_roll.Takeoff`) against the runway
    distance: speed, the forces (lift, thrust, drag, normal force on the wheels) and the pitch
    attitude with the tail-strike angle."""
    from ..units import FT_S_PER_KT
    end = "lift-off" if res.lifted_off else res.end
    return _ground_roll(res, res.rotation_speed_ft_s, "rotation speed",
                        f"take-off ground roll: {res.distance_ft:,.0f} ft to {end} at "
                        f"{res.liftoff_speed_ft_s / FT_S_PER_KT:.0f} kt, {res.propellant_lbf:,.0f} lbf of propellant")


def landing(res):
    """A landing roll (:class:`~ghv_casadi.analysis.ground_roll.Landing`) against the runway distance:
    speed, the forces (the braking friction among them) and the attitude with the tail strike."""
    from ..units import FT_S_PER_KT
    return _ground_roll(res, None, None,
                        f"landing roll: {res.distance_ft:,.0f} ft from touchdown at "
                        f"{res.touchdown_speed_ft_s / FT_S_PER_KT:.0f} kt to {res.end}, brakes from "
                        f"{res.brakes_on_s:.1f} s, at most {res.max_deceleration_g:.2f} g")


def _ground_roll(res, speed_line, speed_label, title):
    from ..units import FT_S_PER_KT
    plt = _plt()
    m = res.model
    d = res.x[:, m.states.index("distance")]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    ax = axes[0]
    ax.plot(d, res.x[:, m.states.index("velocity")] / FT_S_PER_KT, lw=1.4)
    rating = getattr(m.vehicle, "tyre_speed_rating_ft_s", None)
    if rating is not None:
        ax.axhline(rating / FT_S_PER_KT, color="C3", ls="--", lw=1, label="tyre rating (assumed)")
    if speed_line is not None:
        ax.axhline(speed_line / FT_S_PER_KT, color="0.5", ls=":", lw=1, label=speed_label)
    ax.set_ylabel("speed [kt]")
    ax.legend(fontsize=8)
    ax = axes[1]
    for name in ("lift", "thrust", "drag", "normal_force", "friction"):
        ax.plot(d, res.y[:, m.outputs.index(name)] / 1000, lw=1.3, label=name.replace("_", " "))
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylabel("force [1,000 lbf]")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(d, np.degrees(res.u[:, m.controls.index("alpha")]), lw=1.4, label="pitch attitude")
    strike = getattr(m.vehicle, "tail_strike_rad", None)
    if strike is not None:
        ax.axhline(np.degrees(strike), color="C3", ls="--", lw=1, label="tail strike")
    ax.set_ylabel("alpha [deg]")
    ax.legend(fontsize=8)
    for ax in axes:
        ax.set_xlabel("distance along the runway [ft]")
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def flight_check(check, title=None):
    """A trajectory plan flown in 6-DOF (:func:`~ghv_casadi.optimal_control.flight.fly_solution`): plan
    (dashed) and flight of altitude, Mach, dynamic pressure (with the corridor) and alpha (with the
    aerodynamic data's range); the surfaces (with their travel)."""
    plt = _plt()
    sim = check.simulation
    fig, axes = plt.subplots(1, 5, figsize=(16, 3.3))
    for ax, (k, label, f) in zip(axes, (("altitude", "altitude [ft]", 1.0), ("mach", "Mach", 1.0),
                                        ("dynamic_pressure", "dynamic pressure [psf]", 1.0),
                                        ("alpha", "alpha [deg]", RAD2DEG))):
        ax.plot(sim.t + check.t_s[0], sim.signal(k) * f, lw=1.3, label="6-DOF")
        ax.plot(check.t_s, check.plan[k] * f, "k--", lw=1, label="plan")
        ax.set_ylabel(label)
        ax.set_xlabel("time [s]")
        _plain(ax)
    if check.corridor:
        for v in (check.corridor["lower_psf"], check.corridor["upper_psf"]):
            axes[2].axhline(v, color="r", ls=":", lw=0.8)
    lo, hi = getattr(sim.model.vehicle, "validity", {}).get("alpha", (-np.inf, np.inf))
    for bound in (lo, hi):
        if np.isfinite(bound):
            axes[3].axhline(bound * RAD2DEG, color="r", ls=":", lw=0.8)      # the aerodynamic data's alpha
    axes[0].legend(fontsize=8)
    surfaces = [s for s in sim.model.controls if s.role == "surface"]
    for s in surfaces:
        axes[4].plot(sim.t + check.t_s[0], sim.control(s.name) * RAD2DEG, lw=1, label=s.name)
    for bound in sorted({b for s in surfaces for b in (s.lower, s.upper) if np.isfinite(b)}):
        axes[4].axhline(bound * RAD2DEG, color="0.35", ls=":", lw=1.0)       # the surfaces' travel
    axes[4].set_ylabel("surfaces [deg]")
    axes[4].set_xlabel("time [s]")
    axes[4].legend(fontsize=7)
    why = ("flown to the end" if sim.stop_reason is None
           else f"{'completed' if sim.status == 'completed' else 'stopped'}: {sim.stop_reason}")
    fig.suptitle(f"{title or 'plan flown in 6-DOF'}: {why}", fontsize=10)
    fig.tight_layout()
    return fig


def linear_vs_nonlinear(cases):
    """``cases``: ``[(label, t, nonlinear, linear, unit), ...]``: the responses overlaid, one panel each."""
    plt = _plt()
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 3.3), squeeze=False)
    for ax, (label, t, nl, li, unit) in zip(axes[0], cases):
        ax.plot(t, nl, lw=1.4, label="nonlinear 6-DOF")
        ax.plot(t, li, "k--", lw=1, label="exact linear model")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def fit_residuals(residuals, coefficient):
    """Fit minus data of every table of ``coefficient`` against alpha and Mach, one colour a regime.
    ``residuals``: ``[(regime, part, alpha_deg, mach, fit - data)]`` (``AeroFit.residuals``)."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.4), sharey=True)
    colours = {"subsonic": "tab:blue", "supersonic": "tab:orange", "hypersonic": "tab:green"}
    seen = set()
    for regime, _part, alpha, mach, r in residuals:
        label = regime if regime not in seen else None
        seen.add(regime)
        a1.plot(alpha, r, ".", ms=2, color=colours.get(regime), label=label)
        a2.plot(mach, r, ".", ms=2, color=colours.get(regime))
    a1.set_xlabel("alpha [deg]")
    a2.set_xlabel("Mach")
    a1.set_ylabel(f"{coefficient}: fit - data")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    if seen:
        a1.legend(fontsize=8)
    fig.suptitle(f"{coefficient}: residuals of every part's fit", fontsize=10)
    fig.tight_layout()
    return fig


def coverage(rows):
    """Which source supplies which (Mach, alpha) cell: ``rows`` of ``{mach, alpha_deg, source}``
    (``AeroFit.coverage()``), one marker a source."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for k, src in enumerate(sorted({r["source"] for r in rows})):
        cells = {(r["mach"], r["alpha_deg"]) for r in rows if r["source"] == src}
        m, a = zip(*sorted(cells))
        ax.scatter(m, a, s=30 - 8 * k, marker="osd^v"[k % 5], label=src, alpha=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("Mach")
    ax.set_ylabel("alpha [deg]")
    ax.legend(fontsize=8)
    ax.set_title("coverage of the merged tables by source", fontsize=10)
    fig.tight_layout()
    return fig


def flown_spread(flights, plan, corridor_psf=None, title=""):
    """The spread of a plan's dispersed flights (:class:`~ghv_casadi.scale.flown.DispersedFlights` kept
    with ``traces=True``) around the plan: altitude vs Mach over the corridor's lines (left) and the
    dynamic pressure vs time (right); a flight that did not complete inside the corridor in red.
    ``plan``: a :class:`~ghv_casadi.optimal_control.flight.FlightCheck` of the nominal (its ``plan``)."""
    plt = _plt()
    fig, (ax, aq) = plt.subplots(1, 2, figsize=(12, 4.2))
    ok = {r["sample"]: bool(r.get("succeeded")) for r in flights.rows}
    mmax = max([float(np.max(tr["mach"])) for tr in flights.traces.values()] + [float(np.max(plan.plan["mach"]))])
    envelope_lines(ax, corridor_psf, (), mach_max=max(4.0, np.ceil(mmax + 1)))
    for k, tr in sorted(flights.traces.items(), key=lambda kv: ok.get(kv[0], False)):
        colour, lw = ("tab:blue", 0.5) if ok.get(k) else ("tab:red", 0.7)
        ax.plot(tr["mach"], tr["altitude_ft"] / 1e3, color=colour, lw=lw, alpha=0.6)
        aq.plot(tr["t_s"] - tr["t_s"][0], tr["dynamic_pressure_psf"], color=colour, lw=lw, alpha=0.6)
    ax.plot(plan.plan["mach"], plan.plan["altitude"] / 1e3, "k", lw=1.6, label="plan")
    aq.plot(plan.t_s - plan.t_s[0], plan.plan["dynamic_pressure"], "k", lw=1.6, label="plan")
    for q in corridor_psf or ():
        aq.axhline(q, color="r", ls="--", lw=0.9)
    ax.legend(fontsize=8, loc="upper left")
    aq.set_xlabel("time [s]")
    aq.set_ylabel("dynamic pressure [psf]")
    aq.grid(alpha=0.3)
    n, good = len(flights.rows), sum(ok.values())
    fig.suptitle(f"{title}: {good} of {n} flights completed inside the limits (blue), {n - good} did not (red)",
                 fontsize=10)
    fig.tight_layout()
    return fig


def montecarlo(rows, title="", study=None):
    """Histograms of a Monte Carlo's results and the main one against each drawn value.

    ``study``: the study's record (:meth:`~ghv_casadi.scale.montecarlo.MonteCarlo.metadata`, also
    the Parquet file's metadata): its ``kind`` and, for a trim, the ``roles`` of the vehicle's
    controls (the columns of its surfaces and throttles).  A trim study: alpha, the first surface
    that varies, the first throttle and the least damped short-period and Dutch-roll eigenvalues;
    alpha is plotted against the draws.  A trajectory study: the objective, the fuel, the final time
    and the peaks of the path constraints; the objective is plotted against the draws.  A flight study:
    the largest altitude and Mach deviations from the plan, the dynamic pressure's extremes (with the
    corridor) and the fuel; the altitude deviation against the draws, the samples that failed (did not
    complete inside the corridor) in red.
    """
    plt = _plt()
    if not study or study.get("kind") not in ("trim", "trajectory", "flight"):
        raise GHVInputError("study: the Monte Carlo's metadata (MonteCarlo.metadata(): kind 'trim', 'trajectory' "
                            "or 'flight')")
    trims, flights = study["kind"] == "trim", study["kind"] == "flight"
    roles = study.get("roles", {})
    good = "trimmed" if trims else "converged"
    ok = [r for r in rows if (r.get("status") != "invalid" if flights else r.get("status") == good)]
    drawn = sorted(k for k in (rows[0] if rows else {}) if k.startswith("drawn_"))

    def spread(k):
        v = [r[k] for r in ok if isinstance(r.get(k), (int, float))]
        return len(v) > 1 and max(v) > min(v)

    keys = list(ok[0]) if ok else []
    if trims:
        surface = [k for k in roles.get("surface", []) if spread(k)]
        outs = ["alpha_deg", *surface[:1], *roles.get("throttle", [])[:1], "short_period_max_real_1_s",
                "dutch_roll_max_real_1_s"]
        main = "alpha_deg"
    elif flights:
        outs = ["max_altitude_deviation_ft", "max_mach_deviation", "min_dynamic_pressure_psf",
                "max_dynamic_pressure_psf", "fuel_used_lbf"]
        main = "max_altitude_deviation_ft"
    else:
        objective = [k for k in keys if k.startswith("objective_")]
        outs = [*objective, "fuel_used_lbf", "final_time_s", *[k for k in keys if k.startswith("peak_")]]
        main = objective[0] if objective else "final_time_s"
    outs = [k for k in outs if k in keys and spread(k)][:4]
    n = len(outs) + len(drawn)
    cols = 4
    fig, axes = plt.subplots(max(1, -(-n // cols)), cols, figsize=(14, 2.9 * max(1, -(-n // cols))), squeeze=False)
    axes = axes.ravel()
    from matplotlib.ticker import MaxNLocator
    for ax, k in zip(axes, outs):
        ax.hist([r[k] for r in ok if isinstance(r[k], (int, float)) and np.isfinite(r[k])], bins=30)
        ax.set_xlabel(k)
        ax.set_ylabel("samples")
    if flights:
        corridor = study.get("corridor_psf")
        for ax, k in zip(axes, outs):
            if corridor and k.endswith("dynamic_pressure_psf"):
                ax.axvline(corridor[0 if k.startswith("min") else 1], color="r", ls="--", lw=0.8)
    for ax, k in zip(axes[len(outs):], drawn):
        if flights:
            for sel, colour in ((True, "tab:blue"), (False, "tab:red")):
                pts = [r for r in ok if bool(r.get("succeeded")) is sel]
                ax.plot([r[k] for r in pts], [r.get(main) for r in pts], ".", ms=3, color=colour)
            ax.set_yscale("log")
        else:
            ax.plot([r[k] for r in ok], [r.get(main) for r in ok], ".", ms=3)
        ax.set_xlabel(k + (" [lbf]" if k == "drawn_weight" else ""))
        ax.set_ylabel(main)
    for ax in axes[:n]:                    # at most 5 ticks, no offset: every tick label readable
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.ticklabel_format(axis="x", useOffset=False, style="sci", scilimits=(-3, 5))
    for ax in axes[n:]:
        ax.set_visible(False)
    if flights:
        done = sum(r.get("succeeded", False) for r in ok)
        fig.suptitle(f"{title}: {done} of {len(rows)} flights completed inside the limits (red: failed)",
                     fontsize=10)
    else:
        fig.suptitle(f"{title}: {len(ok)} of {len(rows)} samples {good}", fontsize=10)
    fig.tight_layout()
    return fig
