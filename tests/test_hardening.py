"""Every failure is a clear exit: a fuzz table of bad command lines and bad problem files (each must
exit 2 with one line on stderr naming the parameter or the file and key, no traceback, no file
left behind, within seconds), property tests of the number parsers and the problem-file reader,
Ctrl-C and SIGTERM, and the rules the solution figures follow."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import hypothesis
import hypothesis.strategies
import numpy as np
import pytest

from ghv_casadi.core.data import ocp_dir
from ghv_casadi.errors import GHVInputError
from ghv_casadi.interface import problem_file
from ghv_casadi.interface.cli import _range, main
from ghv_casadi.units import parse_length_ft

BASE = (ocp_dir() / "shuttle_reentry.toml").read_text()
TRIM = ["trim", "--mach", "5", "--alt", "65000"]


def _setup(tmp):
    """The files and folders the cases refer to."""
    (tmp / "dir.json").mkdir()
    (tmp / "d.csv").mkdir()
    (tmp / "d.png").mkdir()
    (tmp / "afile").write_text("x")
    (tmp / "probdir").mkdir()
    (tmp / "binary.toml").write_bytes(b"\x00\x01\x02\xff" * 10)
    (tmp / "utf16.toml").write_bytes(BASE.encode("utf-16"))
    (tmp / "latin1.toml").write_bytes(BASE.replace("Shuttle", "Shuttle é").encode("latin-1"))
    (tmp / "ok.toml").write_text(BASE)
    _setup_newer(tmp)


MC_TRIM = (Path(__file__).resolve().parent.parent / "scenarios" / "montecarlo_m6_trim.toml").read_text()
MC_FLY = (Path(__file__).resolve().parent.parent / "scenarios" / "montecarlo_flown_ascent.toml").read_text()
#: a flight study's files, each one edit of the shipped one: (file, pattern, replacement, error)
MC_FLY_CASES = [
    ("mcfly_guidance.toml", r'guidance = "tvlqr"', 'guidance = "pid"', "flight.guidance': 'pid' is not one of"),
    ("mcfly_schedule.toml", r'schedule = "energy"', 'schedule = "warp"', "flight.schedule': 'warp' is not one of"),
    ("mcfly_altitude.toml", r'altitude = "density"', 'altitude = "pressure"', "flight.altitude': 'pressure' is not"),
    ("mcfly_none.toml", r'guidance = "tvlqr"', 'guidance = "none"', "'none' flies the plan's time table"),
    ("mcfly_step.toml", r'step = \{ value = 0.01, unit = "s" \}', 'step = { value = 1, unit = "s" }',
     "flight.step': 1 s is outside"),
    ("mcfly_stepunit.toml", r'step = \{ value = 0.01, unit = "s" \}', 'step = { value = 0.01, unit = "ft" }',
     "flight.step"),
    ("mcfly_name.toml", r"wind_down = ", "wind_up = ", "dispersions.wind_up': not one of"),
    ("mcfly_unit.toml", r'sigma = \{ value = 200, unit = "ft" \}', 'sigma = { value = 200, unit = "deg" }',
     "dispersions.initial_altitude.sigma"),
    ("mcfly_iter.toml", r"seed = 20261223", "seed = 20261223\nmax_iter = 10", "montecarlo.max_iter': not for a flight"),
    ("mcfly_key.toml", r"\[flight\]", "[flight]\nwind = 3", "flight.wind"),
]
MC_SAME = (Path(__file__).resolve().parent.parent / "scenarios" / "montecarlo_ascent_replanned.toml").read_text()
#: a study drawn as another (same_draws_as), each one edit of the shipped one: (file, pattern, replacement, error)
MC_SAME_CASES = [
    ("mcsame_seed.toml", r"samples = 200", "samples = 200\nseed = 3",
     "montecarlo.seed': not with montecarlo.same_draws_as"),
    ("mcsame_disp.toml", r"max_iter = 150",
     'max_iter = 150\n[dispersions]\nCL_scale = { distribution = "normal", sigma = 0.1 }',
     "dispersions': not with montecarlo.same_draws_as"),
    ("mcsame_type.toml", r'same_draws_as = "montecarlo_flown_ascent.toml"', "same_draws_as = 3",
     "same_draws_as': a Monte Carlo file's path"),
    ("mcsame_missing.toml", r'same_draws_as = "montecarlo_flown_ascent.toml"', 'same_draws_as = "nosuch_mc.toml"',
     "same_draws_as'"),
    ("mcsame_chain.toml", r'same_draws_as = "montecarlo_flown_ascent.toml"',
     'same_draws_as = "montecarlo_ascent_flyable.toml"', "draws as another study itself"),
]
FLY = (Path(__file__).resolve().parent.parent / "scenarios" / "fly_ascent_guided.toml").read_text()
#: flight files (ghv fly's), each one edit of the shipped one: (file, pattern, replacement, error)
FLY_CASES = [
    ("fly_guidance.toml", r'guidance = "tvlqr"', 'guidance = "pid"', "flight.guidance': 'pid' is not one of"),
    ("fly_schedule.toml", r'schedule = "time"', 'schedule = "warp"', "flight.schedule': 'warp' is not one of"),
    ("fly_none.toml", r'guidance = "tvlqr"\nschedule = "time"', 'guidance = "none"\nschedule = "energy"',
     "flight.guidance': 'none' flies the plan's time table"),
    ("fly_step.toml", r'step = \{ value = 0.01, unit = "s" \}', 'step = { value = 0.5, unit = "s" }',
     "flight.step': 0.5 s is outside 0.0001..0.05 s"),
    ("fly_stepunit.toml", r'step = \{ value = 0.01, unit = "s" \}', 'step = { value = 0.01, unit = "ft" }',
     "flight.step"),
    ("fly_problem.toml", r'problem = "ascent_guided.toml"', 'problem = "nosuch.toml"', "fly.problem"),
    ("fly_problemtype.toml", r'problem = "ascent_guided.toml"', "problem = 3", "fly.problem': a problem file"),
    ("fly_noname.toml", r'name = "fly_ascent_guided"', "", "fly.name': missing"),
    ("fly_key.toml", r"\[fly\]", "[fly]\nspeed = 3", "fly.speed"),
    ("fly_section.toml", r"\[flight\]", "[dispersions]\nx = 1\n[flight]", "dispersions"),
    ("fly_models.toml", r'problem = "ascent_guided.toml"', 'problem = "takeoff.toml"',
     "its phases fly different models"),
]
HEADER = "# angles: deg\nregime,coefficient,part,mach,alpha_deg,deflection_deg,value,source\n"


def _setup_newer(tmp):
    """The files of the cases of the commands added after the first fuzz table (fit, montecarlo,
    simulate, plugins, scale-out)."""
    import re
    (tmp / "mc50.toml").write_text(re.sub(r"(?m)^mach = .*$", "mach = 50", MC_TRIM))
    (tmp / "mcalt.toml").write_text(re.sub(r"(?m)^altitude = .*$", 'altitude = { value = -9000, unit = "ft" }',
                                           MC_TRIM))
    (tmp / "mcmode.toml").write_text(re.sub(r"(?m)^mode = .*$", 'mode = "loop"', MC_TRIM))
    (tmp / "mcbig.toml").write_text(re.sub(r"(?m)^samples = .*$", "samples = 500000", MC_TRIM))
    (tmp / "mctrimfly.toml").write_text(MC_TRIM + '\n[flight]\nguidance = "tvlqr"\n')
    for name, pattern, repl, _ in FLY_CASES:
        text = re.sub(pattern, repl, FLY, count=1)
        assert text != FLY, name
        (tmp / name).write_text(text)
    for name, pattern, repl, _ in MC_FLY_CASES:
        text = re.sub(pattern, repl, MC_FLY, count=1)
        assert text != MC_FLY, name
        (tmp / name).write_text(text)
    for name, pattern, repl, _ in MC_SAME_CASES:
        text = re.sub(pattern, repl, MC_SAME, count=1)
        assert text != MC_SAME, name
        (tmp / name).write_text(text)
    rows = {"extra.csv": ("regime,coefficient,part,mach,alpha_deg,deflection_deg,value,source,extra\n"
                          "hypersonic,CL,basic,6,2,,0.02,wt,1\n"),
            "negmach.csv": HEADER + "hypersonic,CL,basic,-6,2,,0.02,wt\n",
            "wrongregime.csv": HEADER + "hypersonic,CL,basic,0.5,2,,0.02,wt\n",
            "alpha90.csv": HEADER + "hypersonic,CL,basic,6,90,,0.02,wt\n",
            "basicdefl.csv": HEADER + "hypersonic,CL,basic,6,2,5,0.02,wt\n",
            "cells.csv": HEADER + "hypersonic,CL,basic,6,2,,0.02,wt,zz\n",
            "good.csv": HEADER + "hypersonic,CL,basic,6,2,,0.02,wt\n"}
    for name, text in rows.items():
        (tmp / name).write_text(("# angles: deg\n" if name == "extra.csv" else "") + text)
    bp = json.loads((Path(__file__).resolve().parent.parent / "models" / "ghv" /
                     "aero_tables_nasa_breakpoints.json").read_text())
    bp["tables"]["CL"]["basic"][0] = bp["tables"]["CL"]["basic"][0][:-1]
    (tmp / "ragged.json").write_text(json.dumps(bp))
    (tmp / "deep.json").write_text("[" * 3000 + "]" * 3000)
    (tmp / "notcoef.json").write_text('{"regimes": 5}')
    (tmp / "deep.toml").write_text("x = " + "[" * 3000 + "]" * 3000 + "\n")
    (tmp / "deeptables.toml").write_text("[" + ".".join(f"t{i}" for i in range(200)) + "]\nx = 1\n")
    (tmp / "plug.py").write_text("def boom():\n    raise ValueError('the plugin broke\\nsecond line')\n\n"
                                 "def notmodel():\n    return 42\n\n"
                                 "def deep():\n    return deep()\n")


NEWER_CASES = [
    # ghv fly: the plan's file, the guidance, the step, the output, before any solve
    (["fly", "takeoff.toml"], "its phases fly different models"),
    (["fly", "shuttle_reentry.toml"], "shuttle: no 6-DOF model to fly its plans"),
    (["fly", "ascent_guided.toml", "--guidance", "pid"], "--guidance: 'pid' is not one of tvlqr, none"),
    (["fly", "ascent_guided.toml", "--step", "1"], "--step: 1 s is outside 0.0001..0.05 s"),
    (["fly", "ascent_guided.toml", "--schedule", "mach"], "--schedule: 'mach' is not one of time, energy"),
    (["fly", "ascent_guided.toml", "--altitude", "baro"], "--altitude: 'baro' is not one of geometric, density"),
    (["fly", "ascent_guided.toml", "--guidance", "none", "--schedule", "energy"],
     "--guidance: 'none' flies the plan's time table"),
    (["fly", "ascent_guided.toml", "--step", "nan"], "--step: nan s is outside"),
    (["fly", "ascent_guided.toml", "--step", "inf"], "--step: inf s is outside"),
    # flight files: their keys, and the flags over them
    *[(["fly", name], why) for name, _, _, why in FLY_CASES],
    (["fly", "fly_reentry_full.toml", "--guidance", "none"], "--guidance: 'none' flies the plan's time table"),
    (["fly", "fly_ascent_guided.toml", "--step", "0"], "--step: 0 s is outside"),
    (["fly", "ascent_guided.toml", "-o", "x.txt"], "must end in .csv or .json"),
    (["fly", "nosuch.toml"], "file not found"),
    # scale-out: addresses and sizes, before any work
    *[(["sweep", "--mach", "4,5", "--qbar", "1500", "--scheduler", addr], why)
      for addr, why in (("garbage", "a HOST:PORT is required"), ("tcp://host:port", "the port 'port'"),
                        ("http://host:8786", "protocol 'http'"), ("inproc://x", "protocol 'inproc'"),
                        ("::::", "a HOST:PORT is required"), ("tcp://:8786", "a HOST:PORT is required"),
                        ("tcp://h:99999", "not an integer in 1..65535"), ("tcp://bad host:1", "not a host name"))],
    (["sweep", "--mach", "4,5", "--qbar", "1500", "--workers", "100000"], "more than the limit of"),
    (["sweep", "--mach", "4,5", "--qbar", "1500", "--workers", "0"], "a positive integer is required"),
    (["montecarlo", "montecarlo_m6_trim.toml", "--workers", "100000"], "more than the limit of"),
    (["montecarlo", "montecarlo_m6_trim.toml", "--scheduler", "http://x:1"], "protocol 'http'"),
    (["montecarlo", "montecarlo_m6_trim.toml", "--samples", "1000000"], "more than the limit of 100,000"),
    (["montecarlo", "montecarlo_m6_trim.toml", "--samples", "0"], "--samples: must be >= 1"),
    (["montecarlo", "mcbig.toml"], "montecarlo.samples: 500,000 samples"),
    # a flight study's [flight] table and dispersions, before any solve
    *[(["montecarlo", name], why) for name, _, _, why in MC_FLY_CASES],
    *[(["montecarlo", name], why) for name, _, _, why in MC_SAME_CASES],
    (["montecarlo", "mctrimfly.toml"], "flight': only with montecarlo.problem"),
    # a Monte Carlo outside the data is bad input, found before any work
    (["montecarlo", "mc50.toml"], "condition.mach': 50 is outside the vehicle's valid range"),
    (["montecarlo", "mcalt.toml"], "condition.altitude': -9000 ft is outside"),
    (["montecarlo", "mcmode.toml"], "condition.mode"),
    (["montecarlo", "montecarlo_m6_trim.toml", "--resume"], "--resume: needs -o FILE.parquet"),
    # tables
    (["fit", "extra.csv", "-o", "f.json"], "unknown or repeated column(s) extra"),
    (["fit", "negmach.csv", "-o", "f.json"], "-6 is outside the hypersonic range"),
    (["fit", "wrongregime.csv", "-o", "f.json"], "0.5 is outside the hypersonic range"),
    (["fit", "alpha90.csv", "-o", "f.json"], "90 deg is outside [-45, 45] deg"),
    (["fit", "basicdefl.csv", "-o", "f.json"], "the part 'basic' has no deflection"),
    (["fit", "cells.csv", "-o", "f.json"], "beyond the 8 columns"),
    (["fit", "ragged.json", "-o", "f.json"], "not a rectangular array"),
    (["fit", "deep.json", "-o", "f.json"], "nested more than 64 levels"),
    (["fit", "good.csv", "-o", "f.json", "--template", "notcoef.json"], "not a coefficient file"),
    (["fit", "good.csv", "-o", "f.json", "--template", "deep.json"], "nested more than 64 levels"),
    (["fit", "good.csv", "-o", "good.csv"], "must end in .json"),
    (["fit", "good.csv", "-o", "notcoef.json", "--template", "notcoef.json"], "is an input of the fit"),
    (["fit", "ragged.json", "-o", "ragged.json"], "is an input of the fit"),
    # files nested deeper than any real one
    (["optimize", "deep.toml"], "nested more than 64 levels"),
    (["optimize", "deeptables.toml"], "nested more than 64 levels"),
    (["simulate", "deep.toml"], "nested more than 64 levels"),
    (["montecarlo", "deep.toml"], "nested more than 64 levels"),
    ([*TRIM, "--aero", "deep.json"], "nested more than 64 levels"),
    # vehicle plugins that fail
    ([*TRIM, "--vehicle", "plug.py:boom"], "plug.py:boom raised ValueError: the plugin broke"),
    ([*TRIM, "--vehicle", "plug.py:notmodel"], "returned int, not a ghv_casadi Model"),
    ([*TRIM, "--vehicle", "plug.py:deep"], "raised RecursionError"),
    (["signals", "--vehicle", "plug.py:boom"], "raised ValueError"),
    # every output path and file of the newer commands
    (["simulate", "reentry_open_loop.toml", "-o", "d.csv"], "'d.csv' is a folder"),
    (["simulate", "reentry_open_loop.toml", "-o", "afile/x.csv"], "'afile' is a file, not a folder"),
    (["simulate", "reentry_open_loop.toml", "--plot", "x.gif"], "must end in .png or .pdf or .svg"),
    (["simulate", "binary.toml"], "not UTF-8 text"),
    (["montecarlo", "montecarlo_m6_trim.toml", "-o", "x.txt"], "must end in .csv or .json or .parquet"),
    (["montecarlo", "montecarlo_m6_trim.toml", "--plot", "d.png"], "'d.png' is a folder"),
    (["montecarlo", "montecarlo_m6_trim.toml", "--workers", "-3"], "a positive integer is required"),
    (["montecarlo", "nosuch.toml"], "file not found"),
    (["montecarlo", "binary.toml"], "not UTF-8 text"),
    (["fit", "good.csv", "-o", "afile/f.json"], "'afile' is a file, not a folder"),
    (["fit", "good.csv", "-o", "f.json", "--plot", "afile"], "is not an existing folder"),
    (["fit", "good.csv", "-o", "f.json", "--max-order", "9"], "--max-order: must be in 1..7"),
    (["fit", "good.csv", "-o", "f.json", "--priority", "nosuch"], "has no rank"),
    (["fit", "nosuch.csv", "-o", "f.json"], "file not found"),
    (["fit", "binary.toml", "-o", "f.json"], "must be a .csv (long format) or .json"),
    (["earth-effects", "-o", "nodir/e.csv"], "folder 'nodir' does not exist"),
    (["takeoff", "-o", "nodir/t.csv"], "folder 'nodir' does not exist"),
    (["takeoff", "-o", "d.png"], "must end in .csv or .json"),
    (["takeoff", "--plot", "d.png"], "'d.png' is a folder"),
    (["takeoff", "--throttle", "-1"], "--throttle = -1 is outside"),
    (["takeoff", "--rotation-rate", "50"], "--rotation-rate = 50 deg/s is outside"),
    (["takeoff", "--weight", "x"], "'x' is not a number"),
    (["landing", "-o", "nodir/l.csv"], "folder 'nodir' does not exist"),
    (["landing", "--plot", "d.png"], "'d.png' is a folder"),
    (["landing", "--derotation-rate", "0"], "--derotation-rate = 0 deg/s is outside"),
    (["landing", "--touchdown-speed", "inf"], "must be finite"),
    (["earth-effects", "--latitude", "95"], "--latitude = 95 deg is outside"),
    (["earth-effects", "--mach", "50"], "Mach numbers must lie in 0..40"),
    (["sweep", "--mach", "4,5", "--qbar", "1500", "--linear-models", "x.txt"], "must end in .mat"),
    (["sweep", "--mach", "4,5", "--qbar", "1500", "--modes-plot", "d.png"], "'d.png' is a folder"),
    (["sweep", "--mach", "4,5", "--qbar", "1500", "--chunk", "0", "--workers", "1"], "--chunk: must be >= 1"),
    (["sweep", "--mach", "4,5", "--qbar", "1500", "--resume", "-o", "x.csv"], "--resume: needs -o FILE.parquet"),
]


def _edit(old, new, count=1):
    assert old in BASE, old
    return BASE.replace(old, new, count)


CLI_CASES = [
    ([], "required: command"),
    (["frobnicate"], "invalid choice"),
    (["trim", "--mach", "5"], "required: --alt"),
    (["trim", "--mach", "x", "--alt", "1"], "'x' is not a number"),
    (["trim", "--mach", "nan", "--alt", "1"], "must be finite"),
    (["trim", "--mach", "inf", "--alt", "1"], "must be finite"),
    (["trim", "--mach", "30", "--alt", "65000"], "--mach = 30 is outside the valid range [0.3, 24.2]"),
    (["trim", "--mach", "5", "--alt", "-5"], "--alt = -5 ft is outside"),
    (["trim", "--mach", "5", "--alt", "1e9"], "--alt = 1e+09 ft is outside"),
    (["trim", "--mach", "5", "--alt", "5furlong"], "unknown unit 'furlong'"),
    (["trim", "--mach", "5", "--alt", "abc"], "cannot read 'abc'"),
    ([*TRIM, "--mode", "loop"], "mode: 'loop' is not one of level, climb, turn, pullup"),
    ([*TRIM, "--mode", "turn"], "turn: give exactly one"),
    ([*TRIM, "--mode", "turn", "--bank", "30", "--turn-rate", "2"], "turn: give exactly one"),
    ([*TRIM, "--gamma", "3"], "only the 'climb' mode"),
    ([*TRIM, "--bank", "30"], "only the 'turn' mode"),
    ([*TRIM, "--turn-rate", "1"], "only the 'turn' mode"),
    ([*TRIM, "--load-factor", "2"], "only the 'pullup' mode"),
    ([*TRIM, "--mode", "climb", "--gamma", "45"], "--gamma = 45 deg is outside"),
    ([*TRIM, "--mode", "turn", "--bank", "89"], "--bank = 89 deg is outside"),
    ([*TRIM, "--mode", "pullup", "--load-factor", "20"], "--load-factor = 20 is outside"),
    ([*TRIM, "--weight", "50000"], "--weight = 50000 lbf is outside"),
    (["trim", "--mach", "15", "--alt", "110000", "--vehicle", "wang-stengel", "--weight", "-5"], "fixed mass"),
    ([*TRIM, "--vehicle", "nosuch"], "unknown vehicle 'nosuch'"),
    ([*TRIM, "--vehicle", "nofile.py:build"], "no file 'nofile.py'"),
    ([*TRIM, "--vehicle", "os:nope"], "has no function 'nope'"),
    ([*TRIM, "--vehicle", "no_such_module_xyz:build"], "cannot import module"),
    ([*TRIM, "--vehicle", "wang-stengel", "--earth", "spherical"],
     "--earth: vehicle 'wang-stengel' takes no such option"),
    ([*TRIM, "--option", "eom"], "--option: expected KEY=VALUE"),
    ([*TRIM, "--option", "eom=round"], "--option eom: 'round' is not one of flat, spherical, point_mass"),
    ([*TRIM, "--option", "colour=red"], "--option colour: vehicle 'ghv' takes no such option"),
    ([*TRIM, "--earth", "flat", "--option", "eom=spherical"], "--option eom: set twice"),
    ([*TRIM, "--option", "aero=file:nosuch.json"], "--option aero: no file"),
    ([*TRIM, "--option", 'propulsion.rocket_isp_vacuum_s={ value = 450, unit = "furlong" }'],
     "unit 'furlong' is not known"),
    (["optimize", "ok.toml", "--option", "colour=red", "-o", "x.csv"], "problem.options.colour"),
    ([*TRIM, "--objective", "fastest"], "invalid choice"),
    ([*TRIM, "--earth", "round"], "invalid choice"),
    ([*TRIM, "-o", "out.txt"], "must end in .json"),
    ([*TRIM, "-o", "dir.json"], "'dir.json' is a folder"),
    ([*TRIM, "-o", "afile/t.json"], "'afile' is a file, not a folder"),
    ([*TRIM, "-o", "nodir/t.json"], "folder 'nodir' does not exist"),
    (["linearize", "--mach", "5", "--alt", "65000", "--states", "alpha,alpha,q"], "alpha given more than once"),
    (["linearize", "--mach", "5", "--alt", "65000", "--states", "speed"], "unknown state 'speed'"),
    (["linearize", "--mach", "5", "--alt", "65000", "--inputs", "flaps"], "unknown control name 'flaps'"),
    (["linearize", "--mach", "5", "--alt", "65000", "--outputs", "foo"], "unknown output 'foo'"),
    (["linearize", "--mach", "5", "--alt", "65000", "-o", "x.txt"], "must end in .mat or .json"),
    (["sweep", "--mach", "4:12:2"], "give --alt"),
    (["sweep", "--mach", "4:x", "--qbar", "1500"], "--mach: '4:x' is not a list"),
    (["sweep", "--mach", "3:13:1e-9", "--qbar", "1500"],
     "more than the limit of 100,000 (a coarser step, or --allow-large)"),
    (["sweep", "--mach", "3:inf:1", "--qbar", "1500"], "finite numbers"),
    (["sweep", "--mach", "3:1:1", "--qbar", "1500"], "is not a list"),
    (["sweep", "--mach", "3:4:0", "--qbar", "1500"], "is not a list"),
    (["sweep", "--mach", "3,nan", "--qbar", "1500"], "finite numbers"),
    (["sweep", "--mach", "3,4", "--qbar", "5"], "--qbar = 5 psf is outside"),
    (["sweep", "--mach", "3,4", "--alt", "40000", "--qbar", "1500"], "give --alt"),
    (["sweep", "--mach", "2:24:0.01", "--alt", "0:280000:10"], "more than the limit"),
    (["sweep", "--mach", "3,4", "--qbar", "1500", "--plot", "d.png"], "'d.png' is a folder"),
    (["sweep", "--mach", "3,4", "--qbar", "1500", "--plot", "x.gif"], "must end in .png or .pdf or .svg"),
    (["sweep", "--mach", "3,4", "--qbar", "1500", "-o", "d.csv"], "'d.csv' is a folder"),
    (["aero", "--mach", "5", "--alpha", "15"], "--alpha = 15 deg is outside"),
    (["aero", "--mach", "5", "--alpha", "2", "--rudder", "25"], "rudder = 25 deg is outside"),
    (["aero", "--mach", "5", "--alpha", "2", "--beta", "20"], "--beta = 20 deg is outside"),
    (["aero", "--mach", "5", "--alpha", "2", "--throttle", "1"], "unrecognized arguments"),
    (["model", "--mach", "5", "--alt", "65000", "--throttle", "2"], "--throttle = 2 is outside"),
    (["model", "--mach", "5", "--alt", "65000", "--elevator", "2"], "unrecognized arguments"),
    (["model", "--mach", "5", "--alt", "65000", "--alpha", "30"], "--alpha = 30 deg is outside"),
    (["signals", "--eom", "sideways"], "invalid choice"),
    (["optimize", "nosuch.toml"], "nosuch.toml: key '<file>': file not found"),
    (["optimize", "probdir"], "not a regular file"),
    (["optimize", "/dev/zero"], "not a regular file"),
    (["optimize", "binary.toml"], "not UTF-8 text"),
    (["optimize", "utf16.toml"], "not UTF-8 text"),
    (["optimize", "latin1.toml"], "not UTF-8 text"),
    (["optimize", "ok.toml", "--intervals", "0"], "--intervals: must be >= 1"),
    (["optimize", "ok.toml", "--intervals", "10000000"], "more than the limit of 1,000,000 a phase"),
    (["optimize", "ok.toml", "--intervals", "100000"],
     "more than the limit of 200,000 (fewer intervals, or --allow-large)"),
    (["optimize", "ok.toml", "--intervals", "many"], "invalid int value"),
    (["optimize", "ok.toml", "--mesh-tolerance", "-1"], "--mesh-tolerance: must be a positive number"),
    (["optimize", "ok.toml", "--mesh-tolerance", "nan"], "--mesh-tolerance: must be a positive number"),
    (["optimize", "ok.toml", "-o", "d.csv"], "'d.csv' is a folder"),
    (["optimize", "ok.toml", "--plot", "d.png"], "'d.png' is a folder"),
    (["optimize", "ok.toml", "-o", "afile/s.csv"], "'afile' is a file, not a folder"),
    (["optimize", "ok.toml", "--transcription", "euler"], "--transcription: 'euler' is not one of"),
    (["optimize", "ok.toml", "--aero-calibration", "cfd"], "invalid choice"),
    (["model", "--vehicle", "shuttle", "--mach", "5", "--alt", "65000"], "does not build states from a flight"),
    (["aero", "--vehicle", "shuttle", "--mach", "5", "--alpha", "2"], "has no aerodynamic database"),
    (["optimize", "ok.toml", "--strict=yes"], "ignored explicit argument"),
    (["simulate", "nosuch.toml", "--strict"], "nosuch.toml"),
]

FILE_CASES = [
    (_edit('maximize = "latitude"', 'maximize = "latitude"\nphase = 5'), "objective.phase", "a phase index"),
    (_edit('maximize = "latitude"', 'maximize = "latitude"\nphase = "last"'), "objective.phase", "a phase index"),
    (_edit('maximize = "latitude"', 'maximize = "latitude"\nphase = []'), "objective.phase", "a phase index"),
    (_edit('maximize = "latitude"', 'maximize = 5'), "objective", "unknown state or output 5"),
    (BASE + "\n[ipopt]\nfoo_bar = 1\n", "ipopt.foo_bar", "no such IPOPT option"),
    (BASE + '\n[ipopt]\nmax_iter = "many"\n', "ipopt.max_iter", "IPOPT wants an integer"),
    (BASE + '\n[ipopt]\ntol = "tight"\n', "ipopt.tol", "IPOPT wants a number"),
    (BASE + "\n[ipopt]\nmax_iter = [1, 2]\n", "ipopt.max_iter", "expected a number or a string"),
    ('ipopt = 5\n' + BASE, "ipopt", "expected a table, got int"),
    (_edit("[problem]", "[problem]\noptions = 5"), "problem.options", "expected a table, got int"),
    (_edit("[guess]", "[guess]\ninitial = 5"), "guess.initial", "expected a table"),
    (_edit("[guess]", '[guess]\nfile = "nosuch.csv"\nphase = "glide"'), "guess.file", "file not found"),
    (_edit("[guess]", '[guess]\nfile = "p.toml"\nphase = "glide"'), "guess.file", "expected a .csv or .json"),
    (_edit("[guess]", "[guess]\nfile = 5\nphase = 'glide'"), "guess.file", "expected the path of a solution file"),
    (_edit("[guess]", '[guess]\nfile = "x.csv"'), "guess.phase", "expected the name of a phase"),
    (_edit('altitude = { value = 260000, unit = "ft" }', 'altitude = { value = [1, 2], unit = "ft" }'),
     "initial.altitude.value", "expected a number, got a list"),
    (_edit('final = { lower = 500, upper = 4000, guess = 2000, unit = "s" }',
           'final = { lower = -10, upper = -5, unit = "s" }'), "time.final", "before it starts"),
    (BASE + "\n[foo]\nbar = 1\n", "foo", "unknown key"),
    (_edit('name = "shuttle_reentry"', "name = 5"), "problem.name", "expected a string"),
    (_edit('model = "shuttle"', "model = 7"), "model", "expected a vehicle name"),
    (_edit('model = "shuttle"', 'model = "hovercraft"'), "problem.model", "unknown vehicle 'hovercraft'"),
    (_edit("intervals = 100", 'intervals = "many"'), "intervals", "must be an integer"),
    (_edit("intervals = 100", "intervals = 2.5"), "intervals", "must be an integer"),
    (_edit("intervals = 100", "intervals = -3"), "intervals", "must be >= 1"),
    (_edit('transcription = "hermite_simpson"', 'transcription = "radau"\ndegree = 0'), "degree", "must be 1..9"),
    (_edit('transcription = "hermite_simpson"', 'transcription = "euler"'), "transcription", "is not one of"),
    (_edit('altitude = { value = 260000, unit = "ft" }', 'altitude = { value = 260000, unit = 5 }'),
     "initial.altitude.value", "unit: expected a string"),
    (_edit('altitude = { value = 260000, unit = "ft" }', 'altitude = { value = "high", unit = "ft" }'),
     "initial.altitude.value", "expected a finite number"),
    (_edit('altitude = { value = 260000, unit = "ft" }', "altitude = 260000"), "initial.altitude",
     "expected a table"),
    (BASE + "\n[path]\nheating_rate = 5\n", "path.heating_rate", "expected a table"),
    (BASE + '\n[parameters]\nxcg_offset = { value = 1, unit = "ft" }\n', "parameters.xcg_offset", "unknown key"),
    (BASE + '\n[design_margins]\nxcg_offset = { value = 1, unit = "ft" }\n', "design_margins.xcg_offset",
     "unknown key"),
    (_edit("[problem]", "[problem]\nmesh_tolerance = 0"), "problem.mesh_tolerance", "must be positive"),
    (_edit("[problem]", '[problem]\nrelax_first = "heating"'), "problem.relax_first", "expected a list"),
    (_edit("[problem]", '[problem]\noptions = { propulsion = { rocket_isp_s = { value = 450, unit = "s" } } }'),
     "problem.options.propulsion", "takes no such option"),
    ('limits = ["heating_rate"]\n' + BASE, "limits", "has no limit 'heating_rate'; its limits: none"),
    ('limits = "heating_rate"\n' + BASE, "limits", "expected a list of limit names"),
    ('limits = [5]\n' + BASE, "limits", "expected a list of limit names"),
    (_edit("[problem]", '[problem]\noptions = { calibration = "wind_tunnel" }'), "problem.options.calibration",
     "takes no such option"),
    (_edit('model = "shuttle"', 'model = "ghv_point_mass"\noptions = { calibration = "cfd" }'),
     "problem.options.calibration",
     "'cfd' is not 'none' or 'wind_tunnel'"),
    ("this is not = = toml", "<syntax>", ""),
]


def _check_exit_2(capsys, tmp_path, argv, needle):
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.perf_counter()
    code = main(argv)
    wall = time.perf_counter() - t0
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert code == 2, (argv, out.out, out.err)
    assert len(lines) == 1 and lines[0].startswith("ghv: error: ") and needle in lines[0], out.err
    assert out.out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == before            # nothing written, nothing left
    assert wall < 10.0


@pytest.mark.slow
@pytest.mark.parametrize("argv,needle", CLI_CASES, ids=[" ".join(a) or "(none)" for a, _ in CLI_CASES])
def test_bad_command_line_exits_2_naming_the_parameter(capsys, tmp_path, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    _setup(tmp_path)
    _check_exit_2(capsys, tmp_path, argv, needle)


@pytest.mark.slow
@pytest.mark.parametrize("text,key,needle", FILE_CASES, ids=[f"{k}: {n}" for _, k, n in FILE_CASES])
def test_bad_problem_file_exits_2_naming_file_and_key(capsys, tmp_path, monkeypatch, text, key, needle):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "p.toml"
    path.write_text(text)
    code = main(["optimize", str(path), "--quiet", "-o", str(tmp_path / "out.csv")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert str(path) in err[0] and f"key '{key}'" in err[0] and needle in err[0], err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]


@pytest.mark.parametrize("argv,needle", [pytest.param(a, n, id=" ".join(a),
                                                       marks=[pytest.mark.slow] if a[0] == "fit" else [])
                                          for a, n in NEWER_CASES])      # ghv fit builds the vehicle first: ~1 s
def test_bad_input_to_the_newer_commands_exits_2_naming_it(capsys, tmp_path, monkeypatch, argv, needle):
    """fit, montecarlo, scale-out, plugins and nested files: exit 2, one line, nothing left (fast: none
    of these may start the work)."""
    monkeypatch.chdir(tmp_path)
    _setup(tmp_path)
    _check_exit_2(capsys, tmp_path, argv, needle)


ENV_CASES = ["garbage", "tcp://h:port", "http://h:1", "inproc://x", "::::"]


@pytest.mark.parametrize("address", ENV_CASES)
def test_a_malformed_dask_scheduler_address_in_the_environment_is_refused(capsys, tmp_path, monkeypatch, address):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)
    for argv in (["sweep", "--mach", "4,5", "--qbar", "1500", "--workers", "1"],
                 ["montecarlo", "montecarlo_m6_trim.toml", "--samples", "2"]):
        _check_exit_2(capsys, tmp_path, argv, "DASK_SCHEDULER_ADDRESS: ")


def test_the_fuzz_table_is_large():
    assert len(CLI_CASES) + len(FILE_CASES) + len(NEWER_CASES) >= 120


@pytest.mark.slow
def test_json_mode_prints_one_object_for_every_outcome(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["trim", "--mach", "50", "--alt", "65000", "--json"]) == 2
    out = capsys.readouterr()
    doc = json.loads(out.out)
    assert doc["status"] == "error" and "--mach = 50" in doc["reason"] and out.err.startswith("ghv: error:")
    assert main(["trim", "--mach", "10", "--alt", "50000", "--json"]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "failed" and doc["reasons"]
    path = tmp_path / "p.toml"
    path.write_text(BASE + '\n[path]\nheating_rate = { upper = 5, unit = "BTU/(ft^2 s)" }\n')
    assert main(["optimize", str(path), "--quiet", "--json"]) == 3
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "not converged" and doc["reason"].startswith("IPOPT") and doc["violations"]


@pytest.mark.slow
def test_outputs_honour_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        assert main(["trim", "--mach", "5", "--alt", "65000", "-o", str(tmp_path / "t.json")]) == 0
    finally:
        os.umask(old)
    assert (tmp_path / "t.json").stat().st_mode & 0o777 == 0o644


@pytest.mark.slow
def test_a_write_that_fails_late_leaves_nothing(tmp_path, monkeypatch, capsys):
    """The CSV is written, then the figure fails: both are gone and the exit names the path."""
    from ghv_casadi.interface import plots

    def broken(fig, path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(plots, "save", broken)
    code = main(["sweep", "--mach", "4,5", "--qbar", "1500", "-o", str(tmp_path / "s.csv"), "--plot",
                 str(tmp_path / "s.png")])
    err = [line for line in capsys.readouterr().err.strip().splitlines() if line.startswith("ghv:")]
    assert code == 2 and err == [f"ghv: error: cannot write {tmp_path / 's.png'}: Permission denied"]
    assert not list(tmp_path.iterdir())


def test_sweep_ranges_end_exactly_where_asked():
    values = _range("0.3:24.2:0.1", "mach")
    assert values[0] == 0.3 and values[-1] == 24.2 and len(values) == 240
    assert _range("1:2:0.3", "mach")[-1] == pytest.approx(1.9)


def test_the_library_refuses_nan_with_its_own_error():
    import ghv_casadi as ghv
    m = ghv.ghv_model("flat")
    with pytest.raises(GHVInputError, match="mach: a finite number is required"):
        ghv.trim(m, "level", mach=float("nan"), altitude_ft=65000.0)


# ------------------------------------------------------------------------------------ property tests

st = hypothesis.strategies


@pytest.mark.slow
@hypothesis.settings(max_examples=300, deadline=None)
@hypothesis.given(st.text(max_size=20))
def test_length_parser_returns_feet_or_says_why(text):
    try:
        value = parse_length_ft(text, "--alt")
    except GHVInputError as exc:
        assert str(exc).startswith("--alt: ")
    else:
        assert isinstance(value, float)


@hypothesis.settings(max_examples=300, deadline=None)
@hypothesis.given(st.one_of(st.text(max_size=20), st.lists(st.floats(allow_nan=True), max_size=4).map(
    lambda v: ":".join(map(str, v))), st.lists(st.floats(), max_size=4).map(lambda v: ",".join(map(str, v)))))
@pytest.mark.slow
def test_range_parser_returns_finite_values_or_says_why(text):
    try:
        values = _range(text, "mach")
    except GHVInputError as exc:
        assert str(exc).startswith("--mach: ")
    else:
        assert values and all(np.isfinite(values)) and len(values) <= 100_000


_VALUES = st.one_of(st.integers(), st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=5),
                    st.booleans(), st.lists(st.integers(), max_size=3))
_PLACES = ['altitude = { value = 260000, unit = "ft" }', "intervals = 100", 'maximize = "latitude"',
           'final = { lower = 500, upper = 4000, guess = 2000, unit = "s" }', 'model = "shuttle"']


def _toml(v):
    return json.dumps(v) if not isinstance(v, bool) else ("true" if v else "false")


@pytest.mark.slow
@hypothesis.settings(max_examples=150, deadline=None, suppress_health_check=list(hypothesis.HealthCheck))
@hypothesis.given(place=st.sampled_from(_PLACES), value=_VALUES)
def test_problem_file_reader_refuses_wrong_types_with_its_own_error(tmp_path_factory, place, value):
    """Any value put where a problem file expects something else loads or raises ProblemFileError."""
    key = place.split(" = ")[0]
    text = BASE.replace(place, f"{key} = {_toml(value)}", 1)
    path = tmp_path_factory.mktemp("p") / "p.toml"
    path.write_text(text)
    try:
        problem_file.load(path)
    except problem_file.ProblemFileError as exc:
        assert str(path) in str(exc)


# ------------------------------------------------------------------------------------ signals

def _ghv():
    exe = Path(sys.executable).with_name("ghv")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]


def _interrupt(tmp_path, args, sig, after_s=2.0, env=None, wait_for=None, early=False):
    """Run ``ghv args``, send ``sig`` ``after_s`` after the start (or after stderr first shows
    ``wait_for``: a cold model cache can make the build outlast a fixed delay) -> (exit code, seconds
    from the signal to the exit, stdout, stderr); ``early``: None, instead of failing, when the run
    was over before the signal."""
    import threading
    p = subprocess.Popen(_ghv() + args, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=None if env is None else {**os.environ, **env})
    lines, seen = [], threading.Event()

    def read():
        for line in p.stderr:
            lines.append(line)
            if wait_for is None or wait_for in line:
                seen.set()
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    if wait_for is not None:
        assert seen.wait(300), "never reached: " + wait_for
    time.sleep(after_s)
    if early and p.poll() is not None:
        p.communicate()
        reader.join(10)
        return None
    assert p.poll() is None, "finished before the signal"
    p.send_signal(sig)
    t0 = time.perf_counter()
    out = p.stdout.read()
    p.wait(timeout=30)
    wall = time.perf_counter() - t0
    reader.join(10)
    if early and p.returncode == 0:         # the work was over when the signal came: it changed nothing
        return None
    return p.returncode, wall, out, "".join(lines)


def _interrupt_in_time(base, args, sig, after_s, cold=False, wait_for=None):
    """:func:`_interrupt` in a fresh folder under ``base`` (``cold``: with its own empty model cache),
    the signal ``after_s`` after the start (or after ``wait_for``), or, where the run was already over
    (a warm cache, a fast machine), again at 0.6 times that, up to 6 tries -> (code, wall, stdout,
    stderr, the folder)."""
    for attempt in range(6):
        run = base / f"try{attempt}"
        run.mkdir()
        got = _interrupt(run, args, sig, after_s * 0.6 ** attempt,
                         {"GHV_CASADI_CACHE": str(run / ".cache")} if cold else None, wait_for, early=True)
        if got is not None:
            return (*got, run)
        shutil.rmtree(run)
    pytest.fail(f"ghv {' '.join(args)} was over before every moment tried")


@pytest.mark.slow
@pytest.mark.parametrize("args", [["optimize", "reentry.toml", "-o", "out.csv", "--plot", "out.png"],
                                  ["sweep", "--mach", "2:24:0.05", "--alt", "40000:140000:2000", "-o", "out.csv"]],
                         ids=["optimize", "sweep"])
def test_ctrl_c_stops_within_a_second_and_writes_nothing(tmp_path, args):
    code, wall, out, err, run = _interrupt_in_time(tmp_path, args, signal.SIGINT, 2.0)
    assert code == 130 and wall < 1.0, (code, wall, err)
    assert "ghv: interrupted" in err and "Traceback" not in err and "infeasible" not in out
    assert not list(run.iterdir())


LONG_RUNS = {
    "simulate": ["simulate", "reentry_pitch_hold_ndi.toml", "-o", "out.csv", "--plot", "out.png"],
    "montecarlo": ["montecarlo", "montecarlo_m6_trim.toml", "--workers", "1", "--samples", "2000", "-o",
                   "out.parquet"],        # 200 samples can be over in 2.6 s on a quiet machine
    "fit": ["fit", "aero_tables_nasa_breakpoints.json", "-o", "out.json"],
    "sweep": ["sweep", "--mach", "2:24:0.5", "--alt", "40000:140000:10000", "-o", "out.csv"],
    "takeoff": ["takeoff", "-o", "out.csv", "--plot", "out.png"],      # cold: the model's build takes ~3 s
    "landing": ["landing", "-o", "out.json", "--plot", "out.png"],
    "fly": ["fly", "ascent_guided.toml", "-o", "out.csv", "--plot", "out.png"],
    "fly-file": ["fly", "fly_ascent_guided.toml", "-o", "out.json"],
    "montecarlo-flight": ["montecarlo", "montecarlo_flown_ascent.toml", "--workers", "1", "--samples", "6", "-o",
                          "out.parquet", "--plot", "out.png"],
}


#: the commands that can be over within 2 s (signalled at moments of their measured duration)
SHORT_RUNS = ("fit", "takeoff", "landing")

#: the two runway commands share their code path (analysis/ground_roll.py, cli/takeoff.py's flags): one
#: signal each (CI time), every other command both
_SIGNAL_CASES = [(c, s) for c in LONG_RUNS for s in (signal.SIGINT, signal.SIGTERM)
                 if (c, s) not in (("takeoff", signal.SIGTERM), ("landing", signal.SIGINT))]


@pytest.mark.slow
@pytest.mark.parametrize("command, sig", _SIGNAL_CASES, ids=[f"{c}-{s.name}" for c, s in _SIGNAL_CASES])
def test_every_long_command_stops_on_a_signal_every_time(tmp_path, command, sig):
    """Three runs a command and signal, the signal at a different moment each (building the model,
    trimming, integrating, fitting): exit 130 or 143 within a second and a half, no traceback, no
    output file (a Monte Carlo keeps its finished parts, for --resume).  The simulation builds its
    model cold (an empty cache), where a signal raised inside CasADi's operator overloads was lost."""
    cold = command in ("simulate", "takeoff", "landing")
    moments = (0.8, 1.6, 2.6)
    if command in SHORT_RUNS:
        # over in 1.3-4 s depending on the machine: a quarter, half and three quarters of this run's
        # own duration, measured here (a fixed moment came after the end on a fast machine, or in the
        # interpreter's teardown, where the default action kills the process)
        ref = tmp_path / "ref"
        ref.mkdir()
        t0 = time.perf_counter()
        subprocess.run(_ghv() + LONG_RUNS[command], cwd=ref, capture_output=True, check=True,
                       env={**os.environ, "GHV_CASADI_CACHE": str(ref / ".cache")} if cold else None)
        duration = time.perf_counter() - t0
        moments = tuple(f * duration for f in (0.25, 0.5, 0.75))
    for k, after in enumerate(moments):
        base = tmp_path / f"moment{k}"
        base.mkdir()
        # a run over before its moment (a warmer cache, a quieter machine): the moment scaled down
        code, wall, out, err, run = _interrupt_in_time(base, LONG_RUNS[command], sig, after, cold)
        assert code == (130 if sig == signal.SIGINT else 143), (command, after, code, err[-500:])
        assert wall < 1.5 and "Traceback" not in err and "Exception" not in err, (command, after, wall, err[-500:])
        if sig == signal.SIGINT:
            assert "ghv: interrupted" in err.splitlines()[-1], err[-300:]
        left = sorted(p.name for p in run.iterdir() if p.name != ".cache")
        assert left in ([], ["out.parquet.parts"]), left
        if left:                                 # only finished parts, with their run's record
            names = sorted(p.name for p in (run / "out.parquet.parts").iterdir())
            assert names[-1] == "run.json" and all(n.startswith("part_") for n in names[:-1]), names


