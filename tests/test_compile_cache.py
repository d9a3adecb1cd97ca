"""Native builds of CasADi Functions (ghv_casadi.core.cache): every optimisation level gives the
virtual machine's results to the bit, and a quick build is upgraded by a background build that the
next calls use, started once, atomically."""
import os
import time

import casadi as ca
import numpy as np
import pytest

from ghv_casadi.core import cache


def _function():
    """A small function with the operations of the models: powers, exp, sqrt, atan2, division."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 2)
    rho = 0.0023769 * ca.exp(-x[0] / 23800.0) * p[0]
    y = ca.vertcat(0.5 * rho * x[1] ** 2 * (0.02 + 0.3 * x[2] ** 2 + p[1] * x[2] ** 3),
                   ca.atan2(x[2], ca.sqrt(1 + x[1] ** 2)) / (1 + rho), ca.tanh(x[2] * 40.0) * x[1] ** 1.5)
    return ca.Function("toy_atoms", [x, p], [ca.jacobian(y, x) @ y])


@pytest.fixture
def compiler(tmp_path, monkeypatch):
    if cache.find_compiler() is None:
        pytest.skip("no C compiler on this machine: the VM is used (tested in test_ocp)")
    monkeypatch.setenv("GHV_CASADI_CACHE", str(tmp_path))
    return tmp_path


def test_every_build_level_gives_the_vm_results_to_the_bit(compiler):
    f = _function()
    rng = np.random.default_rng(3)
    X = np.vstack([rng.uniform(0, 150000, 400), rng.uniform(100, 12000, 400), rng.uniform(-0.3, 0.3, 400)])
    P = np.vstack([rng.uniform(0.8, 1.2, 400), rng.normal(0, 1, 400)])
    ref = np.asarray(f.map(400)(X, P))
    for flags in (("-O0",), ("-O1",), ("-O2",)):
        g = cache.compile_function(f, flags)
        assert g.class_name() == "External"
        np.testing.assert_array_equal(np.asarray(g.map(400)(X, P)), ref)


def test_a_quick_build_is_upgraded_in_the_background_for_the_next_calls(compiler, monkeypatch):
    monkeypatch.setenv("GHV_CASADI_BACKGROUND_COMPILE", "1")
    loaded = []
    external = ca.external
    monkeypatch.setattr(cache.ca, "external", lambda name, path: loaded.append(path) or external(name, path))
    f = _function()
    cache.compile_function(f, ("-O0",), upgrade=("-O1",))
    quick = loaded[-1]
    libs = lambda: sorted(p.name for p in compiler.glob("toy_atoms_*.so"))  # noqa: E731
    deadline = time.time() + 120
    while len(libs()) < 2 and time.time() < deadline:
        time.sleep(0.2)
    assert len(libs()) == 2, "the background build did not appear within 120 s"
    while list(compiler.glob("*.building")) and time.time() < deadline:
        time.sleep(0.1)
    assert not list(compiler.glob("*.building")) and not list(compiler.glob("*.c"))   # it cleans up
    assert not [p for p in compiler.iterdir() if ".so." in p.name]                     # no partial library
    g = cache.compile_function(f, ("-O0",), upgrade=("-O1",))
    assert loaded[-1] != quick and os.path.basename(loaded[-1]) in libs()
    x, p = ca.DM([30000, 3000, 0.1]), ca.DM([1.0, 0.2])
    assert np.array_equal(np.asarray(g(x, p)), np.asarray(f(x, p)))


def test_a_build_in_progress_is_not_started_twice_and_a_stale_one_is_restarted(compiler, monkeypatch):
    monkeypatch.setenv("GHV_CASADI_BACKGROUND_COMPILE", "1")
    started = []
    monkeypatch.setattr(cache.subprocess, "run", lambda cmd, **kw: started.append(cmd))
    code = b"/* never compiled */"
    lib = compiler / "toy_atoms_0123.so"
    lib.with_suffix(".building").touch()                    # another process builds it
    cache._build_later("cc", code, lib, ("-O1",))
    assert started == [] and not lib.with_suffix(".c").exists()
    old = time.time() - cache.STALE_BUILD_S - 60
    os.utime(lib.with_suffix(".building"), (old, old))     # ... or died long ago
    cache._build_later("cc", code, lib, ("-O1",))
    assert len(started) == 1 and lib.with_suffix(".c").read_bytes() == code
    assert started[0][:2] == ["sh", "-c"] and "-O1" in started[0][2] and "&" in started[0][2]


def test_no_background_build_when_turned_off(compiler, monkeypatch):
    monkeypatch.setenv("GHV_CASADI_BACKGROUND_COMPILE", "0")
    cache.compile_function(_function(), ("-O0",), upgrade=("-O1",))
    assert len(list(compiler.glob("toy_atoms_*.so"))) == 1 and not list(compiler.glob("*.building"))
