"""Run independent tasks serially or on Dask, results as they finish.

``run_tasks(fn, tasks, workers=None, scheduler=None)`` yields ``(key, result)`` pairs:

* ``workers=1`` and no scheduler: in this process, in order (no Dask import);
* otherwise a ``dask.distributed.Client``: on a ``LocalCluster`` of ``workers`` single-threaded worker
  processes (default: one per core), started and closed here, or on the scheduler at ``scheduler``
  (``tcp://HOST:8786``; also ``$DASK_SCHEDULER_ADDRESS``).  Each task is submitted with
  ``retries=2``: a task lost with its worker is run again elsewhere.  Results arrive by
  ``as_completed``; a result never depends on the worker count or the order of completion as long
  as ``fn(task)`` depends only on its task (the sweep's chunks start cold: see :mod:`.sweep`).

A malformed address (:func:`check_scheduler`), a worker count outside 1..:func:`max_workers`
(:func:`check_workers`) and an unreachable scheduler (within ``connect_timeout_s``, default 10 s)
raise :class:`~ghv_casadi.errors.GHVInputError` naming the address or the count, before any work.
"""
import ipaddress
import os
import re
import uuid

from ..errors import GHVInputError

CONNECT_TIMEOUT_S = 10.0
#: local worker processes a core, at most, unless told otherwise (``allow_large``)
MAX_WORKERS_PER_CORE = 4
PROTOCOLS = ("tcp", "tls", "ucx")
_HOST = re.compile(r"^(?=.{1,253}$)[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?(\.[A-Za-z0-9]([A-Za-z0-9-]{0,61}"
                   r"[A-Za-z0-9])?)*$")


def max_workers():
    """The largest local cluster started unless told otherwise: 4 processes a core (at least 8)."""
    return max(8, MAX_WORKERS_PER_CORE * (os.cpu_count() or 1))


def check_workers(workers, allow_large=False, name="workers"):
    """``workers`` (None: one a core) as a positive integer within :func:`max_workers`, or the error."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise GHVInputError(f"{name}: a positive integer is required, got {workers!r}")
    if workers > max_workers() and not allow_large:
        raise GHVInputError(f"{name}: {workers:,} worker processes, more than the limit of {max_workers():,} "
                            f"({MAX_WORKERS_PER_CORE} a core; --allow-large to lift it)")
    return workers


def check_scheduler(address, name="scheduler"):
    """``address`` (``tcp://HOST:PORT``, ``tls://``, ``ucx://`` or ``HOST:PORT``; None: none) unchanged,
    or :class:`GHVInputError` saying what is wrong with it, before Dask sees it."""
    if address is None:
        return None
    text = str(address).strip()
    bad = f"{name}: {str(address)!r} is not a scheduler address tcp://HOST:PORT"
    proto, sep, rest = text.partition("://")
    if not sep:
        proto, rest = "tcp", text
    if proto not in PROTOCOLS:
        raise GHVInputError(f"{bad}: protocol {proto!r} is not one of {', '.join(PROTOCOLS)}")
    if rest.startswith("["):                       # [IPv6]:PORT
        host, close, port = rest[1:].partition("]")
        if not close or not port.startswith(":"):
            raise GHVInputError(bad)
        port = port[1:]
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise GHVInputError(f"{bad}: {host!r} is not an IPv6 address") from None
    else:
        host, colon, port = rest.rpartition(":")
        if not colon or not host or ":" in host:
            raise GHVInputError(f"{bad}: a HOST:PORT is required")
        if not _HOST.match(host):
            raise GHVInputError(f"{bad}: {host!r} is not a host name or address")
    if not (port.isdigit() and 1 <= int(port) <= 65535):
        raise GHVInputError(f"{bad}: the port {port!r} is not an integer in 1..65535")
    return text if sep else f"tcp://{text}"


def scheduler_from(scheduler):
    """The scheduler to use: ``scheduler``, else ``$DASK_SCHEDULER_ADDRESS`` (checked), else None."""
    if scheduler:
        return check_scheduler(scheduler, "--scheduler")
    env = os.environ.get("DASK_SCHEDULER_ADDRESS")
    return check_scheduler(env, "DASK_SCHEDULER_ADDRESS") if env else None


def _dask():
    try:
        import dask.distributed as dd
    except ImportError:
        raise GHVInputError("workers: Dask is not installed; pip install \".[scale]\" (or use --workers 1)") from None
    return dd


def run_tasks(fn, tasks, workers=None, scheduler=None, connect_timeout_s=CONNECT_TIMEOUT_S):
    """Yield ``(key, fn(task))`` for each ``(key, task)`` of ``tasks``, as the results arrive."""
    scheduler = scheduler_from(scheduler)
    check_workers(workers, allow_large=True)
    if workers == 1 and scheduler is None:
        for key, task in tasks:
            yield key, fn(task)
        return
    dd = _dask()
    cluster = None
    if scheduler is None:
        import dask
        # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which makes CasADi and IPOPT
        # (many small allocations) 35 % slower here: the workers keep glibc's default instead
        environ = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
                   if k != "MALLOC_TRIM_THRESHOLD_"}
        # and without the statistical profiler, which samples the worker's threads every 10 ms; the
        # workers log only CRITICAL: at shutdown a worker's last heartbeat can race the scheduler's
        # close and print a harmless CommClosedError traceback (task errors reach the client anyway)
        with dask.config.set({"distributed.nanny.pre-spawn-environ": environ,
                              "distributed.worker.profile.enabled": False}):
            cluster = dd.LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                      processes=True, dashboard_address=":0", silence_logs=50)
        client = dd.Client(cluster)
    else:
        try:
            client = dd.Client(scheduler, timeout=f"{connect_timeout_s}s")
        except (OSError, TimeoutError) as exc:
            raise GHVInputError(f"scheduler: cannot reach {scheduler} within {connect_timeout_s:g} s "
                                f"({type(exc).__name__})") from None
    run = uuid.uuid4().hex[:12]          # task keys unique to this run: a shared scheduler keeps other runs' keys
    try:
        futures = {client.submit(fn, task, pure=False, retries=2, key=f"ghv-{run}-{key}"): key for key, task in tasks}
        for fut in dd.as_completed(futures):
            yield futures[fut], fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
