# SPDX-License-Identifier: GPL-3.0-or-later
"""The Blend tool's operator, depict.texture_blend (thesis §1.3
"blending"): a drag airbrushes transparency into the texture's mask,
Ctrl+drag paints it back; and the brush's radius, set or automatic."""

import bpy

from . import draw, modal, motion
from .modal import CANCEL, MOUSE_MOVES, NAVIGATION, TextureModal

BLEND_AUTO_FRACTION = 0.08  # the automatic airbrush radius, of the image's on-screen diagonal


def blend_radius(context, session, region, rv3d):
    """The Blend brush's radius in pixels: the tool setting, or with Auto
    Radius on, BLEND_AUTO_FRACTION of the texture's on-screen diagonal."""
    settings = context.scene.depict_texture_tools
    if not settings.blend_auto_radius:
        return settings.blend_radius
    diagonal = session.image_screen_diagonal(region, rv3d)
    return max(2.0, BLEND_AUTO_FRACTION * diagonal) if diagonal > 0.0 else settings.blend_radius


class DEPICT_OT_texture_blend(TextureModal, bpy.types.Operator):
    """Airbrush transparency into the active texture (Ctrl: paint it back); the image file is not changed"""

    bl_idname = "depict.texture_blend"
    bl_label = "Blend Texture"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}
    hint = "LMB drag: airbrush transparency    Ctrl+LMB drag: paint it back    F: radius    Esc/RMB: cancel the stroke"

    def start(self, context, event):
        self._painting = False
        self._dabs = 0
        self._last_dab = None
        self._radius = blend_radius(context, self._session, self._region, self._rv3d)
        if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
            self._begin(event)
        return None

    def header(self):
        settings = bpy.context.scene.depict_texture_tools
        auto = " (auto)" if settings.blend_auto_radius else ""
        return (f"Blend Texture: radius {self._radius:.0f} px{auto}, flow {settings.blend_flow:.2f}"
                f"{' (painting back)' if getattr(self, '_invert', False) else ''}, {self._dabs} dabs")

    def _begin(self, event):
        self._painting = True
        self._invert = bool(event.ctrl)
        self._stroke = self._session.airbrush_stroke()
        self._dab()

    def _dab(self):
        settings = bpy.context.scene.depict_texture_tools
        if not motion.dab_spacing_ok(self._last_dab, self._cursor, self._radius):
            return
        point = self.pick(self._cursor)
        if point is None:
            return
        flow = -settings.blend_flow if self._invert else settings.blend_flow
        self._stroke.dab(point, self._radius, flow,
                         screen_triangle=self._session.screen_triangle(self._region, self._rv3d, point.face),
                         centre=self._cursor)
        self._dabs += 1
        self._changed = True
        self._last_dab = self._cursor

    def handle(self, context, event):
        if event.type in NAVIGATION and not self._painting:
            return {'PASS_THROUGH'}
        if event.type in MOUSE_MOVES:
            if self._painting:
                self._dab()
                self._hints(context)
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' and event.value == 'RELEASE' and self._painting:
            if not self._changed:
                self.report({'WARNING'}, "Blend Texture: the stroke does not cross the texture")
                return self._end(context, commit=False)
            self._stroke.finish()
            return self._end(context, commit=True)
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in CANCEL:
            return self._end(context, commit=False)
        if event.type == 'LEFTMOUSE' and not self._painting:
            self._begin(event)
        return {'RUNNING_MODAL'}

    def draw_pixels(self):
        draw.airbrush(self._cursor, self._radius,
                      self._invert if self._painting else modal.ctrl_held)


classes = (DEPICT_OT_texture_blend,)
