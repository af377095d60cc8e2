# SPDX-License-Identifier: GPL-3.0-or-later
"""The primitives' operators: add a cylinder or an ellipsoid, remove one, drag a handle, add or remove
handles and cross-section keys, rebuild the model. Each is one undo step (annotate.api's edits):

    bpy.ops.depict.add_cylinder(points=[{"name": "", "co": (100, 300)}, {"name": "", "co": (400, 300)}])
"""

import bpy
import numpy as np
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, StringProperty)

from .. import api, handles, model, schema
from ..messages import explain
from ..properties import SECTION_KEY_SHAPES, DepictStrokePoint
from . import base


class DEPICT_OT_add_cylinder(base.ModelOperator, bpy.types.Operator):
    """Add a generalized cylinder from a spine stroke (thesis §3.4.1 defaults)"""
    bl_idname = "depict.add_cylinder"
    bl_label = "Add Generalized Cylinder"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    points: CollectionProperty(type=DepictStrokePoint, name="Spine Points")
    units: EnumProperty(name="Units", items=base.UNITS, default='PIXELS')
    exact_spine: BoolProperty(name="Exact Spine", default=False,
                              description="Use the points as the spine as they are (>= 3), instead of "
                                          "cleaning, smoothing and resampling them as a stroke")
    scale: FloatProperty(name="Scale", default=0.0, min=0.0,
                         description="Cross-section radius, in the operator's units (pixels or world); "
                                     "0: fitted to the drawing (see create_cylinder)")
    tilt: FloatProperty(name="Tilt", default=0.0, min=-1.5, max=1.5, subtype='ANGLE',
                        description="Tilt of both end cross-sections")
    primitive_id: IntProperty(name="Id", default=0, min=0, description="0: the next free id")
    name: StringProperty(name="Name", default="")

    def draw(self, context):
        """The redo panel (F9) of a stroke's cylinder: what is left to adjust."""
        base.draw_redo(self.layout, self, ("scale", "tilt", "name"))

    def run(self, context, an):
        P = base.points(self, context, self.points)
        scale = self.scale
        if self.units == 'PIXELS':
            scale *= model.double(model.settings(context.scene), "pixel_size")
        return api.create_cylinder(self, context, an, P, exact=self.exact_spine, scale=scale, tilt=self.tilt,
                               pid=self.primitive_id, name=self.name)


class DEPICT_OT_add_ellipsoid(base.ModelOperator, bpy.types.Operator):
    """Add an ellipsoid from a stroke fitted by least squares to an ellipse, or from its axes"""
    bl_idname = "depict.add_ellipsoid"
    bl_label = "Add Ellipsoid"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    points: CollectionProperty(type=DepictStrokePoint, name="Stroke")
    units: EnumProperty(name="Units", items=base.UNITS, default='PIXELS')
    center: FloatVectorProperty(name="Center", size=2, description="Without a stroke: the ellipse centre")
    major: FloatProperty(name="Major", default=0.0, min=0.0, description="Without a stroke: semi-major axis")
    minor: FloatProperty(name="Minor", default=0.0, min=0.0, description="Without a stroke: semi-minor axis")
    angle: FloatProperty(name="Angle", default=0.0, subtype='ANGLE', description="Without a stroke: major direction")
    tilt: FloatProperty(name="Tilt", default=0.0, min=-1.5, max=1.5, subtype='ANGLE')
    primitive_id: IntProperty(name="Id", default=0, min=0, description="0: the next free id")
    name: StringProperty(name="Name", default="")

    def draw(self, context):
        """The redo panel (F9): a stroke's ellipsoid keeps its fitted axes; one from its axes shows them."""
        axes = () if len(self.points) else ("units", "center", "major", "minor", "angle")
        base.draw_redo(self.layout, self, (*axes, "tilt", "name"))

    def run(self, context, an):
        scene = context.scene
        if len(self.points):
            return api.create_ellipsoid(self, context, an, base.points(self, context, self.points), self.tilt,
                                    self.primitive_id, self.name)
        if self.minor <= 0 or self.major < self.minor:  # NaN passes: add_new names it
            self.report({'ERROR'}, "An ellipsoid needs a stroke, or 0 < minor <= major")
            return {'CANCELLED'}
        c = np.array(self.center, dtype=np.float64)
        scale = 1.0
        if self.units == 'PIXELS':
            c = model.pixels_to_drawing(scene, c)[0]
            scale = model.double(model.settings(scene), "pixel_size")
        d = {"type": schema.ELLIPSOID, "center": c.tolist(), "major": self.major * scale,
             "minor": self.minor * scale, "angle": -self.angle if self.units == 'PIXELS' else self.angle,
             "tilt": float(self.tilt), "depth": 0.0}
        return api.add_new(self, context, an, d, self.primitive_id, self.name)


