"""Built-in vehicles, and how a vehicle is found by name.

* ``ghv``: the winged-cone Generic Hypersonic Vehicle (:mod:`.ghv`), options ``eom`` ('flat',
  'spherical' or 'point_mass'), ``aero`` ('polynomial', 'tables' or 'file:PATH', a coefficient
  file), ``residuals`` ('remove' or 'keep'), ``propulsion`` (a dict of
  :class:`~ghv_casadi.vehicles.ghv.propulsion.PropulsionOptions` fields, ``model`` naming the engine:
  'keshmiri' or 'tm102610'), ``elevons`` (the subsonic and supersonic elevon sets:
  'tm102610', the default, or 'k05' as published), ``calibration`` (the hypersonic drag: 'none', the
  fits, or 'wind_tunnel', scaled to the wind tunnel's (L/D)max of 2.7);
* ``ghv_point_mass``: the same with ``eom='point_mass'`` (the trajectory problems' model);
* ``ghv_ground_roll``: the GHV rolling on a sea-level runway (:mod:`.ghv.runway`: take-off and
  landing rolls), options ``propulsion`` and ``low_speed`` ('prandtl_glauert' or 'hold': the
  aerodynamics below Mach 0.3);
* ``wang-stengel``: the Wang-Stengel longitudinal winged-cone model (:mod:`.wang_stengel`);
* ``shuttle``: Betts' shuttle reentry benchmark (:mod:`.shuttle`).

Any other vehicle is named ``module:function`` (an importable module) or ``path/to/file.py:function``;
``function(**options)`` returns a :class:`~ghv_casadi.core.model.Model`.  A builder refuses options
it does not take with a :class:`~ghv_casadi.errors.GHVInputError`.
"""
import importlib
import importlib.util
import inspect
import sys
from pathlib import Path

from ..errors import GHVInputError, VehicleOptionError

DEFAULT_VEHICLE = "ghv"
#: the built-in model of a vehicle on the runway (``ghv takeoff``)
DEFAULT_GROUND_VEHICLE = "ghv_ground_roll"


def _ghv(eom="flat", aero="polynomial", residuals="remove", propulsion=None, elevons="tm102610", calibration="none"):
    from dataclasses import fields

    from .ghv.aero import AeroOptions
    from .ghv.model import build
    from .ghv.propulsion import PropulsionOptions, build_engine
    known = [f.name for f in fields(PropulsionOptions)]
    for key in propulsion or {}:
        if key not in known:
            raise VehicleOptionError("propulsion", f"takes no such option: {key!r} (its options: {', '.join(known)})")
    try:
        engine = PropulsionOptions(**(propulsion or {}))
        if propulsion:
            build_engine(engine)      # the engine checks its options against its data here
    except GHVInputError as exc:
        raise VehicleOptionError("propulsion", str(exc)) from None
    try:
        aero_options = AeroOptions(control_residuals=residuals, supersonic_elevons=elevons, subsonic_elevons=elevons,
                                   hypersonic_drag_calibration=calibration)
    except GHVInputError as exc:
        field = str(exc).split(":")[0]
        option = "elevons" if "elevons" in field else "calibration" if "calibration" in field else "residuals"
        raise VehicleOptionError(option, str(exc)) from None
    return build(eom, aero=aero, aero_options=aero_options, propulsion_options=engine)


def _ghv_point_mass(aero="polynomial", residuals="remove", propulsion=None, elevons="tm102610", calibration="none"):
    return _ghv("point_mass", aero, residuals, propulsion, elevons, calibration)


def _ghv_ground_roll(propulsion=None, low_speed="prandtl_glauert"):
    from .ghv.aero import AeroOptions
    from .ghv.propulsion import PropulsionOptions
    from .ghv.runway import build
    try:
        aero_options = AeroOptions(low_speed=low_speed)
    except GHVInputError as exc:
        raise VehicleOptionError("low_speed", str(exc)) from None
    try:
        engine = PropulsionOptions(**(propulsion or {}))
    except (GHVInputError, TypeError) as exc:
        raise VehicleOptionError("propulsion", str(exc)) from None
    return build(engine, aero_options)


def _wang_stengel():
    from .wang_stengel import build
    return build()


def _shuttle():
    from .shuttle import build
    return build()


