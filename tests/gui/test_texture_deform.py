# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test of the texture tools (texture/tools/) in a real Blender 3.4 window.

Run through tests/gui/run_gui_test.sh (fresh user resources, the staged
add-on, Xvfb), with tests/gui/gui_harness.py: a timer steps a generator;
events come from Window.event_simulate.

Scenario (a flat, rotated grid seen from the top, a picture added through
depict.add_texture at the view centre; every UV below is read from the
mesh's UV map at the surface point Blender's own ray cast through a pixel
hits, independently of Depict's picking):
  1. Deform toolbar tool: press on a pixel, drag in steps, release. The UV
     at the release pixel is the UV that was under the press pixel (the
     texture feature moved there); one pin. Ctrl+Z removes it, the UVs are
     back. A drag cancelled with Esc changes nothing.
  2. Two drags make two pins; a click on the first selects it, X removes
     it and leaves the second. A click that selects a pin is no undo step:
     after a drag and a selecting click, one Ctrl+Z undoes the drag.
  3. F resizes the radius widget (Esc restores it, a click confirms).
     With it, a drag leaves the texture outside the circle where it was;
     Ctrl+Z takes the pin and its ring away.
  4. Glue toolbar tool: a stroke glues triangles; a drag beside them leaves
     the glued texture where it was. Ctrl+drag erases part of the glue, X
     removes the record (the texture there follows the pin beside it),
     Ctrl+Z brings it back. Hovering with the Glue and Blend tools draws the
     brush circle at the cursor (screenshot pixels compared with the mouse
     elsewhere), as the Deform tool draws its radius widget (step 3); with
     Ctrl held before a press it is drawn in the inverted brush's colour.
  5. Place (spare key F13): move the mouse, click: the feature under the
     start pixel is under the end pixel. Then R, 90, S, 2, Enter: the
     texture turned a quarter turn and doubled, and the redo stack's last
     operator is depict.transform_texture with that rotation and scale.
     The Place tool's Two Points method: a click on a first pixel, then on
     a second, puts the middle of the image's left edge (UV (0, 0.5)) under
     the first and of its right edge under the second; the redo stack's
     last operator is depict.place_texture; Ctrl+Z undoes it. The same
     clicks after depict.place_texture invoked without points (F3).
Set-up checks: Add Texture in Solid shading (colour: Material) turns the
colour to Texture, with the new image node and UV map active; the Blend
tool's hover circle (step 4) has the automatic radius, 0.08 of the
texture's on-screen diagonal measured here from the UV map.
  6. Blend toolbar tool: a drag lowers the mask's alpha under the stroke,
     and not far from it; Ctrl+Z gives it back.
  7. A pin that pulls the texture far: the layer counts its flipped
     triangles, and exactly when there are some the viewport shows pixels
     newly tinted in the fold colour.
  8. Invoked in the Properties editor, every tool is cancelled (with a
     warning) and changes nothing.

Screenshots in --out: texture_tool_before.png, texture_tool_dragging.png,
texture_tool_deform.png, texture_tool_pins.png, texture_tool_radius.png,
texture_tool_hover_radius.png, texture_tool_glue.png, texture_tool_hover_glue.png,
texture_tool_hover_blend.png,
texture_tool_place.png, texture_tool_place_redo.png, texture_tool_two_points.png,
texture_tool_two_points_placed.png, texture_tool_blend.png, texture_tool_folds.png.
"""

import os
import sys
import tempfile

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gui_harness import (Mouse, check, enable_addon, largest_view3d, override, phase, run,  # noqa: E402
                         screenshot, set_tool, uv_at_point, window)

PLACE_KEY = 'F13'          # the add-on's spare key for depict.texture_place
SETTLE = 0.25
DRAG_STEPS = 4
UV_TOLERANCE = 2e-3        # UV units: float32 UV maps, integer event pixels
WATCHDOG_SECONDS = 480
MESH_NAME = "Canvas"
view3d = largest_view3d


class TextureMouse(Mouse):
    """The harness's mouse, with fewer steps per move and a drag that can end in a key."""

    def move_to(self, target, steps=2):
        yield from super().move_to(target, steps)

    def drag(self, start, end, steps=DRAG_STEPS, finish='RELEASE'):
        yield from self.move_to(start)
        yield from self.event('LEFTMOUSE', 'PRESS')
        yield from self.move_to(end, steps)
        if finish == 'RELEASE':
            yield from self.event('LEFTMOUSE', 'RELEASE')
        else:
            yield from self.press(finish)
            yield from self.event('LEFTMOUSE', 'RELEASE')


# --- reading the UV map at a pixel, through Blender's own ray cast ------------------

def obj():
    return bpy.data.objects[MESH_NAME]


def layer():
    return obj().data.depict_texture.layers[0]


def surface_hit(pixel):
    """(polygon index, local location) where Blender's scene ray cast through the pixel lands."""
    _, region, rv3d = view3d()
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, pixel)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, pixel)
    hit, location, _normal, index, hit_obj, _matrix = bpy.context.scene.ray_cast(
        bpy.context.evaluated_depsgraph_get(), origin, direction)
    check(hit and hit_obj.name == MESH_NAME, f"pixel {tuple(pixel)} is on {MESH_NAME}")
    return index, obj().matrix_world.inverted() @ location


