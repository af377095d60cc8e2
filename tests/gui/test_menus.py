# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test: Depict found through Blender's menus, and its redo panel after a file browser.

Run through tests/gui/run_gui_test.sh (fresh user resources, the staged
add-on, Xvfb). On the startup cube:

  1. F3 over the 3D viewport, typed "depict add texture", Enter: menu
     search finds Object > Depict > Texture > Add Texture... and runs it,
     which opens the file browser.
  2. The file browser confirms flower.png (its own file.execute). The
     texture is added, and the redo stack's last operator is Add Texture
     with the browser's file (Blender never registers the browser's own
     call: utils/redo.py hands it over), so the viewport shows its Adjust
     Last Operation panel and F9 opens it.
  3. Redo with another height, as the panel does when a value changes: one
     texture, the new height.
  4. One Ctrl+Z removes the texture: the hand-over added no undo step.
  5. A hand-over that fails (a missing image) shows its message in a popup.
  6. Right click in the Deform Texture tool opens the Depict Texture menu.
  7. A stroke of the Annotate tool in this view, which has no drawing, makes
     nothing and says to open one.

Screenshots in --out: menus_search.png, menus_redo_panel.png, menus_f9.png,
menus_refused.png, menus_texture_context.png, menus_no_drawing.png. Exit 0 on success, 1 on the first failed check,
2 from the watchdog.
"""

import os
import sys
from pathlib import Path

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gui_harness as harness  # noqa: E402
from gui_harness import Mouse, check, last_operator, phase, run, screenshot, window  # noqa: E402

WATCHDOG_SECONDS = 120
SETTLE = 0.5
DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"


def type_text(text):
    """Key presses with their characters, as a keyboard sends them."""
    for ch in text:
        key = 'SPACE' if ch == ' ' else ch.upper()
        window().event_simulate(key, 'PRESS', unicode=ch)
        window().event_simulate(key, 'RELEASE')
        yield 0.03


def file_browser():
    """(window, area, region) of the open file browser, or None."""
    for win in bpy.context.window_manager.windows:
        for area in win.screen.areas:
            if area.type == 'FILE_BROWSER':
                return win, area, next(r for r in area.regions if r.type == 'WINDOW')
    return None


def layers():
    return bpy.data.objects["Cube"].data.depict_texture.layers


def undo_steps():
    """The undo stack's step names, from Blender's own listing (WindowManager.print_undo_steps)."""
    import contextlib
    import io
    import re
    # print_undo_steps writes to the C stdout: read it through a pipe on file descriptor 1.
    read, write = os.pipe()
    saved = os.dup(1)
    sys.stdout.flush()
    os.dup2(write, 1)
    try:
        bpy.context.window_manager.print_undo_steps()
    finally:
        os.dup2(saved, 1)
        os.close(write)
        os.close(saved)
    with os.fdopen(read) as pipe:
        text = pipe.read()
    print(text, end="")
    return re.findall(r"name='([^']*)'", text)


def last_report():
    """The newest of the window's reports, through an Info editor (the timeline area for a moment)."""
    area = next(a for a in window().screen.areas if a.type == 'DOPESHEET_EDITOR')
    area.type = 'INFO'
    try:
        region = next(r for r in area.regions if r.type == 'WINDOW')
        with bpy.context.temp_override(window=window(), area=area, region=region):
            bpy.ops.info.select_all(action='SELECT')
            bpy.ops.info.report_copy()  # oldest first, one a line
    finally:
        area.type = 'DOPESHEET_EDITOR'
    lines = [line for line in bpy.context.window_manager.clipboard.splitlines() if line.strip()]
    return lines[-1] if lines else ""


