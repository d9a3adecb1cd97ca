"""The ``ghv`` command line.  No physics here: it parses, calls the library, and prints.

Exit codes: 0 success; 2 bad input (one line naming the parameter and its valid range).
"""
import argparse
import json
import math
import sys

from . import __version__
from .errors import GHVInputError
from .units import DEG, parse_length_ft


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise GHVInputError(message)


def _finite(name):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"--{name}: {text!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"--{name}: must be finite, got {text!r}")
        return v
    return conv


def _in_range(name, value, lo, hi, unit=""):
    if not lo <= value <= hi:
        raise GHVInputError(f"--{name} = {value:g}{unit} is outside the valid range [{lo:g}, {hi:g}]{unit}")


def _aero_options(args):
    from .aero.keshmiri import AeroOptions
    return AeroOptions(control_residuals=args.residuals)


def cmd_aero(args):
    from .aero.keshmiri import KeshmiriAero
    from .aero.tables import TabulatedAero
    KeshmiriAero.check_validity(args.mach, args.alpha, args.right_elevon, args.left_elevon, args.rudder)
    _in_range("beta", args.beta, -10.0, 10.0, " deg")
    cls = TabulatedAero if args.tables else KeshmiriAero
    aero = cls(_aero_options(args))
    coef = aero(args.mach, args.alpha * DEG, args.beta * DEG, args.right_elevon * DEG, args.left_elevon * DEG,
                args.rudder * DEG)
    inputs = {"mach": args.mach, "alpha_deg": args.alpha, "beta_deg": args.beta,
              "right_elevon_deg": args.right_elevon, "left_elevon_deg": args.left_elevon, "rudder_deg": args.rudder}
    if args.json:
        print(json.dumps({**coef, "reference": "moment reference centre (124.01 ft from the nose)",
                          "inputs": inputs, "options": aero.describe()}, indent=2))
        return
    print(f"GHV aerodynamic coefficients about the moment reference centre ({aero.name})")
    print("  " + ", ".join(f"{k} = {v:g}" for k, v in inputs.items()))
    for k in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
        print(f"  {k:<3} {coef[k]: .6f}")
    opts = aero.describe()
    print(f"  options: control_residuals={opts['control_residuals']}, blend {opts['blend_sub_super']} / "
          f"{opts['blend_super_hyper']} (Mach), out_of_range={opts['out_of_range']}")


MODEL_ROWS = [
    ("Flight condition", [("mach", "Mach", "-"), ("airspeed", "velocity", "ft/s"),
                          ("dynamic_pressure", "dynamic pressure", "lbf/ft^2"), ("density", "density", "slug/ft^3")]),
    ("Aerodynamics (coefficients about the MRC)", [("CL", "CL", "-"), ("CD", "CD", "-"), ("CY", "CY", "-"),
                                                   ("Cl", "Cl", "-"), ("Cm", "Cm", "-"), ("Cn", "Cn", "-"),
                                                   ("lift_over_drag", "L/D", "-")]),
    ("Forces", [("lift", "lift", "lbf"), ("drag", "drag", "lbf"), ("side_force", "side force", "lbf"),
                ("thrust_out", "thrust", "lbf"), ("load_factor", "load factor", "-")]),
    ("Moments about the c.g.", [("roll_moment", "rolling", "ft lbf"), ("pitch_moment", "pitching", "ft lbf"),
                                ("yaw_moment", "yawing", "ft lbf")]),
    ("Propulsion", [("fuel_flow", "fuel flow", "lbf/s"), ("isp", "specific impulse", "s")]),
    ("Mass properties", [("mass", "mass", "slug"), ("xcg", "c.g. aft of MRC", "ft"), ("Ixx", "Ixx", "slug ft^2"),
                         ("Iyy", "Iyy", "slug ft^2"), ("Izz", "Izz", "slug ft^2")]),
    ("Heating", [("heating_rate", "stagnation heating", "BTU/(ft^2 s)")]),
]


