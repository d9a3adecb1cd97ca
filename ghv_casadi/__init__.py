"""ghv_casadi: flight dynamics and optimal control of the NASA winged-cone Generic Hypersonic Vehicle.

The equations of motion, the aerodynamic fits and the engine curves are CasADi symbolic graphs.
Units inside the library: ft, slug, lbf, s, angles in rad (see :mod:`ghv_casadi.units`).

Quick start::

    import ghv_casadi as ghv
    model = ghv.ghv_model("flat")          # flat-Earth 6-DOF; also "spherical", "point_mass"
    xdot, y = model(x, u)                  # numeric; model.f is the casadi.Function f(x, u, p)
"""
from ._version import __version__
from .aero.keshmiri import AeroOptions
from .atmosphere import US76, ExponentialAtmosphere
from .earth import FlatEarth, SphericalEarth
from .errors import DataFileError, GHVInputError
from .propulsion import PropulsionOptions

__all__ = ["__version__", "ghv_model", "wang_stengel_model", "AeroOptions", "PropulsionOptions", "US76",
           "ExponentialAtmosphere", "FlatEarth", "SphericalEarth", "GHVInputError", "DataFileError"]


def ghv_model(eom="flat", **options):
    """The GHV as a :class:`~ghv_casadi.model.Model`; see :func:`ghv_casadi.vehicles.ghv.build`."""
    from .vehicles.ghv import build
    return build(eom, **options)


def wang_stengel_model():
    """The Wang-Stengel longitudinal model; see :mod:`ghv_casadi.vehicles.wang_stengel`."""
    from .vehicles.wang_stengel import build
    return build()
