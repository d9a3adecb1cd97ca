"""Write the figures of docs/simulation.md (``python tools/make_simulation_figures.py``) and print the
numbers the page quotes."""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ghv_casadi as ghv  # noqa: E402
from ghv_casadi.analysis.earth_effects import earth_effects  # noqa: E402
from ghv_casadi.analysis.inputs import Doublet, Step  # noqa: E402
from ghv_casadi.interface import montecarlo_file, plots, scenario_file  # noqa: E402
from ghv_casadi.optimal_control.flight import fly_solution  # noqa: E402
from ghv_casadi.scale.flown import fly_dispersed  # noqa: E402
from ghv_casadi.units import DEG  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from test_simulation import _linear_response  # noqa: E402

docs = Path(__file__).resolve().parent.parent / "docs"
numbers = {}

# the reentry cases at 60 km, Mach 10
runs = {n: scenario_file.load(f"{n}.toml").run() for n in ("reentry_open_loop", "reentry_pitch_hold_pid",
                                                          "reentry_pitch_hold_ndi", "lifting_body_pid")}
fig, axes = plt.subplots(1, 4, figsize=(16, 3.4))
for n, s in runs.items():
    axes[0].plot(s.t, s.output("alpha") / DEG, lw=1.2, label=n)
    axes[1].plot(s.t, s.control("right_elevon") / DEG, lw=1.2)
    axes[2].plot(s.t, s.output("dynamic_pressure"), lw=1.2)
    axes[3].plot(s.t, s.state("altitude"), lw=1.2)
    sel = s.t >= 10
    numbers[n] = {"status": s.status, "stop_reason": s.stop_reason, "final_time_s": s.final_time_s,
                  "final_qbar_psf": float(s.output("dynamic_pressure")[-1]),
                  "final_altitude_ft": float(s.state("altitude")[-1]),
                  "elevon_range_deg": [float(s.control("right_elevon").min() / DEG),
                                       float(s.control("right_elevon").max() / DEG)]}
    if "alpha_command" in s.reported_names:
        mid = (s.t >= 30) & (s.t <= 80)
        numbers[n]["alpha_error_30_80s_deg"] = float(np.max(np.abs(s.output("alpha")[mid]
                                                                   - s.signal("alpha_command")[mid])) / DEG)
        numbers[n]["alpha_error_after_10s_deg"] = float(np.max(np.abs(s.output("alpha")[sel]
                                                                      - s.signal("alpha_command")[sel])) / DEG)
        numbers[n]["alpha_error_first_10s_deg"] = float(np.max(np.abs(s.output("alpha")[~sel]
                                                                       - s.signal("alpha_command")[~sel])) / DEG)
for ax, lab in zip(axes, ("alpha [deg]", "elevons [deg]", "dynamic pressure [psf]", "altitude [ft]")):
    ax.set_ylabel(lab)
    ax.set_xlabel("time [s]")
    ax.grid(alpha=0.3)
axes[0].axhline(12, color="r", ls=":", lw=0.8)
axes[0].legend(fontsize=7)
fig.suptitle("GHV at 60 km / Mach 10 (open loop, PID and dynamic-inversion alpha holds) and 50 km / Mach 15 (PID)",
             fontsize=10)
fig.tight_layout()
plots.save(fig, docs / "simulation_reentry.png")
plots.save(plots.simulation(runs["reentry_pitch_hold_ndi"], "reentry_pitch_hold_ndi.toml"),
           docs / "simulation_ndi_hold.png")

# Earth effects, Wang et al. Fig. 2
rows = earth_effects(np.arange(0, 25.01, 0.5), [30000 / 0.3048, 40000 / 0.3048, 50000 / 0.3048, 60000 / 0.3048])
plots.save(plots.earth_effects(rows), docs / "earth_effects.png")

