"""Result tables of the batch runs: Parquet files written atomically, the parts of an unfinished run
kept beside its output so it can resume, and a progress line with rate and ETA.

:class:`Parts` is what ``ghv sweep -o OUT.parquet`` and ``ghv montecarlo -o OUT.parquet`` share:
every finished task's rows are written at once as ``OUT.parquet.parts/part_NNNNN.parquet``; with
``resume`` the tasks whose parts exist are not run again; :meth:`Parts.finish` joins them in task
order into ``OUT.parquet`` (with the run's metadata as JSON under the schema key ``ghv_casadi``) and
removes the parts.

The resume rules.  A run carries a *fingerprint*: what produced its rows (the command, the grid or
the Monte Carlo file's hash, the chunking, the vehicle and its options, the package version).  It is
written as ``run.json`` in the parts folder with the first part, and every part records its hash.
A resume whose fingerprint differs is refused (:class:`~ghv_casadi.errors.GHVInputError`, naming
the first fields that differ), as is a folder whose parts carry another hash or no record, a part
that cannot be read, or a part numbered beyond the run's tasks.  A folder holding no part (left by a
run that stopped before its first task finished) does not block a new run.
"""
import hashlib
import json
import time
from pathlib import Path

from ..core.files import atomic_write, write_json
from ..core.progress import ProgressEvent, close, reporter
from ..errors import GHVInputError

META_KEY = "ghv_casadi"
RUN_FILE = "run.json"


def _table(rows, columns, meta=None):
    import pyarrow as pa
    table = pa.table({c: [r.get(c) for r in rows] for c in columns})
    if meta is not None:
        table = table.replace_schema_metadata({META_KEY: json.dumps(meta, default=str)})
    return table


def write_parquet(rows, columns, path, meta=None):
    """Rows (dicts) as a Parquet table, atomically, with ``meta`` as JSON in the schema metadata."""
    import pyarrow.parquet as pq
    table = _table(rows, columns, meta)
    return atomic_write(path, lambda fh: pq.write_table(table, fh))


def read_parquet(path):
    """(rows, columns, metadata) of a table written by :func:`write_parquet`."""
    import pyarrow.parquet as pq
    t = pq.read_table(path)
    raw = (t.schema.metadata or {}).get(META_KEY.encode())
    return t.to_pylist(), t.column_names, json.loads(raw) if raw else {}


def fingerprint_hash(fingerprint):
    """A short stable hash of a fingerprint (a JSON-able dict)."""
    return hashlib.sha256(json.dumps(fingerprint, sort_keys=True, default=str).encode()).hexdigest()[:16]


