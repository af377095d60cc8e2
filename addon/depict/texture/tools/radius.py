# SPDX-License-Identifier: GPL-3.0-or-later
"""F over the texture tools, depict.texture_radius: resize the radius
widget (Deform) or the brush (Glue, Blend) by moving the mouse, as
Blender's radial control does (motion.RadiusControl)."""

import bpy
from bpy.props import EnumProperty

from ...utils import context as context_checks
from .. import api
from . import blend, draw, motion
from .modal import CANCEL, CONFIRM, MOUSE_MOVES, ViewportModal, viewport_problem


class DEPICT_OT_texture_radius(ViewportModal, bpy.types.Operator):
    """Resize the radius widget (Deform) or the brush (Glue, Blend): move the mouse, click to confirm"""

    bl_idname = "depict.texture_radius"
    bl_label = "Texture Tool Radius"
    bl_options = {'REGISTER', 'UNDO'}
    hint = "Move mouse: radius    LMB/Enter/F: confirm    Esc/RMB: cancel"

    target: EnumProperty(name="Radius", items=(
        ('CONSTRAINT', "Radius Widget", "The radius of influence of new constraints (turned on)"),
        ('GLUE', "Glue Brush", "The glue brush radius"),
        ('BLEND', "Airbrush", "The airbrush radius"),
    ))

    @classmethod
    def poll(cls, context):
        return context_checks.poll_mesh(cls, context, needs_texture=True)

    def _get(self, context):
        if self.target == 'CONSTRAINT':
            return api.active_layer(context.active_object).radius
        settings = context.scene.depict_texture_tools
        if self.target == 'GLUE':
            return settings.glue_radius
        try:
            live = api.cached_session(context.active_object)
        except api.TextureOperationError:
            return settings.blend_radius
        return blend.blend_radius(context, live, self._region, context.area.spaces.active.region_3d)

    def _set(self, context, value):
        if self.target == 'CONSTRAINT':
            api.active_layer(context.active_object).radius = value
        elif self.target == 'GLUE':
            context.scene.depict_texture_tools.glue_radius = value
        else:
            context.scene.depict_texture_tools.blend_radius = value

    def invoke(self, context, event):
        problem = viewport_problem(context)
        if problem:
            self.report({'WARNING'}, f"Radius: {problem}")
            return {'CANCELLED'}
        self._area = context.area
        self._region = context_checks.window_region(context.area)
        cursor = (event.mouse_x - self._region.x, event.mouse_y - self._region.y)
        self._layer = api.active_layer(context.active_object)
        self._control = motion.RadiusControl(cursor, self._get(context))
        self._blend_auto = context.scene.depict_texture_tools.blend_auto_radius
        self.show_overlay(context)  # the tools' hover circle gives way to this one's
        return {'RUNNING_MODAL'}

    def header(self):
        return f"Radius: {self._control.radius:.0f} px"

    def modal(self, context, event):
        try:
            return self._handle(context, event)
        except Exception:
            self.cancel(context)
            raise

    def _handle(self, context, event):
        if event.type in MOUSE_MOVES:
            self._control.move((event.mouse_x - self._region.x, event.mouse_y - self._region.y))
            self._set(context, self._control.radius)
            self._hints(context)
            self._region.tag_redraw()
            return {'RUNNING_MODAL'}
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in {'LEFTMOUSE', 'F'} | CONFIRM:
            self._set(context, self._control.radius)
            if self.target == 'CONSTRAINT':
                self._layer.use_radius = True
                self._layer.radius_unit = 'VIEW'
            self.hide_overlay(context)
            return {'FINISHED'}
        if event.type in CANCEL:
            self.cancel(context)
            return {'CANCELLED'}
        return {'RUNNING_MODAL'}

    def cancel(self, context):
        self._set(context, self._control.initial)
        context.scene.depict_texture_tools.blend_auto_radius = self._blend_auto
        self.hide_overlay(context)

    def draw_pixels(self):
        draw.radius_widget(self._control.centre, self._control.radius)


classes = (DEPICT_OT_texture_radius,)