@pytest.mark.slow
def test_sigterm_exits_143_and_writes_nothing(tmp_path):
    code, wall, out, err, run = _interrupt_in_time(tmp_path, ["optimize", "reentry.toml", "-o", "out.csv"],
                                                   signal.SIGTERM, 2.0)
    assert code == 143 and wall < 1.0 and "Traceback" not in err
    assert not list(run.iterdir())


def test_a_signal_inside_the_progress_callback_stops_ipopt_instead_of_escaping_into_casadi():
    # The race CI once lost: SIGTERM handled while IPOPT's progress callback runs raised SystemExit
    # inside CasADi's call, which printed a traceback. The callback must return "stop" (non-zero).
    import casadi as ca

    from ghv_casadi.core.interrupt import check, watch
    from ghv_casadi.optimal_control.nlp import _Progress

    class Stream:
        def write(self, text):
            os.kill(os.getpid(), signal.SIGTERM)     # the handler raises SystemExit in the middle of print

        def flush(self):
            pass

    cb = _Progress(2, 1, np.array([0.0]), np.array([1.0]), Stream())
    args = [ca.DM([1.0, 2.0]), ca.DM(0.5), ca.DM([2.0]), ca.DM.zeros(2), ca.DM.zeros(1), ca.DM()]
    with watch():
        assert cb.eval(args) == [1]
        assert cb.eval(args) == [1]                  # still pending: stop again, print nothing
        with pytest.raises(SystemExit) as e:
            check()
    assert e.value.code == 143


