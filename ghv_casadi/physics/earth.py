"""Earth models: flat (constant gravity) and spherical rotating (inverse-square gravity)."""
from dataclasses import dataclass

from ..units import G0_FT_S2, M_PER_FT


@dataclass(frozen=True)
class SphericalEarth:
    """A spherical, rotating Earth.

    Attributes
    ----------
    mu_ft3_s2 : float
        Gravitational parameter [ft^3/s^2]; default WGS-84 GM = 3.986004418e14 m^3/s^2.
    radius_ft : float
        Radius [ft]; default the mean Earth radius 6,371,000 m (IUGG).
    rotation_rad_s : float
        Rotation rate [rad/s]; default 7.2921159e-5 (WGS-84).  Zero gives a non-rotating Earth.
    """

    mu_ft3_s2: float = 3.986004418e14 / M_PER_FT ** 3
    radius_ft: float = 6371000.0 / M_PER_FT
    rotation_rad_s: float = 7.2921159e-5

    def as_dict(self):
        return {"earth": "spherical", "mu_ft3_s2": self.mu_ft3_s2, "radius_ft": self.radius_ft,
                "rotation_rad_s": self.rotation_rad_s}


@dataclass(frozen=True)
class FlatEarth:
    """A flat, non-rotating Earth with constant gravity ``gravity_ft_s2`` (default standard g0)."""

    gravity_ft_s2: float = G0_FT_S2

    def as_dict(self):
        return {"earth": "flat", "gravity_ft_s2": self.gravity_ft_s2}
