"""Aerodynamic database tooling (issue 12): tables in, merging, least-squares fits, the fitted file flown."""
import json

import numpy as np
import pytest

import ghv_casadi as ghv
from ghv_casadi.core.data import models_dir
from ghv_casadi.errors import DataFileError
from ghv_casadi.interface.cli import main
from ghv_casadi.physics.aero.polynomial import Polynomial
from ghv_casadi.vehicles.ghv import aero_database as database
from ghv_casadi.vehicles.ghv.aero_database import AeroTables, Points, merge, read_csv, tables_from_polynomials
from ghv_casadi.vehicles.ghv.aero_fitting import _columns, _template, fit_points, fit_tables

K05 = models_dir() / "ghv" / "aero_keshmiri2005.json"


@pytest.fixture(scope="module")
def published():
    tabs = tables_from_polynomials()
    doc, reports = fit_tables(tabs, "published")
    return tabs, doc, reports


@pytest.mark.slow
def test_round_trip_with_the_published_structure(published):
    """Tables of the K05 polynomials (each regime at the NASA alpha and deflection breakpoints and 12 +
    the NASA Machs of its range), refitted with the published term structure, reproduce the tables to
    1e-10 (relative to each table's largest value) and the published coefficients to 1e-8 relative,
    measured on each term's contribution (|c - c0| max|monomial| <= 1e-8 max|table|).  The coefficient
    itself cannot be recovered where K05 prints a monomial twice (subsonic Cn,da has delta^3 twice: only
    the sum is determined, and it is, to 1e-8) or where a term contributes nothing (a 1.6e-20 M alpha)."""
    tabs, doc, reports = published
    _, tt = _template(K05)
    cl = {r.regime: r.terms for r in reports if (r.coefficient, r.part) == ("CL", "basic")}
    assert len(reports) == sum(t[0] != "mirror" for t in tt.values()) == 66   # every non-mirrored table
    for r in reports:
        key = (r.regime, r.coefficient, r.part)
        pts = tabs.points[key]
        ymax = np.max(np.abs(pts.value))
        assert r.max_error <= 1e-10 * max(ymax, 1e-300) + 1e-300, key
        pub = tt[key]
        mons = [p for _, p in pub]
        cla = Polynomial(cl[r.regime])(mach=pts.mach, alpha=pts.alpha_deg) if any("CLa" in p for p in mons) else None
        X = _columns(pts, mons, cla)
        # the same monomial printed twice: compare the sums
        fitted, printed, scale = {}, {}, {}
        for j, ((c, p), (c0, _)) in enumerate(zip(r.terms, pub)):
            k = tuple(sorted(p.items()))
            fitted[k] = fitted.get(k, 0.0) + c
            printed[k] = printed.get(k, 0.0) + c0
            scale[k] = np.max(np.abs(X[:, j]))
        for k in fitted:
            assert abs(fitted[k] - printed[k]) * scale[k] <= 1e-8 * ymax, (key, k, fitted[k], printed[k])


@pytest.mark.slow
def test_the_refitted_file_flies(published, tmp_path):
    """Trim at Mach 6, 80,000 ft with the refitted coefficient file: alpha within 1e-6 deg of the built-in set."""
    _, doc, _ = published
    path = tmp_path / "refit.json"
    path.write_text(json.dumps(doc))
    ref = ghv.ghv_model("flat")
    fit = ghv.vehicle("ghv", aero=f"file:{path}")
    assert fit.info["aero_kind"] == "file" and fit.info["aero_sha256"]
    a = [ghv.solve_trim(m, ghv.trim(m, "level", mach=6.0, altitude_ft=80000.0)) for m in (ref, fit)]
    assert abs(np.degrees(a[0].output("alpha") - a[1].output("alpha"))) < 1e-6
    assert abs(np.degrees(a[0].u[1] - a[1].u[1])) < 1e-5


