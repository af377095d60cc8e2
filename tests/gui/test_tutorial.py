# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test: docs/tutorial.md as written, clicked button by button.

Run through tests/gui/run_gui_test.sh (fresh user resources, the staged
add-on, Xvfb, --enable-event-simulate). Everything the tutorial names is
reached as a user reaches it: N opens the sidebar, Ctrl+Wheel over its tabs
goes to Depict, and buttons, toolbar tools and fields are clicked where
Blender drew them. Python cannot read Blender's layout, so a sweep hovers
the region in steps and asks Blender which button is under the mouse
(ui.copy_python_command_button for operators and tools,
ui.copy_data_path_button for properties). File browsers get their folder
and file name and are confirmed with Enter; fields are clicked, typed into
and confirmed with Enter. After each step the scene is checked:

  1. Annotate Drawing (teddy_bear.png): the work view through the drawing's
     camera beside a checking view, the startup cube hidden, the sidebar in
     the checking view only.
  2. The Annotate tool from the toolbar: an open stroke makes a generalized
     cylinder, a closed one an ellipsoid; Add Ellipsoid is the last operator
     and F9 shows it; Ctrl+Z takes the stroke back in one step. Load
     (teddy_bear.json): twelve primitives, eleven connections, an alignment
     and four mirrors.
  3. The Select tool, a click on the head; in Shading: Light (Ctrl+Wheel) to
     Direction, the demo's direction pasted (Ctrl+V), Value 0.3 and Width 16
     typed; Draw Strokes, a drag over the left eye socket, Enter: one stroke,
     the head's mesh changed; Ctrl+Z undoes it, Ctrl+Shift+Z redoes it.
     Second View: a third viewport framed on the head.
  4. A click on the body; in Texture, + (Add Texture, flower.png): one layer,
     the viewport colour Texture. The Deform tool: a drag leaves one pin; a
     click on the pin selects it without an undo step. The Glue tool: a
     stroke makes a glue record. The Blend tool: a drag fades the mask.
  5. Bake to One Texture: a baked image and UV map on the body.

Screenshots in --out: tutorial_*.png for each step (the docs' tutorial images come from
tests/gui/test_workflow.py, which frames each step for them), and two crops for the
docs: the toolbar's six tools (toolbar_tools.png) and the checking view with the
Texture panel after step 4 (texture_panel.png).
Exit 0 on success, 1 on the first failed check, 2 from the watchdog.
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
from gui_harness import check, last_operator, part, parts, phase, run, settings, views, window  # noqa: E402

WATCHDOG_SECONDS = 280     # below the CTest timeout (300 s)
STEP = 0.04
SETTLE = 0.4
PANEL_HEADER = 28          # px from one folded panel's header to the next
SWEEP_STEP = 16            # px between hovered rows: buttons are 20 px tall
DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"
DEMO_LIGHT = (-0.25, -0.55, 0.8)


# --- where things are ---------------------------------------------------------------

def region_of(area, kind='WINDOW'):
    return next(r for r in area.regions if r.type == kind)


def work_view():
    area = views()[0]
    return area, region_of(area), area.spaces.active.region_3d


def sidebar_area():
    return next(a for a in views() if a.spaces.active.show_region_ui)


def digest(mesh):
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    return hashlib.sha1(co.tobytes()).hexdigest()


def on_surface(pixel):
    """The world point where the work view's ray through a drawing pixel meets the model (Blender's ray cast)."""
    _, region, rv3d = work_view()
    co = at(pixel) - Vector((region.x, region.y))
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, co)
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, co) - 1000.0 * direction  # in front: orthographic
    hit, location, *_ = bpy.context.scene.ray_cast(bpy.context.evaluated_depsgraph_get(), origin, direction)
    check(hit, f"drawing pixel {pixel} is over the model")
    return location


def in_view(area, point):
    """The window pixel where ``area``'s view shows a world point."""
    region = region_of(area)
    p = view3d_utils.location_3d_to_region_2d(region, area.spaces.active.region_3d, point)
    return Vector((region.x + round(p.x), region.y + round(p.y)))


def at(pixel):
    """The window pixel of the work view over a drawing pixel (origin top left, y down)."""
    from depict.annotate import model
    point = model.pixels_to_world(bpy.context.scene, [pixel])[0]
    _, region, rv3d = work_view()
    p = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(point))
    return Vector((region.x + round(p.x), region.y + round(p.y)))


# --- a user's hands -------------------------------------------------------------------

