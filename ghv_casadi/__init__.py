"""ghv_casadi: flight dynamics and optimal control of the NASA winged-cone Generic Hypersonic Vehicle.

The equations of motion, the aerodynamic fits and the engine curves are CasADi symbolic graphs.
Units inside the library: ft, slug, lbf, s, angles in rad (see :mod:`ghv_casadi.units`).

The public API is flat and loaded lazily (a name's module is imported on first use, so ``import
ghv_casadi`` and the CLI start fast)::

    import ghv_casadi as ghv
    model = ghv.ghv_model("flat")                      # also "spherical", "point_mass"; ghv.model(name)
    r = ghv.solve_trim(model, ghv.trim_spec(model, "level", mach=5.0, altitude_ft=65000.0))
    lin = ghv.linearize(r)
    ghv.save_mat(lin, "ghv_m5.mat")
    sol = ghv.run(ghv.load_problem("ascent.toml")).solution

The layers below it (``core`` -> ``physics`` -> ``vehicles`` -> ``analysis`` -> ``control`` ->
``optimal_control`` -> ``scale`` -> ``interface``) import only downwards; see ``docs/library.md``.
Every name a user needs is here (simulation, control, scale-out, aerodynamic fitting, the units):
docs, notebooks and the README import nothing from a deeper module (tested).
"""
import importlib

from ._version import __version__
from .errors import DataFileError, GHVInputError

