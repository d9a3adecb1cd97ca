"""Write the README figures to docs/ (``python tools/make_figures.py``)."""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ghv_casadi import plots  # noqa: E402

docs = Path(__file__).resolve().parent.parent / "docs"
docs.mkdir(exist_ok=True)
plots.save(plots.aero_maps(), docs / "aero_maps.png")
plots.save(plots.propulsion_curves(), docs / "propulsion.png")
plots.save(plots.mass_properties(), docs / "mass_properties.png")
import numpy as np  # noqa: E402

from ghv_casadi.sweep import sweep  # noqa: E402
from ghv_casadi.vehicles.ghv import build  # noqa: E402

model = build("flat")
lines = sweep(model, np.arange(2.0, 24.01, 0.5), qbars_psf=[500.0, 1000.0, 1500.0, 2000.0, 2260.0])
plots.save(lines.plot_trim_lines(), docs / "trim_corridor.png")
grid = sweep(model, np.arange(1.0, 24.01, 1.0), altitudes_ft=np.arange(20000.0, 170001.0, 10000.0))
plots.save(grid.plot_feasibility(), docs / "trim_feasibility.png")
ok = [r for r in lines.results if r.success and abs(r.output("dynamic_pressure") - 1500.0) < 1]
plots.save(plots.eigenvalues_vs_mach(ok), docs / "eigenvalues_vs_mach.png")

# trajectory optimisation: the ascent over the corridor / mass-flow lines, the trimmed reentry, and the
# specific-excess-power map that keeps the subsonic start out of the ascent
from ghv_casadi.data import ocp_dir  # noqa: E402
from ghv_casadi.optimal_control import problem_file  # noqa: E402
from ghv_casadi.optimal_control.driver import run  # noqa: E402
from ghv_casadi.performance import excess_power_map  # noqa: E402

asc = run(problem_file.load(ocp_dir() / "ascent.toml")).solution
plots.save(plots.ascent_envelope([asc]), docs / "ascent_envelope.png")
plots.save(asc.plot(corridor_psf=[500, 2260]), docs / "ascent.png")
ree = run(problem_file.load(ocp_dir() / "reentry.toml")).solution
plots.save(ree.plot(corridor_psf=[2260]), docs / "reentry.png")
machs, alts = np.linspace(0.7, 3.0, 24), np.arange(0.0, 70001.0, 5000.0)
ps = excess_power_map(build("point_mass"), machs, alts, 290000.0)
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
