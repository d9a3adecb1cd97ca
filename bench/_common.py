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
