"""Monte Carlo of an optimal trajectory (issue 13): every sample re-optimised from the nominal on the
nominal's mesh; deterministic across worker counts; the dispersions reach the problem as stated; the
result moves the way the physics says; resumable; bad files exit 2 naming the key."""
import json

import numpy as np
import pytest

from ghv_casadi.interface import montecarlo_file
from ghv_casadi.interface.cli import main
from ghv_casadi.interface.problem_file import resolve as resolve_problem
from ghv_casadi.scale.montecarlo import run_montecarlo
from ghv_casadi.scale.results import Parts, read_parquet

pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def small_problem(tmp_path_factory):
    """ocp/reentry.toml on 12 + 12 intervals without mesh refinement (2 s a solve)."""
    text = resolve_problem("reentry.toml").read_text()
    assert "intervals = 30" in text and "mesh_tolerance" in text
    path = tmp_path_factory.mktemp("mc") / "reentry_small.toml"
    path.write_text("\n".join(ln for ln in text.replace("intervals = 30", "intervals = 12").splitlines()
                              if not ln.startswith("mesh_tolerance")) + "\n")
    return path


def _file(tmp_path, problem, dispersions, samples=3, name="mc.toml"):
    path = tmp_path / name
    path.write_text(f'[montecarlo]\nname = "t"\nproblem = "{problem}"\nsamples = {samples}\nseed = 7\n'
                    f"max_iter = 500\n\n[dispersions]\n{dispersions}\n")
    return path


DISP = ('CL_scale_hypersonic = { distribution = "normal", sigma = 0.05 }\n'
        'CD_scale = { distribution = "normal", sigma = 0.05 }\n'
        'weight = { distribution = "normal", sigma = { value = 3000, unit = "lbf" } }\n')


@pytest.mark.slow
def test_trajectory_samples_are_bit_identical_on_1_and_2_workers(tmp_path, small_problem):
    mc = montecarlo_file.load(_file(tmp_path, small_problem, DISP))
    assert mc.kind == "trajectory"
    serial, stats = run_montecarlo(mc, workers=1, progress=False)
    assert stats["succeeded"] == 3 and stats["tasks"] == 3
    par, _ = run_montecarlo(mc, workers=2, progress=False)
    strip = lambda rows: [{k: v for k, v in r.items() if k != "solve_s"} for r in rows]  # noqa: E731
    assert strip(par) == strip(serial)
    for r in serial:
        # the glide is unpowered: the drawn entry weight is carried to the end unchanged
        assert r["final_weight_lbf"] == pytest.approx(r["drawn_weight"], rel=1e-9)
        assert r["fuel_used_lbf"] == pytest.approx(0.0, abs=1e-6)
        assert r["peak_dynamic_pressure_psf"] <= 2260 * 1.02 and r["final_altitude_ft"] == pytest.approx(80000)
        assert "peak_Cm_cg" not in r            # an equality path constraint has no peak


@pytest.mark.slow
def test_a_sample_at_the_nominal_is_the_nominal_optimum(tmp_path, small_problem):
    """Zero spread: every sample solves the nominal problem from the nominal solution, so it returns
    the nominal's objective (to IPOPT's tolerance), in fewer iterations than the nominal's cold start
    (60 here; the primal warm start still restarts the barrier: 18)."""
    mc = montecarlo_file.load(_file(tmp_path, small_problem, 'CL_scale = { distribution = "normal", sigma = 0 }',
                                    samples=1))
    rows, stats = run_montecarlo(mc, workers=1, progress=False)
    assert rows[0]["status"] == "converged" and rows[0]["iterations"] <= 30 and rows[0]["start"] == "nominal"
    assert rows[0]["objective_longitude_deg"] == pytest.approx(stats["nominal"]["objective_longitude_deg"], rel=1e-7)


@pytest.mark.slow
def test_more_lift_glides_farther(tmp_path, small_problem):
    """Only the lift of the hypersonic and supersonic fits dispersed: a higher lift factor at the same
    drag is a higher L/D, and a glider with a higher L/D goes farther (Breguet's glide range grows
    with L/D), so the optimal downrange rises with the drawn factor."""
    disp = ('CL_scale_hypersonic = { distribution = "uniform", half_width = 0.08 }\n')
    mc = montecarlo_file.load(_file(tmp_path, small_problem, disp, samples=4))
    rows, _ = run_montecarlo(mc, workers=1, progress=False)
    assert all(r["status"] == "converged" for r in rows)
    order = np.argsort([r["drawn_CL_scale_hypersonic"] for r in rows])
    ranges = np.array([rows[i]["objective_longitude_deg"] for i in order])
    assert np.all(np.diff(ranges) > 0), ranges


