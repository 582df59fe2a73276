"""Tasks on Dask (``dask.distributed``) for the data-set-scale jobs: evaluation and training.

posemotion does not run its own pool of processes: work that splits into independent tasks
(a frame to evaluate, an object to train) goes to a Dask cluster. Where it runs is chosen by
two arguments, named alike in the library and on the command line:

* neither (the default): in the calling process, one task after the other, Dask not needed;
* ``workers=N``: a local cluster of ``N`` worker processes with one thread each, started for
  the job and closed after it;
* ``scheduler="tcp://host:8786"``: an existing cluster (its workers need posemotion
  installed, and the data set's files at the same paths), or an open
  ``distributed.Client`` (kept open afterwards). A worker's threads share what was shipped
  to it, so give them one thread each (``dask worker --nthreads 1``) unless the estimator
  may be called from several threads at once.

What every task needs (the estimator with its trained detector, the data set, the trainer's
settings) is scattered to the workers once, before the tasks, not pickled with each of them.
Dask is an optional extra, imported only here and only when a cluster is asked for.
"""

from __future__ import annotations

import contextlib
import logging
import uuid
from typing import Any, Callable, Iterator, Optional, Sequence, Tuple

__all__ = ["INSTALL_HINT", "check_engine", "dask_client", "require_distributed", "run_tasks", "worker_threads"]

log = logging.getLogger(__name__)

#: Most worker processes a local cluster starts on one machine (each loads the estimator).
MAX_LOCAL_WORKERS = 256

#: What to install for ``workers`` and ``scheduler``.
INSTALL_HINT = 'pip install "posemotion[distributed]"'

#: Seconds to wait for a local cluster's workers or a scheduler's answer (a loaded machine
#: starts a worker process in a few seconds).
CONNECT_TIMEOUT_S = 120.0


def require_distributed():
    """The ``distributed`` module, or an ImportError saying what to install."""
    try:
        import distributed
    except ImportError as exc:
        raise ImportError(f"Dask is not installed, needed for workers or a scheduler: {INSTALL_HINT}") from exc
    return distributed


def check_engine(workers: Any, scheduler: Any) -> None:
    """ValueError naming the argument when ``workers`` or ``scheduler`` is malformed."""
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= MAX_LOCAL_WORKERS:
            raise ValueError(
                f"workers: expected 1 to {MAX_LOCAL_WORKERS} local worker processes, got {workers!r} "
                "(a larger cluster is started on its own and given as a scheduler)"
            )
    if scheduler is not None:
        if isinstance(scheduler, str):
            if not scheduler.strip():
                raise ValueError("scheduler: expected an address such as tcp://host:8786, got an empty string")
        elif not hasattr(scheduler, "submit") or not hasattr(scheduler, "scatter"):
            raise ValueError(
                f"scheduler: expected an address (tcp://host:8786) or a distributed.Client, "
                f"got {type(scheduler).__name__}"
            )
    if workers is not None and scheduler is not None:
        raise ValueError("workers: give either workers (a local cluster) or scheduler (an existing one), not both")


@contextlib.contextmanager
def dask_client(workers: Optional[int] = None, scheduler: Any = None) -> Iterator[Any]:
    """A ``distributed.Client`` for the job (module doc), or ``None`` to run in-process."""
    check_engine(workers, scheduler)
    if workers is None and scheduler is None:
        yield None
        return
    distributed = require_distributed()
    if scheduler is not None and not isinstance(scheduler, str):
        yield scheduler  # the caller's client: the caller closes it
        return
    with contextlib.ExitStack() as stack:
        if scheduler is not None:
            log.info("connecting to the Dask scheduler at %s", scheduler)
            client = stack.enter_context(distributed.Client(scheduler, timeout=CONNECT_TIMEOUT_S))
        else:
            log.info("starting a local Dask cluster of %d worker processes", workers)
            cluster = stack.enter_context(
                distributed.LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
                )
            )
            client = stack.enter_context(distributed.Client(cluster, timeout=CONNECT_TIMEOUT_S))
            client.wait_for_workers(workers, timeout=CONNECT_TIMEOUT_S)
        yield client


def run_tasks(
    client: Any,
    fn: Callable[[Any, Any], Any],
    shared: Any,
    items: Sequence[Any],
    names: Sequence[str],
) -> Iterator[Tuple[int, Any, Optional[BaseException]]]:
    """``fn(shared, item)`` for every item on the cluster; yields ``(index, result, None)`` or
    ``(index, None, exception)`` as each task finishes (in the order they finish).

    ``shared`` is scattered to every worker once (``broadcast``: a worker that joins later,
    e.g. in place of one that died, copies it from another); ``names`` name the tasks on the
    dashboard. A task whose worker dies is run again elsewhere by Dask, so every item yields
    exactly once."""
    distributed = require_distributed()
    if len(names) != len(items):
        raise ValueError(f"names: expected one per item ({len(items)}), got {len(names)}")
    if not items:
        return
    shared_future = client.scatter(shared, broadcast=True, hash=False)
    token = uuid.uuid4().hex[:12]  # unique keys: a second run never meets the first's results
    futures = {
        client.submit(fn, shared_future, item, key=f"{name}-{token}", pure=False): i
        for i, (item, name) in enumerate(zip(items, names))
    }
    try:
        for future in distributed.as_completed(futures):
            index = futures[future]
            try:
                result = future.result()
            except Exception as exc:  # the task's error, or Dask's when it gave the task up
                yield index, None, exc
            else:
                yield index, result, None
            future.release()
    finally:
        for future in futures:
            future.release()
        shared_future.release()


def worker_threads(default: int = 0) -> int:
    """Threads of the Dask worker running the calling task, or ``default`` outside a worker."""
    try:
        from distributed import get_worker

        return int(get_worker().state.nthreads)
    except (ImportError, ValueError, AttributeError):
        return default