class Hand:
    """The simulated mouse and keyboard, in window pixels."""

    def __init__(self):
        self.co = Vector((640, 400))

    def move_to(self, target, steps=4, win=None):
        start, target = self.co.copy(), Vector(target)
        for i in range(1, steps + 1):
            self.co = start.lerp(target, i / steps)
            (win or window()).event_simulate('MOUSEMOVE', 'NOTHING', x=int(self.co.x), y=int(self.co.y))
            yield STEP

    def press(self, key, win=None, **modifiers):
        win = win or window()
        win.event_simulate(key, 'PRESS', x=int(self.co.x), y=int(self.co.y), **modifiers)
        yield STEP
        win.event_simulate(key, 'RELEASE', x=int(self.co.x), y=int(self.co.y), **modifiers)
        yield STEP

    def click(self, target):
        yield from self.move_to(target)
        yield from self.press('LEFTMOUSE')
        yield SETTLE

    def drag(self, points, steps=3, **modifiers):
        yield from self.move_to(points[0])
        window().event_simulate('LEFTMOUSE', 'PRESS', x=int(self.co.x), y=int(self.co.y), **modifiers)
        yield STEP
        for p in points[1:]:
            yield from self.move_to(p, steps)
        window().event_simulate('LEFTMOUSE', 'RELEASE', x=int(self.co.x), y=int(self.co.y), **modifiers)
        yield SETTLE

    def type(self, text):
        for ch in text:
            key = {' ': 'SPACE', '.': 'PERIOD', '-': 'MINUS'}.get(ch, ch.upper())
            if ch.isdigit():
                key = ('ZERO', 'ONE', 'TWO', 'THREE', 'FOUR', 'FIVE', 'SIX', 'SEVEN', 'EIGHT', 'NINE')[int(ch)]
            window().event_simulate(key, 'PRESS', unicode=ch)
            window().event_simulate(key, 'RELEASE')
            yield 0.03


HAND = Hand()


def under_mouse(area, region):
    """The button under the mouse as Blender names it: an operator call or a property's data path."""
    wm = bpy.context.window_manager
    wm.clipboard = ""
    with bpy.context.temp_override(window=window(), area=area, region=region):
        for copy in (bpy.ops.ui.copy_python_command_button, lambda: bpy.ops.ui.copy_data_path_button(full_path=True)):
            try:
                if copy() == {'FINISHED'} and wm.clipboard:
                    return wm.clipboard
            except RuntimeError:  # no such button under the mouse
                pass
    return ""


def hover(area, region, x, y):
    window().event_simulate('MOUSEMOVE', 'NOTHING', x=x, y=y)
    yield 0.0
    yield 0.0  # the button under the mouse becomes active in the event loop after the move
    return under_mouse(area, region)


