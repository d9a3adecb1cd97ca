"""Orbits from the trajectory state (issue 24, item 2): the inertial state and the two-body elements
against closed forms, the rotating-Earth point mass's coast against Kepler's invariants, the
atmosphere above 86 km, and the GHV's reach towards orbit (the rocket equation's evidence)."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ghv_casadi import HYDROGEN_LHV_BTU_PER_LBM
from ghv_casadi.errors import GHVInputError
from ghv_casadi.physics import orbit
from ghv_casadi.physics.atmosphere import US76
from ghv_casadi.physics.earth import SphericalEarth
from ghv_casadi.physics.eom.point_mass import point_mass
from ghv_casadi.units import G0_FT_S2, M_PER_FT

EARTH = SphericalEarth()
R, MU, W = EARTH.radius_ft, EARTH.mu_ft3_s2, EARTH.rotation_rad_s
NMI_FT = 1852.0 / M_PER_FT


def test_circular_orbit_has_zero_eccentricity_and_its_radius_at_both_apsides():
    h = 100 * NMI_FT
    vc = orbit.circular_speed(R + h, MU)
    # heading east over the equator: the Earth-relative speed is the inertial one less omega r
    el = orbit.elements(h, 0.3, 0.0, vc - W * (R + h), 0.0, math.pi / 2, EARTH)
    assert el["eccentricity"] == pytest.approx(1e-6, abs=1e-9)      # the regularisation floor
    assert el["perigee_altitude"] == pytest.approx(h, abs=25.0)
    assert el["apogee_altitude"] == pytest.approx(h, abs=25.0)
    assert el["orbital_energy"] == pytest.approx(-MU / (2 * (R + h)), rel=1e-12)
    assert el["semi_major_axis"] == pytest.approx(R + h, rel=1e-12)
    assert el["inclination"] == pytest.approx(0.0, abs=1e-9)
    # heading west the same inertial speed needs omega r more relative speed, and the orbit is retrograde
    el = orbit.elements(h, 0.0, 0.0, vc + W * (R + h), 0.0, -math.pi / 2, EARTH)
    assert el["eccentricity"] < 2e-6 and el["inclination"] == pytest.approx(math.pi, abs=1e-9)


def test_ellipse_from_its_perigee_state():
    """At the perigee of an ellipse of radii rp, ra the speed is (2 mu ra / (rp (rp + ra)))^1/2 (vis-viva):
    the elements give back rp, ra, e = (ra - rp) / (ra + rp) and the inclination of a northward track."""
    rp, ra = R + 80 * NMI_FT, R + 1000 * NMI_FT
    vp = math.sqrt(2 * MU * ra / (rp * (rp + ra)))
    lat, lon = 0.4, -1.1
    # heading due north at this latitude: the frame's rotation adds omega r cos(lat) to the east
    ve = W * rp * math.cos(lat)
    v_rel_n, v_rel_e = vp, -ve                 # so that the inertial velocity is due north
    V, psi = math.hypot(v_rel_n, v_rel_e), math.atan2(v_rel_e, v_rel_n)
    el = orbit.elements(rp - R, lon, lat, V, 0.0, psi, EARTH)
    assert el["perigee_altitude"] + R == pytest.approx(rp, rel=1e-9)
    assert el["apogee_altitude"] + R == pytest.approx(ra, rel=1e-9)
    assert el["eccentricity"] == pytest.approx((ra - rp) / (ra + rp), rel=1e-9)
    assert el["inclination"] == pytest.approx(math.pi / 2, abs=1e-9)      # a polar orbit
    assert el["inertial_velocity"] == pytest.approx(vp, rel=1e-12)


def test_inertial_state_round_trip_of_position_and_speed():
    """|r| = R + h, and the speed relative to the frame rotating with the Earth is back to V."""
    import casadi as ca
    rng = np.random.default_rng(3)
    for _ in range(20):
        h, lon, lat = rng.uniform(0, 1e6), rng.uniform(-3, 3), rng.uniform(-1.4, 1.4)
        V, gam, psi = rng.uniform(100, 3e4), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)
        r, v = orbit.inertial_state(h, lon, lat, V, gam, psi, EARTH)
        r, v = np.asarray(ca.DM(r)).ravel(), np.asarray(ca.DM(v)).ravel()
        assert np.linalg.norm(r) == pytest.approx(R + h, rel=1e-14)
        v_rel = v - np.cross([0.0, 0.0, W], r)
        assert np.linalg.norm(v_rel) == pytest.approx(V, rel=1e-12)
        # the flight-path angle: the component of v_rel along the radius
        assert np.dot(v_rel, r) / (np.linalg.norm(r) * V) == pytest.approx(math.sin(gam), abs=1e-12)


def test_rotating_earth_point_mass_coasts_on_a_kepler_orbit():
    """No forces, no air: the point mass's equations in the rotating frame (Coriolis, centrifugal and
    transport terms) must keep the inertial energy, angular momentum and elements of the two-body
    orbit over a 40-minute coast (an independent check of both the equations and the frame change)."""
    import casadi as ca
    x = ca.SX.sym("x", 6)
    f = ca.Function("f", [x], [point_mass(x, 0.0, 0.0, 0.0, 1.0, EARTH)])
    x0 = [500000.0, 0.2, 0.3, 24000.0, 0.05, 1.0]
    sol = solve_ivp(lambda t, y: np.asarray(f(y)).ravel(), (0.0, 2400.0), x0, method="DOP853",
                    rtol=1e-12, atol=1e-9, dense_output=True)
    assert sol.success
    ts = np.linspace(0.0, 2400.0, 9)
    ys = sol.sol(ts)
    el = orbit.elements(*ys, EARTH)
    for k in ("orbital_energy", "angular_momentum", "eccentricity", "inclination", "perigee_altitude"):
        assert np.ptp(el[k]) <= 1e-8 * max(1.0, np.max(np.abs(el[k]))), k
    assert np.ptp(ys[0]) > 1e5          # the altitude did change: a real ellipse, not a circle


def test_elements_refuse_bad_input():
    with pytest.raises(GHVInputError, match="non-finite"):
        orbit.elements(np.nan, 0, 0, 1000, 0, 0, EARTH)
    with pytest.raises(GHVInputError, match="speed_ft_s"):
        orbit.elements(1000, 0, 0, -1, 0, 0, EARTH)
    with pytest.raises(GHVInputError, match="target_radius_ft"):
        orbit.hohmann_delta_v(R + 1e5, 2e4, R, MU)


def test_hohmann_burns_put_the_apogee_on_the_target_and_then_circularise():
    """The first burn's velocity, put into the elements (an independent path: the state, not the
    vis-viva formulas), gives an ellipse with its perigee at the start and its apogee at the target;
    the second burn at that apogee makes it circular.  300 km to geostationary radius, the textbook
    case: 2.426 + 1.467 = 3.893 km/s."""
    r0, r1 = 6678e3 / M_PER_FT, 42164e3 / M_PER_FT          # 300 km above a 6,378-km equator
    earth = SphericalEarth(rotation_rad_s=0.0)
    v0 = orbit.circular_speed(r0, MU)
    dv1, dv2 = orbit.hohmann_delta_v(r0, v0, r1, MU)
    el = orbit.elements(r0 - R, 0.0, 0.0, v0 + dv1, 0.0, math.pi / 2, earth)
    assert el["perigee_altitude"] == pytest.approx(r0 - R, rel=1e-9)
    assert el["apogee_altitude"] == pytest.approx(r1 - R, rel=1e-9)
    v_apogee = el["angular_momentum"] / r1
    circ = orbit.elements(r1 - R, 0.0, 0.0, v_apogee + dv2, 0.0, math.pi / 2, earth)
    assert circ["eccentricity"] < 2e-6
    assert (dv1 + dv2) * M_PER_FT == pytest.approx(3893.0, abs=2.0)
    assert dv1 * M_PER_FT == pytest.approx(2426.0, abs=2.0)


def test_atmosphere_above_86_km_is_isothermal_and_hydrostatic():
    """The extension above 86 km (physics/atmosphere.py): continuous at 86 km, temperature constant
    above, dp/dz = -rho g(z) (the geopotential's gravity), and the density near US76's upper table
    (Table 1: 5.604e-7 kg/m^3 at 100 km, 2.222e-8 at 120 km) where it still matters."""
    atm = US76().function
    ft = 1.0 / M_PER_FT

    def at(z_km):
        out = atm(z_km * 1000 * ft)
        return [float(v) for v in out]

    below, above = at(85.99995), at(86.00005)       # 0.1 m apart
    for a, b in zip(below, above):
        assert b == pytest.approx(a, rel=1e-4)
    t100, t200, t400 = at(100)[0], at(200)[0], at(400)[0]
    assert t100 == pytest.approx(t200, rel=1e-12) and t200 == pytest.approx(t400, rel=1e-12)
    slug_ft3 = 515.379                               # kg/m^3 per slug/ft^3
    assert at(100)[2] * slug_ft3 == pytest.approx(5.604e-7, rel=0.06)
    assert at(120)[2] * slug_ft3 == pytest.approx(2.222e-8, rel=0.3)
    # hydrostatic: dp/dz = -rho g0 (r0 / (r0 + z))^2 with the standard's r0 = 6,356,766 m
    z = 150e3 * ft
    dz = 10.0
    dp = (at(150.0 + dz / 1000 * M_PER_FT)[1] - at(150.0 - dz / 1000 * M_PER_FT)[1]) / (2 * dz)
    r0 = 6356766.0 * ft
    assert dp == pytest.approx(-at(150)[2] * G0_FT_S2 * (r0 / (r0 + z)) ** 2, rel=1e-5)
    assert all(np.isfinite(at(1000)))        # no temperature through zero (the old continuation's)


# --------------------------------------------------------------------------- the GHV towards orbit
NMI100_FT = 100 * NMI_FT


@pytest.fixture(scope="module")
def towards_orbit():
    from ghv_casadi.interface import problem_file
    from ghv_casadi.optimal_control.driver import run as solve
    res = solve(problem_file.load(problem_file.resolve("orbit.toml")), progress=False)
    assert res.solution.converged and res.max_error <= 1e-3
    return res.solution


def test_the_rocket_equation_puts_a_100_nmi_orbit_out_of_the_ghvs_reach():
    """ocp/orbit.toml's evidence: from Mach 12 level at 102,000 ft with 243,000 lb, the ideal Hohmann
    velocity change to a 100-nmi circular orbit exceeds what the rocket equation gives at the RS-25's
    vacuum Isp, down to the landing weight and even down to the empty weight."""
    from ghv_casadi.vehicles import build_cached
    m = build_cached("ghv_point_mass", {"propulsion": {"model": "keshmiri"}})
    rocket = m.vehicle.engine.rocket
    empty = m.vehicle.mass.empty_weight_lbf
    assert rocket.isp_vacuum_s == pytest.approx(452.3) and empty == pytest.approx(140000.0)
    x = m.vehicle.state_at(m, 12.0, 102000.0, weight_lbf=243000.0)
    v_in = m.evaluate(x, m.control({}))["y"]["inertial_velocity"]
    assert v_in == pytest.approx(12.0 * float(US76().function(102000.0)[3]) + W * (R + 102000.0), rel=1e-9)
    for floor in (145000.0, empty):
        reach = orbit.circular_orbit_reach(102000.0, v_in, NMI100_FT, EARTH, rocket.isp_vacuum_s, 243000.0, floor)
        assert not reach["reachable"]
        assert reach["delta_v_available_ft_s"] < 0.65 * reach["delta_v_needed_ft_s"]
        assert reach["burnout_weight_needed_lbf"] < empty - 30000.0
    assert reach["delta_v_needed_ft_s"] == pytest.approx(12756.0, abs=5.0)


def test_the_highest_energy_burn_stays_suborbital_and_within_the_rocket_equation(towards_orbit):
    from ghv_casadi.analysis.budget import trajectory_budget
    sol = towards_orbit
    ps = sol.phases[0]
    m = ps.model
    x = ps.final_state()
    el = orbit.elements(x["altitude"], x["longitude"], x["latitude"], x["velocity"], x["gamma"], x["heading"], EARTH)
    end = sol.summary()["phases"][0]["orbit_end"]
    # the model's outputs at the end are the elements of the end state
    assert end["orbital_energy_ft2_s2"] == pytest.approx(el["orbital_energy"], rel=1e-9)
    assert end["perigee_altitude_ft"] == pytest.approx(el["perigee_altitude"], rel=1e-9)
    assert sol.objective == pytest.approx(el["orbital_energy"], rel=1e-9)
    # short of a 100-nmi circular orbit, and suborbital: the perigee is inside the Earth
    assert el["orbital_energy"] < -MU / (2 * (R + NMI100_FT))
    assert el["perigee_altitude"] < -1e6
    assert x["weight"] == pytest.approx(145000.0, abs=1e-2)           # all the propellant burnt
    # the inertial speed gained is within the rocket equation at the vacuum Isp (losses only take)
    x0 = {k: ps.x[i, 0] for i, k in enumerate(m.states.names)}
    el0 = orbit.elements(x0["altitude"], x0["longitude"], x0["latitude"], x0["velocity"], x0["gamma"],
                         x0["heading"], EARTH)
    gained = el["inertial_velocity"] - el0["inertial_velocity"]
    ideal = orbit.rocket_equation_delta_v(m.vehicle.engine.rocket.isp_vacuum_s, 243000.0, x["weight"])
    assert 0.8 * ideal < gained < ideal
    b = trajectory_budget(sol, HYDROGEN_LHV_BTU_PER_LBM)[0]
    assert b.effective_isp_s <= m.vehicle.engine.rocket.isp_vacuum_s + 1e-6
    assert b.ideal_delta_v_ft_s <= b.rocket_equation_delta_v_ft_s + 1e-6
    # the energy balance: what the orbit gained is at most the thrust's power integrated along the inertial
    # velocity (drag takes; the rocket's work on the vehicle is T . v_inertial = T V cos(alpha) + its share of
    # the frame's motion, bounded by T |v_inertial|)
    t, xs, u, y = ps.dense(20)
    T = y[m.outputs.index("thrust")]
    vin = y[m.outputs.index("inertial_velocity")]
    e = y[m.outputs.index("orbital_energy")]
    mass = xs[m.states.index("weight")] / G0_FT_S2
    work = float(np.sum(0.5 * ((T * vin / mass)[1:] + (T * vin / mass)[:-1]) * np.diff(t)))
    assert 0 < e[-1] - e[0] <= work
    assert sol.audit().passed


def test_ghv_optimize_reports_the_orbit_at_burnout(tmp_path, capsys):
    from ghv_casadi.interface.cli import main
    out = tmp_path / "orbit.csv"
    assert main(["optimize", "orbit.toml", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "orbit at the end of burn: perigee -" in text and "(suborbital: the perigee is below the surface)" in text
    assert "orbital_energy_ft2_s2" in out.read_text().splitlines()[0]
