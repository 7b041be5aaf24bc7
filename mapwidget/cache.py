"""On-disk cache of eigenbases.

Entries are ``.npz`` files named by a key that hashes everything the result
depends on. Each file carries a SHA-256 checksum of its arrays; an entry that
fails to load or to match is removed and recomputed with a warning, never
trusted. Writes go to a temporary file in the same folder and are renamed into
place, so two processes writing one entry cannot leave a torn file. While one
process computes an entry it holds :func:`lock` on it, so that others sharing
the folder (two notebooks on one pair, ``evaluate``'s workers on maps of one
source) wait for it and load it, instead of solving the same basis at once.

The folder is ``$MAPWIDGET_CACHE`` if set, else ``$XDG_CACHE_HOME/mapwidget``
(``~/.cache/mapwidget``). ``MAPWIDGET_CACHE=off`` disables the cache, and so
does ``mapwidget.config_context(cache=False)`` (:mod:`mapwidget.config`).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows: no advisory locks; processes may then compute an entry twice
    fcntl = None  # type: ignore[assignment]

import numpy as np

from .config import cache_folder

__all__ = ["cache_dir", "make_key", "load", "load_at_least", "store", "lock", "CacheWarning", "clear"]


class CacheWarning(UserWarning):
    """A cache entry was unreadable or corrupt and has been recomputed."""


def cache_dir() -> Path | None:
    """The cache folder as a Path, or None when caching is switched off (see :mod:`mapwidget.config`)."""
    return cache_folder()


def make_key(*parts) -> str:
    """Hash strings, numbers and arrays into a hex key."""
    h = hashlib.sha256()
    for p in parts:
        if isinstance(p, np.ndarray):
            h.update(str(p.dtype).encode())
            h.update(str(p.shape).encode())
            h.update(np.ascontiguousarray(p).tobytes())
        else:
            h.update(repr(p).encode())
        h.update(b"\x00")
    return h.hexdigest()[:40]


def _checksum(arrays) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _path(key, folder):
    return Path(folder) / f"{key}.npz"


def load(key, folder=None):
    """The arrays stored under ``key``, or None when absent, off or corrupt."""
    folder = cache_dir() if folder is None else Path(folder)
    if folder is None:
        return None
    path = _path(key, folder)
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
        stored = str(arrays.pop("__checksum__"))
        if stored != _checksum(arrays):
            raise ValueError("checksum mismatch")
    except Exception as exc:  # any unreadable entry is recomputed, never trusted
        warnings.warn(
            f"cache entry {path} is corrupt ({exc}); it was removed and will be recomputed",
            CacheWarning,
            stacklevel=3,
        )
        try:
            path.unlink()
        except OSError:
            pass
        return None
    return arrays


def store(key, arrays, folder=None):
    """Write ``arrays`` (a dict of ndarrays) under ``key``; returns the path or None."""
    folder = cache_dir() if folder is None else Path(folder)
    if folder is None:
        return None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        payload = dict(arrays)
        payload["__checksum__"] = np.array(_checksum(arrays))
        fd, tmp = tempfile.mkstemp(prefix=f".{key}.", suffix=".tmp", dir=folder)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **payload)
            os.replace(tmp, _path(key, folder))
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError as exc:
        warnings.warn(f"could not write cache entry in {folder}: {exc}", CacheWarning, stacklevel=3)
        return None
    return _path(key, folder)


@contextmanager
def lock(name, folder=None) -> Iterator[None]:
    """Hold an exclusive lock named ``name`` in the cache folder for the block.

    An advisory ``flock`` on the file ``.{name}.lock``: a second process (or
    thread) asking for the same name waits until the first leaves the block.
    The operating system releases it when a process dies, so a crashed solve
    cannot block the others. Without a cache folder, on a folder that cannot
    be written, or where ``fcntl`` is missing (Windows), the block runs
    without a lock.
    """
    folder = cache_dir() if folder is None else Path(folder)
    handle = None
    if folder is not None and fcntl is not None:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            handle = open(folder / f".{name}.lock", "a+b")  # noqa: SIM115 (held across the yield)
        except OSError:
            handle = None
    if handle is None:
        yield
        return
    try:
        fcntl.flock(handle, fcntl.LOCK_EX)
        yield
    finally:
        handle.close()  # closing releases the lock


def load_at_least(family, k, folder=None):
    """The smallest entry ``f"{family}-{k2}"`` with ``k2 >= k``, as (k2, arrays), or None."""
    folder = cache_dir() if folder is None else Path(folder)
    if folder is None or not folder.exists():
        return None
    sizes = []
    for p in folder.glob(f"{family}-*.npz"):
        tail = p.stem[len(family) + 1 :]
        if tail.isdigit() and int(tail) >= k:
            sizes.append(int(tail))
    for k2 in sorted(sizes):
        arrays = load(f"{family}-{k2}", folder)
        if arrays is not None:
            return k2, arrays
    return None


def clear(folder=None) -> int:
    """Remove every entry; returns how many files were removed."""
    folder = cache_dir() if folder is None else Path(folder)
    if folder is None or not folder.exists():
        return 0
    count = 0
    for p in folder.glob("*.npz"):
        p.unlink()
        count += 1
    return count
