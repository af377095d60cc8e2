# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test of Shading Edit mode (depict.shading_draw) in a real Blender 3.4 window.

Run through tests/gui/run_gui_test.sh (fresh user resources, the staged
add-on, Xvfb), with tests/gui/gui_harness.py: a timer steps a generator;
events come from Window.event_simulate; the tool starts from a spare key
(F18) bound in a keymap registered here.

Scenario:
  1. A flat grid seen from the top (orthographic), Shading Edit display on,
     light from the view: rho = 1 everywhere.
  2. F18 starts the tool; a left-button drag across the grid draws a
     darkening stroke (multiply 0.6); Enter leaves the tool. The mesh
     changed, the stroke is in the list, and along the drawn line both the
     widget's rho (native vertex_intensities of the new mesh in this view)
     and the screenshot's pixels are darker than before; away from it they
     are not.
  3. Ctrl+Z: the mesh and the stroke list are back as they were.
  4. Start again, drag, Esc (cancels the stroke being drawn), Esc (leaves):
     nothing changed. F resizes the brush; Esc restores the width. Two
     strokes in one session, Esc: two Ctrl+Z undo one stroke each.
  5. The Shading Stroke toolbar tool: one drag applies one stroke, as
     depict.shading_stroke, the redo stack's last operator (its Adjust Last
     Operation panel; F9); a redo with a wider brush; Ctrl+Z.
  6. depict.shading_stroke with the line's region points applies the same
     stroke from a script; Second View splits the viewport into two 3D views,
     the new one without a sidebar and framed on the patch.

Screenshots in --out: shading_before.png, shading_drawing.png,
shading_after.png, shading_undone.png, shading_tool.png, shading_tool_redo.png,
shading_second_view.png.
"""

import os
import sys

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gui_harness import (Mouse, check, check_framed, largest_view3d, override, phase, run, screenshot,  # noqa: E402
                         window)
from shading_scene import START_KEY, draw_stroke, grey_at, positions  # noqa: E402
from shading_scene import setup_scene as setup_shading_scene  # noqa: E402

SETTLE = 0.5  # a little longer than the harness's: each stroke re-solves
WATCHDOG_SECONDS = 280


view3d = largest_view3d


def setup_scene():
    def add_grid():
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=30, y_subdivisions=30, size=2.0)

    return setup_shading_scene(add_grid, 'TOP', name="Patch", light_source='VIEW', kind='SHADING', mode='MULTIPLY',
                               value=0.6, width=30.0, softness=0.3)


def count_sessions():
    """A list that grows by one for every native ShadingEditor (session) the add-on opens."""
    from depict import native
    sh = native.load().shading
    made = []

    class CountingEditor(sh.ShadingEditor):
        def __init__(self, *args):
            made.append(1)
            super().__init__(*args)

    sh.ShadingEditor = CountingEditor
    return made


def stroke_line():
    """Region pixels of a vertical line over the middle of the grid, and two points off it."""
    _, region, rv3d = view3d()

    def px(x, y):
        return view3d_utils.location_3d_to_region_2d(region, rv3d, Vector((x, y, 0.0)))

    a, b = px(0.1, -0.6), px(0.1, 0.6)
    line = [a.lerp(b, t) for t in np.linspace(0.0, 1.0, 13)]
    far = [px(-0.6, -0.3), px(-0.6, 0.3), px(0.7, 0.0)]
    return [Vector((round(p.x), round(p.y))) for p in line], far


def widget_rho(obj, region_points):
    """The widget's rho at the vertices nearest to region points (native vertex_intensities)."""
    from depict import native
    from depict.shading import views
    core = native.load()
    sh = core.shading
    _, region, rv3d = view3d()
    view, window_matrix, size = views.region_view(region, rv3d)
    cam = sh.Camera.from_view_and_window(view, window_matrix, size[0], size[1])
    model = sh.ShadingModel()
    model.light = views.eye_direction(view)
    mesh = obj.data
    mesh.calc_loop_triangles()
    F = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", F)
    V = np.ascontiguousarray(positions(mesh))
    rho = sh.vertex_intensities(V, F.reshape(-1, 3), cam, model)
    image = np.array([view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(v))[:] for v in V])
    out = []
    for p in region_points:
        d = np.hypot(image[:, 0] - p[0], image[:, 1] - p[1])
        out.append(rho[d < 4.0].mean() if np.any(d < 4.0) else rho[np.argmin(d)])
    return np.array(out)


