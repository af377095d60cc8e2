# SPDX-License-Identifier: GPL-3.0-or-later
"""Annotate Drawing: the drawing as a reference image, a 2D camera, a 3D checking view (thesis §3.4).

The drawing is Blender's front view (model.world_matrix): it stands in the
world xz plane, image up +z, its bottom edge on the floor, ``pixel_size``
world units per pixel (native view.h), and the model stands in front of it
facing -y. Following Blender's reference-image convention the drawing is an
Empty of type IMAGE, drawn behind the model and only in views aligned with
its axis (so the checking view is not cluttered). The camera looks along +y,
orthographic, framing the image exactly (render resolution = the image's
pixels), so a render of the camera view lines up pixel for pixel with the
drawing, as does Blender's own front view (numpad 1). In a window, the 3D
viewport is split: the left half looks through the camera (the 2D work),
the right half is a perspective view framed on the model for checking.
Objects that stand over the drawing in the camera's view (the startup cube)
are hidden, not deleted (Alt+H shows them). Middle mouse in the work view
pans, as Shift+middle mouse does, instead of rotating out of the camera.
"""

import os

import bpy
import numpy as np
from mathutils import Euler, Matrix

from ..utils import framing
from . import model

UNDERLAY_NAME = "Depict Drawing"
CAMERA_NAME = "Depict Camera"
CAMERA_DISTANCE = 10.0  # world units in front of the drawing plane; the model's depth stays well within


def load_image(path):
    """(image, None) or (None, message). Checks that the pixels really load."""
    if not path:
        return None, "No image file given"
    if not os.path.isfile(path):
        return None, f"Image '{path}' not found"
    try:
        image = bpy.data.images.load(path, check_existing=True)
    except RuntimeError as error:
        return None, f"Image '{path}' failed to load ({error})"
    if image.size[0] == 0 or image.size[1] == 0:
        bpy.data.images.remove(image)
        return None, f"Image '{path}' failed to load (not an image Blender can read)"
    return image, None


def _link(scene, obj):
    coll = scene.collection
    if obj.name not in coll.objects:
        coll.objects.link(obj)


def set_up(context, image, keep_size=False, size=4.0):
    """Point the scene's drawing at image; make or update the underlay and camera.

    keep_size: keep the model's pixel_size (a loaded JSON fixes it); else the
    larger image side becomes ``size`` world units wide. An old scene is
    converted to the upright frame first (annotate.api.set_up_drawing).
    """
    scene = context.scene
    s = model.settings(scene)
    w, h = image.size
    s.image = image
    if not s.image_path:
        s.image_path = image.filepath
    if not keep_size or (s.width, s.height) != (w, h):
        s.width, s.height = w, h
    if not keep_size:
        s["_pixel_size"] = float(size) / max(w, h)
    return place(scene)


def place(scene):
    """Put the underlay and the drawing's camera where the model frame puts the drawing."""
    s = model.settings(scene)
    extent = max(s.width, s.height) * model.double(s, "pixel_size")
    M = Matrix(model.world_matrix(scene).tolist())
    underlay = s.underlay if s.underlay is not None and s.underlay.name in bpy.data.objects else None
    if underlay is None:
        underlay = bpy.data.objects.new(UNDERLAY_NAME, None)
        s.underlay = underlay
    _link(scene, underlay)
    underlay.empty_display_type = 'IMAGE'
    if s.image is not None:
        underlay.data = s.image
    underlay.empty_display_size = extent
    underlay.empty_image_offset = (-0.5, -0.5)
    underlay.matrix_world = M  # the image's plane is the model frame's xy plane
    underlay.empty_image_depth = 'BACK'
    underlay.show_empty_image_only_axis_aligned = True
    underlay.use_empty_image_alpha = True
    underlay.color[3] = 0.6
    underlay.hide_select = True
    underlay.hide_render = True

    cam = scene.objects.get(CAMERA_NAME)
    if cam is None or cam.type != 'CAMERA':
        cam = bpy.data.objects.new(CAMERA_NAME, bpy.data.cameras.new(CAMERA_NAME))
    _link(scene, cam)
    cam.data.type = 'ORTHO'
    cam.data.ortho_scale = extent
    cam.data.clip_end = 2 * CAMERA_DISTANCE
    cam.data.sensor_fit = 'AUTO'
    # In the model frame the camera looks down -z with up +y: in the world along +y, up +z.
    cam.matrix_world = M @ Matrix.Translation((0.0, 0.0, CAMERA_DISTANCE))
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = s.width, s.height
    scene.render.resolution_percentage = 100
    return underlay, cam


