"""Trim sweeps over a Mach x altitude grid or along constant dynamic-pressure lines (the corridor).

Points are visited in a serpentine order and each trim is warm-started from its nearest trimmed
neighbour (continuation), so a sweep costs a few IPOPT iterations a point.  Results are rows of
named values with units in the column names; CSV and JSON writers and two plots (a feasibility map
with the 500-2260 psf corridor drawn, and trim quantities vs Mach along a line, as in seed 001
Figs. 4-8) go with them.
"""
import csv
import io
import time
from dataclasses import dataclass

import numpy as np
import scipy.optimize as so

from .errors import GHVInputError
from .export import _atomic_write, write_json
from .trim import CORRIDOR_PSF, TrimProblem, make_spec

COLUMNS = ["mach", "altitude_ft", "dynamic_pressure_psf", "status", "reason", "alpha_deg", "theta_deg",
           "throttle", "elevon_deg", "thrust_lbf", "drag_lbf", "CD", "fuel_flow_lbf_s", "iterations", "solve_wall_s"]


def dynamic_pressure_psf(model, mach, altitude_ft):
    """Dynamic pressure [lbf/ft^2] of the model's atmosphere at ``mach`` and ``altitude_ft``."""
    from .trim import _speed_of_sound
    a = _speed_of_sound(model, altitude_ft)
    if "q0" in model.states:
        x = model.state({"altitude": altitude_ft, "u": mach * a, "q0": 1.0, "weight": 250000.0})
        return model(x, model.control({"throttle": 0.5}))[1][model.outputs.index("dynamic_pressure")]
    x = model.state({"altitude": altitude_ft, "velocity": mach * a})
    return model(x, model.control())[1][model.outputs.index("dynamic_pressure")]


def corridor_altitude_ft(model, mach, qbar_psf):
    """The altitude [ft] where the model's atmosphere gives dynamic pressure ``qbar_psf`` at ``mach``."""
    lo, hi = 0.0, 280000.0
    f = lambda h: np.log(dynamic_pressure_psf(model, mach, h) / qbar_psf)  # noqa: E731
    if f(lo) < 0 or f(hi) > 0:
        raise GHVInputError(f"qbar: {qbar_psf:g} psf is not reached at Mach {mach:g} between 0 and 280,000 ft")
    return so.brentq(f, lo, hi, xtol=1e-3)


@dataclass
class SweepResult:
    """Rows of a sweep (``rows``: list of dicts with :data:`COLUMNS`) and the trim results."""

    rows: list
    results: list
    kind: str
    wall_s: float

    @property
    def trimmed(self):
        return sum(r["status"] == "trimmed" for r in self.rows)

    def to_csv(self, path=None):
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=COLUMNS)
        w.writeheader()
        for r in self.rows:
            w.writerow({k: r.get(k) for k in COLUMNS})
        text = buf.getvalue()
        if path is not None:
            _atomic_write(path, lambda fh: fh.write(text), mode="w")
        return text

    def to_json(self, path=None):
        doc = {"kind": self.kind, "points": len(self.rows), "trimmed": self.trimmed, "wall_s": self.wall_s,
               "columns": COLUMNS, "rows": self.rows}
        if path is not None:
            write_json(doc, path)
        return doc

    def plot_feasibility(self, path=None):
        """Mach x altitude map: trimmed points and, for the others, what prevents trim."""
        import matplotlib.pyplot as plt
        from . import plots
        colors = {"trimmed": "tab:green", "thrust": "tab:red", "elevon": "tab:orange", "alpha": "tab:purple",
                  "corridor": "tab:gray", "other": "k"}
        fig, ax = plt.subplots(figsize=(8, 5))
        for key, color in colors.items():
            pts = [r for r in self.rows if (r["status"] == "trimmed" if key == "trimmed" else
                                            r["status"] != "trimmed" and r["reason"].split(":")[0] == key)]
            if key == "other":
                pts = [r for r in self.rows if r["status"] != "trimmed" and r["reason"].split(":")[0] not in colors]
            if pts:
                ax.scatter([r["mach"] for r in pts], [r["altitude_ft"] / 1e3 for r in pts], s=14, c=color,
                           label=key if key == "trimmed" else f"no trim: {key}")
        model = self.results[0].model if self.results else None
        if model is not None:
            machs = np.linspace(min(r["mach"] for r in self.rows), max(r["mach"] for r in self.rows), 40)
            for q in CORRIDOR_PSF:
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
        ax.set_title(f"trim feasibility ({self.trimmed}/{len(self.rows)} trimmed); dashed: q̄ corridor")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        if path is not None:
            plots.save(fig, path)
        return fig

    def plot_trim_lines(self, path=None):
        """Trim alpha, theta, C_D and thrust required vs Mach for each line of the sweep (seed 001 Figs. 4-8)."""
        import matplotlib.pyplot as plt
        from . import plots
        fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
        key = "dynamic_pressure_psf" if self.kind == "corridor" else "altitude_ft"
        lines = sorted({round(r[key], 3) for r in self.rows})
        for v in lines:
            pts = sorted([r for r in self.rows if round(r[key], 3) == v and r["status"] == "trimmed"],
                         key=lambda r: r["mach"])
            if not pts:
                continue
            m = [r["mach"] for r in pts]
            label = f"q̄ = {v:g} psf" if key == "dynamic_pressure_psf" else f"{v / 1e3:g} kft"
            for ax, col, scale in zip(axes.flat, ("alpha_deg", "theta_deg", "CD", "thrust_lbf"), (1, 1, 1, 1e-3)):
                ax.plot(m, [r[col] * scale for r in pts], ".-", label=label)
        for ax, title in zip(axes.flat, ("trim α [deg]", "pitch angle θ [deg]", "C_D", "thrust required [1000 lbf]")):
            ax.set_title(title, fontsize=10)
            ax.grid(alpha=0.3)
        for ax in axes[1]:
            ax.set_xlabel("Mach")
        axes[0, 0].legend(fontsize=8)
        fig.tight_layout()
        if path is not None:
            plots.save(fig, path)
        return fig


