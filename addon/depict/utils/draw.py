# SPDX-License-Identifier: GPL-3.0-or-later
"""Viewport overlays with the gpu module, shared by every tool: circles,
squares, polylines (POST_PIXEL, region pixels), tinted triangles, and lines
and triangles in a frame (POST_VIEW, world space). Every function leaves
gpu.state as it found it."""

import bpy
import gpu
import numpy as np
from gpu_extras.batch import batch_for_shader
from mathutils import Matrix

CIRCLE_SEGMENTS = 48


def uniform_color_shader(dimensions=2):
    """The built-in flat-colour shader (one for 2D and 3D since Blender 4.0)."""
    if bpy.app.version >= (4, 0, 0):
        return gpu.shader.from_builtin('UNIFORM_COLOR')
    return gpu.shader.from_builtin('2D_UNIFORM_COLOR' if dimensions == 2 else '3D_UNIFORM_COLOR')


class Blended:
    """Alpha blending (and optionally a depth test, without depth writes) for
    one drawing; the previous gpu state is restored on exit."""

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


def primitives(kind, coords, color, dimensions=2):
    """Draw 'LINES' or 'TRIS' vertices (k, dimensions) in one flat colour
    (inside a Blended block for transparency)."""
    coords = np.ascontiguousarray(coords, dtype=np.float32)
    if coords.size == 0:
        return
    shader = uniform_color_shader(dimensions)
    shader.bind()
    shader.uniform_float("color", color)
    batch_for_shader(shader, kind, {"pos": coords}).draw(shader)


def circle_lines(centre, radius, segments=CIRCLE_SEGMENTS):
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
    """Circles at every finite centre (k, 2), width_pixels wide."""
    centres = [c for c in np.asarray(centres, dtype=np.float64).reshape(-1, 2) if np.all(np.isfinite(c))]
    if not centres:
        return
    with Blended():
        for offset in range(width_pixels):
            primitives('LINES', np.concatenate([circle_lines(c, radius + offset) for c in centres]), color)


def polyline(points, color):
    """An open polyline through region pixels (k, 2)."""
    P = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if P.shape[0] < 2:
        return
    with Blended():
        primitives('LINES', np.repeat(P, 2, axis=0)[1:-1], color)


def tinted_triangles(world_triangles, color):
    """POST_VIEW: triangles (k, 3, 3) in world space, alpha-blended over
    the surface they lie on (depth-tested, not written)."""
    T = np.asarray(world_triangles, dtype=np.float64).reshape(-1, 3)
    if T.size == 0:
        return
    with Blended(depth='LESS_EQUAL'):
        primitives('TRIS', T, color, dimensions=3)


def world_lines_and_triangles(layers, region, matrix=None, line_width=2.0):
    """POST_VIEW: ``layers``, a sequence of (color, LINES vertices (k, 3), TRIS vertices (k, 3)), in the
    frame ``matrix`` (4x4 to world; None: world itself), lines ``line_width`` pixels wide, drawn over
    everything (no depth test)."""
    with Blended(depth='NONE'):
        gpu.matrix.push()
        try:
            if matrix is not None:
                gpu.matrix.multiply_matrix(Matrix(np.asarray(matrix, dtype=np.float64).tolist()))
            line = gpu.shader.from_builtin('POLYLINE_UNIFORM_COLOR')
            for color, lines, triangles in layers:
                if len(lines):
                    line.bind()
                    line.uniform_float("viewportSize", (region.width, region.height))
                    line.uniform_float("lineWidth", line_width)
                    line.uniform_float("color", color)
                    batch_for_shader(line, 'LINES', {"pos": np.ascontiguousarray(lines, dtype=np.float32)}).draw(line)
                primitives('TRIS', triangles, color, dimensions=3)
        finally:
            gpu.matrix.pop()
