"""Trim grids on Dask: chunks of neighbouring points, a model per worker, Parquet results that resume.

The grid Mach x altitude (or Mach x dynamic pressure) is cut into chunks of ``chunk_size``
neighbouring points along Mach at one altitude (line); each chunk is trimmed by
:func:`ghv_casadi.analysis.sweep.sweep` from a cold start, warm-starting point to point inside it,
on a model built once per worker process (:func:`ghv_casadi.vehicles.build_cached`).  Because
every chunk starts cold, a result depends only on its chunk: the same with 1, 2 or 3 workers and in
any order of completion (tested bit for bit).

Results (:class:`.results.Parts`): each finished chunk is written at once as
``OUT.parquet.parts/part_NNNNN.parquet``; at the end the parts are joined, in grid order, into
``OUT.parquet`` (written atomically) and removed.  With ``resume`` the chunks whose parts exist are
not run again, when the run's fingerprint (command, grid, chunking, vehicle and options, trim mode,
package version) matches theirs (:mod:`.results`).  The table's metadata (``ghv_casadi``) holds the
grid axes, the units of the columns (in their names), every modelling option and the fingerprint.
"""
import json
import time

from .._version import __version__
from ..core.interrupt import Interrupted
from ..errors import GHVInputError
from .results import Parts, Progress
from .runner import run_tasks


def _model(vehicle, options_json):
    """The vehicle's model, built once per process (a worker keeps it between its tasks)."""
    from ..vehicles import build_cached
    return build_cached(vehicle, options_json)


def _trim_chunk(task):
    """Worker side: trim one chunk -> (chunk index, rows, columns, linear models or None)."""
    from ..analysis.sweep import sweep
    model = _model(task["vehicle"], task["options"])
    kind = "altitudes_ft" if task["kind"] == "grid" else "qbars_psf"
    res = sweep(model, task["machs"], **{kind: [task["line"]]}, mode=task["mode"], **task["spec"])
    lins = None
    if task.get("linearize"):
        from ..analysis.linearize import linearize
        lins = [linearize(r) if r.success else None for r in res.results]
    return task["index"], res.table.edge_rows(), res.table.edge_columns(), lins      # as the Parquet file holds them


def chunks(machs, lines, chunk_size):
    """(index, machs, line) of every chunk, in grid order (line by line, Mach ascending)."""
    out = []
    for line in lines:
        for k in range(0, len(machs), chunk_size):
            out.append((len(out), list(machs[k:k + chunk_size]), line))
    return out


def fingerprint(vehicle, options, machs, line, mode, spec_options, chunk_size):
    """What produces a sweep's rows (:mod:`.results`): a resume of another grid, chunking, vehicle,
    option, trim mode or package version is refused.  ``line``: ``{"altitude_ft": [...]}`` or
    ``{"dynamic_pressure_psf": [...]}``."""
    return {"command": "sweep", "package": __version__, "vehicle": vehicle,
            "vehicle_options": json.loads(json.dumps(options or {}, sort_keys=True)),
            "grid": {"mach": [float(m) for m in machs], **{k: [float(v) for v in vs] for k, vs in line.items()}},
            "mode": mode, "trim": dict(spec_options or {}), "chunk": chunk_size}


def distributed_sweep(vehicle, options, machs, altitudes_ft=None, qbars_psf=None, mode="level", spec_options=None,
                      workers=None, scheduler=None, chunk_size=25, out=None, resume=False, progress=True,
                      linearize=False):
    """Trim the grid on Dask (or serially with ``workers=1``) -> (columns, rows in grid order, stats).

    ``out``: the Parquet file to write (parts beside it while running); ``resume``: skip the chunks
    already written there.  ``stats``: ``{chunks, run_chunks, points, wall_s, trims_per_s}``, and with
    ``linearize`` ``linear_models``: the exact linear model of every trimmed point, in grid order
    (None where the point did not trim; not with ``resume``: the parts hold the rows only).
    """
    if linearize and resume:
        raise GHVInputError("linearize: not with --resume (the parts of a run keep its rows, not its linear models)")
    if (altitudes_ft is None) == (qbars_psf is None):
        raise GHVInputError("sweep: give either altitudes or dynamic pressures")
    if not (isinstance(chunk_size, int) and chunk_size >= 1):
        raise GHVInputError(f"chunk_size: a positive integer is required, got {chunk_size!r}")
    kind = "grid" if altitudes_ft is not None else "corridor"
    lines = [float(v) for v in (altitudes_ft if altitudes_ft is not None else qbars_psf)]
    machs = [float(m) for m in machs]
    opts_json = json.dumps(options or {}, sort_keys=True)
    all_chunks = chunks(machs, lines, chunk_size)
    line_key = "altitude_ft" if kind == "grid" else "dynamic_pressure_psf"
    parts = Parts(out, resume, fingerprint(vehicle, options, machs, {line_key: lines}, mode, spec_options, chunk_size),
                  len(all_chunks))
    tasks = [(i, {"index": i, "vehicle": vehicle, "options": opts_json, "machs": ms, "line": line, "kind": kind,
                  "mode": mode, "spec": spec_options or {}, "linearize": bool(linearize)})
             for i, ms, line in all_chunks if i not in parts.done]
    total = sum(len(ms) for _, ms, _ in all_chunks)
    t0 = time.perf_counter()
    bar = Progress(total, "trims", already=len(parts.rows()), enabled=progress)
    lin_parts = {}
    try:
        for key, (i, rows, cols, lins) in run_tasks(_trim_chunk, tasks, workers, scheduler):
            parts.write(i, rows, cols)
            lin_parts[i] = lins
            bar.add(len(rows))
    except Interrupted as exc:
        bar.close()
        raise parts.interrupted(exc, len(all_chunks)) from None
    bar.close()
    rows, columns = parts.rows(), parts.columns()
    wall = time.perf_counter() - t0
    stats = {"chunks": len(all_chunks), "run_chunks": len(tasks), "points": len(rows), "wall_s": wall,
             "trims_per_s": len(tasks) and sum(len(t[1]["machs"]) for t in tasks) / max(wall, 1e-9)}
    if linearize:
        stats["linear_models"] = [m for i in sorted(lin_parts) for m in lin_parts[i]]
    parts.finish({"grid": {"mach": machs, line_key: lines},
                  "kind": kind, "mode": mode, "vehicle": vehicle, "vehicle_options": options or {},
                  "model_info": _model(vehicle, opts_json).info, "units": "in the column names"})
    return columns, rows, stats
