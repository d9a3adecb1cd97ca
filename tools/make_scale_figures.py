"""Write the figures of docs/scale.md (``python tools/make_scale_figures.py``) and print the numbers
the page quotes.

- ``mode_spread.png``: the eigenvalue spread of a Mach 2-12 x 50,000-110,000 ft grid (serially: the
  figure does not depend on the worker count);
- ``montecarlo_m6_trim.png``: the 200 samples of ``scenarios/montecarlo_m6_trim.toml``;
- ``montecarlo_reentry.png``: the 200 samples of ``scenarios/montecarlo_reentry.toml`` from the
  benchmark's table (``bench/bench_montecarlo.py`` writes ``bench/results/montecarlo_reentry.parquet``).
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from ghv_casadi.interface import montecarlo_file, plots  # noqa: E402
from ghv_casadi.scale.montecarlo import run_montecarlo  # noqa: E402
from ghv_casadi.scale.results import read_parquet  # noqa: E402
from ghv_casadi.scale.sweep import distributed_sweep  # noqa: E402

root = Path(__file__).resolve().parent.parent
docs = root / "docs"

_, rows, stats = distributed_sweep("ghv", {}, np.arange(2.0, 12.001, 0.25), np.arange(50000.0, 110001.0, 5000.0),
                                   workers=1, linearize=True, progress=False)
lins = [lin for lin in stats["linear_models"] if lin is not None]
print(f"mode spread: {len(lins)} of {len(rows)} points trimmed")
plots.save(plots.mode_spread(lins), docs / "mode_spread.png")

mc = montecarlo_file.load("montecarlo_m6_trim.toml")
trims, st = run_montecarlo(mc, workers=1, progress=False)
a = np.array([r["alpha_deg"] for r in trims if r["status"] == "trimmed"])
print(f"m6 trim: {st['succeeded']} of {st['samples']} trimmed, alpha {a.mean():.3f} +- {a.std(ddof=1):.3f} deg")
plots.save(plots.montecarlo(trims, mc.name, mc.metadata()), docs / "montecarlo_m6_trim.png")

table = root / "bench/results/montecarlo_reentry.parquet"
if table.exists():
    glides, _, meta = read_parquet(table)
    ok = [r for r in glides if r["status"] == "converged"]
    dr = np.array([r["objective_longitude_deg"] for r in ok])
    print(f"reentry: {len(ok)} of {len(glides)} converged, downrange {dr.mean():.3f} +- {dr.std(ddof=1):.3f} deg, "
          f"5-95 % [{np.percentile(dr, 5):.3f}, {np.percentile(dr, 95):.3f}]")
    for name in sorted(k for k in glides[0] if k.startswith("drawn_")):
        x = np.array([r[name] for r in ok])
        print(f"  correlation of the downrange with {name}: {np.corrcoef(x, dr)[0, 1]:+.2f}")
    plots.save(plots.montecarlo(glides, meta["montecarlo"], meta), docs / "montecarlo_reentry.png")
else:
    print(f"no {table}: run bench/bench_montecarlo.py first for montecarlo_reentry.png")
