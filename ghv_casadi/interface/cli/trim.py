"""``ghv trim`` and ``ghv linearize``: a trim, and the exact linear model at it."""
import json

from .common import (
    _names,
)
from .conditions import _condition_args, _no_trim, _trim
from .outputs import _output_path, _written


def cmd_trim(args):
    from ...analysis.trim import TrimError
    from ..export import trim_dict, write_trim
    from ..report import trim_report
    out = _output_path(args.output, (".json",))
    try:
        res = _trim(args)
    except TrimError as exc:
        return _no_trim(args, exc)
    if out is not None:
        _written(write_trim(res, out))
    print(json.dumps(trim_dict(res), indent=2, default=str) if args.json else trim_report(res))
    return 0


def cmd_linearize(args):
    from ...analysis.linearize import linearize
    from ...analysis.modes import modes
    from ...analysis.trim import TrimError
    from ..export import linear_model_dict, trim_dict, write_linear_model
    from ..report import linear_model_report, trim_report
    out = _output_path(args.output, (".mat", ".json"))
    try:
        res = _trim(args)
    except TrimError as exc:
        return _no_trim(args, exc)
    lin = linearize(res, _names(args.states), _names(args.inputs), _names(args.outputs))
    if out is not None:
        _written(write_linear_model(lin, out))
    if args.json:
        print(json.dumps({"trim": trim_dict(res), "linear_model": linear_model_dict(lin)}, indent=2, default=str))
        return 0
    print(trim_report(res))
    print()
    print(linear_model_report(lin, modes(lin)))
    if out is not None:
        print(f"\nwrote {out}")
    return 0


def register(sub, model=None):
    """Add ``trim``, ``linearize`` to the subcommands ``sub``."""
    t = sub.add_parser("trim", help="trim the vehicle at a flight condition (one NLP, IPOPT)")
    _condition_args(t)
    t.add_argument("-o", "--output", help="also write the trim as JSON to this file")
    t.set_defaults(func=cmd_trim)


    lz = sub.add_parser("linearize", help="trim, then the exact linear model (A, B, C, D) and its modes")
    _condition_args(lz)
    lz.add_argument("-o", "--output", help="write the linear model: .mat (MATLAB/Octave) or .json")
    lz.add_argument("--states", help="comma-separated state names (default: the vehicle's set)")
    lz.add_argument("--inputs", help="comma-separated input names")
    lz.add_argument("--outputs", help="comma-separated output names")
    lz.set_defaults(func=cmd_linearize)
