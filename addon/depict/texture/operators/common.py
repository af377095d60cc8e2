# SPDX-License-Identifier: GPL-3.0-or-later
"""What the texture operators share: surface-point properties (region
pixels OR loop triangle + barycentric), the 3D view they pick in, the
layer they act on, and one error path (report, drop the uncommitted
session, CANCELLED) so a failed operator leaves everything as it was."""

import bpy
import numpy as np
from bpy.props import FloatVectorProperty, IntProperty

from ... import native
from ...utils.context import poll_mesh
from .. import api, images, picking
from ..picking import SurfacePoint

UNSET_LOCATION = (-1.0, -1.0)


class DepictStrokePoint(bpy.types.PropertyGroup):
    """One point of a stroke: loop triangle + barycentric, or region pixels
    (when face is -1). Scripts pass every key, as for Blender's own strokes:
    {"name": "", "face": 3, "barycentric": (0.2, 0.3, 0.5), "location": (-1, -1)}."""

    face: IntProperty(name="Triangle", default=-1)
    barycentric: FloatVectorProperty(name="Barycentric", size=3, default=(1 / 3, 1 / 3, 1 / 3))
    location: FloatVectorProperty(name="Location", size=2, default=UNSET_LOCATION,
                                  description="Region pixels (used when face is -1)")


def _face(what):
    return IntProperty(name="Triangle", default=-1, min=-1,
                       description=f"{what}: row of the mesh's loop triangles (-1: use the location)")


def _barycentric(what):
    return FloatVectorProperty(name="Barycentric", size=3, default=(1 / 3, 1 / 3, 1 / 3),
                               description=f"{what}: weights of the triangle's corners")


def _location(what):
    return FloatVectorProperty(name="Location", size=2, default=UNSET_LOCATION,
                               description=f"{what} in region pixels of the 3D viewport (used when the "
                                           "triangle is -1)")


class PointProperties:
    """A surface point: face + barycentric, or location (region pixels)."""

    face: _face("Surface point")
    barycentric: _barycentric("Surface point")
    location: _location("Surface point")


class SecondPointProperties:
    face_2: _face("Second surface point")
    barycentric_2: _barycentric("Second surface point")
    location_2: _location("Second surface point")


class TargetPointProperties:
    face_to: _face("Destination")
    barycentric_to: _barycentric("Destination")
    location_to: _location("Destination")


class OperatorProblem(RuntimeError):
    """Bad operator input; the message is reported."""


def find_view_area(context):
    """(area, region, region_3d) of the 3D viewport to pick in, or (None,
    None, None): the operator's own region, else the largest 3D viewport of
    the screen, else of any window (a file browser opened in its own window
    runs the operator there)."""
    area, region = context.area, context.region
    if area is not None and area.type == 'VIEW_3D' and region is not None and region.type == 'WINDOW':
        return area, region, area.spaces.active.region_3d
    screens = [context.screen] if context.screen is not None else []
    if context.window_manager is not None:
        screens += [window.screen for window in context.window_manager.windows if window.screen is not None]
    for screen in screens:
        best = None
        for area in screen.areas:
            if area.type != 'VIEW_3D':
                continue
            for region in area.regions:
                if region.type == 'WINDOW' and (best is None or region.width * region.height
                                                > best[1].width * best[1].height):
                    best = (area, region, area.spaces.active.region_3d)
        if best is not None:
            return best
    return None, None, None


def find_view(context):
    """(region, region_3d) of find_view_area(), or (None, None)."""
    _area, region, rv3d = find_view_area(context)
    return region, rv3d


