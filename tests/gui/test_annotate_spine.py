# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test of the Annotate workspace tool in a real Blender 3.4 window.

Run through tests/gui/run_gui_test.sh (fresh user resources, the staged
add-on as user scripts, Xvfb, --enable-event-simulate); see
tests/gui/gui_harness.py for how the timer-driven generator works.

Scenario:
  1. Annotate Drawing on the sample teddy bear: the window's 3D viewport is
     split into the 2D work view (through the orthographic camera) and a
     perspective checking view.
  2. Activate the Annotate tool (wm.tool_set_by_id) over the work view and
     draw a spine along the bear's left arm with simulated mouse events: a
     generalized cylinder with the §3.4.1 defaults appears, its spine
     where the mouse went, its mesh in the model collection.
  3. Drag its start tilt handle along the spine: the cross-section lifts
     out of the image plane (tilt > 0, the spine and the mesh gain depth),
     and the meshes update during the drag. The drag is Drag Handle, the
     last operator, with the tilt it reached; F9 opens its redo panel, and
     redoing it with another angle (as the panel's field does) sets that
     tilt in the same undo step.
  4. Start dragging the other tilt handle and press Esc: it is restored.
  5. Ctrl-stroke a bulge between two points of the arm's spine: the spine is
     over-sketched there, by Over-Sketch Spine (the last operator, F9).
     Draw a closed loop over the head: an ellipsoid.
  6. Draw the body; Shift-click where the arm overlaps it: a connection
     (the one-point variant) between the two, by Add Connection (the last
     operator, F9). A Shift-click over one primitive only is refused.
  7. A 3-pixel stroke adds nothing, and the next stroke still works.
  8. Alt+C over the arm's spine opens the cross-section canvas; a drawn
     triangle becomes a cross-section key there. Alt+T over the arm's tilt
     handle, a click on the last cylinder's spine and Enter add a same-tilt
     annotation (the cylinder tilts). A right click on a spine opens the
     context menu for that cross-section.
  9. A click on the arm's tilt handle makes the arm active; it is no undo
     step, so:
 10. Ctrl+Z nine times: the same tilt, the cross-section, the last cylinder, the connection, the
     body, the head ellipsoid, the over-sketch, the tilt, then the cylinder are undone.

Screenshots in --out: annotate_spine.png (after drawing), annotate_tilt.png
(after the tilt drag, the checking view shows the lifted arm), F9's redo
panels annotate_tilt_f9.png, annotate_oversketch_f9.png and
annotate_connection_f9.png,
annotate_ellipsoid.png, annotate_connection.png, annotate_cross_section.png
(the canvas while drawing), annotate_same_tilt.png, annotate_context_menu.png,
annotate_undone.png. Exit 0 on success, 1 on the
first failed check, 2 from the watchdog.
"""

import math
import os
import sys
from pathlib import Path

import bpy
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gui_harness import Mouse, SETTLE, check, enable_addon, phase, run, window  # noqa: E402
from gui_harness import override as harness_override, screenshot as harness_screenshot  # noqa: E402

WATCHDOG_SECONDS = 200
TOOL_ID = "depict.annotate_tool"
DRAWING = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings" / "teddy_bear.png"


def work_view():
    """(area, region, rv3d) of the 3D viewport looking through the camera (the leftmost one)."""
    areas = sorted((a for a in window().screen.areas if a.type == 'VIEW_3D'), key=lambda a: a.x)
    area = areas[0]
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return area, region, area.spaces.active.region_3d


def override():
    return harness_override(work_view)


def screenshot(name):
    return harness_screenshot(name, work_view)


def settings():
    return bpy.context.scene.depict_annotate


def to_region(world_xy):
    """The work view's region pixel over a drawing-plane point (the model frame's xy, model.world_matrix)."""
    from depict.annotate import model
    _, region, rv3d = work_view()
    world = model.to_world(bpy.context.scene, [(world_xy[0], world_xy[1], 0.0)])[0]
    p = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(world))
    return Vector((round(p.x), round(p.y)))


def pixel_to_world(px, py):
    s = settings()
    h = s["_pixel_size"]
    return ((px - s.width / 2) * h, (s.height / 2 - py) * h)


def last_operator():
    """The redo stack's last operator, with its redo panel (the HUD region) in the work view."""
    operators = bpy.context.window_manager.operators
    hud = any(r.type == 'HUD' for r in work_view()[0].regions)
    return (operators[-1] if len(operators) else None), hud


