# SPDX-License-Identifier: GPL-3.0-or-later
"""GUI test: the Depict tab's text fits the sidebar at Blender's default width.

Run through tests/gui/run_gui_test.sh. The teddy bear's annotations are
loaded and a textured mesh made active; the sidebar opens on the Depict tab
(Ctrl+Wheel over the tabs). In the sidebar region Blender drew, at the width
and UI scale it reports, every label and button of the Annotate and Texture
panels and their sub-panels fits the width its row gives it (measured with
blf, as tests/blender/test_panel_text.py does headless), and the long hints
are wrapped into several lines. Screenshots in --out: panel_text.png, then a page down
each: panel_text_1.png ... panel_text_4.png.
"""

import os
import sys
from pathlib import Path
from types import SimpleNamespace

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "blender"))
import gui_harness as harness  # noqa: E402
from gui_harness import check, phase, run, window  # noqa: E402

WATCHDOG_SECONDS = 120
SETTLE = 0.5
TEDDY = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings" / "teddy_bear.json"


def sidebar():
    area, _, _ = harness.largest_view3d()
    return area, next(r for r in area.regions if r.type == 'UI')


def scenario():
    phase("the teddy bear's model and the sidebar's Depict tab")
    harness.enable_addon()
    import test_panel_text as text_check
    from depict.utils import ui as interface
    text_check.MARGINS = interface
    check(bpy.ops.depict.load_annotations(filepath=str(TEDDY)) == {'FINISHED'}, "the teddy bear loads")
    area, region = sidebar()
    area.spaces.active.show_region_ui = True
    yield SETTLE
    area, region = sidebar()
    tabs = (region.x + region.width - 10, region.y + region.height - 80)
    for _ in range(3):  # Item -> Tool -> View -> Depict
        window().event_simulate('MOUSEMOVE', 'NOTHING', x=tabs[0], y=tabs[1])
        yield 0.1
        window().event_simulate('WHEELDOWNMOUSE', 'PRESS', x=tabs[0], y=tabs[1], ctrl=True)
        yield SETTLE
    harness.screenshot("panel_text.png")
    for page in range(1, 5):  # a page down the sidebar at a time, to the Texture panel's end
        with bpy.context.temp_override(window=window(), area=area, region=region):
            bpy.ops.view2d.scroll_down(page=True)
        yield SETTLE
        harness.screenshot(f"panel_text_{page}.png")

    phase("every text fits the width Blender reports")
    area, region = sidebar()
    scale = bpy.context.preferences.system.ui_scale
    check(abs(region.width - 220 * scale) <= 1, f"the sidebar has its default width ({region.width} px, scale {scale})")
    with bpy.context.temp_override(window=window(), area=area, region=region):
        for name in ("DEPICT_PT_annotate", "DEPICT_PT_texture"):
            recorder = text_check.WidthRecorder()
            panel = getattr(bpy.types, name)
            panel.draw(SimpleNamespace(layout=recorder), bpy.context)
            for sub in (getattr(bpy.types, n) for n in dir(bpy.types) if n.startswith("DEPICT_PT_")):
                if getattr(sub, "bl_parent_id", "") == name and (not hasattr(sub, "poll") or sub.poll(bpy.context)):
                    sub.draw(SimpleNamespace(layout=recorder), bpy.context)
            found = text_check.clipped(recorder, (region.width - interface.PANEL_MARGIN * scale) / scale)
            check(not found, f"{name}: no clipped text ({found})")
            texts = list(recorder.texts())
            check(len(texts) > 5, f"{name} drew its texts ({len(texts)})")
        hint = interface.wrap("Drag features into place and release to pin them; glue protects areas",
                              interface.label_width(bpy.context), scale)
        check(len(hint) > 1, f"a long hint wraps at the sidebar's width ({hint})")


run(scenario(), "panel text", WATCHDOG_SECONDS)