def surface_point(context, geo, obj, face, barycentric, location, what="point", required=True):
    """The surface point given by the properties, picked if need be."""
    if face >= 0:
        if face >= geo.F.shape[0]:
            raise OperatorProblem(f"The {what}'s triangle {face} does not exist: mesh '{obj.data.name}' has "
                                  f"{geo.F.shape[0]} loop triangles")
        w = np.asarray(barycentric, dtype=np.float64)
        if not np.all(np.isfinite(w)) or w.min() < -1e-6 or abs(w.sum() - 1.0) > 1e-5:
            raise OperatorProblem(f"The {what}'s barycentric weights {tuple(round(x, 6) for x in w)} must be "
                                  "non-negative and sum to 1")
        w = np.clip(w, 0.0, None)
        return SurfacePoint.of(face, w / w.sum())
    if location[0] >= 0.0 and location[1] >= 0.0:
        region, rv3d = find_view(context)
        if region is None:
            raise OperatorProblem(f"The {what} is given in region pixels, but there is no 3D viewport to pick in; "
                                  "give a triangle and barycentric weights instead")
        return picking.pick_region(geo, obj, region, rv3d, location)
    if required:
        raise OperatorProblem(f"Give the {what}: a triangle with barycentric weights, or a location in region pixels")
    return None


def stroke_points(context, geo, obj, stroke):
    points = [surface_point(context, geo, obj, p.face, p.barycentric, p.location, "stroke point") for p in stroke]
    if not points:
        raise OperatorProblem("The stroke has no points")
    return points


def _problems(core):
    """The errors a texture operator reports as they are."""
    return (OperatorProblem, api.TextureOperationError, picking.PickMissed, images.ImageProblem,
            core.texture.TextureError, core.MeshError)


def _message(core, error):
    """The report of one of _problems(): a point off the texture's patch in the user's words."""
    if isinstance(error, core.texture.TextureError) and error.kind == "pick_outside_patch":
        return (f"That point is off the texture's patch, the part of the surface it covers (the picture and up "
                f"to {core.texture.PATCH_REACH:g} picture sizes around it): pick a point on or near the picture")
    return str(error)


class TextureOperator:
    """Mix-in: poll for an object-mode mesh, with a texture layer if
    ``needs_layer``; run() wraps the body in the common error path."""

    needs_layer = True

    layer: IntProperty(name="Texture", default=-1, min=-1,
                       description="Index of the texture layer (-1: the active one)")

    @classmethod
    def poll(cls, context):
        return poll_mesh(cls, context, needs_texture=cls.needs_layer)

    def target_layer(self, obj):
        s = obj.data.depict_texture
        index = self.layer if self.layer >= 0 else s.active_index
        if not 0 <= index < len(s.layers):
            raise OperatorProblem(f"'{obj.name}' has no texture layer {index} (it has {len(s.layers)})")
        return s.layers[index]

    def run(self, context, body):
        """body(core, obj) -> report message (or None); everything it raises
        becomes an ERROR report and CANCELLED, with the cached session dropped."""
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        obj = context.active_object
        try:
            message = body(core, obj)
        except _problems(core) as error:
            return self._fail(obj, _message(core, error))
        except RuntimeError as error:  # a singular factorization from the native solver
            return self._fail(obj, f"The texture solver failed: {error}")
        return self._finish(message)

    def run_steps(self, context, body):
        """run() for long work (utils/long_work.py): body(core, obj) is a generator that returns
        the report message."""
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        obj = context.active_object
        try:
            message = yield from body(core, obj)
        except _problems(core) as error:
            return self._fail(obj, _message(core, error))
        except RuntimeError as error:
            return self._fail(obj, f"The texture solver failed: {error}")
        return self._finish(message)

    def _finish(self, message):
        if message:
            self.report({'INFO'}, message)
        return {'FINISHED'}

    def _warn_absorbed(self, pins):
        """Report the pins a glue (a stroke or a radius ring) absorbed, if any."""
        warning = api.absorbed_warning(pins)
        if warning:
            self.report({'WARNING'}, warning)

    def _fail(self, obj, message):
        for layer in obj.data.depict_texture.layers:
            api.drop_session(obj, layer)
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

