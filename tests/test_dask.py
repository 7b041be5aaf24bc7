"""The Dask path the README documents: analyze_collection under
``joblib.parallel_config(backend="dask")`` on a local two-worker cluster gives
the same result as one process, and the bases really are computed on the workers."""

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets


def test_collection_on_a_dask_cluster_matches_one_process(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed", reason="the test extra installs distributed")
    import joblib

    monkeypatch.setenv("MAPWIDGET_CACHE", "off")  # workers must compute, not read a cache
    target, _ = datasets.creature(3)
    sources = [datasets.demo_pair(subdivisions=3, inflate=f).target for f in (1.2, 1.5, 1.8)]
    maps = [np.arange(target.n_vertices)] * 3
    local = mw.analyze_collection(sources, target, maps, k=20, k_source=80, n_jobs=1)
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster,
        distributed.Client(cluster) as client,
    ):
        with joblib.parallel_config(backend="dask"):
            remote = mw.analyze_collection(sources, target, maps, k=20, k_source=80, n_jobs=-1)
        # tasks ran on the cluster's workers (their logs of finished tasks are not empty)
        done = client.run(lambda dask_worker: len(dask_worker.state.log))
        assert len(done) == 2 and sum(done.values()) > 0
    np.testing.assert_allclose(remote.singular_values, local.singular_values, rtol=1e-9)
    np.testing.assert_allclose(remote.block_norms, local.block_norms, rtol=1e-7)
    assert remote.singular_values[0] > 1.05  # the inflated heads are found, not a trivial identity
