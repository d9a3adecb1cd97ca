"""One progress line on stderr for every long job (trims, samples, IPOPT iterations).

On a terminal the line is rewritten in place (``\\r``); elsewhere (a log, a pipe, CI) each update is
its own line, at most one every :data:`LOG_EVERY_S` seconds and always the last.  A line left open
on a terminal is ended (:func:`end_line`) before any other message, so an error never runs into it
(``... ETA 5 sghv: error:``): the command line calls :func:`end_line` before it prints.
"""
import sys
import time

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
