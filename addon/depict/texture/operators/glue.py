# SPDX-License-Identifier: GPL-3.0-or-later
"""Deformable regions (thesis §1.3 "gluing mode and radius widget"):
depict.glue_texture (erase=True: the glue eraser), depict.remove_glue,
depict.clear_glue, depict.set_texture_radius."""

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty

from .. import api
from .common import DepictStrokePoint, OperatorProblem, TextureOperator, stroke_points


class DEPICT_OT_glue_texture(TextureOperator, bpy.types.Operator):
    """Glue the texture to the surface under a brush stroke: glued areas do not move, and a closed
    glued ring walls edits in (and out)"""

    bl_idname = "depict.glue_texture"
    bl_label = "Glue Texture"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    stroke: CollectionProperty(type=DepictStrokePoint, name="Stroke")
    radius: FloatProperty(name="Brush Radius", default=0.0, min=0.0, subtype='DISTANCE',
                          description="Brush radius in mesh units along the stroke (0: only the stroke points' "
                                      "triangles, a face list)")

    erase: BoolProperty(name="Erase", default=False,
                        description="Take the glue brush strokes' triangles under the stroke out of them instead "
                                    "(Ctrl in the Glue tool); radius-widget rings stay")

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            live = api.get_session(obj, layer, core)
            points = stroke_points(context, live.geometry, obj, self.stroke)
            if self.erase:
                freed = live.unglue_faces(live.stroke_faces(points, self.radius))
                live.commit()
                return f"{freed} triangles unglued; {len(layer.glues)} glue records left"
            absorbed = []
            uid = live.glue_stroke(points, self.radius, absorbed_pins=absorbed)
            live.commit()
            self._warn_absorbed(absorbed)
            layer.active_glue = len(layer.glues) - 1
            faces = next(g.faces for g in live.glues if g.uid == uid)
            return f"{faces.size} triangles glued"
        return self.run(context, body)


def glue_label(layer, index):
    """How the panel and reports name glue record ``index`` of a layer."""
    glue = layer.glues[index]
    if glue.kind == 'RING':
        pin = next((k for k, p in enumerate(layer.pins) if p.ring == glue.uid), None)
        return "Radius ring" + (f" of pin {pin + 1}" if pin is not None else "")
    return f"Glue stroke {sum(1 for g in layer.glues[:index + 1] if g.kind == 'BRUSH')}"


class DEPICT_OT_remove_glue(TextureOperator, bpy.types.Operator):
    """Remove one glue record (a brush stroke or a radius ring), as if the texture had never been glued there"""

    bl_idname = "depict.remove_glue"
    bl_label = "Remove Glue"
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Glue", default=-1, min=-1,
                       description="Index of the glue record in the texture's list (-1: the active one)")

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            index = self.index if self.index >= 0 else layer.active_glue
            if self.index < 0 and not 0 <= index < len(layer.glues):
                raise OperatorProblem(f"No glue record of texture '{layer.name}' is selected (select one in the "
                                      "Texture panel's Glue list)")
            if not 0 <= index < len(layer.glues):
                raise OperatorProblem(f"Texture '{layer.name}' has no glue record {index} (it has "
                                      f"{len(layer.glues)})")
            label, uid = glue_label(layer, index), layer.glues[index].uid
            live = api.get_session(obj, layer, core)
            live.unglue(uid)
            live.commit()
            return f"{label} removed; {len(layer.glues)} glue records left"
        return self.run(context, body)


class DEPICT_OT_clear_glue(TextureOperator, bpy.types.Operator):
    """Remove all glue (and radius-widget rings) from the texture"""

    bl_idname = "depict.clear_glue"
    bl_label = "Clear Glue"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def body(core, obj):
            live = api.get_session(obj, self.target_layer(obj), core)
            live.clear_glue()
            live.commit()
            return None
        return self.run(context, body)


class DEPICT_OT_set_texture_radius(TextureOperator, bpy.types.Operator):
    """Set the radius widget: new constraints influence only the surface inside its circle"""

    bl_idname = "depict.set_texture_radius"
    bl_label = "Set Texture Radius"
    bl_options = {'REGISTER', 'UNDO'}

    use_radius: BoolProperty(name="Limit Radius", default=True)
    unit: EnumProperty(name="Unit", items=(
        ('VIEW', "View", "Screen pixels"),
        ('SCENE', "Scene", "Mesh units"),
    ))
    radius: FloatProperty(name="Radius", default=80.0, min=1.0, subtype='PIXEL')
    scene_radius: FloatProperty(name="Scene Radius", default=0.25, min=1e-6, subtype='DISTANCE')

    def invoke(self, context, event):
        layer = self.target_layer(context.active_object)
        self.use_radius, self.unit = layer.use_radius, layer.radius_unit
        self.radius, self.scene_radius = layer.radius, layer.scene_radius
        return self.execute(context)

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            layer.use_radius, layer.radius_unit = self.use_radius, self.unit
            layer.radius, layer.scene_radius = self.radius, self.scene_radius
            return None
        return self.run(context, body)


classes = (DEPICT_OT_glue_texture, DEPICT_OT_remove_glue, DEPICT_OT_clear_glue, DEPICT_OT_set_texture_radius)
