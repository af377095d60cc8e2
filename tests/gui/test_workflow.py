# SPDX-License-Identifier: GPL-3.0-or-later
"""End-to-end GUI test: one model through all three tools in one Blender 3.4 window.

Run through tests/gui/run_gui_test.sh (fresh user resources, the staged
add-on, Xvfb); the timer-driven generator and the simulated events follow
tests/gui/gui_harness.py. The thesis's workflow (drawing -> model ->
detail -> texture), on the bundled teddy bear:

  1. Annotate: depict.load_annotations (teddy_bear.json) gives the model,
     depict.annotate_drawing (the sidebar open, the startup cube in place)
     splits the viewport into the 2D work view and a checking view: the cube
     is hidden, the sidebar is in the checking view only, which frames the
     model; middle mouse pans the work view and keeps its camera. The
     Annotate tool: one simulated mouse stroke beside the bear adds a
     generalized cylinder, whose part mesh appears; it is Add Generalized
     Cylinder, the last operator, with its redo panel, and F9 opens it.
  2. Shading: the head selected, the spare key F18 starts depict.shading_draw;
     a darkening drag over the left eye socket, Enter. The head's mesh
     changed and its stroke list holds one stroke.
  3. Texture: depict.add_texture puts flower.png on the body at the work
     view's pixel over the belly (the operator stands for the file browser);
     the Deform tool drags from a press pixel to a release pixel: one pin,
     and the texture point that was under the press pixel (read through
     Blender's own ray cast and the UV map) is under the release pixel; the
     drag is the last operator.
  4. Back to the model: the Annotate tool drags the head's MOVE handle. The
     head is rebuilt and its stroke replayed on the new surface (model
     status "... replayed"), still one stroke; the textured body either
     follows or keeps its surface, and the status says which. Ctrl+Z puts
     the head, its stroke and its mesh back.

Screenshots in --out: workflow_model.png, workflow_annotate.png,
workflow_annotate_f9.png, workflow_shading.png, workflow_texture.png,
workflow_edit.png, workflow_undone.png, and for the tutorial
(docs/tutorial.md, tools/update_doc_screenshots.sh) the sidebar's Depict tab
(tutorial_panels.png), F9's popup after the Annotate stroke
(tutorial_annotate_f9.png) and both 3D views at full size:
tutorial_annotate.png, tutorial_shading.png, tutorial_texture.png,
tutorial_edit.png. Exit 0 on success, 1 on the
first failed check, 2 from the watchdog.
"""

import hashlib
import os
import sys
from pathlib import Path

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gui_harness as harness  # noqa: E402
from gui_harness import OUT, Mouse, check, last_operator, part, parts, phase, run, settings, views, window  # noqa: E402

SHADING_KEY = 'F18'
STEP = 0.04
SETTLE = 0.3
WATCHDOG_SECONDS = 240     # below the CTest timeout (300 s)
UV_TOLERANCE = 3e-3        # UV units: float32 UV maps, integer event pixels
DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"
ANNOTATE_TOOL = "depict.annotate_tool"
DEFORM_TOOL = "depict.texture_deform_tool"


def work_view():
    """(area, region, rv3d) of the 2D work view (the leftmost 3D viewport, through the camera)."""
    area = views()[0]
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return area, region, area.spaces.active.region_3d


def override():
    return harness.override(work_view)


def work_box():
    """The window box of the work view's main region (the tutorial's pictures)."""
    _, region, _ = work_view()
    return region.x, region.y, region.x + region.width, region.y + region.height


def views_box():
    """The window box of both 3D views (the tutorial's full-view pictures)."""
    boxes = [(a.x, a.y, a.x + a.width, a.y + a.height) for a in views()]
    return min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes), max(b[3] for b in boxes)


def popup_box():
    """Around the mouse: where F9's redo popup opens."""
    x, y = Mouse(work_view).window_xy(at((300, 200)))
    win = window()
    return max(0, x - 20), max(0, y - 150), min(win.width, x + 460), min(win.height, y + 30)


def work_view_area():
    return work_view()[0]


def sidebar_box():
    area = views()[-1]
    region = next(r for r in area.regions if r.type == 'UI')
    return region.x, region.y, region.x + region.width, region.y + region.height


