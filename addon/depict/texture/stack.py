# SPDX-License-Identifier: GPL-3.0-or-later
"""A mesh's stack of texture layers: add one (the initial placement, thesis
§1.3-1.4, or a placement the caller made), remove one, reorder them. Each
change is all or nothing and rebuilds the layered material."""

import bpy
import numpy as np

from . import arrays, images, layers, material, sessions
from .errors import TextureOperationError, require_core
from .geometry import mesh_geometry
from .live import LiveSession

MAX_UV_MAPS = 8  # Blender's limit per mesh


def _unique_uv_name(mesh, base):
    base = base[:50]
    name, n = base, 1
    while name in mesh.uv_layers:
        name = f"{base}.{n:03d}"
        n += 1
    return name


DEFAULT_HEIGHT_FRACTION = 0.3


def default_height(geo, view_height=None):
    """DEFAULT_HEIGHT_FRACTION of the mesh's bounding-box diagonal, or of the
    height the view shows at the texture's centre (mesh units) if smaller."""
    extent = float(np.linalg.norm(np.ptp(geo.V[np.unique(geo.F)], axis=0)))
    if view_height is not None and 0.0 < view_height < extent:
        extent = view_height
    return DEFAULT_HEIGHT_FRACTION * extent


def _whole_polygons(core, geo, placement, centre, aspect):
    """The placement's patch grown to whole polygons (so each loop has one
    UV), re-parameterized and placed to agree with the placement at the
    centre and at a second point. Returns (patch, uv)."""
    tx = core.texture
    faces = np.asarray(placement.patch.faces, dtype=np.int32)
    closed = arrays.polygon_closure(faces, geo.triangle_polygons)
    if closed.size == faces.size:
        return placement.patch, np.asarray(placement.uv)
    patch = tx.extract_patch(geo.mesh, closed.tolist())
    param = tx.free_boundary_parameterization(patch.V, patch.F, patch.boundary.tolist())
    # A second point: the old patch's vertex nearest to texture point (0.5, 0.75).
    old_uv = np.asarray(placement.uv)
    k = int(np.argmin(np.linalg.norm(old_uv - (0.5, 0.75), axis=1)))
    face2, w2 = arrays.corner_point(geo.F, faces, int(placement.patch.vertices[k]))
    uv = tx.place_two_points(patch, param, centre.face, centre.weights, np.array([0.5, 0.5]), face2, w2,
                             old_uv[k].copy(), aspect)
    return patch, np.asarray(uv)


def add_texture(obj, image, point, height=0.0, up=None, mask_side=images.DEFAULT_MASK_SIDE, core=None):
    """Put ``image`` on obj's mesh centred at surface point ``point``:
    free-boundary (LSCM) initial placement on a disk patch grown until the
    whole image fits (thesis §1.3-1.4), a UV map, a mask, the layered
    material. ``height`` is the image's height in mesh units (0: 0.3 of the
    mesh's size); ``up`` a local direction for the image's +v (default +Z,
    or +Y where +Z is the normal). Returns (layer, warnings)."""
    core = require_core(core)
    mesh = obj.data
    tx = core.texture
    geo = mesh_geometry(core, obj)
    if len(mesh.uv_layers) >= MAX_UV_MAPS:
        raise TextureOperationError(f"Mesh '{mesh.name}' already has {MAX_UV_MAPS} UV maps, Blender's limit; "
                                    "remove one (or a texture) first")
    width, image_height = image.size[:]
    aspect = width / image_height
    height = float(height) if height > 0.0 else default_height(geo)
    corners = geo.V[geo.F[point.face]]
    normal = np.cross(corners[1] - corners[0], corners[2] - corners[0])
    normal /= max(np.linalg.norm(normal), 1e-300)
    if up is None:
        up = np.array([0.0, 0.0, 1.0])
        if abs(normal @ up) > 0.99:
            up = np.array([0.0, 1.0, 0.0])
    warnings = []
    try:
        placement = tx.place_texture(geo.mesh, point.face, point.weights, height=height, aspect=aspect,
                                     up=np.asarray(up, dtype=np.float64))
        patch, uv = _whole_polygons(core, geo, placement, point, aspect)
        inside = tx.texture_inside_patch(patch, np.ascontiguousarray(uv))
    except tx.TextureError as error:
        if error.kind == "not_a_disk":
            raise TextureOperationError(f"The texture does not fit on a disk-like part of '{mesh.name}' around "
                                        f"that point: within its size the surface has a hole or a handle, which "
                                        f"cannot be flattened without folds ({error}); choose a smaller height or "
                                        f"another point") from None
        raise TextureOperationError(f"The texture cannot be placed: {error}") from None
    if placement.shrunk:
        warnings.append("The texture is clipped: past the clipped edge the surface has a hole or a handle, which "
                        "cannot be flattened without folds, so the texture covers only the part around the point "
                        "that can; choose a smaller height to fit it whole")
    elif not inside:
        warnings.append("The texture is larger than the surface around the point: it is clipped at the patch "
                        "boundary")
    if geo.inward:
        warnings.append(geo.inward)

    return _add_layer(core, geo, obj, image, aspect, patch, uv, mask_side), warnings


