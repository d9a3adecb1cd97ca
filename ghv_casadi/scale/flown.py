"""A plan flown in 6-DOF under dispersions: does the trajectory survive a real vehicle with real errors?

:func:`fly_dispersed` draws the dispersions of a Monte Carlo file's ``[dispersions]`` table (the
vehicle's parameters — aerodynamic scales and offsets per regime, density, c.g., inertia — and the
weight; :func:`ghv_casadi.scale.montecarlo.draw`: sample k's values depend on the seed and k only)
and flies the *nominal* plan with each dispersed vehicle
(:func:`~ghv_casadi.optimal_control.flight.fly_solution`): the guidance is designed on the nominal
point mass and does not know the dispersion; the lateral SAS is designed on the nominal vehicle;
the dynamic-inversion alpha hold inverts the flown model itself (an idealisation of an inner loop
with a perfect onboard model).  Per sample: whether the flight completes, the largest deviations
from the plan, the corridor, the first surface saturation.  Which dispersion drives the failures:
the correlation of each drawn value with the largest altitude deviation.

Serial (one process); the samples are independent, so the Dask runner of :mod:`.montecarlo` could
take them (not built).
"""
from dataclasses import dataclass

import numpy as np

from ..errors import GHVInputError
from .montecarlo import draw


@dataclass
class DispersedFlights:
    """The flights of :func:`fly_dispersed`: ``rows`` (a dict a sample: ``sample``, ``drawn_<name>``,
    ``completed``, ``flown_s``, ``altitude_dev_ft``, ``mach_dev``, ``qbar_dev_psf``, ``in_corridor``,
    ``saturation_s``), ``fraction_completed``, ``fraction_in_corridor`` and ``drivers`` (``{name:
    correlation of the drawn value with the altitude deviation}``, largest magnitude first)."""

    rows: list
    fraction_completed: float
    fraction_in_corridor: float
    drivers: dict


def fly_dispersed(solution, model, dispersions, samples, seed, guidance="tvlqr", dt_s=0.01, compile="auto",
                  progress=None):
    """Fly ``solution``'s plan with ``model`` (a 6-DOF of its vehicle) ``samples`` times under
    ``dispersions`` (``{name: {'distribution': 'normal', 'sigma': s} | {'distribution': 'uniform',
    'half_width': h}}`` in library units, names of the model's parameters or ``weight``) drawn from
    ``seed`` -> :class:`DispersedFlights` (see the module docstring).  ``compile``: as
    :func:`~ghv_casadi.optimal_control.flight.fly_solution`'s (each sample's closed loop is its own
    graph, its trimmed start built in: compiled, every sample pays the compile; ``'off'`` runs them in
    CasADi's virtual machine)."""
    from ..optimal_control.flight import fly_solution
    samples = int(samples)
    if not 1 <= samples <= 10000:
        raise GHVInputError(f"samples: must be 1..10,000, got {samples}")
    nominal_p = np.asarray(solution.phases[0].phase.params, float)
    nominal = {name: float(nominal_p[i]) for i, name in enumerate(model.params.names)}
    nominal["weight"] = 0.0                    # the weight's draw is an offset on the plan's
    for name in dispersions:
        if name not in nominal:
            raise GHVInputError(f"dispersions: {name!r} is not a parameter of {model.name} "
                                f"({', '.join(model.params.names)}) or the weight")
    rows = []
    for k, values in enumerate(draw(dispersions, nominal, samples, seed)):
        p = nominal_p.copy()
        for name, v in values.items():
            if name != "weight":
                p[model.params.names.index(name)] = v
        chk = fly_solution(solution, model, dt_s=dt_s, guidance=guidance, params=p,
                           weight_offset_lbf=values.get("weight", 0.0), compile=compile)
        s = chk.summary()
        c = s["corridor"]
        rows.append({"sample": k, **{f"drawn_{n}": v for n, v in values.items()},
                     "completed": s["status"] == "completed", "flown_s": s["flown_s"],
                     "altitude_dev_ft": s["max_deviation"]["altitude_ft"], "mach_dev": s["max_deviation"]["mach"],
                     "qbar_dev_psf": s["max_deviation"]["dynamic_pressure_psf"],
                     "in_corridor": bool(c["inside"]) if c else None, "saturation_s": s["surface_saturation_s"]})
        if progress:
            progress(k + 1, samples)
    dev = np.array([r["altitude_dev_ft"] for r in rows])
    drivers = {}
    for name in sorted(dispersions):
        v = np.array([r[f"drawn_{name}"] for r in rows])
        drivers[name] = float(np.corrcoef(v, dev)[0, 1]) if samples > 2 and np.std(v) > 0 and np.std(dev) > 0 \
            else float("nan")
    drivers = dict(sorted(drivers.items(), key=lambda kv: -abs(kv[1]) if np.isfinite(kv[1]) else 0.0))
    corridor = [r["in_corridor"] for r in rows if r["in_corridor"] is not None]
    return DispersedFlights(rows, float(np.mean([r["completed"] for r in rows])),
                            float(np.mean(corridor)) if corridor else float("nan"), drivers)
