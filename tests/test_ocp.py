"""Trajectory optimisation: the Betts shuttle benchmark with every transcription, problem files, CLI."""
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ghv_casadi.core.data import ocp_dir
from ghv_casadi.errors import GHVInputError
from ghv_casadi.interface import problem_file
from ghv_casadi.optimal_control.mesh import interval_errors, refine
from ghv_casadi.optimal_control.nlp import CollocationNLP, OCPError
from ghv_casadi.optimal_control.problem import Objective, Problem

# Betts, Practical Methods (2010), Example 6.1 (benchmarks.md): theta(tf) = 34.1412 deg, tf = 2008.59 s
THETA_DEG, TF_S = 34.1412, 2008.59
SHUTTLE = ocp_dir() / "shuttle_reentry.toml"


def _load(**over):
    return problem_file.load(SHUTTLE, over)


@pytest.fixture(scope="module")
def hermite_simpson():
    return CollocationNLP(_load()).solve()


def test_shuttle_hermite_simpson_100(hermite_simpson):
    s = hermite_simpson
    assert s.converged
    assert np.degrees(s.objective) == pytest.approx(THETA_DEG, abs=1e-3)
    assert s.final_time_s == pytest.approx(TF_S, abs=0.1)
    fs = s.final_state()
    assert fs["altitude"] == pytest.approx(80000.0) and fs["velocity"] == pytest.approx(2500.0)
    assert np.degrees(fs["gamma"]) == pytest.approx(-5.0)


def test_shuttle_radau(hermite_simpson):
    s = CollocationNLP(_load(transcription="radau", intervals=30)).solve()
    assert np.degrees(s.objective) == pytest.approx(THETA_DEG, abs=1e-3)
    assert s.final_time_s == pytest.approx(TF_S, abs=0.1)
    assert np.degrees(s.objective) == pytest.approx(np.degrees(hermite_simpson.objective), abs=1e-3)


@pytest.mark.slow
def test_shuttle_trapezoidal_with_mesh_refinement(hermite_simpson):
    """The trapezoidal rule is second order: 100 intervals leave 0.0015 deg; refinement closes the gap."""
    coarse = CollocationNLP(_load(transcription="trapezoidal", intervals=100)).solve()
    assert abs(np.degrees(coarse.objective) - THETA_DEG) > 1e-3
    s, rounds = refine(_load(transcription="trapezoidal", intervals=100), coarse, tol=1e-4)
    assert rounds[-1].max_error <= 1e-4 and rounds[0].max_error > rounds[-1].max_error
    assert np.degrees(s.objective) == pytest.approx(THETA_DEG, abs=1e-3)
    assert s.final_time_s == pytest.approx(TF_S, abs=0.1)
    assert np.degrees(s.objective) == pytest.approx(np.degrees(hermite_simpson.objective), abs=1e-3)


def test_forward_simulation_follows_the_collocated_states(hermite_simpson):
    runs, worst = hermite_simpson.simulate()
    assert worst < 5e-3          # scaled by the nominal scales (altitude 1e5 ft: < 500 ft)
    errs = interval_errors(hermite_simpson.phases[0])
    assert errs.max() < 1e-3


@pytest.mark.slow
def test_heating_limit_in_the_same_format(hermite_simpson):
    s = CollocationNLP(problem_file.load(ocp_dir() / "shuttle_reentry_heating.toml")).solve()
    assert s.converged
    ps = s.phases[0]
    m = ps.model
    y = np.asarray(m.f.map(ps.x.shape[1])(ps.x, ps.u, np.zeros((0, ps.x.shape[1])))[1])
    assert y[m.outputs.index("heating_rate")].max() <= 70.0 + 1e-5
    assert np.degrees(s.objective) < np.degrees(hermite_simpson.objective) - 1.0   # the limit costs crossrange
    free = hermite_simpson.phases[0]
    yf = np.asarray(m.f.map(free.x.shape[1])(free.x, free.u, np.zeros((0, free.x.shape[1])))[1])
    assert yf[m.outputs.index("heating_rate")].max() > 70.0                           # and is active
    # Betts (2010) Example 6.1 with the heating limit: 30.6255 deg, 2198.67 s (as dymos' test pins it)
    assert np.degrees(s.objective) == pytest.approx(30.6255, abs=1e-3)
    assert s.final_time_s == pytest.approx(2198.67, abs=0.5)


