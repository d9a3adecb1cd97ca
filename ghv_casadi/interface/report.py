"""Text reports for people: trims, linear models, modes, trajectory solutions and their failures.

The results themselves are plain data (:class:`~ghv_casadi.analysis.trim.TrimResult`,
:class:`~ghv_casadi.analysis.linearize.LinearModel`, :class:`~ghv_casadi.optimal_control.solution.Solution`);
every function here only formats them, with units.
"""
import numpy as np

from ..optimal_control.solution import ORBIT_OUTPUTS
from ..units import RAD2DEG


def trim_report(result):
    """A text table of a trim (states, controls, forces with units, residual, active bounds, reasons)."""
    from ..core.signals import edge_unit
    from .export import trim_dict
    d = trim_dict(result)
    m = result.model
    lines = [f"{d['vehicle']} trim ({d['mode']}): {d['status'].upper()}  [{result.solver_status}, "
             f"{result.iterations} iterations, {1e3 * result.solve_wall_s:.1f} ms]"]
    labels = {"mach": "Mach", "dynamic_pressure": "dynamic pressure", "fuel_flow": "fuel flow",
              "load_factor": "load factor", "max_residual": "max residual"}
    units = {"dynamic_pressure": "lbf/ft^2", "max_residual": "(scaled)"}
    summary = result.summary()
    edge = summary.edge()
    for s in summary.columns:
        if s.name in ("iterations", "solve_wall"):
            continue
        v = edge[s.edge()[0]]
        if v is not None:
            label = labels.get(s.name, s.name.replace("_", " "))
            lines.append(f"  {label:<18} {v:>14.6g}  {units.get(s.name, edge_unit(s)[0])}")
    corridor = d["corridor_psf"]
    if d["in_corridor"] is False:
        lines.append(f"  note: dynamic pressure outside the {corridor[0]:g}-{corridor[1]:g} psf corridor")
    if result.active_bounds:
        lines.append("  active bounds: " + ", ".join(result.active_bounds))
    for r in result.reasons:
        lines.append(f"  why: {r}")
    if "control_residuals" in m.info:
        lines.append(f"  aero: {m.info['aero_model']}, control_residuals={m.info['control_residuals']}")
    if "propulsion_model" in m.info:
        lines.append(f"  engine: {m.info['propulsion_model']}")
    return "\n".join(lines)


def modes_table(ms):
    """A text table of modes (:class:`~ghv_casadi.analysis.modes.Mode`)."""
    rows = [f"{'mode':<22}{'eigenvalue':>26}{'wn [rad/s]':>12}{'zeta':>9}{'tau [s]':>10}  dominant states"]
    for m in ms:
        lam = m.eigenvalue
        ev = f"{lam.real:.4g} {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.4g}j" if lam.imag else f"{lam.real:.4g}"
        rows.append(f"{m.name:<22}{ev:>26}{m.natural_frequency_rad_s:>12.4g}{m.damping_ratio:>9.3f}"
                    f"{m.time_constant_s:>10.3g}  {', '.join(m.dominant_states)}")
    return "\n".join(rows)


def linear_model_report(lin, ms=None):
    """The names and units of x, u, y, the matrices A, B, C, D and (given) the modes."""
    lines = [f"linear model: {len(lin.state_names)} states, {len(lin.input_names)} inputs, "
             f"{len(lin.output_names)} outputs"]
    for label, names, units in (("x", lin.state_names, lin.state_units), ("u", lin.input_names, lin.input_units),
                                ("y", lin.output_names, lin.output_units)):
        lines.append(f"  {label} = [" + ", ".join(f"{n} [{u}]" for n, u in zip(names, units)) + "]")
    with np.printoptions(precision=4, suppress=False, linewidth=160):
        for name in ("A", "B", "C", "D"):
            matrix = np.asarray(getattr(lin, name))
            text = str(matrix) if matrix.size else f"(empty, {matrix.shape[0]} x {matrix.shape[1]})"
            lines.append(f"{name} =\n{text}")
    if ms is not None:
        lines.append("\nmodes:\n" + modes_table(ms))
    return "\n".join(lines)


