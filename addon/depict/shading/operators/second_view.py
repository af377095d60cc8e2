# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.shading_second_view: a second 3D viewport to check the surface from other angles (§2.4)."""

import bpy
from bpy.props import BoolProperty
from mathutils import Quaternion

from .. import views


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


classes = (DEPICT_OT_shading_second_view,)
