"""One vehicle spec (model + options) in problem, scenario and Monte Carlo files and at the command
line (--option KEY=VALUE and its shorthands); the former spellings still work, with a deprecation
message."""
import warnings

import pytest

from ghv_casadi.core.data import ocp_dir
from ghv_casadi.errors import GHVDeprecationWarning, GHVInputError
from ghv_casadi.interface import montecarlo_file, problem_file, scenario_file
from ghv_casadi.interface.cli import main
from ghv_casadi.interface.cli.common import _vehicle_options
from ghv_casadi.interface.vehicle_spec import merged, parse_cli_option


def test_cli_options_parse_as_toml_with_dotted_keys_and_units():
    o = {}
    parse_cli_option("eom=spherical", o)
    parse_cli_option("propulsion.model=tm102610", o)
    parse_cli_option("propulsion.rocket_augmentation=true", o)
    parse_cli_option("propulsion.turbojet_to_ramjet_mach=[1.75, 2.25]", o)
    parse_cli_option('propulsion.rocket_isp_vacuum_s={ value = 4.5, unit = "s" }', o)
    parse_cli_option("xcg=3", o)
    assert o == {"eom": "spherical", "xcg": 3.0,
                 "propulsion": {"model": "tm102610", "rocket_augmentation": True,
                                "turbojet_to_ramjet_mach": (1.75, 2.25), "rocket_isp_vacuum_s": 4.5}}
    parse_cli_option("eom=spherical", o)          # the same value again is no conflict
    for bad, reason in (("eom", "expected KEY=VALUE"), ("=3", "expected KEY=VALUE"), ("a..b=1", "expected KEY=VALUE"),
                        ("eom=flat", "set twice"), ("eom.x=1", "already set to a value"),
                        ('t={ value = 1, unit = "furlong" }', "unit 'furlong' is not known"),
                        ("aero=file:no_such_file.json", "no file")):
        with pytest.raises(GHVInputError, match=reason) as err:
            parse_cli_option(bad, dict(o))
        assert str(err.value).startswith("--option")


def test_shorthand_flags_expand_to_the_options_they_document(tmp_path):
    from types import SimpleNamespace
    f = tmp_path / "fit.json"
    f.write_text("{}")
    args = SimpleNamespace(earth="spherical", residuals="keep", aero=str(f), tables=False, propulsion="tm102610",
                           vehicle_option=["propulsion.rocket_augmentation=true"])
    assert _vehicle_options(args) == {"eom": "spherical", "residuals": "keep", "aero": f"file:{f}",
                                      "propulsion": {"model": "tm102610", "rocket_augmentation": True}}
    args.vehicle_option = ["eom=flat"]
    with pytest.raises(GHVInputError, match="--option eom: set twice"):
        _vehicle_options(args)
    assert merged({"propulsion": {"model": "keshmiri", "x": 1}, "eom": "flat"}, {"propulsion": {"model": "tm"}}) == \
        {"propulsion": {"model": "tm", "x": 1}, "eom": "flat"}
    assert merged({"eom": "flat"}, {"eom": None, "calibration": None}) == {"eom": "flat"}     # None: not given


def test_option_and_its_shorthand_give_the_same_model(capsys):
    assert main(["signals", "--vehicle", "ghv", "--option", "eom=point_mass"]) == 0
    by_option = capsys.readouterr().out
    assert main(["signals", "--vehicle", "ghv", "--eom", "point_mass"]) == 0
    assert capsys.readouterr().out == by_option and "states (7)" in by_option
    assert main(["signals", "--vehicle", "ghv", "--option", "colour=red"]) == 2
    assert "--option colour: vehicle 'ghv' takes no such option" in capsys.readouterr().err


def _problem(tmp_path, problem_lines):
    text = (ocp_dir() / "ascent.toml").read_text().replace("[problem]\n", "[problem]\n" + problem_lines, 1)
    path = tmp_path / "p.toml"
    path.write_text(text)
    return path


