"""Behaviour of the aerodynamic model: blend smoothness, residual policy, validity policy, tables."""
import json
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ghv_casadi.errors import DataFileError, GHVInputError
from ghv_casadi.vehicles.ghv.aero import COEFFICIENTS, AeroOptions, KeshmiriAero
from ghv_casadi.vehicles.ghv.aero_tables import TabulatedAero

D = np.pi / 180


def _sym_fn(aero):
    s = [ca.SX.sym(n) for n in ("m", "a", "b", "dr", "dl", "du")]
    out = aero.symbolic(*s)
    vec = ca.vertcat(*[out[c] for c in COEFFICIENTS])
    return ca.Function("c", s, [vec, ca.jacobian(vec, s[0])])


@pytest.mark.slow
@pytest.mark.parametrize("edge", [0.90, 1.10, 3.60, 4.00])
def test_blend_is_c1_in_mach(aero, edge):
    f = _sym_fn(aero)
    for alpha in (0.0, 4.0, 10.0):
        args = (alpha * D, 0.02, -5 * D, 3 * D, 2 * D)
        lo, hi = f(edge - 1e-7, *args), f(edge + 1e-7, *args)
        # values differ by slope x 2e-7, slopes by curvature x 2e-7
        np.testing.assert_allclose(np.array(hi[0]), np.array(lo[0]), atol=1e-6)
        np.testing.assert_allclose(np.array(hi[1]), np.array(lo[1]), atol=1e-4)


