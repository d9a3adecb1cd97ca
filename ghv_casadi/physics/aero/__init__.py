"""Aerodynamic models of the GHV.

- :mod:`.keshmiri`: the three-regime polynomial database (AIAA 2005-6257) as CasADi expressions;
- :mod:`.tables`: the same database tabulated at the NASA TM-102610 breakpoints, B-spline interpolated;
- :mod:`.polynomial`: polynomial fits stored as data.
"""
