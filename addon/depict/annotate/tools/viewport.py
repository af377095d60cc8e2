# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate tool's view of the drawing: the mouse on the drawing plane, whether a view faces it,
world units per pixel, and what the tool's operators share (poll, main region, hints, reports)."""

import bpy
import numpy as np
from bpy_extras import view3d_utils

from ... import native
from .. import model

TOOL_ID = "depict.annotate_tool"
PICK_RADIUS_PX = 10.0
HANDLE_SIZE_PX = 5.0
FACING_COSINE = 0.98  # a view whose direction is within about 11 degrees of the drawing's normal

NO_DRAWING = "No drawing yet: open one with Add > Depict Model > Drawing to Annotate"
LOOK_AT_DRAWING = "Draw strokes in a view that faces the drawing: its camera (Numpad 0) or Front (Numpad 1)"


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


def drawing_problem(context):
    """Why the Annotate tool cannot draw in this scene (it has no drawing and no model), or None."""
    s = model.settings(context.scene)
    return NO_DRAWING if s.image is None and len(s.primitives) == 0 else None


def facing_drawing(region, rv3d):
    """True when the view at the region's centre looks at the drawing (nearly along its normal)."""
    direction = np.asarray(view3d_utils.region_2d_to_vector_3d(region, rv3d, (region.width / 2, region.height / 2)),
                           dtype=np.float64) @ model.FRAME_ROTATION
    return abs(direction[2]) >= FACING_COSINE * np.linalg.norm(direction)


def world_per_pixel(region, rv3d, co):
    a = mouse_to_plane(region, rv3d, co)
    b = mouse_to_plane(region, rv3d, (co[0] + 1.0, co[1]))
    return None if a is None or b is None else float(np.linalg.norm(b - a))


class StatusReports:
    """Stands in for the operator in annotate.api's edits: a rejected stroke is reported as a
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


class MainRegion:
    """The 3D view's main region and the mouse in it, in window coordinates (the operators also start
    from the sidebar's buttons, whose own region is not the one drawn on)."""

    def __init__(self, context):
        area = context.area
        self.region = next((r for r in area.regions if r.type == 'WINDOW'), None) if area is not None else None
        self.rv3d = area.spaces.active.region_3d if self.region is not None else None

    def xy(self, event):
        """World xy on the drawing plane under the mouse, or None."""
        if self.region is None:
            return None
        return mouse_to_plane(self.region, self.rv3d, (event.mouse_x - self.region.x, event.mouse_y - self.region.y))

    def scale(self):
        """World units per pixel at the region's centre, or None."""
        if self.region is None:
            return None
        return world_per_pixel(self.region, self.rv3d, (self.region.width / 2, self.region.height / 2))


class ToolOperator(ViewportOperator):
    """invoke() checks for the native core, finds the main region, then calls
    ``begin(context, event, an, view)`` (``an`` = ``depict_native.annotate``, ``view`` a MainRegion)."""

    def invoke(self, context, event):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        return self.begin(context, event, core.annotate, MainRegion(context))
