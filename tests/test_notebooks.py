"""Every notebook in notebooks/ runs from top to bottom (code cells executed in order)."""
import json
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    assert NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs(path):
    import matplotlib.pyplot as plt
    nb = json.loads(path.read_text())
    namespace = {"__name__": "__notebook__"}
    for i, c in enumerate(nb["cells"]):
        if c["cell_type"] == "code":
            code = "".join(c["source"])
            exec(compile(code, f"{path.name}[cell {i}]", "exec"), namespace)  # noqa: S102 - our notebooks
    plt.close("all")
