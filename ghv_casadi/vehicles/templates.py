"""Trim templates and flight-condition states for the two equation sets of :mod:`ghv_casadi.physics.eom`.

A vehicle built on the library's quaternion 6-DOF (states ``u, v, w, q0..q3, p, q, r``, then
``north, east`` on the flat Earth or ``latitude, longitude`` on the spherical one, ``altitude``,
and optionally ``weight`` and an engine-lag ``thrust_state``) gets its trim modes from
:class:`RigidBodyTemplates`, configured with what is its own: the symmetric control pairs, the
controls that are zero in wings-level flight, the control guesses and the angle-of-attack range
of its data.  The modes (Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, sec. 3.6):

* ``level`` / ``climb``: steady straight flight at a flight-path angle (wings level);
* ``turn``: steady coordinated level turn at a bank angle or a turn rate (flat Earth);
* ``pullup``: wings-level pull-up at a load factor, the instantaneous trim at the bottom of the
  manoeuvre (gamma = 0, flat Earth).

Wings-level modes fix the lateral variables at exactly zero and link the paired surfaces, so the
lateral equations hold exactly (by the model's symmetry) and the linear model decouples with exact
zeros.  On the spherical rotating Earth, ``level`` and ``climb`` are steady relative to the local
NED frame: the body turns with the Earth and follows the curvature (Euler-angle rates zero), so the
lift needed includes the centrifugal relief and the Coriolis term.
"""
from dataclasses import dataclass, field

import numpy as np

from ..errors import GHVInputError
from ..physics.frames import body_velocity, quaternion_from_euler
from ..units import G0_FT_S2, RAD2DEG

_QUAT = ("q0", "q1", "q2", "q3")


def _num(v):
    return np.asarray(v, dtype=float).ravel()


@dataclass(frozen=True)
class RigidBodyTemplates:
    """Trim templates of a quaternion 6-DOF model.

    Attributes
    ----------
    links : dict
        ``{control: other}``: controls that move together in wings-level flight (e.g. a right and a
        left elevon).
    wings_level_zero : tuple of str
        Controls fixed at zero in wings-level flight (e.g. the rudder).
    control_guess : dict
        ``{control: initial value}`` for the trim NLP.
    alpha_bounds_rad : (float, float)
        The angle-of-attack range of the model's data, a bound of every trim.
    alpha_note : str
        Why that range (reported when a trim ends on it).
    alpha_guess_rad : float
        Initial angle of attack.
    """

    links: dict = field(default_factory=dict)
    wings_level_zero: tuple = ()
    control_guess: dict = field(default_factory=dict)
    alpha_bounds_rad: tuple = (-np.pi / 2, np.pi / 2)
    alpha_note: str = "the limit of the model's data"
    alpha_guess_rad: float = 2.0 * np.pi / 180

    def state_at(self, model, speed_ft_s, altitude_ft, alpha_rad=0.0, beta_rad=0.0, weight_lbf=None,
                 heading_rad=0.0):
        """The state at a flight condition: body velocity from the wind angles, wings level, pitch
        = alpha (a level path), at the origin of position."""
        vb = _num(body_velocity(speed_ft_s, alpha_rad, beta_rad))
        q = _num(quaternion_from_euler(0.0, alpha_rad, heading_rad))
        values = {"u": vb[0], "v": vb[1], "w": vb[2], **dict(zip(_QUAT, q)), "altitude": altitude_ft}
        if weight_lbf is not None:
            values["weight"] = weight_lbf
        return model.state(values)

    def template(self, model, mode, speed_ft_s, mach, altitude_ft, weight_lbf=None, gamma_rad=0.0,
                 bank_rad=None, turn_rate_rad_s=None, load_factor=None, heading_rad=np.pi / 2, latitude_rad=0.0):
        """The TrimSpec fields of ``mode`` (see the module docstring)."""
        spherical = "latitude" in model.states
        cond = {"mach": mach, "altitude_ft": altitude_ft, "mode": mode}
        if weight_lbf is not None:
            cond["weight_lbf"] = weight_lbf
        derivs = dict.fromkeys(("u", "v", "w", "p", "q", "r"), 0.0)
        if "thrust_state" in model.states:
            derivs["thrust_state"] = 0.0
        fixed = {"altitude": altitude_ft}
        if weight_lbf is not None and "weight" in model.states:
            fixed["weight"] = weight_lbf
        bounds = {"alpha": tuple(self.alpha_bounds_rad)}
        notes = {"alpha": self.alpha_note}
        phi0, psi0 = 0.0, 0.0
        links = {}
        if spherical:
            if mode not in ("level", "climb"):
                raise GHVInputError(f"mode {mode!r}: the spherical-Earth trim does 'level' and 'climb' only")
            cond.update({"gamma_deg": gamma_rad * RAD2DEG, "heading_deg": heading_rad * RAD2DEG,
                         "latitude_deg": latitude_rad * RAD2DEG, "earth": "spherical, rotating"})
            fixed.update({"latitude": latitude_rad, "longitude": 0.0})
            outputs = {"mach": mach, "gamma": gamma_rad, "beta": 0.0, "psi": heading_rad, "quaternion_norm": 1.0,
                       "phi_dot": 0.0, "theta_dot": 0.0, "psi_dot": 0.0}
            psi0 = heading_rad
        else:
            fixed.update({"north": 0.0, "east": 0.0})
            outputs = {"mach": mach, "beta": 0.0, "psi": 0.0, "quaternion_norm": 1.0}
            if mode in ("level", "climb", "pullup"):
                fixed.update({"v": 0.0, "q1": 0.0, "q3": 0.0, "p": 0.0, "r": 0.0,
                              **dict.fromkeys(self.wings_level_zero, 0.0)})
                links = dict(self.links)
                outputs = {"mach": mach, "quaternion_norm": 1.0}
                derivs = {n: d for n, d in derivs.items() if n not in ("v", "p", "r")}
            if mode in ("level", "climb"):
                fixed["q"] = 0.0
                outputs["gamma"] = gamma_rad
                cond["gamma_deg"] = gamma_rad * RAD2DEG
            elif mode == "turn":
                outputs.update({"gamma": 0.0, "phi_dot": 0.0, "theta_dot": 0.0})
                if bank_rad is not None:
                    outputs["phi"] = bank_rad
                    phi0 = bank_rad
                    cond["bank_deg"] = bank_rad * RAD2DEG
                else:
                    outputs["psi_dot"] = turn_rate_rad_s
                    phi0 = np.arctan(speed_ft_s * turn_rate_rad_s / G0_FT_S2)
                    cond["turn_rate_deg_s"] = turn_rate_rad_s * RAD2DEG
                del outputs["psi"]   # the heading turns
            elif mode == "pullup":
                outputs.update({"gamma": 0.0, "load_factor": load_factor})
                cond["load_factor"] = load_factor
        alpha0 = self.alpha_guess_rad
        q = _num(quaternion_from_euler(phi0, alpha0 + gamma_rad, psi0))
        guess = {"u": speed_ft_s * np.cos(alpha0), "w": speed_ft_s * np.sin(alpha0), **dict(zip(_QUAT, q)),
                 **self.control_guess}
        return {"fixed": fixed, "bounds": bounds, "derivatives": derivs, "outputs": outputs, "guess": guess,
                "links": links, "condition": cond, "bound_notes": notes}
