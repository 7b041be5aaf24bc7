"""Progress bars that can be switched off (``MAPWIDGET_PROGRESS=off``, or CI)."""

from __future__ import annotations

import os

__all__ = ["progress_enabled", "progress_bar"]


def progress_enabled(progress=None) -> bool:
    """Resolve a ``progress`` argument: True/False win, None reads the environment.

    ``MAPWIDGET_PROGRESS=off`` (or ``0``/``false``) switches bars off everywhere.
    """
    if progress is not None:
        return bool(progress)
    value = os.environ.get("MAPWIDGET_PROGRESS", "on").strip().lower()
    return value not in {"off", "0", "false", "no"}


def progress_bar(total, desc, progress=None, unit="step"):
    """A ``tqdm.auto`` bar, or a silent stand-in when progress is off."""
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit=unit, disable=not progress_enabled(progress), leave=False)
