"""The one colour map of every picture and recording pytest-wpgen writes.

Sub-path classes use three colours of the Okabe-Ito palette, chosen to stay apart
for colour-blind readers and from the plan's grey: stable bluish green, unstable
vermillion, missing reddish purple.  Colours are RGB tuples of 0-255 integers
(what Rerun takes); :func:`hex_colour` gives the matplotlib form.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["LEG_CLASS_COLOURS", "AFTER_LAST_COLOUR", "PLAN_COLOUR", "WAYPOINT_COLOUR", "VESSEL_COLOUR",
           "SWITCH_COLOUR", "FAILURE_COLOUR", "LIMIT_COLOUR", "FRONT_COLOUR", "SIGNAL_COLOURS", "hex_colour",
           "class_colour"]

#: RGB colour of each sub-path class, in every output.
LEG_CLASS_COLOURS: dict[str, tuple[int, int, int]] = {
    "stable": (0, 158, 115),
    "unstable": (213, 94, 0),
    "missing": (204, 121, 167),
}
#: The path after the last waypoint became active (no sub-path).
AFTER_LAST_COLOUR = (0, 114, 178)
#: The original plan (line and waypoints).
PLAN_COLOUR = (120, 120, 120)
#: The modified waypoints a case sets, and the arrows from the plan to them.
WAYPOINT_COLOUR = (86, 180, 233)
#: The vessel's pose marker: black stands out on white, on the grey plan and on every class colour.
VESSEL_COLOUR = (0, 0, 0)
#: Where the oracle failed: the time marked on every time plot and the point on the path.
FAILURE_COLOUR = (220, 20, 60)
#: The limit an oracle checked (±limit on a time plot).
LIMIT_COLOUR = (60, 60, 60)
#: The Pareto front's staircase in the objective space: no class colour.
FRONT_COLOUR = (0, 0, 0)
#: Waypoint switches and switching circles.
SWITCH_COLOUR = (230, 159, 0)

#: Each time plot's signal: (the colour's name, its RGB).  A recording's time plots show no legend box
#: (it would cover the data): each plot's title names its signals by these colours instead.
SIGNAL_COLOURS: dict[str, tuple[str, tuple[int, int, int]]] = {
    "roll": ("orange", (230, 159, 0)),
    "pitch": ("pink", (204, 121, 167)),
    "yaw": ("blue", (0, 114, 178)),
    "y_e": ("blue", (0, 114, 178)),
    "z_e": ("orange", (230, 159, 0)),
    "depth": ("blue", (0, 114, 178)),
    "target": ("orange", (230, 159, 0)),
    "limit": ("grey", LIMIT_COLOUR),
    "oracle failed": ("red", FAILURE_COLOUR),
}


def hex_colour(rgb: Sequence[int]) -> str:
    """``"#rrggbb"`` of an RGB tuple (0-255), for matplotlib."""
    r, g, b = (int(c) for c in rgb[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def class_colour(leg_class: str) -> tuple[int, int, int]:
    """The colour of a sub-path class; a ``ValueError`` names an unknown class."""
    try:
        return LEG_CLASS_COLOURS[leg_class]
    except KeyError:
        raise ValueError(f"unknown leg class {leg_class!r}; known: {', '.join(LEG_CLASS_COLOURS)}") from None