def ocp_failure_report(report):
    """The text of an :class:`~ghv_casadi.optimal_control.nlp.OCPError` report."""
    lines = [f"optimisation failed: IPOPT {report['status']} after {report['iterations']} iterations, "
             f"max violation {report['max_violation']:.3g}"]
    lines += [f"  violated: {v}" for v in report["violations"]]
    lines.append(f"  active bounds ({report['active_bound_count']}): " + "; ".join(report["active_bounds"][:8]))
    return "\n".join(lines)


def solution_report(sol, summary=None):
    """The text summary of a trajectory solution (objective, final time and state, fuel, phases)."""
    summary = summary or sol.summary()
    value, unit = summary["objective"], summary["objective_unit"]
    o = sol.problem.objective
    lines = [f"{sol.problem.name}: {sol.status}, objective {value:.8g} {unit} ({o.sense} {o.name or o.kind})",
             f"  final time {sol.final_time_s:.4f} s, {sol.nodes} nodes; the last solve: {sol.iterations} IPOPT "
             f"iterations, {sol.solve_wall_s:.3f} s (+ {sol.build_wall_s:.3f} s to build)"]
    if o.rate_penalty:
        weights = ", ".join(f"{k} {w:g}" for k, w in o.rate_penalty.items())
        lines.append(f"  control-rate penalty {sol.rate_penalty:.3g} in the minimised cost (scaled, not in the "
                     f"objective; weights {weights})")
    m = sol.phases[-1].model
    for name, v in sol.final_state().items():
        s_unit = m.states[name].unit
        lines.append(f"  {name:<12} {v * RAD2DEG if s_unit == 'rad' else v:>14.6g} "
                     f"{'deg' if s_unit == 'rad' else s_unit}")
    if "fuel_used_lbf" in summary:
        lines.append(f"  fuel used {summary['fuel_used_lbf']:.6g} lbf")
    if len(sol.phases) > 1:                   # where the phases (e.g. engine modes) hand over
        for ph in summary["phases"]:
            mach = f", Mach {ph['mach_start']:.4g} -> {ph['mach_end']:.4g}" if "mach_start" in ph else ""
            fuel = f", propellant {ph['propellant_lbf']:,.0f} lbf" if ph.get("propellant_lbf", 0) > 0.5 else ""
            drop = (f", {ph['dropped_at_start_lbf']:,.0f} lbf dropped at its start (jettison)"
                    if "dropped_at_start_lbf" in ph else "")
            lines.append(f"  phase {ph['name']}: t {ph['t0_s']:.2f} -> {ph['tf_s']:.2f} s{mach}{fuel}{drop}")
    lines += _orbit_lines(sol, summary)
    for ph in summary["phases"]:              # the limits the optimum rides on
        if ph["binding"]:
            what = ", ".join(f"{b['signal']} {'>=' if b['side'] == 'lower' else '<='} {b['bound']:.6g}"
                             for b in ph["binding"])
            lines.append(f"  binding in {ph['name']}: {what}")
    for ph in summary["phases"]:              # what the plan was made for that the vehicle is not assumed to have
        if ph.get("design_margins"):
            what = ", ".join(f"{n} {v['plan']:.6g} (the vehicle's {v['vehicle']:.6g})"
                             for n, v in ph["design_margins"].items())
            lines.append(f"  design margins in {ph['name']}: {what}")
    return "\n".join(lines)