class DEPICT_OT_remove_primitive(base.ModelOperator, bpy.types.Operator):
    """Remove a primitive; annotations that refer to it are kept and flagged"""
    bl_idname = "depict.remove_primitive"
    bl_label = "Remove Primitive"

    primitive_id: IntProperty(name="Id", min=0)

    def run(self, context, an):
        index, item = model.find_primitive(context.scene, self.primitive_id)
        if item is None:
            self.report({'ERROR'}, f"No primitive with id {self.primitive_id}")
            return {'CANCELLED'}
        return api.apply_change(self, context, an, lambda scene: model.settings(scene).primitives.remove(index))


class DEPICT_OT_rebuild_model(base.ModelOperator, bpy.types.Operator):
    """Regenerate the model's meshes from its primitives and annotations"""
    bl_idname = "depict.rebuild_model"
    bl_label = "Rebuild Model"

    def run(self, context, an):
        return api.apply_change(self, context, an, lambda scene: None)


HANDLE_KINDS = (
    ('SCALE', "Scale", ""), ('TILT', "Tilt", ""), ('CAP', "End Cap", ""), ('SPINE', "Spine", "Peel the spine"),
    ('DIRECTOR', "Symmetry Director", "Turn the symmetry director out of the image plane"),
    ('MOVE', "Move", "Ellipsoid centre"),
    ('MAJOR', "Major Axis", "Ellipsoid: the end of its 2D major axis (length and direction)"),
    ('MINOR', "Minor Axis", "Ellipsoid: the end of its 2D minor axis (length)"),
)


_HANDLE_LABELS = {kind: label for kind, label, _description in HANDLE_KINDS}


class DEPICT_OT_drag_handle(base.ModelOperator, bpy.types.Operator):
    """Drag a primitive's handle to a point, as the annotate tool does (see handles.py); ``value`` or ``angle``,
    when given, then sets the number the handle stands for (a scale, an end cap, an axis, a tilt or director angle)"""
    bl_idname = "depict.drag_handle"
    bl_label = "Drag Handle"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    primitive_id: IntProperty(name="Id", min=0)
    handle: EnumProperty(name="Handle", items=HANDLE_KINDS)
    index: IntProperty(name="Index", min=0, description="Handle index; end 0/1 for a cap")
    side: IntProperty(name="Side", default=1, min=-1, max=1, description="Scale handle side, +1 or -1")
    grab_t: FloatProperty(name="Grab t", min=0.0, max=1.0, description="Spine: where it is grabbed")
    target: FloatVectorProperty(name="Target", size=2)
    units: EnumProperty(name="Units", items=base.UNITS, default='WORLD')
    symmetric: BoolProperty(name="Symmetric", description="Scale: keep the spine, move both silhouettes")
    value: FloatProperty(name="Value", min=0.0,
                         description="The handle's value after the drag: a scale or an axis (world units), "
                                     "an end cap's protrusion (times the end scale)")
    angle: FloatProperty(name="Angle", subtype='ANGLE',
                         description="The handle's angle after the drag: a tilt or the symmetry director's")

    def draw(self, context):
        """The redo panel (F9) of a handle drag: the primitive, the handle (and its t) and its value."""
        layout = self.layout
        layout.use_property_split = True
        _index, item = model.find_primitive(context.scene, self.primitive_id)
        if item is None:
            layout.prop(self, "primitive_id")
            return
        p, label = model.primitive_dict(item), _HANDLE_LABELS[self.handle]
        try:
            t = handles.handle_t(p, self.handle, self.index)
        except IndexError:
            t = None
        layout.label(text=f"{item.name}: {label}" + ("" if t is None else f" at t = {t:.2f}"))
        if handles.has_value(p, self.handle):
            layout.prop(self, "angle" if self.handle in handles.ANGLE_HANDLES else "value", text=label)
        else:  # a point: where it went
            layout.prop(self, "target")
            if self.handle == 'SPINE':
                layout.prop(self, "grab_t")
        if self.handle == 'SCALE':
            layout.prop(self, "symmetric")

    def run(self, context, an):
        scene = context.scene
        index, item = model.find_primitive(scene, self.primitive_id)
        if item is None:
            self.report({'ERROR'}, f"No primitive with id {self.primitive_id}")
            return {'CANCELLED'}
        target = np.array(self.target, dtype=np.float64)
        if self.units == 'PIXELS':
            target = model.pixels_to_drawing(scene, target)[0]
        p = model.primitive_dict(item)
        name = "angle" if self.handle in handles.ANGLE_HANDLES else "value"
        try:
            q = handles.drag(an, p, self.handle, self.index, self.side, self.grab_t, target, self.symmetric)
            value = getattr(self, name)
            # A value as the drag left it (single precision, as properties are) keeps the drag's own.
            if self.properties.is_property_set(name) and \
                    np.float32(value) != np.float32(handles.handle_value(q, self.handle, self.index)):
                q = handles.with_value(q, self.handle, self.index, value)
                schema.check_primitive(q)  # NaN or inf, named by field
        except (ValueError, IndexError) as error:
            self.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        return api.replace_primitive(self, context, an, index, q)


