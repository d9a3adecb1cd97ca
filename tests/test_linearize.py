"""Exact linear models at a trim: structure, AD against Keshmiri et al.'s finite differences, modes, partitions."""
import numpy as np
import pytest

from ghv_casadi import wang_stengel_model
from ghv_casadi.analysis import trim
from ghv_casadi.analysis.linearize import FlightCoordinates, linearize, linearize_fd
from ghv_casadi.analysis.modes import modes
from ghv_casadi.vehicles.ghv import build
from ghv_casadi.vehicles.ghv.propulsion import PropulsionOptions

D = np.pi / 180


@pytest.fixture(scope="module")
def m5(flat):
    r = trim.solve_trim(flat, trim.level(flat, 5.0, 65000.0))
    return r, linearize(r)


def test_default_sets_are_keshmiri_2006s(m5):
    _, lin = m5
    assert lin.state_names == ["airspeed", "altitude", "alpha", "theta", "q", "beta", "phi", "p", "r"]
    assert lin.input_names == ["throttle", "right_elevon", "left_elevon", "rudder", "canard"]
    assert np.all(np.asarray(lin.B)[:, 4] == 0.0)          # the canard is retracted at Mach 5
    assert lin.output_names == ["alpha", "q", "normal_accel"]
    assert lin.state_units[0] == "ft/s" and lin.output_units[2] == "ft/s^2"
    assert np.max(np.abs(lin.dx0)) < 1e-9


def test_structure_matches_keshmiri_2006s_model(m5):
    """Keshmiri et al., AIAA 2006-6694 (decoded from its Mach 5, 65,000 ft model): theta_dot = q; h_dot
    row +-V; V_dot/theta = -g; beta_dot/r = -cos(alpha); beta_dot/p = sin(alpha); alpha_dot/q = 1."""
    r, lin = m5
    A = lin.A
    i = {n: k for k, n in enumerate(lin.state_names)}
    V, a = r.output("airspeed"), r.output("alpha")
    assert A[i["theta"], i["q"]] == pytest.approx(1.0)
    assert A[i["altitude"], i["theta"]] == pytest.approx(V, rel=1e-9)
    assert A[i["altitude"], i["alpha"]] == pytest.approx(-V, rel=1e-9)
    assert A[i["airspeed"], i["theta"]] == pytest.approx(-32.174, rel=1e-4)
    assert A[i["beta"], i["r"]] == pytest.approx(-np.cos(a), rel=1e-9)
    assert A[i["beta"], i["p"]] == pytest.approx(np.sin(a), rel=1e-9)
    assert A[i["alpha"], i["q"]] == pytest.approx(1.0, rel=1e-3)
    # statically unstable in pitch with the c.g. aft of the moment reference (a property of the fits, tested)
    assert A[i["q"], i["alpha"]] > 0
    assert np.max(np.linalg.eigvals(A[:5, :5]).real) > 0.5


def test_exact_decoupling(m5):
    """Exact AD gives exact zeros where Keshmiri et al.'s finite differences gave 1e-13..1e-24."""
    _, lin = m5
    lon = [lin.state_names.index(n) for n in ("airspeed", "altitude", "alpha", "theta", "q")]
    lat = [lin.state_names.index(n) for n in ("beta", "phi", "p", "r")]
    assert np.all(lin.A[np.ix_(lon, lat)] == 0) and np.all(lin.A[np.ix_(lat, lon)] == 0)
    assert np.all(lin.B[np.ix_(lat, [0])] == 0)
    lo, la = lin.partition("longitudinal"), lin.partition("lateral")
    assert lo.state_names == ["airspeed", "altitude", "alpha", "theta", "q"]
    assert la.state_names == ["beta", "phi", "p", "r"] and "rudder" in la.input_names
    ev = np.sort_complex(np.concatenate([lo.eigenvalues(), la.eigenvalues()]))
    np.testing.assert_allclose(ev, np.sort_complex(lin.eigenvalues()), rtol=1e-9, atol=1e-12)


