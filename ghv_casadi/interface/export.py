"""Files: linear models (MATLAB/Octave ``.mat``, JSON), trims, sweeps and trajectory solutions
(CSV, JSON, ``.mat``), all written atomically by one writer (:func:`atomic_write`).

The ``.mat`` layout (MATLAB v5, via ``scipy.io.savemat``)::

    A, B, C, D                        double matrices
    StateName, InputName, OutputName  cell arrays of char (as ss() takes them)
    StateUnit, InputUnit, OutputUnit  cell arrays of char
    x0, u0, y0, dx0                   operating point (column vectors), in the units above
    OperatingPoint                    struct: mach, altitude_ft, velocity_ft_s, dynamic_pressure_psf,
                                      alpha_deg, theta_deg, weight_lbf, xcg_ft, trim_mode,
                                      solver_status, max_residual
    Metadata                          struct: package_version, vehicle, model, data versions, aero
                                      options, created (UTC)

In Octave::  ``load ghv_m5.mat; pkg load control; sys = ss(A, B, C, D, 'stname', StateName, ...)``.
In Python::  ``control.ss(A, B, C, D, states=..., inputs=..., outputs=...)`` with the names.
A grid export stacks N models as nx-by-nx-by-N arrays with the grid vectors (gain scheduling).
"""
import csv
import datetime as _dt
import io
import json
from pathlib import Path

import numpy as np

from .._version import __version__
from ..core.files import atomic_write
from ..errors import GHVInputError


def write_text(text, path):
    """Write ``text`` to ``path`` atomically."""
    return atomic_write(path, lambda fh: fh.write(text), mode="w")


def _cell(strings):
    arr = np.empty((len(strings), 1), dtype=object)
    for i, s in enumerate(strings):
        arr[i, 0] = str(s)
    return arr


def _clean(value):
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if value is None:
        return ""
    if isinstance(value, (np.floating, float)) and not np.isfinite(value):
        return float("nan")
    if isinstance(value, np.generic):
        return value.item()
    return value


def _matlab_struct(d):
    out = {}
    for k, v in d.items():
        key = "".join(c if c.isalnum() or c == "_" else "_" for c in str(k))
        if key and key[0].isdigit():
            key = "f_" + key
        v = _clean(v)
        if isinstance(v, dict):
            v = _matlab_struct(v)
        elif isinstance(v, list) and v and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            v = np.asarray(v, dtype=float).reshape(-1, 1)
        elif isinstance(v, list):
            v = _cell([json.dumps(x) if isinstance(x, (dict, list)) else x for x in v]) if v else np.zeros((0, 1))
        out[key[:63]] = v
    return out


def metadata(lin):
    """Package version, creation time and every modelling option of the model (``model.info``)."""
    return {"package_version": __version__, "created_utc": _dt.datetime.now(_dt.UTC).isoformat(),
            **lin.metadata}


def mat_dict(lin):
    """The dictionary written to ``.mat`` for one :class:`~ghv_casadi.analysis.linearize.LinearModel`."""

    def col(v):
        return np.asarray(v, dtype=float).reshape(-1, 1)

    return {"A": np.asarray(lin.A, float), "B": np.asarray(lin.B, float), "C": np.asarray(lin.C, float),
            "D": np.asarray(lin.D, float), "StateName": _cell(lin.state_names), "InputName": _cell(lin.input_names),
            "OutputName": _cell(lin.output_names), "StateUnit": _cell(lin.state_units),
            "InputUnit": _cell(lin.input_units), "OutputUnit": _cell(lin.output_units),
            "x0": col(lin.x0), "u0": col(lin.u0), "y0": col(lin.y0), "dx0": col(lin.dx0),
            "OperatingPoint": _matlab_struct(lin.operating_point.edge()), "Metadata": _matlab_struct(metadata(lin))}


def save_mat(lin, path):
    """Write one linear model to ``path`` (``.mat``), atomically."""
    from scipy.io import savemat
    data = mat_dict(lin)
    return atomic_write(path, lambda fh: savemat(fh, data, do_compression=True, oned_as="column"))