def _noisy(order, sigma, seed, n_alpha=9, machs=np.linspace(4, 24, 11)):
    """A table of a known polynomial of total order ``order`` in Mach and alpha, plus N(0, sigma^2) noise."""
    rng = np.random.default_rng(seed)
    alphas = np.linspace(-1, 12, n_alpha)
    M, A = np.meshgrid(machs, alphas, indexing="ij")
    M, A = M.ravel(), A.ravel()
    m, a = M / 24, A / 12
    truth = 0.05 + 0.3 * a - 0.1 * m + 0.2 * a * m + (0.15 * a ** 2 - 0.08 * m ** 2 if order >= 2 else 0)
    if order >= 3:
        truth = truth + 0.1 * a ** 3 - 0.05 * a * m ** 2
    pts = Points(M, A, np.zeros_like(M), truth + rng.normal(0, sigma, M.size), ["synthetic"] * M.size)
    return pts, truth


@pytest.mark.parametrize("select", ["cv", "aic"])
def test_automatic_selection_does_not_fit_the_noise(select):
    """On tables of a cubic in (Mach, alpha) plus noise sigma = 1e-3 (the size of a coefficient's last
    printed digit here), over 20 seeds: the selected order is never above 4 and equals the true 3 in
    at least 15; the error against held-out noisy points is never below the noise (no fitting of the
    noise), and the fit is closer to the truth than the data are."""
    sigma, hits = 1e-3, 0
    for seed in range(20):
        pts, truth = _noisy(3, sigma, seed)
        rep = fit_points(pts, ("hypersonic", "CL", "basic"), select, 7)
        assert rep.order <= 4
        hits += rep.order == 3
        fitted = _columns(pts, [p for _, p in rep.terms]) @ np.array([c for c, _ in rep.terms])
        assert np.sqrt(np.mean((fitted - truth) ** 2)) < sigma
        held, _ = _noisy(3, sigma, 1000 + seed)
        held_err = np.sqrt(np.mean((fitted - held.value) ** 2))
        assert held_err >= 0.8 * sigma
    assert hits >= 15


def test_increments_vanish_undeflected():
    tabs = tables_from_polynomials(regimes=("hypersonic",))
    sub = AeroTables({k: v for k, v in tabs.points.items() if k[2] == "right_elevon"}, "test")
    _, reports = fit_tables(sub, "aic", 5)
    for r in reports:
        assert all(p.get("delta", 0) >= 1 for _, p in r.terms), r.part


def test_merge_priority_gap_filling_and_provenance():
    """Two hand-made sources: the wind tunnel (best) covers alpha 0-4 at Mach 6, the CFD alpha 0-8;
    where both have a point the wind tunnel's value is kept; alpha 6 and 8 come from the CFD; every
    point says which; a reversed priority keeps the CFD everywhere it has data."""
    def table(src, alphas, value):
        a = np.array(alphas, float)
        return AeroTables({("hypersonic", "CL", "basic"): Points(np.full(a.size, 6.0), a, np.zeros(a.size),
                                                                 value + 0.01 * a, [src] * a.size)}, src)
    wt, cfd = table("wind_tunnel", [0, 2, 4], 0.0), table("cfd", [0, 2, 4, 6, 8], 1.0)
    m = merge([cfd, wt], ["wind_tunnel", "cfd"]).points[("hypersonic", "CL", "basic")]
    assert list(m.alpha_deg) == [0, 2, 4, 6, 8]
    assert m.source == ["wind_tunnel"] * 3 + ["cfd"] * 2
    np.testing.assert_allclose(m.value, [0.0, 0.02, 0.04, 1.06, 1.08])
    rev = merge([cfd, wt], ["cfd", "wind_tunnel"]).points[("hypersonic", "CL", "basic")]
    assert rev.source == ["cfd"] * 5
    cov = database.coverage(merge([cfd, wt], ["wind_tunnel", "cfd"]))
    assert {(r["alpha_deg"], r["source"]) for r in cov} == {(0.0, "wind_tunnel"), (2.0, "wind_tunnel"),
                                                             (4.0, "wind_tunnel"), (6.0, "cfd"), (8.0, "cfd")}
    with pytest.raises(DataFileError, match="no rank"):
        merge([cfd, wt], ["wind_tunnel"])