class DEPICT_OT_oversketch_spine(base.ModelOperator, bpy.types.Operator):
    """Redraw part of a cylinder's spine (thesis §3.4.1): the stroke replaces the spine between its ends, or
    continues it from the end it starts or ends near"""
    bl_idname = "depict.oversketch_spine"
    bl_label = "Over-Sketch Spine"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    primitive_id: IntProperty(name="Id", default=0, min=0, description="The cylinder; 0: the one nearest the stroke")
    points: CollectionProperty(type=DepictStrokePoint, name="Stroke")
    units: EnumProperty(name="Units", items=base.UNITS, default='PIXELS')
    snap: FloatProperty(name="Snap Distance", default=0.0, min=0.0,
                        description="A stroke end this near the spine (in the operator's units) joins it there; "
                                    "0: 10 drawing pixels")

    def draw(self, context):
        """The redo panel (F9) of an over-sketch: the cylinder, how near an end must be to join, the new spine."""
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "primitive_id", text="Cylinder")
        layout.prop(self, "snap")
        _index, item = model.find_primitive(context.scene, self.primitive_id)
        if item is not None and item.kind == 'CYLINDER':
            p = model.primitive_dict(item)
            pixels = model.drawing_to_pixels(context.scene, p["spine"])
            length = float(np.sum(np.linalg.norm(np.diff(pixels, axis=0), axis=1)))
            scales = [h["scale"] / model.double(model.settings(context.scene), "pixel_size")
                      for h in p["scale_handles"]]
            layout.label(text=f"{item.name}: spine {length:.0f} px, {len(pixels)} samples, "
                              f"scale {min(scales):.1f}-{max(scales):.1f} px")

    def run(self, context, an):
        scene = context.scene
        stroke = np.ascontiguousarray(base.points(self, context, self.points))
        pixel = model.double(model.settings(scene), "pixel_size")
        snap = self.snap * (pixel if self.units == 'PIXELS' else 1.0) if self.snap > 0 else 10.0 * pixel
        primitives = [model.primitive_dict(p) for p in model.settings(scene).primitives]
        if self.primitive_id:
            target = next((p for p in primitives if p["id"] == self.primitive_id), None)
        else:
            target = handles.nearest_cylinder(an, primitives, stroke) if len(stroke) >= 2 else None
        if target is None or target["type"] != schema.CYLINDER or len(stroke) < 2:
            self.report({'ERROR'}, "Over-sketch: draw a stroke along a cylinder's spine")
            return {'CANCELLED'}
        try:
            new = an.oversketch_spine(schema._native_primitive(an, target).cylinder, stroke, snap)
        except ValueError as error:
            self.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        self.primitive_id = target["id"]  # F9 shows (and keeps) the cylinder it went to
        index, _item = model.find_primitive(scene, target["id"])
        return api.replace_primitive(self, context, an, index, dict(target, spine=new.spine.tolist()))


