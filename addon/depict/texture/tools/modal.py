# SPDX-License-Identifier: GPL-3.0-or-later
"""What the texture tools' modal operators share (thesis ch. 1 §1.3):
TextureModal, the life cycle of a tool over the texture API (texture.api,
"API for tools"), the events they treat alike, and the state the toolbar's
hover circle reads (a texture tool is running, Ctrl is held)."""

import bpy

from ... import native
from ...utils import context as context_checks
from ...utils import redo
from .. import api, picking

MOUSE_MOVES = {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}
NAVIGATION = {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'WHEELINMOUSE', 'WHEELOUTMOUSE',
              'TRACKPADPAN', 'TRACKPADZOOM', 'NDOF_MOTION'}
CONFIRM = {'RET', 'NUMPAD_ENTER', 'SPACE'}
CANCEL = {'ESC', 'RIGHTMOUSE'}

running = 0              # texture modal operators running (the overlay shows pins while > 0; the
                         # tools' hover circle hides: each draws its own)
ctrl_held = False        # Ctrl over the viewport as the texture tools last saw it (the hover circle
                         # of Glue and Blend shows the inverted brush, as sculpt brushes do)


def tool_started():
    global running
    running += 1


def tool_ended():
    global running
    running = max(0, running - 1)


def set_ctrl_held(held):
    """Record Ctrl; True if that changed it (the hover circle needs a redraw)."""
    global ctrl_held
    changed = held != ctrl_held
    ctrl_held = held
    return changed


def viewport_problem(context):
    """Why the texture tools cannot run here (no textured mesh, not in a 3D
    viewport, or a viewport without a main region), or None."""
    problem = context_checks.mesh_problem(context, needs_texture=True)
    if problem is None and (context.area is None or context.area.type != 'VIEW_3D'):
        problem = "Use the texture tools in a 3D viewport"
    if problem is None and context_checks.window_region(context.area) is None:
        problem = "This 3D viewport has no main region"
    return problem


def set_status(context, text):
    """Status-bar hints (Blender 3.4 and 5.0 both take a string or None)."""
    workspace = context.workspace
    if workspace is None:
        return
    try:
        workspace.status_text_set(text)
    except TypeError:  # a future signature: no hints rather than a broken tool
        pass


class ViewportModal:
    """A modal operator over one 3D viewport region (``_area``, ``_region``):
    show_overlay() adds its draw handler (draw_pixels) and its header and
    status-bar hints, hide_overlay() removes them; every way out calls it."""

    hint = ""

    def header(self):
        return self.bl_label

    def draw_pixels(self):
        pass

    def _hints(self, context, text=None):
        self._area.header_text_set(text or self.header())
        set_status(context, self.hint)

    def show_overlay(self, context):
        tool_started()
        self._handler = bpy.types.SpaceView3D.draw_handler_add(self._draw_callback, (), 'WINDOW', 'POST_PIXEL')
        context.window_manager.modal_handler_add(self)
        self._hints(context)
        self._region.tag_redraw()

    def hide_overlay(self, context):
        handler = getattr(self, "_handler", None)
        if handler is not None:
            bpy.types.SpaceView3D.draw_handler_remove(handler, 'WINDOW')
            self._handler = None
            tool_ended()
        self._area.header_text_set(None)
        set_status(context, None)
        self._region.tag_redraw()

    def _draw_callback(self):
        if bpy.context.region != self._region:
            return
        self.draw_pixels()


class TextureModal(ViewportModal):
    """The shared life cycle of the texture tools: invoke checks the context
    and opens the session; _end() removes the draw handler and the hints and
    either commits (FINISHED, one undo step) or reverts (CANCELLED)."""

    bl_options = {'REGISTER', 'UNDO'}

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
            self._session = api.get_session(self._obj)
        except api.TextureOperationError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self._cursor = self._xy(event)
        self._changed = False
        result = self.start(context, event)
        if result is not None:
            return result
        self.show_overlay(context)
        return {'RUNNING_MODAL'}

    # ---- subclasses

    def start(self, context, event):
        """Set up; return a result set to end at once, None to run."""

    def handle(self, context, event):
        raise NotImplementedError

    # ---- shared

    def _xy(self, event):
        return (float(event.mouse_x - self._region.x), float(event.mouse_y - self._region.y))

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
        set_ctrl_held(bool(event.ctrl))  # a Ctrl release during the stroke never reaches the tool's keymap
        try:
            if event.type in MOUSE_MOVES:
                self._cursor = self._xy(event)
            result = self.handle(context, event)
        except (api.TextureOperationError, RuntimeError, ValueError) as error:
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
        self.hide_overlay(context)
        try:
            if commit:
                self._session.commit()
                return {'FINISHED'}
            self._session.revert()
        except api.TextureOperationError as error:
            self.report({'ERROR'}, str(error))
        return {'CANCELLED'}

    def cancel(self, context):
        self._end(context, commit=False)

    def hand_over(self, context, idname, args):
        """End without an undo step of its own (CANCELLED) and run operator
        ``idname`` with ``args`` on this layer as a registered call in this
        viewport (the next turn of the event loop): it is then the redo
        stack's last operator, so F9 edits it."""
        layers = self._obj.data.depict_texture.layers
        args["layer"] = next(i for i, layer in enumerate(layers) if layer.uid == self.layer.uid)
        self._end(context, commit=False)
        redo.hand_over(idname, args, redo.caller(context.window, self._area, self._region))
        return {'CANCELLED'}