@pytest.mark.slow
def test_ctrl_c_with_keep_last_iterate_keeps_it(tmp_path):
    code, _, _, err, run = _interrupt_in_time(tmp_path, ["optimize", "reentry.toml", "-o", "out.csv",
                                                         "--keep-last-iterate"], signal.SIGINT, 0.5,
                                              wait_for="IPOPT iteration")
    assert code == 130 and "kept the last iterate" in err and (run / "out.csv").exists()


# ------------------------------------------------------------------------------------ figures

@pytest.fixture(scope="module")
def heating_solution():
    from ghv_casadi.optimal_control.nlp import CollocationNLP
    return CollocationNLP(problem_file.load(ocp_dir() / "shuttle_reentry_heating.toml", {"intervals": 40})).solve()


def _axes(fig, title):
    found = [ax for ax in fig.axes if ax.get_title().startswith(title)]
    assert found, [ax.get_title() for ax in fig.axes]
    return found[0]


@pytest.mark.slow
def test_solution_figure_draws_every_path_constraint_and_its_limit(heating_solution):
    import matplotlib
    matplotlib.use("Agg")
    from ghv_casadi.interface import plots
    fig = plots.solution(heating_solution)
    ax = _axes(fig, "heating_rate [BTU/(ft^2 s)]")
    limits = [line for line in ax.get_lines() if np.allclose(line.get_ydata(), 70.0)]
    assert limits and limits[0].get_linestyle() == "--"
    # the controls' travel, where a plan saturates (the bank at its bound), and a title that says so
    m = heating_solution.phases[0].model
    for sg in m.controls:
        ax = _axes(fig, f"{sg.name} [")
        f = np.degrees(1.0) if sg.unit == "rad" else 1.0
        for bound in (sg.lower, sg.upper):
            assert any(line.get_linestyle() == ":" and np.allclose(line.get_ydata(), bound * f)
                       for line in ax.get_lines()), (sg.name, bound)
    title = fig._suptitle.get_text()
    assert "red dashed: path limits" in title and "grey dotted: control bounds" in title


