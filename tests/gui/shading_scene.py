# SPDX-License-Identifier: GPL-3.0-or-later
"""What the shading GUI tests share (test_shading_stroke.py, test_shading_preview.py): the scene
(one mesh, the Shading Edit display on, a brush, a maximised axis view), a stroke dragged with
the modal brush, and the screenshot's grey and the mesh's positions they check."""

import bpy
import numpy as np

from gui_harness import bind_key, check, enable_addon, override, window

START_KEY = 'F18'  # starts depict.shading_draw (unbound in Blender's default keymap)


def setup_scene(add_mesh, view_axis, name=None, **brush):
    """Enable the add-on, bind START_KEY to the modal brush, replace every mesh by the one
    ``add_mesh()`` adds (an operator call; named ``name``), turn the Shading Edit display on
    with ``brush`` (Scene.depict_shading settings, pressure off), and look at it maximised along
    ``view_axis``. The scene is the first undo step. Returns the mesh object."""
    enable_addon()
    bind_key("depict.shading_draw", START_KEY)
    for obj in list(bpy.data.objects):
        if obj.type == 'MESH':
            bpy.data.objects.remove(obj)
    with override():
        add_mesh()
    obj = bpy.context.active_object
    if name is not None:
        obj.name = name
    settings = bpy.context.scene.depict_shading
    settings.display = True
    settings.pressure_width = False
    for name, value in brush.items():
        setattr(settings, name, value)
    with override():
        bpy.ops.screen.screen_full_area()
    with override():
        bpy.ops.view3d.view_axis(type=view_axis)
        bpy.ops.view3d.view_selected()
        bpy.ops.ed.undo_push(message="GUI test scene")
    return obj


def draw_stroke(mouse, line, release=True):
    """Drag the left button through region pixels ``line`` (the brush already running)."""
    yield from mouse.move_to(line[0], steps=2)
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    for p in line[1:]:
        yield from mouse.move_to(p, steps=1)
    if release:
        yield from mouse.event('LEFTMOUSE', 'RELEASE')


def grey_at(path, window_points):
    """Mean RGB of the screenshot at window pixels (x, y), origin bottom left."""
    image = bpy.data.images.load(path)
    try:
        w, h = image.size
        pixels = np.empty(w * h * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        pixels = pixels.reshape(h, w, 4)
        check((w, h) == (window().width, window().height), f"screenshot is the whole window ({w} x {h})")
        xy = np.round(np.asarray(window_points)).astype(int)
        return pixels[xy[:, 1], xy[:, 0], :3].mean(axis=1)
    finally:
        bpy.data.images.remove(image)


def positions(mesh):
    V = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", V)
    return V.reshape(-1, 3)
