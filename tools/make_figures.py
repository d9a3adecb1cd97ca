"""Write the figures of the docs to docs/ (``python tools/make_figures.py``)."""
import matplotlib
import numpy as np

matplotlib.use("Agg")
from pathlib import Path  # noqa: E402

import ghv_casadi as ghv  # noqa: E402

plots = ghv.plots
docs = Path(__file__).resolve().parent.parent / "docs"
docs.mkdir(exist_ok=True)
model = ghv.ghv_model("flat")
plots.save(plots.aero_maps(model.vehicle.aero), docs / "aero_maps.png")
plots.save(plots.propulsion_curves(model.vehicle.engine), docs / "propulsion.png")
tm = ghv.vehicle("ghv", propulsion={"model": "tm102610"}).vehicle.engine
for eng in (model.vehicle.engine, tm):
    plots.save(plots.propulsion_curves(eng, qbar_psf=(500, 1000, 2260)), docs / f"propulsion_{eng.name}_corridor.png")
plots.save(plots.mass_properties(model.vehicle.mass), docs / "mass_properties.png")

lines = ghv.sweep(model, np.arange(2.0, 24.01, 0.5), qbars_psf=[500.0, 1000.0, 1500.0, 2000.0, 2260.0])
plots.save(plots.sweep_trim_lines(lines), docs / "trim_corridor.png")
grid = ghv.sweep(model, np.arange(1.0, 24.01, 1.0), altitudes_ft=np.arange(20000.0, 170001.0, 10000.0))
plots.save(plots.sweep_feasibility(grid), docs / "trim_feasibility.png")
ok = [r for r in lines.results if r.success and abs(r.output("dynamic_pressure") - 1500.0) < 1]
plots.save(plots.eigenvalues_vs_mach(ok), docs / "eigenvalues_vs_mach.png")

# trajectory optimisation: the ascent over the corridor / mass-flow lines, the trimmed reentry, and the
# specific-excess-power map that keeps the subsonic start out of the ascent
asc = ghv.run(ghv.load_problem("ascent.toml")).solution
asc_tm = ghv.run(ghv.load_problem("ascent.toml", options={"propulsion": {"model": "tm102610"}})).solution
plots.save(plots.ascent_envelope([asc, asc_tm], labels=["keshmiri", "tm102610"]), docs / "ascent_envelope.png")
full = ghv.run(ghv.load_problem("ascent_full.toml")).solution
glide = ghv.run(ghv.load_problem("reentry_full.toml")).solution
plots.save(plots.ascent_envelope([full, glide], labels=["ascent", "glide"], highlight_controls=("canard",)),
           docs / "mission_envelope.png")
plots.save(plots.solution(full), docs / "ascent_full.png")
plots.save(plots.solution(glide), docs / "reentry_full.png")
plots.save(plots.solution(asc), docs / "ascent.png")
ree = ghv.run(ghv.load_problem("reentry.toml")).solution
plots.save(plots.solution(ree), docs / "reentry.png")
shuttle = ghv.run(ghv.load_problem("shuttle_reentry.toml")).solution
plots.save(plots.solution(shuttle), docs / "shuttle_reentry.png")
machs, alts = np.linspace(0.7, 3.0, 24), np.arange(0.0, 70001.0, 5000.0)
ps = ghv.excess_power_map(ghv.vehicle("ghv_point_mass"), machs, alts, 290000.0)
fig, ax = plots._plt().subplots(figsize=(7, 4))
c = ax.contourf(machs, alts / 1e3, ps, levels=np.arange(-1000, 501, 100), cmap="RdBu", extend="both")
ax.contour(machs, alts / 1e3, ps, levels=[0], colors="k")
fig.colorbar(c, label="P_s [ft/s]")
ax.set_xlabel("Mach")
ax.set_ylabel("altitude [1000 ft]")
ax.set_title("GHV specific excess power, level flight, full throttle, 290,000 lb (black: P_s = 0)", fontsize=9)
fig.tight_layout()
plots.save(fig, docs / "excess_power.png")
print("wrote", *sorted(p.name for p in docs.glob("*.png")))