@pytest.mark.slow
def test_csv_round_trip_and_the_shipped_breakpoint_tables(tmp_path):
    tabs = tables_from_polynomials(regimes=("hypersonic",))
    path = tmp_path / "t.csv"
    path.write_text(database.csv_text(tabs))
    back = read_csv(path)
    assert back.keys() == tabs.keys() and len(back) == len(tabs)
    k = ("hypersonic", "Cm", "basic")
    np.testing.assert_array_equal(back.points[k].value, tabs.points[k].value)
    nasa = database.read_breakpoint_json(models_dir() / "ghv" / "aero_tables_nasa_breakpoints.json")
    assert {k[0] for k in nasa.keys()} == {"subsonic", "supersonic", "hypersonic"}


BAD = [
    ("missing column", lambda t: t.replace("deflection_deg,value", "deflection_deg,val"), "<header>", "value"),
    ("angle units missing", lambda t: t.replace("# angles: deg\n", ""), "<header>", "angle units"),
    ("NaN", lambda t: t.replace(",0.2,", ",nan,", 1), "row 6, column value", "not finite"),
    ("duplicate point", None, "column value", "differs"),
    ("unknown part", lambda t: t.replace("hypersonic,CL,basic", "hypersonic,CL,flap", 1), "column part", "flap"),
]


def _small_csv():
    return ("# ghv_casadi aero table\n# angles: deg\n# deflections: trailing edge up positive\n"
            "regime,coefficient,part,mach,alpha_deg,deflection_deg,value,source\n"
            "hypersonic,CL,basic,6,0,,0.0,wt\n"
            "hypersonic,CL,basic,6,2,,0.2,wt\n"
            "hypersonic,CL,basic,6,4,,0.4,wt\n")


@pytest.mark.slow
@pytest.mark.parametrize("name,edit,where,why", BAD, ids=[b[0] for b in BAD])
def test_bad_tables_exit_2_naming_file_row_and_column(tmp_path, capsys, name, edit, where, why):
    text = _small_csv()
    text = text + "hypersonic,CL,basic,6,4,,0.5,wt\n" if edit is None else edit(text)
    path = tmp_path / "bad.csv"
    path.write_text(text)
    out = tmp_path / "never.json"
    assert main(["fit", str(path), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "bad.csv" in err and where in err and why in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.slow
def test_fit_cli_on_the_shipped_tables_and_aero_flag(tmp_path, capsys):
    out = tmp_path / "fit.json"
    assert main(["fit", str(models_dir() / "ghv" / "aero_tables_nasa_breakpoints.json"), "-o", str(out),
                 "--select", "aic", "--max-order", "5", "--json", "--quiet", "--plot", str(tmp_path)]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["status"] == "fitted" and rep["missing_for_a_model"] == [] and rep["tables"] > 60
    assert all(f["condition"] > 0 and f["rms"] >= 0 for f in rep["fits"])
    assert (tmp_path / "fit_CL.png").stat().st_size > 1000 and (tmp_path / "coverage.png").exists()
    assert main(["aero", "--aero", str(out), "--mach", "6", "--alpha", "4", "--json"]) == 0
    fitted = json.loads(capsys.readouterr().out)
    assert main(["aero", "--mach", "6", "--alpha", "4", "--json"]) == 0
    builtin = json.loads(capsys.readouterr().out)
    assert fitted["CL"] == pytest.approx(builtin["CL"], abs=5e-3)       # a blended table, refitted: close
    assert main(["trim", "--aero", str(out), "--mach", "6", "--alt", "80000", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "trimmed"
    assert main(["aero", "--aero", str(tmp_path / "nope.json"), "--mach", "6", "--alpha", "4"]) == 2


@pytest.mark.slow
def test_problem_files_take_a_fitted_aero_file(published, tmp_path):
    from ghv_casadi.core.data import ocp_dir
    from ghv_casadi.interface import problem_file
    _, doc, _ = published
    (tmp_path / "refit.json").write_text(json.dumps(doc))
    text = (ocp_dir() / "ascent.toml").read_text().replace('[problem]\n',
                                                           '[problem]\noptions = { aero = "file:refit.json" }\n', 1)
    path = tmp_path / "ascent_refit.toml"
    path.write_text(text)
    p = problem_file.load(path)
    assert p.phases[0].model.info["aero_kind"] == "file"
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("file:refit.json", "file:missing.json"))
    with pytest.raises(problem_file.ProblemFileError, match="problem.options.aero"):
        problem_file.load(bad)