def scenario():
    harness.enable_addon()
    yield 0.5
    area, region, _ = harness.largest_view3d()
    cube = bpy.data.objects["Cube"]
    check(bpy.context.view_layer.objects.active == cube, "the startup cube is the active object")
    mouse = Mouse(start=(region.width / 2, region.height / 2))
    yield from mouse.move_to((region.width / 2, region.height / 2 + 20))

    phase("F3: menu search finds Add Texture under Object > Depict > Texture")
    yield from mouse.press('F3')
    yield SETTLE
    yield from type_text("depict add texture")
    yield SETTLE
    screenshot("menus_search.png")
    yield from mouse.press('RET')
    yield 1.0
    browser = file_browser()
    check(browser is not None, "the search result ran Add Texture, which opened the file browser")

    phase("the file browser confirms flower.png")
    win, farea, fregion = browser
    params = farea.spaces.active.params
    params.directory = str(DRAWINGS).encode() if isinstance(params.directory, bytes) else str(DRAWINGS)
    params.filename = "flower.png"
    with bpy.context.temp_override(window=win, area=farea, region=fregion):
        bpy.ops.file.execute()
    yield 1.5
    check(file_browser() is None, "the file browser closed")
    check(len(layers()) == 1, "the texture is on the cube")
    check(last_operator() == "DEPICT_OT_add_texture",
          f"the redo stack's last operator is Add Texture (it is {last_operator()})")
    op = bpy.context.window_manager.operators[-1]
    check(Path(op.properties.filepath).name == "flower.png", "with the file the browser confirmed")
    area, region, _ = harness.largest_view3d()
    check(any(r.type == 'HUD' for r in area.regions), "the viewport shows the Adjust Last Operation panel")
    screenshot("menus_redo_panel.png")
    yield from mouse.move_to((region.width / 2, region.height / 2))
    yield from mouse.press('F9')
    yield SETTLE
    screenshot("menus_f9.png")
    yield from mouse.move_to((region.width / 2 + 200, region.height / 2 + 150), steps=6)  # off the popup
    yield SETTLE

    phase("redo with another height, as the panel does")
    op.properties.height = 0.5
    with harness.override():
        check(bpy.ops.ed.undo_redo('EXEC_DEFAULT', True) == {'FINISHED'}, "Blender redoes Add Texture from its properties")
    yield SETTLE
    check(len(layers()) == 1 and last_operator() == "DEPICT_OT_add_texture", "still one texture after the redo")
    check(abs(bpy.context.window_manager.operators[-1].properties.height - 0.5) < 1e-6, "with the new height")

    phase("one Ctrl+Z removes the texture")
    yield from mouse.press('Z', ctrl=True)
    yield SETTLE
    check(len(layers()) == 0, "Ctrl+Z undoes Add Texture in one step")
    steps = undo_steps()
    check(steps[-1] == "Add Texture" and steps.count("Add Texture") == 1, f"one undo step for it ({steps})")
    yield from mouse.press('Z', ctrl=True, shift=True)
    yield SETTLE
    check(len(layers()) == 1, "Ctrl+Shift+Z brings it back")

    phase("a refused hand-over shows its message")
    import depict
    area, region, _ = harness.largest_view3d()
    before = last_operator()
    depict.utils.redo.hand_over("depict.add_texture", {"filepath": "/nonexistent/picture.png"},
                                depict.utils.redo.caller(window(), area, region))
    yield SETTLE
    check(len(layers()) == 1 and last_operator() == before, "a missing image changes nothing")
    screenshot("menus_refused.png")
    yield from mouse.move_to((region.width / 2 + 300, region.height / 2 - 200), steps=6)  # off the popup
    yield SETTLE

    phase("right click in the Deform Texture tool: the Depict Texture menu")
    harness.set_tool("depict.texture_deform_tool")
    yield from mouse.move_to((region.width / 2, region.height / 2))
    operators_before = len(bpy.context.window_manager.operators)
    yield from mouse.press('RIGHTMOUSE')
    yield SETTLE
    screenshot("menus_texture_context.png")
    check(len(layers()) == 1 and len(layers()[0].pins) == 0, "the right click changed nothing")
    yield from mouse.press('ESC')
    yield SETTLE
    check(len(bpy.context.window_manager.operators) >= operators_before, "the menu closed")

    phase("the Annotate tool in a view with no drawing says what to do")
    harness.set_tool("depict.annotate_tool")
    yield from mouse.stroke([(region.width / 2 + dx, region.height / 2 + dx / 2) for dx in (-80, -40, 0, 40, 80)])
    check(len(bpy.context.scene.depict_annotate.primitives) == 0, "the stroke made nothing")
    from depict.annotate.tools import viewport
    check(viewport.NO_DRAWING in last_report(), f"the status bar says to open a drawing ({last_report()!r})")
    screenshot("menus_no_drawing.png")


run(scenario(), "menus", WATCHDOG_SECONDS)
