# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Depict" tab of the 3D viewport sidebar: one panel per system.

Texture (thesis ch. 1, direct texture placement), Shading (ch. 2,
shading-based surface editing) and Annotate (ch. 3, structured
annotations). Each panel shows the native core's problem first when the
core is unavailable, then hands its layout to its system's package
(``texture``, ``shading``, ``annotate``: ``draw_panel(layout, context)``).
"""

import textwrap

import bpy

from . import annotate, native, shading, texture

# Characters per line of a wrapped message; the sidebar is narrow.
_WRAP_WIDTH = 42


def draw_message(layout, message, icon='ERROR'):
    """Draw a long message as wrapped labels in a box."""
    box = layout.box()
    column = box.column(align=True)
    for i, line in enumerate(textwrap.wrap(message, _WRAP_WIDTH)):
        column.label(text=line, icon=icon if i == 0 else 'BLANK1')


def draw_native_status(layout):
    """Draw the native core's problem, if any. Returns True if it is usable."""
    problem = native.problem()
    if problem:
        draw_message(layout, problem)
    return problem is None


class _DepictPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Depict"


class DEPICT_PT_texture(_DepictPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_texture"
    bl_label = "Texture"

    def draw(self, context):
        layout = self.layout
        draw_native_status(layout)
        texture.draw_panel(layout, context)


class DEPICT_PT_shading(_DepictPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_shading"
    bl_label = "Shading"

    def draw(self, context):
        layout = self.layout
        draw_native_status(layout)
        shading.draw_panel(layout, context)


class DEPICT_PT_annotate(_DepictPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_annotate"
    bl_label = "Annotate"

    def draw(self, context):
        layout = self.layout
        draw_native_status(layout)
        annotate.draw_panel(layout, context)


classes = (
    DEPICT_PT_texture,
    DEPICT_PT_shading,
    DEPICT_PT_annotate,
)
