"""Progress bars that can be switched off (``MAPWIDGET_PROGRESS=off``, or CI)."""

from __future__ import annotations

import os
from contextlib import contextmanager
from contextvars import ContextVar

__all__ = ["progress_enabled", "progress_bar", "quiet_progress"]

_QUIET = ContextVar("mapwidget_quiet_progress", default=False)


@contextmanager
def quiet_progress():
    """No bars inside this context, whatever ``progress`` says.

    For work in parallel workers: a bar drawn in a worker process reaches a
    notebook as raw stderr text (pink boxes, empty once the bar clears); the
    caller counts finished calls with a bar of its own instead.
    """
    token = _QUIET.set(True)
    try:
        yield
    finally:
        _QUIET.reset(token)


def progress_enabled(progress=None) -> bool:
    """Resolve a ``progress`` argument: True/False win, None reads the environment.

    ``MAPWIDGET_PROGRESS=off`` (or ``0``/``false``) switches bars off everywhere.
    """
    if _QUIET.get():
        return False
    if progress is not None:
        return bool(progress)
    value = os.environ.get("MAPWIDGET_PROGRESS", "on").strip().lower()
    return value not in {"off", "0", "false", "no"}


def progress_bar(total, desc, progress=None, unit="step"):
    """A ``tqdm.auto`` bar, or a silent stand-in when progress is off."""
    from tqdm.auto import tqdm

    bar = tqdm(total=total, unit=unit, disable=not progress_enabled(progress), leave=False)
    # tqdm's notebook bar writes the description it is made with into an HTML
    # widget unescaped (later updates are escaped), so a shape named with markup
    # ran as markup: the description goes in afterwards, by the escaped path.
    bar.set_description_str(desc)
    return bar
