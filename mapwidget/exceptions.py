"""Warning classes of mapwidget (the bottom of the engine: imports nothing from it)."""

from __future__ import annotations

__all__ = ["MeshWarning", "MapWarning"]


class MeshWarning(UserWarning):
    """A mesh was accepted but changed or flagged (quads split, degenerate faces)."""


class MapWarning(UserWarning):
    """A map was accepted but looks suspicious (low coverage, another index base, duplicates)."""