@pytest.mark.slow
def test_figures_draw_the_limits_that_matter(tmp_path):
    """A simulation shows q̄ with the vehicle's limit and the surfaces' travel; a level corridor shows
    a trim deflection rather than theta (= alpha) twice; a figure without path limits says none."""
    import matplotlib
    matplotlib.use("Agg")
    import ghv_casadi as ghv
    from ghv_casadi.analysis.sweep import sweep
    from ghv_casadi.interface import plots, scenario_file
    sim = scenario_file.load("reentry_pitch_hold_ndi.toml").run()
    fig = plots.simulation(sim, "t")
    q_ax = next(ax for ax in fig.axes if ax.get_ylabel().startswith("q̄"))
    assert any(np.allclose(line.get_ydata(), 2260.0) and line.get_linestyle() == "--" for line in q_ax.get_lines())
    s_ax = next(ax for ax in fig.axes if ax.get_ylabel() == "surfaces [deg]")
    assert any(np.allclose(line.get_ydata(), -20.0) and line.get_linestyle() == ":" for line in s_ax.get_lines())
    model = ghv.vehicles.build("ghv")
    res = sweep(model, [5.0, 6.0, 7.0], qbars_psf=[1500.0])
    titles = [ax.get_title() for ax in plots.sweep_trim_lines(res).axes]
    assert "pitch angle θ [deg]" not in titles and any(t.startswith("trim right elevon") for t in titles)
    shuttle = ghv.run(ghv.load_problem("shuttle_reentry.toml", {"intervals": 30})).solution
    assert "path limits" not in plots.solution(shuttle)._suptitle.get_text()


