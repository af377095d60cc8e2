# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test: a texture added in Solid shading shows, on a real mesh that
has a UV map of its own (Blender 3.4 window under Xvfb, tests/gui/run_gui_test.sh).

The cow of tests/real_data.py (a scan from libcgal-demo's data) gets a UV map
of its own, made active, and the viewport is in Solid shading coloured by
Material, as a user's would be. depict.add_texture at the view centre, with
its default height, must then show the picture there: the viewport colour
turns to Texture, and the screenshot's pixels at the view centre are the
picture's red disc (they were not before). The disc (half the picture's
height) covers a sensible part of the view: between 3% and 40% of its height.

Screenshots in --out: texture_visible_before.png, texture_visible_after.png.
"""

import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import real_data  # noqa: E402
from gui_harness import check, enable_addon, finish, largest_view3d, override, phase, run, screenshot  # noqa: E402

SETTLE = 0.5
WATCHDOG_SECONDS = 180


def write_picture(path):
    """A grey 64 x 64 picture with a red disc of half its height in the middle."""
    n = 64
    y, x = np.mgrid[0:n, 0:n]
    color = np.full((n, n, 4), 0.5, dtype=np.float32)
    color[..., 3] = 1.0
    color[(x - 31.5) ** 2 + (y - 31.5) ** 2 < 16.0 ** 2] = (1.0, 0.0, 0.0, 1.0)
    image = bpy.data.images.new("visible_picture", n, n, alpha=True)
    image.pixels.foreach_set(color.ravel())
    image.filepath_raw = path
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return path


def read_screenshot(path):
    """RGB (height, width, 3), row 0 at the bottom as in window coordinates."""
    image = bpy.data.images.load(path)
    w, h = image.size
    pixels = np.empty(w * h * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    return pixels.reshape(h, w, 4)[..., :3]


def red(rgb):
    return (rgb[..., 0] > 0.6) & (rgb[..., 1] < 0.25) & (rgb[..., 2] < 0.25)


def scenario():
    phase("Blender is up: the cow with a UV map of its own, Solid shading coloured by Material")
    enable_addon()
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    V, F = real_data.mesh("cow")
    mesh = bpy.data.meshes.new("cow")
    mesh.from_pydata(V.tolist(), [], F.tolist())
    mesh.update()
    mesh.uv_layers.new(name="UVMap")
    mesh.uv_layers.active = mesh.uv_layers["UVMap"]
    cow = bpy.data.objects.new("cow", mesh)
    bpy.context.collection.objects.link(cow)
    bpy.context.view_layer.objects.active = cow
    cow.select_set(True)
    area, region, _rv3d = largest_view3d()
    with override():
        bpy.ops.screen.screen_full_area()
    area, region, _rv3d = largest_view3d()
    with override():
        bpy.ops.view3d.view_axis(type='FRONT')
        bpy.ops.view3d.view_selected()
    space = area.spaces.active
    space.overlay.show_floor = space.overlay.show_cursor = space.overlay.show_object_origins = False
    shading = space.shading
    shading.type, shading.light, shading.color_type = 'SOLID', 'FLAT', 'MATERIAL'
    yield SETTLE
    before = read_screenshot(screenshot("texture_visible_before.png"))

    phase("Add Texture at the view centre, default height")
    centre = (region.width // 2, region.height // 2)
    picture = write_picture(os.path.join(tempfile.mkdtemp(prefix="depict_gui_"), "picture.png"))
    with override():
        result = bpy.ops.depict.add_texture(filepath=picture, location=centre)
    check(result == {'FINISHED'}, "depict.add_texture puts the picture on the cow")
    check(shading.color_type == 'TEXTURE', "Solid shading now colours by Texture")
    check(mesh.uv_layers.active.name == mesh.depict_texture.layers[0].uv_map,
          "the texture's UV map is the active one (the cow's own stays)")
    yield SETTLE
    after = read_screenshot(screenshot("texture_visible_after.png"))
    x, y = region.x + centre[0], region.y + centre[1]
    window = (slice(y - 3, y + 4), slice(x - 3, x + 4))
    check(not red(before[window]).any() and red(after[window]).all(),
          f"the picture's red disc shows at the view centre (pixel {after[y, x].round(2).tolist()})")
    # Red pixels of the columns around the centre (the navigation gizmo's red X axis is far right).
    rows = np.flatnonzero(red(after[:, x - region.width // 4:x + region.width // 4]).any(axis=1))
    height = (rows.max() - rows.min() + 1) / region.height
    check(0.03 < height < 0.4, f"the disc is {height:.2f} of the view's height (a sensible fraction)")


if real_data.available():
    run(scenario(), "texture visible", WATCHDOG_SECONDS)
else:
    finish(0, "SKIP: texture visible GUI test: libcgal-demo's data is not installed (tools/install_deps.sh)")
