# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate workspace tool (thesis §3.4.1): strokes create primitives, handles edit them.

With the tool active (toolbar of the 3D viewport, object mode), a left-button
drag over the drawing plane either
  * grabs a handle (handles.py: scale, tilt, end cap, ellipsoid centre and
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
of a same-tilt / same-scale annotation (section_tools.py).
Esc or right click during a drag puts the primitive back as it was; a
stroke the core rejects (too short, self-intersecting, no ellipse) is
reported and adds nothing. The handles are drawn by one draw handler,
registered with the tool and removed on unregister, that draws only while
the tool is active; a modal drag adds its own for the stroke in progress
and removes it on every exit.
"""


import bpy
import gpu
import numpy as np
from bpy_extras import view3d_utils
from gpu_extras.batch import batch_for_shader
from mathutils import Matrix

from .. import native
from ..icons import tool_icon
from ..utils import redo, workspace_tools
from . import handles, model, one_surface, operators, schema
from .messages import explain

TOOL_ID = "depict.annotate_tool"
PICK_RADIUS_PX = 10.0
HANDLE_SIZE_PX = 5.0
CLOSED_STROKE_RATIO = 0.25  # end gap / stroke length below which a stroke is closed (an ellipse)

_COLORS = {
    "spine": (0.1, 0.8, 1.0, 1.0),
    "SCALE": (1.0, 0.85, 0.1, 1.0),
    "TILT": (1.0, 0.3, 0.9, 1.0),
    "CAP": (0.3, 1.0, 0.4, 1.0),
    "DIRECTOR": (0.6, 0.2, 1.0, 1.0),
    "MOVE": (1.0, 1.0, 1.0, 1.0),
    "MAJOR": (0.3, 0.7, 1.0, 1.0),  # an ellipsoid's 2D axes (Fig. 3.12)
    "MINOR": (0.3, 0.7, 1.0, 1.0),
    "stroke": (1.0, 0.5, 0.1, 1.0),
    "ellipse": (1.0, 0.3, 0.9, 0.8),
    "annotation": (1.0, 1.0, 1.0, 0.9),
    "sheet": (0.6, 0.2, 1.0, 1.0),
    "canvas": (0.0, 0.0, 0.0, 0.45),  # the cross-section canvas's backdrop (section_tools.py)
    "failed": (1.0, 0.15, 0.1, 1.0),  # a refused connection's curve and the nearest point of the overlap
}

_STROKE_HINT = "Draw: open stroke = cylinder, closed = ellipsoid    Release: create    Esc/RMB: cancel"
_DRAG_HINT = "Drag the {} handle    Release: confirm    Esc/RMB: restore"
_CONNECT_HINT = ("Connection: draw the intersection curve over two primitives (or click in their overlap)    "
                 "Release: connect    Esc/RMB: cancel")
_OVERSKETCH_HINT = "Over-sketch: redraw part of a spine (ends near it)    Release: apply    Esc/RMB: cancel"
CLICK_PX = 3.0  # a connection stroke shorter than this is the one-point (drag) variant

_overlay = None


def tool_active(context):
    ws = context.workspace
    if ws is None or context.mode != 'OBJECT':
        return False
    tool = ws.tools.from_space_view3d_mode('OBJECT', create=False)
    return tool is not None and tool.idname == TOOL_ID


def extend_stroke(points, xy):
    """Append the plane point xy to a stroke being drawn, unless it is None or repeats the last point."""
    if points and xy is not None and np.linalg.norm(xy - points[-1]) > 0:
        points.append(xy)


def mouse_to_plane(region, rv3d, co, scene=None):
    """Drawing-plane xy (the model frame's z = 0, model.world_matrix) under region pixel co, or None."""
    scene = scene if scene is not None else bpy.context.scene
    origin = model.to_model(scene, view3d_utils.region_2d_to_origin_3d(region, rv3d, co))[0]
    direction = np.asarray(view3d_utils.region_2d_to_vector_3d(region, rv3d, co), dtype=np.float64) \
        @ model.FRAME_ROTATION
    if abs(direction[2]) < 1e-6:
        return None
    return (origin - direction * (origin[2] / direction[2]))[:2]


_NO_DRAWING = "No drawing yet: open one with Add > Depict Model > Drawing to Annotate"
_LOOK_AT_DRAWING = "Draw strokes in a view that faces the drawing: its camera (Numpad 0) or Front (Numpad 1)"
FACING_COSINE = 0.98  # a view whose direction is within about 11 degrees of the drawing's normal


def drawing_problem(context):
    """Why the Annotate tool cannot draw in this scene (it has no drawing and no model), or None."""
    s = model.settings(context.scene)
    return _NO_DRAWING if s.image is None and len(s.primitives) == 0 else None


def facing_drawing(region, rv3d):
    """True when the view at the region's centre looks at the drawing (nearly along its normal)."""
    direction = np.asarray(view3d_utils.region_2d_to_vector_3d(region, rv3d, (region.width / 2, region.height / 2)),
                           dtype=np.float64) @ model.FRAME_ROTATION
    return abs(direction[2]) >= FACING_COSINE * np.linalg.norm(direction)


def world_per_pixel(region, rv3d, co):
    a = mouse_to_plane(region, rv3d, co)
    b = mouse_to_plane(region, rv3d, (co[0] + 1.0, co[1]))
    return None if a is None or b is None else float(np.linalg.norm(b - a))


# ---- drawing

def _lines(points, closed=False):
    """LINES vertex pairs (3D, z = 0) of a polyline (n, 2)."""
    P = np.asarray(points, dtype=np.float32).reshape(-1, 2)
    if closed:
        P = np.vstack([P, P[:1]])
    P3 = np.hstack([P, np.zeros((len(P), 1), dtype=np.float32)])
    return np.repeat(P3, 2, axis=0)[1:-1].tolist()


def _lines3(points):
    """LINES vertex pairs of a 3D polyline (n, 3)."""
    P = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    return np.repeat(P, 2, axis=0)[1:-1].tolist()


def sheet_curves(scene, segments):
    """The symmetry sheets' intersection curves with the cylinders' surfaces (§3.4.1, purple): the mesh
    vertices that leave each spine sample along +d and -d (surface.h's ring layout), in 3D."""
    s = model.settings(scene)
    samples = {p.id: len(p["spine"]) // 2 for p in s.primitives if p.kind == 'CYLINDER'}
    out = []
    for obj in model.part_objects(scene).values():
        S = samples.get(obj.get(model.PRIMITIVE_KEY))
        mesh = obj.data
        if S is None or len(mesh.vertices) < S * segments:
            continue
        V = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", V)
        rings = V.reshape(-1, 3)[:S * segments].reshape(S, segments, 3)
        M = np.array(obj.matrix_world, dtype=np.float64)
        for k in (0, segments // 2):  # drawn in the model frame, as the rest of the overlay
            out.extend(_lines3(model.to_model(scene, rings[:, k] @ M[:3, :3].T + M[:3, 3])))
    return out


def _squares(centers, half):
    """TRIS of squares of half-size `half` around each centre (n, 2)."""
    C = np.asarray(centers, dtype=np.float32).reshape(-1, 2)
    offs = np.array([[-1, -1], [1, -1], [1, 1], [-1, -1], [1, 1], [-1, 1]], dtype=np.float32) * half
    T = (C[:, None, :] + offs[None, :, :]).reshape(-1, 2)
    return np.hstack([T, np.zeros((len(T), 1), dtype=np.float32)]).tolist()


def _ticks(p, count, half, t=0.5, style="length"):
    """Geometry-textbook marks: `count` short strokes at parameter t of a primitive (its centre for an
    ellipsoid): across the axis for equal lengths, small arcs for equal tilts (equal angles), and
    double-headed bars along the cross-section for equal scales."""
    if p["type"] == schema.CYLINDER:
        c, T = handles._frame2(p["spine"], t)
    else:
        c = np.array(p["center"], dtype=np.float64)
        T = np.array([np.cos(p["angle"]), np.sin(p["angle"])])
    n = np.array([-T[1], T[0]])
    out = []
    for k in range(count):
        m = c + T * (k - (count - 1) / 2) * half
        if style == "tilt":
            r = (2.0 + k) * half
            a = np.linspace(-0.6, 0.6, 9)
            out.extend(_lines(c + r * (np.cos(a)[:, None] * T + np.sin(a)[:, None] * n)))
        elif style == "scale":
            out.extend(_lines([m - n * 3 * half, m + n * 3 * half]))
            out.extend(_lines([m + n * 3 * half - T * 0.5 * half, m + n * 3 * half + T * 0.5 * half]))
            out.extend(_lines([m - n * 3 * half - T * 0.5 * half, m - n * 3 * half + T * 0.5 * half]))
        else:
            out.extend(_lines([m - n * 2 * half, m + n * 2 * half]))
    return out


def overlay_geometry(an, primitives, handle_half, annotations=()):
    """{colour name: (LINES list, TRIS list)}: spines, tilt ellipses, ellipsoid outlines, handles,
    connection curves and the same-length / tilt / scale marks (k marks for the k-th set of a kind)."""
    out = {k: ([], []) for k in _COLORS}
    by_id = {p["id"]: p for p in primitives}
    lengths, counts = 0, {}
    for a in annotations:
        if a["type"] == schema.CONNECTION:
            curve = np.asarray(a["curve"], dtype=np.float64)
            if len(curve) > 1:
                out["annotation"][0].extend(_lines(curve))
            out["annotation"][1].extend(_squares(curve[:1], handle_half * 0.6))
        elif a["type"] == schema.SAME_LENGTH:
            lengths += 1
            for pid in a["primitives"]:
                if pid in by_id:
                    out["annotation"][0].extend(_ticks(by_id[pid], lengths, handle_half))
        elif a["type"] in (schema.SAME_TILT, schema.SAME_SCALE):
            style = "tilt" if a["type"] == schema.SAME_TILT else "scale"
            counts[style] = counts.get(style, 0) + 1
            for ref in a["sections"]:
                if ref["primitive"] in by_id:
                    out["annotation"][0].extend(
                        _ticks(by_id[ref["primitive"]], counts[style], handle_half, ref["t"], style))
    for p in primitives:
        try:
            solution = handles.solved(an, p)  # once per primitive and redraw
            if p["type"] == schema.CYLINDER:
                out["spine"][0].extend(_lines(p["spine"]))
                for h in p["tilt_handles"]:
                    # What the tilt handle shows: the cross-section's projection.
                    out["ellipse"][0].extend(
                        _lines(an.cross_section_projection(solution[1], h["t"], 48), closed=True))
            else:
                e = p
                ellipse = an.Ellipse2(center=np.array(e["center"]), major=e["major"], minor=e["minor"],
                                      angle=e["angle"])
                out["spine"][0].extend(_lines(an.ellipse_points(ellipse, 64), closed=True))
                section = an.ellipsoid_cross_section(solution[1], 48)[:, :2]
                out["ellipse"][0].extend(_lines(section, closed=True))
            for kind, _i, _s, pos in handles.positions(an, p, solution):
                out[kind][1].extend(_squares(pos, handle_half))
        except ValueError:
            continue  # an invalid primitive draws nothing; the panel shows the build status
    return out


def failed_connection(s, handle_half):
    """(LINES, TRIS) of the last refused connection (operators.connection_problem): its curve, a square on
    each of its points and a larger one on the overlap's nearest point."""
    curve = np.asarray(s.get("_failed_curve", []), dtype=np.float64).reshape(-1, 2)
    near = np.asarray(s.get("_failed_near", []), dtype=np.float64).reshape(-1, 2)
    lines = _lines(curve) if len(curve) > 1 else []
    return lines, _squares(curve, handle_half * 0.6) + _squares(near, handle_half * 1.5)


def _draw(geometry, region, scene=None):
    """Draw the overlay geometry, given in the model frame (the drawing plane is its z = 0)."""
    blend, depth = gpu.state.blend_get(), gpu.state.depth_test_get()
    gpu.state.blend_set('ALPHA')
    gpu.state.depth_test_set('NONE')
    gpu.matrix.push()
    frame = model.world_matrix(scene if scene is not None else bpy.context.scene)
    gpu.matrix.multiply_matrix(Matrix(frame.tolist()))
    try:
        line = gpu.shader.from_builtin('POLYLINE_UNIFORM_COLOR')
        fill = gpu.shader.from_builtin('UNIFORM_COLOR')
        for name, (lines, tris) in geometry.items():
            if lines:
                line.bind()
                line.uniform_float("viewportSize", (region.width, region.height))
                line.uniform_float("lineWidth", 2.0)
                line.uniform_float("color", _COLORS[name])
                batch_for_shader(line, 'LINES', {"pos": lines}).draw(line)
            if tris:
                fill.bind()
                fill.uniform_float("color", _COLORS[name])
                batch_for_shader(fill, 'TRIS', {"pos": tris}).draw(fill)
    finally:
        gpu.matrix.pop()
        gpu.state.blend_set(blend)
        gpu.state.depth_test_set(depth)


def _draw_overlay():
    context = bpy.context
    if not tool_active(context) or context.region is None or context.region_data is None:
        return
    core = native.load()
    if core is None:
        return
    region, rv3d = context.region, context.region_data
    scale = world_per_pixel(region, rv3d, (region.width / 2, region.height / 2))
    if scale is None:
        return
    s = model.settings(context.scene)
    primitives = model.placed_primitives(context.scene)
    annotations = [model.annotation_dict(a) for a in s.annotations]
    geometry = overlay_geometry(core.annotate, primitives, HANDLE_SIZE_PX * scale, annotations)
    geometry["sheet"] = (sheet_curves(context.scene, model.builder(core.annotate, context.scene).options.segments), [])
    geometry["failed"] = failed_connection(s, HANDLE_SIZE_PX * scale)
    _draw(geometry, region)


# ---- the modal stroke / drag operator

class _StatusReports:
    """Stands in for the operator in the shared create/add helpers: a rejected stroke is reported as a
    warning (status bar), since an error would open a popup under the cursor that swallows the next
    stroke."""

    def __init__(self, op):
        self.op = op

    def report(self, type, message):
        self.op.report({'WARNING'} if 'ERROR' in type else type, message)


def show_hint(context, text):
    """A modal interaction's hint in the area's header and in the status bar; None clears both."""
    if context.area is not None:
        context.area.header_text_set(text)
        context.area.tag_redraw()
    if context.workspace is not None:
        context.workspace.status_text_set(text)


class ViewportOperator:
    """Base of the Annotate tool's operators: they work in a 3D viewport in Object Mode."""

    @classmethod
    def poll(cls, context):
        return context.area is not None and context.area.type == 'VIEW_3D' and context.mode == 'OBJECT'


class DEPICT_OT_annotate_stroke(ViewportOperator, bpy.types.Operator):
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
        problem = drawing_problem(context)
        if problem:
            self.report({'WARNING'}, problem)
            return {'CANCELLED'}
        xy = mouse_to_plane(self._region, self._rv3d, co)
        scale = world_per_pixel(self._region, self._rv3d, co)
        if xy is None or scale is None:
            self.report({'WARNING'}, _LOOK_AT_DRAWING)
            return {'CANCELLED'}
        self._handler = None
        s = model.settings(context.scene)
        primitives = model.placed_primitives(context.scene)  # handles where the parts are
        self._scale = scale
        hit = None if self.connect or self.oversketch else handles.pick(self._an, primitives, xy,
                                                                        PICK_RADIUS_PX * scale)
        if hit is not None:
            index, kind, hindex, side, grab_t = hit
            self._mode = 'DRAG'
            self._index, self._handle = index, (kind, hindex, side, grab_t)
            self._start = primitives[index]
            self._offset = model.placement(context.scene, self._start["id"])
            self._last_error = ""
            s.active_primitive = index
            self._hint = _DRAG_HINT.format(kind.lower())
        elif not facing_drawing(self._region, self._rv3d):
            self.report({'WARNING'}, _LOOK_AT_DRAWING)
            return {'CANCELLED'}
        else:
            self._mode = 'CONNECT' if self.connect else 'OVERSKETCH' if self.oversketch else 'STROKE'
            self._points = [xy]
            self._hint = {'CONNECT': _CONNECT_HINT, 'OVERSKETCH': _OVERSKETCH_HINT}.get(self._mode, _STROKE_HINT)
            self._handler = bpy.types.SpaceView3D.draw_handler_add(self._draw_stroke, (), 'WINDOW', 'POST_VIEW')
        show_hint(context, self._hint)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _draw_stroke(self):
        if len(self._points) > 1:
            _draw({"stroke": (_lines(self._points), [])}, bpy.context.region)

    def _cleanup(self, context):
        if self._handler is not None:
            bpy.types.SpaceView3D.draw_handler_remove(self._handler, 'WINDOW')
            self._handler = None
        show_hint(context, None)

    def _restore(self, context):
        _i, item = model.find_primitive(context.scene, self._start["id"])
        if item is not None:
            model.set_primitive(item, model.shifted(self._start, -self._offset))
            try:
                model.rebuild(self._an, context.scene)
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
                model.rebuild(self._an, context.scene, surface=False)  # the one surface follows on release
            except ValueError:
                model.set_primitive(item, before)  # keep the last shape that built
                raise
            self._last_error = ""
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
                xy = mouse_to_plane(self._region, self._rv3d, (event.mouse_region_x, event.mouse_region_y))
                if xy is not None:
                    if self._mode in {'STROKE', 'CONNECT', 'OVERSKETCH'}:
                        extend_stroke(self._points, xy)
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
            if not self._moved:
                return {'CANCELLED'}  # a click that only made the primitive active: no undo step of its own
            if self._last_error:
                self.report({'WARNING'}, f"Kept the last valid shape: {self._last_error}")
            if one_surface.surface_object(context.scene) is not None:
                try:
                    note = one_surface.update(self._an, context.scene)
                except ValueError as error:
                    note = f"the one surface was not remade: {error}"
                if note:
                    model.settings(context.scene).status += "; " + note
            return {'FINISHED'}
        P = np.asarray(self._points, dtype=np.float64)
        length = float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))) if len(P) > 1 else 0.0
        if self._mode == 'CONNECT':
            return self._connect(context, P if length > CLICK_PX * self._scale else P[:1])
        if self._mode == 'OVERSKETCH':
            return self._oversketch(context, P)
        closed = len(P) >= 5 and length > 0 and np.linalg.norm(P[-1] - P[0]) < CLOSED_STROKE_RATIO * length
        return self._hand_over(context, P, closed)

    def _hand_over(self, context, P, closed):
        """A new primitive's stroke: fitted here first, so that a stroke the core rejects is a
        status-bar warning (a popup under the cursor would swallow the next stroke), then added
        by depict.add_ellipsoid / add_cylinder as a registered call in this viewport (the next
        turn of the event loop). That operator is the last of the redo stack: F9 and Adjust Last
        Operation set the new primitive's scale (the fitted radius, in world units) and tilt, and
        its undo step is the stroke's."""
        pixels = np.ascontiguousarray(model.drawing_to_pixels(context.scene, P))
        fit = self._an.ellipsoid_from_stroke if closed else self._an.cylinder_from_stroke
        try:
            fit(pixels, model.view(self._an, context.scene))
        except ValueError as error:
            self.report({'WARNING'}, explain(error))
            return {'CANCELLED'}
        args = {"points": [{"name": "", "co": (float(x), float(y))} for x, y in P], "units": 'WORLD'}
        if not closed:  # the radius it gets, so that the redo panel shows it
            try:
                args["scale"] = operators.fitted_radius(self._an, context.scene, P)
            except ValueError:
                pass  # add_cylinder fits it, or says why it cannot
        redo.hand_over("depict.add_ellipsoid" if closed else "depict.add_cylinder", args,
                       redo.caller(context.window, context.area, self._region))
        return {'CANCELLED'}  # the registered call pushes the undo step

    def _oversketch(self, context, stroke):
        """§3.4.1 over-sketch: the stroke replaces the part of the nearest spine between its ends."""
        s = model.settings(context.scene)
        primitives = [model.primitive_dict(p) for p in s.primitives]
        cylinders = [p for p in primitives if p["type"] == schema.CYLINDER]
        if not cylinders or len(stroke) < 2:
            self.report({'WARNING'}, "Over-sketch: draw a stroke along a cylinder's spine")
            return {'CANCELLED'}
        snap = PICK_RADIUS_PX * self._scale

        def distance(p):
            spine = np.ascontiguousarray(p["spine"], dtype=np.float64)
            return min(self._an.closest_point_on_polyline(spine, q)["distance"] for q in (stroke[0], stroke[-1]))

        target = min(cylinders, key=distance)
        spec = schema._native_primitive(self._an, target).cylinder
        try:
            new = self._an.oversketch_spine(spec, np.ascontiguousarray(stroke), snap)
        except ValueError as error:
            self.report({'WARNING'}, explain(error))
            return {'CANCELLED'}
        index, _item = model.find_primitive(context.scene, target["id"])
        return operators.replace_primitive(_StatusReports(self), context, self._an, index,
                                           dict(target, spine=new.spine.tolist()))

    def _connect(self, context, curve):
        primitives = model.placed_primitives(context.scene)
        under = handles.primitives_under(self._an, primitives, curve)
        if len(under) < 2:
            self.report({'WARNING'}, f"A connection curve must lie over two primitives (found {len(under)})")
            return {'CANCELLED'}
        first, second = under[:2]
        d = {"type": schema.CONNECTION, "first": first, "second": second, "curve": curve.tolist(),
             "first_side": "front", "second_side": "front"}
        return operators.add_annotation(_StatusReports(self), context, self._an, d)

    def cancel(self, context):
        if self._mode == 'DRAG':
            self._restore(context)
        self._cleanup(context)


class DEPICT_WT_annotate(bpy.types.WorkSpaceTool):
    bl_space_type = 'VIEW_3D'
    bl_context_mode = 'OBJECT'
    bl_idname = TOOL_ID
    bl_label = "Annotate"
    bl_description = ("Draw primitives over the drawing: an open stroke makes a generalized cylinder, "
                      "a closed one an ellipsoid. Drag handles to edit: scale (yellow), tilt (magenta), "
                      "end caps (green), symmetry director (purple), the spine itself (peeling)")
    bl_icon = tool_icon("depict.annotate")
    bl_widget = None
    bl_keymap = (
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS'}, None),
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS', "shift": True},
         {"properties": [("connect", True)]}),
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS', "ctrl": True},
         {"properties": [("oversketch", True)]}),
        ("depict.annotate_stroke", {"type": 'LEFTMOUSE', "value": 'PRESS', "alt": True},
         {"properties": [("symmetric", True)]}),
        # The cross-section interactions (section_tools.py).
        ("depict.annotate_context_menu", {"type": 'RIGHTMOUSE', "value": 'PRESS'}, None),
        ("depict.draw_cross_section", {"type": 'C', "value": 'PRESS', "alt": True}, None),
        ("depict.pick_sections", {"type": 'T', "value": 'PRESS', "alt": True},
         {"properties": [("kind", 'SAME_TILT')]}),
        ("depict.pick_sections", {"type": 'S', "value": 'PRESS', "alt": True},
         {"properties": [("kind", 'SAME_SCALE')]}),
    )

    def draw_settings(context, layout, tool):
        layout.label(text="Open stroke: cylinder, closed: ellipsoid; drag handles to edit; "
                          "Shift: connection, Ctrl: over-sketch, Alt: symmetric scale; "
                          "RMB: cross-section menu, Alt+C: draw cross-section, Alt+T / Alt+S: same tilt / scale")


classes = (DEPICT_OT_annotate_stroke,)


_keymap_items = []


def register():
    global _overlay
    workspace_tools.register(DEPICT_WT_annotate, separator=True)
    _overlay = bpy.types.SpaceView3D.draw_handler_add(_draw_overlay, (), 'WINDOW', 'POST_VIEW')
    keyconfig = bpy.context.window_manager.keyconfigs.addon
    if keyconfig is not None:  # None in background mode
        # Add-on items come before Blender's own: middle mouse pans the work view (drawing.py) and
        # rotates everywhere else, where depict.work_view_pan's poll passes the event on.
        keymap = keyconfig.keymaps.new(name="3D View", space_type='VIEW_3D')
        _keymap_items.append((keymap, keymap.keymap_items.new("depict.work_view_pan", 'MIDDLEMOUSE', 'PRESS')))


def unregister():
    global _overlay
    for keymap, item in reversed(_keymap_items):
        try:
            keymap.keymap_items.remove(item)
        except (ReferenceError, RuntimeError):
            pass
    _keymap_items.clear()
    if _overlay is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_overlay, 'WINDOW')
        _overlay = None
    workspace_tools.unregister(DEPICT_WT_annotate)