def save_sweep_mat(lins, table, machs, lines, line_name, path):
    """The linear models of a sweep's grid points as one ``.mat`` (:func:`save_grid_mat`): ``lins``
    one a row of the sweep's ``table`` (None where the point has no trim), the rows line by line
    with Mach ascending; ``lines``: the altitudes [ft] (``line_name`` 'altitude') or dynamic
    pressures [psf] ('dynamic_pressure') of the grid.  Returns the number of models written."""
    keep = [k for k, lin in enumerate(lins) if lin is not None]
    if not keep:
        raise GHVInputError("--linear-models: no point of the grid trimmed")
    names = {n: table.columns[n].edge()[0] for n in ("mach", "altitude", "dynamic_pressure")}
    grid = {names[n]: [table.rows[k][n] for k in keep] for n in names}
    axes = {names["mach"]: list(machs), names[line_name]: list(lines)}
    cells = [(k % len(machs), k // len(machs)) for k in keep]
    save_grid_mat([lins[k] for k in keep], grid, path, axes, cells)
    return len(keep)


def save_grid_mat(lins, grid, path, axes=None, cells=None):
    """Write N linear models of identical structure on a grid.

    The models are stacked along the last axis (``A`` is nx x nx x N, ``x0`` nx x N, ...) with
    ``Grid.<name>`` the coordinates of each.  With ``axes`` and ``cells`` the file also holds them
    in the shape of a rectangular grid, for gain scheduling and LPV tools that interpolate on one
    (MATLAB ``interpn``, ``griddedInterpolant``, model arrays): ``Agrid`` is nx x nx x n1 x n2,
    ``x0grid`` nx x n1 x n2, ..., NaN at the grid points that have no model, ``Trimmed`` (n1 x n2,
    logical) says which do, and ``Axes.<name>`` holds the axes in order.

    Parameters
    ----------
    lins : list of LinearModel
    grid : dict
        ``{name: vector}`` of the grid coordinates of each model (length N), e.g.
        ``{'mach': [...], 'altitude_ft': [...]}``.
    axes : dict, optional
        ``{name: vector}`` of the two grid axes, first axis first (e.g. ``mach`` then ``altitude_ft``).
    cells : list of (int, int), optional
        The grid indices (i along the first axis, j along the second) of each model.
    """
    from scipy.io import savemat
    if not lins:
        raise GHVInputError("grid export: no linear models")
    first = lins[0]
    for lin in lins:
        if lin.state_names != first.state_names or lin.input_names != first.input_names or \
                lin.output_names != first.output_names:
            raise GHVInputError("grid export: every model must have the same states, inputs and outputs")

    def stack(attr):
        return np.stack([np.asarray(getattr(m, attr), float) for m in lins], axis=-1)

    data = {"A": stack("A"), "B": stack("B"), "C": stack("C"), "D": stack("D"),
            "x0": np.stack([m.x0 for m in lins], axis=-1), "u0": np.stack([m.u0 for m in lins], axis=-1),
            "y0": np.stack([m.y0 for m in lins], axis=-1), "dx0": np.stack([m.dx0 for m in lins], axis=-1),
            "StateName": _cell(first.state_names), "InputName": _cell(first.input_names),
            "OutputName": _cell(first.output_names), "StateUnit": _cell(first.state_units),
            "InputUnit": _cell(first.input_units), "OutputUnit": _cell(first.output_units),
            "Grid": {k: np.asarray(v, float).reshape(-1, 1) for k, v in grid.items()},
            "Metadata": _matlab_struct(metadata(first))}
    if axes is not None:
        shape = tuple(len(v) for v in axes.values())
        if len(shape) != 2 or cells is None or len(cells) != len(lins):
            raise GHVInputError("grid export: two axes and one grid cell per model are required")
        rows, cols = np.array(cells, int).T
        for name in ("A", "B", "C", "D", "x0", "u0", "y0", "dx0"):
            full = np.full(data[name].shape[:-1] + shape, np.nan)
            full[..., rows, cols] = data[name]
            data[f"{name}grid"] = full
        trimmed = np.zeros(shape, bool)
        trimmed[rows, cols] = True
        data["Trimmed"] = trimmed
        data["Axes"] = {k: np.asarray(v, float).reshape(-1, 1) for k, v in axes.items()}
    return atomic_write(path, lambda fh: savemat(fh, data, do_compression=True, oned_as="column"))


def linear_model_dict(lin, with_modes=True):
    """JSON-able dictionary of a linear model (and its modes)."""
    d = {"A": np.asarray(lin.A).tolist(), "B": np.asarray(lin.B).tolist(), "C": np.asarray(lin.C).tolist(),
         "D": np.asarray(lin.D).tolist(), "state_names": lin.state_names, "state_units": lin.state_units,
         "input_names": lin.input_names, "input_units": lin.input_units, "output_names": lin.output_names,
         "output_units": lin.output_units, "x0": list(map(float, lin.x0)), "u0": list(map(float, lin.u0)),
         "y0": list(map(float, lin.y0)), "dx0": list(map(float, lin.dx0)),
         "operating_point": _clean(lin.operating_point.edge()), "metadata": _clean(metadata(lin))}
    if with_modes:
        from ..analysis.modes import modes
        d["modes"] = [m.as_dict() for m in modes(lin)]
    return d


def write_json(obj, path):
    """Write ``obj`` as JSON, atomically."""
    text = json.dumps(_clean(obj), indent=2) + "\n"
    return atomic_write(path, lambda fh: fh.write(text), mode="w")


def trim_dict(result):
    """The machine-readable trim (``ghv trim --json``, ``-o .json``): status, mode, vehicle, model,
    the :meth:`~ghv_casadi.analysis.trim.TrimResult.summary` at the edge (names with units, angles in
    deg, None where the model lacks a quantity), the solver's record, the corridor, the condition,
    the states and controls in library units, the derivative residuals and the model's options."""
    m = result.model
    edge = result.summary().edge()
    head = {k: edge.pop(k) for k in list(edge)[:list(edge).index("lift_lbf")]}
    qbar = result.value("dynamic_pressure")
    corridor = m.vehicle.corridor_psf
    out = {"status": result.status, "mode": result.spec.mode, "vehicle": m.vehicle.name, "model": m.name, **head,
           **{k: edge[k] for k in ("lift_lbf", "drag_lbf", "thrust_lbf", "weight_lbf", "fuel_flow_lbf_s",
                                   "load_factor", "max_residual")},
           "solver_status": result.solver_status, "iterations": result.iterations, "solve_wall_s": result.solve_wall_s,
           "active_bounds": list(result.active_bounds), "reasons": list(result.reasons),
           "corridor_psf": list(corridor) if corridor else None,
           "in_corridor": bool(corridor[0] <= qbar <= corridor[1]) if corridor and np.isfinite(qbar) else None,
           "condition": result.spec.condition, "objective": result.spec.objective,
           "states": m.states.as_dict(result.x), "controls": m.controls.as_dict(result.u),
           "derivative_residuals": result.residuals(), "options": m.info}
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in out.items()}


def write_trim(result, path):
    """A trim result as JSON (:func:`trim_dict`)."""
    return write_json(trim_dict(result), path)


def write_linear_model(lin, path):
    """A linear model as ``.mat`` or ``.json`` (by the suffix)."""
    if Path(path).suffix.lower() == ".mat":
        return save_mat(lin, path)
    return write_json(linear_model_dict(lin), path)


# ----------------------------------------------------------------------------- sweeps

def rows_csv(rows, columns):
    """Rows (dicts) as CSV text with the header ``columns`` (a missing value empty; text quoted)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns)
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k) for k in columns})
    return buf.getvalue()


def sweep_csv(result):
    """The rows of a :class:`~ghv_casadi.analysis.sweep.SweepResult` as CSV text (columns named with
    their units, angles in deg)."""
    return rows_csv(result.table.edge_rows(), result.table.edge_columns())


def sweep_dict(result):
    """A sweep as a JSON-able dictionary (kind, counts, columns, rows)."""
    return {"kind": result.kind, "points": len(result.table), "trimmed": result.trimmed, "wall_s": result.wall_s,
            "columns": result.table.edge_columns(), "rows": result.table.edge_rows()}


def write_sweep(result, path):
    """A sweep as ``.csv`` or ``.json`` (by the suffix)."""
    if Path(path).suffix.lower() == ".csv":
        return write_text(sweep_csv(result), path)
    return write_json(sweep_dict(result), path)


# ----------------------------------------------------------------------------- trajectory solutions

def solution_table(sol, per_interval=10):
    """Column names (with units) and rows of the dense samples of every phase of a solution: the
    signals of every phase's model (a phase without a signal has None in its column)."""
    names = ["time_s", "phase"]
    cols = []
    for kind, attr in (("x", "states"), ("u", "controls"), ("y", "outputs")):
        for m in dict.fromkeys(ps.model for ps in sol.phases):
            for s in getattr(m, attr):
                col, f = s.edge()                # the name with its unit, angles in deg
                if col not in names:
                    names.append(col)
                    cols.append((kind, s.name, f))
    rows = []
    for ps in sol.phases:
        t, x, u, y = ps.dense(per_interval)
        m = ps.model
        tables = {"x": (m.states, x), "u": (m.controls, u), "y": (m.outputs, y)}
        for k in range(len(t)):
            row = [float(t[k]), ps.phase.name]
            for kind, name, f in cols:
                table, data = tables[kind]
                row.append(float(data[table.index(name), k] * f) if name in table else None)
            rows.append(row)
    return names, rows


def solution_csv(sol, per_interval=10):
    """The dense samples of a solution as CSV text."""
    names, rows = solution_table(sol, per_interval)
    buf = io.StringIO()
    wr = csv.writer(buf)
    wr.writerow(names)
    wr.writerows(rows)
    return buf.getvalue()


def solution_dict(sol, per_interval=10, summary=None):
    """The summary and the dense samples of a solution as a JSON-able dictionary."""
    names, rows = solution_table(sol, per_interval)
    return {**(summary or sol.summary()), "columns": names, "rows": rows}


def solution_mat(sol, per_interval=10):
    """The dictionary written to ``.mat`` for a solution (columns, data, phase, objective...)."""
    names, rows = solution_table(sol, per_interval)
    return {"columns": np.array(names, dtype=object).reshape(-1, 1),
            "data": np.array([[np.nan if v is None or isinstance(v, str) else v for v in r] for r in rows]),
            "phase": np.array([r[1] for r in rows], dtype=object).reshape(-1, 1),
            "objective": sol.objective, "final_time_s": sol.final_time_s,
            "converged": sol.converged, "status": sol.status}


def write_solution(sol, path, per_interval=10):
    """A solution as ``.csv`` (dense samples), ``.json`` (summary and samples) or ``.mat`` (by the suffix)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        return write_text(solution_csv(sol, per_interval), path)
    if suffix == ".json":
        return write_json(solution_dict(sol, per_interval), path)
    from scipy.io import savemat
    data = solution_mat(sol, per_interval)
    return atomic_write(path, lambda fh: savemat(fh, data, do_compression=True))


#: the columns of a simulation file first (then the other controls and the commands)
SIMULATION_COLUMNS = ("mach", "altitude", "airspeed", "dynamic_pressure", "alpha", "beta", "theta", "phi", "psi",
                      "gamma", "p", "q", "r", "load_factor", "weight", "latitude", "longitude")


#: the columns of a flown plan's file: (name, unit, factor from the library unit), the plan's beside each
FLIGHT_COLUMNS = (("altitude", "ft", 1.0), ("mach", "", 1.0), ("dynamic_pressure", "psf", 1.0),
                  ("alpha", "deg", 180.0 / np.pi), ("gamma", "deg", 180.0 / np.pi))


def flight_table(check):
    """Column names and rows of a plan flown in 6-DOF (:class:`~ghv_casadi.optimal_control.flight.FlightCheck`)
    at the plan's samples: ``time_s``, then each flown signal beside the plan's (``altitude_ft``,
    ``altitude_plan_ft``, ``mach``, ``mach_plan``, ...)."""
    names, cols = ["time_s"], [np.asarray(check.t_s, float)]
    for name, unit, f in FLIGHT_COLUMNS:
        suffix = f"_{unit}" if unit else ""
        names += [f"{name}{suffix}", f"{name}_plan{suffix}"]
        cols += [np.asarray(check.flown[name], float) * f, np.asarray(check.plan[name], float) * f]
    return names, [list(map(float, row)) for row in zip(*cols)]


def write_flight(check, path):
    """A flown plan as ``.csv`` (:func:`flight_table`) or ``.json`` (its summary and the table)."""
    names, rows = flight_table(check)
    if Path(path).suffix.lower() == ".json":
        return write_json({**check.summary(), "columns": names, "rows": rows}, path)
    return write_text(rows_csv([dict(zip(names, r)) for r in rows], names), path)


def simulation_table(sim):
    """Column names (with units) and the sample matrix (n x columns) of a :class:`Simulation`."""
    m = sim.model
    names, cols = ["time_s"], [sim.t]
    for name in SIMULATION_COLUMNS:
        s = m.outputs[name] if name in m.outputs else m.states[name] if name in m.states else None
        if s is None:
            continue
        col, f = s.edge()
        names.append(col)
        cols.append(sim.signal(name) * f)
    for s in m.controls:
        col, f = s.edge()
        names.append(col)
        cols.append(sim.control(s.name) * f)
    for k, s in enumerate(sim.reported_signals):
        col, f = s.edge()
        names.append(col)
        cols.append(sim.reported[:, k] * f)
    return names, np.column_stack(cols)


def simulation_summary(sim, scenario=None):
    """``{status, stop_reason, final_time_s, final_state, ...}`` of a simulation (JSON-able)."""
    m = sim.model
    final = {}
    for name in SIMULATION_COLUMNS:
        s = m.outputs[name] if name in m.outputs else m.states[name] if name in m.states else None
        if s is not None:
            col, f = s.edge()
            final[col] = float(sim.signal(name)[-1] * f)
    out = {"status": sim.status, "stop_reason": sim.stop_reason, "final_time_s": sim.final_time_s,
           "final_state": final, "samples": len(sim.t),
           "run": {k: sim.info[k] for k in ("method", "dt_s", "output_dt_s", "rtol", "atol", "steps", "wall_s",
                                            "build_s", "compile_s", "compiled")},
           "controllers": sim.info["controllers"], "actuators": sim.info["actuators"],
           "model": {"name": m.name, **m.info}}
    if scenario is not None:
        out = {"scenario": scenario.name, "file": scenario.path, "initial": scenario.initial, **out}
    return out


def write_simulation(sim, path, scenario=None):
    """A simulation as ``.csv`` (samples), ``.json`` (summary and samples) or ``.mat`` (by the suffix)."""
    names, data = simulation_table(sim)
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        buf = io.StringIO()
        wr = csv.writer(buf)
        wr.writerow(names)
        wr.writerows([[repr(float(v)) for v in row] for row in data])
        return write_text(buf.getvalue(), path)
    summary = simulation_summary(sim, scenario)
    if suffix == ".json":
        return write_json({**summary, "columns": names, "rows": data.tolist()}, path)
    from scipy.io import savemat
    mat = {"columns": np.array(names, dtype=object).reshape(-1, 1), "data": data, "status": sim.status,
           "stop_reason": sim.stop_reason or "", "final_time_s": sim.final_time_s,
           "Metadata": _matlab_struct(summary["model"])}
    return atomic_write(path, lambda fh: savemat(fh, mat, do_compression=True))
