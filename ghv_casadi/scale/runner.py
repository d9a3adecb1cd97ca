"""Run independent tasks serially or on Dask, results as they finish.

``run_tasks(fn, tasks, workers=None, scheduler=None)`` yields ``(key, result)`` pairs:

* ``workers=1`` and no scheduler: in this process, in order (no Dask import);
* otherwise a ``dask.distributed.Client``: on a ``LocalCluster`` of ``workers`` single-threaded worker
  processes (default: one per core), started and closed here, or on the scheduler at ``scheduler``
  (``tcp://HOST:8786``; also ``$DASK_SCHEDULER_ADDRESS``).  Each task is submitted with
  ``retries=2``: a task lost with its worker is run again elsewhere.  Results arrive by
  ``as_completed``; a result never depends on the worker count or the order of completion as long
  as ``fn(task)`` depends only on its task (the sweep's chunks start cold: see :mod:`.sweep`).

An unreachable scheduler raises :class:`~ghv_casadi.errors.GHVInputError` naming its address
within ``connect_timeout_s`` (default 10 s).
"""
import os
import uuid

from ..errors import GHVInputError

CONNECT_TIMEOUT_S = 10.0


def _dask():
    try:
        import dask.distributed as dd
    except ImportError:
        raise GHVInputError("workers: Dask is not installed; pip install \".[scale]\" (or use --workers 1)") from None
    return dd


def run_tasks(fn, tasks, workers=None, scheduler=None, connect_timeout_s=CONNECT_TIMEOUT_S):
    """Yield ``(key, fn(task))`` for each ``(key, task)`` of ``tasks``, as the results arrive."""
    scheduler = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise GHVInputError(f"workers: a positive integer is required, got {workers!r}")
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
