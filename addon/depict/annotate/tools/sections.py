# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate tool's cross-section modes (thesis §3.4.1, §3.4.2).

* ``depict.draw_cross_section`` (Alt+C, or the context menu): the cross-section shape adjustment mode, a
  canvas over the spine where a closed curve is drawn freehand (x along the symmetry director, normalised
  by the core) or a palette shape is picked with 1-5.
* ``depict.pick_sections`` (Alt+T same tilt, Alt+S same scale, or the context menu): click the
  cross-sections (handles or spine points; an ellipsoid's one) that share a tilt or scale, Enter to add
  the annotation.

Every change goes through annotate.api's edits, so it undoes, rebuilds and reports like the operators.
"""

import math

import bpy
import numpy as np

from .. import api, handles, model, schema
from ..messages import explain
from . import overlay, viewport

CANVAS_RADIUS_PX = 70.0  # radius of the unit circle on the cross-section canvas
PALETTE_KEYS = {'ONE': 'CIRCLE', 'TWO': 'ELLIPSE', 'THREE': 'SQUARE', 'FOUR': 'TRIANGLE', 'FIVE': 'HALF_DISK',
                'NUMPAD_1': 'CIRCLE', 'NUMPAD_2': 'ELLIPSE', 'NUMPAD_3': 'SQUARE', 'NUMPAD_4': 'TRIANGLE',
                'NUMPAD_5': 'HALF_DISK'}
_CANVAS_HINT = ("Cross-section at t = {:.2f}: draw a closed curve (x along the director)    "
                "1-5: circle, ellipse, square, triangle, half disk    Esc/RMB: cancel")
_PICK_HINT = ("{}: click the cross-sections to make equal ({} picked)    Backspace: remove last    "
              "Enter/Space: add    Esc/RMB: cancel")


def _primitives(scene):
    return model.placed_primitives(scene)  # where the parts are


def _circle(center, radius, n=64):
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.asarray(center, dtype=np.float64) + radius * np.stack([np.cos(a), np.sin(a)], axis=1)


def _disc_tris(center, radius, n=64):
    """TRIS (3D, z = 0) of a filled disc."""
    ring = _circle(center, radius, n)
    c = np.asarray(center, dtype=np.float64)
    tris = np.stack([np.repeat(c[None], n, axis=0), ring, np.roll(ring, -1, axis=0)], axis=1).reshape(-1, 2)
    return np.hstack([tris, np.zeros((len(tris), 1))]).tolist()


class _Modal(viewport.ToolOperator):
    """Status/header hints and the POST_VIEW draw handler of a modal interaction, removed on every exit."""

    def _start(self, context, draw):
        def draw_in_this_view():  # not in the checking view
            if bpy.context.region == self._view.region:
                draw()

        self._handler = bpy.types.SpaceView3D.draw_handler_add(draw_in_this_view, (), 'WINDOW', 'POST_VIEW')
        context.window_manager.modal_handler_add(self)
        self._hint_set(context)

    def _hint_set(self, context, extra=""):
        viewport.show_hint(context, self._hint() + (f"    ({extra})" if extra else ""))

    def _cleanup(self, context):
        if getattr(self, "_handler", None) is not None:
            bpy.types.SpaceView3D.draw_handler_remove(self._handler, 'WINDOW')
            self._handler = None
        viewport.show_hint(context, None)

    def cancel(self, context):
        self._cleanup(context)


class DEPICT_OT_draw_cross_section(_Modal, bpy.types.Operator):
    """Draw a cylinder's cross-section at t freehand over its spine, or pick one from the palette (thesis §3.4.1)"""
    bl_idname = "depict.draw_cross_section"
    bl_label = "Draw Cross-Section"
    bl_options = {'REGISTER', 'UNDO'}

    primitive_id: bpy.props.IntProperty(name="Id", min=0, description="0: the cylinder under the mouse")
    t: bpy.props.FloatProperty(name="t", min=0.0, max=1.0, default=0.5,
                               description="Where on the spine (with an id)")

    def begin(self, context, event, an, view):
        self._an, self._view = an, view
        xy, scale = view.xy(event), view.scale()
        if xy is None or scale is None:
            self.report({'WARNING'}, "Look at the drawing (camera or top view) to draw a cross-section")
            return {'CANCELLED'}
        primitives = _primitives(context.scene)
        if not self.primitive_id:
            hit = handles.section_at(self._an, primitives, xy, viewport.PICK_RADIUS_PX * scale)
            if hit is None or primitives[hit[0]]["type"] != schema.CYLINDER:
                self.report({'WARNING'}, "Point at a generalized cylinder's spine to draw its cross-section")
                return {'CANCELLED'}
            self.primitive_id, self.t = primitives[hit[0]]["id"], hit[1]
        index, p = api.cylinder_item(self, context.scene, self.primitive_id)
        if p is None:
            return {'CANCELLED'}
        self._index, self._p = index, p
        self._center = handles.frame2(p["spine"], self.t)[0]
        self._radius = CANVAS_RADIUS_PX * scale
        self._points = []
        self._start(context, self._draw)
        return {'RUNNING_MODAL'}

    def _hint(self):
        return _CANVAS_HINT.format(self.t)

    def _draw(self):
        region = bpy.context.region
        c, r = self._center, self._radius
        overlay.draw_geometry({"canvas": ([], _disc_tris(c, 1.35 * r)),
                    "annotation": (overlay.lines(_circle(c, r), closed=True) +  # the unit circle
                                   overlay.lines([c, c + [1.25 * r, 0.0]]) +  # x: the symmetry director
                                   overlay.lines([c + [1.25 * r, 0.0], c + [1.1 * r, 0.08 * r]]) +
                                   overlay.lines([c + [1.25 * r, 0.0], c + [1.1 * r, -0.08 * r]]), []),
                    "stroke": (overlay.lines(self._points) if len(self._points) > 1 else [], [])}, region)

    def _apply(self, context, key):
        sections = api.with_section_key(self._p["sections"], key)
        return api.replace_primitive(viewport.StatusReports(self), context, self._an, self._index,
                                           dict(self._p, sections=sections))

    def modal(self, context, event):
        try:
            if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
                self._cleanup(context)
                return {'CANCELLED'}
            if event.type in PALETTE_KEYS and event.value == 'PRESS':
                self._cleanup(context)
                return self._apply(context, api.section_key(self._an, self.t,
                                                                  PALETTE_KEYS[event.type].lower()))
            if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE', 'LEFTMOUSE'}:
                xy = self._view.xy(event)
                if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
                    self._points = [] if xy is None else [xy]
                else:
                    viewport.extend_stroke(self._points, xy)
                context.area.tag_redraw()
                if event.type == 'LEFTMOUSE' and event.value == 'RELEASE' and self._points:
                    return self._finish(context)
            return {'RUNNING_MODAL'}
        except Exception:
            self._cleanup(context)
            raise

    def _finish(self, context):
        drawn = np.asarray(self._points, dtype=np.float64) - self._center
        self._points = []
        try:
            key = api.section_key(self._an, self.t, "drawn", drawn)
        except ValueError as error:  # stay in the mode: the user draws again or cancels
            self._hint_set(context, "Cross-section: " + explain(error) + "; draw again")
            return {'RUNNING_MODAL'}
        self._cleanup(context)
        return self._apply(context, key)


class DEPICT_OT_pick_sections(_Modal, bpy.types.Operator):
    """Click the cross-sections that share a tilt or a scale, then press Enter to annotate them (thesis §3.4.2)"""
    bl_idname = "depict.pick_sections"
    bl_label = "Pick Equal Cross-Sections"
    bl_options = {'REGISTER', 'UNDO'}

    kind: bpy.props.EnumProperty(name="Kind", items=(('SAME_TILT', "Same Tilt", ""),
                                                     ('SAME_SCALE', "Same Scale", "")))
    start: bpy.props.EnumProperty(name="Start", items=(
        ('CURSOR', "Under the Mouse", "Start with the cross-section under the mouse"),
        ('ACTIVE', "Active", "Start with the active primitive's cross-section at the edit t"),
        ('NONE', "None", "Start with nothing picked")))

    def begin(self, context, event, an, view):
        self._an, self._view = an, view
        self._scale = view.scale()
        if self._scale is None:
            self.report({'WARNING'}, "Look at the drawing (camera or top view) to pick cross-sections")
            return {'CANCELLED'}
        self._picked = []  # section refs {"primitive", "t"}
        p = model.active_primitive(context.scene)
        if self.start == 'CURSOR':
            self._pick(context, event)
        elif self.start == 'ACTIVE' and p is not None:
            t = model.settings(context.scene).edit_t if p.kind == 'CYLINDER' else 0.0
            self._picked.append({"primitive": p.id, "t": t})
        self._start(context, self._draw)
        return {'RUNNING_MODAL'}

    def _hint(self):
        return _PICK_HINT.format("Same tilt" if self.kind == 'SAME_TILT' else "Same scale", len(self._picked))

    def _pick(self, context, event):
        xy = self._view.xy(event)
        if xy is None:
            return
        primitives = _primitives(context.scene)
        hit = handles.section_at(self._an, primitives, xy, viewport.PICK_RADIUS_PX * self._scale)
        if hit is not None:
            self._picked.append({"primitive": primitives[hit[0]]["id"], "t": float(hit[1])})

    def _draw(self):
        by_id = {p["id"]: p for p in _primitives(bpy.context.scene)}
        centers = []
        for ref in self._picked:
            p = by_id.get(ref["primitive"])
            if p is not None:
                centers.append(handles.frame2(p["spine"], ref["t"])[0] if p["type"] == schema.CYLINDER
                               else np.array(p["center"]))
        if centers:
            overlay.draw_geometry({"stroke": ([], overlay.squares(centers, 1.6 * viewport.HANDLE_SIZE_PX * self._scale))},
                       bpy.context.region)

    def modal(self, context, event):
        try:
            if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
                self._cleanup(context)
                return {'CANCELLED'}
            if event.type == 'LEFTMOUSE' and event.value == 'PRESS':
                self._pick(context, event)
                self._hint_set(context)
            elif event.type == 'BACK_SPACE' and event.value == 'PRESS' and self._picked:
                self._picked.pop()
                self._hint_set(context)
            elif event.type in {'RET', 'NUMPAD_ENTER', 'SPACE'} and event.value == 'PRESS':
                if len(self._picked) < 2:
                    self._hint_set(context, "pick at least two cross-sections")
                    return {'RUNNING_MODAL'}
                self._cleanup(context)
                d = {"type": self.kind.lower(), "sections": self._picked}
                return api.add_annotation(viewport.StatusReports(self), context, self._an, d)
            elif event.type in {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE'}:
                return {'PASS_THROUGH'}  # navigate while picking
            return {'RUNNING_MODAL'}
        except Exception:
            self._cleanup(context)
            raise


classes = (DEPICT_OT_draw_cross_section, DEPICT_OT_pick_sections)