@pytest.mark.slow
def test_two_linked_phases_reproduce_the_single_phase(hermite_simpson):
    p = _load(intervals=50)
    ph = p.phases[0]
    first = replace(ph, name="upper", final={}, final_time_s=(100.0, 3000.0), intervals=50, mesh=None,
                    guess={**ph.guess, "final_time_s": 1000.0, "final": {}})
    second = replace(ph, name="lower", initial={}, initial_time_s=(100.0, 3000.0), intervals=50, mesh=None)
    two = Problem("two", [first, second], Objective("final", "latitude", "max"))
    s = CollocationNLP(two).solve()
    assert np.degrees(s.objective) == pytest.approx(np.degrees(hermite_simpson.objective), abs=2e-3)
    assert s.phases[0].t[-1] == pytest.approx(s.phases[1].t[0], abs=1e-9)
    np.testing.assert_allclose(s.phases[0].x[:, -1], s.phases[1].x[:, 0], rtol=1e-8, atol=1e-8)


@pytest.mark.slow
def test_lagrange_objective_is_the_integral():
    """Minimum heat load (integral of the heating rate) to the same end conditions."""
    p = _load(intervals=60)
    p = replace(p, objective=Objective("integral", "heating_rate", "min"))
    s = CollocationNLP(p).solve()
    t, x, u, y = s.phases[0].dense(20)
    heat = y[s.phases[0].model.outputs.index("heating_rate")]
    integral = np.trapezoid(heat, t) if hasattr(np, "trapezoid") else np.trapz(heat, t)
    assert s.objective == pytest.approx(integral, rel=2e-3)


def test_failure_report_names_constraints(tmp_path):
    """A heating limit of 5 BTU/ft^2/s is infeasible: the fixed entry state already heats at >= 15 at any alpha."""
    p = _load(intervals=30)
    ph = p.phases[0]
    p = replace(p, phases=[replace(ph, path={"heating_rate": (0.0, 5.0)}, mesh=None, intervals=30)])
    with pytest.raises(OCPError) as info:
        CollocationNLP(p).solve(max_iter=200)
    rep = info.value.report
    assert rep["status"] != "Solve_Succeeded" and rep["violations"]
    assert any("path constraint heating_rate at node" in v for v in rep["violations"])
    assert not info.value.solution.converged


def _write(tmp_path, text, name="p.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


BASE = SHUTTLE.read_text()


@pytest.mark.parametrize("edit,key,reason", [
    (lambda t: t.replace('intervals = 100', 'intervals = 100\ncolour = "red"'), "problem.colour", "unknown key"),
    (lambda t: t.replace('altitude = { value = 260000, unit = "ft" }', 'altitude = { value = 260000 }'),
     "initial.altitude.value", "missing unit"),
    (lambda t: t.replace('alpha = { lower = -90, upper = 90, unit = "deg" }',
                         'alpha = { lower = 90, upper = -90, unit = "deg" }'),
     "bounds.alpha", "lower bound 90 > upper bound -90"),
    (lambda t: t.replace('altitude = { value = 80000, unit = "ft" }', 'altitude = { value = 80000, unit = "furlong" }'),
     "final.altitude.value", "unit 'furlong' does not fit 'ft'"),
    (lambda t: t.replace('maximize = "latitude"', 'maximize = "happiness"'), "objective",
     "unknown state or output 'happiness'"),
    (lambda t: t.replace('[final]', '[final]\nmach = { value = 3, unit = "-" }'), "final.mach",
     "has no state or output 'mach'"),
    (lambda t: t.replace('[final]', '[final]\ndynamic_pressure = { value = 3, unit = "ft" }'),
     "final.dynamic_pressure.value",
     "unit 'ft' does not fit 'lbf/ft^2'"),
])
def test_problem_file_errors_name_file_key_and_reason(tmp_path, edit, key, reason):
    path = _write(tmp_path, edit(BASE))
    with pytest.raises(problem_file.ProblemFileError) as info:
        problem_file.load(path)
    msg = str(info.value)
    assert str(path) in msg and f"key '{key}'" in msg and reason in msg


def _cli(*args, cwd=None):
    exe = Path(sys.executable).with_name("ghv")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ghv_casadi"]
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=600, cwd=cwd)