def screenshot(name, tutorial=None, box=None, scale=1.0):
    """The window as OUT/name; with ``tutorial``, also a crop of it for the docs."""
    path = harness.screenshot(name, work_view)
    if tutorial:
        harness.save_crop(path, tutorial, box or work_box(), scale)
    return path


def set_tool(idname):
    harness.set_tool(idname, work_view)


def activate(obj):
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj


def digest(mesh):
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    loops = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loops)
    return hashlib.sha1(co.tobytes() + loops.tobytes()).hexdigest()


def loops(mesh):
    out = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", out)
    return out


def at(pixel):
    """The work view's region pixel over a drawing pixel (origin top left, y down)."""
    from depict.annotate import model
    point = model.pixels_to_world(bpy.context.scene, [pixel])[0]  # on the drawing plane
    _, region, rv3d = work_view()
    p = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(point))
    return Vector((round(p.x), round(p.y)))


def uv_at_pixel(obj, pixel):
    """obj's texture UV map interpolated where Blender's scene ray cast through a work-view pixel lands."""
    _, region, rv3d = work_view()
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, pixel)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, pixel)
    origin = origin - 1000.0 * direction  # an orthographic view's origin is mid clip range: start in front
    hit, location, _normal, polygon, hit_obj, _matrix = bpy.context.scene.ray_cast(
        bpy.context.evaluated_depsgraph_get(), origin, direction)
    check(hit and hit_obj == obj, f"pixel {tuple(pixel)} is on '{obj.name}' ({hit_obj and hit_obj.name})")
    p = obj.matrix_world.inverted() @ location
    return harness.uv_at_point(obj.data, obj.data.depict_texture.layers[0].uv_map, polygon, p)


# --- scenario ---------------------------------------------------------------------

def setup():
    harness.enable_addon()
    harness.bind_key("depict.shading_draw", SHADING_KEY)
    # The startup scene stays (its cube stands where the drawing goes), and the sidebar is open,
    # as for a user who pressed N to find the Depict tab.
    harness.largest_view3d()[0].spaces.active.show_region_ui = True
    with harness.override():
        check(bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json")) == {'FINISHED'},
              "Load Annotations: the teddy bear's model")
        check(bpy.ops.depict.annotate_drawing(filepath=str(DRAWINGS / "teddy_bear.png")) == {'FINISHED'},
              "Annotate Drawing: the work view and the checking view")


