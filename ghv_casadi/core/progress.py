"""Progress of every long job (IPOPT iterations, trims, samples, the stages of a run) as events,
and the one progress line that renders them on stderr.

The library reports progress by calling ``progress(ProgressEvent)``; it never prints.  Every
long-running function takes ``progress``: None or False (nothing), True (the default renderer on
stderr, what the command line uses), a stream (the default renderer on that stream) or a callable
(events to it: a GUI, a log, a test).  :func:`reporter` turns any of these into the callable.
Events of kind ``'stage'`` are messages of their own line (``stage 2: the full problem``); the
others (``'iteration'``, ``'items'``, ``'time'``) update one line in place.

On a terminal the line is rewritten in place (``\\r``); elsewhere (a log, a pipe, CI) each update is
its own line, at most one every :data:`LOG_EVERY_S` seconds and always the last.  A line left open
on a terminal is ended (:func:`end_line`) before any other message, so an error never runs into it
(``... ETA 5 sghv: error:``): the command line calls :func:`end_line` before it prints.
"""
import sys
import time
from dataclasses import dataclass, field

#: the shortest interval between two updates written as separate lines (not a terminal) [s]
LOG_EVERY_S = 2.0

_OPEN = []          # the lines open on a terminal (at most one in practice)


def end_line():
    """End a progress line left open on a terminal (a newline), so the next message starts a line."""
    while _OPEN:
        line = _OPEN.pop()
        line._open = False
        try:
            print(file=line.stream, flush=True)
        except (OSError, ValueError):
            pass


class ProgressLine:
    """``show(text)`` as the current progress; ``close()`` ends it."""

    def __init__(self, stream=None, every_s=LOG_EVERY_S):
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every_s, self._last, self._open = every_s, -float("inf"), False

    def show(self, text, final=False):
        now = time.perf_counter()
        if self.tty:
            end_line() if not self._open else None
            print(f"\r{text}\x1b[K", end="", file=self.stream, flush=True)
            if not self._open:
                self._open = True
                _OPEN.append(self)
            if final:
                self.close()
        elif final or now - self._last >= self.every_s:
            print(text, file=self.stream, flush=True)
            self._last = now

    def close(self):
        if self._open:
            self._open = False
            if self in _OPEN:
                _OPEN.remove(self)
            print(file=self.stream, flush=True)


@dataclass(frozen=True)
class ProgressEvent:
    """One report of progress: ``kind`` (``'stage'``, ``'iteration'``, ``'items'``, ``'time'``), the
    one-line ``message``, how far (``done`` of ``total``, in the job's own unit) and anything else
    (``data``: e.g. the objective and the largest violation of an IPOPT iteration)."""

    kind: str
    message: str
    done: float = None
    total: float = None
    final: bool = False
    data: dict = field(default_factory=dict)


class LineRenderer:
    """The default renderer: stages on their own line, the rest on one :class:`ProgressLine`."""

    def __init__(self, stream=None, every_s=LOG_EVERY_S):
        self.stream = stream or sys.stderr
        self.line = ProgressLine(self.stream, every_s)

    def __call__(self, event):
        if event.kind == "stage":
            end_line()
            print(event.message, file=self.stream, flush=True)
        else:
            self.line.show(event.message, final=event.final)

    def close(self):
        self.line.close()


def _silent(event):
    return None


def reporter(progress, every_s=LOG_EVERY_S):
    """The callable behind a ``progress`` argument (see the module docstring)."""
    if progress is None or progress is False:
        return _silent
    if progress is True:
        return LineRenderer(sys.stderr, every_s)
    if hasattr(progress, "write"):
        return LineRenderer(progress, every_s)
    if callable(progress):
        return progress
    raise TypeError(f"progress: None, True, a stream or a callable, got {type(progress).__name__}")


def close(report):
    """End the line of a renderer (a callable that is not one has nothing to end)."""
    if hasattr(report, "close"):
        report.close()

