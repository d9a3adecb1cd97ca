"""Energy and propellant budget of a trajectory: the independent checks of a headline fuel figure.

For each phase of a solved trajectory (sampled densely, integrated by the trapezoidal rule):

* **propellant**: W0 - W1 from the weight state [lbf, = lbm at g0], split into oxidiser (the
  integral of the ``oxidiser_flow`` output, if the model has one) and fuel;
* **effective Isp** = total impulse / propellant burned, the integral of thrust over the weight
  lost [s]; it can be no higher than the highest Isp the engine shows along the phase (the ``isp``
  output), which itself must be within the engine's physical class;
* **rocket equation**: the ideal velocity gain dv = integral of T g0 / W dt [ft/s] is at most
  g0 Isp_max ln(W0 / W1), with equality for a constant Isp (Tsiolkovsky; g0 = 32.174 ft/s^2);
* **energy**: the vehicle's mechanical energy E = m e with e = V^2/2 + mu (1/R - 1/r) -
  Omega^2 cos^2(lat) (r^2 - R^2) / 2 (kinetic energy relative to the rotating Earth plus the
  gravitational and centrifugal potential above the surface, zero at rest on the ground; in the
  rotating frame the Coriolis force does no work).  What the vehicle gains, E1 - E0, cannot exceed
  the heat the fuel burned can release (first law; the exhaust and the air keep non-negative
  energy): E1 - E0 <= eta Q, Q = heating value x fuel burned, with eta <= 1.  The ratio is the
  overall efficiency of the propulsion (chemical energy to vehicle energy).

Generic: it reads the states ``weight``, ``velocity`` (or ``airspeed``), ``altitude`` and, where
present, ``latitude``; the outputs ``thrust``, ``isp`` and ``oxidiser_flow``; and the Earth of the
model's ``info`` (``mu_ft3_s2``, ``radius_ft``, ``rotation_rad_s``; else a flat Earth at g0).
"""
from dataclasses import asdict, dataclass

import numpy as np

from ..units import G0_FT_S2

#: 1 BTU in ft lbf
FT_LBF_PER_BTU = 778.169


@dataclass(frozen=True)
class PhaseBudget:
    """The budget of one phase (see the module docstring); all in library units."""

    phase: str
    duration_s: float
    propellant_lbf: float
    oxidiser_lbf: float
    fuel_lbf: float
    impulse_lbf_s: float
    effective_isp_s: float
    max_isp_s: float
    ideal_delta_v_ft_s: float
    rocket_equation_delta_v_ft_s: float
    energy_gain_ft_lbf: float
    fuel_heat_ft_lbf: float
    efficiency: float

    def as_dict(self):
        return asdict(self)


def _trapz(y, t):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def specific_energy(model, velocity_ft_s, altitude_ft, latitude_rad=0.0):
    """e [ft^2/s^2 = ft lbf per slug]: kinetic plus potential energy above the surface (module docstring)."""
    info = model.info
    v, h = np.asarray(velocity_ft_s, float), np.asarray(altitude_ft, float)
    if "mu_ft3_s2" in info:
        mu, R, w = info["mu_ft3_s2"], info["radius_ft"], info.get("rotation_rad_s", 0.0)
        r = R + h
        return 0.5 * v * v + mu * (1.0 / R - 1.0 / r) - 0.5 * (w * np.cos(latitude_rad)) ** 2 * (r * r - R * R)
    return 0.5 * v * v + G0_FT_S2 * h


def phase_budget(phase_solution, heating_value_btu_per_lbm, per_interval=20):
    """:class:`PhaseBudget` of one :class:`~ghv_casadi.optimal_control.solution.PhaseSolution`."""
    ps = phase_solution
    m = ps.model
    t, x, _, y = ps.dense(per_interval)
    st, out = m.states.names, m.outputs.names
    W = x[st.index("weight")]
    V = x[st.index("velocity")] if "velocity" in st else y[out.index("airspeed")]
    h = x[st.index("altitude")]
    lat = x[st.index("latitude")] if "latitude" in st else 0.0
    T = y[out.index("thrust")]
    isp = y[out.index("isp")]
    ox = _trapz(y[out.index("oxidiser_flow")], t) if "oxidiser_flow" in out else 0.0
    burned = float(W[0] - W[-1])
    impulse = _trapz(T, t)
    dv = _trapz(T * G0_FT_S2 / W, t)
    isp_max = float(np.max(isp))
    e = specific_energy(m, V, h, lat)
    gain = float(W[-1] * e[-1] - W[0] * e[0]) / G0_FT_S2
    fuel = burned - ox
    heat = heating_value_btu_per_lbm * FT_LBF_PER_BTU * fuel
    return PhaseBudget(ps.phase.name, float(t[-1] - t[0]), burned, ox, fuel, impulse,
                       impulse / burned if burned > 0 else float("nan"), isp_max, dv,
                       G0_FT_S2 * isp_max * float(np.log(W[0] / W[-1])), gain, heat,
                       gain / heat if heat > 0 else float("nan"))


def trajectory_budget(solution, heating_value_btu_per_lbm, per_interval=20):
    """Per-phase :class:`PhaseBudget` of a solution, and the whole trajectory's as the last entry
    (named ``'total'``: sums, the overall effective Isp and efficiency)."""
    phases = [phase_budget(ps, heating_value_btu_per_lbm, per_interval) for ps in solution.phases]
    burned = sum(p.propellant_lbf for p in phases)
    heat = sum(p.fuel_heat_ft_lbf for p in phases)
    gain = sum(p.energy_gain_ft_lbf for p in phases)
    impulse = sum(p.impulse_lbf_s for p in phases)
    total = PhaseBudget("total", sum(p.duration_s for p in phases), burned, sum(p.oxidiser_lbf for p in phases),
                        sum(p.fuel_lbf for p in phases), impulse, impulse / burned if burned > 0 else float("nan"),
                        max(p.max_isp_s for p in phases), sum(p.ideal_delta_v_ft_s for p in phases),
                        sum(p.rocket_equation_delta_v_ft_s for p in phases), gain, heat,
                        gain / heat if heat > 0 else float("nan"))
    return phases + [total]
