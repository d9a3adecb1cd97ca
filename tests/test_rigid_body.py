"""Rigid-body physics: invariants, free fall, frames, Coriolis, flat vs spherical Earth."""
import casadi as ca
import numpy as np
import pytest

from ghv_casadi.analysis.simulate import simulate
from ghv_casadi.core.model import Model
from ghv_casadi.core.signals import Signal
from ghv_casadi.physics.earth import SphericalEarth
from ghv_casadi.physics.eom import rigid_body as rb
from ghv_casadi.physics.frames import (
    body_velocity,
    dcm_body_to_ned,
    euler_from_quaternion,
    quaternion_from_euler,
    wind_angles,
)

J = np.array([[8.0e5, 0.0, -2.0e4], [0.0, 8.0e6, 0.0], [-2.0e4, 0.0, 8.2e6]])   # with a product of inertia


def _rigid_model(kind, force_b=(0.0, 0.0, 0.0), moment_b=(0.0, 0.0, 0.0), mass=1e4, gravity=32.174,
                 earth=None, gain=1.0):
    names = rb.FLAT_STATES if kind == "flat" else rb.SPHERICAL_STATES
    x = ca.SX.sym("x", 13)
    u = ca.SX.sym("u", 0)
    p = ca.SX.sym("p", 0)
    F, M = ca.DM(force_b), ca.DM(moment_b)
    if kind == "flat":
        xdot, _, _ = rb.flat_earth(x, F, M, mass, ca.DM(J), gravity, gain)
    else:
        xdot, _, _ = rb.spherical_earth(x, F, M, mass, ca.DM(J), earth, gain)
    C = dcm_body_to_ned(x[3:7])
    H_ned = ca.mtimes(C, ca.mtimes(ca.DM(J), x[7:10]))
    w = x[7:10]
    energy = 0.5 * ca.dot(w, ca.mtimes(ca.DM(J), w))
    f = ca.Function(kind, [x, u, p], [xdot, ca.vertcat(H_ned, energy, ca.norm_2(x[3:7]))], ["x", "u", "p"],
                    ["xdot", "y"])
    states = [Signal(n, "-", 1, -np.inf, np.inf, n) for n in names]
    outs = [Signal(n, "-", 1, -np.inf, np.inf, n) for n in ("Hn", "He", "Hd", "energy", "qnorm")]
    return Model(kind, f, states, [], [], outs, [], {})


def _x0(kind="flat", v=(0, 0, 0), euler=(0.1, -0.2, 0.3), w=(0.3, 0.05, -0.2), pos=(0, 0, 10000.0)):
    q = np.asarray(quaternion_from_euler(*euler)).ravel()
    return np.concatenate([v, q, w, pos])


def test_torque_free_rigid_body_conserves_energy_and_angular_momentum():
    model = _rigid_model("flat", gravity=0.0, gain=0.0)
    sim = simulate(model, _x0(), [], 60.0, 0.005)
    H = sim.y[:, :3]
    E = sim.output("energy")
    assert np.max(np.abs(E / E[0] - 1)) < 1e-9
    assert np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0]) < 1e-8
    # and the motion is not trivial: the body rates change (J not symmetric)
    assert np.ptp(sim.state("p")) > 0.01


def test_quaternion_norm_under_integration():
    model = _rigid_model("flat", moment_b=(2e4, -5e4, 3e4), gain=0.0)
    sim = simulate(model, _x0(), [], 30.0, 0.01)
    assert np.max(np.abs(sim.output("qnorm") - 1.0)) < 1e-9
    # with the norm-keeping term, a perturbed quaternion returns to the unit sphere
    model = _rigid_model("flat", moment_b=(2e4, -5e4, 3e4), gain=1.0)
    x0 = _x0()
    x0[3:7] *= 1.02
    sim = simulate(model, x0, [], 5.0, 0.01)
    assert abs(sim.output("qnorm")[-1] - 1.0) < 1e-4


def test_free_fall():
    model = _rigid_model("flat", gain=1.0)
    x0 = _x0(euler=(0.2, 0.4, -1.0), w=(0, 0, 0), pos=(0, 0, 50000.0))
    sim = simulate(model, x0, [], 20.0, 0.01)
    t = sim.t
    np.testing.assert_allclose(sim.state("altitude"), 50000.0 - 0.5 * 32.174 * t ** 2, rtol=1e-10)
    C = np.array(dcm_body_to_ned(x0[3:7]))
    v_ned = (C @ sim.x[-1, 0:3])
    np.testing.assert_allclose(v_ned, [0, 0, 32.174 * 20.0], atol=1e-8)


