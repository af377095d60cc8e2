# SPDX-License-Identifier: GPL-3.0-or-later
"""The Shading panel's contents and its sub-panels: Brush, Region and Refinement (folded), Light and
Material, What You See (folded), Strokes; and draw_brush, a stroke's brush (the Strokes sub-panel and
the Shading Stroke operator's redo panel). Long text wraps to the sidebar's width (draw_wrapped)."""

import bpy

from ..utils.ui import draw_message, draw_wrapped
from . import views

# What each mark over the model means (docs/shading.md, "What you see").
MARKS = (
    ("SHADING_RENDERED", "Grey: the shading the strokes edit (rho of the light and material below); "
                         "where the light does not reach, Ambient's fill light from the view shows the shape."),
    ("BRUSH_DATA", "Orange circle: the brush, as wide as the stroke. Orange line: the stroke being drawn; "
                   "it turns red when the live preview fails, and the header says why."),
    ("OUTLINER_OB_ARMATURE", "Coloured squares, lines and tick marks are the Annotate tool's handles and "
                             "annotations; they show while the Annotate tool is active."),
)


def draw_panel(layout, context):
    """The Shading panel's own rows (plain layout calls only; sub-panels hold the rest)."""
    settings = context.scene.depict_shading
    column = layout.column(align=True)
    column.operator("depict.shading_draw", text="Draw Strokes", icon='BRUSH_DATA')
    column.prop(settings, "display", text="Shading Edit Display", icon='SHADING_RENDERED')
    column.operator("depict.shading_second_view", text="Second View", icon='WINDOW')
    layout.operator("depict.analyze_mesh", icon='MOD_SMOOTH')


def draw_brush(layout, brush):
    """A stroke's brush (a recorded stroke, or the Shading Stroke operator's
    redo panel): kind, width, softness, then what only shading strokes use."""
    layout.prop(brush, "kind")
    layout.prop(brush, "width")
    layout.prop(brush, "softness")
    shading_only = layout.column()
    shading_only.active = brush.kind == 'SHADING'
    for name in ("mode", "value", "opacity"):
        shading_only.prop(brush, name)
    layout.prop(brush, "flip_slope")


class _SubPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Depict"
    bl_parent_id = "DEPICT_PT_shading"


class DEPICT_PT_shading_brush(_SubPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_shading_brush"
    bl_label = "Brush"

    def draw(self, context):
        settings = context.scene.depict_shading
        layout = self.layout
        layout.use_property_split = True
        layout.prop(settings, "kind")
        column = layout.column()
        column.prop(settings, "width")
        column.prop(settings, "softness")
        shading = column.column()
        shading.active = settings.kind == 'SHADING'
        shading.prop(settings, "mode")
        shading.prop(settings, "value")
        shading.prop(settings, "opacity")
        # Checkboxes take the whole width: beside a split's label column their names would clip.
        flags = layout.column()
        flags.use_property_split = False
        flags.prop(settings, "pressure_width")
        flags.prop(settings, "live_preview")


class DEPICT_PT_shading_region(_SubPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_shading_region"
    bl_label = "Region and Refinement"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        settings = context.scene.depict_shading
        layout = self.layout
        layout.prop(settings, "roi_radius")
        layout.prop(settings, "refine")
        row = layout.row()
        row.active = settings.refine
        row.prop(settings, "refine_pixels")
        layout.prop(settings, "frozen", text="")
        if settings.frozen == 'GROUP' and context.active_object is not None:
            layout.prop_search(settings, "frozen_group", context.active_object, "vertex_groups", text="")


class DEPICT_PT_shading_widget(_SubPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_shading_widget"
    bl_label = "Light and Material"

    def draw(self, context):
        settings = context.scene.depict_shading
        layout = self.layout
        layout.use_property_split = True
        layout.prop(settings, "light_source")
        if settings.light_source == 'SUN':
            lamp = views.sun_lamp(context)
            if lamp is None:
                draw_wrapped(layout, context, "No Sun lamp in the scene", icon='ERROR')
            else:
                draw_wrapped(layout, context, f"Light: {lamp.name}", icon='LIGHT_SUN')
        if settings.light_source == 'DIRECTION':
            layout.prop(settings, "light_direction", text="")
        layout.prop(settings, "ambient")
        layout.prop(settings, "glossiness")
        layout.prop(settings, "exponent")


class DEPICT_PT_shading_marks(_SubPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_shading_marks"
    bl_label = "What You See"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        for icon, text in MARKS:
            draw_wrapped(self.layout, context, text, icon=icon)


class DEPICT_UL_shading_strokes(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        icons = {'SHADING': 'BRUSH_DATA', 'SILHOUETTE': 'MOD_OUTLINE', 'HIGHLIGHT_MOTION': 'LIGHT_SUN'}
        row = layout.row(align=True)
        label = f"{index + 1}. {item.bl_rna.properties['kind'].enum_items[item.kind].name}"
        if item.kind == 'SHADING':
            label += f" {item.mode.lower()} {item.value:.2f}"
        row.label(text=label, icon=icons.get(item.kind, 'BRUSH_DATA'))
        row.prop(item, "flip_slope", text="", icon='ARROW_LEFTRIGHT', emboss=False)


class DEPICT_PT_shading_strokes(_SubPanel, bpy.types.Panel):
    bl_idname = "DEPICT_PT_shading_strokes"
    bl_label = "Strokes"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH'

    def draw(self, context):
        obj = context.active_object
        state = obj.depict_shading
        layout = self.layout
        row = layout.row()
        row.template_list("DEPICT_UL_shading_strokes", "", state, "strokes", state, "active_stroke", rows=4)
        side = row.column(align=True)
        side.operator("depict.shading_stroke_delete", text="", icon='REMOVE')
        side.operator("depict.shading_flip_slope", text="", icon='ARROW_LEFTRIGHT')
        side.separator()
        side.operator("depict.shading_strokes_clear", text="", icon='TRASH')
        if state.message:
            draw_message(layout, state.message)
        if 0 <= state.active_stroke < len(state.strokes):
            item = state.strokes[state.active_stroke]
            column = layout.column()
            column.use_property_split = True
            draw_brush(column, item)
            if item.summary:
                draw_wrapped(layout, context, item.summary, icon='INFO')


classes = (DEPICT_UL_shading_strokes,)
# Sub-panels of the add-on's Shading panel (interface.py), which registers after the systems'
# classes: __init__.register() registers them after it.
SUB_PANELS = (
    DEPICT_PT_shading_brush,
    DEPICT_PT_shading_region,
    DEPICT_PT_shading_widget,
    DEPICT_PT_shading_marks,
    DEPICT_PT_shading_strokes,
)
