# SPDX-License-Identifier: GPL-3.0-or-later
"""Texture deformation (thesis §1.3): depict.drag_texture (a live
constraint dragged from one surface point to another, then released to a
pushpin), depict.add_pin, depict.move_pin and depict.remove_pin."""

import bpy
from bpy.props import BoolProperty, FloatVectorProperty, IntProperty

from .. import api
from .common import OperatorProblem, PointProperties, TargetPointProperties, TextureOperator, find_view, surface_point


class DEPICT_OT_drag_texture(TextureOperator, PointProperties, TargetPointProperties, bpy.types.Operator):
    """Drag the texture: the texture under the first point is carried to the destination and pinned
    there; the rest follows smoothly (limited by glue and the radius widget)"""

    bl_idname = "depict.drag_texture"
    bl_label = "Drag Texture"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            live = api.get_session(obj, layer, core)
            start = surface_point(context, live.geometry, obj, self.face, self.barycentric, self.location,
                                  "start point")
            end = surface_point(context, live.geometry, obj, self.face_to, self.barycentric_to, self.location_to,
                                "destination")
            absorbed = []
            handle = live.begin_live_constraint(start, ring_faces=live.layer_radius_ring(start, find_view(context)),
                                                absorbed_pins=absorbed)
            live.move_live_constraint(handle, end)
            pin = live.release_to_pin(handle)
            live.commit()
            self._warn_absorbed(absorbed)
            layer.active_pin = len(layer.pins) - 1
            u, v = pin.texture_point
            return f"Texture point ({u:.4f}, {v:.4f}) pinned at triangle {pin.point.face}"
        return self.run(context, body)


class DEPICT_OT_add_pin(TextureOperator, PointProperties, bpy.types.Operator):
    """Pin the texture at a surface point: it holds the texture point there now, or the given one"""

    bl_idname = "depict.add_pin"
    bl_label = "Add Pin"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    use_texture_point: BoolProperty(name="Move Texture Point Here", default=False,
                                    description="Pin the given texture point (not the one there now) to the point")
    texture_point: FloatVectorProperty(name="Texture Point", size=2, default=(0.5, 0.5))

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            live = api.get_session(obj, layer, core)
            point = surface_point(context, live.geometry, obj, self.face, self.barycentric, self.location)
            ring = live.layer_radius_ring(point, find_view(context)) if self.use_texture_point else None
            absorbed = []
            pin = live.add_pin(point, self.texture_point if self.use_texture_point else None, ring_faces=ring,
                               absorbed_pins=absorbed)
            live.commit()
            self._warn_absorbed(absorbed)
            layer.active_pin = len(layer.pins) - 1
            return f"Pin {len(layer.pins)} holds texture point ({pin.texture_point[0]:.4f}, {pin.texture_point[1]:.4f})"
        return self.run(context, body)


def _pin_uid(layer, index):
    index = index if index >= 0 else layer.active_pin  # -1: the active pin
    if not 0 <= index < len(layer.pins):
        raise OperatorProblem(f"Texture '{layer.name}' has no pin {index} (it has {len(layer.pins)})")
    return layer.pins[index].uid


class DEPICT_OT_move_pin(TextureOperator, TargetPointProperties, bpy.types.Operator):
    """Carry a pin's texture point to another surface point"""

    bl_idname = "depict.move_pin"
    bl_label = "Move Pin"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    index: IntProperty(name="Pin", default=-1, min=-1, description="Index of the pin (-1: the active one)")

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            uid = _pin_uid(layer, self.index)
            live = api.get_session(obj, layer, core)
            end = surface_point(context, live.geometry, obj, self.face_to, self.barycentric_to, self.location_to,
                                "destination")
            live.move_pin(uid, end)
            live.commit()
            return None
        return self.run(context, body)


class DEPICT_OT_remove_pin(TextureOperator, bpy.types.Operator):
    """Remove a pin: the texture springs back to where it would be without it"""

    bl_idname = "depict.remove_pin"
    bl_label = "Remove Pin"
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Pin", default=-1, min=-1, description="Index of the pin (-1: the active one)")

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            uid = _pin_uid(layer, self.index)
            live = api.get_session(obj, layer, core)
            live.remove_pin(uid)
            live.commit()
            return f"Pin removed; {len(layer.pins)} left"
        return self.run(context, body)


classes = (DEPICT_OT_drag_texture, DEPICT_OT_add_pin, DEPICT_OT_move_pin, DEPICT_OT_remove_pin)
