"""What a command writes and says: output paths checked before any work, the files of a run (removed again
when a later step fails: no partial output), messages on a line of their own, the one-line error and its
exit code, the audit's exit code."""
import contextvars
import json
import os
import sys
from pathlib import Path

from ...errors import GHVInputError


def _output_path(value, suffixes, flag="-o/--output"):
    """Check an output path before any work: a known suffix, an existing folder, not a folder itself."""
    if value is None:
        return None
    path = Path(value)
    if path.suffix.lower() not in suffixes:
        raise GHVInputError(f"{flag}: {value!r} must end in {' or '.join(suffixes)}")
    if path.is_dir():
        raise GHVInputError(f"{flag}: {value!r} is a folder")
    parent = path.parent
    for above in [parent, *parent.parents]:
        if above.exists() and not above.is_dir():
            raise GHVInputError(f"{flag}: {str(above)!r} is a file, not a folder")
    if not parent.is_dir():
        raise GHVInputError(f"{flag}: folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise GHVInputError(f"{flag}: folder {str(parent)!r} is not writable")
    if path.exists() and not path.is_file():
        raise GHVInputError(f"{flag}: {value!r} exists and is not a regular file")
    return path


class Outputs:
    """The files one command writes, as a transaction: each is recorded as it is written
    (:meth:`add`); when the command fails later, :meth:`undo` removes them all (no partial output);
    :meth:`keep` ends the transaction with the files in place.  Used as a context manager around a
    command (:func:`~ghv_casadi.interface.cli.main`): an exception that leaves it undoes the files,
    a normal exit keeps them."""

    def __init__(self):
        self.paths = []

    def add(self, path):
        self.paths.append(Path(path))
        return path

    def undo(self):
        for path in self.paths:
            try:
                path.unlink()
            except OSError:
                pass
        self.paths.clear()

    def keep(self):
        self.paths.clear()

    def __enter__(self):
        self._token = _CURRENT.set(self)
        return self

    def __exit__(self, kind, exc, tb):
        _CURRENT.reset(self._token)
        if kind is None or issubclass(kind, BrokenPipeError):    # a reader that stopped: the files are whole
            self.keep()
        else:
            self.undo()
        return False


#: the transaction of the command running now (one a thread or task: the tests call main() in-process)
_CURRENT = contextvars.ContextVar("ghv_outputs", default=None)


def _written(path):
    """Record ``path`` in the running command's :class:`Outputs` (none outside a command)."""
    outputs = _CURRENT.get()
    return outputs.add(path) if outputs is not None else path


def _keep_written():
    """The files written so far stay, whatever happens next (a last iterate kept on purpose)."""
    outputs = _CURRENT.get()
    if outputs is not None:
        outputs.keep()


def _print_files(out, plot):
    """The footer of a command's report: the files it wrote."""
    for label, f in (("written", out), ("plot", plot)):
        if f:
            print(f"  {label}: {f}")


def _say(message):
    """A message on stderr, on a line of its own (a progress line left open is ended first)."""
    from ...core.progress import end_line
    end_line()
    print(message, file=sys.stderr)


def _fail(json_mode, code, status, message, prefix="error: "):
    """The one-line error on stderr (and, with --json, one JSON object on stdout); the exit code.
    (The command's files are already removed: its :class:`Outputs` undid them as the error left it.)"""
    if json_mode:
        print(json.dumps({"status": status, "reason": message}, indent=2, default=str))
    _say(f"ghv: {prefix}{message}")
    return code


def _audit_exit(audit, args):
    """0, or 4 (with one line on stderr) when ``--strict`` and the audit failed."""
    if audit.passed:
        return 0
    names = "; ".join(c.name for c in audit.failed)
    if args.strict:
        _say(f"ghv: the admissibility audit failed ({names}); exit 4 (--strict)")
        return 4
    _say(f"ghv: warning: the admissibility audit failed: {names} (--strict makes this exit 4)")
    return 0



def _time_progress(label):
    """``(progress(t, tf), close())`` of a run in time on stderr's progress line: ``'  {label}t = ...'``
    (``close`` ends the line a run stopped early by an event leaves open)."""
    from ...core.progress import ProgressLine
    line = ProgressLine(sys.stderr)

    def progress(t, tf):
        line.show(f"  {label}t = {t:8.2f} / {tf:g} s", final=t >= tf - 1e-9)
    return progress, line.close
