# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture tools' modal operators (thesis ch. 1 §1.3), thin over the
session API (texture/session.py, "API for tools"):

  depict.texture_place    G/R/S-like: move, rotate, scale the active texture; or two-point
                          placement: click where two texture points go (thesis Fig. 1.3)
  depict.texture_deform   drag = live constraint, release = pushpin; click a pin to select it
  depict.texture_glue     glue brush
  depict.texture_blend    transparency airbrush
  depict.texture_radius   F: the radius widget / brush radius, like Blender's radial control

Each one is one undo step when it finishes (one commit); a click that only
selects a pin is none, and Place hands its result to depict.transform_texture
(registered: F9 edits it); Esc or right click restores the texture as it was
before it started (session.revert()).
The toolbar tools (workspace.py) start them on a left-button press.
"""

import math

import bpy
import numpy as np
from bpy.props import EnumProperty

from ... import native
from ...utils import context as context_checks
from ...utils import draw as overlay
from ...utils import redo
from .. import arrays, picking
from .. import session as ts
from . import draw, motion

_NAVIGATION = {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'WHEELINMOUSE', 'WHEELOUTMOUSE',
               'TRACKPADPAN', 'TRACKPADZOOM', 'NDOF_MOTION'}
_CONFIRM = {'RET', 'NUMPAD_ENTER', 'SPACE'}
_CANCEL = {'ESC', 'RIGHTMOUSE'}
PIN_PICK_PIXELS = 10.0

running = 0              # texture modal operators running (the overlay shows pins while > 0; the
                         # tools' hover circle hides: each draws its own)
ctrl_held = False        # Ctrl over the viewport as the texture tools last saw it (the hover circle
                         # of Glue and Blend shows the inverted brush, as sculpt brushes do)


BLEND_AUTO_FRACTION = 0.08  # the automatic airbrush radius, of the image's on-screen diagonal


def blend_radius(context, session, region, rv3d):
    """The Blend brush's radius in pixels: the tool setting, or with Auto
    Radius on, BLEND_AUTO_FRACTION of the texture's on-screen diagonal."""
    settings = context.scene.depict_texture_tools
    if not settings.blend_auto_radius:
        return settings.blend_radius
    diagonal = session.image_screen_diagonal(region, rv3d)
    return max(2.0, BLEND_AUTO_FRACTION * diagonal) if diagonal > 0.0 else settings.blend_radius


def viewport_problem(context):
    """Why the texture tools cannot run here (no textured mesh, not in a 3D
    viewport, or a viewport without a main region), or None."""
    problem = context_checks.mesh_problem(context, needs_texture=True)
    if problem is None and (context.area is None or context.area.type != 'VIEW_3D'):
        problem = "Use the texture tools in a 3D viewport"
    if problem is None and context_checks.window_region(context.area) is None:
        problem = "This 3D viewport has no main region"
    return problem


def _set_status(context, text):
    """Status-bar hints (Blender 3.4 and 5.0 both take a string or None)."""
    workspace = context.workspace
    if workspace is None:
        return
    try:
        workspace.status_text_set(text)
    except TypeError:  # a future signature: no hints rather than a broken tool
        pass


