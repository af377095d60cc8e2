# SPDX-License-Identifier: GPL-3.0-or-later
"""The Texture panel's contents: the layer list (top = drawn on top), Add
Texture, the active texture's state, Make Plastic, Bake; and its sub-panels:
the glue records, the radius widget, tips."""

import bpy

from ..utils import ui
from .operators.glue import glue_label


def _right_of_name(row):
    """A list row's marks, as wide as they need, so the name before them keeps the rest."""
    marks = row.row(align=True)
    marks.alignment = 'RIGHT'
    return marks


class DEPICT_UL_textures(bpy.types.UIList):
    """Depict textures of a mesh, topmost first."""

    bl_idname = "DEPICT_UL_textures"

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        row = layout.row(align=True)
        if item.image is not None and item.image.preview is not None:
            row.label(text="", icon_value=item.image.preview.icon_id)
        else:
            row.label(text="", icon='TEXTURE')
        row.prop(item, "name", text="", emboss=False)
        marks = _right_of_name(row)
        if item.metric == 'TEXTURE':
            marks.label(text="", icon='MOD_SOFT')
        if len(item.pins):
            marks.label(text=str(len(item.pins)), icon='PINNED')

    def filter_items(self, context, data, propname):
        items = getattr(data, propname)
        count = len(items)
        # The last layer is drawn over the others: list it first.
        return [self.bitflag_filter_item] * count, list(reversed(range(count)))


class DEPICT_UL_texture_glues(bpy.types.UIList):
    """Glue records of a texture (brush strokes and radius rings), oldest first."""

    bl_idname = "DEPICT_UL_texture_glues"

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        row = layout.row(align=True)
        row.label(text=glue_label(data, index), icon='PROP_CON' if item.kind == 'RING' else 'BRUSH_DATA')
        faces = item.get("faces")
        _right_of_name(row).label(text=f"{len(faces) if faces is not None else 0} triangles")


classes = (DEPICT_UL_textures, DEPICT_UL_texture_glues)


def _count(n, noun):
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def active_layer(context):
    """The active mesh's active Depict texture, or None."""
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        return None
    settings = obj.data.depict_texture
    return settings.layers[settings.active_index] if 0 <= settings.active_index < len(settings.layers) else None


def draw(layout, context):
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        layout.label(text="Select a mesh to texture", icon='INFO')
        return
    settings = obj.data.depict_texture
    row = layout.row()
    row.template_list("DEPICT_UL_textures", "", settings, "layers", settings, "active_index", rows=3)
    column = row.column(align=True)
    column.operator("depict.add_texture", text="", icon='ADD')
    column.operator("depict.remove_texture", text="", icon='REMOVE')
    column.separator()
    column.operator("depict.move_texture_layer", text="", icon='TRIA_UP').direction = 'UP'
    column.operator("depict.move_texture_layer", text="", icon='TRIA_DOWN').direction = 'DOWN'

    layer = active_layer(context)
    if layer is None:
        ui.draw_message(layout, "Add Texture puts an image on the mesh around the point under the view "
                                       "centre; then place it, pin it and blend it right on the surface.",
                               icon='INFO')
        return
    box = layout.box()
    column = box.column(align=True)
    column.label(text=f"{_count(len(layer.pins), 'pin')}, {_count(len(layer.glues), 'glue record')}", icon='PINNED')
    column.label(text="Plastic" if layer.metric == 'TEXTURE' else "Elastic (springs back)",
                 icon='MOD_SOFT' if layer.metric == 'TEXTURE' else 'MOD_PHYSICS')
    ui.draw_wrapped(column, context, f"UV map: {layer.uv_map}", icon='GROUP_UVS', in_box=True)
    if layer.flipped_triangles:
        # The texture tools tint them in the viewport.
        column.label(text=f"{_count(layer.flipped_triangles, 'flipped triangle')} (folds)", icon='ERROR')
    else:
        column.label(text="No flipped triangles", icon='CHECKMARK')
    box.operator("depict.make_plastic", icon='MOD_SOFT')
    layout.prop(settings, "base_color")
    layout.operator("depict.bake_textures", icon='RENDER_STILL')


def draw_glue(layout, context):
    """The Glue sub-panel: the active texture's glue records, oldest first."""
    layer = active_layer(context)
    row = layout.row()
    row.template_list("DEPICT_UL_texture_glues", "", layer, "glues", layer, "active_glue", rows=2)
    column = row.column(align=True)
    column.operator("depict.remove_glue", text="", icon='REMOVE')
    column.operator("depict.clear_glue", text="", icon='X')


def draw_radius(layout, context):
    """The Radius Widget sub-panel: the ring around a pin that limits its drag."""
    layer = active_layer(context)
    layout.prop(layer, "use_radius", text="Use Radius")
    row = layout.row(align=True)
    row.active = layer.use_radius
    row.prop(layer, "radius_unit", expand=True)
    layout.prop(layer, "radius" if layer.radius_unit == 'VIEW' else "scene_radius")


def draw_tips(layout, context):
    ui.draw_wrapped(layout, context, "Drag features into place and release to pin them; glue protects "
                                            "areas; Make Plastic keeps a deformation without its pins. Every step "
                                            "is also a depict.* operator (docs/texture.md).", icon='INFO')
