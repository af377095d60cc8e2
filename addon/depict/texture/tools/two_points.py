# SPDX-License-Identifier: GPL-3.0-or-later
"""Two-point placement, the Place tool's method Two Points (thesis Fig. 1.3):
click where the tool's first texture point goes, then where the second
goes; the texture moves, turns and scales to fit. The second click hands
the placement to depict.place_texture (registered: F9 edits its points)."""

import math

from ...utils import draw as overlay
from .. import api
from . import draw
from .modal import CANCEL, MOUSE_MOVES, NAVIGATION


class TwoPointPlacement:
    """Mix-in of the Place tool's operator (a TextureModal) for mode TWO_POINTS."""

    two_point_hint = "LMB: first point, then second point    Esc/RMB: cancel"

    def start_two_points(self, context, pressed):
        self.mode = 'TWO_POINTS'
        self.hint = self.two_point_hint
        self._first = None
        if pressed:
            self._click(context)

    def _texture_points(self, context):
        settings = context.scene.depict_texture_tools
        return tuple(settings.place_point_1), tuple(settings.place_point_2)

    def _click(self, context):
        """A click of two-point placement: the first point, or the second (which confirms)."""
        point = self.pick(self._cursor)
        if point is None:
            self.report({'WARNING'}, "Place Texture: click on the texture (nothing of it is under the cursor)")
            return None
        if self._first is None:
            self._first = (point, self._cursor)
            return None
        if math.hypot(self._cursor[0] - self._first[1][0], self._cursor[1] - self._first[1][1]) <= 3:
            self.report({'WARNING'}, "Place Texture: click the second point away from the first")
            return None
        return self._confirm_two_points(context, point)

    def _preview_two_points(self, context):
        point = self.pick(self._cursor)
        if self._first is None or point is None:
            return
        uv1, uv2 = self._texture_points(context)
        try:
            S = self._session.two_point_similarity(self._first[0], uv1, point, uv2)
        except api.TextureOperationError:
            return  # the mouse is still on the first point
        self._session.preview_similarity(S)
        self._changed = True

    def _confirm_two_points(self, context, point):
        """Hand the placement to depict.place_texture (hand_over: F9 edits its points)."""
        uv1, uv2 = self._texture_points(context)
        first = self._first[0]
        self._session.two_point_similarity(first, uv1, point, uv2)  # raises (reported) for coinciding points
        return self.hand_over(context, "depict.place_texture", {
            "face": int(first.face), "barycentric": tuple(map(float, first.barycentric)),
            "face_2": int(point.face), "barycentric_2": tuple(map(float, point.barycentric)),
            "texture_point": uv1, "texture_point_2": uv2})

    def handle_two_points(self, context, event):
        if event.type in NAVIGATION:
            return {'PASS_THROUGH'}
        if event.type in MOUSE_MOVES:
            self._preview_two_points(context)
            return {'RUNNING_MODAL'}
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in CANCEL:
            return self._end(context, commit=False)
        if event.type == 'LEFTMOUSE':
            result = self._click(context)
            if result is not None:
                return result
            self._hints(context)
        return {'RUNNING_MODAL'}

    def two_points_header(self, context):
        uv1, uv2 = self._texture_points(context)
        which, uv = ("first", uv1) if self._first is None else ("second", uv2)
        return (f"Place Texture (two points): click where texture point ({uv[0]:.2f}, {uv[1]:.2f}) goes, "
                f"the {which} point")

    def draw_two_points(self):
        if self._first is not None:
            overlay.polyline([self._first[1], self._cursor], draw.BRUSH_COLOR)
            overlay.circles([self._first[1]], 5.0, draw.LIVE_COLOR, 3)
        overlay.circles([self._cursor], 5.0, draw.RADIUS_COLOR, 2)
