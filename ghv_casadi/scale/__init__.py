"""Scale-out on Dask (``dask.distributed``): the same batch code on one process, a ``LocalCluster`` or
a running cluster.

* :mod:`.runner`: tasks submitted to a Dask client, gathered as they finish (``as_completed``),
  retried when a worker is lost; serial in this process with ``workers=1`` (no Dask needed);
* :mod:`.sweep`: trim grids in chunks of neighbouring points (warm starts kept inside a chunk), the
  model built once per worker process, results written as Parquet parts as they arrive (so an
  interrupted run resumes) and joined into one Parquet table with the units and options in its
  metadata.

Optional: ``pip install ".[scale]"`` (dask[distributed], pyarrow).
"""