@pytest.mark.slow
def test_cli_optimize_json_csv_plot(tmp_path):
    r = _cli("optimize", str(SHUTTLE), "--json", "-o", str(tmp_path / "s.csv"), "--plot", str(tmp_path / "s.png"))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in ("status", "objective", "final_time_s", "final_state", "iterations", "nodes", "solve_wall_s"):
        assert key in out
    assert out["status"] == "converged" and out["objective"] == pytest.approx(THETA_DEG, abs=1e-3)
    assert out["objective_unit"] == "deg"                # the command line speaks degrees
    assert "IPOPT iteration" in r.stderr          # progress while IPOPT iterates
    header = (tmp_path / "s.csv").read_text().splitlines()[0].split(",")
    for col in ("time_s", "altitude_ft", "velocity_ft_s", "dynamic_pressure_psf"):
        assert col in header
    assert (tmp_path / "s.png").stat().st_size > 5000


@pytest.mark.slow
def test_cli_optimize_failure_exit_3_no_file(tmp_path):
    path = _write(tmp_path, BASE + '\n[path]\nheating_rate = { upper = 5, unit = "BTU/(ft^2 s)" }\n')
    out = tmp_path / "s.csv"
    r = _cli("optimize", str(path), "-o", str(out), "--quiet")
    assert r.returncode == 3
    assert "violated:" in r.stdout and not out.exists()
    r = _cli("optimize", str(path), "-o", str(out), "--quiet", "--keep-last-iterate")
    assert r.returncode == 3 and out.exists()


def test_cli_optimize_bad_file_exit_2(tmp_path):
    path = _write(tmp_path, BASE.replace('intervals = 100', 'intervals = 100\nflavour = 1'))
    r = _cli("optimize", str(path))
    assert r.returncode == 2
    line = r.stderr.strip().splitlines()[-1]
    assert str(path) in line and "problem.flavour" in line and "Traceback" not in r.stderr


@pytest.mark.slow
@pytest.mark.parametrize("path", sorted(ocp_dir().glob("*.toml")), ids=lambda p: p.name)
def test_every_shipped_problem_file_is_valid(path, monkeypatch):
    """Every shipped file loads and its NLP builds: units, names and bounds all resolve, and the NLP
    has variables for every phase's states and controls at every point.  Nothing is solved, so the
    large per-point functions are not compiled to native code (a compile of the TM-deck model's
    Hessian is ~60 s on a cold cache; test_natively_compiled_point_functions_equal_the_vm tests it)."""
    monkeypatch.setenv("GHV_CASADI_NO_COMPILE", "1")
    p = problem_file.load(path)
    nlp = CollocationNLP(p)
    lbw, ubw = nlp.bounds()
    assert np.all(lbw <= ubw)
    expected = sum(lay.nx * lay.npts + lay.nu * lay.nupts + 2 for lay in nlp.layouts)
    assert nlp.nvar == expected and nlp.g.shape[0] == len(nlp.lbg) > 0


def test_mesh_tolerance_and_corridor_keys(tmp_path):
    path = _write(tmp_path, BASE.replace('intervals = 100', 'intervals = 100\nmesh_tolerance = -1'))
    with pytest.raises(problem_file.ProblemFileError, match="problem.mesh_tolerance': must be positive"):
        problem_file.load(path)
    path = _write(tmp_path, BASE.replace('intervals = 100', 'intervals = 100\ncorridor_psf = [500, "x"]'))
    with pytest.raises(problem_file.ProblemFileError, match=r"corridor_psf\[1\]'"):
        problem_file.load(path)
    path = _write(tmp_path, BASE.replace('intervals = 100',
                                         'intervals = 40\nmesh_tolerance = 1e-3\ncorridor_psf = [500, 2260]'))
    p = problem_file.load(path)
    assert p.mesh_tolerance == 1e-3 and p.corridor_psf == [500, 2260]
    s, rounds = refine(p, tol=p.mesh_tolerance)
    assert rounds[-1].max_error <= 1e-3 and s.problem.corridor_psf == [500, 2260]   # survives refinement


