# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.shading_stroke: every brush as an operator taking stroke points and
attributes, usable from ``blender --background``:

    bpy.ops.depict.shading_stroke(space='CAMERA', kind='SHADING', mode='MULTIPLY', value=0.6, width=30,
                                  points=[{"name": "", "co": (0.2, 0.5)}, {"name": "", "co": (0.8, 0.5)}])

(Blender needs the "name" key of every collection item.)

Properties that are not given come from the scene's brush and shading
widget settings (Scene.depict_shading), so the panel and the modal tool run
the same operator path.
"""

import bpy
import numpy as np
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       StringProperty)

from ... import native
from ...utils import context as context_checks
from .. import api
from ..failure import ShadingFailure
from ..panel import draw_brush
from ..properties import FROZEN_ITEMS, KIND_ITEMS, LIGHT_ITEMS, MODE_ITEMS, DepictStrokePoint

SPACE_ITEMS = (
    ('REGION', "Region", "Pixels of the 3D viewport the operator runs in (x right, y up)", 0),
    ('CAMERA', "Camera", "The scene camera's image, normalized: (0, 0) bottom left, (1, 1) top right; "
     "widths and edge lengths are in render pixels", 1),
)

# Operator properties that default to Scene.depict_shading when not given.
_FROM_SCENE = ("kind", "mode", "width", "softness", "opacity", "value", "light_source", "light_direction",
               "glossiness", "exponent", "roi_radius", "refine", "refine_pixels", "frozen", "frozen_group")


def run_stroke(operator, context, params, record=True):
    """Apply (and record) a stroke; reports; returns the operator result set."""
    core = native.require(operator)
    if core is None:
        return {'CANCELLED'}
    obj = context.active_object
    try:
        outcome, note = api.apply_and_record(core, obj, params, record)
    except ShadingFailure as failure:
        operator.report({'ERROR'}, f"Shading stroke on '{obj.name}' not applied: {failure}")
        if failure.inward:
            operator.report({'WARNING'}, failure.inward)
        return {'CANCELLED'}
    message = f"Shading stroke on '{obj.name}': {outcome.summary()}"
    if note:
        message += f" ({note})"
    operator.report({'INFO'}, message)
    if outcome.session is not None and outcome.session.inward:
        operator.report({'WARNING'}, outcome.session.inward)
        outcome.session.inward = None
    return {'FINISHED'}


class DEPICT_OT_shading_stroke(bpy.types.Operator):
    """Apply a shading, silhouette or highlight-motion stroke to the active mesh (thesis ch. 2)"""

    bl_idname = "depict.shading_stroke"
    bl_label = "Shading Stroke"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    points: CollectionProperty(type=DepictStrokePoint, name="Points")
    space: EnumProperty(name="Space", items=SPACE_ITEMS, default='REGION')
    kind: EnumProperty(name="Brush", items=KIND_ITEMS)
    mode: EnumProperty(name="Mode", items=MODE_ITEMS)
    width: FloatProperty(name="Width", default=20.0, min=0.5, subtype='PIXEL')
    softness: FloatProperty(name="Softness", default=0.5, min=0.0, max=1.0, subtype='FACTOR')
    opacity: FloatProperty(name="Opacity", default=1.0, min=0.0, max=1.0, subtype='FACTOR')
    value: FloatProperty(name="Value", default=0.7, min=0.0, max=1.5)
    flip_slope: BoolProperty(name="Flip Slope", default=False)
    light_source: EnumProperty(name="Light", items=LIGHT_ITEMS)
    light_direction: FloatVectorProperty(name="Light Direction", size=3, subtype='DIRECTION',
                                         default=(0.0, 0.0, 1.0))
    glossiness: FloatProperty(name="Gloss", default=0.0, min=0.0, max=1.0)
    exponent: FloatProperty(name="Exponent", default=32.0, min=1.0)
    roi_radius: FloatProperty(name="ROI Radius", default=0.0, min=0.0, subtype='PIXEL',
                              description="Pixels from the stroke that may move (0: unlimited)")
    refine: BoolProperty(name="Refine", default=True)
    refine_pixels: FloatProperty(name="Edge Length", default=4.0, min=1.0, subtype='PIXEL')
    frozen: EnumProperty(name="Frozen", items=FROZEN_ITEMS)
    frozen_group: StringProperty(name="Frozen Group")
    record: BoolProperty(name="Add to Stroke List", default=True)

    @classmethod
    def poll(cls, context):
        return context_checks.poll_mesh(cls, context)

    def draw(self, context):
        """The redo panel (after a Shading Stroke tool stroke, F9): the brush; light and points stay."""
        layout = self.layout
        layout.use_property_split = True
        draw_brush(layout, self)
        layout.prop(self, "roi_radius")
        layout.prop(self, "refine")
        row = layout.row()
        row.active = self.refine
        row.prop(self, "refine_pixels")

    def execute(self, context):
        settings = context.scene.depict_shading
        for name in _FROM_SCENE:
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(settings, name))
        view, problem = api.stroke_view(context, self.space)
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        points = np.empty(len(self.points) * 2, dtype=np.float32)
        self.points.foreach_get("co", points)
        points = points.reshape(-1, 2)
        if self.space == 'CAMERA':
            points = points * np.array(view[2], dtype=np.float32)
        try:
            params = api.build_params(context, self, points, view, self.flip_slope)
        except ShadingFailure as failure:
            self.report({'ERROR'}, str(failure))
            return {'CANCELLED'}
        return run_stroke(self, context, params, self.record)


classes = (DEPICT_OT_shading_stroke,)