@pytest.mark.slow
def test_montecarlo_figure_has_readable_ticks():
    import matplotlib
    matplotlib.use("Agg")
    from ghv_casadi.interface import plots
    rng = np.random.default_rng(0)
    rows = [{"sample": k, "drawn_Cm_offset": float(rng.uniform(-1e-3, 1e-3)),
             "drawn_weight": float(rng.normal(25e4, 5e3)), "status": "trimmed",
             "alpha_deg": float(rng.normal(2.3, 0.3)), "throttle": float(rng.uniform(0.2, 0.3))}
            for k in range(50)]
    fig = plots.montecarlo(rows, "t", {"kind": "trim", "roles": {"surface": [], "throttle": ["throttle"]}})
    fig.canvas.draw()
    for ax in fig.axes:
        if ax.get_visible():
            lo, hi = ax.get_xlim()
            labels = [t for t in ax.get_xticklabels() if t.get_text() and lo <= t.get_position()[0] <= hi]
            assert len(labels) <= 6, (ax.get_xlabel(), [t.get_text() for t in labels])
            boxes = [t.get_window_extent() for t in labels]
            assert not any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:]), ax.get_xlabel()


@pytest.mark.slow
def test_multi_phase_figure_has_a_phase_legend_and_no_offset_noise():
    import matplotlib
    matplotlib.use("Agg")
    import ghv_casadi as ghv
    sol = ghv.run(ghv.load_problem("ascent.toml")).solution
    fig = ghv.plots.solution(sol)
    fig.canvas.draw()
    legend = fig.axes[0].get_legend()
    assert legend is not None and [t.get_text() for t in legend.get_texts()] == ["ramjet", "rocket"]
    for title in ("throttle", "latitude", "bank", "dynamic_pressure", "Cm_cg"):
        ax = _axes(fig, title)
        assert ax.yaxis.get_offset_text().get_text() == "", title        # a throttle at 1.0 shows 1, not 1e-8+1
    assert any(np.allclose(line.get_ydata(), 2260.0) for line in _axes(fig, "dynamic_pressure").get_lines())
    env = ghv.plots.ascent_envelope([sol])
    env.canvas.draw()
    ax = env.axes[0]
    box = ax.get_legend().get_window_extent()
    assert box.y1 <= ax.get_window_extent().y0            # the legend hides no data: it is below the axes
    panel = _axes(fig, "altitude [1000 ft] vs Mach")
    labels = [t.get_window_extent() for t in ax.texts] + [t.get_window_extent() for t in panel.texts]
    assert len(labels) >= 8
    for group in (ax.texts, panel.texts):                 # the line labels do not overlap each other
        boxes = [t.get_window_extent() for t in group]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1:]:
                assert not a.overlaps(b), (a, b)