def _orbit_lines(sol, summary):
    """The two-body orbit at the end of the phases whose objective or final conditions name an orbit
    output (the elements of :mod:`ghv_casadi.physics.orbit`)."""
    names = set(ORBIT_OUTPUTS)
    o, n = sol.problem.objective, len(sol.problem.phases)
    lines = []
    for k, (ph, s) in enumerate(zip(sol.problem.phases, summary["phases"])):
        asked = (o.kind == "final" and o.name in names and k == o.phase % n) or names & set(ph.final_outputs)
        e = s.get("orbit_end") if asked else None
        if e:
            kind = ("escape" if e["orbital_energy_ft2_s2"] >= 0 else
                    "suborbital: the perigee is below the surface" if e["perigee_altitude_ft"] < 0 else "an orbit")
            lines.append(f"  orbit at the end of {s['name']}: perigee {e['perigee_altitude_ft']:,.0f} ft, apogee "
                         f"{e['apogee_altitude_ft']:,.0f} ft, inertial speed {e['inertial_velocity_ft_s']:,.0f} ft/s, "
                         f"energy {e['orbital_energy_ft2_s2']:.5g} ft^2/s^2 ({kind})")
    return lines


def _edge_value(value, unit):
    """(value, unit) as the command line speaks: angles in degrees."""
    return (float(value) * RAD2DEG, "deg") if unit == "rad" else (float(value), unit)


def audit_dict(audit):
    """The admissibility audit as JSON-able data (the ``audit`` key of ``--json``), angles in deg."""
    d = audit.as_dict()
    for c in d["checks"]:
        unit = c["unit"]
        for k in ("worst", "bound", "excess"):
            c[k], c["unit"] = _edge_value(c[k], unit)
    return d


def audit_report(audit):
    """The admissibility audit as text: one line, and one more for each check that failed (what,
    where, by how much)."""
    n = len(audit.checks)
    over = f"{audit.samples} samples" + (f" ({audit.between} between the nodes)" if audit.between else "")
    if audit.passed:
        return [f"  admissibility audit: all {n} check{'s' if n != 1 else ''} passed over {over}"]
    lines = [f"  admissibility audit: {len(audit.failed)} of {n} checks FAILED over {over}:"]
    for c in audit.failed:
        worst, unit = _edge_value(c.worst, c.unit)
        bound, _ = _edge_value(c.bound, c.unit)
        excess, _ = _edge_value(c.excess, c.unit)
        w = c.where
        at = f"{w.get('segment', '')} t = {w.get('time_s', float('nan')):.2f} s" + (
            f", Mach {w['mach']:.3f}" if "mach" in w else "")
        where = "at a node" if c.at_node else "between nodes"
        lines.append(f"    {c.name}: {worst:.6g} against {bound:.6g} {unit} (beyond by {excess:.3g}), {at}, {where}")
    return lines


def montecarlo_report(mc, stats, summary):
    """The text summary of a Monte Carlo run (``ghv montecarlo``): the count that trimmed or converged,
    the rate, the nominal of a trajectory study, and each column's mean, std and 5-95 % range."""
    verb = {"trim": "trimmed", "trajectory": "converged", "flight": "completed the flight"}[mc.kind]
    invalid = f", {stats['invalid']} invalid (drawn outside the model)" if stats["invalid"] else ""
    lines = [f"{mc.name}: {stats['succeeded']} of {stats['samples']} samples {verb}{invalid} in "
             f"{stats['wall_s']:.2f} s ({stats['samples_per_s']:.2f} samples/s)"]
    if mc.kind == "flight":
        lines.append(f"  completed {stats['fraction_completed']:.1%}, completed inside the limits (the corridor, "
                     f"the heating, where the plan has them) {stats['fraction_succeeded']:.1%} (of the valid samples)")
        for what, label in (("failure", "failing"), ("altitude_deviation", "the largest altitude deviation")):
            top = [f"{n} {r:+.2f}" for n, r in list(stats["drivers"][what].items())[:3] if r == r]
            lines.append(f"  drivers of {label} (correlation): {', '.join(top) if top else 'none (no spread)'}")
        need = stats.get("propellant")
        if need:
            top = list(need["per_sigma"].items())[:3]
            extra = need["extra_for_quantile_lbf"]
            lines.append(f"  propellant: the need (fitted on the {need['fitted']} completed flights, R^2 "
                         f"{need['r2']:.3f}, rms {need['residual_lbf']:.0f} lbf) above what is aboard in "
                         f"{need['short_fraction']:.1%} of the valid samples; for {need['quantile']:.0%} to have "
                         f"enough: " + (f"{extra:+,.0f} lbf aboard" if extra > 0 else "they do") + "; per sigma: "
                         + ", ".join(f"{n} {c:+,.0f} lbf" for n, c in top))
    if mc.kind == "trajectory":
        nominal = ", ".join(f"{k} {v:.6g}" for k, v in stats["nominal"].items() if k.startswith(("objective", "fuel")))
        lines.append(f"  nominal ({stats['nominal_s']:.1f} s, intervals {stats['nominal_intervals']}): {nominal}")
    for c, d in summary.items():
        lines.append(f"  {c:28s} mean {d['mean']:12.5g}  std {d['std']:10.3g}  5-95 % [{d['p05']:.5g}, {d['p95']:.5g}]")
    return lines