class TextureModal:
    """The shared life cycle: invoke checks the context and opens the
    session; _end() removes the draw handler and the hints and either
    commits (FINISHED, one undo step) or reverts (CANCELLED)."""

    bl_options = {'REGISTER', 'UNDO'}
    hint = ""

    @classmethod
    def poll(cls, context):
        return context_checks.poll_mesh(cls, context, needs_texture=True)

    def invoke(self, context, event):
        problem = viewport_problem(context)
        if problem:
            self.report({'WARNING'}, f"{self.bl_label}: {problem}")
            return {'CANCELLED'}
        if native.require(self) is None:
            return {'CANCELLED'}
        self._area = context.area
        self._region = context_checks.window_region(context.area)
        self._rv3d = context.area.spaces.active.region_3d
        self._obj = context.active_object
        try:
            self._session = ts.get_session(self._obj)
        except ts.TextureOperationError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._cursor = self._xy(event)
        self._changed = False
        result = self.start(context, event)
        if result is not None:
            return result
        global running
        running += 1
        self._handler = bpy.types.SpaceView3D.draw_handler_add(self._draw_callback, (), 'WINDOW', 'POST_PIXEL')
        context.window_manager.modal_handler_add(self)
        self._hints(context)
        self._region.tag_redraw()
        return {'RUNNING_MODAL'}

    # ---- subclasses

    def start(self, context, event):
        """Set up; return a result set to end at once, None to run."""

    def handle(self, context, event):
        raise NotImplementedError

    def header(self):
        return self.bl_label

    def draw_pixels(self):
        pass

    # ---- shared

    def _xy(self, event):
        return (float(event.mouse_x - self._region.x), float(event.mouse_y - self._region.y))

    def _hints(self, context, text=None):
        self._area.header_text_set(text or self.header())
        _set_status(context, self.hint)

    @property
    def layer(self):
        return self._session.layer

    def pick(self, xy):
        """The surface point under xy inside the texture's patch, or None."""
        try:
            point = self._session.pick(self._region, self._rv3d, xy)
        except picking.PickMissed:
            return None
        return point if self._session.in_patch(point) else None

    def modal(self, context, event):
        global ctrl_held
        ctrl_held = bool(event.ctrl)  # a Ctrl release during the stroke never reaches the tool's keymap
        try:
            if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
                self._cursor = self._xy(event)
            result = self.handle(context, event)
        except (ts.TextureOperationError, RuntimeError, ValueError) as error:
            # The session raises and stays as it was; the Blender data goes back to the last commit.
            self.report({'ERROR'}, f"{self.bl_label}: {error}")
            return self._end(context, commit=False)
        except Exception:
            self._end(context, commit=False)  # never leave the draw handler and hints behind
            raise
        self._region.tag_redraw()
        return result

    def _end(self, context, commit):
        """Leave the tool on every path: draw handler and hints go, the
        texture is committed (FINISHED) or reverted (CANCELLED)."""
        global running
        handler = getattr(self, "_handler", None)
        if handler is not None:
            bpy.types.SpaceView3D.draw_handler_remove(handler, 'WINDOW')
            self._handler = None
            running = max(0, running - 1)
        self._area.header_text_set(None)
        _set_status(context, None)
        self._region.tag_redraw()
        try:
            if commit:
                self._session.commit()
                return {'FINISHED'}
            self._session.revert()
        except ts.TextureOperationError as error:
            self.report({'ERROR'}, str(error))
        return {'CANCELLED'}

    def cancel(self, context):
        self._end(context, commit=False)

    def _draw_callback(self):
        if bpy.context.region != self._region:
            return
        self.draw_pixels()


# ---------------------------------------------------------------- Place


