"""Write the notebooks in notebooks/ from the cell sources below (``python tools/make_notebooks.py``).

The notebooks are kept as plain code so that they stay reviewable; tests/test_notebooks.py executes
every code cell.
"""
import json
from pathlib import Path

NOTEBOOKS = {
    "model_overview.ipynb": [
        ("markdown", "# The GHV model at a glance\n\nCoefficient maps vs Mach and angle of attack, thrust and "
                     "specific impulse vs Mach, mass properties vs weight. Everything here is evaluated from "
                     "the same CasADi graphs the trim and trajectory tools use."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "from ghv_casadi import DEG\nprint(ghv.__version__)\n"
                 "model = ghv.ghv_model('flat')\nvehicle = model.vehicle     # the GHV's aero, engine and mass models"),
        ("markdown", "## Aerodynamic coefficients\n\nThe three Keshmiri regimes are blended over the grey Mach "
                     "windows (C2). The control-increment residuals are removed by default; the second "
                     "figure shows the pitching moment with them kept, where the rudder fit's Mach-only "
                     "terms push C_m up at high Mach."),
        ("code", "fig = ghv.plots.aero_maps(vehicle.aero)"),
        ("code", "keep = ghv.ghv_model('flat', aero_options=ghv.AeroOptions(control_residuals='keep')).vehicle.aero\n"
                 "fig = ghv.plots.aero_maps(keep)"),
        ("markdown", "A coefficient map over Mach and alpha (C_L / C_D) shows where the vehicle flies "
                     "efficiently:"),
        ("code", "aero = vehicle.aero\nmach = np.linspace(0.5, 24, 120)\nalpha = np.linspace(-1, 12, 53)\n"
                 "M, A = np.meshgrid(mach, alpha)\nF = aero.function.map(M.size)\n"
                 "out = F(M.ravel()[None, :], A.ravel()[None, :] * DEG, 0, 0, 0, 0, 0, 0, 0)\n"
                 "LD = (np.asarray(out[0]) / np.asarray(out[1])).reshape(M.shape)\n"
                 "fig, ax = plt.subplots(figsize=(8, 4))\ncs = ax.contourf(M, A, LD, levels=np.linspace(-2, 8, 21))\n"
                 "fig.colorbar(cs, label='L/D')\nax.set_xscale('log'); ax.set_xlabel('Mach'); ax.set_ylabel('alpha [deg]')\n"
                 "assert np.all(np.isfinite(LD))"),
        ("markdown", "## Propulsion\n\nTurbojet below Mach 2, ramjet to Mach 4, rocket above, blended over "
                     "the grey windows; fuel flow is thrust over the NASA TM-102610 Fig. 35 specific impulse."),
        ("code", "fig = ghv.plots.propulsion_curves(vehicle.engine)"),
        ("markdown", "## Mass properties\n\nSmooth fits through the NASA TM-102610 Fig. 33 readings."),
        ("code", "fig = ghv.plots.mass_properties(vehicle.mass)"),
        ("markdown", "## One evaluation of the 6-DOF model"),
        ("code", "print(model)\n"
                 "x = model.state({'u': 4830.0, 'w': 169.0, 'q0': np.cos(0.0175), 'q2': np.sin(0.0175),\n"
                 "                 'altitude': 65000.0, 'weight': 250000.0})\n"
                 "u = model.control({'throttle': 0.4, 'right_elevon': -0.1, 'left_elevon': -0.1})\n"
                 "res = model.evaluate(x, u)\n"
                 "for name in ('mach', 'dynamic_pressure', 'lift', 'drag', 'thrust', 'fuel_flow', 'pitch_moment'):\n"
                 "    print(f\"{name:<18} {res['y'][name]:12.5g} {model.outputs[name].unit}\")"),
    ],
    "trim_and_linear_models.ipynb": [
        ("markdown", "# Trim, linear models and their use in python-control\n\nEach trim is one NLP solved by "
                     "IPOPT; each linear model is an exact AD Jacobian in the flight-mechanics coordinates of "
                     "Keshmiri et al., AIAA 2006-6694 (Vt, altitude, alpha, theta, q, beta, phi, p, r)."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "model = ghv.ghv_model('flat')"),
        ("markdown", "## One trim and its report"),
        ("code", "r = ghv.solve_trim(model, ghv.trim_spec(model, 'level', mach=5.0, altitude_ft=65000.0))\n"
                 "print(ghv.trim_report(r))"),
        ("markdown", "## Trims along the dynamic-pressure corridor (Keshmiri et al., AIAA 2006-8087, Figs. 4-8)\n\n"
                     "Along constant q-bar "
                     "lines; points without a trim say why (CSV column `reason`)."),
        ("code", "lines = ghv.sweep(model, np.arange(2.0, 16.01, 1.0), qbars_psf=[1000.0, 1500.0, 2260.0])\n"
                 "print(lines.trimmed, 'of', len(lines.rows), 'trimmed')\nfig = ghv.plots.sweep_trim_lines(lines)"),
        ("markdown", "## Eigenvalues vs Mach\n\nThe short period splits into a stable and an unstable real root: "
                     "with the c.g. aft of the moment reference the vehicle is statically unstable in pitch."),
        ("code", "ok = [res for res in lines.results if res.success and abs(res.output('dynamic_pressure') - 1500) < 1]\n"
                 "fig = ghv.plots.eigenvalues_vs_mach(ok)\nprint(ghv.modes_table(ghv.modes(ghv.linearize(ok[3]))))"),
        ("markdown", "## An LTI export and its use in python-control\n\nThe `.mat` file carries the names and "
                     "units; MATLAB/Octave read it with `load`, python-control through scipy."),
        ("code", "import tempfile, os, scipy.io as sio\nimport control\n"
                 "lin = ghv.linearize(r)\npath = os.path.join(tempfile.mkdtemp(), 'ghv_m5.mat')\nghv.save_mat(lin, path)\n"
                 "d = sio.loadmat(path, simplify_cells=True)\n"
                 "sys = control.ss(d['A'], d['B'], d['C'], d['D'], states=list(d['StateName']),\n"
                 "                 inputs=list(d['InputName']), outputs=list(d['OutputName']))\n"
                 "print(sys.state_labels)\nprint(np.round(control.poles(sys), 4))"),
        ("markdown", "Step response of alpha to a 1-degree step of both elevons (longitudinal model, 3 s; it "
                     "diverges: the open-loop short period is unstable)."),
        ("code", "lon = lin.partition('longitudinal')\n"
                 "s = control.ss(lon.A, lon.B, lon.C, lon.D, states=lon.state_names, inputs=lon.input_names,\n"
                 "               outputs=lon.output_names)\n"
                 "t = np.linspace(0, 3, 301)\nu = np.zeros((len(lon.input_names), t.size))\n"
                 "u[lon.input_names.index('right_elevon')] = u[lon.input_names.index('left_elevon')] = np.radians(1)\n"
                 "resp = control.forced_response(s, t, u)\n"
                 "fig, ax = plt.subplots()\nax.plot(t, np.degrees(resp.outputs[lon.output_names.index('alpha')]))\n"
                 "ax.set_xlabel('t [s]'); ax.set_ylabel('alpha deviation [deg]'); ax.grid(alpha=0.3)"),
    ],
    "shuttle_reentry.ipynb": [
        ("markdown", "# The Betts shuttle reentry benchmark\n\nMaximum crossrange (Betts 2010, Example 6.1): "
                     "published optimum 34.1412 deg at t_f = 2008.59 s. Solved from the problem file "
                     "`ocp/shuttle_reentry.toml` with each transcription."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "path = 'shuttle_reentry.toml'      # a built-in problem file, by name"),
        ("code", "results = {}\nfor tr, n in (('hermite_simpson', 100), ('radau', 30), ('trapezoidal', 100)):\n"
                 "    s = ghv.CollocationNLP(ghv.load_problem(path, {'transcription': tr, 'intervals': n})).solve()\n"
                 "    results[tr] = s\n"
                 "    print(f'{tr:<16} theta(tf) = {np.degrees(s.objective):.5f} deg, tf = {s.final_time_s:.3f} s, '\n"
                 "          f'{s.iterations} iterations, {s.solve_wall_s:.2f} s')"),
        ("markdown", "The trapezoidal rule is second order; mesh refinement driven by the interval error closes "
                     "the gap:"),
        ("code", "s, rounds = ghv.refine_mesh(ghv.load_problem(path, {'transcription': 'trapezoidal', 'intervals': 100}),\n"
                 "                            results['trapezoidal'], tol=1e-4)\n"
                 "for r in rounds:\n    print(r.intervals, f'{r.max_error:.2e}', f'{np.degrees(r.objective):.5f} deg')"),
        ("code", "fig = ghv.plots.solution(results['hermite_simpson'])"),
        ("markdown", "The optimal controls, integrated forward (RK4), against the collocated states:"),
        ("code", "runs, worst = results['hermite_simpson'].simulate()\nt, xc, xs = runs[0]\n"
                 "fig, ax = plt.subplots()\nax.plot(t, xc[0] / 1e3, label='collocated')\n"
                 "ax.plot(t, xs[0] / 1e3, '--', label='simulated')\nax.set_xlabel('t [s]'); ax.set_ylabel('altitude [1000 ft]')\n"
                 "ax.legend(); print('max scaled deviation', worst)"),
        ("markdown", "With the heating rate limited to 70 BTU/(ft^2 s) (the same file format, a `[path]` table):"),
        ("code", "h = ghv.CollocationNLP(ghv.load_problem('shuttle_reentry_heating.toml')).solve()\n"
                 "print(f'theta(tf) = {np.degrees(h.objective):.4f} deg, tf = {h.final_time_s:.1f} s')\n"
                 "t, x, u, y = h.phases[0].dense()\nt0, x0, u0, y0 = results['hermite_simpson'].phases[0].dense()\n"
                 "k = h.phases[0].model.outputs.index('heating_rate')\nfig, ax = plt.subplots()\n"
                 "ax.plot(t0, y0[k], label='no limit'); ax.plot(t, y[k], label='q <= 70')\n"
                 "ax.set_xlabel('t [s]'); ax.set_ylabel('heating rate [BTU/(ft^2 s)]'); ax.legend()"),
    ],
    "ghv_reentry.ipynb": [
        ("markdown", "# GHV reentry glide, pitch trimmed at every node\n\n`ocp/reentry.toml`: unpowered glide from "
                     "Mach 10 at 180,000 ft to Mach 3 at 80,000 ft, maximum downrange, on the rotating spherical Earth, "
                     "with q-bar <= 2260 psf, heating <= 120 BTU/(ft^2 s), load factor <= 3 and pitch trim "
                     "(Cm_cg = 0 with |elevon| <= 20 deg) at every collocation point. The c.g. is 4 ft forward of the "
                     "TM Fig. 33 schedule (the file's `[parameters]`): with the schedule's c.g. only alpha <= 2.5 deg "
                     "trims at Mach 10 and the glide cannot pull out of its first dive within the limits. The same "
                     "glide without the trim constraint (`ocp/reentry_untrimmed.toml`, from 60 km, heating <= 60) is "
                     "shown for comparison."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "r = ghv.run(ghv.load_problem('reentry.toml'))   # solve, then refine the mesh to 1e-3\n"
                 "s = r.solution\nfor k in r.rounds:\n    print('mesh', k.intervals, f'max interval error {k.max_error:.1e}')\n"
                 "print(s.status, f'downrange {np.degrees(s.objective):.2f} deg of longitude, t_f = {s.final_time_s:.0f} s')"),
        ("code", "fig = ghv.plots.solution(s)"),
        ("markdown", "Path constraints, the trim (elevon and Cm_cg) and the forward simulation of the optimal controls:"),
        ("code", "fig, axes = plt.subplots(1, 4, figsize=(15, 3.2))\n"
                 "for ps in s.phases:\n    t, x, u, y = ps.dense()\n    m = ps.model\n"
                 "    for ax, name, lim in zip(axes, ('dynamic_pressure', 'heating_rate', 'load_factor'), (2260, 120, 3)):\n"
                 "        ax.plot(t, y[m.outputs.index(name)], label=ps.phase.name); ax.axhline(lim, color='r', ls='--')\n"
                 "        ax.set_title(f'{name} [{m.outputs[name].unit}]', fontsize=9); ax.set_xlabel('t [s]')\n"
                 "    axes[3].plot(y[m.outputs.index('mach')], np.degrees(u[m.controls.index('elevon')]), label=ps.phase.name)\n"
                 "axes[3].axhline(-20, color='r', ls='--'); axes[3].set_xlabel('Mach'); axes[3].invert_xaxis()\n"
                 "axes[3].set_title('trim elevon [deg]', fontsize=9); axes[0].legend(fontsize=8)\n"
                 "runs, worst = s.simulate()\nprint('max scaled deviation of the simulation from the collocation:', worst)"),
        ("markdown", "What trimming costs: the untrimmed glide flies higher angles of attack than the elevons can "
                     "hold. Its Cm_cg with the elevons as flown, against the trimmed solution's:"),
        ("code", "u_r = ghv.run(ghv.load_problem('reentry_untrimmed.toml')).solution\n"
                 "print(f'untrimmed: {np.degrees(u_r.objective):.2f} deg downrange; trimmed: {np.degrees(s.objective):.2f} deg')\n"
                 "fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 3.2))\n"
                 "for sol, lab in ((u_r, 'untrimmed'), (s, 'trimmed')):\n    for ps in sol.phases:\n"
                 "        t, x, u, y = ps.dense(); m = ps.model; mach = y[m.outputs.index('mach')]\n"
                 "        a1.plot(mach, np.degrees(u[m.controls.index('alpha')]), label=f'{lab} {ps.phase.name}')\n"
                 "        a2.plot(mach, y[m.outputs.index('Cm_cg')], label=f'{lab} {ps.phase.name}')\n"
                 "for ax, title in ((a1, 'alpha [deg]'), (a2, 'Cm about the c.g.')):\n"
                 "    ax.set_xlabel('Mach'); ax.invert_xaxis(); ax.set_title(title, fontsize=9); ax.legend(fontsize=7)"),
    ],
    "ghv_ascent.ipynb": [
        ("markdown", "# GHV ascent through the dynamic-pressure corridor, minimum fuel\n\n`ocp/ascent.toml`: from the "
                     "corridor entry (Mach 2 at 45,000 ft, 290,000 lb) to level flight at Mach >= 12 above 100,000 ft, "
                     "500 <= q-bar <= 2260 psf and pitch trim at every node, one phase per engine cycle (ramjet, "
                     "rocket) with a free switching time, on the default Keshmiri engine (its rocket on LOX/LH2 "
                     "above Mach 4). The whole ascent from the runway, on the NASA TM-102610 engine deck, is in "
                     "`ghv_mission.ipynb`; the last section here shows why the Keshmiri turbojet cannot fly it."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "r = ghv.run(ghv.load_problem('ascent.toml'))\ns = r.solution\nfs = s.final_state()\n"
                 "print(s.status, f'fuel used {290000 - fs[\"weight\"]:.0f} lb in {s.final_time_s:.1f} s')\n"
                 "for ps in s.phases:\n    t, x, u, y = ps.dense(); m = ps.model\n"
                 "    print(f'{ps.phase.name:7s} Mach {y[m.outputs.index(\"mach\")][0]:.2f} -> {y[m.outputs.index(\"mach\")][-1]:.2f}, '\n"
                 "          f't = {t[0]:.1f} -> {t[-1]:.1f} s')"),
        ("markdown", "Altitude vs Mach over the corridor lines and the lines of constant freestream mass flow "
                     "per unit area (Keshmiri et al., AIAA 2006-8087, Fig. 3); the engine mode windows are shaded:"),
        ("code", "fig = ghv.plots.ascent_envelope([s])"),
        ("code", "fig = ghv.plots.solution(s)"),
        ("markdown", "Trim along the ascent (the elevon that zeroes Cm_cg) and the fuel flow:"),
        ("code", "fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 3.2))\nfor ps in s.phases:\n"
                 "    t, x, u, y = ps.dense(); m = ps.model; mach = y[m.outputs.index('mach')]\n"
                 "    a1.plot(mach, np.degrees(u[m.controls.index('elevon')]), label=ps.phase.name)\n"
                 "    a2.plot(mach, y[m.outputs.index('fuel_flow')], label=ps.phase.name)\n"
                 "a1.axhline(-20, color='r', ls='--'); a1.set_title('trim elevon [deg]', fontsize=9)\n"
                 "a2.set_title('fuel flow [lb/s]', fontsize=9)\nfor ax in (a1, a2):\n    ax.set_xlabel('Mach'); ax.legend(fontsize=8)"),
        ("markdown", "## Why the Keshmiri turbojet cannot start the ascent\n\nThe specific excess power P_s = (m dV/dt) V / W "
                     "in level flight at full throttle (`ghv.excess_power_map`), at 290,000 lb: between Mach 1.2 and "
                     "1.75 it is negative at every altitude (and from Mach 1.5 even the best angle of attack leaves T cos(alpha) "
                     "- D < 0 up to 50,000 ft): the energy height can only fall there (the turbojet polynomial loses "
                     "thrust with altitude faster than the drag falls). (With the K05 fits alone no elevon setting "
                     "trimmed the vehicle at Mach 1.05-1.1 either; the TM canard, elevons and drag rise now do.)"),
        ("code", "m = ghv.model('ghv_point_mass')\nmachs = np.linspace(0.7, 3.0, 24); alts = np.arange(0, 70001, 5000.0)\n"
                 "ps = ghv.excess_power_map(m, machs, alts, 290000)\nfig, ax = plt.subplots(figsize=(7, 4))\n"
                 "c = ax.contourf(machs, alts / 1e3, ps, levels=np.arange(-1000, 501, 100), cmap='RdBu', extend='both')\n"
                 "ax.contour(machs, alts / 1e3, ps, levels=[0], colors='k')\nfig.colorbar(c, label='P_s [ft/s]')\n"
                 "ax.set_xlabel('Mach'); ax.set_ylabel('altitude [1000 ft]'); ax.set_title('specific excess power, 290,000 lb (black: 0)', fontsize=9)\n"
                 "print('best P_s over altitude, Mach 1.2-1.75:', np.nanmax(ps[:, (machs >= 1.2) & (machs <= 1.75)], axis=0).round(0))"),
    ],
    "ghv_mission.ipynb": [
        ("markdown", "# The GHV mission: two engines, the canard, the ascent from the runway\n\n"
                     "The engine models (`keshmiri`: turbojet, ramjet, LOX/LH2 rocket; `tm102610`: the NASA "
                     "hydrogen engine deck), the whole ascent from lift-off on the TM deck (`ocp/ascent_full.toml`), "
                     "and the energy and rocket-equation checks of every fuel figure (`ghv_casadi.analysis.budget`). "
                     "See `docs/mission.md`."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "from ghv_casadi import trajectory_budget\n"
                 "from ghv_casadi import HYDROGEN_LHV_BTU_PER_LBM\n"
                 "kesh = ghv.model('ghv_point_mass').vehicle.engine\n"
                 "tm = ghv.model('ghv_point_mass', propulsion={'model': 'tm102610'}).vehicle.engine\n"
                 "for eng in (kesh, tm):\n"
                 "    fig = ghv.plots.propulsion_curves(eng, qbar_psf=(500, 1000, 2260), mach_max=24)"),
        ("markdown", "Thrust and Isp along the corridor's lines. From Mach 4 the Keshmiri rocket burns at "
                     "366-452 s, the TM air-breather at 1,200-3,600 s: a threefold difference in propellant."),
        ("code", "def budget(sol):\n"
                 "    for b in trajectory_budget(sol, HYDROGEN_LHV_BTU_PER_LBM):\n"
                 "        print(f'  {b.phase:10s} {b.propellant_lbf:9.0f} lb (LOX {b.oxidiser_lbf:7.0f})  '\n"
                 "              f'Isp_eff {b.effective_isp_s:7.1f} s (max {b.max_isp_s:7.1f})  '\n"
                 "              f'dv {b.ideal_delta_v_ft_s:6.0f} <= {b.rocket_equation_delta_v_ft_s:6.0f} ft/s  '\n"
                 "              f'efficiency {b.efficiency:.3f}')\n"
                 "corridor = {}\n"
                 "for name in ('keshmiri', 'tm102610'):\n"
                 "    s = ghv.run(ghv.load_problem('ascent.toml', options={'propulsion': {'model': name}})).solution\n"
                 "    corridor[name] = s\n"
                 "    print(name, s.status, f'{s.summary()[\"fuel_used_lbf\"]:.0f} lb in {s.final_time_s:.1f} s')\n"
                 "    budget(s)"),
        ("markdown", "## The whole ascent from lift-off (TM-102610 engine)\n\nLift-off at Mach 0.45 at sea level "
                     "and 300,000 lb (the lowest speed that trims there), subsonic with the canard, through the "
                     "transonic pass, then the corridor to Mach 12 above 100,000 ft; pitch trim at every node."),
        ("code", "full = ghv.run(ghv.load_problem('ascent_full.toml')).solution\n"
                 "print(full.status, f'{full.summary()[\"fuel_used_lbf\"]:.0f} lb in {full.final_time_s:.1f} s')\n"
                 "budget(full)\n"
                 "fig = ghv.plots.ascent_envelope([full], highlight_controls=('canard',))"),
        ("code", "fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(14, 3.2))\nfor ps in full.phases:\n"
                 "    t, x, u, y = ps.dense(); m = ps.model; mach = y[m.outputs.index('mach')]\n"
                 "    a1.plot(mach, np.degrees(u[m.controls.index('canard')]), label=ps.phase.name)\n"
                 "    a2.plot(mach, np.degrees(u[m.controls.index('elevon')]), label=ps.phase.name)\n"
                 "    a3.plot(mach, u[m.controls.index('throttle')], label=ps.phase.name)\n"
                 "for ax, title in ((a1, 'canard [deg]'), (a2, 'elevon [deg]'), (a3, 'equivalence ratio')):\n"
                 "    ax.set_xscale('log'); ax.set_xlabel('Mach'); ax.set_title(title, fontsize=9); ax.legend(fontsize=7)"),
        ("markdown", '## Towards orbit (`ocp/orbit.toml`)\n'
                     '\n'
                     'From the top of the ascent (Mach 12, 102,000 ft, 243,000 lb) the LOX/LH2 rocket burns down'
                     ' to the landing weight, maximum orbital energy at burnout. The rocket equation first: a 10'
                     '0-nmi circular orbit is out of reach, so the problem asks for the closest state.'),
        ("code", 'orbit, earth = ghv.orbit, ghv.SphericalEarth()\n'
                     "m = ghv.model('ghv_point_mass')\n"
                     'v_in = m.evaluate(m.vehicle.state_at(m, 12.0, 102000.0, weight_lbf=243000.0), m.control({}'
                     "))['y']['inertial_velocity']\n"
                     'reach = orbit.circular_orbit_reach(102000.0, v_in, 100 * 6076.115, earth, m.vehicle.engine'
                     '.rocket.isp_vacuum_s,\n'
                     '                                   243000.0, 145000.0)\n'
                     'print(f"Hohmann to 100 nmi {reach[\'delta_v_needed_ft_s\']:,.0f} ft/s; rocket equation {reac'
                     'h[\'delta_v_available_ft_s\']:,.0f} ft/s; "\n'
                     '      f"burnout weight needed {reach[\'burnout_weight_needed_lbf\']:,.0f} lb")\n'
                     "burn = ghv.run(ghv.load_problem('orbit.toml')).solution\n"
                     "end = burn.summary()['phases'][0]['orbit_end']\n"
                     'print(burn.status, f"orbital energy {end[\'orbital_energy_ft2_s2\']:.4e} ft^2/s^2 (100-nmi o'
                     'rbit {-earth.mu_ft3_s2 / (2 * (earth.radius_ft + 607611.5)):.4e}), "\n'
                     '      f"perigee {end[\'perigee_altitude_ft\']:,.0f} ft: suborbital")\n'
                     "assert burn.converged and not reach['reachable'] and end['perigee_altitude_ft'] < 0\n"
                     'fig = ghv.plots.solution(burn)'),
        ("markdown", "## Back down: the glide from the top of the ascent to the approach\n\n"
                     "Unpowered from Mach 12 at 102,000 ft with the 243,000 lb left to Mach 0.3-0.5 at 5,000-20,000 ft, "
                     "maximum downrange, trimmed at every node, mesh refined to 1e-3 (`ocp/reentry_full.toml`; "
                     "the control-rate penalty of the file keeps the subsonic bank from chattering)."),
        ("code", "glide = ghv.run(ghv.load_problem('reentry_full.toml'))\n"
                 "g = glide.solution\n"
                 "print(g.status, f'{np.degrees(g.objective):.2f} deg of longitude in {g.final_time_s:.0f} s, '\n"
                 "      f'mesh error {glide.max_error:.1e}')\n"
                 "assert g.converged and glide.max_error <= 1e-3\n"
                 "fig = ghv.plots.ascent_envelope([full, g], labels=['ascent', 'glide'], highlight_controls=('canard',))"),
    ],
    "aero_database_fitting.ipynb": [
        ("markdown", "# Aerodynamic tables to a model: merge, fit, fly\n\n"
                     "Two hand-made sources merged by priority, the whole K05 database refitted by least squares "
                     "(published structure and automatic order selection), and the fitted file trimmed like the "
                     "built-in set (`ghv_casadi.vehicles.ghv.aero_database`, `.fitting`). See `docs/aero_fitting.md`."),
        ("code", "import json, tempfile, pathlib\nimport numpy as np\nimport matplotlib.pyplot as plt\n"
                 "import ghv_casadi as ghv\n"
                 "from ghv_casadi import AeroTables, Points, merge, coverage, tables_from_polynomials\n"
                 "from ghv_casadi import fit_tables\n"
                 "tabs = tables_from_polynomials()\n"
                 "print(len(tabs.points), 'tables,', len(tabs), 'points')"),
        ("markdown", "## Merging: a wind tunnel over a CFD table\n\nThe wind tunnel (best) covers alpha 0-6 deg "
                     "at Mach 6 and 10; the CFD (here: the K05 values) fills the rest."),
        ("code", "key = ('hypersonic', 'CL', 'basic')\ncfd = tables_from_polynomials(regimes=('hypersonic',), source='cfd')\n"
                 "p = cfd.points[key]\nsel = (p.alpha_deg <= 6) & np.isin(p.mach, [6.0, 10.0])\n"
                 "wt = AeroTables({key: Points(p.mach[sel], p.alpha_deg[sel], p.deflection_deg[sel], p.value[sel] * 1.02,\n"
                 "                             ['wind_tunnel'] * int(sel.sum()))}, 'wind tunnel')\n"
                 "merged = merge([cfd, wt], ['wind_tunnel', 'cfd'])\n"
                 "print({s: merged.points[key].source.count(s) for s in ('wind_tunnel', 'cfd')})\n"
                 "fig = ghv.plots.coverage(coverage(AeroTables({key: merged.points[key]}, 'merged')))"),
        ("markdown", "## Fitting the whole database"),
        ("code", "for select in ('published', 'cv'):\n"
                 "    doc, reps = fit_tables(tabs, select)\n"
                 "    print(select, 'max rms', max(r.rms for r in reps), 'orders', sorted({r.order for r in reps}))\n"
                 "from ghv_casadi import AeroFit\n"
                 "fig = ghv.plots.fit_residuals(AeroFit(doc, reps, tabs).residuals('CL'), 'CL')"),
        ("markdown", "## The fitted file flies\n\nThe published-structure refit, trimmed at Mach 6, 80,000 ft "
                     "against the built-in set."),
        ("code", "doc, reps = fit_tables(tabs, 'published')\n"
                 "path = pathlib.Path(tempfile.mkdtemp()) / 'refit.json'\npath.write_text(json.dumps(doc))\n"
                 "for m in (ghv.ghv_model('flat'), ghv.model('ghv', aero=f'file:{path}')):\n"
                 "    r = ghv.solve_trim(m, ghv.trim_spec(m, 'level', mach=6.0, altitude_ft=80000.0))\n"
                 "    print(m.info['aero_kind'], f\"alpha = {np.degrees(r.output('alpha')):.8f} deg\")"),
    ],
    "simulation_and_control.ipynb": [
        ("markdown", "# Simulation and flight control\n\n"
                     "The 6-DOF GHV flown open and closed loop (`ghv_casadi.analysis.simulate`, `ghv_casadi.control`): "
                     "the 60-km reentry cases of Wang, Liu & Li (APISAT 2014), the exact linear model against the "
                     "nonlinear vehicle at Mach 5, 65,000 ft (Keshmiri et al., AIAA 2006-6694), the Earth-effect "
                     "ratios, and an optimal ascent flown in 6-DOF. See `docs/simulation.md`."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "from ghv_casadi import load_scenario\n"
                 "from ghv_casadi import Doublet\n"
                 "from ghv_casadi import earth_effects\n"
                 "from ghv_casadi import LQR, design_lqr\n"
                 "from ghv_casadi import DEG\n"
                 "runs = {n: load_scenario(n + '.toml').run() for n in\n"
                 "        ('reentry_open_loop', 'reentry_pitch_hold_pid', 'reentry_pitch_hold_ndi')}\n"
                 "for n, s in runs.items():\n"
                 "    print(f'{n:24s} {s.status:9s} t = {s.final_time_s:6.2f} s  {s.stop_reason or \"\"}')"),
        ("code", "fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(14, 3.3))\n"
                 "for n, s in runs.items():\n"
                 "    a1.plot(s.t, s.output('alpha') / DEG, label=n)\n"
                 "    a2.plot(s.t, s.control('right_elevon') / DEG)\n"
                 "    a3.plot(s.t, s.output('dynamic_pressure'))\n"
                 "a1.set_ylabel('alpha [deg]'); a2.set_ylabel('elevons [deg]'); a3.set_ylabel('dynamic pressure [psf]')\n"
                 "for ax in (a1, a2, a3): ax.set_xlabel('time [s]')\n"
                 "a1.legend(fontsize=7)"),
        ("markdown", "## LQR on the exact linear model at Mach 5, 65,000 ft\n\n"
                     "The airframe is unstable there (a real pole near +1.9 1/s). An LQR on the longitudinal states "
                     "with the pitch axis and the throttle; the closed loop absorbs a 1-deg elevon doublet that "
                     "drives the open loop out of the aerodynamic data."),
        ("code", "m = ghv.ghv_model('flat')\n"
                 "r = ghv.solve_trim(m, ghv.trim_spec(m, 'level', mach=5.0, altitude_ft=65000.0))\n"
                 "lin = ghv.linearize(r)\n"
                 "d = design_lqr(lin, ['airspeed', 'alpha', 'theta', 'q', 'altitude'], ['pitch', 'throttle'],\n"
                 "               [1e-4, 100, 100, 10, 1e-6], [10, 1], m)\n"
                 "print('closed-loop eigenvalues', np.round(d.eigenvalues, 3))\n"
                 "kick = {c: Doublet(1 * DEG, 0.5, 0.5) for c in ('right_elevon', 'left_elevon')}\n"
                 "free = ghv.simulate(m, r.x, r.u, 10.0, 0.01, inputs=kick, validity=True)\n"
                 "held = ghv.simulate(m, r.x, r.u, 10.0, 0.01, inputs=kick, controllers=[LQR(d)], actuators=None)\n"
                 "print('open loop:', free.status, free.stop_reason)\n"
                 "plt.figure(figsize=(6, 3)); plt.plot(free.t, free.output('alpha') / DEG, label='open loop')\n"
                 "plt.plot(held.t, held.output('alpha') / DEG, label='LQR'); plt.ylabel('alpha [deg]'); plt.legend()"),
        ("markdown", "## The Earth effects (Wang, Liu & Li, Fig. 2)"),
        ("code", "rows = earth_effects(np.arange(0, 25.5, 0.5), [v / 0.3048 for v in (30e3, 40e3, 50e3, 60e3)])\n"
                 "fig = ghv.plots.earth_effects(rows)"),
        ("markdown", "## An optimal ascent flown in 6-DOF\n\n`ocp/ascent_flyable.toml` (the corridor ascent with "
                     "its planned elevons within +-14 deg) flown by the rotating-Earth 6-DOF with a dynamic-inversion "
                     "alpha hold and the lateral SAS."),
        ("code", "from ghv_casadi import fly_solution\n"
                 "sol = ghv.run(ghv.load_problem('ascent_flyable.toml')).solution\n"
                 "chk = fly_solution(sol, ghv.model('ghv', eom='spherical'))\n"
                 "print(chk.summary()['status'], chk.summary()['max_deviation'])\n"
                 "fig = ghv.plots.flight_check(chk, 'ascent_flyable.toml')"),
        ("markdown", "## Path-tracking guidance, and the plan flown by dispersed vehicles\n\n"
                     "`ocp/ascent_guided.toml` (the same ascent planned with dynamic-pressure margins inside the corridor "
                     "and for 15 % more supersonic drag than the vehicle has) flown "
                     "with the TV-LQR guidance, its plan clock paced by the vehicle's energy and its altitude loop "
                     "on the air density; then by a few vehicles drawn from "
                     "`scenarios/montecarlo_flown_ascent.toml`'s dispersions (aerodynamics, density, weight, wind, "
                     "errors of the start). The whole study runs on Dask: `ghv montecarlo "
                     "montecarlo_flown_ascent.toml` (docs/simulation.md)."),
        ("code", "from ghv_casadi import PlanFlight, fly_dispersed, load_montecarlo\n"
                 "sol = ghv.run(ghv.load_problem('ascent_guided.toml')).solution\n"
                 "m6 = ghv.flight_model_for(sol.phases[0].model)\n"
                 "paced = dict(guidance='tvlqr', schedule='energy', altitude='density')\n"
                 "nominal = PlanFlight(sol, m6, **paced).fly()\n"
                 "print(nominal.summary()['status'], nominal.summary()['max_deviation'], nominal.summary()['corridor'])\n"
                 "mc = load_montecarlo('montecarlo_flown_ascent.toml')\n"
                 "flights = fly_dispersed(sol, m6, mc.dispersions, 6, mc.seed, traces=True, **paced)\n"
                 "for r in flights.rows:\n"
                 "    print(r['sample'], r['status'], f\"{r['max_altitude_deviation_ft']:8.0f} ft\", r['stop_reason'][:60])\n"
                 "fig = ghv.plots.flown_spread(flights, nominal, sol.problem.corridor_psf, 'ascent_guided.toml')"),
        ("markdown", "## The guidance on a glide\n\n"
                     "`ocp/reentry_guided.toml`: the downrange glide from Mach 12 to the approach, planned with "
                     "alpha 1.5 deg inside the aerodynamic data and the elevons 6 deg inside their travel (the "
                     "margin a dispersed vehicle needs to trim and hold pitch: with it all 200 dispersed glides "
                     "of `montecarlo_flown_reentry.toml` complete), flown with the guidance paced by energy (what "
                     "`ghv fly fly_reentry_full.toml` does). Unpowered, the guidance has no speed loop: "
                     "its gain on the speed is zero all along, and the clock takes up the speed error."),
        ("code", "glide = ghv.run(ghv.load_problem('reentry_guided.toml')).solution\n"
                 "flown = PlanFlight(glide, ghv.flight_model_for(glide.phases[0].model), guidance='tvlqr',\n"
                 "                   schedule='energy').fly()\n"
                 "d = flown.tracker.design\n"
                 "print('speed gains all zero:', not d.K[:, :, d.states.index('velocity')].any())\n"
                 "print(flown.summary()['status'], flown.summary()['max_deviation'])\n"
                 "fig = ghv.plots.flight_check(flown, 'reentry_guided.toml flown with the guidance')"),
    ],
    "scale_out.ipynb": [
        ("markdown", "# Scale-out on Dask: envelope grids, linear-model families, Monte Carlo\n\n"
                     "The same calls run serially (`workers=1`), on a `LocalCluster` of this machine "
                     "(`workers=2`) or on a cluster (`scheduler='tcp://HOST:8786'`). See `docs/scale.md`. "
                     "Needs the `scale` extra: `pip install \".[scale]\"`."),
        ("code", "import numpy as np\nimport ghv_casadi as ghv\n"
                 "from ghv_casadi import SweepResult\n"
                 "from ghv_casadi import load_montecarlo\n"
                 "from ghv_casadi import run_montecarlo\n"
                 "from ghv_casadi import distributed_sweep"),
        ("markdown", "## A Mach x altitude grid on two workers, linearized on the workers"),
        ("code", "machs, alts = np.arange(2.0, 12.01, 0.5), np.arange(50000.0, 110001.0, 10000.0)\n"
                 "cols, rows, stats = distributed_sweep('ghv', {}, machs, alts, workers=2, chunk_size=7,\n"
                 "                                      linearize=True, progress=False)\n"
                 "lins = [lin for lin in stats.pop('linear_models') if lin is not None]\n"
                 "print(stats)\nprint(len(lins), 'of', len(rows), 'points trimmed and linearized')\n"
                 "assert len(lins) == sum(r['status'] == 'trimmed' for r in rows) > 50"),
        ("code", "res = SweepResult.from_edge_rows(ghv.model('ghv'), rows, 'grid', stats['wall_s'])\n"
                 "fig = ghv.plots.sweep_feasibility(res)"),
        ("markdown", "The eigenvalue spread over the grid: the largest real part of each mode family against "
                     "Mach, one line per altitude. The short period and the Dutch roll of the bare airframe "
                     "are unstable above Mach ~6, the spiral almost everywhere."),
        ("code", "fig = ghv.plots.mode_spread(lins)"),
        ("markdown", "## The family for gain scheduling\n\nThe `.mat` file of `ghv sweep --linear-models` holds "
                     "the models stacked and in the grid's shape (`Agrid`: nx x nx x nMach x nAlt, NaN where a "
                     "point did not trim). Read back and interpolated between grid points, as a scheduled "
                     "controller would:"),
        ("code", "import tempfile\nfrom pathlib import Path\nimport scipy.io as sio\n"
                 "from scipy.interpolate import RegularGridInterpolator\n"
                 "from ghv_casadi import save_grid_mat\n"
                 "keep = [k for k, r in enumerate(rows) if r['status'] == 'trimmed']\n"
                 "grid = {'mach': [rows[k]['mach'] for k in keep], 'altitude_ft': [rows[k]['altitude_ft'] for k in keep]}\n"
                 "cells = [(k % len(machs), k // len(machs)) for k in keep]\n"
                 "path = Path(tempfile.mkdtemp()) / 'family.mat'\n"
                 "save_grid_mat(lins, grid, path, {'mach': machs, 'altitude_ft': alts}, cells)\n"
                 "d = sio.loadmat(path, simplify_cells=True)\n"
                 "print('Agrid', d['Agrid'].shape, '-', int(d['Trimmed'].sum()), 'of', d['Trimmed'].size, 'trimmed')\n"
                 "A_at = RegularGridInterpolator((d['Axes']['mach'], d['Axes']['altitude_ft']),\n"
                 "                               np.moveaxis(d['Agrid'], (2, 3), (0, 1)))\n"
                 "A = A_at([6.25, 85000.0])[0]          # between Mach 6 and 6.5, 80,000 and 90,000 ft\n"
                 "assert np.isfinite(A).all()\n"
                 "i, j = np.unravel_index(np.argmax(np.abs(A)), A.shape)\n"
                 "corners = [d['Agrid'][i, j, m, h] for m in (8, 9) for h in (3, 4)]\n"
                 "print('A[%d, %d] at Mach 6.25, 85,000 ft: %.5g (the four grid corners: %s)'\n"
                 "      % (i, j, A[i, j], ', '.join('%.5g' % c for c in corners)))"),
        ("markdown", "## Monte Carlo of a trim and its modes\n\n`scenarios/montecarlo_m6_trim.toml`: the aero "
                     "data within the twenty percent of Keshmiri et al. (AIAA 2006-8087), density, c.g., inertia "
                     "and weight, at Mach 6 and 80,000 ft."),
        ("code", "mc = load_montecarlo('montecarlo_m6_trim.toml')\nmc.samples = 100\n"
                 "trims, st = run_montecarlo(mc, workers=2, progress=False)\nprint(st)\n"
                 "fig = ghv.plots.montecarlo(trims, mc.name, mc.metadata())"),
        ("markdown", "## Monte Carlo of an optimal trajectory\n\n`scenarios/montecarlo_reentry.toml`: the "
                     "maximum-downrange glide of `ocp/reentry.toml` re-optimised for each sample on the nominal's "
                     "mesh, started from the nominal's point; a sample that fails from there is solved again from "
                     "the nominal's point and multipliers, then by continuation (the `start` column says which "
                     "converged). A few samples here; the benchmark runs 200 (`bench/bench_montecarlo.py`)."),
        ("code", "mc = load_montecarlo('montecarlo_reentry.toml')\nmc.samples = 4\n"
                 "glides, st = run_montecarlo(mc, workers=1, progress=False)\n"
                 "print('nominal downrange %.2f deg' % st['nominal']['objective_longitude_deg'])\n"
                 "for r in glides:\n"
                 "    print(r['sample'], r['status'], r['iterations'], 'it',\n"
                 "          'downrange %.2f deg' % r['objective_longitude_deg'] if r['status'] == 'converged' else '',\n"
                 "          {k[6:]: round(v, 3) for k, v in r.items() if k.startswith('drawn_')})"),
    ],
}


def cell(kind, text):
    lines = text.splitlines(keepends=True)
    c = {"cell_type": kind, "metadata": {}, "source": lines}
    if kind == "code":
        c.update({"execution_count": None, "outputs": []})
    return c


def main():
    out = Path(__file__).resolve().parent.parent / "notebooks"
    out.mkdir(exist_ok=True)
    for name, cells in NOTEBOOKS.items():
        nb = {"cells": [cell(k, t) for k, t in cells], "metadata": {
            "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
            "language_info": {"name": "python"}}, "nbformat": 4, "nbformat_minor": 5}
        (out / name).write_text(json.dumps(nb, indent=1) + "\n")
        print("wrote", out / name)


if __name__ == "__main__":
    main()
