"""``ghv aero``, ``ghv model`` and ``ghv signals``: the vehicle's database, outputs and signal tables."""
import json

from ...core.signals import edge_unit
from ...units import DEG, RAD2DEG, parse_length_ft
from .common import (
    _check,
    _control_args,
    _controls_from_args,
    _finite,
    _model,
    _vehicle_args,
)


def cmd_aero(args, model):
    v = model.vehicle
    _check(v, "mach", "mach", args.mach)
    _check(v, "alpha_deg", "alpha", args.alpha, " deg")
    _check(v, "beta_deg", "beta", args.beta, " deg")
    surfaces = _controls_from_args(args, model.controls.with_role("surface"))
    coef = v.aero_coefficients(args.mach, args.alpha * DEG, args.beta * DEG, surfaces)
    title, options = v.aero_description()
    inputs = {"mach": args.mach, "alpha_deg": args.alpha, "beta_deg": args.beta,
              **{f"{k}_deg": val * RAD2DEG for k, val in surfaces.items()}}
    if args.json:
        print(json.dumps({**coef, "reference": title, "inputs": inputs, "options": options}, indent=2))
        return
    from ..report import aero_report
    print("\n".join(aero_report(title, inputs, coef, options)))


def cmd_model(args, model):
    v = model.vehicle
    alt = parse_length_ft(args.alt, "--alt")
    _check(v, "mach", "mach", args.mach)
    _check(v, "altitude_ft", "alt", alt, " ft")
    _check(v, "alpha_deg", "alpha", args.alpha, " deg")
    _check(v, "beta_deg", "beta", args.beta, " deg")
    if args.weight is not None:
        _check(v, "weight_lbf", "weight", args.weight, " lbf")
    x = model.state_at(args.mach, alt, args.alpha * DEG, args.beta * DEG, args.weight)
    controls = _controls_from_args(args, model.controls)
    y = model.evaluate(x, model.control(controls))["y"]
    weight = y.get("weight", model.states.as_dict(x).get("weight"))
    shown = {s.edge()[0]: controls[s.name] * s.edge()[1] for s in model.controls}
    inputs = {"mach": args.mach, "altitude_ft": alt, "alpha_deg": args.alpha, "beta_deg": args.beta,
              "weight_lbf": weight, **shown}
    edge = {s.name: edge_unit(s) for s in model.outputs}          # angles and rates in degrees
    shown_y = {k: val * edge[k][1] for k, val in y.items()}
    if args.json:
        units = {k: edge[k][0] for k in y}
        print(json.dumps({"inputs": inputs, "outputs": shown_y, "units": units, "options": model.info}, indent=2))
        return
    from ..report import model_report
    print("\n".join(model_report(model, inputs, shown, shown_y, {k: u for k, (u, _) in edge.items()})))


def cmd_signals(args):
    model = _model(args)
    for table in (model.states, model.controls, model.params, model.outputs):
        print(f"{table.kind}s ({len(table)}):")
        print(table.describe() if len(table) else "  (none)")
        print()


def register(sub, model=None):
    """Add ``aero``, ``model``, ``signals`` to the subcommands ``sub``."""
    a = sub.add_parser("aero", help="the aerodynamic coefficients of the vehicle's database at a condition")
    a.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number (within the vehicle's data)")
    a.add_argument("--alpha", type=_finite("alpha"), required=True, help="angle of attack [deg] (within the data)")
    a.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    a.add_argument("--tables", action="store_true",
                   help="use the database's tabulated form (the vehicle's aero='tables' option, where it has one)")
    _vehicle_args(a, earth=False)
    a.add_argument("--json", action="store_true", help="machine-readable output")
    if model is not None:
        _control_args(a, model.controls.with_role("surface"))
    a.set_defaults(func=cmd_aero)


    m = sub.add_parser("model", help="the model's outputs (forces, moments, thrust, fuel flow, mass properties...) "
                                     "at a flight condition")
    m.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number")
    m.add_argument("--alt", required=True, help="altitude, e.g. 65000, 65000ft, 20km (feet by default)")
    m.add_argument("--alpha", type=_finite("alpha"), default=2.0, help="angle of attack [deg] (default 2)")
    m.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    m.add_argument("--weight", type=_finite("weight"), default=None,
                   help="weight [lbf] (default: the vehicle's)")
    _vehicle_args(m)
    m.add_argument("--json", action="store_true", help="machine-readable output")
    if model is not None:
        _control_args(m, model.controls)
    m.set_defaults(func=cmd_model)


    from ...vehicles import BUILTIN
    s = sub.add_parser("signals", help="list a model's states, controls, parameters and outputs with units",
                       description=f"built-in vehicles: {', '.join(BUILTIN)}")
    _vehicle_args(s, earth=False)
    s.add_argument("--eom", choices=("flat", "spherical", "point_mass"), default=None,
                   help="equations of motion (the vehicle's 'eom' option, where it has one; default flat)")
    s.set_defaults(func=cmd_signals)
