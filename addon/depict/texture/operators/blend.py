# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.blend_texture: the transparency airbrush (thesis §1.3 "blending",
§1.4): alpha <- alpha - flow * (1 - 1/(2 - s)^2) on the texture's mask
around each stroke point, s the distance over the radius."""

import bpy
import numpy as np
from bpy.props import CollectionProperty, EnumProperty, FloatProperty

from .. import api, picking
from .common import DepictStrokePoint, OperatorProblem, TextureOperator, find_view, stroke_points


class DEPICT_OT_blend_texture(TextureOperator, bpy.types.Operator):
    """Airbrush transparency into the texture's mask (negative flow paints it back); the image file is
    not changed"""

    bl_idname = "depict.blend_texture"
    bl_label = "Blend Texture"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    stroke: CollectionProperty(type=DepictStrokePoint, name="Stroke", description="One dab per point")
    radius: FloatProperty(name="Radius", default=40.0, min=1e-6,
                          description="Airbrush radius: pixels (View) or mesh units (Scene)")
    unit: EnumProperty(name="Unit", items=(
        ('VIEW', "View", "Radius in screen pixels, measured in the 3D viewport"),
        ('SCENE', "Scene", "Radius in mesh units, on the surface's tangent plane at each dab"),
    ), default='VIEW')
    flow: FloatProperty(name="Flow", default=0.5, min=-1.0, max=1.0,
                        description="Alpha removed at the brush centre per dab is 3/4 of the flow")

    def execute(self, context):
        def body(core, obj):
            live = api.get_session(obj, self.target_layer(obj), core)
            points = stroke_points(context, live.geometry, obj, self.stroke)
            region = rv3d = None
            if self.unit == 'VIEW':
                region, rv3d = find_view(context)
                if region is None:
                    raise OperatorProblem("The airbrush radius is in view pixels but there is no 3D viewport; "
                                          "use the Scene unit for scripts")
            texels = 0
            for point in points:
                if region is None:
                    rect = live.airbrush_dab(point, self.radius, self.flow)
                else:
                    corners = live.geometry.V[live.geometry.F[point.face]]
                    screen = picking.project(obj, region, rv3d, corners)
                    if not np.all(np.isfinite(screen)):
                        raise OperatorProblem("A stroke point is behind the viewer")
                    rect = live.airbrush_dab(point, self.radius, self.flow, screen_triangle=screen,
                                             centre=point.weights @ screen)
                texels += max(0, rect[2] - rect[0]) * max(0, rect[3] - rect[1])
            live.commit()
            return f"{len(points)} dabs on the mask of '{live.name}' ({texels} texels visited)"
        return self.run(context, body)


classes = (DEPICT_OT_blend_texture,)