def f9(mouse, name, at):
    """Press F9 over the work view at ``at`` (region pixels), screenshot its popup, move off it (it closes)."""
    yield from mouse.move_to(at)
    yield from mouse.press('F9')
    yield SETTLE
    screenshot(name)
    yield from mouse.press('ESC')  # closes the popup
    yield SETTLE
    _area, region, _rv3d = work_view()
    yield from mouse.move_to((region.width - 40.0, region.height - 120.0), 8)
    yield SETTLE


def primitive(i):
    from depict.annotate import model
    return model.primitive_dict(settings().primitives[i])


def part_depth(pid):
    obj = next(o for o in settings().collection.objects if o.get("depict_part") == f"{pid}:-1")
    zs = [v.co.y for v in obj.data.vertices]  # depth: the viewer of the drawing looks along +y
    return max(zs) - min(zs), obj


def setup():
    enable_addon()
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    with harness_override():
        result = bpy.ops.depict.annotate_drawing(filepath=str(DRAWING))
    check(result == {'FINISHED'}, "Annotate Drawing on the sample")


def check_views():
    views = [a for a in window().screen.areas if a.type == 'VIEW_3D']
    check(len(views) == 2, "a second 3D view for checking the model")
    check(work_view()[2].view_perspective == 'CAMERA', "the work view looks through the 2D camera")
    other = max(views, key=lambda a: a.x).spaces.active.region_3d
    check(other.view_perspective == 'PERSP', "the checking view is a perspective view")
    s = settings()
    check(s.underlay is not None and s.underlay.empty_display_type == 'IMAGE', "the drawing is an image underlay")
    with override():
        bpy.ops.wm.tool_set_by_id(name=TOOL_ID)
        bpy.ops.ed.undo_push(message="GUI test scene")
    ws = bpy.context.workspace
    check(ws.tools.from_space_view3d_mode('OBJECT').idname == TOOL_ID, "the Annotate tool is active")


