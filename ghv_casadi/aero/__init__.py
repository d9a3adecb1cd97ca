"""Aerodynamic models of the GHV."""
