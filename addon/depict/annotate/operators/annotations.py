# SPDX-License-Identifier: GPL-3.0-or-later
"""The annotations' operators (thesis §3.4.2): add one by primitive ids or over the selected parts, remove
one, edit a same-tilt / same-scale annotation's cross-section positions:

    bpy.ops.depict.add_annotation(kind='SAME_LENGTH', refs=[{"name": "", "primitive": 1, "t": 0.0},
                                                            {"name": "", "primitive": 2, "t": 0.0}])
"""

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty

from .. import api, model, schema
from ..properties import ANNOTATION_KINDS, SIDES, DepictRef, DepictStrokePoint
from . import base


class DEPICT_OT_add_annotation(base.ModelOperator, bpy.types.Operator):
    """Add an annotation relating primitives by id (connection, mirror, alignment, same length/tilt/scale)"""
    bl_idname = "depict.add_annotation"
    bl_label = "Add Annotation"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    kind: EnumProperty(name="Kind", items=ANNOTATION_KINDS)
    refs: CollectionProperty(type=DepictRef, name="Primitives",
                             description="Connection: the two primitives; mirror: the mirrored one; "
                                         "alignment: one or two; same-*: two or more (with t for tilt/scale)")
    sheet_owner: IntProperty(name="Sheet Owner", description="Mirror, alignment: whose symmetry sheet")
    curve: CollectionProperty(type=DepictStrokePoint, name="Connection Curve")
    units: EnumProperty(name="Units", items=base.UNITS, default='PIXELS')
    first_side: EnumProperty(name="First Side", items=SIDES)
    second_side: EnumProperty(name="Second Side", items=SIDES)
    with_attached: BoolProperty(name="With Attached Parts", default=True,
                                description="Mirror: copy the primitives attached to the mirrored one too")

    def run(self, context, an):
        ids = [r.primitive for r in self.refs]
        kind = self.kind.lower()
        if kind == schema.CONNECTION:
            if len(ids) != 2 or not len(self.curve):
                self.report({'ERROR'}, "A connection needs two primitives and a curve of at least one point")
                return {'CANCELLED'}
            d = api.connection(ids[0], ids[1], base.points(self, context, self.curve), self.first_side.lower(),
                               self.second_side.lower())
        elif kind == schema.MIRROR:
            if len(ids) != 1:
                self.report({'ERROR'}, "A mirror annotation mirrors one primitive across the sheet owner's sheet")
                return {'CANCELLED'}
            d = {"type": kind, "sheet_owner": self.sheet_owner, "primitive": ids[0],
                 "with_attached": self.with_attached}
        elif kind == schema.ALIGNMENT:
            d = {"type": kind, "sheet_owner": self.sheet_owner, "primitives": ids}
        elif kind == schema.SAME_LENGTH:
            d = {"type": kind, "primitives": ids}
        else:
            d = {"type": kind, "sections": [{"primitive": r.primitive, "t": r.t} for r in self.refs]}
        return api.add_annotation(self, context, an, d)


class DEPICT_OT_add_connection(base.ModelOperator, bpy.types.Operator):
    """Connect two primitives along a connection curve (thesis §3.4.2), as the Annotate tool's Shift stroke does"""
    bl_idname = "depict.add_connection"
    bl_label = "Add Connection"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    first: IntProperty(name="First", min=0, description="Id of the first primitive (the connection's parent)")
    second: IntProperty(name="Second", min=0, description="Id of the second primitive (attached to the first)")
    curve: CollectionProperty(type=DepictStrokePoint, name="Connection Curve",
                              description="Where the two surfaces meet; one point: the click variant")
    units: EnumProperty(name="Units", items=base.UNITS, default='PIXELS')
    first_side: EnumProperty(name="First Side", items=SIDES,
                             description="Which surface of the first primitive the curve lies on")
    second_side: EnumProperty(name="Second Side", items=SIDES,
                              description="Which surface of the second primitive the curve lies on")

    def draw(self, context):
        """The redo panel (F9) of a connection stroke: which primitives, on which of their sides."""
        names = {p.id: p.name for p in model.settings(context.scene).primitives}
        layout = self.layout
        layout.use_property_split = True
        for key, side in (("first", "first_side"), ("second", "second_side")):
            layout.prop(self, key, text=f"{key.title()} ({names.get(getattr(self, key), 'none')})")
            layout.prop(self, side)
        P = base.points(self, context, self.curve)
        if len(P):
            centre = model.drawing_to_pixels(context.scene, P.mean(axis=0))[0]
            layout.label(text=f"Curve: {len(P)} point(s) about pixel ({centre[0]:.0f}, {centre[1]:.0f})")

    def run(self, context, an):
        if not len(self.curve):
            self.report({'ERROR'}, "A connection needs a curve of at least one point")
            return {'CANCELLED'}
        d = api.connection(self.first, self.second, base.points(self, context, self.curve), self.first_side.lower(),
                           self.second_side.lower())
        return api.add_annotation(self, context, an, d)


