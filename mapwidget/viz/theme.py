"""The one look of every picture: colours, lights, sizes and words that every renderer reads.

The matplotlib figures, the pythreejs scenes and the offline page's viewer
(``viewer.js``, which reads :meth:`Theme.to_json` from the page's data) take
their constants from :data:`THEME`, never from literals of their own, so that
one picture looks the same wherever it is drawn.

Light intensities are in three.js' legacy units (pythreejs 2.4.2 bundles
three.js r97); the page's three.js (r160) lights physically, and its viewer
multiplies them by π, which gives the same brightness.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

from ..orientation import VERDICTS

__all__ = ["Theme", "THEME"]


@dataclass(frozen=True)
class Theme:
    """Colours (CSS hex), light intensities, sizes and the verdict words of the pictures.

    Attributes
    ----------
    background : str
        Behind the 3D shapes.
    sky, ground, hemisphere, ambient : str, str, float, float
        The 3D views' light: a hemisphere light from above (``sky`` over
        ``ground``) of intensity ``hemisphere``, plus ``ambient``.
    sky_position : (float, float, float)
        Where the hemisphere light stands, in view coordinates (up is +y).
    shading_light, shading_floor : (float, float, float), float
        The matplotlib figures' Lambert shading: per face ``floor + (1 - floor) |n · light|``.
    neutral : float
        Grey (0..1) of a shape a view leaves unpainted (the target in the
        error view, vertices outside every region).
    placeholder : float
        Grey (0..1) of a shape before its first paint arrives.
    point_size : float
        Landmarks on screen, in pixels.
    marker, marker_radius : str, float
        The picked vertex's sphere (radius in the unit frame).
    wireframe, wireframe_opacity : str, float
    stretch, shrink : str
        Singular values s >= 1 and s < 1 in the singular-value chart.
    reference, trace, selection : str
        The chart's line at s = 1, the line joining the values, the selection ring.
    bar, highlight : str
        A per-map chart's bars, and the bar of the map shown.
    note : str
        What a picture says about its frames (a guessed up, a mirrored map), and an error in the widget.
    verdicts : dict
        The orientation verdicts' words (:data:`mapwidget.orientation.VERDICTS`).
    """

    background: str = "#e9ebef"
    sky: str = "#ffffff"
    ground: str = "#1a1a1a"
    hemisphere: float = 0.95
    ambient: float = 0.15
    sky_position: tuple[float, float, float] = (0.2, 1.0, 0.35)
    shading_light: tuple[float, float, float] = (0.3, -0.5, 0.8)
    shading_floor: float = 0.35
    neutral: float = 0.85
    placeholder: float = 0.8
    point_size: float = 9.0
    marker: str = "#111111"
    marker_radius: float = 0.035
    wireframe: str = "#202020"
    wireframe_opacity: float = 0.35
    stretch: str = "#d62728"
    shrink: str = "#1f77b4"
    reference: str = "#808080"
    trace: str = "#999999"
    selection: str = "#000000"
    bar: str = "#999999"
    highlight: str = "#ff7f0e"
    note: str = "#b00020"
    verdicts: dict[str, str] = field(default_factory=lambda: dict(VERDICTS))

    def to_json(self) -> dict:
        """The theme as JSON data (what the offline page's viewer reads)."""
        return json.loads(json.dumps(asdict(self)))


#: The theme of every picture.
THEME = Theme()
