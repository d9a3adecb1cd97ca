import os

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def flat():
    from ghv_casadi.vehicles.ghv import build
    return build("flat")


@pytest.fixture(scope="session")
def spherical():
    from ghv_casadi.vehicles.ghv import build
    return build("spherical")


@pytest.fixture(scope="session")
def point_mass():
    from ghv_casadi.vehicles.ghv import build
    return build("point_mass")


@pytest.fixture(scope="session")
def aero():
    from ghv_casadi.vehicles.ghv.aero import KeshmiriAero
    return KeshmiriAero()


@pytest.fixture(scope="session")
def aero_keep():
    from ghv_casadi.vehicles.ghv.aero import AeroOptions, KeshmiriAero
    return KeshmiriAero(AeroOptions.as_published())


@pytest.fixture(autouse=True, scope="session")
def _compile_cache(tmp_path_factory):
    os.environ.setdefault("GHV_CASADI_CACHE", str(tmp_path_factory.mktemp("ghv_cache")))
    # no optimised builds started in the background for later runs: they would share the CPUs with
    # the tests (tests/test_compile_cache.py runs one on purpose)
    os.environ.setdefault("GHV_CASADI_BACKGROUND_COMPILE", "0")