def test_trim_montecarlo_resumes_only_the_missing_tasks(tmp_path):
    """An interrupted run left tasks 0 and 2 of 4: --resume runs tasks 1 and 3 only, and the joined
    file equals an uninterrupted run's."""
    text = montecarlo_file.resolve("montecarlo_m6_trim.toml").read_text().replace("samples = 200", "samples = 8")
    path = tmp_path / "mc.toml"
    path.write_text(text)
    mc = montecarlo_file.load(path)
    full, _ = run_montecarlo(mc, workers=1, per_task=2, progress=False)
    out = tmp_path / "mc.parquet"
    parts = tmp_path / "mc.parquet.parts"
    left = Parts(out, fingerprint=mc.fingerprint(2), tasks=4)
    for i in (0, 2):
        rows = full[2 * i:2 * i + 2]
        left.write(i, rows, list(rows[0]))
    with pytest.raises(Exception, match="--resume"):
        run_montecarlo(mc, workers=1, per_task=2, progress=False, out=out)
    rows, stats = run_montecarlo(mc, workers=1, per_task=2, progress=False, out=out, resume=True)
    assert stats["run_tasks"] == 2 and rows == full and not parts.exists()
    got, _, meta = read_parquet(out)
    assert got == full and meta["kind"] == "trim" and meta["seed"] == 20261215