class DEPICT_OT_texture_place(TextureModal, bpy.types.Operator):
    """Move, rotate or scale the active texture on the surface with the mouse, as G, R and S do for objects"""

    bl_idname = "depict.texture_place"
    bl_label = "Place Texture"
    hint = ("Move mouse: transform    G/R/S: move/rotate/scale    X/Y: image axis    0-9 . -: type a value    "
            "LMB/Enter: confirm    Esc/RMB: cancel")
    two_point_hint = "LMB: first point, then second point    Esc/RMB: cancel"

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
            self.mode = 'TWO_POINTS'
            self.hint = self.two_point_hint
            self._first = None
            if pressed:
                self._click(context)
            return None
        s = self._session
        self._done = None                       # the modes before the current one, composed
        self._pressed = event.type == 'LEFTMOUSE' and event.value == 'PRESS'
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

    # ---- two-point placement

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
        except ts.TextureOperationError:
            return  # the mouse is still on the first point
        self._session.preview_similarity(S)
        self._changed = True

    def _confirm_two_points(self, context, point):
        """Applied by depict.place_texture as a registered call (F9 edits its points), as _confirm does."""
        uv1, uv2 = self._texture_points(context)
        first = self._first[0]
        self._session.two_point_similarity(first, uv1, point, uv2)  # raises (reported) for coinciding points
        layers = self._obj.data.depict_texture.layers
        args = {"face": int(first.face), "barycentric": tuple(map(float, first.barycentric)),
                "face_2": int(point.face), "barycentric_2": tuple(map(float, point.barycentric)),
                "texture_point": uv1, "texture_point_2": uv2,
                "layer": next(i for i, layer in enumerate(layers) if layer.uid == self.layer.uid)}
        self._end(context, commit=False)
        redo.hand_over("depict.place_texture", args, redo.caller(context.window, self._area, self._region))
        return {'CANCELLED'}

    def _handle_two_points(self, context, event):
        if event.type in _NAVIGATION:
            return {'PASS_THROUGH'}
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
            self._preview_two_points(context)
            return {'RUNNING_MODAL'}
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in _CANCEL:
            return self._end(context, commit=False)
        if event.type == 'LEFTMOUSE':
            result = self._click(context)
            if result is not None:
                return result
            self._hints(context)
        return {'RUNNING_MODAL'}

    def header(self):
        if self.mode == 'TWO_POINTS':
            uv1, uv2 = self._texture_points(bpy.context)
            which, uv = ("first", uv1) if self._first is None else ("second", uv2)
            return (f"Place Texture (two points): click where texture point ({uv[0]:.2f}, {uv[1]:.2f}) goes, "
                    f"the {which} point")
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
            return self._handle_two_points(context, event)
        if event.type in _NAVIGATION:
            return {'PASS_THROUGH'}
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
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
        if event.type in _CANCEL:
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
        """The placement is applied by depict.transform_texture as a registered call in this viewport
        (the next turn of the event loop): it is then the redo stack's last operator, and F9 and
        Adjust Last Operation edit its translation, rotation and scale as for G, R and S on objects.
        This operator only previewed: it ends CANCELLED, with no undo step of its own."""
        if not self._changed:
            return self._end(context, commit=False)
        args = transform_arguments(self._similarity(), self._pivot_uv, self._session.aspect)
        layers = self._obj.data.depict_texture.layers
        args["layer"] = next(i for i, layer in enumerate(layers) if layer.uid == self.layer.uid)
        self._end(context, commit=False)
        redo.hand_over("depict.transform_texture", args, redo.caller(context.window, self._area, self._region))
        return {'CANCELLED'}

    def draw_pixels(self):
        if self.mode == 'TWO_POINTS':
            if self._first is not None:
                overlay.polyline([self._first[1], self._cursor], draw.BRUSH_COLOR)
                overlay.circles([self._first[1]], 5.0, draw.LIVE_COLOR, 3)
            overlay.circles([self._cursor], 5.0, draw.RADIUS_COLOR, 2)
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


# ---------------------------------------------------------------- Deform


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
        warning = ts.absorbed_warning(absorbed)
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
        if event.type in _NAVIGATION and self._handle_id is None:
            return {'PASS_THROUGH'}
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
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
        if event.type in _CANCEL:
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


# ---------------------------------------------------------------- Glue brush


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
        if event.type in _NAVIGATION and not self._stroke:
            return {'PASS_THROUGH'}
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
            if self._stroke:
                self._stroke.append(self._cursor)
            return {'RUNNING_MODAL'}
        if event.type == 'LEFTMOUSE' and event.value == 'RELEASE' and self._stroke:
            return self._apply(context)
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in _CANCEL:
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
            except ts.TextureOperationError as error:
                self.report({'WARNING'}, f"Glue Texture: {error}")
                return self._end(context, commit=False)
            self.report({'INFO'}, f"{freed} triangles unglued")
            return self._end(context, commit=True)
        absorbed = []
        s.glue_faces(faces, absorbed_pins=absorbed)
        warning = ts.absorbed_warning(absorbed)
        self.report({'WARNING'} if warning else {'INFO'}, warning or f"{faces.size} triangles glued")
        result = self._end(context, commit=True)
        if result == {'FINISHED'}:
            self.layer.active_glue = len(self.layer.glues) - 1
        return result

    def draw_pixels(self):
        radius = bpy.context.scene.depict_texture_tools.glue_radius
        overlay.circles([self._cursor], radius, draw.brush_color(self._erase))
        overlay.polyline(self._stroke, (draw.ERASE_COLOR if self._erase else draw.GLUE_COLOR)[:3] + (0.9,))


# ---------------------------------------------------------------- Blend (airbrush)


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
        if event.type in _NAVIGATION and not self._painting:
            return {'PASS_THROUGH'}
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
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
        if event.type in _CANCEL:
            return self._end(context, commit=False)
        if event.type == 'LEFTMOUSE' and not self._painting:
            self._begin(event)
        return {'RUNNING_MODAL'}

    def draw_pixels(self):
        draw.airbrush(self._cursor, self._radius,
                      self._invert if self._painting else ctrl_held)


