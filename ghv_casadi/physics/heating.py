"""Aerodynamic heating: the stagnation-point heating rate.

Chapman's correlation in the form of Betts' shuttle benchmark (Betts 2010, Example 6.1; see
``docs/references.md``)::

    q = 17700 sqrt(rho / R_n) (1e-4 V)^3.07     [BTU/(ft^2 s)]

with rho in slug/ft^3, V in ft/s and R_n the nose radius in ft (Betts' shuttle uses R_n = 1 ft).
"""
import casadi as ca


def stagnation_heating_rate(density_slug_ft3, speed_ft_s, nose_radius_ft=1.0):
    """Stagnation-point heating rate [BTU/(ft^2 s)] (CasADi expression or float)."""
    return 17700.0 * ca.sqrt(density_slug_ft3 / nose_radius_ft) * (1e-4 * speed_ft_s) ** 3.07