def scenario():
    phase("set up: the annotated teddy bear, two views")
    setup()
    yield SETTLE  # the split areas get their sizes at the next redraw
    check(len(views()) == 2 and work_view()[2].view_perspective == 'CAMERA',
          "the work view looks through the drawing's camera, a second view checks the model")
    cube = bpy.data.objects.get("Cube")
    check(cube is not None and cube.hide_get() and not cube.visible_get(),
          "the startup cube, which covered the drawing, is hidden, not deleted")
    check(not views()[0].spaces.active.show_region_ui and views()[-1].spaces.active.show_region_ui,
          "the split left the sidebar in the checking view only")
    harness.check_framed(views()[-1], list(parts().values()), "the checking view")
    scene = bpy.context.scene
    # The Shading Edit display: the grey on screen is the widget's rho under the demo's light.
    shading = scene.depict_shading
    shading.light_source = 'DIRECTION'
    shading.light_direction = (-0.25, -0.55, 0.8)  # in front of the drawing (-y) and above
    shading.kind, shading.mode, shading.value = 'SHADING', 'MULTIPLY', 0.3
    shading.width, shading.softness, shading.pressure_width = 14.0, 0.5, False
    for area in views():
        space = area.spaces.active
        space.shading.type, space.shading.light, space.shading.color_type = 'SOLID', 'STUDIO', 'MATERIAL'
        space.overlay.show_floor = space.overlay.show_axis_x = space.overlay.show_axis_y = False
    s = settings()
    rv3d = work_view()[2]
    zoom = rv3d.view_camera_zoom
    with override():
        bpy.ops.view3d.view_center_camera()  # the camera frame fills the work view ...
    rv3d.view_camera_zoom = 0.5 * (zoom + rv3d.view_camera_zoom)  # ... half way there: the whole drawing
    yield SETTLE

    phase("middle mouse in the work view pans and keeps the camera")
    rv3d = work_view()[2]
    offset = tuple(rv3d.view_camera_offset)
    _, region, _ = work_view()
    nav = Mouse(work_view, start=(region.width / 2, region.height / 2), step=STEP, move_steps=4)
    yield from nav.move_to((region.width / 2, region.height / 2))
    yield from nav.event('MIDDLEMOUSE', 'PRESS')
    yield from nav.move_to((region.width / 2 + 60, region.height / 2 + 30))
    yield from nav.event('MIDDLEMOUSE', 'RELEASE')
    yield SETTLE
    check(rv3d.view_perspective == 'CAMERA' and tuple(rv3d.view_camera_offset) != offset,
          f"still through the camera, panned ({offset} -> {tuple(rv3d.view_camera_offset)})")
    rv3d.view_camera_offset = offset
    yield SETTLE
    set_tool(ANNOTATE_TOOL)
    with override():
        bpy.ops.ed.undo_push(message="GUI test scene")
    yield SETTLE
    primitives = len(s.primitives)
    check(primitives == 12 and {"head", "body"} <= {o.name for o in parts().values()},
          f"the model has its 12 primitives and their parts ({sorted(o.name for o in parts().values())})")
    mouse = Mouse(work_view, step=STEP, settle=SETTLE, move_steps=3)
    # Ctrl+Wheel over the sidebar's tabs steps to the next tab (Item -> Tool -> View -> Depict: the
    # hidden cube is still the active object); Blender 3.4 has no Region.active_panel_category to set it.
    x0, y0, x1, y1 = sidebar_box()
    tabs = (x1 - 10, y1 - 80)  # on the tab strip: the panels' empty space passes events to the viewport
    for _ in range(3):
        window().event_simulate('MOUSEMOVE', 'NOTHING', x=tabs[0], y=tabs[1])
        yield STEP
        window().event_simulate('WHEELDOWNMOUSE', 'PRESS', x=tabs[0], y=tabs[1], ctrl=True)
        yield SETTLE
    screenshot("workflow_model.png", "tutorial_panels.png", sidebar_box(), 1.0)

    phase("Annotate tool: a stroke beside the bear adds a cylinder")
    before = set(parts())
    yield from mouse.stroke([at(p) for p in ((332, 300), (342, 330), (350, 360), (354, 390))])
    check(len(s.primitives) == primitives + 1 and s.primitives[-1].kind == 'CYLINDER',
          f"the stroke made a generalized cylinder ({[p.kind for p in s.primitives]})")
    new = set(parts()) - before
    check(len(new) == 1, f"and one new part ({sorted(new)})")
    stick = parts()[new.pop()]
    check(stick.type == 'MESH' and len(stick.data.polygons) > 100, f"its mesh '{stick.name}' is in the model")
    check(last_operator() == "DEPICT_OT_add_cylinder" and any(r.type == 'HUD' for r in work_view_area().regions),
          f"the stroke is Add Generalized Cylinder, the last operator, with its redo panel ({last_operator()})")
    screenshot("workflow_annotate.png", "tutorial_annotate.png", views_box())
    yield from mouse.move_to(at((300, 200)))
    yield from mouse.press('F9')
    yield SETTLE
    screenshot("workflow_annotate_f9.png", "tutorial_annotate_f9.png", popup_box(), 1.0)
    yield from mouse.move_to(at((40, 400)), 6)  # off the popup, which closes
    yield SETTLE

    phase("Shading: a darkening stroke over the head's left eye socket")
    head = part("head")
    activate(head)
    plain = digest(head.data)
    shading.display = True
    yield SETTLE
    socket = [at(p) for p in ((128, 122), (136, 114), (148, 112), (158, 118))]
    yield from mouse.move_to(socket[0])
    yield from mouse.press(SHADING_KEY)
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    for p in socket[1:]:
        yield from mouse.move_to(p, 2)
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    yield from mouse.press('RET')
    yield SETTLE
    head = part("head")
    check(len(head.depict_shading.strokes) == 1, f"the head's list holds one stroke ({len(head.depict_shading.strokes)})")
    stroked = digest(head.data)
    check(stroked != plain, "the head's mesh changed")
    screenshot("workflow_shading.png", "tutorial_shading.png", views_box())
    shading.display = False

    phase("Texture: the flower on the body, then a Deform drag")
    body = part("body")
    activate(body)
    with override():
        result = bpy.ops.depict.add_texture('EXEC_DEFAULT', True, filepath=str(DRAWINGS / "flower.png"),
                                            location=tuple(at((188, 262))), height=0.9, up=(0.0, 0.0, 1.0))
    check(result == {'FINISHED'} and len(body.data.depict_texture.layers) == 1, "Add Texture puts the flower on the body")
    for area in views():  # the workbench shows the active image node
        area.spaces.active.shading.color_type = 'TEXTURE'
    nodes = body.data.depict_texture.material.node_tree.nodes
    layer = body.data.depict_texture.layers[0]
    nodes.active = next(n for n in nodes if n.type == 'TEX_IMAGE' and n.image == layer.image)
    set_tool(DEFORM_TOOL)
    press, release = at((172, 250)), at((200, 272))
    uv_press, uv_release = uv_at_pixel(body, press), uv_at_pixel(body, release)
    check(np.linalg.norm(uv_press - uv_release) > 0.05, f"press and release show different texture points "
                                                          f"({tuple(uv_press)}, {tuple(uv_release)})")
    yield from mouse.move_to(press)
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    yield from mouse.move_to(release, 5)
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    layer = body.data.depict_texture.layers[0]
    check(len(layer.pins) == 1, "the drag left one pin")
    moved = uv_at_pixel(body, release)
    check(np.linalg.norm(moved - uv_press) < UV_TOLERANCE,
          f"the texture point under the press pixel {tuple(uv_press)} is under the release pixel {tuple(moved)}")
    check(last_operator() == "DEPICT_OT_texture_deform",
          f"the drag is Deform Texture, the last operator ({last_operator()})")
    screenshot("workflow_texture.png", "tutorial_texture.png", views_box())
    textured, body_loops = digest(body.data), loops(body.data)

    phase("Back to the model: drag the head's MOVE handle")
    set_tool(ANNOTATE_TOOL)
    head_id = next(p.id for p in s.primitives if p.name == "head")
    from depict.annotate import model
    centre_before = tuple(model.primitive_dict(next(p for p in s.primitives if p.id == head_id))["center"])
    yield from mouse.move_to(at((184, 118)))
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    yield from mouse.move_to(at((184, 110)), 3)
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    centre = tuple(model.primitive_dict(next(p for p in s.primitives if p.id == head_id))["center"])
    check(centre[1] > centre_before[1] + 0.04, f"the head moved up ({centre_before} -> {centre})")
    head = part("head")
    status = s.status
    print(f"  model status: {status}", flush=True)
    # The status speaks of the drag's last rebuild (the head did not move in
    # it, so it may say nothing of the head); the replay shows in the data:
    # the stroke list's base is the moved, unstroked head, the stroke on top.
    base = head.depict_shading.base_mesh
    check(base is not None and digest(base) != plain and len(base.vertices) < len(head.data.vertices),
          "the stroke list's base is the head's rebuilt surface, refined again under the stroke")
    check(len(head.depict_shading.strokes) == 1 and digest(head.data) not in (stroked, plain),
          "the head has its stroke on its new surface")
    body = part("body")
    check(len(body.data.depict_texture.layers[0].pins) == 1, "the body keeps its texture and pin")
    if "'body' kept its surface" in status:
        check(digest(body.data) == textured, "the body kept its surface, and the status says so")
    else:
        check(np.array_equal(loops(body.data), body_loops), "the body followed with the same triangles")
    screenshot("workflow_edit.png", "tutorial_edit.png", views_box())

    phase("Ctrl+Z steps back")
    yield from mouse.move_to(at((360, 40)))
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    s = settings()
    centre = tuple(model.primitive_dict(next(p for p in s.primitives if p.id == head_id))["center"])
    check(np.allclose(centre, centre_before), f"Ctrl+Z puts the head back ({centre})")
    head = part("head")
    check(len(head.depict_shading.strokes) == 1 and digest(head.data) == stroked,
          "with its stroke and its stroked mesh")
    body = part("body")
    check(len(body.data.depict_texture.layers[0].pins) == 1 and digest(body.data) == textured,
          "the body as it was after the Deform drag")
    screenshot("workflow_undone.png")


run(scenario(), "workflow", WATCHDOG_SECONDS)
