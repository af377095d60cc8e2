# SPDX-License-Identifier: GPL-3.0-or-later
"""What the texture tools draw over the 3D viewport with the gpu module:
circles (brush, radius widget), pins, stroke paths (POST_PIXEL, region
pixels) and the tint of glued and of flipped (folded) triangles
(POST_VIEW, world space). Every
function leaves gpu.state as it found it."""

import bpy
import gpu
import numpy as np
from gpu_extras.batch import batch_for_shader

_CIRCLE_SEGMENTS = 48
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


def _shader(dimensions):
    if bpy.app.version >= (4, 0, 0):
        return gpu.shader.from_builtin('UNIFORM_COLOR')
    return gpu.shader.from_builtin('2D_UNIFORM_COLOR' if dimensions == 2 else '3D_UNIFORM_COLOR')


class _State:
    """Alpha blending (and optionally a depth test) for one drawing, restored after."""

    def __init__(self, depth=None):
        self.depth = depth

    def __enter__(self):
        self.blend = gpu.state.blend_get()
        self.depth_test = gpu.state.depth_test_get()
        self.depth_mask = gpu.state.depth_mask_get()
        gpu.state.blend_set('ALPHA')
        if self.depth is not None:
            gpu.state.depth_test_set(self.depth)
            gpu.state.depth_mask_set(False)
        return self

    def __exit__(self, *_exc):
        gpu.state.blend_set(self.blend)
        gpu.state.depth_test_set(self.depth_test)
        gpu.state.depth_mask_set(self.depth_mask)
        return False


def _draw(kind, coords, color, dimensions=2):
    coords = np.ascontiguousarray(coords, dtype=np.float32)
    if coords.size == 0:
        return
    shader = _shader(dimensions)
    shader.bind()
    shader.uniform_float("color", color)
    batch_for_shader(shader, kind, {"pos": coords}).draw(shader)


def circle_lines(centre, radius, segments=_CIRCLE_SEGMENTS):
    """LINES vertices (2 * segments, 2) of a circle."""
    a = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    ring = np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])
    return np.repeat(ring, 2, axis=0)[1:-1]


def squares(points, half):
    """TRIS vertices of axis-aligned squares around points (k, 2)."""
    P = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    offsets = np.array([(-1, -1), (1, -1), (1, 1), (-1, -1), (1, 1), (-1, 1)], dtype=np.float64) * half
    return (P[:, None, :] + offsets[None, :, :]).reshape(-1, 2)


def circles(centres, radius, color, width_pixels=1):
    """Circles at every centre (k, 2), two pixels wide if asked (outlined)."""
    centres = [c for c in np.asarray(centres, dtype=np.float64).reshape(-1, 2) if np.all(np.isfinite(c))]
    if not centres:
        return
    with _State():
        for offset in range(width_pixels):
            _draw('LINES', np.concatenate([circle_lines(c, radius + offset) for c in centres]), color)


def brush_color(inverted):
    return ERASE_COLOR if inverted else BRUSH_COLOR


def airbrush(centre, radius, inverted=False):
    """The Blend tool's brush: its radius and, fainter, half of it."""
    color = brush_color(inverted)
    circles([centre], radius, color)
    circles([centre], 0.5 * radius, color[:3] + (0.35,))


def radius_widget(centre, radius):
    """The Deform tool's radius widget (view pixels), two pixels wide."""
    circles([centre], radius, RADIUS_COLOR, 2)


def polyline(points, color):
    P = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if P.shape[0] < 2:
        return
    with _State():
        _draw('LINES', np.repeat(P, 2, axis=0)[1:-1], color)


def pins(screen, active=-1, half=4.0):
    """Pushpins at region pixels (k, 2): black-outlined squares, the active one orange."""
    screen = np.asarray(screen, dtype=np.float64).reshape(-1, 2)
    visible = np.all(np.isfinite(screen), axis=1)
    if not visible.any():
        return
    with _State():
        _draw('TRIS', squares(screen[visible], half + 1.5), OUTLINE_COLOR)
        others = visible.copy()
        if 0 <= active < len(screen):
            others[active] = False
        _draw('TRIS', squares(screen[others], half), PIN_COLOR)
        if 0 <= active < len(screen) and visible[active]:
            _draw('TRIS', squares(screen[active:active + 1], half + 1.0), ACTIVE_PIN_COLOR)


def tinted_triangles(world_triangles, color=GLUE_COLOR):
    """POST_VIEW: triangles (k, 3, 3) in world space, alpha-blended over
    the surface they lie on (depth-tested, not written)."""
    T = np.asarray(world_triangles, dtype=np.float64).reshape(-1, 3)
    if T.size == 0:
        return
    with _State(depth='LESS_EQUAL'):
        _draw('TRIS', T, color, dimensions=3)
