"""Result tables of the batch runs: Parquet files written atomically, the parts of an unfinished run
kept beside its output so it can resume, and a progress line with rate and ETA.

:class:`Parts` is what ``ghv sweep -o OUT.parquet`` and ``ghv montecarlo -o OUT.parquet`` share:
every finished task's rows are written at once as ``OUT.parquet.parts/part_NNNNN.parquet``; with
``resume`` the tasks whose parts exist are not run again; :meth:`Parts.finish` joins them in task
order into ``OUT.parquet`` (with the run's metadata as JSON under the schema key ``ghv_casadi``) and
removes the parts.
"""
import json
import os
import sys
import time
from pathlib import Path

from ..errors import GHVInputError

META_KEY = "ghv_casadi"


def _table(rows, columns, meta=None):
    import pyarrow as pa
    table = pa.table({c: [r.get(c) for r in rows] for c in columns})
    if meta is not None:
        table = table.replace_schema_metadata({META_KEY: json.dumps(meta, default=str)})
    return table


def write_parquet(rows, columns, path, meta=None):
    """Rows (dicts) as a Parquet table, atomically, with ``meta`` as JSON in the schema metadata."""
    import pyarrow.parquet as pq
    path = Path(path)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    pq.write_table(_table(rows, columns, meta), tmp)
    os.replace(tmp, path)
    return path


def read_parquet(path):
    """(rows, columns, metadata) of a table written by :func:`write_parquet`."""
    import pyarrow.parquet as pq
    t = pq.read_table(path)
    raw = (t.schema.metadata or {}).get(META_KEY.encode())
    return t.to_pylist(), t.column_names, json.loads(raw) if raw else {}


class Parts:
    """The parts of a run whose output is ``out`` (None: nothing is written, nothing resumes)."""

    def __init__(self, out, resume=False):
        self.out = None if out is None else Path(out)
        self.dir = None if out is None else Path(f"{out}.parts")
        self.done = {}
        if self.dir is None:
            if resume:
                raise GHVInputError("resume: needs an output file (-o FILE.parquet) whose parts it finds")
            return
        if self.dir.exists() and not resume:
            raise GHVInputError(f"-o/--output: {self.dir} holds the parts of an unfinished run; --resume it or "
                                "remove it")
        self.dir.mkdir(exist_ok=True)
        if resume:
            for p in sorted(self.dir.glob("part_*.parquet")):
                rows, columns, _ = read_parquet(p)
                self.done[int(p.stem.split("_")[1])] = (rows, columns)

    def write(self, index, rows, columns):
        """Keep task ``index``'s rows (written at once when there is an output)."""
        self.done[index] = (rows, columns)
        if self.dir is not None:
            write_parquet(rows, columns, self.dir / f"part_{index:05d}.parquet")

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
        return Interrupted(f"after {len(self.done)} of {tasks} tasks; their results are kept in {self.dir}: "
                           "the same command with --resume runs the other tasks only", exc.partial)

    def finish(self, meta):
        """Join the parts into the output (atomically) and remove them; returns the output path."""
        if self.out is None:
            return None
        write_parquet(self.rows(), self.columns(), self.out, meta)
        for p in self.dir.glob("part_*.parquet"):
            p.unlink()
        self.dir.rmdir()
        return self.out


class Progress:
    """``done/total what, rate/s, ETA`` on one stderr line; the rate counts this run's items only."""

    def __init__(self, total, what, already=0, enabled=True, stream=None):
        self.total, self.what, self.already, self.done = total, what, already, already
        self.enabled, self.stream = enabled, stream or sys.stderr
        self.t0 = time.perf_counter()

    def add(self, n):
        self.done += n
        if not self.enabled:
            return
        dt = time.perf_counter() - self.t0
        rate = (self.done - self.already) / dt if dt > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        fmt = ",.0f" if rate >= 100 else ",.2f"
        print(f"\r  {self.done:,}/{self.total:,} {self.what}, {rate:{fmt}}/s, ETA {eta:,.0f} s", end="",
              file=self.stream, flush=True)

    def close(self):
        if self.enabled:
            print(file=self.stream)