def aero_report(title, inputs, coefficients, options):
    """The text of ``ghv aero``: the database's name, the inputs, the six coefficients, the options."""
    return [title, "  " + ", ".join(f"{k} = {val:g}" for k, val in inputs.items()),
            *[f"  {k:<3} {val: .6f}" for k, val in coefficients.items()],
            "  options: " + ", ".join(f"{k}={val}" for k, val in options.items()
                                      if isinstance(val, (str, int, float, bool, tuple, list)) and len(str(val)) <= 40)]


def model_report(model, inputs, controls, outputs, units):
    """The text of ``ghv model``: the condition, the controls and every output with its unit (angles
    and rates already in degrees, as ``outputs`` and ``units`` give them)."""
    w = inputs.get("weight_lbf")
    weight = f", weight {w:,.0f} lbf" if w is not None else ""
    lines = [f"{model.vehicle.name} ({model.name}) at Mach {inputs['mach']:g}, {inputs['altitude_ft']:,.0f} ft, alpha "
             f"{inputs['alpha_deg']:g} deg, beta {inputs['beta_deg']:g} deg{weight} (wings level, gamma = 0)",
             "  controls: " + ", ".join(f"{k} = {val:g}" for k, val in controls.items())]
    lines += [f"  {s.name:<18} {outputs[s.name]:>16.6g}  {units[s.name]:<14} {s.description}" for s in model.outputs]
    return lines


def simulation_report(name, sim, summary):
    """The text of ``ghv simulate``: status and stop reason, the final state (edge units), the run."""
    lines = [f"{name}: {sim.status} at t = {sim.final_time_s:.2f} s" + (f" ({sim.stop_reason})" if sim.stop_reason
                                                                       else "")]
    lines += [f"  {k:24s} {v:14.6g}" for k, v in summary["final_state"].items()]
    run = summary["run"]
    lines.append(f"  {run['method']}: {run['steps']} steps in {run['wall_s']:.3f} s "
                 f"(+ {run['build_s']:.2f} s building, {run['compile_s']:.2f} s compiling)")
    return lines


def earth_effects_report(rows, latitude_deg, heading_deg):
    """The table of ``ghv earth-effects``: the three accelerations as % of gravity by Mach and altitude."""
    lines = [f"Earth effects as % of gravity (latitude {latitude_deg:g} deg, heading {heading_deg:g} deg)",
             f"  {'Mach':>6s} {'altitude_ft':>12s} {'V^2/r':>10s} {'Coriolis':>10s} {'rotation':>10s}"]
    lines += [f"  {r['mach']:6.2f} {r['altitude_ft']:12,.0f} {r['centrifugal_radius_pct']:10.4f} "
              f"{r['coriolis_pct']:10.4f} {r['centrifugal_rotation_pct']:10.4f}" for r in rows]
    return lines


