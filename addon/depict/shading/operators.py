# SPDX-License-Identifier: GPL-3.0-or-later
"""Shading-editing operators: the scripted stroke, the stroke list, the second view.

depict.shading_stroke is every brush as an operator taking stroke points and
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
from mathutils import Quaternion

from .. import native
from ..utils import context as context_checks
from . import engine, history, views
from .properties import FROZEN_ITEMS, KIND_ITEMS, LIGHT_ITEMS, MODE_ITEMS, DepictStrokePoint, draw_brush

SPACE_ITEMS = (
    ('REGION', "Region", "Pixels of the 3D viewport the operator runs in (x right, y up)", 0),
    ('CAMERA', "Camera", "The scene camera's image, normalized: (0, 0) bottom left, (1, 1) top right; "
     "widths and edge lengths are in render pixels", 1),
)

# Operator properties that default to Scene.depict_shading when not given.
_FROM_SCENE = ("kind", "mode", "width", "softness", "opacity", "value", "light_source", "light_direction",
               "glossiness", "exponent", "roi_radius", "refine", "refine_pixels", "frozen", "frozen_group")


def mesh_problem(context):
    return context_checks.mesh_problem(context)


def stroke_view(context, space):
    """(view, window, size) for the stroke's points, or a problem string."""
    if space == 'REGION':
        region, rv3d = context.region, context.region_data
        if region is None or region.type != 'WINDOW' or rv3d is None or context.area is None \
                or context.area.type != 'VIEW_3D':
            return None, ("Points in 'Region' space need a 3D viewport (run the operator in one, or use "
                          "space='CAMERA' with the scene camera)")
        return views.region_view(region, rv3d), None
    view = views.camera_view(context.scene, context.evaluated_depsgraph_get())
    if view is None:
        return None, "Points in 'Camera' space need a scene camera"
    return view, None


def build_params(context, source, points, view, flip_slope=False):
    """StrokeParams from an object with the brush/widget properties (operator or scene settings)."""
    obj = context.active_object
    light, problem = views.resolve_light(context, source.light_source, source.light_direction, view[0])
    if problem:
        raise engine.ShadingFailure(problem)
    return engine.StrokeParams(
        kind=source.kind, mode=source.mode, width=source.width, softness=source.softness,
        opacity=source.opacity, value=source.value, flip_slope=flip_slope,
        points=np.asarray(points, dtype=np.float32).astype(np.float64).reshape(-1, 2),
        view_matrix=view[0], window_matrix=view[1], region_size=view[2],
        object_matrix=np.array([list(r) for r in obj.matrix_world], dtype=np.float32).astype(np.float64),
        light=light, glossiness=source.glossiness, exponent=source.exponent,
        roi_radius=source.roi_radius, refine=source.refine, refine_pixels=source.refine_pixels,
        frozen=source.frozen, frozen_group=source.frozen_group)


def require_core(operator):
    """The native module (native.py checks its build), or None after reporting why not."""
    return native.require(operator)


def run_stroke(operator, context, params, record=True):
    """Apply (and record) a stroke; reports; returns the operator result set."""
    core = require_core(operator)
    if core is None:
        return {'CANCELLED'}
    obj = context.active_object
    try:
        outcome, note = history.apply_and_record(core, obj, params, record)
    except engine.ShadingFailure as failure:
        operator.report({'ERROR'}, f"Shading stroke on '{obj.name}' not applied: {failure}")
        return {'CANCELLED'}
    message = f"Shading stroke on '{obj.name}': {outcome.summary()}"
    if note:
        message += f" ({note})"
    operator.report({'INFO'}, message)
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
        view, problem = stroke_view(context, self.space)
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        points = np.empty(len(self.points) * 2, dtype=np.float32)
        self.points.foreach_get("co", points)
        points = points.reshape(-1, 2)
        if self.space == 'CAMERA':
            points = points * np.array(view[2], dtype=np.float32)
        try:
            params = build_params(context, self, points, view, self.flip_slope)
        except engine.ShadingFailure as failure:
            self.report({'ERROR'}, str(failure))
            return {'CANCELLED'}
        return run_stroke(self, context, params, self.record)


def _active_item(context):
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        return None, None
    state = obj.depict_shading
    if not 0 <= state.active_stroke < len(state.strokes):
        return obj, None
    return obj, state.strokes[state.active_stroke]


class _StrokeListOperator:
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        if not context_checks.poll_mesh(cls, context):
            return False
        obj, item = _active_item(context)
        if item is None:
            cls.poll_message_set("Select a stroke in the list")
            return False
        return True


