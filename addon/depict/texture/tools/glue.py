# SPDX-License-Identifier: GPL-3.0-or-later
"""The Glue tool's operator, depict.texture_glue (thesis §1.3 "gluing
mode"): a drag paints glue on the triangles the screen brush crosses,
Ctrl+drag erases glue brush strokes."""

import bpy
import numpy as np

from ...utils import draw as overlay
from .. import api
from . import draw, motion
from .modal import CANCEL, MOUSE_MOVES, NAVIGATION, TextureModal


class DEPICT_OT_texture_glue(TextureModal, bpy.types.Operator):
    """Paint glue on the texture: glued areas stay where they are, and a closed glued ring walls
    edits in and out (Ctrl: erase glue)"""

    bl_idname = "depict.texture_glue"
    bl_label = "Glue Texture"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}
    hint = ("LMB drag: paint glue    Ctrl+LMB drag: erase glue    X/Delete: remove the selected glue record    "
            "F: brush radius    Esc/RMB: cancel the stroke")

    def start(self, context, event):
        self._stroke = []
        self._erase = False
        if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
            self._begin(event)
        return None

    def _begin(self, event):
        self._stroke = [self._cursor]
        self._erase = bool(event.ctrl)

    def header(self):
        settings = bpy.context.scene.depict_texture_tools
        verb = "erasing" if self._erase else "painting"
        state = verb if self._stroke else "drag over the texture to glue it (Ctrl: erase)"
        return f"Glue Texture: {state}, brush {settings.glue_radius:.0f} px, {len(self._session.glues)} glue records"

    def handle(self, context, event):
        if event.type in NAVIGATION and not self._stroke:
            return {'PASS_THROUGH'}
        if event.type in MOUSE_MOVES:
            if self._stroke:
                self._stroke.append(self._cursor)
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' and event.value == 'RELEASE' and self._stroke:
            return self._apply(context)
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in CANCEL:
            return self._end(context, commit=False)
        if event.type == 'LEFTMOUSE':
            self._begin(event)
            self._hints(context)
        return {'RUNNING_MODAL'}

    def _apply(self, context):
        s = self._session
        radius = context.scene.depict_texture_tools.glue_radius
        faces = motion.brush_faces(s.vertex_screen(self._region, self._rv3d), s.geometry.F, s.patch_faces,
                                   np.asarray(self._stroke), radius)
        if faces.size == 0:
            self.report({'WARNING'}, "Glue Texture: the stroke does not cross the texture")
            return self._end(context, commit=False)
        if self._erase:
            try:
                freed = s.unglue_faces(faces)
            except api.TextureOperationError as error:
                self.report({'WARNING'}, f"Glue Texture: {error}")
                return self._end(context, commit=False)
            self.report({'INFO'}, f"{freed} triangles unglued")
            return self._end(context, commit=True)
        absorbed = []
        s.glue_faces(faces, absorbed_pins=absorbed)
        warning = api.absorbed_warning(absorbed)
        self.report({'WARNING'} if warning else {'INFO'}, warning or f"{faces.size} triangles glued")
        result = self._end(context, commit=True)
        if result == {'FINISHED'}:
            self.layer.active_glue = len(self.layer.glues) - 1
        return result

    def draw_pixels(self):
        radius = bpy.context.scene.depict_texture_tools.glue_radius
        overlay.circles([self._cursor], radius, draw.brush_color(self._erase))
        overlay.polyline(self._stroke, (draw.ERASE_COLOR if self._erase else draw.GLUE_COLOR)[:3] + (0.9,))


classes = (DEPICT_OT_texture_glue,)
