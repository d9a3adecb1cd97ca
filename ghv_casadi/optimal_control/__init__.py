"""Trajectory optimisation by direct collocation over the project's models.

- :mod:`.problem`: phases, boundary conditions, path constraints, objectives;
- :mod:`.transcription`: trapezoidal, Hermite-Simpson, Legendre-Gauss-Radau;
- :mod:`.solve`: the NLP (SX, IPOPT), failures with a report;
- :mod:`.solution`: dense sampling, CSV/JSON/.mat, plots, forward simulation;
- :mod:`.mesh`: mesh refinement;  :mod:`.driver`: continuation, solve and refinement in one call;
- :mod:`.problem_file`: the TOML problem files of ``ocp/``.
"""
