# SPDX-License-Identifier: GPL-3.0-or-later
"""The Place tool's operator, depict.texture_place (thesis §1.3 "texture
placement mode"): move, rotate and scale the active texture with the mouse
as G, R and S do for objects (motion.PlaceMotion), or two-point placement
(two_points.py). It only previews: on confirm it hands its result to
depict.transform_texture (registered: F9 edits it)."""

import math

import bpy
import numpy as np
from bpy.props import EnumProperty

from ...utils import draw as overlay
from .. import arrays
from . import draw, motion
from .modal import CANCEL, MOUSE_MOVES, NAVIGATION, TextureModal
from .two_points import TwoPointPlacement


class DEPICT_OT_texture_place(TwoPointPlacement, TextureModal, bpy.types.Operator):
    """Move, rotate or scale the active texture on the surface with the mouse, as G, R and S do for objects"""

    bl_idname = "depict.texture_place"
    bl_label = "Place Texture"
    hint = ("Move mouse: transform    G/R/S: move/rotate/scale    X/Y: image axis    0-9 . -: type a value    "
            "LMB/Enter: confirm    Esc/RMB: cancel")

    mode: EnumProperty(name="Mode", options={'SKIP_SAVE'}, items=(
        ('TRANSLATE', "Move", "Slide the texture over the surface"),
        ('ROTATE', "Rotate", "Turn the texture about its centre"),
        ('SCALE', "Scale", "Grow or shrink the texture about its centre"),
        ('TWO_POINTS', "Two Points", "Click where the tool's first texture point goes, then where the second "
                                     "goes: the texture moves, turns and scales to fit (thesis Fig. 1.3)"),
    ))

    def start(self, context, event):
        settings = context.scene.depict_texture_tools
        pressed = event.type == 'LEFTMOUSE' and event.value == 'PRESS'
        if self.mode == 'TWO_POINTS' or (pressed and self.mode == 'TRANSLATE'
                                         and settings.place_method == 'TWO_POINTS'):
            return self.start_two_points(context, pressed)
        s = self._session
        self._done = None                       # the modes before the current one, composed
        self._pressed = pressed
        self._press_xy = self._cursor
        # The pivot: the patch vertex whose UV is nearest to the image centre.
        uv = s.uv
        k = int(np.argmin(np.hypot(uv[:, 0] - 0.5, uv[:, 1] - 0.5)))
        vertex = int(s.patch_vertices[k])
        self._pivot_uv = uv[k]
        self._pivot_xy = s.project(self._region, self._rv3d, s.geometry.V[vertex][None, :])[0]
        self._jacobian = self._pivot_jacobian(vertex, uv)
        if self._jacobian is None or not np.all(np.isfinite(self._pivot_xy)):
            self.report({'WARNING'}, "Place Texture: the texture's centre is not in view; turn the view toward it")
            return {'CANCELLED'}
        self._begin_mode(self.mode)
        return None

    def _pivot_jacobian(self, vertex, uv):
        s = self._session
        F = s.geometry.F
        faces = s.patch_faces[(F[s.patch_faces] == vertex).any(axis=1)]
        rows = np.searchsorted(s.patch_vertices, F[faces])
        for face, row in zip(faces, rows):
            try:
                return motion.screen_to_uv_jacobian(s.screen_triangle(self._region, self._rv3d, int(face)), uv[row])
            except ValueError:
                continue
        return None

    def _begin_mode(self, mode):
        if getattr(self, "_motion", None) is not None:
            current = self._motion.motion(self._session.aspect)
            self._done = current if self._done is None else self._done.then(current)
        self._motion = motion.PlaceMotion(mode, self._cursor, self._pivot_xy, self._state_uv(self._pivot_uv),
                                          self._state_jacobian())
        self._number = motion.NumberInput()
        self._grab = self._uv_under(self._cursor)

    def _state_uv(self, uv):
        """A UV of the committed state as the modes done so far show it."""
        if self._done is None:
            return np.asarray(uv, dtype=np.float64)
        aspect = self._session.aspect
        return arrays.from_image_units(self._done.apply(arrays.to_image_units(uv, aspect)), aspect)[0]

    def _state_jacobian(self):
        if self._done is None:
            return self._jacobian
        aspect = self._session.aspect
        a = self._done.a
        A = np.array([[a.real, -a.imag], [a.imag, a.real]])
        D = np.diag([aspect, 1.0])
        return np.linalg.inv(D) @ A @ D @ self._jacobian

    def _uv_under(self, xy):
        point = self.pick(xy)
        return None if point is None else self._state_uv(self._session.uv_at(point))

    def _similarity(self):
        current = self._motion.motion(self._session.aspect)
        return current if self._done is None else self._done.then(current)

    def header(self):
        if self.mode == 'TWO_POINTS':
            return self.two_points_header(bpy.context)
        m = self._motion
        axis = f"  along image {m.axis}" if m.axis else ""
        typed = f"  [{self._number.text}]" if self._number.text else ""
        return f"Place Texture: {m.describe()}{axis}{typed}"

    def _update(self):
        value = self._number.value
        if value is not None:
            self._motion.set_typed(value)
        else:
            now = self._uv_under(self._cursor) if self._motion.mode == 'TRANSLATE' else None
            self._motion.move(self._cursor, self._grab, now)
        self._session.preview_similarity(self._similarity())
        self._changed = True

    def handle(self, context, event):
        if self.mode == 'TWO_POINTS':
            return self.handle_two_points(context, event)
        if event.type in NAVIGATION:
            return {'PASS_THROUGH'}
        if event.type in MOUSE_MOVES:
            self._update()
            self._hints(context)
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' and event.value == 'RELEASE':
            # Started by a press in the toolbar tool: a drag ends on release, a click goes on until the next click.
            moved = math.hypot(self._cursor[0] - self._press_xy[0], self._cursor[1] - self._press_xy[1]) > 3
            if self._pressed and moved:
                return self._confirm(context)
            self._pressed = False
            return {'RUNNING_MODAL'}
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' or event.type in {'RET', 'NUMPAD_ENTER'}:
            return self._confirm(context)
        if event.type in CANCEL:
            return self._end(context, commit=False)
        if event.type in {'G', 'R', 'S'}:
            self._begin_mode({'G': 'TRANSLATE', 'R': 'ROTATE', 'S': 'SCALE'}[event.type])
        elif event.type in {'X', 'Y'}:
            self._motion.toggle_axis(event.type)
        elif self._number.key(event.type):
            pass
        else:
            return {'RUNNING_MODAL'}
        self._update()
        self._hints(context)
        return {'RUNNING_MODAL'}

    def _confirm(self, context):
        """Hand the placement to depict.transform_texture (hand_over): F9 and Adjust Last Operation
        edit its translation, rotation and scale as for G, R and S on objects. This operator only
        previewed: it has no undo step of its own."""
        if not self._changed:
            return self._end(context, commit=False)
        return self.hand_over(context, "depict.transform_texture",
                              transform_arguments(self._similarity(), self._pivot_uv, self._session.aspect))

    def draw_pixels(self):
        if self.mode == 'TWO_POINTS':
            self.draw_two_points()
            return
        overlay.circles([self._pivot_xy], 6.0, draw.RADIUS_COLOR, 2)
        if self._motion.mode != 'TRANSLATE':
            overlay.polyline([self._pivot_xy, self._cursor], draw.BRUSH_COLOR)


def transform_arguments(S, pivot_uv, aspect):
    """depict.transform_texture's translate, rotate, scale and pivot for the coordinate change S
    (image units) of a placement: that operator applies arrays.image_motion(...), which is S."""
    M = S.inverse()  # the motion of the image on the surface: z -> a (z - p) + p + offset
    p = arrays.to_image_units(np.asarray(pivot_uv, dtype=np.float64), aspect)[0]
    pivot = complex(p[0], p[1])
    offset = M.b - pivot + M.a * pivot
    translate = arrays.from_image_units(np.array([[offset.real, offset.imag]]), aspect)[0]
    return {"translate": (float(translate[0]), float(translate[1])), "rotate": float(math.atan2(M.a.imag, M.a.real)),
            "scale": float(abs(M.a)), "pivot": (float(pivot_uv[0]), float(pivot_uv[1]))}


classes = (DEPICT_OT_texture_place,)
