# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate workspace tool (the toolbar's Annotate): its keymap, settings line and overlay, and the
work view's middle-mouse pan (operators/drawing.py)."""

import bpy

from ...icons import tool_icon
from ...utils import workspace_tools
from . import overlay, viewport

_overlay = None


class DEPICT_WT_annotate(bpy.types.WorkSpaceTool):
    bl_space_type = 'VIEW_3D'
    bl_context_mode = 'OBJECT'
    bl_idname = viewport.TOOL_ID
    bl_label = "Annotate"
    bl_description = ("Draw primitives over the drawing: an open stroke makes a generalized cylinder, "
                      "a closed one an ellipsoid. Drag handles to edit: scale (yellow), tilt (magenta), "
                      "end caps (green), symmetry director (purple), the spine itself (peeling)")
    bl_icon = tool_icon("depict.annotate")
    bl_widget = None
    bl_keymap = (
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS'}, None),
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS', "shift": True},
         {"properties": [("connect", True)]}),
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS', "ctrl": True},
         {"properties": [("oversketch", True)]}),
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS', "alt": True},
         {"properties": [("symmetric", True)]}),
        # The cross-section interactions (sections.py, context_menu.py).
        ("depict.annotate_context_menu", {"type": 'RIGHTMOUSE', "value": 'PRESS'}, None),
        ("depict.draw_cross_section", {"type": 'C', "value": 'PRESS', "alt": True}, None),
        ("depict.pick_sections", {"type": 'T', "value": 'PRESS', "alt": True},
         {"properties": [("kind", 'SAME_TILT')]}),
        ("depict.pick_sections", {"type": 'S', "value": 'PRESS', "alt": True},
         {"properties": [("kind", 'SAME_SCALE')]}),
    )

    def draw_settings(context, layout, tool):
        layout.label(text="Open stroke: cylinder, closed: ellipsoid; drag handles to edit; "
                          "Shift: connection, Ctrl: over-sketch, Alt: symmetric scale; "
                          "RMB: cross-section menu, Alt+C: draw cross-section, Alt+T / Alt+S: same tilt / scale")


_keymap_items = []


def register():
    global _overlay
    workspace_tools.register(DEPICT_WT_annotate, separator=True)
    _overlay = bpy.types.SpaceView3D.draw_handler_add(overlay.draw_overlay, (), 'WINDOW', 'POST_VIEW')
    keyconfig = bpy.context.window_manager.keyconfigs.addon
    if keyconfig is not None:  # None in background mode
        # Add-on items come before Blender's own: middle mouse pans the work view (operators/drawing.py) and
        # rotates everywhere else, where depict.work_view_pan's poll passes the event on.
        keymap = keyconfig.keymaps.new(name="3D View", space_type='VIEW_3D')
        _keymap_items.append((keymap, keymap.keymap_items.new("depict.work_view_pan", 'MIDDLEMOUSE', 'PRESS')))


def unregister():
    global _overlay
    for keymap, item in reversed(_keymap_items):
        try:
            keymap.keymap_items.remove(item)
        except (ReferenceError, RuntimeError):
            pass
    _keymap_items.clear()
    if _overlay is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_overlay, 'WINDOW')
        _overlay = None
    workspace_tools.unregister(DEPICT_WT_annotate)