class DEPICT_OT_shading_flip_slope(_StrokeListOperator, bpy.types.Operator):
    """Tilt the surface under the selected stroke the other way (slope ambiguity, §2.3)"""

    bl_idname = "depict.shading_flip_slope"
    bl_label = "Flip Slope"

    def execute(self, context):
        core = require_core(self)
        if core is None:
            return {'CANCELLED'}
        obj, item = _active_item(context)
        with history._Suspend():
            item.flip_slope = not item.flip_slope
        try:
            history.solve_edit(core, obj, item)
        except engine.ShadingFailure as failure:
            with history._Suspend():
                item.flip_slope = not item.flip_slope
            self.report({'ERROR'}, str(failure))
            return {'CANCELLED'}
        self.report({'INFO'}, f"Slope of stroke {obj.depict_shading.active_stroke + 1} flipped")
        return {'FINISHED'}


class DEPICT_OT_shading_stroke_delete(_StrokeListOperator, bpy.types.Operator):
    """Remove the selected stroke and replay the others from the base mesh"""

    bl_idname = "depict.shading_stroke_delete"
    bl_label = "Delete Stroke"

    def execute(self, context):
        core = require_core(self)
        if core is None:
            return {'CANCELLED'}
        obj, _item = _active_item(context)
        state = obj.depict_shading
        index = state.active_stroke
        try:
            history.replay_items(core, obj, skip=index)
        except engine.ShadingFailure as failure:
            self.report({'ERROR'}, str(failure))
            return {'CANCELLED'}
        state.strokes.remove(index)
        state.active_stroke = min(index, len(state.strokes) - 1)
        self.report({'INFO'}, f"Stroke {index + 1} deleted; {len(state.strokes)} left")
        return {'FINISHED'}


class DEPICT_OT_shading_strokes_clear(bpy.types.Operator):
    """Forget the stroke list and its base mesh; the mesh stays as it is"""

    bl_idname = "depict.shading_strokes_clear"
    bl_label = "Clear Stroke List"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and (
            len(obj.depict_shading.strokes) > 0 or obj.depict_shading.base_mesh is not None)

    def execute(self, context):
        state = context.active_object.depict_shading
        count = len(state.strokes)
        state.strokes.clear()
        history._drop_base(state)
        state.result_hash = ""
        state.message = ""
        self.report({'INFO'}, f"Stroke list cleared ({count} strokes); the mesh keeps their effect")
        return {'FINISHED'}


class DEPICT_OT_shading_second_view(bpy.types.Operator):
    """Open a second 3D viewport to check the surface from other angles (§2.4)"""

    bl_idname = "depict.shading_second_view"
    bl_label = "Second View"
    bl_options = {'REGISTER'}

    split: BoolProperty(name="Split", default=True,
                        description="Split the current 3D viewport instead of opening a new window")

    @classmethod
    def poll(cls, context):
        if context.area is None or context.area.type != 'VIEW_3D' or context.window is None:
            cls.poll_message_set("Run this from a 3D viewport")
            return False
        return True

    def execute(self, context):
        before = {a.as_pointer() for a in context.screen.areas}
        # A maximised ("full area") viewport cannot be split: a window then.
        if self.split and bpy.ops.screen.area_split.poll():
            size = (context.area.width // 2, context.area.height)
            bpy.ops.screen.area_split(direction='VERTICAL', factor=0.5)
            new = [a for a in context.screen.areas if a.as_pointer() not in before]
            if not new:
                self.report({'ERROR'}, "The viewport could not be split")
                return {'CANCELLED'}
            self._look_from_side(new[0])
            views.frame_shaded(context, new[0], size)
            self.report({'INFO'}, "Second 3D view opened beside the first")
            return {'FINISHED'}
        windows = len(context.window_manager.windows)
        bpy.ops.wm.window_new()
        if len(context.window_manager.windows) == windows:
            self.report({'ERROR'}, "No new window could be opened")
            return {'CANCELLED'}
        self.report({'INFO'}, "Second 3D view opened in a new window")
        return {'FINISHED'}

    @staticmethod
    def _look_from_side(area):
        space = area.spaces.active
        rv3d = space.region_3d
        # Tilt the copy 60 degrees about its horizontal axis and turn it 30
        # degrees about the world's vertical: the relief shows from there.
        rv3d.view_rotation = (Quaternion((0.0, 0.0, 1.0), 0.5236) @ rv3d.view_rotation
                              @ Quaternion((1.0, 0.0, 0.0), 1.0472))
        rv3d.view_perspective = 'PERSP'


classes = (
    DEPICT_OT_shading_stroke,
    DEPICT_OT_shading_flip_slope,
    DEPICT_OT_shading_stroke_delete,
    DEPICT_OT_shading_strokes_clear,
    DEPICT_OT_shading_second_view,
)
