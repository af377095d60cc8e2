# SPDX-License-Identifier: GPL-3.0-or-later
"""Direct texture placement, the Python API (thesis ch. 1): what every
depict.* texture operator, the modal tools (per mouse move), touch, the
workflow, other systems and scripts call. It gathers what the private
modules define (live, sessions, stack, geometry, layers, airbrush, errors):
import this module, not those.

API for tools
-------------
    from depict.texture import api as ts, arrays      # (bl_ext.<repo>.depict... as an extension)

    s = ts.get_session(obj)            # LiveSession of the active layer (or get_session(obj, layer))
    p = s.pick(region, rv3d, xy)       # SurfacePoint under region pixel xy (raises picking.PickMissed)

    # Place (G/R/S-like): preview per mouse move, apply once on confirm
    S = arrays.image_motion(translate=(du, dv), rotate=angle, scale=f, pivot=(0.5, 0.5), aspect=s.aspect)
    s.preview_similarity(S)            # writes S(uv) to the UV map only: no solve, nothing stored
    s.apply_similarity(S)              # on confirm (one factorization); or s.place_two_points(p1, uv1, p2, uv2)

    # Deform: click-drag = live constraint, release = pushpin
    ring = s.layer_radius_ring(p, (region, rv3d), centre=xy)   # the layer's radius widget (F), or None;
                                       # s.radius_ring(p, radius_px, (region, rv3d), xy): any radius
    h = s.begin_live_constraint(p, ring_faces=ring)   # grabs the texture under p; h is a handle
    s.move_live_constraint(h, p2); s.write_uvs()      # per mouse move: one solve, never a refactor
    s.move_live_constraints([h1, h2], [p1, p2])       # several at once, one solve
    pin = s.release_to_pin(h)          # or s.cancel_live_constraint(h); pin.uid == h
    s.remove_pin(s.nearest_pin(region, rv3d, xy).uid)  # X on a selected pin: the texture springs back
    s.add_pin(p, texture_point=None)   # a pin without dragging; s.move_pin(uid, p)

    # Glue brush, plastic, airbrush
    s.glue_stroke(points, radius)      # or s.glue_faces(faces); one refactor per call; s.unglue(uid)
                                       # removes one record, s.unglue_faces(faces) erases (brush strokes)
    s.make_plastic()
    s.airbrush_dab(p, radius_px, flow, screen_triangle=s.screen_triangle(region, rv3d, p.face), centre=xy)
                                       # a tool's stroke: b = s.airbrush_stroke(); b.dab(...) per move; b.finish()
                                       # (uploads the mask every FLUSH_EVERY dabs: the upload is the slow part)

    s.commit()                         # store everything in the .blend (then return FINISHED: one undo step)
    s.revert()                         # Esc / right click: back to the last commit, UVs and mask included

    # Layers: ts.add_texture(obj, image, point) -> (layer, warnings); ts.add_texture_at(obj, image, faces,
    # vertex_uv); ts.remove_texture(obj, layer); ts.move_layer(obj, index, +1 / -1); ts.active_layer(obj)

Read-only: s.uv / s.rest_uv (#PV, 2 UV, rows = s.patch_vertices), s.uv_at(p),
s.pins (Pin: uid, point, texture_point, ring), s.pin_locations() (mesh-local
(k, 3)), s.glued_faces(), s.patch_faces, s.live_constraints,
s.live_texture_point(h), s.mask_pixels(), s.geometry (V, F, positions()),
s.project(region, rv3d, local_points).

Hold a LiveSession only during one operator or modal invocation: undo and
file loads replace Blender's data. get_session() is cheap when nothing
changed: it returns the cached session (sessions.py), and rebuilds it from
the stored state (properties.py) when the layer's state_token, the mesh's
topology or its vertex positions differ from what the cache was built from,
which is how undo, redo, save-and-reopen and edits outside Depict are
noticed.

Every method either succeeds or raises (TextureOperationError, or the
native ``depict_native.texture.TextureError`` whose ``kind`` names the
problem) and leaves the session as it was; nothing reaches Blender's data
before commit() (write_uvs() and preview_similarity() only show a state).

Coordinates: UV (Blender's, image on [0, 1]^2) in and out; the native
session works in image units (arrays.py). Surface points are
picking.SurfacePoint (loop triangle + barycentric weights, mesh-local).
"""

# The helper modules of the API, for their functions and errors: arrays (image
# units, similarities), picking (surface points), images (mask pixels),
# material (the layered material), bake (one image of every layer).
from . import arrays, bake, images, material, picking
from .airbrush import FLUSH_EVERY, AirbrushStroke
from .errors import TextureOperationError, require_core
from .geometry import MeshGeometry, mesh_geometry
from .layers import active_layer, layer_by_uid, settings
from .live import Glue, LiveSession, Pin
from .picking import PickMissed, SurfacePoint
from .sessions import cached_session, clear_caches, drop_session, get_session
from .stack import (DEFAULT_HEIGHT_FRACTION, MAX_UV_MAPS, add_texture, add_texture_at, default_height, move_layer,
                    remove_texture)

__all__ = (
    "arrays", "bake", "images", "material", "picking",
    "FLUSH_EVERY", "AirbrushStroke", "TextureOperationError", "require_core", "MeshGeometry", "mesh_geometry",
    "active_layer", "layer_by_uid", "settings", "Glue", "LiveSession", "Pin", "PickMissed", "SurfacePoint",
    "cached_session", "clear_caches", "drop_session", "get_session", "DEFAULT_HEIGHT_FRACTION", "MAX_UV_MAPS",
    "add_texture", "add_texture_at", "default_height", "move_layer", "remove_texture", "absorbed_warning",
    "surface_point_near",
)


def absorbed_warning(pins):
    """What a glue stroke that absorbed these pins reports (None for none)."""
    if not pins:
        return None
    what = "1 pin was" if len(pins) == 1 else f"{len(pins)} pins were"
    return (f"{what} under the glue and became part of it (the texture stays where it was pinned; "
            "Ctrl+Z brings the pin back)")


def surface_point_near(obj, world_location, core=None):
    """The SurfacePoint of obj's mesh nearest to a world-space location
    (for scripts: its .face and .barycentric go into the operators)."""
    return picking.nearest_point(mesh_geometry(require_core(core), obj), obj, world_location)