def test_frames_round_trips():
    rng = np.random.default_rng(3)
    for _ in range(50):
        phi, theta, psi = rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)
        q = quaternion_from_euler(phi, theta, psi)
        back = [float(v) for v in euler_from_quaternion(q)]
        np.testing.assert_allclose(back, [phi, theta, psi], atol=1e-12)
        C = np.array(dcm_body_to_ned(q))
        np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(C) == pytest.approx(1.0)
        V, a, b = rng.uniform(100, 2e4), rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2)
        out = [float(v) for v in wind_angles(body_velocity(V, a, b))]
        np.testing.assert_allclose(out, [V, a, b], rtol=1e-12)
    # pitch up by theta: body x points up-forward in NED
    C = np.array(dcm_body_to_ned(quaternion_from_euler(0, 0.5, 0)))
    np.testing.assert_allclose(C @ [1, 0, 0], [np.cos(0.5), 0, -np.sin(0.5)], atol=1e-15)


def _level_rates(earth, lat, v_ned):
    """Body rates (body = local NED) that keep the body locally level: omega_ie + omega_en."""
    r = earth.radius_ft
    w_ie = earth.rotation_rad_s * np.array([np.cos(lat), 0, -np.sin(lat)])
    w_en = np.array([v_ned[1] / r, -v_ned[0] / r, -v_ned[1] * np.tan(lat) / r])
    return w_ie + w_en


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_coriolis_sign_and_size_east_west_at_equator(direction):
    earth = SphericalEarth()
    mass = 1e4
    model = _rigid_model("spherical", earth=earth, mass=mass)
    V = 3000.0 * direction
    v_ned = np.array([0.0, V, 0.0])
    x = _x0("spherical", v=v_ned, euler=(0, 0, 0), w=_level_rates(earth, 0.0, v_ned), pos=(0.0, 0.0, 0.0))
    xdot, _ = model(x, [])
    W, r, g = earth.rotation_rad_s, earth.radius_ft, earth.mu_ft3_s2 / earth.radius_ft ** 2
    # down acceleration: gravity less centrifugal (V^2/r, Omega^2 r) less the Coriolis 2 Omega V (Eotvos)
    assert xdot[2] == pytest.approx(g - V * V / r - W * W * r - 2 * W * V, rel=1e-12)
    assert abs(xdot[1]) < 1e-12


def test_coriolis_deflects_northward_motion_to_the_right():
    earth = SphericalEarth()
    model = _rigid_model("spherical", earth=earth)
    lat, V = np.radians(45.0), 2000.0
    v_ned = np.array([V, 0.0, 0.0])
    x = _x0("spherical", v=v_ned, euler=(0, 0, 0), w=_level_rates(earth, lat, v_ned), pos=(lat, 0.0, 0.0))
    xdot, _ = model(x, [])
    assert xdot[1] == pytest.approx(2 * earth.rotation_rad_s * np.sin(lat) * V, rel=1e-9)   # east: to the right


def test_flat_and_spherical_earth_agree_at_low_speed_over_short_times():
    R = SphericalEarth().radius_ft
    g = 32.174
    force = (3.0e4, 500.0, -3.1e5)     # lift nearly supports the weight of 1e4 slug
    flat = _rigid_model("flat", force_b=force, gravity=g)
    W, t, V = 7.2921159e-5, 10.0, 410.0
    # non-rotating: only the curvature differs (x^2 / 2R ~ 0.4 ft over 4,000 ft); rotating: the
    # centrifugal and Coriolis accelerations Omega^2 R + 2 Omega V over t^2 / 2 (~ 8.5 ft)
    for rotation, tol_ft in ((0.0, 1.0), (W, 0.5 * (W * W * R + 2 * W * V) * t * t + 1.0)):
        earth = SphericalEarth(mu_ft3_s2=g * R * R, radius_ft=R, rotation_rad_s=rotation)
        sph = _rigid_model("spherical", force_b=force, earth=earth)
        v, euler, w = (400.0, 10.0, 5.0), (0.02, 0.05, 0.3), (0.001, 0.002, -0.001)
        a = simulate(flat, _x0("flat", v=v, euler=euler, w=w, pos=(0, 0, 1000.0)), [], 10.0, 0.01)
        b = simulate(sph, _x0("spherical", v=v, euler=euler, w=w, pos=(0.3, 0.0, 1000.0)), [], 10.0, 0.01)
        north = (b.state("latitude") - 0.3) * R
        east = b.state("longitude") * R * np.cos(0.3)
        assert np.max(np.abs(north - a.state("north"))) < tol_ft
        assert np.max(np.abs(east - a.state("east"))) < tol_ft
        assert np.max(np.abs(b.state("altitude") - a.state("altitude"))) < tol_ft
