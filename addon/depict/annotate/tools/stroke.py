# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate workspace tool (thesis §3.4.1): strokes create primitives, handles edit them.

With the tool active (toolbar of the 3D viewport, object mode), a left-button
drag over the drawing plane either
  * grabs a handle (annotate/handles.py: scale, tilt, end cap, ellipsoid centre and
    tilt) or the spine (peeling) and drags it, regenerating the meshes on
    every mouse move; or
  * draws a stroke: an open stroke becomes a generalized cylinder with it as
    its spine, a closed one (its ends closer than a quarter of its length)
    an ellipsoid fitted to it, added by a registered depict.add_cylinder /
    add_ellipsoid, so F9 sets the new primitive's scale and tilt. New
    strokes need a view that faces the drawing; elsewhere, or with no
    drawing, the tool says what to do;
  * with Shift, draws a connection curve (§3.4.2): it connects the two
    primitives whose outlines it covers most; a click is the one-point
    variant. A connection that would close a cycle is refused;
  * with Ctrl, over-sketches the nearest cylinder's spine (native
    oversketch_spine: the part between the stroke's ends is replaced, or the
    spine is continued).
Right click opens the context menu of the cross-section under the mouse,
Alt+C draws a cross-section there and Alt+T / Alt+S pick the cross-sections
of a same-tilt / same-scale annotation (sections.py, context_menu.py).
Esc or right click during a drag puts the primitive back as it was; a
stroke the core rejects (too short, self-intersecting, no ellipse) is
reported and adds nothing. The handles are drawn by one draw handler,
registered with the tool and removed on unregister, that draws only while
the tool is active; a modal drag adds its own for the stroke in progress
and removes it on every exit.
"""

import bpy
import numpy as np

from ... import native
from ...utils import redo
from .. import api, handles, model, schema
from ..messages import explain
from . import overlay, viewport

_STROKE_HINT = "Draw: open stroke = cylinder, closed = ellipsoid    Release: create    Esc/RMB: cancel"
_DRAG_HINT = "Drag the {} handle    Release: confirm    Esc/RMB: restore"
_CONNECT_HINT = ("Connection: draw the intersection curve over two primitives (or click in their overlap)    "
                 "Release: connect    Esc/RMB: cancel")
_OVERSKETCH_HINT = "Over-sketch: redraw part of a spine (ends near it)    Release: apply    Esc/RMB: cancel"
CLOSED_STROKE_RATIO = 0.25  # end gap / stroke length below which a stroke is closed (an ellipse)
CLICK_PX = 3.0  # a connection stroke shorter than this is the one-point (drag) variant


class DEPICT_OT_annotate_stroke(viewport.ViewportOperator, bpy.types.Operator):
    """Draw a primitive (open stroke: cylinder, closed stroke: ellipsoid) or drag one of its handles"""
    bl_idname = "depict.annotate_stroke"
    bl_label = "Annotate Stroke"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    connect: bpy.props.BoolProperty(name="Connect", options={'SKIP_SAVE'},
                                    description="Draw a connection curve between two primitives")
    oversketch: bpy.props.BoolProperty(name="Over-sketch", options={'SKIP_SAVE'},
                                       description="Redraw part of the nearest cylinder's spine")
    symmetric: bpy.props.BoolProperty(name="Symmetric", options={'SKIP_SAVE'},
                                      description="Scale handles: keep the spine, move both silhouettes")

    def invoke(self, context, event):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        self._an = core.annotate
        self._region, self._rv3d = context.region, context.region_data
        co = (event.mouse_region_x, event.mouse_region_y)
        self._press_co, self._moved = co, False
        problem = viewport.drawing_problem(context)
        if problem:
            self.report({'WARNING'}, problem)
            return {'CANCELLED'}
        xy = viewport.mouse_to_plane(self._region, self._rv3d, co)
        scale = viewport.world_per_pixel(self._region, self._rv3d, co)
        if xy is None or scale is None:
            self.report({'WARNING'}, viewport.LOOK_AT_DRAWING)
            return {'CANCELLED'}
        self._handler = None
        s = model.settings(context.scene)
        primitives = model.placed_primitives(context.scene)  # handles where the parts are
        self._scale = scale
        hit = None if self.connect or self.oversketch else handles.pick(self._an, primitives, xy,
                                                                        viewport.PICK_RADIUS_PX * scale)
        if hit is not None:
            index, kind, hindex, side, grab_t = hit
            self._mode = 'DRAG'
            self._index, self._handle = index, (kind, hindex, side, grab_t)
            self._start = primitives[index]
            self._offset = model.placement(context.scene, self._start["id"])
            self._last_error, self._last_drag = "", None
            s.active_primitive = index
            self._hint = _DRAG_HINT.format(kind.lower())
        elif not viewport.facing_drawing(self._region, self._rv3d):
            self.report({'WARNING'}, viewport.LOOK_AT_DRAWING)
            return {'CANCELLED'}
        else:
            self._mode = 'CONNECT' if self.connect else 'OVERSKETCH' if self.oversketch else 'STROKE'
            self._points = [xy]
            self._hint = {'CONNECT': _CONNECT_HINT, 'OVERSKETCH': _OVERSKETCH_HINT}.get(self._mode, _STROKE_HINT)
            self._handler = bpy.types.SpaceView3D.draw_handler_add(self._draw_stroke, (), 'WINDOW', 'POST_VIEW')
        viewport.show_hint(context, self._hint)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _draw_stroke(self):
        if len(self._points) > 1:
            overlay.draw_geometry({"stroke": (overlay.lines(self._points), [])}, bpy.context.region)

    def _cleanup(self, context):
        if self._handler is not None:
            bpy.types.SpaceView3D.draw_handler_remove(self._handler, 'WINDOW')
            self._handler = None
        viewport.show_hint(context, None)

    def _restore(self, context):
        _i, item = model.find_primitive(context.scene, self._start["id"])
        if item is not None:
            model.set_primitive(item, model.shifted(self._start, -self._offset))
            try:
                api.rebuild(self._an, context.scene)
            except ValueError:
                pass

    def _drag_to(self, context, xy):
        kind, hindex, side, grab_t = self._handle
        try:
            q = handles.drag(self._an, self._start, kind, hindex, side, grab_t, xy, self.symmetric)
            _i, item = model.find_primitive(context.scene, self._start["id"])
            before = model.primitive_dict(item)
            model.set_primitive(item, model.shifted(q, -self._offset))  # back to its own frame
            try:
                api.rebuild(self._an, context.scene, surface=False)  # the one surface follows on release
            except ValueError:
                model.set_primitive(item, before)  # keep the last shape that built
                raise
            self._last_error = ""
            self._last_drag = (np.asarray(xy, dtype=np.float64), q)
            context.area.header_text_set(self._hint)
        except ValueError as error:
            self._last_error = explain(error)
            context.area.header_text_set(f"{self._hint}    ({self._last_error})")

    def modal(self, context, event):
        try:
            if event.type in {'ESC', 'RIGHTMOUSE'} and event.value == 'PRESS':
                if self._mode == 'DRAG':
                    self._restore(context)
                self._cleanup(context)
                return {'CANCELLED'}
            if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE', 'LEFTMOUSE'}:
                self._moved = self._moved or max(abs(event.mouse_region_x - self._press_co[0]),
                                                 abs(event.mouse_region_y - self._press_co[1])) > CLICK_PX
                xy = viewport.mouse_to_plane(self._region, self._rv3d, (event.mouse_region_x, event.mouse_region_y))
                if xy is not None:
                    if self._mode in {'STROKE', 'CONNECT', 'OVERSKETCH'}:
                        viewport.extend_stroke(self._points, xy)
                    elif self._moved:  # a click on a handle only makes its primitive active
                        self._drag_to(context, xy)
                context.area.tag_redraw()
            if event.type == 'LEFTMOUSE' and event.value == 'RELEASE':
                self._cleanup(context)
                return self._finish(context)
            return {'RUNNING_MODAL'}
        except Exception:
            self._cleanup(context)
            raise

    def _finish(self, context):
        if self._mode == 'DRAG':
            return self._finish_drag(context)
        P = np.asarray(self._points, dtype=np.float64)
        length = float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))) if len(P) > 1 else 0.0
        if self._mode == 'CONNECT':
            return self._connect(context, P if length > CLICK_PX * self._scale else P[:1])
        if self._mode == 'OVERSKETCH':
            return self._oversketch(context, P)
        closed = len(P) >= 5 and length > 0 and np.linalg.norm(P[-1] - P[0]) < CLOSED_STROKE_RATIO * length
        return self._hand_over(context, P, closed)

    def _register(self, context, idname, args):
        """Hand the edit to the registered operator ``idname`` (the next turn of the event loop, in this
        viewport): it makes the edit's one undo step and is the last of the redo stack, so F9 and Adjust
        Last Operation show its parameters and run it again with others. This operator ends CANCELLED:
        nothing to undo of its own."""
        redo.hand_over(idname, args, redo.caller(context.window, context.area, self._region))
        return {'CANCELLED'}

    def _finish_drag(self, context):
        """A drag's last valid shape, made again by depict.drag_handle from the primitive as it was, with the
        handle's value (a scale, a tilt at t, ...) for F9 to show; the live shape is the registered call's to
        make, so the data goes back first (the parts are rebuilt by that call)."""
        if not self._moved:
            return {'CANCELLED'}  # a click that only made the primitive active: no undo step of its own
        if self._last_drag is None:
            self._restore(context)
            self.report({'WARNING'}, "The drag changed nothing" + (f": {self._last_error}" if self._last_error else ""))
            return {'CANCELLED'}
        if self._last_error:
            self.report({'WARNING'}, f"Kept the last valid shape: {self._last_error}")
        target, q = self._last_drag
        kind, hindex, side, grab_t = self._handle
        _i, item = model.find_primitive(context.scene, self._start["id"])
        model.set_primitive(item, model.shifted(self._start, -self._offset))
        args = {"primitive_id": self._start["id"], "handle": kind, "index": hindex, "side": side, "grab_t": grab_t,
                "target": tuple(float(v) for v in target - self._offset), "units": 'WORLD',
                "symmetric": self.symmetric}
        if handles.has_value(q, kind):
            args["angle" if kind in handles.ANGLE_HANDLES else "value"] = handles.handle_value(q, kind, hindex)
        return self._register(context, "depict.drag_handle", args)

    def _hand_over(self, context, P, closed):
        """A new primitive's stroke: fitted here first, so that a stroke the core rejects is a
        status-bar warning (a popup under the cursor would swallow the next stroke), then added
        by depict.add_ellipsoid / add_cylinder (_register): F9 sets the new primitive's scale (the
        fitted radius, in world units) and tilt."""
        pixels = np.ascontiguousarray(model.drawing_to_pixels(context.scene, P))
        fit = self._an.ellipsoid_from_stroke if closed else self._an.cylinder_from_stroke
        try:
            fit(pixels, model.view(self._an, context.scene))
        except ValueError as error:
            self.report({'WARNING'}, explain(error))
            return {'CANCELLED'}
        args = {"points": api.points_arg(P), "units": 'WORLD'}
        if not closed:  # the radius it gets, so that the redo panel shows it
            try:
                args["scale"] = api.fitted_radius(self._an, context.scene, P)
            except ValueError:
                pass  # add_cylinder fits it, or says why it cannot
        return self._register(context, "depict.add_ellipsoid" if closed else "depict.add_cylinder", args)

    def _oversketch(self, context, stroke):
        """§3.4.1 over-sketch: the stroke replaces the part of the nearest spine between its ends, made by
        depict.oversketch_spine (_register) once the core accepts it here (a refusal is a warning)."""
        primitives = [model.primitive_dict(p) for p in model.settings(context.scene).primitives]
        target = handles.nearest_cylinder(self._an, primitives, stroke)
        if target is None or len(stroke) < 2:
            self.report({'WARNING'}, "Over-sketch: draw a stroke along a cylinder's spine")
            return {'CANCELLED'}
        snap = viewport.PICK_RADIUS_PX * self._scale
        spec = schema._native_primitive(self._an, target).cylinder
        try:
            self._an.oversketch_spine(spec, np.ascontiguousarray(stroke), snap)
        except ValueError as error:
            self.report({'WARNING'}, explain(error))
            return {'CANCELLED'}
        return self._register(context, "depict.oversketch_spine",
                              {"primitive_id": target["id"], "points": api.points_arg(stroke), "units": 'WORLD',
                               "snap": snap})

    def _connect(self, context, curve):
        """§3.4.2: connect the two primitives the curve covers most, made by depict.add_connection
        (_register) once the core's checks pass here (a refusal is a warning, its curve marked red)."""
        primitives = model.placed_primitives(context.scene)
        under = handles.primitives_under(self._an, primitives, curve)
        if len(under) < 2:
            self.report({'WARNING'}, f"A connection curve must lie over two primitives (found {len(under)})")
            return {'CANCELLED'}
        first, second = under[:2]
        problem = api.annotation_problem(self._an, context.scene, api.connection(first, second, curve))
        if problem:
            self.report({'WARNING'}, problem)
            return {'CANCELLED'}
        return self._register(context, "depict.add_connection",
                              {"first": first, "second": second, "curve": api.points_arg(curve), "units": 'WORLD',
                               "first_side": 'FRONT', "second_side": 'FRONT'})

    def cancel(self, context):
        if self._mode == 'DRAG':
            self._restore(context)
        self._cleanup(context)