@pytest.mark.slow
def test_linearize_prints_all_four_matrices(capsys):
    assert main(["linearize", "--mach", "5", "--alt", "65000", "--outputs", "alpha,q"]) == 0
    out = capsys.readouterr().out
    for name in ("A =", "B =", "C =", "D ="):
        assert f"\n{name}\n" in out, name


# ------------------------------------------------------------------------------------ resume

FP = {"command": "sweep", "package": "0", "grid": {"mach": [4.0, 5.0], "altitude_ft": [70000.0]}, "chunk": 1}


def _left(tmp_path, fingerprint=FP, done=(0,), tasks=2):
    """The parts an interrupted run of ``fingerprint`` left: tasks ``done`` written."""
    pytest.importorskip("pyarrow")                   # the 'scale' extra
    from ghv_casadi.scale.results import Parts
    out = tmp_path / "out.parquet"
    parts = Parts(out, fingerprint=fingerprint, tasks=tasks)
    for i in done:
        parts.write(i, [{"mach": 4.0 + i, "alpha_deg": 2.0}], ["mach", "alpha_deg"])
    return out, Path(f"{out}.parts")


def _foreign_grid(tmp_path, d):
    grid = {"mach": [8.0, 10.0], "altitude_ft": [70000.0]}
    return {**FP, "grid": grid}, "grid.mach (parts: [4.0, 5.0], now: [8.0, 10.0])"


