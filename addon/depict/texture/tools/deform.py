# SPDX-License-Identifier: GPL-3.0-or-later
"""The Deform tool's operator, depict.texture_deform (thesis §1.3 "texture
deformation mode"): a press grabs the texture (a live constraint, limited
by the radius widget when it is on), a drag moves it, the release pins it;
a press on a pin selects it."""

import bpy

from ...utils import draw as overlay
from .. import api
from . import draw, motion
from .modal import CANCEL, MOUSE_MOVES, NAVIGATION, TextureModal

PIN_PICK_PIXELS = 10.0


class DEPICT_OT_texture_deform(TextureModal, bpy.types.Operator):
    """Drag the texture: press on a feature, drag it where it belongs, release to pin it there
    (a click on a pin selects it)"""

    bl_idname = "depict.texture_deform"
    bl_label = "Deform Texture"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}
    hint = ("LMB drag: drag the texture and pin it    LMB on a pin: select it    X/Delete: remove the selected pin    "
            "F: radius    Esc/RMB: cancel the drag")

    def start(self, context, event):
        self._handle_id = None
        self._live_xy = None
        if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
            return self._press(context)
        return None

    def header(self):
        layer = self.layer
        radius = f"radius {layer.radius:.0f} px" if layer.use_radius and layer.radius_unit == 'VIEW' else (
            f"radius {layer.scene_radius:.3g}" if layer.use_radius else "no radius limit")
        state = "dragging" if self._handle_id is not None else "press on the texture to drag it"
        if self._handle_id is not None and self._session.clamped:
            state = "dragging, stopped at the last position without folds"
        flipped = len(self._session.flipped_faces())
        folds = f", {flipped} flipped triangles (folds)" if flipped else ""
        return f"Deform Texture '{layer.name}': {state}, {len(layer.pins)} pins, {radius}{folds}"

    def _press(self, context):
        """A press: select the pin under the mouse, or grab the texture there.
        Returns a result set to end the operator, or None to run on."""
        s = self._session
        k = motion.nearest_index(s.project(self._region, self._rv3d, s.pin_locations()), self._cursor,
                                 PIN_PICK_PIXELS)
        if k is not None:
            index = next(i for i, p in enumerate(self.layer.pins) if p.uid == s.pins[k].uid)
            self.layer.active_pin = index
            self.report({'INFO'}, f"Pin {index + 1} of {len(s.pins)} selected")
            return self._end_selected(context)
        point = self.pick(self._cursor)
        if point is None:
            self.report({'WARNING'}, "Deform Texture: press on the texture (nothing of it is under the cursor)")
            return {'CANCELLED'} if getattr(self, "_handler", None) is None else self._end(context, commit=False)
        ring = s.layer_radius_ring(point, (self._region, self._rv3d), centre=self._cursor)
        absorbed = []
        self._handle_id = s.begin_live_constraint(point, ring_faces=ring, absorbed_pins=absorbed)
        warning = api.absorbed_warning(absorbed)
        if warning:
            self.report({'WARNING'}, f"Deform Texture: the radius widget's ring glued over a pin: {warning}")
        self._live_xy = self._cursor
        return None

    def _end_selected(self, context):
        """A click that selects a pin ends without an undo step of its own (CANCELLED: Blender
        pushes none), so one Ctrl+Z undoes the last edit, not the selection."""
        if getattr(self, "_handler", None) is not None:
            self._end(context, commit=False)
        return {'CANCELLED'}

    def handle(self, context, event):
        s = self._session
        if event.type in NAVIGATION and self._handle_id is None:
            return {'PASS_THROUGH'}
        if event.type in MOUSE_MOVES:
            if self._handle_id is not None:
                point = self.pick(self._cursor)
                if point is not None:
                    s.move_live_constraint(self._handle_id, point)
                    s.write_uvs()
                    self._live_xy = self._cursor
                    self._changed = True
                    self._hints(context)
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' and event.value == 'RELEASE' and self._handle_id is not None:
            pin = s.release_to_pin(self._handle_id)
            self._handle_id = None
            result = self._end(context, commit=True)
            if result == {'FINISHED'}:
                layer = self.layer
                layer.active_pin = len(layer.pins) - 1
                u, v = pin.texture_point
                self.report({'INFO'}, f"Texture point ({u:.4f}, {v:.4f}) pinned")
            return result
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in CANCEL:
            if self._handle_id is not None:
                s.cancel_live_constraint(self._handle_id)
                self._handle_id = None
            return self._end(context, commit=False)
        if event.type == 'LEFTMOUSE' and self._handle_id is None:
            result = self._press(context)
            self._hints(context)
            return result if result is not None else {'RUNNING_MODAL'}
        return {'RUNNING_MODAL'}

    def draw_pixels(self):
        if self._handle_id is None or self._live_xy is None:
            return
        layer = self.layer
        if layer.use_radius and layer.radius_unit == 'VIEW':
            draw.radius_widget(self._live_xy, layer.radius)
        overlay.circles([self._live_xy], 5.0, draw.LIVE_COLOR, 3)


classes = (DEPICT_OT_texture_deform,)
