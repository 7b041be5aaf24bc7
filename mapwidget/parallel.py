"""Running independent calls at once: joblib with the cores shared out.

Every parallel loop of mapwidget (the slicing solver's bands, a collection's
source bases, ``evaluate``'s maps) goes through :func:`parallel_calls`, so that
each worker gets its share of the BLAS threads, draws no progress bar of its
own and runs under the settings (:mod:`mapwidget.config`) of the call that
started it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager, nullcontext
from typing import Any

from joblib import Parallel, delayed, effective_n_jobs
from threadpoolctl import threadpool_limits

from .config import Config, config_context, get_config
from .progress import quiet_progress

__all__ = ["parallel_calls", "blas_threads_per_job", "limited_blas", "default_jobs"]


def default_jobs() -> int:
    """Workers of a loop that has no ``n_jobs`` of its own: the context's, else ``min(2, cpu_count)``."""
    configured = get_config().n_jobs
    if configured is not None:
        return int(configured)
    return max(1, min(2, os.cpu_count() or 1))


def blas_threads_per_job(n_jobs: int) -> int:
    """BLAS threads each of ``n_jobs`` parallel workers may use: the cores shared out.

    joblib caps its workers' BLAS threads by itself only when no thread count
    is set in the environment; with ``OPENBLAS_NUM_THREADS`` (or
    ``OMP_NUM_THREADS``) set, as on many clusters and CI machines, every
    worker inherits it, and two workers with two threads each on two cores
    made the slicing solver 2.4-4.7 times slower (``benchmarks/blas_threads.py``).
    """
    return max(1, (os.cpu_count() or 1) // max(1, int(n_jobs)))


@contextmanager
def limited_blas(threads: int | None) -> Iterator[None]:
    """Run the block with at most ``threads`` BLAS threads (no limit for None)."""
    if threads is None:
        yield
        return
    with threadpool_limits(limits=int(threads), user_api="blas"):
        yield


def _call_in_worker(fn, threads, args, quiet, config: Config):
    with (
        config_context(cache=config.cache, progress=config.progress, n_jobs=config.n_jobs),
        limited_blas(threads),
        quiet_progress() if quiet else nullcontext(),
    ):
        return fn(*args)


def parallel_calls(
    fn: Callable[..., Any],
    calls: Iterable[Sequence[Any]],
    n_jobs: int | None,
    on_result: Callable[[], object] | None = None,
) -> list[Any]:
    """``[fn(*args) for args in calls]``, run by joblib with the cores shared out.

    ``n_jobs=1`` runs the calls here, with BLAS as it is. Otherwise joblib runs
    them (in whatever backend is configured, Dask included), each under
    :func:`blas_threads_per_job` threads when more than one job runs at once,
    with progress bars off (:func:`mapwidget.progress.quiet_progress`) and the
    settings of this call (:func:`mapwidget.config.get_config`).
    ``on_result`` is called once per finished call (for the caller's bar).
    """
    calls = list(calls)
    done = on_result or (lambda: None)
    config = get_config()
    if n_jobs == 1:
        results = []
        for args in calls:
            results.append(fn(*args))
            done()
        return results
    jobs = effective_n_jobs(n_jobs)
    threads = blas_threads_per_job(jobs) if jobs > 1 else None
    results = []
    # results come back in order, each as soon as it and those before it are done
    for result in Parallel(n_jobs=n_jobs, return_as="generator")(
        delayed(_call_in_worker)(fn, threads, args, jobs > 1, config) for args in calls
    ):
        results.append(result)
        done()
    return results