BUILTIN = {"ghv": _ghv, "ghv_point_mass": _ghv_point_mass, "ghv_ground_roll": _ghv_ground_roll,
           "wang-stengel": _wang_stengel, "shuttle": _shuttle}


def builder(name):
    """The function that builds vehicle ``name`` (a built-in name, ``module:function`` or ``file.py:function``)."""
    if name in BUILTIN:
        return BUILTIN[name]
    if ":" not in name:
        raise GHVInputError(f"vehicle: unknown vehicle {name!r}; built-in: {', '.join(BUILTIN)}; or give "
                            "module:function or path/to/file.py:function")
    where, _, func = name.rpartition(":")
    if where.endswith(".py"):
        path = Path(where)
        if not path.is_file():
            raise GHVInputError(f"vehicle: no file {where!r}")
        mod_name = f"_ghv_vehicle_{path.stem}"
        spec = importlib.util.spec_from_file_location(mod_name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[mod_name] = module
        try:
            spec.loader.exec_module(module)
        except Exception as exc:        # a user's file: say which and why, in one line
            first = (str(exc).splitlines() or [""])[0][:200]
            raise GHVInputError(f"vehicle: {where} failed to load: {type(exc).__name__}: {first}") from None
    else:
        try:
            module = importlib.import_module(where)
        except ImportError as exc:
            raise GHVInputError(f"vehicle: cannot import module {where!r} ({exc})") from None
    fn = getattr(module, func, None)
    if not callable(fn):
        raise GHVInputError(f"vehicle: {where} has no function {func!r}")
    return fn


_BUILT = {}


def build_cached(name=DEFAULT_VEHICLE, options=None):
    """:func:`build` once per process for each (vehicle, options): a worker keeps its model between
    tasks, a file reader and the run it starts share one.  ``options``: a dict (or its JSON)."""
    import json
    opts = json.loads(options) if isinstance(options, str) else dict(options or {})
    key = (name, json.dumps(opts, sort_keys=True, default=str))
    if key not in _BUILT:
        _BUILT[key] = build(name, **opts)
    return _BUILT[key]


#: the rigid-body model a point-mass model's plans are flown with (``ghv fly``, ``fly_solution``): the
#: vehicle and its options from the plan model's ``info`` (the same engine)
FLIGHT_MODELS = {"ghv_point_mass": ("ghv", lambda info: {"eom": "spherical",
                                                         "propulsion": {"model": info.get("propulsion_model",
                                                                                          "keshmiri")}})}


def flight_model_for(plan_model):
    """The rotating-Earth 6-DOF that flies the plans of ``plan_model`` (:data:`FLIGHT_MODELS`); a clear
    error for a model without one."""
    entry = FLIGHT_MODELS.get(plan_model.name)
    if entry is None:
        raise GHVInputError(f"{plan_model.name}: no 6-DOF model to fly its plans (models that have one: "
                            f"{', '.join(FLIGHT_MODELS)})")
    name, options = entry
    return build_cached(name, options(plan_model.info))


def build(name=DEFAULT_VEHICLE, **options):
    """The model of vehicle ``name`` built with ``options`` (those it does not take are refused)."""
    fn = builder(name)
    params = inspect.signature(fn).parameters
    takes_any = any(p.kind is p.VAR_KEYWORD for p in params.values())
    for key in options:
        if key not in params and not takes_any:
            valid = ", ".join(params) or "none"
            raise VehicleOptionError(key, f"vehicle {name!r} takes no such option (its options: {valid})")
    if name in BUILTIN:
        return fn(**options)
    try:                                # a user's function: its failure is named in one line
        model = fn(**options)
    except GHVInputError:
        raise
    except RecursionError:
        raise GHVInputError(f"vehicle: {name} raised RecursionError (nested too deeply)") from None
    except Exception as exc:
        first = (str(exc).splitlines() or [""])[0][:200]
        raise GHVInputError(f"vehicle: {name} raised {type(exc).__name__}: {first}") from None
    from ..core.model import Model
    if not isinstance(model, Model):
        raise GHVInputError(f"vehicle: {name} returned {type(model).__name__}, not a ghv_casadi Model "
                            "(docs/library.md#adding-a-vehicle)")
    return model
