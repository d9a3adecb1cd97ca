"""Ctrl-C (SIGINT) and SIGTERM during long work: stop promptly, say so, never report "infeasible".

IPOPT runs inside CasADi: a ``KeyboardInterrupt`` raised there is caught by CasADi and turned into
the solver status ``NonIpopt_Exception_Thrown``, and a sweep's next point would then run on.
:func:`watch` records the signal in a flag (and still raises in Python code), so that after a
solver returns, :func:`check` re-raises it as :class:`Interrupted` (SIGINT) or ``SystemExit(143)``
(SIGTERM).  A Python callback run by the solver (the progress line) asks IPOPT to stop when
:func:`pending` is true, rather than letting the exception escape into CasADi, which would print
its traceback.  It only installs handlers in the main thread and restores the previous ones.

The exception the handler raises can also be lost without a trace: raised inside a Python call made
from CasADi's SWIG wrapper (an operator on a numpy scalar and a symbol asks the symbol's shape), it
is cleared while SWIG tries the next overload.  The flag survives, so the long steps of the package
(building a graph of tables, each chunk of a simulation, a compile) call :func:`check`, and the
command line calls it once more when a command returns: a signal is never lost, only delayed to the
next of these points.
"""
import signal
import threading
from contextlib import contextmanager

_state = {"signal": None, "depth": 0, "solver": 0}


class Interrupted(KeyboardInterrupt):
    """The user interrupted the work (Ctrl-C); ``detail`` says where (e.g. the IPOPT iteration
    reached), ``partial`` holds what was reached (e.g. the last iterate), if anything."""

    def __init__(self, detail="", partial=None):
        self.detail, self.partial = detail, partial
        super().__init__(detail)


def _handler(signum, frame):
    _state["signal"] = signum
    if _state["solver"]:          # inside a solver: record only; its callback stops it (see in_solver)
        return
    if signum == signal.SIGTERM:
        raise SystemExit(143)
    raise Interrupted()


@contextmanager
def in_solver():
    """While a solver runs: a signal is recorded, not raised.  Raised there, CasADi catches it in its
    own signal check and prints ``WARNING("KeyboardInterruptException")``; recorded, the solver's
    :class:`~ghv_casadi.core.stop.StopCallback` (every IPOPT iteration) asks IPOPT to stop, and
    :func:`check` re-raises it once the solver returns."""
    _state["solver"] += 1
    try:
        yield
    finally:
        _state["solver"] -= 1


@contextmanager
def watch():
    """Record SIGINT and SIGTERM while the block runs (nested uses share one handler)."""
    main = threading.current_thread() is threading.main_thread()
    previous = {}
    if main and _state["depth"] == 0:
        _state["signal"] = None
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, _handler)
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        for sig, h in previous.items():
            signal.signal(sig, h)


def pending():
    """True once SIGINT or SIGTERM arrived in a :func:`watch` block and :func:`check` has not yet
    re-raised it: a solver callback returns "stop" instead of letting the exception cross C++."""
    return _state["signal"] is not None


def check(detail="", partial=None):
    """Re-raise a signal that arrived while a solver ran (and was swallowed by it)."""
    sig = _state["signal"]
    if sig is None:
        return
    _state["signal"] = None
    if sig == signal.SIGTERM:
        raise SystemExit(143)
    raise Interrupted(detail, partial)