@pytest.mark.slow
def test_blend_has_no_jumps_over_the_mach_range(aero):
    mach = np.linspace(0.3, 24.2, 20001)
    F = aero.function.map(len(mach))
    cl = np.asarray(F(mach[None, :], 6 * D, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[0]).ravel()
    step = np.abs(np.diff(cl))
    # the steepest place is the sub/supersonic blend near M 0.98 (the fits differ by 0.04 there):
    # 7e-4 per 0.0012 in Mach; a switch instead of the blend would be a jump of 0.049 at M 4
    assert step.max() < 1e-3


def test_regime_weights(aero):
    for m, expect in [(0.5, (1, 0, 0)), (2.0, (0, 1, 0)), (10.0, (0, 0, 1)), (4.0, (0, 0, 1)), (0.9, (1, 0, 0))]:
        assert [float(w) for w in aero.regime_weights(m)] == pytest.approx(expect)
    for m in np.linspace(0.3, 24.2, 101):
        assert float(sum(aero.regime_weights(m))) == pytest.approx(1.0)


@pytest.mark.slow
def test_residuals_removed_means_zero_increments_at_zero_deflection(aero, aero_keep):
    parts = aero.parts_function()
    keep = aero_keep.parts_function()
    for mach in (0.5, 2.0, 6.0, 15.0, 24.0):
        for alpha in (-1.0, 3.0, 11.0):
            out = parts(mach=mach, alpha_rad=alpha * D, right_elevon_rad=0, left_elevon_rad=0, rudder_rad=0)
            for key, value in out.items():
                if key.split(".")[1] in ("right_elevon", "left_elevon", "rudder"):
                    assert float(value) == 0.0, key
    # and the 'keep' reading really differs: the rudder C_m residual reaches +0.05 at M 24
    k = keep(mach=24.0, alpha_rad=2 * D, right_elevon_rad=0, left_elevon_rad=0, rudder_rad=0)
    assert float(k["Cm.rudder"]) > 0.04


@pytest.mark.slow
def test_removed_and_kept_agree_on_deflection_effects(aero, aero_keep):
    """Removal subtracts a constant in the deflection: differences between two deflections agree."""
    for name in ("right_elevon_rad", "rudder_rad"):
        a1 = aero(10.0, 3 * D, **{name: 7 * D})
        a0 = aero(10.0, 3 * D)
        k1 = aero_keep(10.0, 3 * D, **{name: 7 * D})
        k0 = aero_keep(10.0, 3 * D)
        for c in COEFFICIENTS:
            assert a1[c] - a0[c] == pytest.approx(k1[c] - k0[c], abs=1e-12)


@pytest.mark.parametrize("aero_fixture", ["aero", "aero_keep"])
def test_symmetric_elevons_give_no_lateral_coefficients(request, aero_fixture):
    a = request.getfixturevalue(aero_fixture)
    c = a(8.0, 4 * D, 0.0, -6 * D, -6 * D, 0.0)
    for k in ("CY", "Cl", "Cn"):
        assert c[k] == pytest.approx(0.0, abs=1e-15)
    c = a(8.0, 4 * D, 0.0, -6 * D, 6 * D, 0.0)   # differential elevons roll the vehicle
    assert abs(c["Cl"]) > 1e-4


def test_sideslip_and_rates_enter_linearly(aero):
    base = aero(15.0, 2 * D)
    b = aero(15.0, 2 * D, beta_rad=0.01)
    assert (b["CY"] - base["CY"]) / 0.01 == pytest.approx(-0.371, abs=0.01)  # C_Y,beta at M 15, alpha ~ 0-2 deg
    q = aero(15.0, 2 * D, q_hat=0.001)
    assert (q["Cm"] - base["Cm"]) / 0.001 < -0.1                           # pitch damping


@pytest.mark.slow
def test_validity_policy():
    clip = KeshmiriAero(AeroOptions(out_of_range="clip"))
    extra = KeshmiriAero(AeroOptions(out_of_range="extrapolate"))
    assert clip(10.0, 15 * D) == clip(10.0, 12 * D)
    assert extra(10.0, 15 * D)["CL"] != pytest.approx(clip(10.0, 15 * D)["CL"])
    assert clip(26.0, 3 * D) == clip(24.2, 3 * D)
    assert clip(10.0, 3 * D, right_elevon_rad=30 * D) == clip(10.0, 3 * D, right_elevon_rad=20 * D)
    with pytest.raises(GHVInputError, match=r"alpha = 15 deg is outside .* \[-1, 12\] deg"):
        clip.check_validity(10.0, 15.0)
    with pytest.raises(GHVInputError, match="rudder"):
        clip.check_validity(10.0, 2.0, rudder_deg=-25)
    clip.check_validity(10.0, 2.0, 20.0, -20.0, 0.0)


def test_bad_options():
    with pytest.raises(GHVInputError, match="control_residuals"):
        AeroOptions(control_residuals="maybe")
    with pytest.raises(GHVInputError, match="blend windows"):
        AeroOptions(blend_sub_super=(1.2, 1.0))


def test_options_recorded(aero):
    d = aero.describe()
    assert d["control_residuals"] == "remove" and d["blend_super_hyper"] == [3.6, 4.0]
    assert "AIAA 2005-6257" in d["aero_source"]


@pytest.fixture(scope="module")
def tables():
    return TabulatedAero(AeroOptions(control_residuals="keep"))


@pytest.mark.slow
def test_tables_reproduce_polynomials_at_breakpoints(tables, aero_keep):
    parts = aero_keep.parts_function()
    for (coeff, part), f in tables.interp.items():
        for m in tables.mach:
            for a in tables.alpha_deg:
                ds = tables.delta_deg if part in ("right_elevon", "left_elevon", "rudder") else [0.0]
                for d in ds:
                    kw = {"right_elevon_rad": 0.0, "left_elevon_rad": 0.0, "rudder_rad": 0.0}
                    if part in ("right_elevon", "left_elevon", "rudder"):
                        kw[part + "_rad"] = d * D
                        got = float(f([m, a, d]))
                    else:
                        got = float(f([m, a]))
                    want = float(parts(mach=m, alpha_rad=a * D, **kw)[f"{coeff}.{part}"])
                    assert got == pytest.approx(want, abs=1e-10), (coeff, part, m, a, d)


@pytest.mark.slow
def test_tables_file_matches_generator():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    try:
        import make_aero_tables
    except ImportError:
        pytest.skip("tools/ not beside the tests")
    from ghv_casadi.core.data import models_dir
    stored = json.loads((models_dir() / "ghv" / "aero_tables_nasa_breakpoints.json").read_text())
    fresh = make_aero_tables.build()
    assert stored["breakpoints"] == fresh["breakpoints"]
    for coeff in fresh["tables"]:
        for part in fresh["tables"][coeff]:
            np.testing.assert_allclose(stored["tables"][coeff][part], fresh["tables"][coeff][part], atol=1e-14)


@pytest.mark.slow
def test_tables_close_to_polynomials_between_breakpoints(aero):
    t = TabulatedAero()
    for mach, alpha in [(6.0, 3.0), (12.0, 5.0), (18.0, 7.0)]:
        a, b = t(mach, alpha * D, 0.01, -5 * D, -5 * D, 2 * D), aero(mach, alpha * D, 0.01, -5 * D, -5 * D, 2 * D)
        assert a["CL"] == pytest.approx(b["CL"], rel=0.02)
        assert a["Cm"] == pytest.approx(b["Cm"], abs=5e-4)


@pytest.mark.slow
def test_tables_are_differentiable(tables):
    f = _sym_fn(tables)
    out = f(7.0, 3 * D, 0.0, -4 * D, -4 * D, 0.0)
    assert np.all(np.isfinite(np.array(out[1])))


@pytest.mark.slow
def test_both_databases_share_one_interface(tables, aero):
    """The tables check validity against their own breakpoint range and break down into parts, as the
    polynomials do; the parts add up to the coefficients at zero sideslip and rates."""
    assert tables.box[0] == (0.3, 24.2) and tables.box[1] == (-1.0, 12.0)
    with pytest.raises(GHVInputError, match="mach = 30 is outside"):
        tables.check_validity(30.0, 2.0)
    for db in (tables, aero):
        pf = db.parts_function()
        out = pf(mach=6.0, alpha_rad=3 * D, right_elevon_rad=-4 * D, left_elevon_rad=-4 * D, rudder_rad=0.0)
        total = db(6.0, 3 * D, 0.0, -4 * D, -4 * D, 0.0)
        cm = sum(float(v) for k, v in out.items() if k.startswith("Cm.") and k.split(".")[1] not in ("q",))
        assert cm == pytest.approx(total["Cm"], rel=1e-9, abs=1e-12)


def _write(tmp_path, doc):
    path = tmp_path / "aero.json"
    path.write_text(json.dumps(doc))
    return path


def test_malformed_data_file_names_file_and_key(tmp_path):
    from ghv_casadi.core.data import models_dir
    good = json.loads((models_dir() / "ghv" / "aero_keshmiri2005.json").read_text())
    bad = json.loads(json.dumps(good))
    bad["regimes"]["hypersonic"]["CL"]["basic"]["terms"][2] = [1.0, "alpha^2 gamma"]
    with pytest.raises(DataFileError,
                       match=r"aero\.json: key 'regimes\.hypersonic\.CL\.basic\.terms\[2\]': unknown factor 'gamma'"):
        KeshmiriAero(path=_write(tmp_path, bad))
    bad = json.loads(json.dumps(good))
    del bad["regimes"]["supersonic"]["Cm"]
    with pytest.raises(DataFileError, match=r"key 'Cm': missing"):
        KeshmiriAero(path=_write(tmp_path, bad))
    bad = json.loads(json.dumps(good))
    bad["regimes"]["subsonic"]["CD"]["rudder"]["terms"][0][0] = "0.1"
    with pytest.raises(DataFileError, match=r"CD\.rudder\.terms\[0\]'.*finite number"):
        KeshmiriAero(path=_write(tmp_path, bad))
    (tmp_path / "broken.json").write_text("{ not json")
    with pytest.raises(DataFileError, match=r"broken\.json: key '<line 1>': invalid JSON"):
        KeshmiriAero(path=tmp_path / "broken.json")
