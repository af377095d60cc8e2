# SPDX-License-Identifier: GPL-3.0-or-later
"""The Shading Stroke toolbar tool (Object Mode): a left drag draws one stroke with
depict.shading_draw (single), F resizes the brush, right click opens the shading menu.
While it is the active tool, the viewport shows the Shading Edit display (display.tool_active)."""

import bpy

from ...icons import tool_icon
from ...utils import workspace_tools
from .. import display


class DepictShadingStrokeTool(bpy.types.WorkSpaceTool):
    """The brush in the 3D viewport's toolbar (Object Mode): drag to draw one stroke."""

    bl_space_type = 'VIEW_3D'
    bl_context_mode = 'OBJECT'
    bl_idname = display.TOOL_IDNAME
    bl_label = "Shading Stroke"
    bl_description = ("Draw shading, silhouette and highlight-motion strokes on the active mesh's shaded "
                      "image; the surface changes to match (Depict, thesis ch. 2)")
    bl_icon = tool_icon("depict.shading")
    bl_keymap = (
        ("depict.shading_draw", {"type": 'LEFTMOUSE', "value": 'PRESS'}, {"properties": [("single", True)]}),
        # F: Blender's own radial control on the brush width.
        ("wm.radial_control", {"type": 'F', "value": 'PRESS'},
         {"properties": [("data_path_primary", "scene.depict_shading.width")]}),
        # Right click: the shading menu (the stroke list, the second view).
        ("wm.call_menu", {"type": 'RIGHTMOUSE', "value": 'PRESS'}, {"properties": [("name", "DEPICT_MT_shading")]}),
    )

    def draw_settings(context, layout, tool):
        settings = context.scene.depict_shading
        layout.prop(settings, "kind", text="")
        layout.prop(settings, "width")
        layout.prop(settings, "softness")
        if settings.kind == 'SHADING':
            layout.prop(settings, "mode", text="")
            layout.prop(settings, "value")
            layout.prop(settings, "opacity")


def register():
    workspace_tools.register(DepictShadingStrokeTool, separator=True)


def unregister():
    workspace_tools.unregister(DepictShadingStrokeTool)