def file_hash(path):
    """The SHA-256 (first 16 hex digits) of a file's bytes: what a run read from it."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def _flat(d, prefix=""):
    out = {}
    for k, v in (d or {}).items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and v:
            out.update(_flat(v, key + "."))
        else:
            out[key] = v
    return out


def _short(v, width=60):
    text = json.dumps(v, default=str)
    if isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v):
        text = f"{len(v)} values {v[0]:g}..{v[-1]:g}" if len(v) > 3 else text
    return text if len(text) <= width else text[:width - 3] + "..."


def differences(old, new, most=3):
    """The fields (dotted keys) where two fingerprints differ, as ``key (parts: A, now: B)``."""
    a, b = _flat(old), _flat(new)
    keys = [k for k in dict.fromkeys([*a, *b]) if a.get(k, "<none>") != b.get(k, "<none>")]
    shown = [f"{k} (parts: {_short(a.get(k, '<none>'))}, now: {_short(b.get(k, '<none>'))})" for k in keys[:most]]
    return shown + ([f"and {len(keys) - most} more"] if len(keys) > most else [])


class Parts:
    """The parts of a run whose output is ``out`` (None: nothing is written, nothing resumes).

    ``fingerprint``: what produced the rows (see the module docstring); ``tasks``: how many tasks the
    run has (a part numbered beyond is foreign)."""

    def __init__(self, out, resume=False, fingerprint=None, tasks=None):
        self.out = None if out is None else Path(out)
        self.dir = None if out is None else Path(f"{out}.parts")
        self.fingerprint = json.loads(json.dumps(dict(fingerprint or {}), default=str))   # as a record reads back
        self.hash = fingerprint_hash(self.fingerprint)
        self.done, self._recorded = {}, False
        if self.dir is None:
            if resume:
                raise GHVInputError("resume: needs an output file (-o FILE.parquet) whose parts it finds")
            return
        if self.dir.exists() and not self.dir.is_dir():
            raise GHVInputError(f"-o/--output: {self.dir} is in the way of the run's parts (a file, not a folder)")
        found = sorted(self.dir.glob("part_*.parquet")) if self.dir.is_dir() else []
        if found and not resume:
            raise GHVInputError(f"-o/--output: {self.dir} holds the parts of an unfinished run; --resume it or "
                                "remove it")
        if resume and self.dir.is_dir():
            self._check_record(bool(found))
            for p in found:
                self._read_part(p, tasks)

    def _refuse(self, why):
        raise GHVInputError(f"--resume: {self.dir} {why}; remove the folder to start the run afresh")

    def _check_record(self, has_parts):
        record = self.dir / RUN_FILE
        if not has_parts:               # nothing to keep: a stale record is replaced by this run's
            return
        if not record.is_file():
            self._refuse(f"has parts but no record of the run that wrote them ({RUN_FILE})")
        try:
            old = json.loads(record.read_text(encoding="utf-8"))
            old_fp = old["fingerprint"]
        except (OSError, ValueError, KeyError, TypeError, RecursionError):
            self._refuse(f"has an unreadable record of its run ({RUN_FILE})")
        if old.get("hash") != self.hash or old_fp != self.fingerprint:
            diff = differences(old_fp, self.fingerprint)
            self._refuse("holds the parts of another run: " + "; ".join(diff or ["its fingerprint"]))

    def _read_part(self, p, tasks):
        try:
            index = int(p.stem.split("_", 1)[1])
        except ValueError:
            self._refuse(f"holds a file that is not a part of a run ({p.name})")
        if tasks is not None and not 0 <= index < tasks:
            self._refuse(f"holds part {index}, beyond this run's {tasks} tasks ({p.name})")
        try:
            rows, columns, meta = read_parquet(p)
        except Exception as exc:          # pyarrow's errors: a damaged, empty or foreign file
            self._refuse(f"holds a part that cannot be read ({p.name}: {type(exc).__name__})")
        if meta.get("run") != self.hash:
            self._refuse(f"holds a part written by another run ({p.name})")
        self.done[index] = (rows, columns)

    def write(self, index, rows, columns):
        """Keep task ``index``'s rows (written at once when there is an output)."""
        self.done[index] = (rows, columns)
        if self.dir is not None:
            if not self._recorded:          # the record first: a part is never without one
                self.dir.mkdir(exist_ok=True)
                self._recorded = True
                write_json({"fingerprint": self.fingerprint, "hash": self.hash}, self.dir / RUN_FILE)
            write_parquet(rows, columns, self.dir / f"part_{index:05d}.parquet", {"run": self.hash})

    def rows(self):
        """Every kept row, in task order."""
        return [r for i in sorted(self.done) for r in self.done[i][0]]

    def columns(self):
        """The columns of the rows, in the order they first appear."""
        return list(dict.fromkeys(c for i in sorted(self.done) for c in self.done[i][1]))

    def interrupted(self, exc, tasks):
        """``exc`` (a Ctrl-C) with what an interrupted run keeps: how many of its ``tasks`` are in the
        parts folder, and that ``--resume`` finishes the rest (unchanged when nothing is written)."""
        from ..core.interrupt import Interrupted
        if self.dir is None:
            return exc
        if not self.done:
            return Interrupted(f"before the first of {tasks} tasks finished; nothing is kept", exc.partial)
        return Interrupted(f"after {len(self.done)} of {tasks} tasks; their results are kept in {self.dir}: "
                           "the same command with --resume runs the other tasks only", exc.partial)

    def finish(self, meta):
        """Join the parts into the output (atomically) and remove them; returns the output path."""
        if self.out is None:
            return None
        write_parquet(self.rows(), self.columns(), self.out, {**meta, "fingerprint": self.fingerprint})
        if self.dir.is_dir():
            for p in [*self.dir.glob("part_*.parquet"), self.dir / RUN_FILE, *self.dir.glob(".*.tmp")]:
                if p.exists():
                    p.unlink()
            try:
                self.dir.rmdir()
            except OSError:
                pass
        return self.out


class Progress:
    """``done/total what, rate/s, ETA`` as ``'items'`` events (:class:`~ghv_casadi.core.progress.ProgressEvent`)
    to ``enabled`` (True: the line on stderr; a stream, a callable; False: none); the rate counts this
    run's items only."""

    def __init__(self, total, what, already=0, enabled=True, stream=None):
        self.total, self.what, self.already, self.done = total, what, already, already
        self.enabled = bool(enabled)
        self.emit = reporter(stream if stream is not None and enabled else enabled)
        self.t0 = time.perf_counter()

    def add(self, n):
        self.done += n
        if not self.enabled:
            return
        dt = time.perf_counter() - self.t0
        rate = (self.done - self.already) / dt if dt > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        fmt = ",.0f" if rate >= 100 else ",.2f"
        text = f"  {self.done:,}/{self.total:,} {self.what}, {rate:{fmt}}/s, ETA {eta:,.0f} s"
        self.emit(ProgressEvent("items", text, self.done, self.total, final=self.done >= self.total,
                                data={"rate_per_s": rate}))

    def close(self):
        close(self.emit)