def test_problem_options_and_the_former_keys_build_the_same_model(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")            # the new spelling warns of nothing
        new = problem_file.load(_problem(tmp_path, 'options = { propulsion = { model = "tm102610" }, '
                                                   'calibration = "wind_tunnel" }\n'))
    with pytest.warns(GHVDeprecationWarning) as record:
        old = problem_file.load(_problem(tmp_path, 'propulsion = { model = "tm102610" }\n'
                                                   'aero_calibration = "wind_tunnel"\n'))
    said = [str(w.message) for w in record]
    assert any("'problem.propulsion' is deprecated; write it as 'problem.options.propulsion'" in m for m in said)
    assert any("'problem.aero_calibration' is deprecated; write it as 'problem.options.calibration'" in m
               for m in said)
    for p in (new, old):
        info = p.phases[0].model.info
        assert info["propulsion_model"] == "tm102610" and info["hypersonic_drag_calibration"] == "wind_tunnel"
    # the command line's options over the file's, key by key
    p = problem_file.load(_problem(tmp_path, 'options = { propulsion = { model = "tm102610" } }\n'),
                          options={"propulsion": {"model": "keshmiri"}})
    assert p.phases[0].model.info["propulsion_model"] == "keshmiri"


@pytest.mark.parametrize("lines, key, reason", [
    ('options = { propulsion = { model = "tm102610" } }\npropulsion = { model = "keshmiri" }\n', "problem.propulsion",
     "give it once"),
    ('options = { colour = "red" }\n', "problem.options.colour", "takes no such option"),
    ('options = { calibration = "cfd" }\n', "problem.options.calibration", "'cfd' is not"),
    ('options = { aero = "file:missing.json" }\n', "problem.options.aero", "no file"),
    ('options = 5\n', "problem.options", "expected a table"),
])
def test_problem_options_errors_name_their_key(tmp_path, lines, key, reason):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GHVDeprecationWarning)
        with pytest.raises(problem_file.ProblemFileError) as err:
            problem_file.load(_problem(tmp_path, lines))
    assert err.value.key == key and reason in str(err.value)


def test_montecarlo_files_name_their_vehicle_model_and_the_former_key_warns(tmp_path):
    text = montecarlo_file.resolve("montecarlo_m6_trim.toml").read_text()
    assert 'model = "ghv"' in text
    (tmp_path / "new.toml").write_text(text)
    (tmp_path / "old.toml").write_text(text.replace('model = "ghv"', 'vehicle = "ghv"'))
    (tmp_path / "both.toml").write_text(text.replace('model = "ghv"', 'model = "ghv"\nvehicle = "ghv"'))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new = montecarlo_file.load(tmp_path / "new.toml")
    with pytest.warns(GHVDeprecationWarning, match="montecarlo.vehicle"):
        old = montecarlo_file.load(tmp_path / "old.toml")
    assert (new.vehicle, new.options) == (old.vehicle, old.options) == ("ghv", {"eom": "flat"})
    assert (new.condition, new.dispersions) == (old.condition, old.dispersions)
    with pytest.raises(problem_file.ProblemFileError, match="give one of them"):
        montecarlo_file.load(tmp_path / "both.toml")


def test_scenario_options_are_read_like_the_problem_files(tmp_path):
    text = scenario_file.resolve("m5_elevon_doublet.toml").read_text()
    (tmp_path / "s.toml").write_text(text.replace('options = { eom = "flat" }', 'options = { eom = "spherical" }'))
    sc = scenario_file.load(tmp_path / "s.toml")
    assert "latitude" in sc.model.states
    (tmp_path / "s.toml").write_text(text.replace('options = { eom = "flat" }', 'options = { eom = "round" }'))
    with pytest.raises(problem_file.ProblemFileError) as err:
        scenario_file.load(tmp_path / "s.toml")
    assert err.value.key == "scenario.options.eom"


def test_load_problems_former_keywords_still_work_with_a_deprecation_message():
    import ghv_casadi as ghv
    with pytest.warns(GHVDeprecationWarning, match="options="):
        p = ghv.load_problem("ascent.toml", {"intervals": 2}, propulsion_model="tm102610")
    assert p.phases[0].model.info["propulsion_model"] == "tm102610"


def test_the_command_line_shows_a_former_key_as_one_warning_line(tmp_path, capsys):
    path = _problem(tmp_path, 'aero_calibration = "cfd"\n')
    assert main(["optimize", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and err[0].startswith("ghv: warning: ")
    assert "'problem.aero_calibration' is deprecated" in err[0]
    assert err[1].startswith("ghv: error: ") and "key 'problem.aero_calibration'" in err[1] and "'cfd'" in err[1]