class DEPICT_OT_texture_brush_modifier(bpy.types.Operator):
    """Follow Ctrl over the viewport for the Glue and Blend tools' hover circle (the event passes on)"""

    bl_idname = "depict.texture_brush_modifier"
    bl_label = "Texture Brush Modifier"
    bl_options = {'INTERNAL'}

    def invoke(self, context, event):
        global ctrl_held
        held = {'PRESS': True, 'RELEASE': False}.get(event.value, ctrl_held)
        if held != ctrl_held:
            ctrl_held = held
            if context.area is not None:
                context.area.tag_redraw()
        return {'PASS_THROUGH'}


# ---------------------------------------------------------------- Radius (F)


class DEPICT_OT_texture_radius(bpy.types.Operator):
    """Resize the radius widget (Deform) or the brush (Glue, Blend): move the mouse, click to confirm"""

    bl_idname = "depict.texture_radius"
    bl_label = "Texture Tool Radius"
    bl_options = {'REGISTER', 'UNDO'}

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
            return ts.active_layer(context.active_object).radius
        settings = context.scene.depict_texture_tools
        if self.target == 'GLUE':
            return settings.glue_radius
        try:
            live = ts.cached_session(context.active_object)
        except ts.TextureOperationError:
            return settings.blend_radius
        return blend_radius(context, live, self._region, context.area.spaces.active.region_3d)

    def _set(self, context, value):
        if self.target == 'CONSTRAINT':
            ts.active_layer(context.active_object).radius = value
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
        self._layer = ts.active_layer(context.active_object)
        self._use_radius = self._layer.use_radius
        self._control = motion.RadiusControl(cursor, self._get(context))
        self._blend_auto = context.scene.depict_texture_tools.blend_auto_radius
        global running
        running += 1  # the tools' hover circle gives way to this one
        self._handler = bpy.types.SpaceView3D.draw_handler_add(self._draw_callback, (), 'WINDOW', 'POST_PIXEL')
        context.window_manager.modal_handler_add(self)
        self._hints(context)
        return {'RUNNING_MODAL'}

    def _hints(self, context):
        self._area.header_text_set(f"Radius: {self._control.radius:.0f} px")
        _set_status(context, "Move mouse: radius    LMB/Enter/F: confirm    Esc/RMB: cancel")

    def modal(self, context, event):
        try:
            return self._handle(context, event)
        except Exception:
            self.cancel(context)
            raise

    def _handle(self, context, event):
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
            self._control.move((event.mouse_x - self._region.x, event.mouse_y - self._region.y))
            self._set(context, self._control.radius)
            self._hints(context)
            self._region.tag_redraw()
            return {'RUNNING_MODAL'}
        if event.value != 'PRESS':
            return {'RUNNING_MODAL'}
        if event.type in {'LEFTMOUSE', 'F'} | _CONFIRM:
            self._set(context, self._control.radius)
            if self.target == 'CONSTRAINT':
                self._layer.use_radius = True
                self._layer.radius_unit = 'VIEW'
            self._finish(context)
            return {'FINISHED'}
        if event.type in _CANCEL:
            self.cancel(context)
            return {'CANCELLED'}
        return {'RUNNING_MODAL'}

    def cancel(self, context):
        self._set(context, self._control.initial)
        context.scene.depict_texture_tools.blend_auto_radius = self._blend_auto
        self._finish(context)

    def _finish(self, context):
        global running
        if self._handler is not None:
            bpy.types.SpaceView3D.draw_handler_remove(self._handler, 'WINDOW')
            self._handler = None
            running = max(0, running - 1)
        self._area.header_text_set(None)
        _set_status(context, None)
        self._region.tag_redraw()

    def _draw_callback(self):
        if bpy.context.region != self._region:
            return
        draw.radius_widget(self._control.centre, self._control.radius)


classes = (DEPICT_OT_texture_place, DEPICT_OT_texture_deform, DEPICT_OT_texture_glue, DEPICT_OT_texture_blend,
           DEPICT_OT_texture_brush_modifier,
           DEPICT_OT_texture_radius)