def _row(result, mach, alt, qbar):
    d = result.to_dict()
    row = {"mach": mach, "altitude_ft": alt, "dynamic_pressure_psf": qbar, "status": d["status"],
           "reason": "" if result.success else (result.reasons[0] if result.reasons else "failed"),
           "alpha_deg": d["alpha_deg"], "theta_deg": d["theta_deg"], "throttle": d.get("throttle", d.get("throttle_command")),
           "elevon_deg": d.get("right_elevon_deg", d.get("elevator_deg")), "thrust_lbf": d["thrust_lbf"],
           "drag_lbf": d["drag_lbf"], "CD": result._get("CD"), "fuel_flow_lbf_s": d["fuel_flow_lbf_s"],
           "iterations": result.iterations, "solve_wall_s": result.solve_wall_s}
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in row.items()}


def sweep(model, machs, altitudes_ft=None, qbars_psf=None, mode="level", progress=None, max_iter=40,
          **spec_options):
    """Trim over ``machs`` x ``altitudes_ft`` (a grid) or ``machs`` x ``qbars_psf`` (constant-q lines).

    Parameters
    ----------
    max_iter : int
        IPOPT iteration limit a point (a trim takes 2-5 from a neighbour; points without a trim
        would otherwise spend the default 150 proving it).
    progress : callable, optional
        ``progress(done, total)`` after each point.
    spec_options
        Passed to :func:`~ghv_casadi.trim.make_spec` (weight_lbf, gamma_rad, objective...).
    """
    if (altitudes_ft is None) == (qbars_psf is None):
        raise GHVInputError("sweep: give either altitudes or dynamic pressures")
    machs = [float(m) for m in machs]
    lines = [float(v) for v in (altitudes_ft if altitudes_ft is not None else qbars_psf)]
    kind = "grid" if altitudes_ft is not None else "corridor"
    points = []
    for j, line in enumerate(lines):
        order = machs if j % 2 == 0 else machs[::-1]   # serpentine: each point next to the last one
        for m in order:
            points.append((m, line))
    problem, rows, results = None, [], []
    last_ok = None
    t0 = time.perf_counter()
    for k, (m, line) in enumerate(points):
        alt = line if kind == "grid" else corridor_altitude_ft(model, m, line)
        spec = make_spec(model, mode, m, alt, **spec_options)
        if problem is None:
            problem = TrimProblem(model, spec, ipopt_options={"max_iter": max_iter})
        res = problem.solve(spec, warm=last_ok, raise_on_failure=False)
        if not res.success and last_ok is not None:   # continuation failed: try the cold guess
            cold = problem.solve(spec, raise_on_failure=False)
            res = cold if cold.success else res
        if res.success:
            last_ok = res
        rows.append(_row(res, m, alt, line if kind == "corridor" else dynamic_pressure_psf(model, m, alt)))
        results.append(res)
        if progress is not None:
            progress(k + 1, len(points))
    return SweepResult(rows, results, kind, time.perf_counter() - t0)
