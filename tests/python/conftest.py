"""Fixtures shared by the sub-packages' tests: a local Dask cluster for the distributed runs."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def dask_client():
    """A ``distributed.Client`` on a local cluster of 2 worker processes with one thread each
    (as ``--workers 2`` starts), shared by the session's tests; skipped without Dask."""
    distributed = pytest.importorskip("distributed", reason='Dask is not installed (pip install ".[distributed]")')
    # Generous timeouts: CI machines have 2 cores that other jobs share.
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", death_timeout=120
    )
    with cluster, distributed.Client(cluster, timeout=120) as client:
        client.wait_for_workers(2, timeout=120)
        yield client
