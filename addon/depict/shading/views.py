# SPDX-License-Identifier: GPL-3.0-or-later
"""The view a stroke is drawn in, and the light: from a 3D viewport or the scene camera.

A view is (view_matrix, window_matrix, (width, height)): the numbers Blender
keeps (float32) for a RegionView3D, or the scene camera's inverse world
matrix and projection matrix at the render resolution. The native
Camera.from_view_and_window turns them into the solver's camera; the stroke
list stores them as they are so a replay builds the very same camera.
"""

import numpy as np

from ..utils import framing


def _array(matrix):
    return np.array([list(row) for row in matrix], dtype=np.float32).astype(np.float64)


def region_view(region, rv3d):
    """The view of a 3D viewport's main region."""
    return _array(rv3d.view_matrix), _array(rv3d.window_matrix), (float(region.width), float(region.height))


def render_size(scene):
    render = scene.render
    scale = render.resolution_percentage / 100.0
    return float(int(render.resolution_x * scale)), float(int(render.resolution_y * scale))


def camera_view(scene, depsgraph):
    """The scene camera's view at the render resolution, or None without a camera."""
    cam = scene.camera
    if cam is None:
        return None
    width, height = render_size(scene)
    render = scene.render
    window = cam.calc_matrix_camera(depsgraph, x=int(width), y=int(height),
                                    scale_x=render.pixel_aspect_x, scale_y=render.pixel_aspect_y)
    # A camera object may carry scale; its view is the rigid part.
    view = cam.matrix_world.normalized().inverted()
    return _array(view), _array(window), (width, height)


def eye_direction(view_matrix):
    """World direction towards the viewer (the view's +z axis), unit."""
    R = np.asarray(view_matrix)[:3, :3]
    z = R[2]
    return z / np.linalg.norm(z)


def sun_lamp(context):
    """The active object if it is a Sun lamp, else the scene's first visible one, or None."""
    obj = context.active_object
    if obj is not None and obj.type == 'LIGHT' and obj.data.type == 'SUN':
        return obj
    for candidate in context.scene.objects:
        if candidate.type == 'LIGHT' and candidate.data.type == 'SUN' and candidate.visible_get():
            return candidate
    return None


def resolve_light(context, source, direction, view_matrix):
    """Unit world direction towards the light as float32 numbers, or a problem string."""
    if source == 'VIEW':
        light = eye_direction(view_matrix)
    elif source == 'SUN':
        lamp = sun_lamp(context)
        if lamp is None:
            return None, "The light is the Sun lamp, but the scene has none"
        # A sun shines along its local -Z: the light is towards +Z.
        light = np.array(lamp.matrix_world.col[2][:3], dtype=np.float64)
    else:
        light = np.array(direction, dtype=np.float64)
    length = np.linalg.norm(light)
    if not np.isfinite(length) or length < 1e-9:
        return None, "The light direction is zero"
    return (light / length).astype(np.float32), None


def frame_shaded(context, area, size):
    """A Second View split off ``area``'s viewport: framed on the active object (or on every visible
    mesh without one), with no copy of the sidebar. ``size`` is its main region's (width, height)."""
    obj = context.active_object
    objects = [obj] if obj is not None and obj.type == 'MESH' else \
        [o for o in context.scene.objects if o.type == 'MESH' and o.visible_get()]
    framing.frame(area.spaces.active, framing.world_corners(objects), size)
    framing.close_sidebar(area)