#: public name -> (module, attribute)
_API = {
    # models and vehicles
    "Model": ("core.model", "Model"),
    "Signal": ("core.signals", "Signal"),
    "Vehicle": ("core.vehicle", "Vehicle"),
    "compiled": ("core.model", "compiled"),
    "compile_level": ("optimal_control.derivatives", "compile_level"),
    "ProgressEvent": ("core.progress", "ProgressEvent"),
    "model": ("vehicles", "build"),
    "vehicle": ("vehicles", "build"),            # the former name of model()
    "RigidBodyTemplates": ("vehicles.templates", "RigidBodyTemplates"),
    "AeroOptions": ("vehicles.ghv.aero", "AeroOptions"),
    "PropulsionOptions": ("vehicles.ghv.propulsion", "PropulsionOptions"),
    "US76": ("physics.atmosphere", "US76"),
    "ExponentialAtmosphere": ("physics.atmosphere", "ExponentialAtmosphere"),
    "FlatEarth": ("physics.earth", "FlatEarth"),
    "SphericalEarth": ("physics.earth", "SphericalEarth"),
    # analysis
    "simulate": ("analysis.simulate", "simulate"),
    "trim_spec": ("analysis.trim", "make_spec"),
    "trim": ("analysis.trim", "make_spec"),       # the former name of trim_spec()
    "TrimSpec": ("analysis.trim", "TrimSpec"),
    "TrimProblem": ("analysis.trim", "TrimProblem"),
    "TrimError": ("analysis.trim", "TrimError"),
    "solve_trim": ("analysis.trim", "solve_trim"),
    "linearize": ("analysis.linearize", "linearize"),
    "linearize_fd": ("analysis.linearize", "linearize_fd"),
    "LinearModel": ("analysis.linearize", "LinearModel"),
    "modes": ("analysis.modes", "modes"),
    "sweep": ("analysis.sweep", "sweep"),
    "excess_thrust": ("analysis.performance", "excess_thrust"),
    "excess_power_map": ("analysis.performance", "excess_power_map"),
    "SweepResult": ("analysis.sweep", "SweepResult"),
    "earth_effects": ("analysis.earth_effects", "earth_effects"),
    "trajectory_budget": ("analysis.budget", "trajectory_budget"),
    # orbits
    "orbit": ("physics.orbit", None),
    # on the runway
    "takeoff": ("analysis.ground_roll", "takeoff"),
    "landing_roll": ("analysis.ground_roll", "landing_roll"),
    "Takeoff": ("analysis.ground_roll", "Takeoff"),
    "Landing": ("analysis.ground_roll", "Landing"),
    # simulation and its inputs
    "Simulator": ("analysis.simulate", "Simulator"),
    "Simulation": ("analysis.simulate", "Simulation"),
    "Step": ("analysis.inputs", "Step"),
    "Doublet": ("analysis.inputs", "Doublet"),
    "Multistep3211": ("analysis.inputs", "Multistep3211"),
    # control
    "PitchPID": ("control.pid", "PitchPID"),
    "PitchNDI": ("control.ndi", "PitchNDI"),
    "LQR": ("control.lqr", "LQR"),
    "design_lqr": ("control.lqr", "design_lqr"),
    "GainSchedule": ("control.schedule", "GainSchedule"),
    "lqr_schedule": ("control.schedule", "lqr_schedule"),
    "LateralSAS": ("control.lateral", "LateralSAS"),
    "PlanTracker": ("control.tracking", "PlanTracker"),
    "design_tracking": ("control.tracking", "design_tracking"),
    "Controller": ("control", "Controller"),
    "ControllerParameter": ("control", "Parameter"),
    "CONTROLLERS": ("control", "CONTROLLERS"),
    # optimal control
    "Problem": ("optimal_control.problem", "Problem"),
    "Phase": ("optimal_control.problem", "Phase"),
    "Objective": ("optimal_control.problem", "Objective"),
    "CollocationNLP": ("optimal_control.nlp", "CollocationNLP"),
    "Transcription": ("optimal_control.transcription", "Transcription"),
    "TRANSCRIPTIONS": ("optimal_control.transcription", "TRANSCRIPTIONS"),
    "OCPError": ("optimal_control.nlp", "OCPError"),
    "run": ("optimal_control.driver", "run"),
    "refine_mesh": ("optimal_control.mesh", "refine"),
    "fly_solution": ("optimal_control.flight", "fly_solution"),
    "PlanFlight": ("optimal_control.flight", "PlanFlight"),
    "flight_model_for": ("vehicles", "flight_model_for"),
    # scale-out
    "distributed_sweep": ("scale.sweep", "distributed_sweep"),
    "run_montecarlo": ("scale.montecarlo", "run_montecarlo"),
    "fly_dispersed": ("scale.flown", "fly_dispersed"),
    # aerodynamic tables and fits
    "AeroTables": ("vehicles.ghv.aero_database", "AeroTables"),
    "Points": ("vehicles.ghv.aero_database", "Points"),
    "read_aero_csv": ("vehicles.ghv.aero_database", "read_csv"),
    "read_breakpoint_json": ("vehicles.ghv.aero_database", "read_breakpoint_json"),
    "merge": ("vehicles.ghv.aero_database", "merge"),
    "coverage": ("vehicles.ghv.aero_database", "coverage"),
    "tables_from_polynomials": ("vehicles.ghv.aero_database", "tables_from_polynomials"),
    "fit_tables": ("vehicles.ghv.aero_fitting", "fit_tables"),
    "fit_files": ("vehicles.ghv.aero_fitting", "fit_files"),
    "AeroFit": ("vehicles.ghv.aero_fitting", "AeroFit"),
    # constants and units
    "units": ("units", None),
    "DEG": ("units", "DEG"),
    "RAD2DEG": ("units", "RAD2DEG"),
    "HYDROGEN_LHV_BTU_PER_LBM": ("vehicles.ghv.propulsion", "HYDROGEN_LHV_BTU_PER_LBM"),
    # interface
    "load_problem": ("interface.problem_file", "load_problem"),
    "load_scenario": ("interface.scenario_file", "load"),
    "load_montecarlo": ("interface.montecarlo_file", "load"),
    "save_mat": ("interface.export", "save_mat"),
    "save_grid_mat": ("interface.export", "save_grid_mat"),
    "write_json": ("interface.export", "write_json"),
    "write_solution": ("interface.export", "write_solution"),
    "write_sweep": ("interface.export", "write_sweep"),
    "trim_report": ("interface.report", "trim_report"),
    "trim_dict": ("interface.export", "trim_dict"),
    "modes_table": ("interface.report", "modes_table"),
    "plots": ("interface.plots", None),
}

__all__ = ["__version__", "GHVInputError", "DataFileError", "ghv_model", "wang_stengel_model", *_API]


def __getattr__(name):
    if name not in _API:
        raise AttributeError(f"module 'ghv_casadi' has no attribute {name!r}")
    module, attr = _API[name]
    mod = importlib.import_module(f"{__name__}.{module}")
    value = mod if attr is None else getattr(mod, attr)
    globals()[name] = value            # later look-ups skip this function
    return value


def __dir__():
    return sorted(__all__)


def ghv_model(eom="flat", **options):
    """The GHV as a :class:`~ghv_casadi.core.model.Model`; see :func:`ghv_casadi.vehicles.ghv.build`."""
    from .vehicles.ghv import build
    return build(eom, **options)


def wang_stengel_model():
    """The Wang-Stengel longitudinal model; see :mod:`ghv_casadi.vehicles.wang_stengel`."""
    from .vehicles.wang_stengel import build
    return build()
