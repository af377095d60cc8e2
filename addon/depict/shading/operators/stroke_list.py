# SPDX-License-Identifier: GPL-3.0-or-later
"""The stroke list's operators: flip the active stroke's slope, delete it, clear the list."""

import bpy

from ... import native
from ...utils import context as context_checks
from .. import api
from ..failure import ShadingFailure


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
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        obj, item = _active_item(context)
        try:
            api.flip_slope(core, obj, item)
        except ShadingFailure as failure:
            self.report({'ERROR'}, str(failure))
            return {'CANCELLED'}
        self.report({'INFO'}, f"Slope of stroke {obj.depict_shading.active_stroke + 1} flipped")
        return {'FINISHED'}


class DEPICT_OT_shading_stroke_delete(_StrokeListOperator, bpy.types.Operator):
    """Remove the selected stroke and replay the others from the base mesh"""

    bl_idname = "depict.shading_stroke_delete"
    bl_label = "Delete Stroke"

    def execute(self, context):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        obj, _item = _active_item(context)
        index = obj.depict_shading.active_stroke
        try:
            api.delete_stroke(core, obj, index)
        except ShadingFailure as failure:
            self.report({'ERROR'}, str(failure))
            return {'CANCELLED'}
        self.report({'INFO'}, f"Stroke {index + 1} deleted; {len(obj.depict_shading.strokes)} left")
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
        count = api.clear_strokes(context.active_object)
        self.report({'INFO'}, f"Stroke list cleared ({count} strokes); the mesh keeps their effect")
        return {'FINISHED'}


classes = (
    DEPICT_OT_shading_flip_slope,
    DEPICT_OT_shading_stroke_delete,
    DEPICT_OT_shading_strokes_clear,
)
