# SPDX-License-Identifier: GPL-3.0-or-later
"""What the viewport shows of the active texture while a texture tool is
active or running: its pushpins (the selected one orange), the tint of its
glued triangles (the selected glue record darker) and of its folds
(flipped texture triangles)."""

import bpy
import numpy as np

from .. import api
from . import draw, modal
from .workspace import DepictTextureDeformTool, DepictTextureGlueTool, DepictTexturePlaceTool

OVERLAY_TOOLS = {DepictTextureDeformTool.bl_idname, DepictTextureGlueTool.bl_idname, DepictTexturePlaceTool.bl_idname}


def active_tool(context):
    """The idname of the 3D viewport's active Object Mode tool, or None."""
    workspace = context.workspace
    if workspace is None or context.mode != 'OBJECT':
        return None
    tool = workspace.tools.from_space_view3d_mode('OBJECT', create=False)
    return tool.idname if tool is not None else None


def _overlay_session(context):
    if modal.running == 0 and active_tool(context) not in OVERLAY_TOOLS:
        return None
    obj = context.active_object
    if obj is None or obj.type != 'MESH' or obj.mode != 'OBJECT' or not len(obj.data.depict_texture.layers):
        return None
    try:
        return api.cached_session(obj)
    except Exception:  # a draw callback must not fail; the tools report the problem
        return None


def _draw_pins():
    context = bpy.context
    s = _overlay_session(context)
    if s is None or not s.pins:
        return
    screen = s.project(context.region, context.region_data, s.pin_locations())
    layer = s.layer
    active = -1
    if 0 <= layer.active_pin < len(layer.pins):
        uid = layer.pins[layer.active_pin].uid
        active = next((k for k, p in enumerate(s.pins) if p.uid == uid), -1)
    draw.pins(screen, active)


def _world_triangles(s, faces):
    """World corners (k, 3, 3) of loop triangles, lifted a little along their
    normals so a tint does not fight the surface for depth."""
    geo = s.geometry
    M = np.array(s.obj.matrix_world, dtype=np.float64)
    tri = geo.V[geo.F[faces]]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    lift = 1e-3 * float(np.linalg.norm(np.ptp(geo.V, axis=0)))
    lifted = (tri + lift * n[:, None, :]).reshape(-1, 3)
    return (lifted @ M[:3, :3].T + M[:3, 3]).reshape(-1, 3, 3)


def _draw_surface():
    """POST_VIEW: the glued triangles' tint, then the folds (flipped texture triangles) over it."""
    s = _overlay_session(bpy.context)
    if s is None:
        return
    if s.glues:
        _draw_glue(s)
    flipped = s.flipped_faces()
    if flipped.size:
        draw.tinted_triangles(_world_triangles(s, flipped), draw.FOLD_COLOR)


def _draw_glue(s):
    glued = s.glued_faces()
    world = _world_triangles(s, glued)
    draw.tinted_triangles(world)
    # The glue record selected in the panel's list (what X and depict.remove_glue remove) is darker.
    layer = s.layer
    if 0 <= layer.active_glue < len(layer.glues):
        uid = layer.glues[layer.active_glue].uid
        record = next((g for g in s.glues if g.uid == uid), None)
        if record is not None:
            draw.tinted_triangles(world[np.searchsorted(glued, record.faces)], draw.ACTIVE_GLUE_COLOR)


_handlers = []


def register():
    _handlers.append(bpy.types.SpaceView3D.draw_handler_add(_draw_surface, (), 'WINDOW', 'POST_VIEW'))
    _handlers.append(bpy.types.SpaceView3D.draw_handler_add(_draw_pins, (), 'WINDOW', 'POST_PIXEL'))


def unregister():
    for handler in reversed(_handlers):
        bpy.types.SpaceView3D.draw_handler_remove(handler, 'WINDOW')
    _handlers.clear()
