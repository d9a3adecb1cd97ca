"""How fast the command line stops: the latency from a signal to the exit of every long command,
and the time to refuse bad input (exit 2), measured on the installed ``ghv``.

Signals: each long command (``simulate`` with a cold model cache, ``montecarlo``, ``fit``,
``sweep``, ``optimize``) is started ``--repeats`` times a signal (SIGINT and SIGTERM), the signal
sent at a different moment each time (0.8, 1.6, 2.6 s, ...: building the model, trimming,
integrating, fitting, iterating); the figure is the time from the signal to the process' exit
(median and worst) and whether every run exited 130/143 without a traceback.  Bad input: a dozen
malformed command lines across the commands, each timed from start to exit 2 (the interpreter's
start-up included).

Usage: ``python bench/bench_hardening.py [--out bench/results] [--repeats 3]``; writes
``hardening.json`` and ``hardening.png``.
"""
import argparse
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

LONG = {
    "simulate": ["simulate", "reentry_pitch_hold_ndi.toml", "-o", "out.csv"],
    "montecarlo": ["montecarlo", "montecarlo_m6_trim.toml", "--workers", "1", "-o", "out.parquet"],
    "fit": ["fit", "aero_tables_nasa_breakpoints.json", "-o", "out.json"],
    "sweep": ["sweep", "--mach", "2:24:0.5", "--alt", "40000:140000:10000", "-o", "out.csv"],
    "optimize": ["optimize", "reentry.toml", "-o", "out.csv"],
}
BAD = [
    ["trim", "--mach", "50", "--alt", "65000"],
    ["sweep", "--mach", "4,5", "--qbar", "1500", "--scheduler", "http://x:1"],
    ["sweep", "--mach", "4,5", "--qbar", "1500", "--workers", "100000"],
    ["montecarlo", "montecarlo_m6_trim.toml", "--samples", "1000000"],
    ["montecarlo", "mc50.toml"],
    ["fit", "bad.csv", "-o", "f.json"],
    ["optimize", "deep.toml"],
    ["simulate", "deep.toml"],
    ["trim", "--mach", "5", "--alt", "65000", "--vehicle", "plug.py:boom"],
    ["optimize", "nosuch.toml"],
    ["sweep", "--mach", "4,5", "--qbar", "1500", "--resume", "-o", "x.csv"],
    ["linearize", "--mach", "5", "--alt", "65000", "--states", "speed"],
]


def _ghv():
    exe = Path(sys.executable).with_name("ghv")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]


def _signal_run(args, sig, after_s, cwd, env):
    p = subprocess.Popen(_ghv() + args, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         env=env)
    time.sleep(after_s)
    if p.poll() is not None:
        return None
    p.send_signal(sig)
    t0 = time.perf_counter()
    _, err = p.communicate(timeout=60)
    return time.perf_counter() - t0, p.returncode, "Traceback" in err


def _files(d):
    import re
    mc = (Path(__file__).resolve().parent.parent / "scenarios" / "montecarlo_m6_trim.toml").read_text()
    (d / "mc50.toml").write_text(re.sub(r"(?m)^mach = .*$", "mach = 50", mc))
    (d / "bad.csv").write_text("# angles: deg\nregime,coefficient,part,mach,alpha_deg,deflection_deg,value,source\n"
                               "hypersonic,CL,basic,0.5,2,,0.02,wt\n")
    (d / "deep.toml").write_text("x = " + "[" * 3000 + "]" * 3000 + "\n")
    (d / "plug.py").write_text("def boom():\n    raise ValueError('broken')\n")


def _plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ghv_casadi.interface.plots import save
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.4))
    names = list(LONG)
    for k, (sig, colour) in enumerate((("SIGINT", "tab:blue"), ("SIGTERM", "tab:orange"))):
        med = [res.get(f"{n}_{sig}_median_s", float("nan")) for n in names]
        worst = [res.get(f"{n}_{sig}_max_s", float("nan")) for n in names]
        x = [i + 0.38 * k for i in range(len(names))]
        a.bar(x, med, width=0.36, color=colour, label=f"{sig} median")
        a.plot(x, worst, "k_", ms=14, label="worst" if k == 0 else None)
    a.axhline(1.0, color="r", ls="--", lw=0.8, label="promise: 1 s")
    a.set_xticks([i + 0.19 for i in range(len(names))], names, fontsize=8, rotation=15)
    a.set_ylabel("signal to exit [s]")
    a.set_title("stopping on a signal", fontsize=10)
    a.legend(fontsize=7)
    a.grid(alpha=0.3, axis="y")
    bad = sorted(res["bad_input_s"].items(), key=lambda kv: kv[1])
    b.barh([k for k, _ in bad], [v for _, v in bad], color="tab:green")
    b.set_xlabel("start to exit 2 [s]")
    b.set_title("refusing bad input (start-up included)", fontsize=10)
    b.tick_params(axis="y", labelsize=6)
    b.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    save(fig, path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results"))
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    res = {"repeats": args.repeats, "all_clean": True}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name, argv in LONG.items():
            for sig in (signal.SIGINT, signal.SIGTERM):
                waits = []
                for k in range(args.repeats):
                    run = tmp / f"{name}_{sig.name}_{k}"
                    run.mkdir()
                    env = dict(os.environ)
                    if name == "simulate":
                        env["GHV_CASADI_CACHE"] = str(run / ".cache")      # cold: the model is built
                    got = _signal_run(argv, sig, 0.8 * (k + 1), run, env)
                    if got is None:
                        continue
                    wait, code, traceback = got
                    waits.append(wait)
                    clean = code == (130 if sig == signal.SIGINT else 143) and not traceback
                    res["all_clean"] = res["all_clean"] and clean
                    shutil.rmtree(run, ignore_errors=True)
                if waits:
                    res[f"{name}_{sig.name}_median_s"] = statistics.median(waits)
                    res[f"{name}_{sig.name}_max_s"] = max(waits)
        _files(tmp)
        bad = {}
        for argv in BAD:
            t0 = time.perf_counter()
            r = subprocess.run(_ghv() + argv, cwd=tmp, capture_output=True, text=True)
            bad[" ".join(argv)[:60]] = time.perf_counter() - t0
            res["all_clean"] = res["all_clean"] and r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
        res["bad_input_s"] = bad
        res["bad_input_max_s"] = max(bad.values())
        res["bad_input_median_s"] = statistics.median(bad.values())
    write_results(res, args.out, "hardening", _plot)


if __name__ == "__main__":
    main()