def test_ad_agrees_with_central_finite_differences(m5):
    r, lin = m5
    A, B, evals = linearize_fd(r)
    assert np.linalg.norm(A - lin.A) / np.linalg.norm(lin.A) < 1e-6
    assert np.linalg.norm(B - lin.B) / np.linalg.norm(lin.B) < 1e-6
    assert evals > 2 * (A.shape[1] + B.shape[1])


def test_flight_coordinates_round_trip(flat):
    fc = FlightCoordinates(flat)
    rng = np.random.default_rng(5)
    for _ in range(20):
        xe = np.zeros(len(fc.names))
        xe[:6] = [rng.uniform(1e3, 2e4), rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), rng.uniform(-1, 1),
                  rng.uniform(-1, 1), rng.uniform(-3, 3)]
        xe[6:] = rng.uniform(-1, 1, len(fc.names) - 6)
        back = np.asarray(fc.from_model(fc.to_model(xe))).ravel()
        np.testing.assert_allclose(back, xe, rtol=1e-12, atol=1e-12)


def test_flight_coordinates_dynamics_match_the_model(flat, m5):
    """xe_dot = J_h f: compare with a finite-difference time step of the model itself."""
    r, _ = m5
    fc = FlightCoordinates(flat)
    u = r.u.copy()
    u[1] -= 2 * D
    x = r.x
    xe_dot = np.asarray(fc.f(np.asarray(fc.from_model(x)).ravel(), u, r.p)[0]).ravel()
    dt = 1e-4
    f = lambda xx: np.asarray(flat.f(xx, u, r.p)[0]).ravel()  # noqa: E731
    x1 = x + dt * f(x)
    x_1 = x - dt * f(x)
    num = (np.asarray(fc.from_model(x1)).ravel() - np.asarray(fc.from_model(x_1)).ravel()) / (2 * dt)
    np.testing.assert_allclose(xe_dot, num, rtol=1e-4, atol=1e-7)


def test_modes_named(m5):
    _, lin = m5
    ms = modes(lin)
    names = [m.name for m in ms]
    # at Mach 5 the GHV is directionally unstable (a divergent Dutch-roll root) and its roll mode is
    # coupled with the stable Dutch-roll branch into one oscillation: named by participation
    for expected in ("short period (real)", "phugoid", "height mode", "Dutch roll (real)", "roll-Dutch roll (coupled)",
                     "spiral"):
        assert expected in names, names
    sp = [m for m in ms if m.name.startswith("short period")]
    assert any(not m.stable for m in sp)           # statically unstable short period
    assert sum(2 if m.eigenvalue.imag else 1 for m in ms) == lin.A.shape[0]
    ph = next(m for m in ms if m.name == "phugoid")
    assert ph.period_s == pytest.approx(2 * np.pi / abs(ph.eigenvalue.imag))
    # phugoid with the density gradient (Etkin & Reid, Dynamics of Flight; Regan & Anandakrishnan):
    # omega^2 ~ 2 (g/V)^2 + g / H_rho with H_rho the local density scale height.  At Mach 5 the gradient
    # term is 17 times Lanchester's, so the period is ~ 1/4 of pi sqrt(2) V / g.
    from ghv_casadi.physics.atmosphere import US76
    V, h, g = lin.operating_point.value("velocity"), lin.operating_point.value("altitude"), 32.174
    rho = US76(smooth=False)(np.array([h - 100.0, h + 100.0]))["density"]
    H = 200.0 / np.log(rho[0] / rho[1])
    omega = np.sqrt(2 * (g / V) ** 2 + g / H)
    assert ph.period_s == pytest.approx(2 * np.pi / omega, rel=0.1)
    assert ph.period_s < 0.3 * np.pi * np.sqrt(2) * V / g


