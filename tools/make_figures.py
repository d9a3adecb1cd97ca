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
print("wrote", *sorted(p.name for p in docs.glob("*.png")))