def uv_at_pixel(pixel):
    """The layer's UV map interpolated at the surface point under the pixel."""
    polygon, p = surface_hit(pixel)
    return uv_at_point(obj().data, layer().uv_map, polygon, p)


def mask_alpha(uv):
    mask = layer().mask
    w, h = mask.size
    pixels = np.empty(w * h * 4, dtype=np.float32)
    mask.pixels.foreach_get(pixels)
    x = min(w - 1, max(0, int(uv[0] * w)))
    y = min(h - 1, max(0, int(uv[1] * h)))
    return float(pixels.reshape(h, w, 4)[y, x, 3])


def read_screenshot(path):
    """A screenshot's RGB (height, width, 3), row 0 at the bottom as in window coordinates."""
    image = bpy.data.images.load(path)
    w, h = image.size
    pixels = np.empty(w * h * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    return pixels.reshape(h, w, 4)[..., :3]


BRUSH_RGB = (1.0, 1.0, 1.0)          # draw.BRUSH_COLOR
ERASE_RGB = (1.0, 0.4, 0.3)          # draw.ERASE_COLOR: the inverted brush (Ctrl held)
RADIUS_RGB = (0.25, 0.8, 1.0)        # draw.RADIUS_COLOR


def check_circle_drawn(hovering, away, centre, radius, rgb=BRUSH_RGB):
    """Between a screenshot with the mouse hovering at ``centre`` (window pixels) and one with it
    elsewhere, pixels changed on the circle all around the cursor, in the circle's colour ``rgb``
    (alpha-blended: within 0.25), and nothing changed near the cursor inside the circle."""
    changed = np.abs(hovering - away).max(axis=2) > 0.02
    cx, cy = centre
    angles = np.linspace(0.0, 2.0 * np.pi, 36, endpoint=False)
    on_circle = 0
    colour_error = []
    for a in angles:
        x, y = int(round(cx + radius * np.cos(a))), int(round(cy + radius * np.sin(a)))
        window = (slice(y - 2, y + 3), slice(x - 2, x + 3))
        if changed[window].any():
            on_circle += 1
            colour_error.append(np.abs(hovering[window][changed[window]] - rgb).max(axis=1).min())
    check(on_circle >= 0.9 * angles.size,
          f"the circle of {radius:.0f} px is drawn around the hovering cursor ({on_circle} of "
          f"{angles.size} points on it changed)")
    error = float(np.median(colour_error))
    check(error < 0.25, f"in its colour {rgb} (median difference {error:.2f})")
    inner = changed[cy - 5:cy + 6, cx - 5:cx + 6]
    check(not inner.any(), "the texture under the cursor is not covered")


def image_screen_diagonal():
    """Diagonal (region pixels) of the screen box of the vertices whose UV shows the image."""
    mesh = obj().data
    uv = np.empty(2 * len(mesh.loops), dtype=np.float32)
    mesh.uv_layers[layer().uv_map].data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 2)
    loop_vertex = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loop_vertex)
    shown = np.unique(loop_vertex[np.all((uv >= 0.0) & (uv <= 1.0), axis=1)])
    _, region, rv3d = view3d()
    M = obj().matrix_world
    screen = np.array([view3d_utils.location_3d_to_region_2d(region, rv3d, M @ mesh.vertices[int(v)].co)
                       for v in shown])
    return float(np.linalg.norm(np.ptp(screen, axis=0)))


