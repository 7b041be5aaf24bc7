"""Progress bars that can be switched off (``MAPWIDGET_PROGRESS=off``, ``config_context(progress=False)``)."""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar

from .config import progress_setting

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


def progress_enabled(progress: bool | None = None) -> bool:
    """Resolve a ``progress`` argument: True/False win, None reads the context, then the environment.

    ``MAPWIDGET_PROGRESS=off`` (or ``0``/``false``) switches bars off everywhere
    (see :mod:`mapwidget.config`); inside :func:`quiet_progress` they are off whatever is asked.
    """
    if _QUIET.get():
        return False
    return progress_setting(progress)


def progress_bar(total, desc, progress=None, unit="step"):
    """A ``tqdm.auto`` bar, or a silent stand-in when progress is off."""
    from tqdm.auto import tqdm

    bar = tqdm(total=total, unit=unit, disable=not progress_enabled(progress), leave=False)
    # tqdm's notebook bar writes the description it is made with into an HTML
    # widget unescaped (later updates are escaped), so a shape named with markup
    # ran as markup: the description goes in afterwards, by the escaped path.
    bar.set_description_str(desc)
    return bar