def _add_layer(core, geo, obj, image, aspect, patch, uv, mask_side):
    """A new top layer of ``image`` on ``patch`` at texture coordinates ``uv``
    (UV per patch vertex), all or nothing."""
    mesh = obj.data
    s = mesh.depict_texture
    uid = s.next_uid
    layer = s.layers.add()  # the last one
    try:
        _fill_layer(core, geo, obj, layer, uid, image, aspect, patch, uv, mask_side)
    except Exception:
        # Nothing of a half-added texture stays behind.
        mask, uv_name = layer.mask, layer.uv_map
        sessions.drop_session(obj, layer)
        s.layers.remove(len(s.layers) - 1)
        if uv_name and uv_name in mesh.uv_layers:
            mesh.uv_layers.remove(mesh.uv_layers[uv_name])
        if mask is not None and mask.users == 0:
            bpy.data.images.remove(mask)
        raise
    s.next_uid = uid + 1
    s.active_index = len(s.layers) - 1
    material.rebuild(mesh)
    return s.layers[s.active_index]


def add_texture_at(obj, image, faces, vertex_uv, uv_map="", mask_side=images.DEFAULT_MASK_SIDE, core=None):
    """Put ``image`` on obj's mesh where the caller already placed it: a
    layer like add_texture's (drag, pins, glue, airbrush, bake) whose patch
    is the loop triangles ``faces`` (grown to whole polygons; a disk) and
    whose rest texture coordinates are ``vertex_uv`` (one UV per mesh
    vertex). ``uv_map``: the layer's UV map name if the mesh has none of
    that name (meshes joined for an export share a UV map by its name).
    Returns the layer; raises TextureOperationError."""
    core = require_core(core)
    mesh = obj.data
    geo = mesh_geometry(core, obj)
    if uv_map and uv_map in mesh.uv_layers:
        raise TextureOperationError(f"Mesh '{mesh.name}' already has a UV map '{uv_map}'")
    if len(mesh.uv_layers) >= MAX_UV_MAPS:
        raise TextureOperationError(f"Mesh '{mesh.name}' already has {MAX_UV_MAPS} UV maps, Blender's limit; "
                                    "remove one (or a texture) first")
    closed = arrays.polygon_closure(np.asarray(faces, dtype=np.int32), geo.triangle_polygons)
    try:
        patch = core.texture.extract_patch(geo.mesh, closed.tolist())
    except core.texture.TextureError as error:
        raise TextureOperationError(f"The texture cannot be placed on '{mesh.name}': {error}") from None
    aspect = image.size[0] / image.size[1]
    uv = np.asarray(vertex_uv, dtype=np.float64)[np.asarray(patch.vertices)]
    layer = _add_layer(core, geo, obj, image, aspect, patch, uv, mask_side)
    if uv_map:
        mesh.uv_layers[layer.uv_map].name = uv_map
        layer.uv_map = uv_map
        material.rebuild(mesh)
    return layer


def _fill_layer(core, geo, obj, layer, uid, image, aspect, patch, uv, mask_side):
    mesh = obj.data
    layer.uid = uid
    layer.name = image.name
    layer.image = image
    layer.aspect = aspect
    layer.uv_map = _unique_uv_name(mesh, f"Depict {image.name}")
    layer.triangle_count, layer.vertex_count = geo.F.shape[0], geo.V.shape[0]
    mask_w, mask_h = images.mask_size(image, mask_side)
    layer.mask = images.new_mask(f"{image.name} mask", mask_w, mask_h)
    layer["patch_faces"] = np.asarray(patch.faces, dtype=np.int32)
    X = arrays.to_image_units(uv, aspect)
    layer["rest_uv"] = X.ravel()
    layer["uv"] = X.ravel()
    layer["frozen"] = np.zeros(X.size)
    layer.metric = 'SURFACE'
    layer.mask_token = layers.new_token()
    images.mark_current(layer.mask, layer.mask_token)
    session = LiveSession.from_layer(core, geo, obj, layer)
    sessions.keep_session(session)
    session.commit()


def remove_texture(obj, layer):
    """Remove a layer, its UV map and mask, and rebuild the material."""
    mesh = obj.data
    s = mesh.depict_texture
    index = next(i for i, candidate in enumerate(s.layers) if candidate.uid == layer.uid)
    sessions.drop_session(obj, layer)
    uv_layer = mesh.uv_layers.get(layer.uv_map)
    if uv_layer is not None:
        mesh.uv_layers.remove(uv_layer)
    mask, image = layer.mask, layer.image
    s.layers.remove(index)
    s.active_index = min(s.active_index, len(s.layers) - 1)
    material.rebuild(mesh)
    for datablock in (mask, image):
        if datablock is not None and datablock.users == 0:
            bpy.data.images.remove(datablock)


def move_layer(obj, index, direction):
    """Move layer ``index`` one place up (+1, drawn over more) or down (-1)."""
    s = layers.settings(obj)
    target = index + direction
    if not (0 <= index < len(s.layers)) or not (0 <= target < len(s.layers)):
        raise TextureOperationError("The texture cannot move further in that direction")
    s.layers.move(index, target)
    if s.active_index == index:
        s.active_index = target
    material.rebuild(obj.data)