class DEPICT_OT_annotate_selected(base.ModelOperator, bpy.types.Operator):
    """Mirror or align the selected parts on the active part's symmetry sheet, or give them the same length, tilt or scale"""
    bl_idname = "depict.annotate_selected"
    bl_label = "Annotate Selected"

    kind: EnumProperty(name="Kind", items=[k for k in ANNOTATION_KINDS if k[0] != 'CONNECTION'])
    t: FloatProperty(name="t", default=0.0, min=0.0, max=1.0,
                     description="Same tilt / scale: the cross-section's parameter on each cylinder")
    with_attached: BoolProperty(name="With Attached Parts", default=True,
                                description="Mirror: copy the primitives attached to the mirrored one too")

    def run(self, context, an):
        ids = []
        for obj in context.selected_objects:
            pid = obj.get(model.PRIMITIVE_KEY)
            if pid is not None and obj.get(model.MIRROR_KEY, -1) < 0 and pid not in ids:
                ids.append(int(pid))
        active = context.active_object
        owner = active.get(model.PRIMITIVE_KEY) if active is not None else None
        kind = self.kind.lower()
        if kind in (schema.MIRROR, schema.ALIGNMENT):
            if owner is None:
                self.report({'ERROR'}, "Make the part whose symmetry sheet is used the active object")
                return {'CANCELLED'}
            others = [i for i in ids if i != owner]
            if not others or (kind == schema.MIRROR and len(others) != 1) or len(others) > 2:
                self.report({'ERROR'}, "Select the part(s) to {} and then the sheet owner (active)".format(
                    "mirror (one)" if kind == schema.MIRROR else "align (one or two)"))
                return {'CANCELLED'}
            d = ({"type": kind, "sheet_owner": int(owner), "primitive": others[0],
                  "with_attached": self.with_attached} if kind == schema.MIRROR
                 else {"type": kind, "sheet_owner": int(owner), "primitives": others})
        else:
            if len(ids) < 2:
                self.report({'ERROR'}, "Select at least two parts (not mirrored copies)")
                return {'CANCELLED'}
            d = ({"type": kind, "primitives": ids} if kind == schema.SAME_LENGTH
                 else {"type": kind, "sections": [{"primitive": i, "t": self.t} for i in ids]})
        return api.add_annotation(self, context, an, d)


class DEPICT_OT_remove_annotation(base.ModelOperator, bpy.types.Operator):
    """Remove an annotation"""
    bl_idname = "depict.remove_annotation"
    bl_label = "Remove Annotation"

    index: IntProperty(name="Index", min=0)

    def run(self, context, an):
        if self.index >= len(model.settings(context.scene).annotations):
            self.report({'ERROR'}, f"No annotation {self.index}")
            return {'CANCELLED'}
        return api.apply_change(self, context, an, lambda scene: model.settings(scene).annotations.remove(self.index))


class DEPICT_OT_edit_annotation_section(base.ModelOperator, bpy.types.Operator):
    """Move, add or remove a cross-section position of a same-tilt or same-scale annotation"""
    bl_idname = "depict.edit_annotation_section"
    bl_label = "Edit Cross-Section Position"

    index: IntProperty(name="Annotation", min=0, description="Which annotation")
    action: EnumProperty(name="Action", items=(('SET', "Set t", "Move position `position` to t"),
                                               ('ADD', "Add", "Add primitive `primitive_id` at t"),
                                               ('REMOVE', "Remove", "Remove position `position`")))
    position: IntProperty(name="Position", min=0, description="Set, remove: which position")
    primitive_id: IntProperty(name="Primitive", min=0, description="Add: the primitive")
    t: FloatProperty(name="t", min=0.0, max=1.0, description="The cross-section's parameter on the spine")

    def invoke(self, context, event):
        if self.action == 'SET':  # from the panel: show the current t in a dialog
            sections = self._sections(context)
            if sections is not None and self.position < len(sections):
                self.t = sections[self.position]["t"]
            return context.window_manager.invoke_props_dialog(self)
        return self.execute(context)

    def _sections(self, context):
        annotations = model.settings(context.scene).annotations
        if self.index >= len(annotations) or annotations[self.index].kind not in ('SAME_TILT', 'SAME_SCALE'):
            return None
        return model.annotation_dict(annotations[self.index])["sections"]

    def run(self, context, an):
        sections = self._sections(context)
        if sections is None:
            self.report({'ERROR'}, f"Annotation {self.index} is not a same-tilt or same-scale annotation")
            return {'CANCELLED'}
        if self.action == 'ADD':
            if model.find_primitive(context.scene, self.primitive_id)[1] is None:
                self.report({'ERROR'}, f"No primitive with id {self.primitive_id}")
                return {'CANCELLED'}
            sections = sections + [{"primitive": self.primitive_id, "t": self.t}]
        elif self.position >= len(sections):
            self.report({'ERROR'}, f"Annotation {self.index} has no position {self.position}")
            return {'CANCELLED'}
        elif self.action == 'SET':
            sections = [dict(r, t=self.t) if i == self.position else r for i, r in enumerate(sections)]
        elif len(sections) <= 2:
            self.report({'ERROR'}, "A same-tilt or same-scale annotation keeps at least two positions; "
                                   "remove the annotation instead")
            return {'CANCELLED'}
        else:
            sections = [r for i, r in enumerate(sections) if i != self.position]
        item = model.settings(context.scene).annotations[self.index]
        d = dict(model.annotation_dict(item), sections=sections)
        return api.apply_change(self, context, an, lambda scene: model.set_annotation(
            model.settings(scene).annotations[self.index], d))


classes = (
    DEPICT_OT_add_annotation,
    DEPICT_OT_add_connection,
    DEPICT_OT_annotate_selected,
    DEPICT_OT_remove_annotation,
    DEPICT_OT_edit_annotation_section,
)