def _foreign_chunk(tmp_path, d):
    return {**FP, "chunk": 2}, "chunk (parts: 1, now: 2)"


def _foreign_command(tmp_path, d):
    return {**FP, "command": "montecarlo"}, "command (parts: \"sweep\", now: \"montecarlo\")"


def _no_record(tmp_path, d):
    (d / "run.json").unlink()
    return FP, "has parts but no record of the run"


def _bad_record(tmp_path, d):
    (d / "run.json").write_text("{not json")
    return FP, "unreadable record"


def _corrupt_part(tmp_path, d):
    (d / "part_00000.parquet").write_bytes(b"PAR1 garbage, not a table")
    return FP, "a part that cannot be read (part_00000.parquet"


def _empty_part(tmp_path, d):
    (d / "part_00000.parquet").write_bytes(b"")
    return FP, "a part that cannot be read"


def _part_beyond(tmp_path, d):
    import shutil
    shutil.copy(d / "part_00000.parquet", d / "part_00007.parquet")
    return FP, "part 7, beyond this run's 2 tasks"


def _part_of_another_run(tmp_path, d):
    other = tmp_path / "other"
    other.mkdir()
    _, od = _left(other, {**FP, "package": "other"}, done=(1,))
    import shutil
    shutil.copy(od / "part_00001.parquet", d / "part_00001.parquet")
    return FP, "a part written by another run (part_00001.parquet)"


def _not_a_part_name(tmp_path, d):
    (d / "part_x.parquet").write_bytes(b"")
    return FP, "not a part of a run (part_x.parquet)"


FOREIGN = [_foreign_grid, _foreign_chunk, _foreign_command, _no_record, _bad_record, _corrupt_part, _empty_part,
           _part_beyond, _part_of_another_run, _not_a_part_name]


