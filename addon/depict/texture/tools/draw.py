# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture tools' marks over the 3D viewport, drawn with utils.draw:
their colours, the brush and radius widget, pushpins, and the tint of glued
and of flipped (folded) triangles."""

import numpy as np

from ...utils import draw as overlay

PIN_COLOR = (1.0, 1.0, 1.0, 0.95)
ACTIVE_PIN_COLOR = (1.0, 0.55, 0.05, 1.0)
OUTLINE_COLOR = (0.0, 0.0, 0.0, 0.9)
BRUSH_COLOR = (1.0, 1.0, 1.0, 0.85)
RADIUS_COLOR = (0.25, 0.8, 1.0, 0.9)
GLUE_COLOR = (0.2, 0.6, 1.0, 0.35)
ACTIVE_GLUE_COLOR = (0.1, 0.4, 1.0, 0.3)   # drawn over GLUE_COLOR
ERASE_COLOR = (1.0, 0.4, 0.3, 0.85)   # the inverted brush (Ctrl): glue erases, the airbrush paints back
LIVE_COLOR = (1.0, 0.25, 0.2, 1.0)
FOLD_COLOR = (1.0, 0.0, 0.85, 0.55)   # flipped (inside-out) texture triangles


def brush_color(inverted):
    return ERASE_COLOR if inverted else BRUSH_COLOR


def airbrush(centre, radius, inverted=False):
    """The Blend tool's brush: its radius and, fainter, half of it."""
    color = brush_color(inverted)
    overlay.circles([centre], radius, color)
    overlay.circles([centre], 0.5 * radius, color[:3] + (0.35,))


def radius_widget(centre, radius):
    """The Deform tool's radius widget (view pixels), two pixels wide."""
    overlay.circles([centre], radius, RADIUS_COLOR, 2)


def pins(screen, active=-1, half=4.0):
    """Pushpins at region pixels (k, 2): black-outlined squares, the active one orange."""
    screen = np.asarray(screen, dtype=np.float64).reshape(-1, 2)
    visible = np.all(np.isfinite(screen), axis=1)
    if not visible.any():
        return
    with overlay.Blended():
        overlay.primitives('TRIS', overlay.squares(screen[visible], half + 1.5), OUTLINE_COLOR)
        others = visible.copy()
        if 0 <= active < len(screen):
            others[active] = False
        overlay.primitives('TRIS', overlay.squares(screen[others], half), PIN_COLOR)
        if 0 <= active < len(screen) and visible[active]:
            overlay.primitives('TRIS', overlay.squares(screen[active:active + 1], half + 1.0), ACTIVE_PIN_COLOR)


def tinted_triangles(world_triangles, color=GLUE_COLOR):
    """Glued (or, given FOLD_COLOR, folded) triangles (k, 3, 3) in world space."""
    overlay.tinted_triangles(world_triangles, color)
