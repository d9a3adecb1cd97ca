"""Write the notebooks in notebooks/ from the cell sources below (``python tools/make_notebooks.py``).

The notebooks are kept as plain code so that they stay reviewable; tests/test_notebooks.py executes
every code cell.
"""
import json
from pathlib import Path

NOTEBOOKS = {
    "model_overview.ipynb": [
        ("markdown", "# The GHV model at a glance\n\nCoefficient maps vs Mach and angle of attack, thrust and "
                     "specific impulse vs Mach, mass properties vs weight. Everything here is evaluated from "
                     "the same CasADi graphs the trim and trajectory tools use."),
        ("code", "import numpy as np\nimport matplotlib.pyplot as plt\nimport ghv_casadi as ghv\n"
                 "from ghv_casadi import plots\nfrom ghv_casadi.aero.keshmiri import KeshmiriAero\n"
                 "from ghv_casadi.units import DEG\nprint(ghv.__version__)"),
        ("markdown", "## Aerodynamic coefficients\n\nThe three Keshmiri regimes are blended over the grey Mach "
                     "windows (C2). The control-increment residuals are removed by default; the second "
                     "figure shows the pitching moment with them kept, where the rudder fit's Mach-only "
                     "terms push C_m up at high Mach."),
        ("code", "fig = plots.aero_maps()"),
        ("code", "keep = KeshmiriAero(ghv.AeroOptions(control_residuals='keep'))\nfig = plots.aero_maps(keep)"),
        ("markdown", "A coefficient map over Mach and alpha (C_L / C_D) shows where the vehicle flies "
                     "efficiently:"),
        ("code", "aero = KeshmiriAero()\nmach = np.linspace(0.5, 24, 120)\nalpha = np.linspace(-1, 12, 53)\n"
                 "M, A = np.meshgrid(mach, alpha)\nF = aero.function.map(M.size)\n"
                 "out = F(M.ravel()[None, :], A.ravel()[None, :] * DEG, 0, 0, 0, 0, 0, 0, 0)\n"
                 "LD = (np.asarray(out[0]) / np.asarray(out[1])).reshape(M.shape)\n"
                 "fig, ax = plt.subplots(figsize=(8, 4))\ncs = ax.contourf(M, A, LD, levels=np.linspace(-2, 8, 21))\n"
                 "fig.colorbar(cs, label='L/D')\nax.set_xscale('log'); ax.set_xlabel('Mach'); ax.set_ylabel('alpha [deg]')\n"
                 "assert np.all(np.isfinite(LD))"),
        ("markdown", "## Propulsion\n\nTurbojet below Mach 2, ramjet to Mach 4, rocket above, blended over "
                     "the grey windows; fuel flow is thrust over the NASA TM-102610 Fig. 35 specific impulse."),
        ("code", "fig = plots.propulsion_curves()"),
        ("markdown", "## Mass properties\n\nSmooth fits through the NASA TM-102610 Fig. 33 readings."),
        ("code", "fig = plots.mass_properties()"),
        ("markdown", "## One evaluation of the 6-DOF model"),
        ("code", "model = ghv.ghv_model('flat')\nprint(model)\n"
                 "x = model.state({'u': 4830.0, 'w': 169.0, 'q0': np.cos(0.0175), 'q2': np.sin(0.0175),\n"
                 "                 'altitude': 65000.0, 'weight': 250000.0})\n"
                 "u = model.control({'throttle': 0.4, 'right_elevon': -0.1, 'left_elevon': -0.1})\n"
                 "res = model.evaluate(x, u)\n"
                 "for name in ('mach', 'dynamic_pressure', 'lift', 'drag', 'thrust_out', 'fuel_flow', 'pitch_moment'):\n"
                 "    print(f\"{name:<18} {res['y'][name]:12.5g} {model.outputs[name].unit}\")"),
    ],
}


def cell(kind, text):
    lines = text.splitlines(keepends=True)
    c = {"cell_type": kind, "metadata": {}, "source": lines}
    if kind == "code":
        c.update({"execution_count": None, "outputs": []})
    return c


def main():
    out = Path(__file__).resolve().parent.parent / "notebooks"
    out.mkdir(exist_ok=True)
    for name, cells in NOTEBOOKS.items():
        nb = {"cells": [cell(k, t) for k, t in cells], "metadata": {
            "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
            "language_info": {"name": "python"}}, "nbformat": 4, "nbformat_minor": 5}
        (out / name).write_text(json.dumps(nb, indent=1) + "\n")
        print("wrote", out / name)


if __name__ == "__main__":
    main()