@pytest.mark.parametrize("case", FOREIGN, ids=[f.__name__.strip("_") for f in FOREIGN])
def test_resume_refuses_parts_it_did_not_write(tmp_path, case):
    """A resume takes only the parts of the same run: every foreign case is refused with exit-2 error
    naming the folder and what differs, and the parts are left as they were."""
    from ghv_casadi.scale.results import Parts
    out, d = _left(tmp_path)
    fingerprint, needle = case(tmp_path, d)
    before = sorted((p.name, p.stat().st_size) for p in d.iterdir())
    with pytest.raises(GHVInputError) as e:
        Parts(out, resume=True, fingerprint=fingerprint, tasks=2)
    msg = str(e.value)
    assert msg.startswith(f"--resume: {d}") and needle in msg and "remove the folder" in msg, msg
    assert "\n" not in msg
    assert sorted((p.name, p.stat().st_size) for p in d.iterdir()) == before


def test_resume_takes_the_parts_of_the_same_run_and_a_failed_start_blocks_nothing(tmp_path):
    from ghv_casadi.scale.results import Parts, read_parquet
    out, d = _left(tmp_path)
    with pytest.raises(GHVInputError, match="holds the parts of an unfinished run"):
        Parts(out, fingerprint=FP, tasks=2)                            # not without --resume
    parts = Parts(out, resume=True, fingerprint=FP, tasks=2)
    assert sorted(parts.done) == [0]
    parts.write(1, [{"mach": 5.0, "alpha_deg": 2.5}], ["mach", "alpha_deg"])
    parts.finish({"kind": "grid"})
    rows, _, meta = read_parquet(out)
    assert [r["mach"] for r in rows] == [4.0, 5.0] and meta["fingerprint"] == FP and not d.exists()
    # a start that failed before its first part leaves no folder; one left with no part does not block
    d.mkdir()
    (d / "run.json").write_text(json.dumps({"fingerprint": {"other": 1}, "hash": "x"}))
    fresh = Parts(out, fingerprint=FP, tasks=2)
    fresh.write(0, [{"mach": 4.0}], ["mach"])
    assert json.loads((d / "run.json").read_text())["fingerprint"] == FP      # its own record, not the stale one
    (d / "part_00000.parquet").unlink()
    (d / "run.json").write_text(json.dumps({"fingerprint": {"other": 1}, "hash": "x"}))
    assert Parts(out, resume=True, fingerprint=FP, tasks=2).done == {}        # a resume of nothing: no refusal


def _interrupt_after_first(monkeypatch, module):
    """``run_tasks`` of ``module`` yielding one result, then a Ctrl-C (an interrupted run, in-process)."""
    from ghv_casadi.core.interrupt import Interrupted
    real = module.run_tasks

    def one_then_stop(fn, tasks, *a, **k):
        for n, item in enumerate(real(fn, tasks, *a, **k)):
            if n == 1:
                raise Interrupted("test")
            yield item
    monkeypatch.setattr(module, "run_tasks", one_then_stop)


@pytest.mark.slow
def test_resume_at_the_command_line_refuses_another_grid_chunking_or_command(tmp_path, monkeypatch, capsys):
    """The holes of the first scale-out: a "Mach 8-10" resume merged Mach 4-5 rows; a sweep's parts
    were taken by a Monte Carlo.  Now each is exit 2 naming the difference, and the matching resume
    finishes the run."""
    import ghv_casadi.scale.sweep as sweep_module
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "s.parquet"
    sweep = ["sweep", "--mach", "4,5,6", "--qbar", "1500", "--chunk", "1", "--workers", "1", "-o", str(out)]
    with monkeypatch.context() as mp:
        _interrupt_after_first(mp, sweep_module)
        assert main(sweep) == 130
    err = capsys.readouterr().err
    assert "after 1 of 3 tasks" in err and "--resume" in err
    for argv, needle in ((["sweep", "--mach", "8,9,10", "--qbar", "1500", "--chunk", "1", "--workers", "1"],
                          "grid.mach"),
                         (["sweep", "--mach", "4,5,6", "--qbar", "1500", "--chunk", "2", "--workers", "1"], "chunk"),
                         (["sweep", "--mach", "4,5,6", "--qbar", "2000", "--chunk", "1", "--workers", "1"],
                          "grid.dynamic_pressure_psf"),
                         (["montecarlo", "montecarlo_m6_trim.toml", "--samples", "3", "--workers", "1"], "command")):
        assert main([*argv, "-o", str(out), "--resume"]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and "holds the parts of another run" in lines[0] and needle in lines[0], lines
    assert main([*sweep, "--resume", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["run"]["run_chunks"] == 2 and doc["points"] == 3 and not Path(f"{out}.parts").exists()


# ------------------------------------------------------------------------------------ output hygiene

class _Tty:
    """A terminal-like stream that records what is written."""

    def __init__(self):
        self.text = ""

    def write(self, s):
        self.text += s

    def flush(self):
        pass

    def isatty(self):
        return True


def test_a_progress_line_is_ended_before_any_message(monkeypatch):
    """``... ETA 5 sghv: error:`` no more: the line rewritten in place on a terminal is ended before the
    error (and every other message of the command line)."""
    from ghv_casadi.core.progress import ProgressLine
    from ghv_casadi.interface import cli
    from ghv_casadi.scale.results import Progress
    tty = _Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    bar = Progress(10, "trims", stream=tty)
    bar.add(3)
    assert tty.text.startswith("\r  3/10 trims") and not tty.text.endswith("\n")
    cli._fail(False, 2, "error", "--x: bad")
    assert tty.text.endswith("\nghv: error: --x: bad\n") and "sghv" not in tty.text
    line = ProgressLine(tty)
    line.show("step 1")
    cli._say("ghv: warning: something")
    assert tty.text.endswith("step 1\x1b[K\nghv: warning: something\n")
    line.close()                       # already ended: no blank line
    assert tty.text.endswith("something\n")


def test_a_progress_line_in_a_log_is_one_line_an_update_at_most_every_two_seconds():
    import io

    from ghv_casadi.core.progress import ProgressLine
    log = io.StringIO()
    line = ProgressLine(log)
    for k in range(100):
        line.show(f"item {k}", final=k == 99)
    assert log.getvalue().splitlines() == ["item 0", "item 99"] and "\r" not in log.getvalue()


@pytest.mark.slow
def test_model_speaks_degrees_like_the_rest_of_the_command_line(capsys):
    assert main(["model", "--mach", "5", "--alt", "65000", "--alpha", "3", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["outputs"]["alpha"] == pytest.approx(3.0) and doc["units"]["alpha"] == "deg"
    assert doc["units"]["theta_dot"] == "deg/s" and doc["units"]["lift"] == "lbf"
    assert main(["model", "--mach", "5", "--alt", "65000", "--alpha", "3"]) == 0
    text = capsys.readouterr().out
    assert " rad " not in text and "rad/s" not in text
    row = next(ln for ln in text.splitlines() if ln.split()[:1] == ["alpha"])
    assert row.split()[1:3] == ["3", "deg"]


def test_a_full_disk_names_the_path(tmp_path, monkeypatch, capsys):
    """``cannot write: No space left on device`` named no path: the writer now always does."""
    import errno

    from ghv_casadi.core import files

    def full(fh_writer):
        def writer(fh):
            raise OSError(errno.ENOSPC, "No space left on device")
        return writer

    with pytest.raises(OSError) as e:
        files.atomic_write(tmp_path / "x.json", full(None))
    assert e.value.filename == str(tmp_path / "x.json") and e.value.errno == errno.ENOSPC
    assert not list(tmp_path.iterdir())

    def no_space(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.os, "replace", no_space)
    out = tmp_path / "e.json"
    assert main(["earth-effects", "--mach", "1,2", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"ghv: error: cannot write {out}: No space left on device"] and not list(tmp_path.iterdir())


def test_progress_is_events_any_caller_can_take():
    """The library never prints progress: it calls ``progress(ProgressEvent)`` (issue 22's one progress
    protocol), which the command line renders as the line above and a caller can collect."""
    import ghv_casadi as ghv
    from ghv_casadi.core.progress import ProgressEvent
    events = []
    problem = ghv.load_problem("shuttle_reentry.toml", {"intervals": 20})
    ghv.CollocationNLP(problem).solve(progress=events.append)
    its = [e for e in events if e.kind == "iteration"]
    assert its and all(isinstance(e, ProgressEvent) for e in events)
    assert [e.done for e in its] == list(range(0, 5 * len(its), 5)) and "objective" in its[0].data
    events.clear()
    ghv.distributed_sweep("ghv", {}, [4.0, 5.0, 6.0], qbars_psf=[1500.0], workers=1, chunk_size=1,
                          progress=events.append)
    items = [e for e in events if e.kind == "items"]
    assert [(e.done, e.total) for e in items] == [(1, 3), (2, 3), (3, 3)] and items[-1].final
