"""Start-up and solve times from the command line, for one or more installs of ghv_casadi, in one run.

Usage::

    python bench/bench_startup.py                                   # the ghv next to this Python
    python bench/bench_startup.py --ghv /old/.venv/bin/ghv --ghv .venv/bin/ghv --label before --label after

Each install's commands run alternately (so the machine's load affects all alike), ``--repeat``
times each after one warm-up (which fills the model cache); the figures are medians of the wall
time of the whole process:

* ``import``: ``python -c "import ghv_casadi"`` with that install's Python;
* ``trim``: ``ghv trim --mach 5 --alt 65000``;
* ``shuttle``: ``ghv optimize shuttle_reentry.toml --quiet --json`` (and the IPOPT solve time it reports);
* ``ascent``: ``ghv optimize ascent.toml --quiet --json`` (solve and two mesh-refinement rounds).

Writes ``startup.json`` and ``startup.png`` to ``--out``.
"""
import argparse
import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

CASES = {
    "import": None,
    "trim": ["trim", "--mach", "5", "--alt", "65000"],
    "shuttle": ["optimize", "shuttle_reentry.toml", "--quiet", "--json"],
    "ascent": ["optimize", "ascent.toml", "--quiet", "--json"],
}


def _run(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, r.stdout


def _commands(ghv):
    python = str(Path(ghv).with_name("python"))
    return {name: ([python, "-c", "import ghv_casadi"] if args is None else [ghv, *args])
            for name, args in CASES.items()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ghv", action="append", help="a ghv executable (repeat for several installs)")
    ap.add_argument("--label", action="append", help="a label for each --ghv")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    args = ap.parse_args()
    ghvs = args.ghv or [shutil.which("ghv") or str(Path(sys.executable).with_name("ghv"))]
    labels = args.label or [f"install{i}" for i in range(len(ghvs))]
    if len(labels) != len(ghvs):
        ap.error("give one --label per --ghv")
    cmds = {label: _commands(g) for label, g in zip(labels, ghvs)}
    for label in labels:                     # warm-up: fills each install's model cache
        for cmd in cmds[label].values():
            _run(cmd)
    walls = {label: {name: [] for name in CASES} for label in labels}
    solves = {label: {name: [] for name in ("shuttle", "ascent")} for label in labels}
    for _ in range(args.repeat):
        for name in CASES:
            for label in labels:
                wall, out = _run(cmds[label][name])
                walls[label][name].append(wall)
                if name in solves[label]:
                    solves[label][name].append(json.loads(out)["solve_wall_s"])
    res = {"repeat": args.repeat, "labels": labels, "ghv": dict(zip(labels, ghvs))}
    for label in labels:
        for name in CASES:
            res[f"{label}_{name}_wall_s"] = statistics.median(walls[label][name])
        for name in solves[label]:
            res[f"{label}_{name}_last_ipopt_solve_s"] = statistics.median(solves[label][name])
    write_results(res, args.out, "startup", lambda r, path: _plot(r, path, labels))


def _plot(res, path, labels):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ghv_casadi.interface.plots import save
    fig, ax = plt.subplots(figsize=(7, 3.4))
    names = list(CASES)
    width = 0.8 / len(labels)
    for k, label in enumerate(labels):
        ax.bar(np.arange(len(names)) + k * width, [res[f"{label}_{n}_wall_s"] for n in names], width, label=label)
    ax.set_xticks(np.arange(len(names)) + 0.4 - width / 2, names)
    ax.set_ylabel("wall time of the process [s]")
    ax.set_title(f"command-line start-up and solves (medians of {res['repeat']})", fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


if __name__ == "__main__":
    main()