_alpha_cache = {}


def alpha_mask(image):
    """The image's alpha channel as float32 (height, width), row 0 its top row, or None when it has no
    transparency (every pixel at least half opaque). Cached per image and size."""
    if image is None or image.channels < 4 or not image.size[0] or not image.size[1]:
        return None
    key = (image.name_full if hasattr(image, "name_full") else image.name, tuple(image.size), image.filepath)
    if key not in _alpha_cache:
        w, h = image.size
        pixels = np.empty(w * h * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        alpha = np.ascontiguousarray(pixels[3::4].reshape(h, w)[::-1])  # Blender's rows go bottom up
        _alpha_cache.clear()
        _alpha_cache[key] = alpha if alpha.min() < 0.5 else None
    return _alpha_cache[key]


def model_objects(scene):
    """The objects Depict made for the drawing: the parts (and what else is in the model's
    collection), the one surface, the underlay and the camera."""
    s = model.settings(scene)
    found = set(s.collection.objects) if s.collection is not None else set()
    found.update(obj for obj in (s.surface, s.underlay, scene.objects.get(CAMERA_NAME)) if obj is not None)
    return found


def hide_covering(scene):
    """Hide (in the view layer, as H does) the other objects that stand over the drawing in its
    camera's view, such as the startup cube; returns their names."""
    s = model.settings(scene)
    half = 0.5 * np.array([s.width, s.height]) * model.double(s, "pixel_size")
    covering = framing.covering(scene, model_objects(scene), lambda W: model.to_model(scene, W),
                                (-half, half), CAMERA_DISTANCE)
    for obj in covering:
        obj.hide_set(True)
    return [obj.name for obj in covering]


def frame_model(scene, space, size, covered=0):
    """Point a perspective view at the model's parts, or at the drawing while there are none
    (``covered``: the pixels its sidebar hides, framing.frame)."""
    parts = [obj for obj in model.part_objects(scene).values() if obj.visible_get()]
    if parts:
        corners = framing.world_corners(parts)
    else:
        s = model.settings(scene)
        half = 0.5 * np.array([s.width, s.height]) * model.double(s, "pixel_size")
        corners = model.to_world(scene, [(x, y, 0.0) for x in (-half[0], half[0]) for y in (-half[1], half[1])])
    framing.frame(space, corners, size, covered=covered)


def set_up_views(context):
    """In a window: left half through the camera, right half a perspective checking view framed on
    the model. A new split leaves the sidebar in the checking half only.

    Returns the checking area, or None without a window (background mode).
    """
    screen = getattr(context, "screen", None)
    window = getattr(context, "window", None)
    if screen is None or window is None:
        return None
    areas = [a for a in screen.areas if a.type == 'VIEW_3D']
    if not areas:
        return None
    area = max(areas, key=lambda a: a.width * a.height)
    before = set(screen.areas)
    # A second 3D viewport beside the work area (ours from an earlier run, or the user's) is reused.
    beside = [a for a in areas if a != area and a.y == area.y and a.height == area.height]
    if beside:
        checking = beside[0]
        if checking.x < area.x:
            area, checking = checking, area
        size = (checking.width, checking.height)
    else:
        size = (area.width // 2, area.height)
        region = next(r for r in area.regions if r.type == 'WINDOW')
        try:
            with context.temp_override(window=window, area=area, region=region):
                bpy.ops.screen.area_split(direction='VERTICAL', factor=0.5)
        except RuntimeError:  # e.g. a maximised (temporary) screen cannot be split
            return None
        new = [a for a in screen.areas if a not in before]
        if not new:
            return None
        # The areas' sizes are laid out at the next redraw; the new half is the left one.
        area, checking = new[0], area
        framing.close_sidebar(area)
    work = area.spaces.active
    work.region_3d.view_perspective = 'CAMERA'
    check = checking.spaces.active
    check.region_3d.view_rotation = Euler((1.25, 0.0, -0.6)).to_quaternion()  # front left, a little above
    frame_model(context.scene, check, size, framing.sidebar_width(checking, context.preferences))
    check.overlay.show_floor = False
    return checking


def in_work_view(context):
    """True in a 3D viewport that looks through the drawing's camera."""
    rv3d = getattr(context, "region_data", None)
    camera = context.scene.camera if context.scene is not None else None
    return rv3d is not None and rv3d.view_perspective == 'CAMERA' and camera is not None \
        and camera.name == CAMERA_NAME