def scenario():
    phase("set up: Annotate Drawing, Annotate tool")
    setup()
    yield SETTLE  # the split areas get their sizes at the next redraw
    check_views()
    yield SETTLE
    mouse = Mouse(work_view, start=(20.0, 20.0))

    phase("draw a spine along the left arm")
    arm_px = [(116, 208), (96, 214), (80, 222), (64, 231), (50, 242), (38, 254), (30, 268)]
    arm = [to_region(pixel_to_world(*p)) for p in arm_px]
    yield from mouse.stroke(arm)
    s = settings()
    check(len(s.primitives) == 1 and s.primitives[0].kind == 'CYLINDER', "the stroke made a generalized cylinder")
    cyl = primitive(0)
    start_world = pixel_to_world(*arm_px[0])
    spine0 = cyl["spine"][0]
    check(math.dist(spine0, start_world) < 3 * s["_pixel_size"],  # events are whole window pixels
          f"the spine starts where the stroke did ({spine0} vs {start_world})")
    check(all(h["angle"] == 0.0 for h in cyl["tilt_handles"]), "no tilt by default")
    depth_flat, obj = part_depth(cyl["id"])
    check(obj.type == 'MESH' and len(obj.data.polygons) > 100, "its mesh is in the model collection")
    screenshot("annotate_spine.png")

    phase("drag the start tilt handle along the spine")
    handle = to_region(cyl["spine"][0])
    tangent = Vector(cyl["spine"][1]) - Vector(cyl["spine"][0])
    tangent.normalize()
    radius_px = cyl["scale_handles"][0]["scale"] / s["_pixel_size"]
    away = to_region((cyl["spine"][0][0] - tangent.x * 0.6 * cyl["scale_handles"][0]["scale"],
                      cyl["spine"][0][1] - tangent.y * 0.6 * cyl["scale_handles"][0]["scale"]))
    yield from mouse.move_to(handle)
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    yield from mouse.move_to(handle.lerp(away, 0.5), 3)
    yield SETTLE
    mid = primitive(0)["tilt_handles"][0]["angle"]
    check(mid > 0.05, f"the cross-section tilts during the drag ({mid:.3f} rad)")
    mid_depth, _ = part_depth(cyl["id"])
    yield from mouse.move_to(away, 3)
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    tilted = primitive(0)
    angle = tilted["tilt_handles"][0]["angle"]
    check(angle > mid, f"dragging further tilts more ({angle:.3f} > {mid:.3f} rad)")
    check(abs(angle - math.asin(0.6)) < 0.15, f"tilt about asin(0.6) for a drag of 0.6 scale ({angle:.3f})")
    from depict import native
    from depict.annotate import handles as handle_api
    an = native.load().annotate
    _spec, gc = handle_api.solved(an, tilted)
    lift = max(gc.spine[:, 2]) - min(gc.spine[:, 2])
    check(lift > 0.05 * radius_px * s["_pixel_size"], f"the spine leaves the image plane (depth range {lift:.3f})")
    depth_tilted, _ = part_depth(cyl["id"])
    check(depth_tilted > depth_flat + 1e-3 and mid_depth > depth_flat,
          f"the mesh was regenerated during and after the drag (depth {depth_flat:.3f} -> {mid_depth:.3f} -> "
          f"{depth_tilted:.3f})")
    screenshot("annotate_tilt.png")
    op, hud = last_operator()
    check(op is not None and op.bl_idname == "DEPICT_OT_drag_handle" and op.properties.handle == 'TILT' and hud,
          f"the drag is Drag Handle, the last operator, with its redo panel ({op and op.bl_idname})")
    check(abs(op.properties.angle - angle) < 1e-6, f"F9 shows the tilt it reached ({op.properties.angle:.3f})")
    yield from f9(mouse, "annotate_tilt_f9.png", (60, 120))
    op, _hud = last_operator()
    op.properties.angle = 0.5  # what the redo panel's field does: set it, then undo and run again
    with override():  # undo=True: as from the UI, the operator run again pushes its undo step
        bpy.ops.ed.undo_redo('EXEC_DEFAULT', True)
    yield SETTLE
    s = settings()  # the undo step reloaded the scene's data
    redone = primitive(0)
    check(abs(redone["tilt_handles"][0]["angle"] - 0.5) < 1e-6 and redone["spine"] == tilted["spine"],
          f"redone with another angle: that tilt, the same spine ({redone['tilt_handles'][0]['angle']:.3f})")
    tilted = redone

    phase("Esc during a drag of the end tilt handle restores it")
    end = to_region(tilted["spine"][-1])
    beyond = to_region((tilted["spine"][-1][0] + tangent.x * 0.5 * cyl["scale_handles"][1]["scale"],
                        tilted["spine"][-1][1] + tangent.y * 0.5 * cyl["scale_handles"][1]["scale"]))
    yield from mouse.move_to(end)
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    yield from mouse.move_to(beyond, 3)
    yield SETTLE
    check(primitive(0)["tilt_handles"][1]["angle"] != 0.0, "the end handle moves while dragged")
    yield from mouse.press('ESC')
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    check(primitive(0) == tilted, "Esc put the primitive back exactly")

    phase("Ctrl-stroke over-sketches the arm's spine between two of its points")
    spine = [Vector(p) for p in tilted["spine"]]
    n = len(spine)
    a, b = spine[n // 4], spine[3 * n // 4]
    normal = Vector((-(b - a).y, (b - a).x)).normalized()
    bulge = [a.lerp(b, k / 8) + normal * (0.25 * (a - b).length * math.sin(math.pi * k / 8)) for k in range(9)]
    yield from mouse.move_to(to_region(bulge[0]))
    yield from mouse.event('LEFTMOUSE', 'PRESS', ctrl=True)
    for p in bulge[1:]:
        yield from mouse.move_to(to_region(p), 2)
    yield from mouse.event('LEFTMOUSE', 'RELEASE', ctrl=True)
    yield SETTLE
    sketched = primitive(0)
    middle = Vector(sketched["spine"][n // 2])
    check((middle - (a + b) / 2).length > 0.15 * (a - b).length,
          "the spine follows the over-sketch in the middle")
    check((Vector(sketched["spine"][0]) - spine[0]).length < 1e-6 and len(sketched["spine"]) == n,
          "and keeps its start and its sample count")
    check(sketched["tilt_handles"] == tilted["tilt_handles"], "the handles keep their values")
    screenshot("annotate_oversketch.png")
    op, hud = last_operator()
    check(op is not None and op.bl_idname == "DEPICT_OT_oversketch_spine" and op.properties.primitive_id == cyl["id"]
          and hud, f"the over-sketch is Over-Sketch Spine on the arm, the last operator ({op and op.bl_idname})")
    yield from f9(mouse, "annotate_oversketch_f9.png", (60, 120))

    phase("a closed loop over the head makes an ellipsoid; a tiny stroke makes nothing")
    loop = [to_region(pixel_to_world(184 + 80 * math.cos(a), 118 + 60 * math.sin(a)))
            for a in [2 * math.pi * k / 24 for k in range(25)]]
    yield from mouse.stroke(loop, steps=1)
    check(len(s.primitives) == 2 and s.primitives[1].kind == 'ELLIPSOID', "the closed stroke made an ellipsoid")
    e = primitive(1)
    check(abs(e["major"] / s["_pixel_size"] - 80) < 8 and abs(e["minor"] / s["_pixel_size"] - 60) < 8,
          f"fitted axes match the loop ({e['major'] / s['_pixel_size']:.1f}, {e['minor'] / s['_pixel_size']:.1f} px)")
    screenshot("annotate_ellipsoid.png")

    phase("a body, and a Shift-click in the overlap of arm and body connects them")
    body = [to_region(pixel_to_world(188 + 110 * math.cos(a), 282 + 88 * math.sin(a)))
            for a in [2 * math.pi * k / 24 for k in range(25)]]
    yield from mouse.stroke(body, steps=1)
    check(len(s.primitives) == 3, f"the second closed stroke made the body ({[p.kind for p in s.primitives]})")
    yield from mouse.move_to(to_region(pixel_to_world(108, 228)))
    yield from mouse.event('LEFTMOUSE', 'PRESS', shift=True)
    yield from mouse.event('LEFTMOUSE', 'RELEASE', shift=True)
    yield SETTLE
    check(len(s.annotations) == 1 and s.annotations[0].kind == 'CONNECTION', "Shift-click made a connection")
    from depict.annotate import api as model_api
    conn = model_api.annotation_dict(s.annotations[0])
    check({conn["first"], conn["second"]} == {cyl["id"], primitive(2)["id"]} and len(conn["curve"]) == 1,
          f"between the arm and the body, the one-point variant ({conn['first']}, {conn['second']})")
    op, hud = last_operator()
    check(op is not None and op.bl_idname == "DEPICT_OT_add_connection" and hud and
          {op.properties.first, op.properties.second} == {conn["first"], conn["second"]},
          f"the connection is Add Connection, the last operator ({op and op.bl_idname})")
    yield from f9(mouse, "annotate_connection_f9.png", (60, 120))
    result, problems = model_api.rebuild(an, bpy.context.scene)
    check(problems == {} and len(result.parts) == 3, "the connected model builds")
    yield from mouse.move_to(to_region(pixel_to_world(300, 60)))
    yield from mouse.event('LEFTMOUSE', 'PRESS', shift=True)
    yield from mouse.event('LEFTMOUSE', 'RELEASE', shift=True)
    yield SETTLE
    check(len(s.annotations) == 1, "a connection over fewer than two primitives is refused")
    tiny = to_region(pixel_to_world(300, 400))
    yield from mouse.stroke([tiny, tiny + Vector((2, 1))])
    check(len(s.primitives) == 3, "a too short stroke adds nothing")
    # and the tool goes on: the rejections are status-bar warnings, no popup eats the next stroke
    yield from mouse.stroke([to_region(pixel_to_world(*p)) for p in ((330, 300), (345, 330), (355, 360))])
    check(len(s.primitives) == 4 and s.primitives[3].kind == 'CYLINDER',
          f"the next stroke works ({[p.kind for p in s.primitives]})")
    screenshot("annotate_connection.png")

    phase("Alt+C over the arm's spine: draw its cross-section on the canvas")
    arm_now = primitive(0)
    spine_point = Vector(arm_now["spine"][len(arm_now["spine"]) // 3])
    yield from mouse.move_to(to_region(spine_point))
    yield from mouse.press('C', alt=True)
    yield SETTLE
    radius = 0.8 * 70.0 / (to_region((1.0, 0.0)) - to_region((0.0, 0.0))).length  # inside the canvas circle
    corners = [spine_point + radius * Vector((math.cos(a), math.sin(a))) for a in (0.0, 2.1, 4.2)]
    triangle = [corners[k // 3].lerp(corners[(k // 3 + 1) % 3], (k % 3) / 3) for k in range(9)] + [corners[0]]
    yield from mouse.move_to(to_region(triangle[0]))
    yield from mouse.event('LEFTMOUSE', 'PRESS')
    for q in triangle[1:-1]:
        yield from mouse.move_to(to_region(q), 1)
    yield SETTLE
    screenshot("annotate_cross_section.png")  # the canvas: unit circle, director arrow, the drawn curve
    yield from mouse.move_to(to_region(triangle[-1]), 1)
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    keys = primitive(0)["sections"]
    check(len(keys) == 1 and "points" in keys[0], f"the drawn curve became a cross-section key ({keys})")
    check(abs(keys[0]["t"] - 1 / 3) < 0.05, f"at the spine point under the mouse (t = {keys[0]['t']:.3f})")
    ring = [math.hypot(*q) for q in keys[0]["points"]]
    check(abs(max(ring) - 1.0) < 1e-9 and min(ring) < 0.7, "normalised into the unit circle, a triangle")

    phase("Alt+T on the arm's tilt handle, a click on the last cylinder, Enter: same tilt")
    last = primitive(3)
    depth_before, _ = part_depth(last["id"])
    tilt_handle = next(pos for kind, i, _s, pos in handle_api.positions(an, primitive(0)) if kind == "TILT" and i == 0)
    yield from mouse.move_to(to_region(tilt_handle))
    yield from mouse.press('T', alt=True)
    yield from mouse.move_to(to_region(last["spine"][len(last["spine"]) // 2]))
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    screenshot("annotate_same_tilt.png")  # the picked cross-sections are marked
    yield from mouse.press('RET')
    yield SETTLE
    check(len(s.annotations) == 2 and s.annotations[1].kind == 'SAME_TILT', "Enter added a same-tilt annotation")
    refs = model_api.annotation_dict(s.annotations[1])["sections"]
    check([r["primitive"] for r in refs] == [cyl["id"], last["id"]] and refs[0]["t"] == 0.0
          and abs(refs[1]["t"] - 0.5) < 0.1, f"over the arm's tilt handle and the cylinder's middle ({refs})")
    depth_after, _ = part_depth(last["id"])
    check(depth_after > depth_before + 1e-3, f"the cylinder tilts like the arm ({depth_before:.3f} -> {depth_after:.3f})")

    phase("right click on a spine: the context menu of that cross-section")
    yield from mouse.move_to(to_region(last["spine"][len(last["spine"]) // 4]))
    yield from mouse.press('RIGHTMOUSE')
    yield SETTLE
    check(settings().active_primitive == 3 and abs(settings().edit_t - 0.25) < 0.1,
          f"the menu works on the cross-section clicked (t = {settings().edit_t:.2f})")
    screenshot("annotate_context_menu.png")
    yield from mouse.press('ESC')
    yield SETTLE

    phase("a click on a handle makes its primitive active and is no undo step")
    check(settings().active_primitive == 3, "the last cylinder is the active primitive")
    tilt_handle = next(pos for kind, i, _s, pos in handle_api.positions(an, primitive(0)) if kind == "TILT" and i == 0)
    before_click = primitive(0)
    yield from mouse.move_to(to_region(tilt_handle))
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    check(settings().active_primitive == 0 and primitive(0) == before_click,
          "a click on the arm's tilt handle makes the arm active and changes nothing")

    phase("undo: Ctrl+Z")
    yield from mouse.move_to(to_region(pixel_to_world(330, 40)))
    # What each Ctrl+Z takes back, latest step first.
    undo_steps = (
        ("the same-tilt annotation", lambda: len(settings().annotations) == 1),
        ("the cross-section key", lambda: primitive(0)["sections"] == []),
        ("the last cylinder", lambda: len(settings().primitives) == 3),
        ("the connection", lambda: len(settings().annotations) == 0),
        ("the body", lambda: len(settings().primitives) == 2),
        ("the ellipsoid", lambda: len(settings().primitives) == 1),
        ("the over-sketch", lambda: primitive(0)["spine"] == tilted["spine"]),
        ("the tilt", lambda: all(h["angle"] == 0.0 for h in primitive(0)["tilt_handles"])),
        ("the cylinder", lambda: len(settings().primitives) == 0),
    )
    for step, undone in undo_steps:
        yield from mouse.press('Z', ctrl=True)
        yield SETTLE
        check(undone(), f"Ctrl+Z undoes {step}")
    check(not [o for o in bpy.data.objects if "depict_part" in o], "and its mesh")
    screenshot("annotate_undone.png")


run(scenario(), "annotate spine", WATCHDOG_SECONDS)