def cmd_model(args):
    import numpy as np

    from .atmosphere import ALT_MAX_FT, US76
    from .frames import body_velocity, quaternion_from_euler
    from .vehicles.ghv import build
    alt = parse_length_ft(args.alt, "--alt")
    _in_range("mach", args.mach, 0.3, 24.2)
    _in_range("alt", alt, 0.0, ALT_MAX_FT, " ft")
    _in_range("alpha", args.alpha, -1.0, 12.0, " deg")
    _in_range("beta", args.beta, -10.0, 10.0, " deg")
    for name in ("right_elevon", "left_elevon", "rudder"):
        _in_range(name.replace("_", "-"), getattr(args, name), -20.0, 20.0, " deg")
    _in_range("throttle", args.throttle, 0.0, 1.0)
    _in_range("weight", args.weight, 140000.0, 300000.0, " lbf")
    model = build("flat", aero_options=_aero_options(args))
    speed = args.mach * US76(smooth=True)(alt)["speed_of_sound"]
    v_b = np.asarray(body_velocity(speed, args.alpha * DEG, args.beta * DEG)).ravel()
    quat = np.asarray(quaternion_from_euler(0.0, args.alpha * DEG, 0.0)).ravel()
    x = model.state({"u": v_b[0], "v": v_b[1], "w": v_b[2], "q0": quat[0], "q1": quat[1], "q2": quat[2],
                     "q3": quat[3], "altitude": alt, "weight": args.weight})
    u = model.control({"throttle": args.throttle, "right_elevon": args.right_elevon * DEG,
                       "left_elevon": args.left_elevon * DEG, "rudder": args.rudder * DEG})
    y = model.evaluate(x, u)["y"]
    inputs = {"mach": args.mach, "altitude_ft": alt, "alpha_deg": args.alpha, "beta_deg": args.beta,
              "weight_lbf": args.weight, "throttle": args.throttle, "right_elevon_deg": args.right_elevon,
              "left_elevon_deg": args.left_elevon, "rudder_deg": args.rudder}
    if args.json:
        units = {s.name: s.unit for s in model.outputs}
        print(json.dumps({"inputs": inputs, "outputs": y, "units": units, "options": model.info}, indent=2))
        return
    print(f"GHV at Mach {args.mach:g}, {alt:,.0f} ft, alpha {args.alpha:g} deg, beta {args.beta:g} deg, "
          f"weight {args.weight:,.0f} lbf, throttle {args.throttle:g} (wings level, gamma = 0)")
    for title, rows in MODEL_ROWS:
        print(f"\n{title}")
        for key, label, unit in rows:
            print(f"  {label:<22} {y[key]:>16.6g}  {unit}")
    print(f"\naero: {model.info['aero_model']}, control_residuals={model.info['control_residuals']}; "
          f"atmosphere: US76 (smooth)")


def cmd_signals(args):
    if args.vehicle == "wang-stengel":
        from .vehicles.wang_stengel import build as build_ws
        model = build_ws()
    else:
        from .vehicles.ghv import build
        model = build(args.eom)
    for table in (model.states, model.controls, model.params, model.outputs):
        print(f"{table.kind}s ({len(table)}):")
        print(table.describe() if len(table) else "  (none)")
        print()


def make_parser():
    p = _Parser(prog="ghv", description="Flight dynamics of the NASA winged-cone Generic Hypersonic Vehicle "
                                        "(CasADi). Angles in degrees at the command line.")
    p.add_argument("--version", action="version", version=f"ghv_casadi {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    a = sub.add_parser("aero", help="the six aerodynamic coefficients about the moment reference centre")
    a.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number (0.3-24.2)")
    a.add_argument("--alpha", type=_finite("alpha"), required=True, help="angle of attack [deg] (-1 to 12)")
    a.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    a.add_argument("--right-elevon", type=_finite("right-elevon"), default=0.0, help="[deg], TE up positive")
    a.add_argument("--left-elevon", type=_finite("left-elevon"), default=0.0, help="[deg], TE up positive")
    a.add_argument("--rudder", type=_finite("rudder"), default=0.0, help="[deg], TE left positive")
    a.add_argument("--tables", action="store_true", help="use the tabulated form at the NASA breakpoints")
    a.add_argument("--residuals", choices=("remove", "keep"), default="remove",
                   help="zero-deflection residuals of the control fits (default remove)")
    a.add_argument("--json", action="store_true", help="machine-readable output")
    a.set_defaults(func=cmd_aero)

    m = sub.add_parser("model", help="forces, moments, thrust, fuel flow and mass properties at a flight condition")
    m.add_argument("--mach", type=_finite("mach"), required=True, help="Mach number (0.3-24.2)")
    m.add_argument("--alt", required=True, help="altitude, e.g. 65000, 65000ft, 20km (feet by default)")
    m.add_argument("--alpha", type=_finite("alpha"), default=2.0, help="angle of attack [deg] (default 2)")
    m.add_argument("--beta", type=_finite("beta"), default=0.0, help="sideslip [deg] (default 0)")
    m.add_argument("--weight", type=_finite("weight"), default=250000.0, help="weight [lbf] (default 250,000)")
    m.add_argument("--throttle", type=_finite("throttle"), default=0.5, help="throttle PLA 0-1 (default 0.5)")
    m.add_argument("--right-elevon", type=_finite("right-elevon"), default=0.0, help="[deg]")
    m.add_argument("--left-elevon", type=_finite("left-elevon"), default=0.0, help="[deg]")
    m.add_argument("--rudder", type=_finite("rudder"), default=0.0, help="[deg]")
    m.add_argument("--residuals", choices=("remove", "keep"), default="remove")
    m.add_argument("--json", action="store_true", help="machine-readable output")
    m.set_defaults(func=cmd_model)

    s = sub.add_parser("signals", help="list a model's states, controls, parameters and outputs with units")
    s.add_argument("--vehicle", choices=("ghv", "wang-stengel"), default="ghv")
    s.add_argument("--eom", choices=("flat", "spherical", "point_mass"), default="flat")
    s.set_defaults(func=cmd_signals)
    return p


def main(argv=None):
    try:
        args = make_parser().parse_args(argv)
        args.func(args)
    except GHVInputError as exc:
        print(f"ghv: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