@pytest.mark.slow
def test_boundary_conditions_on_outputs(hermite_simpson):
    """A final dynamic pressure instead of a final altitude: the solution meets it exactly."""
    p = _load(intervals=60)
    ph = p.phases[0]
    final = {k: v for k, v in ph.final.items() if k != "altitude"}
    q_end = 250.0
    p = replace(p, phases=[replace(ph, final=final, final_outputs={"dynamic_pressure": (q_end, q_end)}, mesh=None)])
    s = CollocationNLP(p).solve()
    ps = s.phases[0]
    y = np.asarray(ps.model.f(ps.x[:, -1], ps.u[:, -1], ps.phase.params)[1]).ravel()
    assert y[ps.model.outputs.index("dynamic_pressure")] == pytest.approx(q_end, rel=1e-8)


@pytest.mark.slow
def test_ghv_glide_converges_and_survives_forward_simulation():
    """ocp/reentry_untrimmed.toml with its mesh refinement: Mach 3 at 80,000 ft, path limits held, and the
    optimal controls flown open loop stay close to the collocated path."""
    p = problem_file.load(ocp_dir() / "reentry_untrimmed.toml")
    s, rounds = refine(p, tol=p.mesh_tolerance)
    assert s.converged and rounds[-1].max_error <= p.mesh_tolerance
    ps = s.phases[0]
    m = ps.model
    y = np.asarray(m.f.map(ps.x.shape[1])(ps.x, ps.u, np.tile(ps.phase.params[:, None], (1, ps.x.shape[1])))[1])
    assert y[m.outputs.index("mach"), -1] == pytest.approx(3.0, abs=1e-6)
    assert y[m.outputs.index("dynamic_pressure")].max() <= 2260 * (1 + 1e-6)
    assert y[m.outputs.index("heating_rate")].max() <= 60 * (1 + 1e-6)
    assert y[m.outputs.index("load_factor")].max() <= 2.5 * (1 + 1e-6)
    assert 20.0 < np.degrees(s.objective) < 30.0            # about 1,500 nmi of downrange
    audit = s.audit()                                       # the shipped problem passes its audit
    assert audit.passed, [(c.name, c.worst, c.bound) for c in audit.failed]
    _, worst = s.simulate()
    assert worst < 0.1


@pytest.mark.parametrize("variant", ["hermite_simpson", "trapezoidal", "radau", "two_phases_path_integral",
                                     "rate_penalty"])