# linear vs nonlinear at Mach 5, 65,000 ft
m = ghv.ghv_model("flat")
r = ghv.solve_trim(m, ghv.trim(m, "level", mach=5.0, altitude_ft=65000.0))
lin = ghv.linearize(r, states=["airspeed", "altitude", "alpha", "theta", "q", "beta", "phi", "p", "r", "weight"])
T = 3.0
base = ghv.simulate(m, r.x, r.u, T, 0.01)
cases = []
for label, inp, name, f, unit in (
        ("0.01 deg elevon doublet", {c: Doublet(0.01 * DEG, 0.5, 0.5) for c in ("right_elevon", "left_elevon")},
         "alpha", 1 / DEG, "alpha change [deg]"),
        ("1 deg elevon doublet", {c: Doublet(1 * DEG, 0.5, 0.5) for c in ("right_elevon", "left_elevon")},
         "alpha", 1 / DEG, "alpha change [deg]"),
        ("+0.5 throttle step", {"throttle": Step(0.5, 0.5)}, "altitude", 1.0, "altitude change [ft]")):
    sim = ghv.simulate(m, r.x, r.u, T, 0.01, inputs=inp)
    nl = (sim.signal(name) - base.signal(name)) * f
    li = _linear_response(lin, inp, T)[:, lin.state_names.index(name)] * f
    cases.append((label, sim.t, nl, li, unit))
    numbers[f"linear_vs_nonlinear {label}"] = float(np.max(np.abs(nl - li)) / np.max(np.abs(li)))
plots.save(plots.linear_vs_nonlinear(cases), docs / "linear_vs_nonlinear.png")
numbers["m5_open_loop_eigenvalues"] = [[float(e.real), float(e.imag)] for e in np.linalg.eigvals(lin.A)]

# the optimal trajectories flown in 6-DOF
for name in ("reentry.toml", "ascent.toml", "ascent_flyable.toml"):
    sol = ghv.run(ghv.load_problem(name)).solution
    pm = sol.phases[0].model
    m6 = ghv.vehicle("ghv", eom="spherical", propulsion={"model": pm.info.get("propulsion_model", "keshmiri")})
    chk = fly_solution(sol, m6)
    numbers[f"flown {name}"] = chk.summary()
    plots.save(plots.flight_check(chk, name), docs / f"flown_{name.replace('.toml', '')}.png")

# the plans with guidance margins flown by the path-tracking guidance (their flight files' settings)
for name, schedule in (("ascent_guided.toml", "time"), ("reentry_guided.toml", "energy"),
                       ("ascent_full_guided.toml", "energy")):
    sol = ghv.run(ghv.load_problem(name)).solution
    chk = fly_solution(sol, ghv.flight_model_for(sol.phases[0].model), guidance="tvlqr", schedule=schedule)
    numbers[f"flown {name} (guided, {schedule})"] = chk.summary()
    plots.save(plots.flight_check(chk, f"{name} flown with the TV-LQR guidance ({schedule} schedule)"),
               docs / f"flown_{name.replace('.toml', '')}.png")

# the dispersed glide: the spread of the first 20 flights of montecarlo_flown_reentry.toml around its plan
mc = montecarlo_file.load("montecarlo_flown_reentry.toml")
glide = ghv.run(ghv.load_problem(mc.problem)).solution
m6 = ghv.flight_model_for(glide.phases[0].model)
paced = {"schedule": mc.flight["schedule"], "altitude": mc.flight["altitude"]}
nominal = fly_solution(glide, m6, guidance="tvlqr", **paced)
flights = fly_dispersed(glide, m6, mc.dispersions, 20, mc.seed, traces=True, **paced)
numbers["dispersed reentry_guided.toml (20)"] = {"completed": flights.fraction_completed,
                                                 "succeeded": flights.fraction_succeeded}
q_max = min(hi for ph in glide.problem.phases for n, (lo, hi) in ph.path.items() if n == "dynamic_pressure")
plots.save(plots.flown_spread(flights, nominal, (q_max,), "reentry_guided.toml flown by 20 dispersed vehicles"),
           docs / "flown_spread_reentry.png")

print(json.dumps(numbers, indent=1, default=str))
