# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate tool's context menu (right click): for the cross-section under the cursor, cross-section
keys from the palette or drawn, handles added there or the one under the cursor removed, and same-tilt /
same-scale annotations started there. The menu works on the active primitive at ``edit_t``
(properties.py), which the right click sets, so the panel's buttons and the menu act alike."""

import bpy

from .. import handles, model
from ..properties import SECTION_KEY_SHAPES
from . import viewport

_menu_handle = {}  # the handle under the mouse at the last right click: {"kind", "index"}


class DEPICT_OT_annotate_context_menu(viewport.ToolOperator, bpy.types.Operator):
    """The Annotate tool's context menu for the cross-section under the mouse (cross-sections, handles,
    same tilt / scale)"""
    bl_idname = "depict.annotate_context_menu"
    bl_label = "Annotate Context Menu"
    bl_options = {'INTERNAL'}

    def begin(self, context, event, an, view):
        xy, scale = view.xy(event), view.scale()
        _menu_handle.clear()
        if xy is not None and scale is not None:
            s = model.settings(context.scene)
            hit = handles.section_at(an, model.placed_primitives(context.scene), xy, viewport.PICK_RADIUS_PX * scale)
            if hit is not None:
                s.active_primitive, s.edit_t = hit[0], hit[1]
                if hit[2] is not None:
                    _menu_handle.update(kind=hit[2][0], index=hit[2][1])
        bpy.ops.wm.call_menu(name=DEPICT_MT_annotate_context.bl_idname)
        return {'FINISHED'}


class DEPICT_MT_section_palette(bpy.types.Menu):
    """Cross-section keys from the palette, at the active cylinder's edit t"""
    bl_idname = "DEPICT_MT_section_palette"
    bl_label = "Cross-Section from Palette"

    def draw(self, context):
        p = model.active_primitive(context.scene)
        if p is None or p.kind != 'CYLINDER':
            self.layout.label(text="Make a cylinder active first")
            return
        t = model.settings(context.scene).edit_t
        for shape, label, _description in SECTION_KEY_SHAPES:
            if shape == 'DRAWN':
                continue
            op = self.layout.operator("depict.edit_section_key", text=label)
            op.primitive_id, op.action, op.t, op.shape = p.id, 'ADD', t, shape


class DEPICT_MT_annotate_context(bpy.types.Menu):
    bl_idname = "DEPICT_MT_annotate_context"
    bl_label = "Annotate"

    def draw(self, context):
        layout = self.layout
        p = model.active_primitive(context.scene)
        if p is None:
            layout.label(text="Right-click a primitive's spine or handle")
            return
        t = model.settings(context.scene).edit_t
        layout.label(text=f"{p.name} (id {p.id})" + (f", t = {t:.2f}" if p.kind == 'CYLINDER' else ""))
        if p.kind == 'CYLINDER':
            layout.menu(DEPICT_MT_section_palette.bl_idname, icon='MESH_CIRCLE')
            op = layout.operator("depict.draw_cross_section", text="Draw Cross-Section...", icon='GREASEPENCIL')
            op.primitive_id, op.t = p.id, t
            layout.separator()
            for handle, label in (('SCALE', "Scale"), ('TILT', "Tilt"), ('DIRECTOR', "Symmetry Director")):
                op = layout.operator("depict.edit_handles", text=f"Add {label} Handle Here")
                op.primitive_id, op.action, op.handle, op.t = p.id, 'ADD', handle, t
            if _menu_handle:
                kind = _menu_handle["kind"]
                op = layout.operator("depict.edit_handles", text=f"Remove This {kind.title()} Handle", icon='X')
                op.primitive_id, op.action, op.handle, op.index = p.id, 'REMOVE', kind, _menu_handle["index"]
        layout.separator()
        for kind, label in (('SAME_TILT', "Same Tilt from Here..."), ('SAME_SCALE', "Same Scale from Here...")):
            op = layout.operator("depict.pick_sections", text=label)
            op.kind, op.start = kind, 'ACTIVE'


classes = (DEPICT_OT_annotate_context_menu, DEPICT_MT_section_palette, DEPICT_MT_annotate_context)
