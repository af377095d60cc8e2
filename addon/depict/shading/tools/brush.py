# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.shading_draw: the modal brush of Shading Edit mode (thesis ch. 2 §2.4).

While it runs, the viewport shows the shading widget's rho (display.py).
Drag with the left mouse button (or a pen) to draw a stroke; while it is
drawn, the stroke is solved without refinement about ten times a second and
the display shows that result (Live Preview); on release it
is applied with the brush settings of the Depict > Shading > Brush panel
(pen pressure scales the width when "Pressure Width" is on), added to the
stroke list and is its own undo step (pushed when the next stroke starts,
the last one's when the tool ends, as this operator's). F resizes the brush as in
Blender's paint modes (move, then click or press F again; Esc/right click
restores). 1 / 2 / 3 pick the shading, silhouette or highlight-motion brush.
Esc or right click cancels the stroke being drawn; when no stroke is being
drawn they, Enter and Space end the tool. Middle mouse and wheel navigate.
Its overlay (utils/draw.py): the brush circle and the stroke, red while the preview fails.
"""

import time

import bpy
import numpy as np
from bpy.props import BoolProperty

from ... import native
from ...utils import context as context_checks
from ...utils import draw, redo
from ...utils.context import window_region
from .. import api, display, sessions, views
from ..failure import ShadingFailure

_NAVIGATION_EVENTS = {
    'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'WHEELINMOUSE', 'WHEELOUTMOUSE',
    'TRACKPADPAN', 'TRACKPADZOOM', 'NDOF_MOTION',
}
_KIND_KEYS = {'ONE': 'SHADING', 'TWO': 'SILHOUETTE', 'THREE': 'HIGHLIGHT_MOTION'}
_STATUS = ("LMB drag: draw stroke    F: brush width    1/2/3: shading/silhouette/highlight brush    "
           "Esc/RMB: cancel stroke or leave    Enter: leave    MMB/Wheel: navigate")
_COLOR = (1.0, 0.45, 0.1, 0.9)
_FAILED_COLOR = (1.0, 0.1, 0.1, 0.9)  # the stroke while its live preview fails (the header says why)
_PREVIEW_INTERVAL = 0.1  # seconds between live-preview solves while drawing


class DEPICT_OT_shading_draw(bpy.types.Operator):
    """Draw shading, silhouette and highlight-motion strokes on the active mesh's shaded image"""

    bl_idname = "depict.shading_draw"
    bl_label = "Draw Shading Strokes"
    # Every applied stroke is its own undo step: each one's step is pushed when the next stroke
    # starts, the last one's as this operator's when the session ends (FINISHED), so the redo
    # stack ends with this operator, not with the one run before the session (F9).
    bl_options = {'REGISTER', 'UNDO'}

    single: BoolProperty(
        name="Single Stroke", options={'SKIP_SAVE', 'HIDDEN'},
        description="Start drawing at once and end after one stroke (the Shading Stroke toolbar tool)")

    @classmethod
    def poll(cls, context):
        problem = context_checks.mesh_problem(context)
        if problem is None and (context.area is None or context.area.type != 'VIEW_3D'):
            problem = "Draw strokes in a 3D viewport"
        if problem:
            cls.poll_message_set(problem)
        return problem is None

    def invoke(self, context, event):
        if not self.poll(context):
            self.report({'WARNING'}, "Drawing strokes needs an active mesh in Object Mode in a 3D viewport")
            return {'CANCELLED'}
        if native.require(self) is None:
            return {'CANCELLED'}
        self._area = context.area
        self._region = window_region(context.area)
        if self._region is None:
            self.report({'WARNING'}, "This 3D viewport has no main region")
            return {'CANCELLED'}
        self._rv3d = context.area.spaces.active.region_3d
        self._points = []
        self._pressure = []
        self._drawing = False
        self._resize = None  # (anchor, width before) while F resizes
        self._cursor = self._region_co(event)
        self._applied = 0
        self._unpushed = False  # an applied stroke whose undo step is not pushed yet
        self._preview_failed = False  # the stroke then draws in _FAILED_COLOR
        self._handler = bpy.types.SpaceView3D.draw_handler_add(_draw_overlay, (self,), 'WINDOW', 'POST_PIXEL')
        display.hold()
        context.window_manager.modal_handler_add(self)
        self._hints(context)
        if self.single and event.type == 'LEFTMOUSE':
            self._begin_stroke(context, event)
        display.tag_redraw(context)
        return {'RUNNING_MODAL'}

    def _begin_stroke(self, context, event):
        self._drawing = True
        self._cursor = self._region_co(event)
        self._points = [self._cursor]
        self._pressure = [event.pressure if event.pressure > 0 else 1.0]
        self._start_preview(context)

    def _region_co(self, event):
        return (event.mouse_x - self._region.x, event.mouse_y - self._region.y)

    def _hints(self, context, text=None):
        settings = context.scene.depict_shading
        kind = settings.bl_rna.properties["kind"].enum_items[settings.kind].name
        header = text or (f"Shading strokes: {kind} brush, width {settings.width:.0f} px, "
                          f"{settings.mode.lower()} {settings.value:.2f}  |  {self._applied} applied")
        self._area.header_text_set(header)
        if context.workspace is not None:
            context.workspace.status_text_set(_STATUS)

    def modal(self, context, event):
        try:
            return self._handle(context, event)
        except Exception:
            self._finish(context)
            raise

    def _handle(self, context, event):
        settings = context.scene.depict_shading
        if event.type in _NAVIGATION_EVENTS and not self._drawing:
            return {'PASS_THROUGH'}
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
            self._cursor = self._region_co(event)
            if self._resize is not None:
                anchor, _ = self._resize
                settings.width = max(1.0, 2.0 * float(np.hypot(self._cursor[0] - anchor[0],
                                                               self._cursor[1] - anchor[1])))
                self._hints(context)
            elif self._drawing:
                self._points.append(self._cursor)
                self._pressure.append(event.pressure if event.pressure > 0 else 1.0)
                self._update_preview(context)
            self._region.tag_redraw()
            return {'RUNNING_MODAL'}
        if event.value != 'PRESS' and not (event.type == 'LEFTMOUSE' and event.value == 'RELEASE'):
            return {'RUNNING_MODAL'}

        if self._resize is not None:
            if event.type in {'LEFTMOUSE', 'F', 'RET', 'NUMPAD_ENTER'} and event.value == 'PRESS':
                self._resize = None
            elif event.type in {'ESC', 'RIGHTMOUSE'}:
                settings.width = self._resize[1]
                self._resize = None
            self._hints(context)
            self._region.tag_redraw()
            return {'RUNNING_MODAL'}

        if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
            self._begin_stroke(context, event)
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' and event.value == 'RELEASE':
            if self._drawing:
                self._drawing = False
                display.clear_preview()
                self._apply(context)
                self._stop_preview()
                self._points = []
                self._region.tag_redraw()
                if self.single:  # the stroke is depict.shading_stroke's (_hand_over): nothing to register here
                    self._finish(context)
                    return {'CANCELLED'}
            return {'RUNNING_MODAL'}
        if event.type in {'ESC', 'RIGHTMOUSE'}:
            if self._drawing and not self.single:
                self._drawing = False
                self._stop_preview(context)
                self._points = []
                self._hints(context, "Shading strokes: stroke cancelled")
                self._region.tag_redraw()
                return {'RUNNING_MODAL'}
            self._finish(context)
            return {'FINISHED'} if self._unpushed else {'CANCELLED'}
        if event.type in {'RET', 'NUMPAD_ENTER', 'SPACE'} and not self._drawing:
            self._finish(context)
            return {'FINISHED'} if self._unpushed else {'CANCELLED'}
        if event.type == 'F' and not self._drawing:
            anchor = (self._cursor[0] - settings.width / 2.0, self._cursor[1])
            self._resize = (anchor, settings.width)
            self._hints(context, "Brush width: move the mouse, click or F to confirm, Esc to cancel")
            return {'RUNNING_MODAL'}
        if event.type in _KIND_KEYS and not self._drawing:
            settings.kind = _KIND_KEYS[event.type]
            self._hints(context)
            return {'RUNNING_MODAL'}
        return {'RUNNING_MODAL'}

    def _width(self, settings):
        if settings.pressure_width and self._pressure:
            return max(0.5, settings.width * float(np.mean(self._pressure)))
        return settings.width

    def _start_preview(self, context):
        """The stroke's session on the mesh as it is now (sessions.session_for): live preview
        solves on it (no refinement) and the release applies with it."""
        self._session = None
        self._last_preview = 0.0
        self._preview_failed = False
        settings = context.scene.depict_shading
        if not settings.live_preview:
            return
        try:
            params = api.build_params(context, settings, np.zeros((2, 2)),
                                            views.region_view(self._region, self._rv3d))
            self._session = sessions.session_for(native.load(), context.active_object, params)
        except ShadingFailure as error:
            self._session = None
            self._preview_failed = True
            self._hints(context, f"No preview: {error}")

    def _update_preview(self, context):
        session = getattr(self, "_session", None)
        now = time.perf_counter()
        if session is None or len(self._points) < 2 or now - self._last_preview < _PREVIEW_INTERVAL:
            return
        session.attributes.width = self._width(context.scene.depict_shading)
        try:
            display.set_preview(context.active_object, *session.preview(np.asarray(self._points)))
            if self._preview_failed:
                self._preview_failed = False
                self._hints(context)
        except ShadingFailure as error:
            # Shown, not swallowed: the header says why the surface does not follow.
            display.clear_preview()
            self._preview_failed = True
            self._hints(context, f"No preview: {error}")
        # Measured after the solve, so a slow solve does not starve the event loop.
        self._last_preview = time.perf_counter()
        display.tag_redraw(context)

    def _stop_preview(self, context=None):
        """End the live preview; with context (a cancelled stroke), keep its session for the next."""
        if context is not None and context.active_object is not None:
            sessions.keep_session(context.active_object, getattr(self, "_session", None))
        self._session = None
        display.clear_preview()

    def _apply(self, context):
        settings = context.scene.depict_shading
        points = np.asarray(self._points, dtype=np.float64)
        if len(points) < 2:
            self.report({'WARNING'}, "Stroke not applied: drag to draw a stroke")
            return
        if self.single:
            self._hand_over(context, settings, points)
            return
        if self._unpushed:
            bpy.ops.ed.undo_push(message="Shading Stroke")  # the previous stroke's step
            self._unpushed = False
        view = views.region_view(self._region, self._rv3d)
        core = native.load()
        obj = context.active_object
        try:
            params = api.build_params(context, settings, points, view)
            params.width = self._width(settings)
            outcome, note = api.apply_and_record(core, obj, params, session=self._session)
        except ShadingFailure as failure:
            self.report({'ERROR'}, f"Shading stroke not applied: {failure}")
            self._hints(context, f"Shading strokes: not applied: {failure}")
            return
        self._applied += 1
        self._unpushed = True
        self.report({'INFO'}, f"Shading stroke on '{obj.name}': {outcome.summary()}" + (f" ({note})" if note else ""))
        self._hints(context)
        display.tag_redraw(context)

    def _hand_over(self, context, settings, points):
        """The toolbar tool's stroke: applied by depict.shading_stroke as a registered call in this
        viewport (the next turn of the event loop), with the preview's session. That operator is
        then the last of the redo stack: F9 and Adjust Last Operation edit the stroke's brush, and
        its undo step is the stroke's."""
        sessions.hand_to_next_stroke(context.active_object, self._session)
        self._session = None
        brush = {name: getattr(settings, name) for name in ("kind", "mode", "value", "softness", "opacity")}
        redo.hand_over("depict.shading_stroke",
                       dict(brush, space='REGION', width=self._width(settings),
                            points=[{"name": "", "co": (float(x), float(y))} for x, y in points]),
                       redo.caller(context.window, self._area, self._region))
        self._applied += 1

    def cancel(self, context):
        self._finish(context)

    def _finish(self, context):
        self._stop_preview(context)
        handler = getattr(self, "_handler", None)
        if handler is not None:
            bpy.types.SpaceView3D.draw_handler_remove(handler, 'WINDOW')
            self._handler = None
            display.release()
        area = getattr(self, "_area", None)
        if area is not None:
            area.header_text_set(None)
            area.tag_redraw()
        if context.workspace is not None:
            context.workspace.status_text_set(None)


def _draw_overlay(op):
    """POST_PIXEL: the brush circle at the cursor and the stroke being drawn."""
    if bpy.context.region != op._region:
        return
    settings = bpy.context.scene.depict_shading
    center = op._resize[0] if op._resize is not None else op._cursor
    color = _FAILED_COLOR if op._preview_failed else _COLOR
    draw.circles([center], settings.width / 2.0, color)
    draw.polyline(op._points, color)


classes = (DEPICT_OT_shading_draw,)