def test_wang_stengel_linear_model_and_engine_mode():
    ws = wang_stengel_model()
    r = trim.solve_trim(ws, trim.level(ws, 15.0, 110000.0))
    lin = linearize(r)
    assert lin.state_names == ["velocity", "gamma", "altitude", "alpha", "q", "engine_setting", "engine_setting_rate"]
    ms = modes(lin)
    engine = [m for m in ms if m.name == "engine"]
    assert engine and engine[0].natural_frequency_rad_s == pytest.approx(20.0, rel=1e-6)
    assert engine[0].damping_ratio == pytest.approx(0.7, rel=1e-6)
    A, B, _ = linearize_fd(r)
    assert np.linalg.norm(A - lin.A) / np.linalg.norm(lin.A) < 1e-6
    # [WAL] symbolic entries: a31 = sin(gamma) = 0, a32 = V cos(gamma) = V
    i = lin.state_names
    assert lin.A[i.index("altitude"), i.index("gamma")] == pytest.approx(r.state("velocity"), rel=1e-12)
    assert lin.A[i.index("altitude"), i.index("velocity")] == pytest.approx(0.0, abs=1e-15)


@pytest.mark.slow
def test_engine_lag_state_in_linear_model():
    m = build("flat", propulsion_options=PropulsionOptions(engine_lag_s=0.5))
    r = trim.solve_trim(m, trim.level(m, 5.0, 65000.0))
    lin = linearize(r)
    assert "thrust_state" in lin.state_names
    k = lin.state_names.index("thrust_state")
    assert lin.A[k, k] == pytest.approx(-2.0, rel=1e-9)
    assert any(md.name == "engine" for md in modes(lin))


def test_custom_selection(m5):
    r, _ = m5
    lin = linearize(r, states=["airspeed", "alpha", "q", "theta"], inputs=["throttle", "right_elevon"],
                    outputs=["mach", "dynamic_pressure", "alpha"])
    assert lin.A.shape == (4, 4) and lin.B.shape == (4, 2) and lin.C.shape == (3, 4)
    assert lin.C[2, 1] == 1.0 and lin.output_units[1] == "lbf/ft^2"
    from ghv_casadi.errors import GHVInputError
    with pytest.raises(GHVInputError, match="unknown state 'speed'"):
        linearize(r, states=["speed"])


def _share(m, states):
    return sum(v for n, v in m.participation if n in states)


@pytest.mark.slow
def test_lateral_modes_are_named_by_their_eigenvector_continuously_along_a_sweep(flat):
    """A lateral root is named by its participation factors (beta and r: Dutch roll; p: roll; phi:
    spiral), so along a Mach sweep a name stays on one root: each name's root at the next Mach is
    the lateral root nearest to its root at this Mach (the roots move little between neighbours),
    and the participation that names it holds at every Mach."""
    machs = [5.5, 6.0, 6.5, 7.0, 8.0, 9.0, 10.0]
    tracks = []
    for mach in machs:
        lin = linearize(trim.solve_trim(flat, trim.level(flat, mach, 80000.0)))
        lat = [m for m in modes(lin) if m.group == "lateral"]
        for m in lat:
            total = sum(v for _, v in m.participation)
            assert 0.85 <= total <= 1.0 + 1e-9                      # the shares above 0.05 hold most of it
            if m.name.startswith("Dutch roll"):
                assert _share(m, ("beta", "r")) >= 0.5, (mach, m)
            elif m.name == "roll":
                assert _share(m, ("p",)) > _share(m, ("phi", "psi")), (mach, m)
            elif m.name == "spiral":
                assert _share(m, ("phi", "psi")) >= _share(m, ("p",)), (mach, m)
        by_name = {}
        for m in lat:
            branch = "unstable" if m.eigenvalue.real > 0 else "stable"
            key = m.name if m.name != "Dutch roll (real)" else f"Dutch roll (real, {branch})"
            assert key not in by_name, (mach, key)
            by_name[key] = m
        tracks.append((lat, by_name))
    assert set(tracks[0][1]) == {"roll", "spiral", "Dutch roll (real, stable)", "Dutch roll (real, unstable)"}
    for (lat0, named0), (lat1, named1) in zip(tracks, tracks[1:]):
        assert set(named0) == set(named1)
        for key, m0 in named0.items():
            nearest = min(lat1, key=lambda m: abs(m.eigenvalue - m0.eigenvalue))
            assert nearest is named1[key], (key, m0.eigenvalue, [m.eigenvalue for m in lat1])
