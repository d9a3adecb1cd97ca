"""Admissibility rules: what a vehicle declares of where its model is physics.

A vehicle lists its rules (``Vehicle.admissibility``); the audit of a result
(:mod:`ghv_casadi.analysis.audit`) checks every sample against them.
"""
from dataclasses import dataclass


@dataclass(frozen=True)
class Rule:
    """One admissibility rule on a signal (a state, control or output of the model, by name).

    Attributes
    ----------
    name : str
        What is checked, in words ("drag is not negative").
    signal : str
        The signal checked.
    lower, upper : float or None
        Bounds on it (the signal's unit).
    upper_signal : str or None
        Another signal the first may not exceed (e.g. ``isp`` <= ``isp_limit``).
    active : (str, float) or None
        Only where this signal exceeds this value (e.g. ``('fuel_flow', 1e-3)``: where fuel flows).
    monotone : {'non_increasing', None}
        The signal may not rise from sample to sample (e.g. the weight).
    kind : {'physics', 'data', 'limit', 'margin', 'node'}
        Physics forbids it / outside the data / a flight limit / a control margin / a condition
        checked at the collocation nodes only.
    tolerance : float
        Absolute tolerance of the rule (the signal's unit): round-off, a corner's rounding.
    """

    name: str
    signal: str
    lower: float = None
    upper: float = None
    upper_signal: str = None
    active: tuple = None
    monotone: str = None
    kind: str = "physics"
    tolerance: float = 1e-9