@pytest.mark.slow
def test_trajectory_cli(tmp_path, small_problem, capsys):
    out = tmp_path / "r.parquet"
    path = _file(tmp_path, small_problem, DISP, samples=2)
    assert main(["montecarlo", str(path), "--workers", "1", "--quiet", "--json", "-o", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["kind"] == "trajectory" and doc["run"]["succeeded"] == 2
    assert "objective_longitude_deg" in doc["summary"] and "peak_heating_rate_BTU_ft2_s" in doc["summary"]
    rows, _, meta = read_parquet(out)
    assert len(rows) == 2 and meta["problem"].endswith("reentry_small.toml")
    assert main(["montecarlo", str(path), "--workers", "1", "--quiet", "--resume"]) == 2
    assert "--resume" in capsys.readouterr().err


@pytest.mark.parametrize("text, key", [
    ('[montecarlo]\nname = "t"\nproblem = "reentry.toml"\nvehicle = "ghv"\nsamples = 2\n[dispersions]\n'
     'CL_scale = { distribution = "normal", sigma = 0.1 }\n', "montecarlo.vehicle"),
    ('[montecarlo]\nname = "t"\nproblem = "no_such_problem.toml"\nsamples = 2\n[dispersions]\n'
     'CL_scale = { distribution = "normal", sigma = 0.1 }\n', "montecarlo.problem"),
    ('[montecarlo]\nname = "t"\nproblem = "reentry.toml"\nsamples = 2\n[dispersions]\n'
     'CL_scale_transonic = { distribution = "normal", sigma = 0.1 }\n', "dispersions.CL_scale_transonic"),
    ('[montecarlo]\nname = "t"\nproblem = "reentry.toml"\nsamples = 2\n[condition]\nmach = 6\n[dispersions]\n'
     'CL_scale = { distribution = "normal", sigma = 0.1 }\n', "condition"),
    ('[montecarlo]\nname = "t"\nproblem = "reentry.toml"\nsamples = 2\nmax_iter = 0\n[dispersions]\n'
     'CL_scale = { distribution = "normal", sigma = 0.1 }\n', "montecarlo.max_iter"),
    ('[montecarlo]\nname = "t"\nproblem = "reentry.toml"\nsamples = 2\ncontinuation = 1\n[dispersions]\n'
     'CL_scale = { distribution = "normal", sigma = 0.1 }\n', "montecarlo.continuation"),
])
def test_bad_trajectory_montecarlo_files_exit_2(tmp_path, capsys, text, key):
    path = tmp_path / "bad_mc.toml"
    path.write_text(text)
    assert main(["montecarlo", str(path), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "bad_mc.toml" in err and key in err and "Traceback" not in err


SHIPPED = ["montecarlo_ascent.toml", "montecarlo_ascent_flyable.toml", "montecarlo_ascent_replanned.toml",
           "montecarlo_flown_ascent.toml", "montecarlo_flown_ascent_full.toml", "montecarlo_flown_reentry.toml",
           "montecarlo_m6_trim.toml", "montecarlo_reentry.toml"]


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_montecarlo_file_loads(name):
    from ghv_casadi.core.data import scenarios_dir
    assert sorted(p.name for p in scenarios_dir().glob("montecarlo_*.toml")) == SHIPPED
    mc = montecarlo_file.load(name)
    assert mc.samples == 200 and len(mc.dispersions) >= 6
    assert mc.kind == ("trim" if "trim" in name else "flight" if "flown" in name else "trajectory")


@pytest.mark.parametrize("name", ["montecarlo_ascent_flyable.toml", "montecarlo_ascent_replanned.toml"])
def test_a_study_drawn_as_the_flown_one_solves_the_vehicles_that_study_flies(name):
    """same_draws_as: sample k's aerodynamic, density and weight draws are the flown study's sample k
    (its wind and start errors drawn in the same order and left out), not a new draw of a smaller set."""
    from ghv_casadi.scale.dispersions import draw
    from ghv_casadi.scale.flown import flight_dispersible
    from ghv_casadi.scale.montecarlo import trajectory_nominal
    mc, flown = montecarlo_file.load(name), montecarlo_file.load("montecarlo_flown_ascent.toml")
    assert mc.seed == flown.seed and set(mc.dispersions) | set(mc.drawn_only) == set(flown.dispersions)
    assert "weight" in mc.dispersions and "wind_north" in mc.drawn_only and "initial_altitude" in mc.drawn_only
    known = flight_dispersible(flown.loader(flown.problem))
    theirs = draw(flown.dispersions, {n: known[n][0] for n in flown.dispersions}, 20, flown.seed)
    ours = draw(mc.dispersions, trajectory_nominal(mc.loader(mc.problem), mc.dispersions), 20, mc.seed, mc.drawn_only)
    for a, b in zip(ours, theirs):
        assert set(a) == set(mc.dispersions)
        assert all(a[n] == b[n] for n in a)
    alone = draw(mc.dispersions, trajectory_nominal(mc.loader(mc.problem), mc.dispersions), 20, mc.seed)
    assert any(a["weight"] != b["weight"] for a, b in zip(alone, theirs))   # what a smaller set would draw
    assert mc.fingerprint(1)["drawn_only"] == mc.drawn_only and mc.metadata()["same_draws_as"].endswith(
        "montecarlo_flown_ascent.toml")


@pytest.mark.slow
def test_a_draw_outside_the_model_is_invalid_not_solved(tmp_path, small_problem):
    """A drawn entry weight below the empty weight (140,000 lb: the weight state's lower bound) is
    physically impossible: the sample is recorded as invalid, with the reason, and the run goes on."""
    disp = 'weight = { distribution = "uniform", half_width = { value = 30000, unit = "lbf" } }'
    mc = montecarlo_file.load(_file(tmp_path, small_problem, disp, samples=8))      # sample 6: 123,213 lb
    mc.max_iter, mc.continuation = 1, 0           # the valid samples need not converge here
    rows, _ = run_montecarlo(mc, workers=1, progress=False)
    for r in rows:
        if r["drawn_weight"] < 140000:
            assert r["status"] == "invalid" and "weight" in r["reason"] and "140000" in r["reason"]
        else:
            assert r["status"] in ("converged", "failed")
    assert any(r["status"] == "invalid" for r in rows) and any(r["status"] != "invalid" for r in rows)


def test_an_invalid_trim_draw_is_recorded(tmp_path):
    from ghv_casadi.scale.montecarlo import invalid_draw
    from ghv_casadi.vehicles import ghv
    model = ghv.build("flat")
    assert invalid_draw(model, {"CL_scale": 1.1, "weight": 250000}) is None
    assert "CL_scale" in invalid_draw(model, {"CL_scale": -0.1})
    assert "weight" in invalid_draw(model, {"weight": 139000.0})


def test_csv_output_quotes_a_reason_with_commas():
    """An invalid sample's reason holds the range '[140000, 300000]': the CSV keeps it one field."""
    import csv
    import io

    from ghv_casadi.interface.export import rows_csv
    rows = [{"sample": 0, "status": "invalid", "reason": "drawn weight = 123213 lbf is outside [140000, 300000]"},
            {"sample": 1, "status": "converged", "objective_longitude_deg": 22.4}]
    cols = ["sample", "status", "reason", "objective_longitude_deg"]
    back = list(csv.DictReader(io.StringIO(rows_csv(rows, cols))))
    assert back[0]["reason"] == rows[0]["reason"] and back[1]["reason"] == ""
    assert float(back[1]["objective_longitude_deg"]) == 22.4


@pytest.fixture(scope="module")
def small_nominal(small_problem):
    from ghv_casadi.interface.problem_file import load_problem
    from ghv_casadi.optimal_control.driver import run
    return run(load_problem(str(small_problem))).solution


@pytest.mark.slow
def test_the_nominal_multipliers_are_the_second_start(small_nominal):
    """At the nominal values, the nominal's point and multipliers are the optimum itself: the warm
    start converges in a few iterations (about 6), the primal start restarts the barrier (10-18).
    With a limit a solve one below what the primal start needs, the first start fails and the
    second converges, to the nominal optimum; with no budget left for the second, the sample fails."""
    from ghv_casadi.scale.montecarlo import solve_sample
    nom = small_nominal
    nominal = {"CL_scale": 1.0}
    sol, rec = solve_sample(nom.problem, nominal, nominal, nom.w, nom.lam, max_iter=500, continuation=0)
    primal = rec["iterations"]
    assert rec["start"] == "nominal" and primal > 7
    sol, rec = solve_sample(nom.problem, nominal, nominal, nom.w, nom.lam, max_iter=2 * (primal - 1),
                            first_iter=primal - 1, continuation=0)
    assert sol is not None and rec["start"] == "multipliers" and rec["iterations"] <= 2 * (primal - 1)
    assert sol.objective == pytest.approx(nom.objective, abs=1e-9)
    sol, rec = solve_sample(nom.problem, nominal, nominal, nom.w, nom.lam, max_iter=primal - 1,
                            first_iter=primal - 1, continuation=2)
    assert sol is None and rec["iterations"] == primal - 1          # the budget is the sample's, not a start's
    assert rec["solver_status"] == "Maximum_Iterations_Exceeded"


@pytest.mark.slow
def test_a_sample_that_fails_from_the_nominal_is_reached_by_continuation(small_nominal):
    """Hypersonic lift 0.7 and drag 1.3 of nominal: with one IPOPT iteration fewer than the quicker
    of the two direct starts needs (point alone; point and multipliers), both fail; two
    continuation steps (half the shift, then all of it, each from the last) converge within the
    same limit a solve (about 13 iterations each here, against 23-24 directly), to the direct
    solve's optimum: the last step is the drawn problem itself.  All of it by one NLP, whose
    parameters take each step's values."""
    from ghv_casadi.optimal_control.nlp import CollocationNLP
    from ghv_casadi.scale.montecarlo import perturbed_problem, solve_sample, trajectory_nominal
    names = ["CL_scale_hypersonic", "CD_scale_hypersonic"]
    nom = small_nominal
    nominal = trajectory_nominal(nom.problem, names)
    values = dict(zip(names, (0.7, 1.3)))
    direct, rec = solve_sample(nom.problem, nominal, values, nom.w, max_iter=500, continuation=0)
    assert direct is not None and rec["start"] == "nominal" and rec["continuation_steps"] == 0
    warm = CollocationNLP(perturbed_problem(nom.problem, nominal, values)).solve(nom.w, max_iter=500, lam=nom.lam)
    assert warm.objective == pytest.approx(direct.objective, abs=1e-9)
    n = min(rec["iterations"], warm.iterations)
    nlp = CollocationNLP(nom.problem)
    failed, rec1 = solve_sample(nom.problem, nominal, values, nom.w, nom.lam, max_iter=4 * (n - 1), first_iter=n - 1,
                                continuation=0, nlp=nlp)
    assert failed is None and rec1["start"] == "multipliers" and rec1["iterations"] == 2 * (n - 1)
    assert rec1["solver_status"] == "Maximum_Iterations_Exceeded"
    sol, rec2 = solve_sample(nom.problem, nominal, values, nom.w, nom.lam, max_iter=4 * (n - 1), first_iter=n - 1,
                             continuation=2, nlp=nlp)
    assert sol is not None and rec2["start"] == "continuation" and rec2["continuation_steps"] == 2
    assert 2 * (n - 1) < rec2["iterations"] <= 4 * (n - 1)
    assert sol.objective == pytest.approx(direct.objective, abs=1e-9)
    assert sol.problem.phases[0].params[sol.problem.phases[0].model.params.index("CL_scale_hypersonic")] == 0.7
    assert sol.objective < nom.objective          # less hypersonic L/D: a shorter glide