def _tyre_lines(s, exceeded):
    """The tyre-rating line of a roll's report (none where the vehicle gives no rating)."""
    if "tyre_speed_rating_kt" not in s:
        return []
    return [f"  tyre speed rating         {s['tyre_speed_rating_kt']:12.1f} kt    "
            + ("not exceeded" if s["within_tyre_rating"] else exceeded)]


def _tail(s):
    return "" if s.get("tail_strike_deg") is None else f" (tail strike {s['tail_strike_deg']:.2f} deg)"


def takeoff_report(s):
    """The summary of ``ghv takeoff`` (a :meth:`~ghv_casadi.analysis.ground_roll.Takeoff.summary` with the
    weight, throttle and tail-strike angle)."""
    head = ("Take-off ground roll" if s["lifted_off"] else f"No lift-off: the roll ended at the {s['end']}")
    return [f"{head} ({s['model']}, sea-level runway, standard day, no wind)",
            f"  weight at brake release   {s['weight_lbf']:12,.0f} lbf   throttle {s['throttle']:g}",
            f"  rotation                  {s['rotation_speed_kt']:12.1f} kt    "
            f"to alpha {s['rotation_alpha_deg']:.2f} deg{_tail(s)}",
            f"  {'lift-off' if s['lifted_off'] else 'end':<25s} {s['liftoff_speed_kt']:12.1f} kt    "
            f"({s['liftoff_speed_ft_s']:,.1f} ft/s)",
            f"  ground roll               {s['ground_roll_ft']:12,.0f} ft    in {s['time_s']:.2f} s",
            f"  propellant used           {s['propellant_lbf']:12,.0f} lbf"] + \
        _tyre_lines(s, "EXCEEDED at lift-off (not a constraint of the roll)")


def landing_report(s):
    """The summary of ``ghv landing`` (a :meth:`~ghv_casadi.analysis.ground_roll.Landing.summary` with the
    weight, braking and tail-strike angle)."""
    head = "Landing roll" if s["stopped"] else f"No stop: the roll ended at the {s['end']}"
    lines = [f"{head} ({s['model']}, sea-level runway, standard day, no wind, engine idle)",
             f"  weight at touchdown       {s['weight_lbf']:12,.0f} lbf   braking {s['brake']:g}",
             f"  touchdown                 {s['touchdown_speed_kt']:12.1f} kt    at alpha "
             f"{s['touchdown_alpha_deg']:.2f} deg{_tail(s)}",
             f"  brakes on                 {s['brakes_on_s']:12.2f} s     (nose wheel down)",
             f"  landing roll              {s['landing_roll_ft']:12,.0f} ft    in {s['time_s']:.2f} s",
             f"  largest deceleration      {s['max_deceleration_g']:12.3f} g"]
    return lines + _tyre_lines(s, "EXCEEDED at touchdown (not a constraint)")


def fit_report(reports, select, max_order, points, missing, out):
    """The table of ``ghv fit``: per fitted table its terms, order, RMS and largest error, condition."""
    lines = [f"{len(reports)} tables fitted ({select}, max order {max_order}) from {points:,} points",
             f"  {'regime':11s} {'coef':4s} {'part':13s} {'terms':>5s} {'order':>5s} {'rms':>10s} {'max err':>10s} "
             f"{'cond':>9s}"]
    lines += [f"  {r['regime']:11s} {r['coefficient']:4s} {r['part']:13s} {len(r['terms']):5d} {r['order']:5d} "
              f"{r['rms']:10.3g} {r['max_error']:10.3g} {r['condition']:9.2g}" for r in reports]
    if missing:
        lines.append(f"  not a complete model (no {', '.join(missing)}): the vehicle cannot load it")
    lines.append(f"  written: {out}")
    return lines

