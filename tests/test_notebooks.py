"""Every notebook in notebooks/ runs from top to bottom (code cells executed in order)."""
import json
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
pytestmark = pytest.mark.slow
#: notebooks that use an optional dependency (the test extra installs it)
NEEDS = {"trim_and_linear_models.ipynb": "control", "scale_out.ipynb": "dask.distributed"}


def test_the_documented_notebooks_are_there():
    names = {p.name for p in NOTEBOOKS}
    assert {"model_overview.ipynb", "trim_and_linear_models.ipynb", "shuttle_reentry.ipynb",
            "ghv_reentry.ipynb", "ghv_ascent.ipynb", "ghv_mission.ipynb", "simulation_and_control.ipynb",
            "aero_database_fitting.ipynb", "scale_out.ipynb"} <= names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs(path):
    """A smoke test: every code cell runs without an exception (the cells assert what they show)."""
    import matplotlib.pyplot as plt
    if path.name in NEEDS:
        pytest.importorskip(NEEDS[path.name])
    nb = json.loads(path.read_text())
    namespace = {"__name__": "__notebook__"}
    for i, c in enumerate(nb["cells"]):
        if c["cell_type"] == "code":
            code = "".join(c["source"])
            exec(compile(code, f"{path.name}[cell {i}]", "exec"), namespace)  # noqa: S102 - our notebooks
    plt.close("all")
