"""The ``ghv`` command line.  No physics here: it parses, calls the library, and prints.

Every command works on any vehicle (``--vehicle NAME``, a built-in name or ``module:function`` or
``path/to/file.py:function``, see :mod:`ghv_casadi.vehicles`); what a vehicle is (its controls,
trim modes, validity ranges, corridor) is asked of its model.

Exit codes: 0 success; 2 bad input (one line naming the parameter and its valid range);
3 no trim exists at the condition, or the optimisation failed (the report is printed, no file is
written).

One module a command (:mod:`.aero_model`, :mod:`.trim`, :mod:`.sweep`, :mod:`.optimize`,
:mod:`.simulate`, :mod:`.earth_effects`, :mod:`.fit`, :mod:`.montecarlo`, :mod:`.takeoff`,
:mod:`.landing`, :mod:`.fly`), each with ``register(sub)``;
the shared helpers in :mod:`.common`, :mod:`.outputs` and :mod:`.conditions`.
"""
import contextlib
import sys
import warnings

from ... import __version__
from ...errors import GHVInputError
from . import aero_model, earth_effects, fit, fly, landing, montecarlo, optimize, simulate, sweep, takeoff, trim
from .common import MAX_SAMPLES, MAX_SWEEP_POINTS, _model, _Parser, _range, _vehicle_args  # noqa: F401 (re-exported)
from .optimize import COARSE_MESH_ERROR  # noqa: F401 (re-exported)
from .outputs import Outputs, _fail, _say  # noqa: F401 (re-exported)

#: the commands whose flags include the vehicle's controls (the vehicle is built before parsing)
VEHICLE_OPTION_COMMANDS = ("aero", "model")
DESCRIPTION = ("Flight dynamics and optimal control of a vehicle as CasADi graphs: trim, exact linear models, "
               "sweeps and trajectory optimisation (the built-in vehicles: 'ghv signals --help'). Angles in degrees "
               "at the command line.")


def make_parser(model=None):
    """The argument parser; ``model`` adds its controls as flags of ``aero`` and ``model``."""
    p = _Parser(prog="ghv", description=DESCRIPTION)
    p.add_argument("--version", action="version", version=f"ghv_casadi {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    for command in (aero_model, trim, sweep, optimize, simulate, earth_effects, fit, montecarlo, takeoff, landing,
                    fly):
        command.register(sub, model)
    return p


def _parse(argv):
    """Parse ``argv``; for ``aero`` and ``model`` the vehicle is built first, so that its controls
    become flags (and appear in ``--help``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in VEHICLE_OPTION_COMMANDS:
        pre = _Parser(add_help=False)
        _vehicle_args(pre, earth=argv[0] == "model")
        pre.add_argument("--tables", action="store_true")
        known, _ = pre.parse_known_args(argv[1:])
        model = _model(known)
        args = make_parser(model).parse_args(argv)
        return args, (model,)
    return make_parser().parse_args(argv), ()


@contextlib.contextmanager
def _one_line_deprecations():
    """A former spelling is reported once as ``ghv: warning: ...`` on stderr (no source line)."""
    from ...errors import GHVDeprecationWarning
    with warnings.catch_warnings():
        warnings.simplefilter("default", GHVDeprecationWarning)
        shown = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            if issubclass(category, GHVDeprecationWarning):
                print(f"ghv: warning: {message}", file=sys.stderr)
            else:
                shown(message, category, filename, lineno, file, line)
        warnings.showwarning = show
        yield


def run():
    """The ``ghv`` program: :func:`main` with the process's arguments, then exit with its code.  A
    signal that arrives once the work is over (its files written, the handlers of :func:`main` given
    back) changes nothing: without this, Python's default SIGINT handler raised KeyboardInterrupt in
    the interpreter's teardown and the process died by the signal (exit -2) after a completed run."""
    import signal
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: None)     # main() installs its own while it works
    sys.exit(main())


def main(argv=None):
    """Run the command line; returns the exit code (0, 2 bad input, 3 no solution, 130 interrupted).

    SIGTERM exits with 143; neither signal leaves a file behind."""
    from ...core.interrupt import Interrupted, check, pending, watch
    argv = list(sys.argv[1:] if argv is None else argv)
    json_mode = "--json" in argv
    try:
        with watch(), _one_line_deprecations(), Outputs():     # a failure removes the files written
            try:
                args, extra = _parse(argv)
                code = args.func(args, *extra) or 0
            except Exception:
                if pending():          # a signal swallowed by a library and turned into its own error
                    check()
                raise
            check()                    # a signal a library swallowed without a trace: still an interrupt
        return code
    except Interrupted as exc:
        return _fail(json_mode, 130, "interrupted", "interrupted" + (f" {exc.detail}" if exc.detail else ""), "")
    except KeyboardInterrupt:
        return _fail(json_mode, 130, "interrupted", "interrupted", "")
    except GHVInputError as exc:
        from ...analysis.trim import TrimError
        if isinstance(exc, TrimError):     # a trim failing where a command did not expect it
            return _fail(json_mode, 3, "failed", "; ".join(exc.result.reasons), "no trim: ")
        return _fail(json_mode, 2, "error", str(exc))
    except BrokenPipeError:
        return 0
    except OSError as exc:                 # a file that could not be written after all
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        return _fail(json_mode, 2, "error", f"cannot write{where}: {exc.strerror or exc}")


if __name__ == "__main__":
    sys.exit(main())