def sweep(area, kind, name, columns):
    """Hovers ``area``'s ``kind`` region from the top, row by row, until a button whose name
    (under_mouse) contains ``name`` answers; returns the middle of that button's column of pixels, or None."""
    region = region_of(area, kind)
    right = region.width - (24 if kind == 'UI' else 0)  # the sidebar's tab strip
    xs = [region.x + (int(f * right) if f > 0 else right + int(f)) for f in columns]
    if kind == 'TOOLS':
        xs = [region.x + region.width // 2]
    for y in range(region.y + region.height - 6, region.y, -SWEEP_STEP):
        for x in xs:
            if name not in (yield from hover(area, region, x, y)):
                continue
            rows = [y]
            while name in (yield from hover(area, region, x, rows[-1] - 3)):
                rows.append(rows[-1] - 3)
            top = y
            while top + 3 < region.y + region.height and name in (yield from hover(area, region, x, top + 3)):
                top += 3
            HAND.co = Vector((x, rows[-1]))
            return Vector((x, round(0.5 * (top + rows[-1]))))
    return None


def find(area, kind, name, columns=(0.3, 0.75), scrolls=5):
    """Where the button whose name contains ``name`` is, wheeling the region down until it shows.
    ``columns`` are the hovered columns: fractions of the region's width, or pixels from its right
    edge when negative (icon buttons)."""
    for _ in range(scrolls):
        co = yield from sweep(area, kind, name, columns)
        if co is not None:
            return co
        region = region_of(area, kind)
        yield from HAND.move_to((region.x + region.width // 2, region.y + region.height // 2))
        for _ in range(8):
            window().event_simulate('WHEELDOWNMOUSE', 'PRESS', x=int(HAND.co.x), y=int(HAND.co.y))
            yield 0.0
        yield SETTLE
    screenshot("tutorial_not_found.png")
    raise harness.CheckFailed(f"no button '{name}' in the {kind} region")


def scroll_to_top(area):
    region = region_of(area, 'UI')
    yield from HAND.move_to((region.x + region.width // 2, region.y + region.height // 2))
    for _ in range(30):
        window().event_simulate('WHEELUPMOUSE', 'PRESS', x=int(HAND.co.x), y=int(HAND.co.y))
        yield 0.0
    yield SETTLE


def fold_panel(index):
    """A click on the header of the sidebar's ``index``-th panel, the ones above it folded: it folds (or opens)."""
    area = sidebar_area()
    yield from scroll_to_top(area)
    region = region_of(area, 'UI')
    yield from HAND.click((region.x + 70, region.y + region.height - 15 - PANEL_HEADER * index))


def click_button(name, area=None, kind='UI', columns=(0.3, 0.75)):
    area = area or sidebar_area()
    co = yield from find(area, kind, name, columns)
    yield from HAND.move_to(co)
    answer = yield from hover(area, region_of(area, kind), int(co.x), int(co.y))
    check(name in answer, f"{answer} is under the mouse at {tuple(co)}")
    yield from HAND.click(co)


def toolbar_picture():
    """docs' toolbar_tools.png: the work view's toolbar from the Annotate tool to the Blend tool."""
    area = work_view()[0]
    first = yield from find(area, 'TOOLS', '"depict.annotate_tool"')
    last = yield from find(area, 'TOOLS', '"depict.texture_blend_tool"')
    check(first.y > last.y, f"the toolbar's order is the workflow's: Annotate above Blend ({first.y} > {last.y})")
    region = region_of(area, 'TOOLS')
    harness.save_crop(screenshot("tutorial_toolbar.png"), "toolbar_tools.png",
                      (region.x, int(last.y) - 20, region.x + region.width, int(first.y) + 20))


def pick_tool(idname):
    """A click on the tool's button in the work view's toolbar."""
    yield from click_button(f'"{idname}"', work_view()[0], 'TOOLS')
    tool = bpy.context.workspace.tools.from_space_view3d_mode('OBJECT', create=False)
    check(tool is not None and tool.idname == idname, f"the toolbar click made {idname} the active tool")


def type_into(name, text):
    """A click on a number field, the text typed, Enter."""
    yield from click_button(name)
    yield from HAND.type(text)
    yield from HAND.press('RET')
    yield SETTLE


def file_browser():
    for win in bpy.context.window_manager.windows:
        for area in win.screen.areas:
            if area.type == 'FILE_BROWSER':
                return win, area
    return None


def idle_after(operator):
    """True once ``operator`` (a bl_idname) is the last operator and no long work runs."""
    from depict.utils import long_work
    return last_operator() == operator and not long_work.shown()


def confirm_file(path, operator):
    """In the file browser the click opened: the folder and the file name, then Enter; waits until
    ``operator`` (the bl_idname the browser hands the file to) has run."""
    opened = yield from harness.wait_for(lambda: file_browser() is not None, 20)
    check(opened, f"the click opened the file browser, for {path.name}")
    browser = file_browser()
    win, area = browser
    params = area.spaces.active.params
    params.directory = str(path.parent).encode() if isinstance(params.directory, bytes) else str(path.parent)
    params.filename = path.name
    yield SETTLE
    region = region_of(area)
    x, y = region.x + region.width // 2, region.y + region.height // 2
    win.event_simulate('MOUSEMOVE', 'NOTHING', x=x, y=y)
    yield STEP
    win.event_simulate('RET', 'PRESS', x=x, y=y)
    win.event_simulate('RET', 'RELEASE', x=x, y=y)
    closed = yield from harness.wait_for(lambda: file_browser() is None, 20)
    check(closed, "Enter confirmed the file and closed the browser")
    done = yield from harness.wait_for(lambda: idle_after(operator), 60)
    check(done, f"{operator} ran with the file ({last_operator()})")
    yield SETTLE


def screenshot(name):
    return harness.screenshot(name, work_view)


# --- the tutorial ---------------------------------------------------------------------

def open_depict_tab():
    phase("The Depict tab: N, then Ctrl+Wheel over the sidebar's tabs")
    area, region, _ = harness.largest_view3d()
    yield from HAND.move_to((region.x + region.width // 2, region.y + region.height // 2))
    yield from HAND.press('N')
    yield SETTLE
    check(area.spaces.active.show_region_ui, "N opened the sidebar")
    sidebar = region_of(area, 'UI')
    tabs = (sidebar.x + sidebar.width - 10, sidebar.y + sidebar.height - 80)
    for _ in range(3):  # Item -> Tool -> View -> Depict
        yield from HAND.move_to(tabs, 1)
        window().event_simulate('WHEELDOWNMOUSE', 'PRESS', x=tabs[0], y=tabs[1], ctrl=True)
        yield SETTLE
    co = yield from sweep(area, 'UI', "depict.annotate_drawing", (0.5,))
    check(co is not None, "the Depict tab shows Annotate Drawing")


def open_drawing():
    phase("1. Open the drawing: Annotate Drawing, teddy_bear.png")
    yield from click_button("depict.annotate_drawing")
    yield from confirm_file(DRAWINGS / "teddy_bear.png", "DEPICT_OT_annotate_drawing")
    yield SETTLE
    s = settings()
    check(s.image is not None and s.image.name == "teddy_bear.png", "the drawing is the underlay")
    check(len(views()) == 2 and work_view()[2].view_perspective == 'CAMERA',
          "the left view looks through the drawing's camera, a second view checks the model")
    cube = bpy.data.objects["Cube"]
    check(cube.hide_get() and not cube.visible_get(), "the startup cube is hidden, not deleted")
    check(not views()[0].spaces.active.show_region_ui and views()[-1].spaces.active.show_region_ui,
          "the sidebar is in the checking view only")
    screenshot("tutorial_1_drawing.png")


def describe():
    phase("2. The Annotate tool: an open stroke, a closed stroke")
    yield from toolbar_picture()
    yield from pick_tool("depict.annotate_tool")
    s = settings()
    yield from HAND.drag([at(p) for p in ((332, 300), (342, 330), (350, 360), (354, 390))])
    check(len(s.primitives) == 1 and s.primitives[0].kind == 'CYLINDER', "the open stroke made a generalized cylinder")
    check(last_operator() == "DEPICT_OT_add_cylinder", f"Add Generalized Cylinder is the last operator ({last_operator()})")
    loop = [at((60 + 30 * np.cos(t), 380 + 20 * np.sin(t))) for t in np.linspace(0.0, 2.0 * np.pi, 13)]
    yield from HAND.drag(loop, steps=2)
    check(len(s.primitives) == 2 and s.primitives[1].kind == 'ELLIPSOID', "the closed stroke made an ellipsoid")
    check(last_operator() == "DEPICT_OT_add_ellipsoid", f"Add Ellipsoid is the last operator ({last_operator()})")
    yield from HAND.move_to(at((250, 120)))
    yield from HAND.press('F9')
    yield SETTLE
    screenshot("tutorial_2_f9.png")
    yield from HAND.move_to(at((20, 20)), 6)  # off the popup, which closes
    yield SETTLE
    yield from HAND.press('Z', ctrl=True)
    yield SETTLE
    s = settings()
    check(len(s.primitives) == 1 and s.primitives[0].kind == 'CYLINDER', "one Ctrl+Z takes the ellipsoid back")

    phase("2. Load: teddy_bear.json")
    yield from scroll_to_top(sidebar_area())
    yield from click_button("depict.load_annotations")
    yield from confirm_file(DRAWINGS / "teddy_bear.json", "DEPICT_OT_load_annotations")
    s = settings()
    kinds = [a.kind for a in s.annotations]
    check(len(s.primitives) == 12, f"twelve primitives ({len(s.primitives)})")
    check((kinds.count('CONNECTION'), kinds.count('ALIGNMENT'), kinds.count('MIRROR')) == (11, 1, 4),
          f"eleven connections, an alignment, four mirrors ({kinds})")
    check({"body", "head", "ear", "arm", "foot"} <= {o.name for o in parts().values()}, "the parts are meshes")
    yield SETTLE
    screenshot("tutorial_2_model.png")


def add_detail():
    phase("3. Select the head with the Select tool")
    yield from pick_tool("builtin.select_box")
    yield from HAND.click(at((184, 100)))
    head = part("head")
    check(bpy.context.view_layer.objects.active == head and head.select_get(), "the click selected the head")

    phase("3. Shading: the light, the brush")
    yield from fold_panel(0)  # Annotate, to see Shading's sub-panels
    screenshot("tutorial_folded.png")
    shading = bpy.context.scene.depict_shading
    co = yield from find(sidebar_area(), 'UI', "depict_shading.light_source")
    yield from HAND.move_to(co)
    for _ in range(3):
        if shading.light_source == 'DIRECTION':
            break
        yield from HAND.press('WHEELDOWNMOUSE', ctrl=True)
        yield SETTLE
    check(shading.light_source == 'DIRECTION', f"Ctrl+Wheel set Light to Direction ({shading.light_source})")
    co = yield from find(sidebar_area(), 'UI', "depict_shading.light_direction")
    yield from HAND.move_to(co)
    bpy.context.window_manager.clipboard = str(list(DEMO_LIGHT))  # as copied from the tutorial
    yield from HAND.press('V', ctrl=True)
    yield SETTLE
    wanted = Vector(DEMO_LIGHT).normalized()
    check(Vector(shading.light_direction).normalized().dot(wanted) > 0.9999,
          f"Ctrl+V pasted the demo's direction ({tuple(shading.light_direction)})")
    check(shading.kind == 'SHADING' and shading.mode == 'MULTIPLY' and shading.softness == 0.5,
          "Shading, Multiply and Softness 0.5 are the defaults")
    yield from type_into("depict_shading.value", "0.3")
    yield from type_into("depict_shading.width", "16")
    check(abs(shading.value - 0.3) < 1e-6 and abs(shading.width - 16.0) < 1e-6,
          f"typed Value 0.3, Width 16 ({shading.value}, {shading.width})")

    phase("3. Draw Strokes, in the checking view whose sidebar has the button: a drag over the left eye socket, Enter")
    plain = digest(head.data)
    co = yield from find(sidebar_area(), 'UI', "depict.shading_draw")
    yield from HAND.click(co)
    checking = sidebar_area()
    socket = [in_view(checking, on_surface(p)) for p in ((128, 122), (136, 114), (148, 112), (158, 118))]
    sidebar = region_of(checking, 'UI')
    check(all(region_of(checking).x < p.x < sidebar.x for p in socket), f"the eye socket shows in the checking view {[tuple(p) for p in socket]}, "
          f"left of the sidebar at x = {sidebar.x}")
    yield from HAND.move_to(socket[0])
    window().event_simulate('LEFTMOUSE', 'PRESS', x=int(HAND.co.x), y=int(HAND.co.y))
    yield STEP
    for p in socket[1:]:
        yield from HAND.move_to(p, 2)
    yield SETTLE
    screenshot("tutorial_3_preview.png")
    window().event_simulate('LEFTMOUSE', 'RELEASE', x=int(HAND.co.x), y=int(HAND.co.y))
    yield 1.0
    screenshot("tutorial_3_stroke.png")
    yield from HAND.press('RET')
    yield SETTLE
    head = part("head")
    check(len(head.depict_shading.strokes) == 1, f"the head's stroke list holds the stroke ({len(head.depict_shading.strokes)})")
    stroked = digest(head.data)
    check(stroked != plain, "the head's surface changed under the stroke")
    screenshot("tutorial_3_shading.png")
    yield from HAND.move_to(at((360, 40)))
    yield from HAND.press('Z', ctrl=True)
    yield SETTLE
    head = part("head")
    check(len(head.depict_shading.strokes) == 0 and digest(head.data) == plain, "Ctrl+Z undoes the stroke")
    yield from HAND.press('Z', ctrl=True, shift=True)
    yield SETTLE
    head = part("head")
    check(len(head.depict_shading.strokes) == 1 and digest(head.data) == stroked, "Ctrl+Shift+Z brings it back")

    phase("3. Second View")
    before = len(views())
    yield from click_button("depict.shading_second_view")
    yield SETTLE
    check(len(views()) == before + 1, f"Second View split a view ({len(views())} views)")
    new = next(a for a in views() if not a.spaces.active.region_3d.view_perspective == 'CAMERA'
               and a != views()[-1]) if len(views()) > 2 else views()[-1]
    harness.check_framed(new, [part("head")], "Second View", least=0.3)
    screenshot("tutorial_3_second_view.png")
    with bpy.context.temp_override(window=window(), area=new):
        bpy.ops.screen.area_close()  # Second View done: back to two views
    yield SETTLE


def texture():
    phase("4. Select the body; Texture: + (Add Texture), flower.png")
    yield from HAND.click(at((188, 262)))
    body = part("body")
    check(bpy.context.view_layer.objects.active == body, "the click selected the body")
    yield from click_button("depict.add_texture", columns=(-14,))
    yield from confirm_file(DRAWINGS / "flower.png", "DEPICT_OT_add_texture")
    body = part("body")
    check(len(body.data.depict_texture.layers) == 1, "the flower is a texture on the body")
    check(last_operator() == "DEPICT_OT_add_texture", f"Add Texture is the last operator, for F9 ({last_operator()})")
    check(work_view()[0].spaces.active.shading.color_type == 'TEXTURE', "the Solid view shows the texture")

    phase("4. Deform: a drag leaves a pin; a click selects it")
    yield SETTLE
    screenshot("tutorial_4_added.png")
    yield from pick_tool("depict.texture_deform_tool")
    layer = body.data.depict_texture.layers[0]
    yield from HAND.drag([at((172, 250)), at((186, 261)), at((200, 272))])
    layer = part("body").data.depict_texture.layers[0]
    check(len(layer.pins) == 1 and last_operator() == "DEPICT_OT_texture_deform",
          f"the drag left one pin and is Deform Texture ({len(layer.pins)}, {last_operator()})")
    yield from HAND.click(at((200, 272)))
    layer = part("body").data.depict_texture.layers[0]
    check(len(layer.pins) == 1 and layer.active_pin == 0, "a click on the pin selects it")
    yield from HAND.press('Z', ctrl=True)
    yield SETTLE
    check(len(part("body").data.depict_texture.layers[0].pins) == 0,
          "the click was no undo step of its own: one Ctrl+Z undoes the drag")
    yield from HAND.press('Z', ctrl=True, shift=True)
    yield SETTLE
    check(len(part("body").data.depict_texture.layers[0].pins) == 1, "Ctrl+Shift+Z brings the pin back")

    phase("4. Glue: a stroke over the flower's lower left, away from the pin")
    yield from pick_tool("depict.texture_glue_tool")
    yield from HAND.drag([at(p) for p in ((130, 315), (140, 318), (150, 318))])
    layer = part("body").data.depict_texture.layers[0]
    check(len(layer.glues) >= 1 and last_operator() == "DEPICT_OT_texture_glue",
          f"the stroke made a glue record ({len(layer.glues)}, {last_operator()})")
    check(len(layer.pins) == 1, f"the glue away from the pin keeps it ({len(layer.pins)} pins)")

    phase("4. Blend: a drag fades the flower's right edge")
    yield from pick_tool("depict.texture_blend_tool")
    mask = part("body").data.depict_texture.layers[0].mask
    alpha = np.empty(mask.size[0] * mask.size[1] * 4, dtype=np.float32)
    mask.pixels.foreach_get(alpha)
    opaque = float(alpha[3::4].mean())
    yield from HAND.drag([at(p) for p in ((215, 235), (218, 250), (220, 265))])
    mask = part("body").data.depict_texture.layers[0].mask
    mask.pixels.foreach_get(alpha)
    check(float(alpha[3::4].mean()) < opaque and last_operator() == "DEPICT_OT_texture_blend",
          f"the drag lowered the mask's alpha ({opaque:.4f} -> {alpha[3::4].mean():.4f})")
    screenshot("tutorial_4_texture.png")

    phase("4. Shading folded: the whole Texture panel shows (docs/texture.md's picture)")
    yield from fold_panel(1)
    yield SETTLE
    co = yield from sweep(sidebar_area(), 'UI', "depict.make_plastic", (0.5,))
    check(co is not None, "with Annotate and Shading folded, the Texture panel shows the active texture's state")
    checking = sidebar_area()
    harness.save_crop(screenshot("tutorial_4_panel.png"), "texture_panel.png",
                      (checking.x, checking.y, checking.x + checking.width, checking.y + checking.height))


def bake():
    phase("5. Bake to One Texture")
    body = part("body")
    uv_maps = len(body.data.uv_layers)
    yield from click_button("depict.bake_textures")
    yield from harness.wait_for(lambda: idle_after("DEPICT_OT_bake_textures"), 60)
    body = part("body")
    check(len(body.data.uv_layers) == uv_maps + 1 and last_operator() == "DEPICT_OT_bake_textures",
          f"a new UV map for the baked image ({[u.name for u in body.data.uv_layers]})")
    screenshot("tutorial_5_baked.png")


def scenario():
    harness.enable_addon()
    bpy.context.preferences.view.show_splash = False
    yield SETTLE
    yield from open_depict_tab()
    yield from open_drawing()
    yield from describe()
    yield from add_detail()
    yield from texture()
    yield from bake()


run(scenario(), "tutorial", WATCHDOG_SECONDS)
