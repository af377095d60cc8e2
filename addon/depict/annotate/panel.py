# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate panel of the Depict sidebar and its sub-panels (interface.py makes the panels): the
drawing and the model's status, the primitives list with the active one's parameters, the annotations,
and what the parts make (armature, one surface, colours)."""

import bpy

from ..utils import ui
from . import model, schema
from .model import settings


class DEPICT_UL_primitives(bpy.types.UIList):
    """The model's primitives: id, name, kind."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        icon = 'MESH_CYLINDER' if item.kind == 'CYLINDER' else 'MESH_UVSPHERE'
        split = layout.split(factor=0.4)  # the id is short: leave the name the rest
        split.label(text=f"{item.id}", icon=icon)
        split.prop(item, "name", text="", emboss=False)


def draw_cylinder(col, s, p, d):
    """The active cylinder's handles and cross-section keys: add at the edit t, remove any (§3.4.1)."""
    col.prop(s, "edit_t")
    row = col.row(align=True)
    row.label(text="Add:")
    for handle, label in (('SCALE', "Scale"), ('TILT', "Tilt"), ('DIRECTOR', "Director")):
        op = row.operator("depict.edit_handles", text=label)
        op.primitive_id, op.action, op.handle, op.t = p.id, 'ADD', handle, s.edit_t
    for key, handle, label in (("scale_handles", 'SCALE', "Scale"), ("tilt_handles", 'TILT', "Tilt"),
                               ("director_handles", 'DIRECTOR', "Director")):
        col.label(text=f"{label} handles at t:")
        row = col.row(align=True)
        for i, h in enumerate(d[key]):  # the core refuses to remove the last one of a type
            op = row.operator("depict.edit_handles", text=f"{h['t']:.2f}", icon='X')
            op.primitive_id, op.action, op.handle, op.index = p.id, 'REMOVE', handle, i
    col.prop(p, "section_shape")
    for i, key in enumerate(d["sections"]):
        row = col.row(align=True)
        row.label(text=f"t = {key['t']:.2f}: {key.get('shape', 'drawn').replace('_', ' ')}", icon='MESH_CIRCLE')
        op = row.operator("depict.edit_section_key", text="", icon='X')
        op.primitive_id, op.action, op.index = p.id, 'REMOVE', i
    row = col.row(align=True)
    row.menu("DEPICT_MT_section_palette", text="Add Section", icon='MESH_CIRCLE')
    op = row.operator("depict.draw_cross_section", text="Draw", icon='GREASEPENCIL')
    op.primitive_id, op.t = p.id, s.edit_t
    col.prop(p, "cap_start")
    col.prop(p, "cap_end")


def draw_positions(layout, index, sections):
    """A same-tilt / same-scale annotation's cross-sections: each one's t (a dialog) and remove."""
    for k, ref in enumerate(sections):
        row = layout.row(align=True)
        row.label(text=f"primitive {ref['primitive']}", icon='BLANK1')
        op = row.operator("depict.edit_annotation_section", text=f"t = {ref['t']:.2f}")
        op.index, op.action, op.position = index, 'SET', k
        op = row.operator("depict.edit_annotation_section", text="", icon='X')
        op.index, op.action, op.position = index, 'REMOVE', k


def has_annotate(context):
    """The sub-panels' poll: the scene has Depict's model data."""
    return context.scene is not None and hasattr(context.scene, "depict_annotate")


def draw(layout, context):
    """The Annotate panel's own rows: the drawing, load/save, rebuild, the model's status."""
    if not has_annotate(context):
        return
    s = settings(context.scene)
    col = layout.column(align=True)
    col.operator("depict.annotate_drawing", icon='IMAGE_REFERENCE')
    row = col.row(align=True)
    row.operator("depict.load_annotations", icon='IMPORT', text="Load")
    row.operator("depict.save_annotations", icon='EXPORT', text="Save")
    col.operator("depict.rebuild_model", icon='FILE_REFRESH')
    if s.image is not None:
        ui.draw_wrapped(layout, context, f"{s.image.name}: {s.width} x {s.height} px", icon='IMAGE_DATA')
    ui.draw_hint(layout, context, "Annotate tool: strokes make primitives", icon='GREASEPENCIL')
    if s.status:
        ui.draw_wrapped(layout, context, s.status, icon='INFO')


def draw_primitives(layout, context):
    """The Primitives sub-panel: the list and the active primitive's parameters."""
    scene = context.scene
    s = settings(scene)
    row = layout.row()
    row.template_list("DEPICT_UL_primitives", "", s, "primitives", s, "active_primitive", rows=3)
    p = model.active_primitive(scene)
    if p is not None:
        row.operator("depict.remove_primitive", text="", icon='X').primitive_id = p.id
        col = layout.column(align=True)
        if p.kind == 'CYLINDER':
            draw_cylinder(col, s, p, model.primitive_dict(p))
        else:
            for key in ("major", "minor", "angle", "tilt"):  # the fitted ellipse, editable after the stroke
                col.prop(p, key)
            col.label(text=p.bl_rna.properties["sheet"].name + ":")  # its items are long: a line of their own
            col.prop(p, "sheet", text="")
        col.prop(p, "depth")


def draw_annotations(layout, context):
    """The Annotations sub-panel: each annotation with its options, then new ones over the selected parts."""
    s = settings(context.scene)
    if not s.annotations:
        layout.label(text="No annotations")
    for i, a in enumerate(s.annotations):
        row = layout.row(align=True)
        row.alert = bool(a.status)
        row.label(text=schema.describe(model.annotation_dict(a)), icon='ERROR' if a.status else 'LINKED')
        row.operator("depict.remove_annotation", text="", icon='X').index = i
        if a.kind == 'CONNECTION':
            # Which surface of each primitive the connection curve lies on (§3.4: front or back).
            row = layout.row(align=True)
            row.label(text="", icon='BLANK1')
            row.prop(a, "first_side", text="")
            row.prop(a, "second_side", text="")
        if a.kind in ('SAME_TILT', 'SAME_SCALE'):
            draw_positions(layout, i, model.annotation_dict(a)["sections"])
        if a.kind == 'MIRROR':
            row = layout.row(align=True)
            row.label(text="", icon='BLANK1')
            row.prop(a, "with_attached")
        if a.status:
            ui.draw_wrapped(layout, context, a.status, icon='BLANK1')
    ui.draw_wrapped(layout, context, "New, over the selected parts (the active one owns a sheet):")
    col = layout.column(align=True)
    for kinds in ((('MIRROR', "Mirror"), ('ALIGNMENT', "Align"), ('SAME_LENGTH', "Length")),
                  (('SAME_TILT', "Same Tilt"), ('SAME_SCALE', "Same Scale"))):
        row = col.row(align=True)
        for kind, label in kinds:
            row.operator("depict.annotate_selected", text=label).kind = kind


def draw_parts(layout, context):
    """The parts' sub-panel: armature, one surface and the drawing's colours, made from the parts."""
    s = settings(context.scene)
    col = layout.column(align=True)
    col.operator("depict.make_armature", icon='ARMATURE_DATA')
    row = col.row(align=True)
    row.operator("depict.make_surface", icon='MOD_REMESH')
    if s.surface is not None:
        row.operator("depict.remove_surface", text="", icon='X')
        col.prop(s, "blend_radius")
    col.operator("depict.project_drawing", icon='BRUSH_DATA')


classes = (DEPICT_UL_primitives,)