def uv_distance(a, b):
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)))


# --- scenario ---------------------------------------------------------------------

def write_picture(path):
    """A 64 x 64 checkerboard with a red disc in the middle (alpha 1)."""
    n = 64
    y, x = np.mgrid[0:n, 0:n]
    color = np.ones((n, n, 4), dtype=np.float32)
    checker = ((x // 8 + y // 8) % 2).astype(np.float32)
    color[..., 0] = color[..., 1] = color[..., 2] = 0.25 + 0.6 * checker
    disc = (x - 31.5) ** 2 + (y - 31.5) ** 2 < 8.0 ** 2
    color[disc] = (0.9, 0.1, 0.05, 1.0)
    image = bpy.data.images.new("gui_picture", n, n, alpha=True)
    image.pixels.foreach_set(color.ravel())
    image.filepath_raw = path
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    return path


def check_last_operator(idname):
    """The tool's drag is the redo stack's last operator (F9 names it; its settings are in the tool
    settings header)."""
    operators = bpy.context.window_manager.operators
    last = operators[-1].bl_idname if len(operators) else None
    check(last == idname, f"the drag is the last operator, {idname} ({last})")


def setup_scene():
    enable_addon()
    keymaps = bpy.context.window_manager.keyconfigs.addon.keymaps
    check(any(item.idname == "depict.texture_place" and item.type == PLACE_KEY
              for item in keymaps["3D View"].keymap_items), f"the add-on binds {PLACE_KEY} to depict.texture_place")

    for o in list(bpy.data.objects):
        if o.type == 'MESH':
            bpy.data.objects.remove(o)
    with override():
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=24, y_subdivisions=24, size=2.0)
    canvas = bpy.context.active_object
    canvas.name = MESH_NAME
    # Solid shading shows the active UV map: without the grid's own, that is the texture's.
    while len(canvas.data.uv_layers):
        canvas.data.uv_layers.remove(canvas.data.uv_layers[0])
    canvas.location = (0.2, -0.1, 0.0)
    canvas.rotation_euler = (0.0, 0.0, 0.3)
    with override():
        bpy.ops.screen.screen_full_area()
    area, region, rv3d = view3d()
    with override():
        bpy.ops.view3d.view_axis(type='TOP')
        bpy.ops.view3d.view_selected()
    area.spaces.active.overlay.show_floor = False

    picture = write_picture(os.path.join(tempfile.mkdtemp(prefix="depict_gui_"), "picture.png"))
    centre = (region.width // 2, region.height // 2)
    shading = area.spaces.active.shading
    shading.type, shading.color_type = 'SOLID', 'MATERIAL'
    with override():
        result = bpy.ops.depict.add_texture(filepath=picture, location=centre, height=1.0)
    check(result == {'FINISHED'} and len(canvas.data.depict_texture.layers) == 1,
          "depict.add_texture puts the picture on the grid")
    nodes = canvas.data.depict_texture.material.node_tree.nodes
    check(shading.color_type == 'TEXTURE', "Add Texture in Solid shading turns its colour to Texture")
    check(nodes.active is not None and nodes.active.type == 'TEX_IMAGE' and nodes.active.image == layer().image,
          "with the picture's image node active (what Solid shading shows)")
    check(canvas.data.uv_layers.active.name == layer().uv_map, "through the texture's UV map")
    # Solid shading with the picture (Material Preview's Eevee redraws too slowly on Xvfb's
    # software GL): the workbench shows the active image node through the active UV map (the
    # texture's), without the mask. DEPICT_GUI_MATERIAL_PREVIEW=1 (for the docs' screenshots)
    # shows the real material instead, in about twice the time.
    if os.environ.get("DEPICT_GUI_MATERIAL_PREVIEW") == "1":
        shading.type = 'MATERIAL'
    else:
        shading.light = 'FLAT'
    with override():
        bpy.ops.ed.undo_push(message="GUI test scene")
    return Vector(centre)


def scenario():
    phase("Blender is up: setting up the scene")
    centre = setup_scene()
    yield SETTLE
    mouse = TextureMouse()
    press, release = centre + Vector((-40, -25)), centre + Vector((45, 30))
    uv_press, uv_release = uv_at_pixel(press), uv_at_pixel(release)
    check(uv_distance(uv_press, uv_release) > 0.05, f"press and release show different texture points "
                                                    f"({tuple(uv_press)}, {tuple(uv_release)})")
    screenshot("texture_tool_before.png")

    phase("Deform tool: drag from the press pixel to the release pixel")
    set_tool("depict.texture_deform_tool")
    yield from mouse.move_to(press)
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    yield from mouse.move_to(release, DRAG_STEPS)
    yield SETTLE
    screenshot("texture_tool_dragging.png")
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    moved = uv_at_pixel(release)
    check(uv_distance(moved, uv_press) < UV_TOLERANCE,
          f"the UV at the release pixel {tuple(moved)} is the one that was under the press pixel {tuple(uv_press)}")
    check(len(layer().pins) == 1, "the release made one pin")
    check(uv_distance(uv_at_pixel(press), uv_press) > 0.02, "the texture under the press pixel moved on")
    screenshot("texture_tool_deform.png")

    phase("Ctrl+Z undoes the pin")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(len(layer().pins) == 0, "Ctrl+Z removes the pin")
    check(uv_distance(uv_at_pixel(release), uv_release) < 1e-5, "Ctrl+Z puts the UVs back")

    phase("a drag cancelled with Esc changes nothing")
    yield from mouse.drag(press, release, finish='ESC')
    yield SETTLE
    check(len(layer().pins) == 0 and uv_distance(uv_at_pixel(release), uv_release) < 1e-5,
          "Esc during a drag leaves no pin and the UVs as they were")

    phase("two pins; click the first, X removes it")
    first_end, second_start, second_end = release, centre + Vector((40, -45)), centre + Vector((60, -70))
    yield from mouse.drag(press, first_end)
    yield from mouse.drag(second_start, second_end)
    yield SETTLE
    check(len(layer().pins) == 2, "two drags made two pins")
    second_point = tuple(layer().pins[1].texture_point)
    check(layer().active_pin == 1, "the last pin is the selected one")
    yield from mouse.move_to(first_end)
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    check(layer().active_pin == 0 and len(layer().pins) == 2, "a click on the first pin selects it")
    screenshot("texture_tool_pins.png")
    yield from mouse.press('X')
    yield SETTLE
    check(len(layer().pins) == 1 and tuple(layer().pins[0].texture_point) == second_point,
          "X removes the selected pin and leaves the other")
    check(MESH_NAME in bpy.data.objects, "X in the Deform tool does not delete the object")

    phase("a click that selects a pin is no undo step: one Ctrl+Z undoes the last drag")
    yield from mouse.drag(press, first_end)
    yield SETTLE
    check(len(layer().pins) == 2 and layer().active_pin == 1, "a third drag: two pins, the new one selected")
    yield from mouse.move_to(second_end)
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    check(layer().active_pin == 0, "a click selects the other pin")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(len(layer().pins) == 1 and tuple(layer().pins[0].texture_point) == second_point,
          "one Ctrl+Z after the selecting click undoes the drag before it")

    phase("F: the radius widget")
    radius = layer().radius
    yield from mouse.move_to(centre)
    yield from mouse.press('F')
    yield from mouse.move_to(centre + Vector((50, 0)))
    yield from mouse.press('ESC')
    yield SETTLE
    check(layer().radius == radius and not layer().use_radius, "Esc restores the radius")
    yield from mouse.move_to(centre)
    yield from mouse.press('F')
    yield from mouse.move_to(centre + Vector((-radius + 120, 0)))
    yield SETTLE
    screenshot("texture_tool_radius.png")
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    check(abs(layer().radius - 120.0) < 1.5 and layer().use_radius,
          f"moving 120 px from the circle's centre and clicking sets the radius to {layer().radius:.1f}")
    grab, outside = centre + Vector((-60, 0)), centre + Vector((90, 60))
    # Hovering, the Deform tool shows the radius widget's circle at the cursor.
    yield from mouse.move_to(centre + Vector((150, 100)))
    yield SETTLE
    away = read_screenshot(screenshot("texture_tool_hover_away.png"))
    yield from mouse.move_to(grab)
    yield SETTLE
    check_circle_drawn(read_screenshot(screenshot("texture_tool_hover_radius.png")), away, mouse.window_xy(grab),
                       layer().radius, RADIUS_RGB)
    uv_outside, uv_grab = uv_at_pixel(outside), uv_at_pixel(grab)
    yield from mouse.drag(grab, grab + Vector((0, 30)))
    yield SETTLE
    check(uv_distance(uv_at_pixel(grab + Vector((0, 30))), uv_grab) < UV_TOLERANCE, "the radius-limited drag is exact")
    check(uv_distance(uv_at_pixel(outside), uv_outside) < 1e-6,
          "outside the radius widget's circle the texture did not move")
    check(any(g.kind == 'RING' for g in layer().glues), "the pin has its radius ring")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(len(layer().pins) == 1 and not layer().glues, "Ctrl+Z removes that pin and its ring")
    layer().use_radius = False

    phase("Glue tool: glued texture stays put")
    set_tool("depict.texture_glue_tool")
    glued = centre + Vector((0, -45))
    uv_glued = uv_at_pixel(glued)
    yield from mouse.drag(centre + Vector((-70, -45)), centre + Vector((70, -45)))
    yield SETTLE
    check(len(layer().glues) == 1 and layer().glues[0].kind == 'BRUSH' and len(layer().glues[0]["faces"]) > 0,
          f"the stroke glued {len(layer().glues[0]['faces']) if layer().glues else 0} triangles")
    check_last_operator("DEPICT_OT_texture_glue")
    pins = len(layer().pins)  # a pin whose triangle is all glued is absorbed by the glue
    set_tool("depict.texture_deform_tool")
    yield from mouse.drag(centre + Vector((-10, 25)), centre + Vector((-10, 60)))
    yield SETTLE
    check(len(layer().pins) == pins + 1, "a drag beside the glue made a pin")
    check_last_operator("DEPICT_OT_texture_deform")
    check(uv_distance(uv_at_pixel(glued), uv_glued) < 1e-6, "the glued texture did not move")
    screenshot("texture_tool_glue.png")

    phase("Glue tool: Ctrl+drag erases glue, X removes the record, Ctrl+Z brings it back")
    set_tool("depict.texture_glue_tool")
    faces = len(layer().glues[0]["faces"])
    yield from mouse.move_to(centre + Vector((-12, -45)))
    yield from mouse.event('LEFTMOUSE', 'PRESS', ctrl=True)
    yield from mouse.move_to(centre + Vector((12, -45)), DRAG_STEPS)
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    check(len(layer().glues) == 1 and 0 < len(layer().glues[0]["faces"]) < faces,
          f"Ctrl+drag erased glue: {faces} -> {len(layer().glues[0]['faces'])} glued triangles")
    uv_erased = uv_at_pixel(glued)
    yield from mouse.press('X')
    yield SETTLE
    check(len(layer().glues) == 0 and MESH_NAME in bpy.data.objects, "X removes the selected glue record")
    check(uv_distance(uv_at_pixel(glued), uv_glued) > 1e-4,
          "without the glue the texture there follows the pin beside it")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(len(layer().glues) == 1 and uv_distance(uv_at_pixel(glued), uv_erased) < 1e-6,
          "Ctrl+Z brings the glue record and the texture back")

    phase("Glue and Blend tools: the brush circle follows the hovering mouse")
    blend_radius = 0.08 * image_screen_diagonal()  # Auto Radius (the default)
    check(10.0 < blend_radius < 40.0, f"the automatic airbrush radius {blend_radius:.1f} px is a fraction of the "
                                      "texture on screen")
    for tool, radius, name in (("depict.texture_glue_tool", 25.0, "texture_tool_hover_glue.png"),
                               ("depict.texture_blend_tool", blend_radius, "texture_tool_hover_blend.png")):
        set_tool(tool)
        here, elsewhere = centre + Vector((-30, 35)), centre + Vector((90, -80))
        yield from mouse.move_to(elsewhere)
        yield SETTLE
        away = read_screenshot(screenshot("texture_tool_hover_away.png"))
        yield from mouse.move_to(here)
        yield SETTLE
        hovering = read_screenshot(screenshot(name))
        check_circle_drawn(hovering, away, mouse.window_xy(here), radius)
        # Ctrl held before any press: the hovering circle shows the inverted brush, and goes
        # back when Ctrl is released.
        yield from mouse.move_to(elsewhere)
        yield from mouse.event('LEFT_CTRL', 'PRESS')
        yield from mouse.move_to(here)
        yield SETTLE
        inverted = read_screenshot(screenshot(name.replace(".png", "_ctrl.png")))
        check_circle_drawn(inverted, away, mouse.window_xy(here), radius, ERASE_RGB)
        yield from mouse.event('LEFT_CTRL', 'RELEASE')
        yield from mouse.move_to(here + Vector((1, 0)))
        yield SETTLE
        released = read_screenshot(screenshot("texture_tool_hover_released.png"))
        check_circle_drawn(released, away, mouse.window_xy(here + Vector((1, 0))), radius)

    phase("Place (spare key): the texture slides with the mouse")
    start, end = centre + Vector((-20, 40)), centre + Vector((25, 55))
    uv_start = uv_at_pixel(start)
    yield from mouse.move_to(start)
    yield from mouse.press(PLACE_KEY)
    yield from mouse.move_to(end, DRAG_STEPS)
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    placed = uv_at_pixel(end)
    check(uv_distance(placed, uv_start) < UV_TOLERANCE,
          f"after Place the UV at the end pixel {tuple(placed)} is the one under the start pixel {tuple(uv_start)}")
    screenshot("texture_tool_place.png")

    phase("Place: R, typed 90, S, typed 2, Enter")
    a, b = centre + Vector((-30, 20)), centre + Vector((40, -10))
    d_before = uv_at_pixel(a) - uv_at_pixel(b)
    yield from mouse.press(PLACE_KEY)
    for key in ('R', 'NINE', 'ZERO', 'S', 'TWO', 'RET'):
        yield from mouse.press(key)
    yield SETTLE
    # The whole texture state moved by one similarity: the image turned a quarter turn counter-clockwise
    # and grew twice, so texture coordinates changed by the inverse (square image: UV = image units).
    d_after = uv_at_pixel(a) - uv_at_pixel(b)
    expected = 0.5 * np.array([d_before[1], -d_before[0]])
    check(uv_distance(d_after, expected) < 1e-4,
          f"R 90, S 2: UV differences turned by -90 degrees and halved ({tuple(d_after)} vs {tuple(expected)})")
    operators = bpy.context.window_manager.operators
    check(len(operators) and operators[-1].bl_idname == "DEPICT_OT_transform_texture",
          "Place ends as Transform Texture, the redo stack's last operator (F9 edits it)")
    placed = operators[-1].properties
    check(abs(placed.rotate - np.pi / 2) < 1e-4 and abs(placed.scale - 2.0) < 1e-4,
          f"with the typed rotation and scale ({placed.rotate:.4f}, {placed.scale:.4f})")
    area, _region, _ = largest_view3d()
    check(any(r.type == 'HUD' for r in area.regions), "and its Adjust Last Operation panel")
    screenshot("texture_tool_place_redo.png")

    phase("Place tool, Two Points: click the first point, then the second")
    set_tool("depict.texture_place_tool")
    bpy.context.scene.depict_texture_tools.place_method = 'TWO_POINTS'
    first, second = centre + Vector((-50, 10)), centre + Vector((40, 35))
    uv_before = uv_at_pixel(first)
    yield from mouse.move_to(first)
    yield from mouse.press('LEFTMOUSE')
    yield from mouse.move_to(second + Vector((-20, 10)), DRAG_STEPS)
    yield SETTLE
    screenshot("texture_tool_two_points.png")
    check(len(bpy.context.window_manager.operators) and
          bpy.context.window_manager.operators[-1].bl_idname == "DEPICT_OT_transform_texture",
          "between the clicks nothing is applied yet (the last operator is still the previous placement)")
    yield from mouse.move_to(second, 2)
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    for pixel, expected in ((first, (0.0, 0.5)), (second, (1.0, 0.5))):
        got = uv_at_pixel(pixel)
        check(uv_distance(got, expected) < UV_TOLERANCE,
              f"after two-point placement the UV at {tuple(pixel)} is {tuple(got)}, expected {expected}")
    operators = bpy.context.window_manager.operators
    check(operators[-1].bl_idname == "DEPICT_OT_place_texture",
          "two-point placement ends as Place Texture (Two Points), the redo stack's last operator")
    screenshot("texture_tool_two_points_placed.png")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(uv_distance(uv_at_pixel(first), uv_before) < 1e-5, "Ctrl+Z undoes the two-point placement")
    bpy.context.scene.depict_texture_tools.place_method = 'DRAG'

    phase("Place Texture (Two Points) without its points (F3): the same two clicks")
    yield from mouse.move_to(second)
    with override():
        bpy.ops.depict.place_texture('INVOKE_DEFAULT')
    yield from mouse.move_to(first)
    yield from mouse.press('LEFTMOUSE')
    yield from mouse.move_to(second, DRAG_STEPS)
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    check(uv_distance(uv_at_pixel(first), (0.0, 0.5)) < UV_TOLERANCE
          and uv_distance(uv_at_pixel(second), (1.0, 0.5)) < UV_TOLERANCE,
          "invoked without points, the operator takes the two clicks")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(uv_distance(uv_at_pixel(first), uv_before) < 1e-5, "and Ctrl+Z undoes it")

    phase("Blend tool: the airbrush lowers alpha under the stroke")
    set_tool("depict.texture_blend_tool")
    a, b = centre + Vector((10, 20)), centre + Vector((70, 20))
    middle = uv_at_pixel(centre + Vector((40, 20)))
    far = uv_at_pixel(centre + Vector((60, -40)))
    check(mask_alpha(middle) == 1.0 and mask_alpha(far) == 1.0, "the mask is opaque before")
    yield from mouse.drag(a, b)
    yield SETTLE
    check(mask_alpha(middle) < 0.9, f"alpha under the stroke dropped to {mask_alpha(middle):.3f}")
    check(mask_alpha(far) == 1.0, "alpha far from the stroke is unchanged")
    check_last_operator("DEPICT_OT_texture_blend")
    screenshot("texture_tool_blend.png")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(mask_alpha(middle) == 1.0, "Ctrl+Z gives the alpha back")

    phase("folds: flipped texture triangles are tinted while a texture tool is active")
    set_tool("depict.texture_deform_tool")
    here = centre + Vector((10, 5))
    polygon, p = surface_hit(here)
    pull = uv_at_pixel(here) + np.array([0.8, 0.0])  # a pin that pulls the texture far over the surface
    before = read_screenshot(screenshot("texture_tool_folds_before.png"))
    obj().data.calc_loop_triangles()
    with override():
        face = next(t for t in obj().data.loop_triangles if t.polygon_index == polygon).index
        result = bpy.ops.depict.add_pin(face=face, use_texture_point=True, texture_point=tuple(pull))
    yield SETTLE
    folded = read_screenshot(screenshot("texture_tool_folds.png"))
    flipped = layer().flipped_triangles
    tinted = int(((folded[..., 0] > 0.55) & (folded[..., 1] < 0.35) & (folded[..., 2] > 0.45)
                  & (np.abs(folded - before).max(axis=2) > 0.05)).sum())
    check(result == {'FINISHED'}, "a pin pulls the texture far")
    check((tinted > 20) == (flipped > 0),
          f"{flipped} flipped triangles counted, {tinted} pixels newly tinted in the fold colour")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE

    phase("outside a 3D viewport the tools warn and do nothing")
    with override():
        bpy.ops.screen.back_to_previous()
    yield SETTLE
    area = next(a for a in window().screen.areas if a.type == 'PROPERTIES')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    pins = len(layer().pins)
    for name in ("texture_place", "texture_deform", "texture_glue", "texture_blend", "texture_radius"):
        with bpy.context.temp_override(window=window(), area=area, region=region):
            result = getattr(bpy.ops.depict, name)('INVOKE_DEFAULT')
        check(result == {'CANCELLED'}, f"depict.{name} invoked in the Properties editor is cancelled")
    check(len(layer().pins) == pins, "and changes nothing")


# --- driver -------------------------------------------------------------------------

run(scenario(), "texture tools", WATCHDOG_SECONDS)
