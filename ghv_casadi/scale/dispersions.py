"""The draws of a Monte Carlo study and the check that a draw is one the model can represent
(:mod:`.montecarlo` for trims and trajectories, :mod:`.flown` for flights)."""
import numpy as np


def draw(dispersions, nominal, samples, seed, drawn_only=None):
    """``samples`` dicts of drawn values: sample k from
    ``numpy.random.default_rng(SeedSequence(seed).spawn(samples)[k])``, in the dispersions' sorted
    order (a sample's values depend on the seed and its index only); a ``normal`` dispersion
    N(nominal, sigma^2), a ``uniform`` one U(nominal - half_width, nominal + half_width).

    ``drawn_only``: more dispersions drawn in that order (so that the others' values are those of a
    study that disperses them all) and left out of the samples."""
    drawn_only = drawn_only or {}
    every = {**dispersions, **drawn_only}
    children = np.random.SeedSequence(seed).spawn(samples)
    out = []
    for child in children:
        rng = np.random.default_rng(child)
        vals = {}
        for name in sorted(every):
            d = every[name]
            z = rng.standard_normal() if d["distribution"] == "normal" else 2 * rng.random() - 1
            if name not in drawn_only:
                vals[name] = float(nominal[name] + d["sigma" if d["distribution"] == "normal" else "half_width"] * z)
        out.append(vals)
    return out


def invalid_draw(model, values):
    """Why a sample's drawn values lie outside what the model can represent (a parameter outside
    its stated range, a weight outside the weight state's bounds: e.g. below the empty weight), or
    None.  Such a sample is recorded as ``invalid`` with this reason: it is not clipped."""
    for name, v in values.items():
        if name != "weight":
            sig = model.params[name]
        elif "weight" in model.states:
            sig = model.states["weight"]
        else:
            continue
        if not sig.lower <= v <= sig.upper:
            return (f"drawn {name} = {v:.6g} {sig.unit} is outside the model's range "
                    f"[{sig.lower:g}, {sig.upper:g}]")
    return None
