"""Three-degree-of-freedom point mass over a spherical rotating Earth (trajectory model).

State: altitude h [ft], longitude [rad], latitude [rad], speed V [ft/s, Earth-relative],
flight-path angle gamma [rad], heading psi [rad, from north towards east].

The equations are formed from the vector equation in the local NED frame,

    dv/dt|_NED = F/m + g - 2 omega_ie x v - omega_ie x (omega_ie x r) - omega_en x v,

projected on e_V = [cos g cos psi, cos g sin psi, -sin g], e_gamma = d e_V / d gamma (up, normal
to v in the vertical plane) and e_psi = [-sin psi, cos psi, 0]:  dV/dt = a . e_V,
dgamma/dt = a . e_gamma / V, dpsi/dt = a . e_psi / (V cos gamma).  With omega_ie = 0 they reduce
to the textbook form (e.g. Betts, *Practical Methods*, 2nd ed., eqs. 6.1-6.6; Vinh, *Optimal
Trajectories in Atmospheric Flight*, ch. 2).  Keeping the vector form makes the Coriolis and
centrifugal terms exact by construction rather than by hand-derived trigonometry.

The applied force is given as ``f_along`` (along the velocity, e.g. T cos(alpha) - D) and
``f_normal`` (normal to it in the plane of symmetry, e.g. L + T sin(alpha)), rotated about the
velocity by the bank angle ``bank`` (positive bank turns right, increasing psi).
"""
import casadi as ca

from ..frames import cross


def point_mass(x, f_along, f_normal, bank, mass, earth):
    """d/dt [h, lon, lat, V, gamma, psi] for the point mass (see the module docstring)."""
    h, lat, V, gam, psi = x[0], x[2], x[3], x[4], x[5]
    r = earth.radius_ft + h
    cg, sg, cp, sp = ca.cos(gam), ca.sin(gam), ca.cos(psi), ca.sin(psi)
    e_v = ca.vertcat(cg * cp, cg * sp, -sg)
    e_g = ca.vertcat(-sg * cp, -sg * sp, -cg)
    e_p = ca.vertcat(-sp, cp, 0)
    v_n = V * e_v
    w_ie = earth.rotation_rad_s * ca.vertcat(ca.cos(lat), 0, -ca.sin(lat))
    w_en = ca.vertcat(v_n[1] / r, -v_n[0] / r, -v_n[1] * ca.tan(lat) / r)
    r_n = ca.vertcat(0, 0, -r)
    force = f_along * e_v + f_normal * (ca.cos(bank) * e_g + ca.sin(bank) * e_p)
    acc = (force / mass + ca.vertcat(0, 0, earth.mu_ft3_s2 / (r * r))
           - 2 * cross(w_ie, v_n) - cross(w_ie, cross(w_ie, r_n)) - cross(w_en, v_n))
    vdot = ca.dot(acc, e_v)
    gdot = ca.dot(acc, e_g) / V
    pdot = ca.dot(acc, e_p) / (V * cg)
    return ca.vertcat(V * sg, V * cg * sp / (r * ca.cos(lat)), V * cg * cp / r, vdot, gdot, pdot)
