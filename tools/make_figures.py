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
print("wrote", *sorted(p.name for p in docs.glob("*.png")))
