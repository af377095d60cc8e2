# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.place_texture (two-point placement, thesis Fig. 1.3) and
depict.transform_texture (translate / rotate / scale, the mouse's way of
placing, thesis §1.3)."""

import math

import bpy
from bpy.props import FloatProperty, FloatVectorProperty

from .. import api, arrays
from .common import OperatorProblem, PointProperties, SecondPointProperties, TextureOperator, surface_point


class DEPICT_OT_place_texture(TextureOperator, PointProperties, SecondPointProperties, bpy.types.Operator):
    """Two-point placement: move, turn and scale the texture so that two texture points land on two surface points"""

    bl_idname = "depict.place_texture"
    bl_label = "Place Texture (Two Points)"
    bl_options = {'REGISTER', 'UNDO'}

    texture_point: FloatVectorProperty(name="Texture Point", size=2, default=(0.0, 0.5),
                                       description="UV that goes to the first surface point")
    texture_point_2: FloatVectorProperty(name="Texture Point 2", size=2, default=(1.0, 0.5),
                                         description="UV that goes to the second surface point")

    def invoke(self, context, event):
        """Without its points (a menu, F3): click them in the viewport with the Place tool's two-point mode
        (its texture points are the tool's settings)."""
        given = self.face >= 0 or (self.location[0] >= 0.0 and self.location[1] >= 0.0)
        if not given and context.area is not None and context.area.type == 'VIEW_3D':
            bpy.ops.depict.texture_place('INVOKE_DEFAULT', mode='TWO_POINTS')
            return {'CANCELLED'}
        return self.execute(context)

    def execute(self, context):
        def body(core, obj):
            live = api.get_session(obj, self.target_layer(obj), core)
            p1 = surface_point(context, live.geometry, obj, self.face, self.barycentric, self.location,
                               "first point")
            p2 = surface_point(context, live.geometry, obj, self.face_2, self.barycentric_2, self.location_2,
                               "second point")
            S = live.place_two_points(p1, self.texture_point, p2, self.texture_point_2)
            live.commit()
            return f"Texture '{live.name}' placed (scaled by {1 / S.scale:.3g} on the surface)"
        return self.run(context, body)


class DEPICT_OT_transform_texture(TextureOperator, bpy.types.Operator):
    """Move, turn or scale the texture on the surface; its pins, glue and deformation move with it"""

    bl_idname = "depict.transform_texture"
    bl_label = "Transform Texture"
    bl_options = {'REGISTER', 'UNDO'}

    translate: FloatVectorProperty(name="Translate", size=2, default=(0.0, 0.0),
                                   description="Move along the image's own axes, in UV units (1 = its width or "
                                               "height)")
    rotate: FloatProperty(name="Rotate", default=0.0, subtype='ANGLE',
                          description="Turn counter-clockwise (in the image) about the pivot")
    scale: FloatProperty(name="Scale", default=1.0, min=1e-3, max=1e3, description="Grow about the pivot")
    pivot: FloatVectorProperty(name="Pivot", size=2, default=(0.5, 0.5),
                               description="Texture point (UV) that rotation and scale keep in place")

    def execute(self, context):
        def body(core, obj):
            if not all(math.isfinite(x) for x in (*self.translate, self.rotate, self.scale, *self.pivot)):
                raise OperatorProblem("Translate, rotate, scale and pivot must be finite numbers")
            live = api.get_session(obj, self.target_layer(obj), core)
            live.apply_similarity(arrays.image_motion(self.translate, self.rotate, self.scale, self.pivot,
                                                      live.aspect))
            live.commit()
            return None
        return self.run(context, body)


classes = (DEPICT_OT_place_texture, DEPICT_OT_transform_texture)