def test_exact_derivatives_equal_automatic_differentiation(variant):
    """The assembled Jacobian, objective gradient and Lagrangian Hessian (derivatives.py) equal CasADi's
    AD of g and f (the gradient dense: IPOPT reads every entry)."""
    import casadi as ca
    if variant == "two_phases_path_integral":
        p = _load(intervals=6)
        ph = p.phases[0]
        first = replace(ph, name="a", final={}, final_time_s=(100.0, 3000.0), mesh=None, intervals=5,
                        path={"heating_rate": (0.0, 200.0)}, final_outputs={"dynamic_pressure": (0.0, 500.0)},
                        guess={**ph.guess, "final_time_s": 1000.0, "final": {}})
        second = replace(ph, name="b", initial={}, initial_time_s=(100.0, 3000.0), mesh=None, intervals=4,
                         transcription="radau", initial_outputs={"heating_rate": (0.0, 300.0)})
        p = Problem("two", [first, second], Objective("integral", "heating_rate", "min"))
    elif variant == "rate_penalty":
        p = _load(intervals=5)
        p = replace(p, objective=replace(p.objective, rate_penalty={"bank": 0.3, "alpha": 0.1}))
    else:
        p = _load(transcription=variant, intervals=5)
    tx = CollocationNLP(p)                                   # the default: exact assembled derivatives
    jac_g, hess = tx.derivative_options["jac_g"], tx.derivative_options["hess_lag"]
    ref = CollocationNLP(p, "MX")
    lam_f, lam_g = ca.MX.sym("lf"), ca.MX.sym("lg", ref.g.shape[0])
    L = lam_f * ref.f + ca.dot(lam_g, ref.g)
    ad = ca.Function("ad", [ref.w, lam_f, lam_g], [ref.g, ca.jacobian(ref.g, ref.w), ca.triu(ca.hessian(L, ref.w)[0]),
                                                    ca.gradient(ref.f, ref.w)])
    grad_f = tx.derivative_options["grad_f"]
    assert grad_f.sparsity_out(1).is_dense()
    rng = np.random.default_rng(11)
    for _ in range(3):
        w = tx.default_guess() * (1 + 0.05 * rng.standard_normal(tx.nvar)) + 0.01 * rng.standard_normal(tx.nvar)
        lf, lg = rng.standard_normal(), rng.standard_normal(ref.g.shape[0])
        g_ad, J_ad, H_ad, G_ad = (np.array(v) for v in ad(w, lf, lg))
        f_ex, G_ex = (np.array(v) for v in grad_f(w, []))
        np.testing.assert_allclose(G_ex, G_ad, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(G_ad).max()))
        assert f_ex.item() == pytest.approx(float(ca.Function("f", [ref.w], [ref.f])(w)), rel=1e-13, abs=1e-13)
        g_ex, J_ex = (np.array(v) for v in jac_g(w, []))
        H_ex = np.array(hess(w, [], lf, lg))
        np.testing.assert_allclose(g_ex, g_ad, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(J_ex, J_ad, rtol=1e-10, atol=1e-10 * np.abs(J_ad).max())
        np.testing.assert_allclose(H_ex, H_ad, rtol=1e-9, atol=1e-9 * np.abs(H_ad).max())


@pytest.mark.slow
def test_natively_compiled_point_functions_equal_the_vm(monkeypatch):
    """Large models get their per-point functions compiled (derivatives.COMPILE_ABOVE_INSTRUCTIONS):
    the Jacobian, objective gradient and Hessian of the NLP are the same as with CasADi's VM, to the
    bit (the same IEEE operations in the same order).  The quick build of the GHV here (the -O1 build
    of the GHV's point-mass model is the Monte Carlo tests'; every level on a small function:
    test_compile_cache.py)."""
    from ghv_casadi.core.cache import find_compiler
    from ghv_casadi.optimal_control import derivatives
    from ghv_casadi.optimal_control.layout import parameter_vector
    p = problem_file.load(ocp_dir() / "ascent.toml", {"intervals": 2})
    builds = [CollocationNLP(p)]
    hphi = derivatives._atom_functions(builds[0].layouts[0], ["Cm_cg", "dynamic_pressure"])[2]
    assert hphi.class_name() == ("External" if find_compiler() else "SXFunction")
    monkeypatch.setenv("GHV_CASADI_NO_COMPILE", "1")
    vm = CollocationNLP(p)
    rng = np.random.default_rng(5)
    w = vm.default_guess() * (1 + 0.01 * rng.standard_normal(vm.nvar))
    pv = parameter_vector(p)
    lf, lg = 0.7, rng.standard_normal(vm.lbg.shape[0])
    for fast in builds:
        for name, args in (("jac_g", (w, pv)), ("grad_f", (w, pv)), ("hess_lag", (w, pv, lf, lg))):
            a, b = fast.derivative_options[name](*args), vm.derivative_options[name](*args)
            for x, y in zip(a if isinstance(a, tuple) else [a], b if isinstance(b, tuple) else [b]):
                np.testing.assert_array_equal(np.array(x), np.array(y))


def test_the_point_functions_are_built_once_for_the_phases_and_nlps_that_share_them():
    from ghv_casadi.optimal_control import derivatives
    p = _load(intervals=10)
    a = CollocationNLP(p)
    n = len(derivatives._ATOMS)
    b = CollocationNLP(replace(p, phases=[replace(p.phases[0], intervals=20, mesh=np.linspace(0, 1, 21))]))
    assert len(derivatives._ATOMS) == n                      # another mesh: the same functions
    fa = derivatives._atom_functions(a.layouts[0], ["heating_rate"])
    assert derivatives._atom_functions(b.layouts[0], ["heating_rate"]) is fa
    other = [n for n in a.layouts[0].phase.model.outputs.names if n != "heating_rate"][:1]
    assert derivatives._atom_functions(a.layouts[0], ["heating_rate"] + other) is not fa   # other outputs: rebuilt


def test_one_nlp_solves_a_problem_that_differs_in_its_bounds_as_a_new_nlp_would(hermite_simpson):
    """A CollocationNLP solves another problem with the same structure (here the entry altitude
    2,000 ft lower) with its kept solver: the same iterations and optimum, to the bit, as an NLP
    built for that problem; one that differs in structure (the mesh, a path constraint) is refused
    by name."""
    base = _load()
    nlp = CollocationNLP(base)
    lo, hi = base.phases[0].initial["altitude"]
    other = replace(base, phases=[replace(base.phases[0], initial={**base.phases[0].initial,
                                                                   "altitude": (lo - 2000, hi - 2000)})])
    w0 = hermite_simpson.w
    kept = nlp.solve(w0, problem=other)
    fresh = CollocationNLP(other).solve(w0)
    assert kept.iterations == fresh.iterations and kept.objective == fresh.objective
    np.testing.assert_array_equal(kept.w, fresh.w)
    assert kept.problem is other and kept.phases[0].x[0, 0] == pytest.approx(lo - 2000)
    assert kept.objective < hermite_simpson.objective           # a lower entry glides less far
    again = nlp.solve(w0)                                       # the built problem again, from its optimum
    assert again.problem is base and again.objective == pytest.approx(hermite_simpson.objective, abs=1e-9)
    with pytest.raises(GHVInputError, match="phase 0 .* differs"):
        nlp.solve(w0, problem=replace(base, phases=[replace(base.phases[0], path={"heating_rate": (0, 70)})]))
    with pytest.raises(GHVInputError, match="phase 0 .* differs"):
        nlp.solve(w0, problem=replace(base, phases=[replace(base.phases[0], mesh=np.linspace(0, 1, 101) ** 1.1)]))


def test_multipliers_carried_to_the_same_mesh_are_the_solutions_own(hermite_simpson):
    tx = CollocationNLP(_load())
    lam_x, lam_g = tx.multipliers_from(hermite_simpson)
    np.testing.assert_allclose(lam_x, hermite_simpson.lam[0], atol=1e-14)
    np.testing.assert_allclose(lam_g, hermite_simpson.lam[1], atol=1e-14)
    assert tx.solve(hermite_simpson.w, lam=(lam_x, lam_g)).iterations <= 2


@pytest.mark.parametrize("transcription", ["hermite_simpson", "trapezoidal", "radau"])
def test_multipliers_carried_to_a_refined_mesh_approximate_its_solutions(transcription):
    """Every interval split in two: the carried-over multipliers are within a few per cent of those
    the refined NLP converges to, and the warm start reaches the same optimum."""
    p1 = _load(transcription=transcription, intervals=40)
    coarse = CollocationNLP(p1).solve()
    mesh = p1.phases[0].mesh
    fine = np.sort(np.concatenate([mesh, 0.5 * (mesh[:-1] + mesh[1:])]))
    tx = CollocationNLP(replace(p1, phases=[replace(p1.phases[0], mesh=fine, intervals=len(fine) - 1)]))
    cold = tx.solve(tx.guess_from(coarse))
    lam_x, lam_g = tx.multipliers_from(coarse)
    assert np.abs(lam_x - cold.lam[0]).max() <= 1e-3 * np.abs(cold.lam[0]).max()
    assert np.abs(lam_g - cold.lam[1]).max() <= 0.03 * np.abs(cold.lam[1]).max()
    warm = tx.solve(tx.guess_from(coarse), lam=(lam_x, lam_g))
    assert warm.objective == pytest.approx(cold.objective, abs=1e-9)


def test_no_multipliers_are_carried_between_different_constraints(hermite_simpson):
    p = _load()
    ph = p.phases[0]
    tx = CollocationNLP(replace(p, phases=[replace(ph, path={**ph.path, "dynamic_pressure": (-np.inf, 1e6)})]))
    assert tx.multipliers_from(hermite_simpson) is None


def test_a_rate_penalty_smooths_the_controls_and_is_left_out_of_the_objective(hermite_simpson):
    """Objective.rate_penalty: the reported objective is the final latitude itself, the penalty is
    weight * sum (du)^2 / dtau of the scaled controls, and a tiny weight moves the optimum by about
    its own size while a large one smooths the bank history."""
    base = _load()
    small = CollocationNLP(replace(base, objective=replace(base.objective, rate_penalty={"bank": 1e-6}))).solve()
    assert small.objective == pytest.approx(small.final_state()["latitude"], abs=1e-12)
    ps = small.phases[0]
    bank = ps.u[ps.model.controls.index("bank")] / ps.model.controls["bank"].scale
    tau = (ps.t_u - ps.t_u[0]) / (ps.t_u[-1] - ps.t_u[0])
    assert small.rate_penalty == pytest.approx(1e-6 * np.sum(np.diff(bank) ** 2 / np.diff(tau)), rel=1e-9)
    assert 0 < hermite_simpson.objective - small.objective < 10 * small.rate_penalty + 1e-9
    large = CollocationNLP(replace(base, objective=replace(base.objective, rate_penalty={"bank": 1e-2}))).solve()
    def variation(s):
        p = s.phases[0]
        return np.abs(np.diff(p.u[p.model.controls.index("bank")])).sum()
    assert variation(large) < variation(hermite_simpson)
    assert large.objective < small.objective


@pytest.mark.parametrize("entry,reason", [('{ banking = 1e-6 }', "'banking' is not a control"),
                                          ('{ bank = -1 }', "expected a weight >= 0"),
                                          ('1e-6', "expected a table")])
def test_rate_penalty_errors_name_the_key(tmp_path, entry, reason):
    text = SHUTTLE.read_text().replace('maximize = "latitude"', f'maximize = "latitude"\nrate_penalty = {entry}')
    with pytest.raises(problem_file.ProblemFileError, match="objective.rate_penalty") as e:
        problem_file.load(_write(tmp_path, text))
    assert reason in str(e.value)


def test_cli_reports_the_rate_penalty_apart_from_the_objective(tmp_path, capsys):
    from ghv_casadi.interface.cli import main
    text = BASE.replace('maximize = "latitude"', 'maximize = "latitude"\nrate_penalty = { bank = 1e-6 }')
    path = _write(tmp_path, text.replace("intervals = 100", "intervals = 30"))
    assert main(["optimize", str(path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "control-rate penalty" in out and "weights bank 1e-06" in out
    assert main(["optimize", str(path), "--quiet", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert 0 < summary["rate_penalty"] < 1e-3 and summary["objective_spec"]["rate_penalty"] == {"bank": 1e-6}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["shuttle_reentry.toml", "shuttle_reentry_heating.toml",
                                  "reentry_crossrange_untrimmed.toml"])
def test_the_other_shipped_problems_pass_their_audits(name):
    """Every shipped problem passes its admissibility audit: these here; reentry_untrimmed above; the
    GHV ascents, glides and top-speed problems in test_ghv_ocp.py; ascent_flyable in test_simulation.py."""
    from ghv_casadi.optimal_control.driver import run
    s = run(problem_file.load(ocp_dir() / name)).solution
    audit = s.audit()
    assert s.converged and audit.passed, [(c.name, c.worst, c.bound) for c in audit.failed]
    assert audit.between > 0                       # the samples between the nodes were checked



def test_grid_sequencing_starts_a_fine_mesh_from_a_coarse_solution():
    """A phase above SEQUENCE_ABOVE_INTERVALS uniform intervals is first solved on a quarter of them
    and the fine NLP starts from that solution: the same optimum (Betts' shuttle, 100 intervals),
    in fewer fine-mesh iterations than from the default guess."""
    from ghv_casadi.optimal_control.driver import COARSE_INTERVALS, SEQUENCE_ABOVE_INTERVALS, coarse_problem, run
    p = problem_file.load(SHUTTLE, {"intervals": 100})
    c = coarse_problem(p)
    assert c.phases[0].intervals == 25 and len(c.phases[0].mesh) == 26
    assert coarse_problem(problem_file.load(SHUTTLE, {"intervals": SEQUENCE_ABOVE_INTERVALS})) is None
    mesh = np.r_[np.linspace(0, 0.5, 80), np.linspace(0.51, 1, 40)]
    refined = replace(p, phases=[replace(p.phases[0], mesh=mesh, intervals=len(mesh) - 1)])
    assert coarse_problem(refined) is None              # a mesh of its own (refinement's) is kept
    assert COARSE_INTERVALS <= 25
    seq, cold = run(p, mesh_tolerance=0), run(p, mesh_tolerance=0, grid_sequencing=False)
    assert [s["stage"] for s in seq.solves] == ["coarse", "full"] and seq.solves[0]["intervals"] == [25]
    assert [s["stage"] for s in cold.solves] == ["full"]
    assert seq.solution.converged and cold.solution.converged
    assert seq.solution.objective == pytest.approx(cold.solution.objective, rel=1e-7)
    assert seq.solves[-1]["iterations"] < cold.solves[-1]["iterations"]


def test_a_phase_starts_from_an_earlier_solutions_file(tmp_path):
    """[guess] file = ..., phase = ...: the histories of a solution file of ghv optimize -o (CSV or
    JSON) start the solver: from its own optimum the shuttle problem converges to the same optimum in
    fewer iterations than from the file's own guess; the file's units are read back (deg -> rad)."""
    from ghv_casadi.interface import problem_file
    from ghv_casadi.interface.cli import main
    from ghv_casadi.optimal_control.driver import run
    base = problem_file.resolve("shuttle_reentry.toml")
    first = run(problem_file.load(base))
    assert first.solution.converged
    for suffix in ("csv", "json"):
        out = tmp_path / f"first.{suffix}"
        assert main(["optimize", str(base), "--quiet", "-o", str(out)]) == 0
        name = first.solution.phases[0].phase.name
        text = base.read_text().replace("[guess]\n", f'[guess]\nfile = "first.{suffix}"\nphase = "{name}"\n', 1)
        again = tmp_path / "again.toml"
        again.write_text(text)
        p = problem_file.load(again)
        traj = p.phases[0].guess["trajectory"]
        x = first.solution.phases[0]
        assert traj.t[0] == pytest.approx(x.t[0]) and traj.t[-1] == pytest.approx(x.t[-1], rel=1e-9)
        assert traj.states["latitude"][-1] == pytest.approx(x.x[x.model.states.index("latitude"), -1], rel=1e-9)
        assert set(traj.controls) == {"alpha", "bank"}
        second = run(p)
        assert second.solution.converged
        assert second.solution.objective == pytest.approx(first.solution.objective, rel=1e-7)
        assert second.total_iterations < first.total_iterations


def test_a_guess_file_that_does_not_fit_is_refused_naming_the_key(tmp_path):
    from ghv_casadi.interface import problem_file
    base = problem_file.resolve("shuttle_reentry.toml").read_text()
    cases = [("a,b\n1,2\n", "no column 'time_s'"),
             ("time_s,phase,altitude_ft\n0,glide,1\n1,glide,2\n", "no samples of a phase 'reentry'; its phases: glide"),
             ("time_s,phase,speed_ft_s\n0,reentry,1\n1,reentry,2\n", "has none of this phase's states"),
             ("time_s,phase,altitude_ft\n0,reentry,1\n1,reentry,nan\n", "not a finite number"),
             ("time_s,phase,altitude_ft\n1,reentry,1\n0,reentry,2\n", "not finite and increasing")]
    for k, (csv_text, needle) in enumerate(cases):
        (tmp_path / f"g{k}.csv").write_text(csv_text)
        f = tmp_path / f"p{k}.toml"
        f.write_text(base.replace("[guess]\n", f'[guess]\nfile = "g{k}.csv"\nphase = "reentry"\n', 1))
        with pytest.raises(problem_file.ProblemFileError, match="key 'guess.file'") as exc:
            problem_file.load(f)
        assert needle in str(exc.value), (needle, str(exc.value))
