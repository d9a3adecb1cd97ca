"""Export of trims and linear models: MATLAB/Octave ``.mat``, JSON; files written atomically.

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
import datetime as _dt
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from ._version import __version__
from .errors import GHVInputError


def _atomic_write(path, writer, mode="wb"):
    """Write via a temporary file in the same folder, renamed into place (no partial files)."""
    path = Path(path)
    if not path.parent.exists():
        raise GHVInputError(f"output: folder {str(path.parent)!r} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as fh:
            writer(fh)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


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
    return {"package_version": __version__, "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(),
            **lin.metadata}


def mat_dict(lin):
    """The dictionary written to ``.mat`` for one :class:`~ghv_casadi.linearize.LinearModel`."""
    col = lambda v: np.asarray(v, dtype=float).reshape(-1, 1)  # noqa: E731
    return {"A": np.asarray(lin.A, float), "B": np.asarray(lin.B, float), "C": np.asarray(lin.C, float),
            "D": np.asarray(lin.D, float), "StateName": _cell(lin.state_names), "InputName": _cell(lin.input_names),
            "OutputName": _cell(lin.output_names), "StateUnit": _cell(lin.state_units),
            "InputUnit": _cell(lin.input_units), "OutputUnit": _cell(lin.output_units),
            "x0": col(lin.x0), "u0": col(lin.u0), "y0": col(lin.y0), "dx0": col(lin.dx0),
            "OperatingPoint": _matlab_struct(lin.operating_point), "Metadata": _matlab_struct(metadata(lin))}


def save_mat(lin, path):
    """Write one linear model to ``path`` (``.mat``), atomically."""
    from scipy.io import savemat
    data = mat_dict(lin)
    return _atomic_write(path, lambda fh: savemat(fh, data, do_compression=True, oned_as="column"))


def save_grid_mat(lins, grid, path):
    """Write N linear models of identical structure on a grid.

    Parameters
    ----------
    lins : list of LinearModel
    grid : dict
        ``{name: vector}`` of the grid coordinates of each model (length N), e.g.
        ``{'mach': [...], 'altitude_ft': [...]}``.
    """
    from scipy.io import savemat
    if not lins:
        raise GHVInputError("grid export: no linear models")
    first = lins[0]
    for lin in lins:
        if lin.state_names != first.state_names or lin.input_names != first.input_names or \
                lin.output_names != first.output_names:
            raise GHVInputError("grid export: every model must have the same states, inputs and outputs")
    stack = lambda attr: np.stack([np.asarray(getattr(m, attr), float) for m in lins], axis=-1)  # noqa: E731
    data = {"A": stack("A"), "B": stack("B"), "C": stack("C"), "D": stack("D"),
            "x0": np.stack([m.x0 for m in lins], axis=-1), "u0": np.stack([m.u0 for m in lins], axis=-1),
            "y0": np.stack([m.y0 for m in lins], axis=-1), "dx0": np.stack([m.dx0 for m in lins], axis=-1),
            "StateName": _cell(first.state_names), "InputName": _cell(first.input_names),
            "OutputName": _cell(first.output_names), "StateUnit": _cell(first.state_units),
            "InputUnit": _cell(first.input_units), "OutputUnit": _cell(first.output_units),
            "Grid": {k: np.asarray(v, float).reshape(-1, 1) for k, v in grid.items()},
            "Metadata": _matlab_struct(metadata(first))}
    return _atomic_write(path, lambda fh: savemat(fh, data, do_compression=True, oned_as="column"))


def linear_model_dict(lin, with_modes=True):
    """JSON-able dictionary of a linear model (and its modes)."""
    d = {"A": np.asarray(lin.A).tolist(), "B": np.asarray(lin.B).tolist(), "C": np.asarray(lin.C).tolist(),
         "D": np.asarray(lin.D).tolist(), "state_names": lin.state_names, "state_units": lin.state_units,
         "input_names": lin.input_names, "input_units": lin.input_units, "output_names": lin.output_names,
         "output_units": lin.output_units, "x0": list(map(float, lin.x0)), "u0": list(map(float, lin.u0)),
         "y0": list(map(float, lin.y0)), "dx0": list(map(float, lin.dx0)),
         "operating_point": _clean(lin.operating_point), "metadata": _clean(metadata(lin))}
    if with_modes:
        from .modes import modes
        d["modes"] = [m.as_dict() for m in modes(lin)]
    return d


def write_json(obj, path):
    """Write ``obj`` as JSON, atomically."""
    text = json.dumps(_clean(obj), indent=2) + "\n"
    return _atomic_write(path, lambda fh: fh.write(text), mode="w")