def scenario():
    phase("setting up")
    obj = setup_scene()
    yield SETTLE
    line, far = stroke_line()
    _, region, _ = view3d()
    to_window = lambda pts: [(region.x + p[0], region.y + p[1]) for p in pts]
    inner = line[2:-2]
    V0 = positions(obj.data)
    rho0 = widget_rho(obj, inner)
    check(np.allclose(rho0, 1.0, atol=1e-6), "before: rho = 1 on the flat patch under a headlight")
    before = screenshot("shading_before.png")
    grey0_line, grey0_far = grey_at(before, to_window(inner)), grey_at(before, to_window(far))
    mouse = Mouse()
    sessions = count_sessions()

    phase("draw a darkening stroke with the tool")
    yield from mouse.move_to(line[0])
    yield from mouse.press(START_KEY)
    yield from draw_stroke(mouse, line, release=False)
    yield SETTLE
    drawing = screenshot("shading_drawing.png")
    check(len(obj.depict_shading.strokes) == 0 and np.array_equal(positions(obj.data), V0),
          "while the stroke is drawn the mesh is not changed yet")
    grey_preview = grey_at(drawing, to_window(inner[1:-2]))
    check(np.all(grey_preview < grey0_line[1:-2] - 0.2),
          f"the live preview darkens the drawn part of the line ({np.round(grey_preview, 3)})")
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    yield SETTLE
    yield from mouse.press('RET')
    yield SETTLE
    state = obj.depict_shading
    check(len(state.strokes) == 1, f"one stroke in the list ({len(state.strokes)})")
    operators = bpy.context.window_manager.operators
    check(len(operators) and operators[-1].bl_idname == "DEPICT_OT_shading_draw",
          "the session is the redo stack's last operator (F9 does not reach the one before it)")
    check(len(sessions) == 1, f"live preview and apply share one native session ({len(sessions)} opened)")
    check(len(obj.data.vertices) >= len(V0) and not np.array_equal(positions(obj.data)[:len(V0)], V0),
          "the mesh changed")
    rho1 = widget_rho(obj, inner)
    check(np.all(rho1 < 0.9) and abs(np.median(rho1) - 0.6) < 0.1,
          f"rho along the drawn line darkened to about 0.6 (median {np.median(rho1):.3f})")
    rho_far = widget_rho(obj, far)
    check(np.all(rho_far > 0.97), f"rho away from the stroke stays (min {rho_far.min():.3f})")
    after = screenshot("shading_after.png")
    grey1_line, grey1_far = grey_at(after, to_window(inner)), grey_at(after, to_window(far))
    check(np.all(grey1_line < grey0_line - 0.3),
          f"the shaded image darkens along the stroke ({grey0_line.mean():.3f} -> {grey1_line.mean():.3f})")
    # The display draws the widget's rho: on screen the drawn line is the stroke's target grey.
    check(np.all(np.abs(grey1_line - 0.6) < 0.05),
          f"the grey on screen along the stroke is its target 0.6 ({np.round(grey1_line, 3)})")
    check(np.all(np.abs(grey1_far - grey0_far) < 0.03),
          f"and not away from it ({grey0_far.mean():.3f} -> {grey1_far.mean():.3f})")

    phase("undo")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    obj = bpy.data.objects["Patch"]
    check(len(obj.depict_shading.strokes) == 0, "Ctrl+Z removes the stroke from the list")
    check(np.array_equal(positions(obj.data), V0), "Ctrl+Z restores the mesh")
    undone = screenshot("shading_undone.png")
    grey_undone = grey_at(undone, to_window(inner))
    check(np.all(np.abs(grey_undone - grey0_line) < 0.02),
          f"and the display shows the restored mesh ({grey_undone.mean():.3f})")

    phase("cancel: Esc while drawing, Esc to leave; F resize then Esc")
    yield from mouse.move_to(line[0], steps=2)
    yield from mouse.press(START_KEY)
    yield from draw_stroke(mouse, line[::3], release=False)
    yield from mouse.press('ESC')
    yield from mouse.event('LEFTMOUSE', 'RELEASE')
    settings = bpy.context.scene.depict_shading
    width = settings.width
    yield from mouse.press('F')
    yield from mouse.move_to((mouse.co.x + 40, mouse.co.y), steps=2)
    check(abs(settings.width - width) > 5, f"F resizes the brush ({width} -> {settings.width:.1f})")
    yield from mouse.press('ESC')
    check(settings.width == width, "Esc restores the brush width")
    yield from mouse.press('ESC')
    yield SETTLE
    check(len(obj.depict_shading.strokes) == 0 and np.array_equal(positions(obj.data), V0),
          "a cancelled stroke changes nothing")

    phase("two strokes in one session: two undo steps, Esc leaves")
    width = settings.width
    yield from mouse.move_to(line[0], steps=2)
    yield from mouse.press(START_KEY)
    for stroke in (line[::2], line[1::2]):
        yield from draw_stroke(mouse, stroke)
        yield SETTLE
    yield from mouse.press('ESC')
    yield SETTLE
    check(len(obj.depict_shading.strokes) == 2, "two strokes applied")
    check(bpy.context.window_manager.operators[-1].bl_idname == "DEPICT_OT_shading_draw",
          "a session left with Esc is the redo stack's last operator too")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    obj = bpy.data.objects["Patch"]
    check(len(obj.depict_shading.strokes) == 1, "one Ctrl+Z undoes the second stroke")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    obj = bpy.data.objects["Patch"]
    check(len(obj.depict_shading.strokes) == 0 and np.array_equal(positions(obj.data), V0),
          "the next undoes the first")
    settings = bpy.context.scene.depict_shading
    settings.width = width  # undo went back past the brush settings made after the scene's first step
    yield SETTLE

    phase("the toolbar tool: drag once")
    with override():
        bpy.ops.wm.tool_set_by_id(name="depict.shading_stroke_tool")
    yield SETTLE
    width = settings.width
    yield from mouse.move_to(line[6], steps=1)
    yield from mouse.press('F')
    yield from mouse.move_to((mouse.co.x + 30, mouse.co.y), steps=2)
    yield from mouse.press('LEFTMOUSE')
    yield SETTLE
    check(abs(settings.width - width) > 5, f"F (radial control) resizes the tool's brush ({width} -> "
                                           f"{settings.width:.1f})")
    settings.width = width
    opened = len(sessions)
    yield from draw_stroke(mouse, line[::2])
    yield SETTLE
    screenshot("shading_tool.png")
    check(len(obj.depict_shading.strokes) == 1, "a drag with the Shading Stroke tool applies one stroke")
    check(len(sessions) == opened + 1, "after undo the tool's stroke opens a new session, shared by its "
                                       f"preview and its apply ({len(sessions) - opened} opened)")
    check(np.all(widget_rho(obj, inner[1:-1]) < 0.9), "and darkens the line")
    operators = bpy.context.window_manager.operators
    check(len(operators) and operators[-1].bl_idname == "DEPICT_OT_shading_stroke",
          "the tool's stroke is the redo stack's last operator, Shading Stroke")
    area, _region, _ = largest_view3d()
    check(any(r.type == 'HUD' for r in area.regions), "with its Adjust Last Operation panel")
    yield from mouse.press('F9')
    yield SETTLE
    screenshot("shading_tool_redo.png")
    yield from mouse.move_to((mouse.co.x + 250, mouse.co.y + 200), steps=4)  # off the popup: it closes
    yield SETTLE
    stroke = operators[-1]
    wider = stroke.properties.width + 10.0
    stroke.properties.width = wider
    with override():  # what the panel does when a value changes
        check(bpy.ops.ed.undo_redo('EXEC_DEFAULT', True) == {'FINISHED'}, "redo the stroke with a wider brush")
    yield SETTLE
    obj = bpy.data.objects["Patch"]
    check(len(obj.depict_shading.strokes) == 1 and abs(obj.depict_shading.strokes[0].width - wider) < 1e-4,
          "still one stroke, now with the wider brush")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    obj = bpy.data.objects["Patch"]
    check(len(obj.depict_shading.strokes) == 0 and np.array_equal(positions(obj.data), V0),
          "Ctrl+Z undoes the tool's stroke")
    with override():
        bpy.ops.wm.tool_set_by_id(name="builtin.select_box")

    phase("the scripted operator in this viewport, then a second view")
    with override():
        # 'EXEC_DEFAULT', True: push an undo step, as a button or F3 does (not by default from Python).
        result = bpy.ops.depict.shading_stroke('EXEC_DEFAULT', True, space='REGION',
                                               points=[{"name": "", "co": tuple(p)} for p in line])
    check(result == {'FINISHED'} and len(obj.depict_shading.strokes) == 1,
          "depict.shading_stroke with region points applies the same stroke")
    check(np.all(widget_rho(obj, inner) < 0.9), "and darkens the line")
    applied = positions(obj.data)
    with override():
        check(bpy.ops.depict.shading_flip_slope('EXEC_DEFAULT', True) == {'FINISHED'},
              "flip slope of the listed stroke")
    check(obj.depict_shading.strokes[0].flip_slope and not np.array_equal(positions(obj.data), applied),
          "flipping re-solves the stroke")
    yield SETTLE
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    obj = bpy.data.objects["Patch"]
    check(not obj.depict_shading.strokes[0].flip_slope and np.array_equal(positions(obj.data), applied),
          "Ctrl+Z undoes the flip: stroke list and mesh as before")
    with override():
        bpy.ops.screen.screen_full_area()  # back from the maximised viewport: it cannot be split
    yield SETTLE
    areas = sum(1 for a in window().screen.areas if a.type == 'VIEW_3D')
    views_before = {a.as_pointer() for a in window().screen.areas}
    with override():
        bpy.ops.depict.shading_second_view()
    yield SETTLE
    now = sum(1 for a in window().screen.areas if a.type == 'VIEW_3D')
    check(now == areas + 1, f"Second View adds a 3D viewport ({areas} -> {now})")
    yield SETTLE  # the new view's matrices are its first redraw's
    second = next(a for a in window().screen.areas if a.type == 'VIEW_3D' and a.as_pointer() not in views_before)
    check(not second.spaces.active.show_region_ui, "the Second View opens without a sidebar")
    check_framed(second, [obj], "the Second View")
    screenshot("shading_second_view.png")


run(scenario(), "shading stroke", WATCHDOG_SECONDS)