class DEPICT_OT_edit_handles(base.ModelOperator, bpy.types.Operator):
    """Add a handle at t (with the current interpolated value) or remove one; each type keeps at least one"""
    bl_idname = "depict.edit_handles"
    bl_label = "Add/Remove Handle"

    primitive_id: IntProperty(name="Id", min=0)
    action: EnumProperty(name="Action", items=(('ADD', "Add", ""), ('REMOVE', "Remove", "")))
    handle: EnumProperty(name="Handle", items=(('SCALE', "Scale", ""), ('TILT', "Tilt", ""),
                                               ('DIRECTOR', "Symmetry Director", "")))
    t: FloatProperty(name="t", min=0.0, max=1.0, default=0.5, description="Add: where on the spine")
    index: IntProperty(name="Index", min=0, description="Remove: which handle")

    def run(self, context, an):
        index, p = api.cylinder_item(self, context.scene, self.primitive_id)
        if p is None:
            return {'CANCELLED'}
        spec = schema._native_primitive(an, p).cylinder
        name = self.handle.lower()
        try:
            if self.action == 'ADD':
                new = getattr(an, f"add_{name}_handle")(spec, self.t)
            else:
                new = getattr(an, f"remove_{name}_handle")(spec, self.index)
        except ValueError as error:
            self.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        edited = schema.cylinder_dict(new, p["id"], p["name"])
        q = dict(p, scale_handles=edited["scale_handles"], tilt_handles=edited["tilt_handles"],
                 director_handles=edited["director_handles"])
        return api.replace_primitive(self, context, an, index, q)


class DEPICT_OT_edit_section_key(base.ModelOperator, bpy.types.Operator):
    """Add a cross-section key at t (a palette shape or a drawn curve) or remove one (thesis §3.4.1)"""
    bl_idname = "depict.edit_section_key"
    bl_label = "Add/Remove Cross-Section"

    primitive_id: IntProperty(name="Id", min=0)
    action: EnumProperty(name="Action", items=(('ADD', "Add", ""), ('REMOVE', "Remove", "")))
    t: FloatProperty(name="t", min=0.0, max=1.0, default=0.5, description="Add: where on the spine")
    shape: EnumProperty(name="Shape", items=SECTION_KEY_SHAPES, default='SQUARE')
    points: CollectionProperty(type=DepictStrokePoint, name="Drawn Curve",
                               description="Drawn: the closed curve, any units, x along the director")
    index: IntProperty(name="Index", min=0, description="Remove: which key (in t order)")

    def run(self, context, an):
        index, p = api.cylinder_item(self, context.scene, self.primitive_id)
        if p is None:
            return {'CANCELLED'}
        if self.action == 'REMOVE':
            if self.index >= len(p["sections"]):
                self.report({'ERROR'}, f"Cylinder {p['id']} has no cross-section key {self.index} "
                                       f"(it has {len(p['sections'])})")
                return {'CANCELLED'}
            sections = [k for i, k in enumerate(p["sections"]) if i != self.index]
        else:
            try:
                key = api.section_key(an, self.t, self.shape.lower(), base.coords(self.points))
            except ValueError as error:
                self.report({'ERROR'}, "Cross-section: " + explain(error))
                return {'CANCELLED'}
            sections = api.with_section_key(p["sections"], key)
        return api.replace_primitive(self, context, an, index, dict(p, sections=sections))


classes = (
    DEPICT_OT_add_cylinder,
    DEPICT_OT_add_ellipsoid,
    DEPICT_OT_remove_primitive,
    DEPICT_OT_rebuild_model,
    DEPICT_OT_drag_handle,
    DEPICT_OT_oversketch_spine,
    DEPICT_OT_edit_handles,
    DEPICT_OT_edit_section_key,
)
