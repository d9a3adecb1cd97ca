"""Shared by the benchmark scripts: write the figures and the figure atomically, print them."""
import json
import os
from pathlib import Path


def write_results(res, out_dir, name, plot):
    """``res`` to ``out_dir/name.json``, ``plot(res, path)`` to ``out_dir/name.png``; print the figures."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / f"{name}.json.tmp"
    tmp.write_text(json.dumps(res, indent=2) + "\n")
    os.replace(tmp, out / f"{name}.json")
    plot(res, out / f"{name}.png")
    for k, v in res.items():
        if isinstance(v, (int, float)):
            print(f"{k:<36} {v:10.4g}")


def plot_cost_vs_nodes(res, sizes, path, xlabel, title, linear_reference=False):
    """Total time and time per IPOPT iteration vs nodes, from ``res['n{size}_nodes' / '_total_s' /
    '_s_per_iteration']`` (log-log); ``linear_reference`` adds a line through the first point."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ghv_casadi.interface.plots import save
    nodes = np.array([res[f"n{n}_nodes"] for n in sizes])
    fig, ax = plt.subplots(figsize=(6, 3.4))
    ax.loglog(nodes, [res[f"n{n}_total_s"] for n in sizes], "o-", label="total [s]")
    ax.loglog(nodes, [1e3 * res[f"n{n}_s_per_iteration"] for n in sizes], "s-", label="per IPOPT iteration [ms]")
    if linear_reference:
        ax.loglog(nodes, res[f"n{sizes[0]}_total_s"] * nodes / nodes[0], "k:", lw=0.8, label="linear in nodes")
    ax.set_xlabel(xlabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)
