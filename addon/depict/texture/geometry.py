# SPDX-License-Identifier: GPL-3.0-or-later
"""A mesh's triangle arrays for the texture system, cached per mesh while
its topology and positions stay the same (the cache's key), and checked once
for what the texture solver cannot take (bridge.validation)."""

import zlib

import numpy as np

from ..bridge import mesh as bridge_mesh
from ..bridge import validation
from .errors import TextureOperationError


class MeshGeometry:
    """A mesh's triangle arrays (local coordinates) with the native mesh and
    BVH built on first use. ``key`` fingerprints topology and positions."""

    def __init__(self, core, tris, loop_vertex, loop_polygon, key):
        self.core = core
        self.V = tris.V
        self.F = tris.F
        self.triangle_polygons = tris.triangle_polygons
        self.triangle_loops = tris.triangle_loops
        self.loop_vertex = loop_vertex
        self.loop_polygon = loop_polygon
        self.key = key
        self.checked = False  # mesh_geometry's scale and orientation checks ran
        self.inward = None    # their warning for an open mesh that looks inside out
        self._mesh = None
        self._bvh = None

    @property
    def mesh(self):
        """depict_native.TriangleMesh (raises MeshError for a bad mesh)."""
        if self._mesh is None:
            self._mesh = self.core.TriangleMesh(self.V, self.F)
        return self._mesh

    @property
    def bvh(self):
        if self._bvh is None:
            self._bvh = self.core.TriangleBvh(self.V, self.F)
        return self._bvh

    def positions(self, points):
        """Local positions (k, 3) of surface points."""
        if not points:
            return np.zeros((0, 3))
        faces = np.array([p.face for p in points], dtype=np.int64)
        W = np.array([p.barycentric for p in points], dtype=np.float64)
        return np.einsum("kj,kjd->kd", W, self.V[self.F[faces]])


_geometry = {}  # mesh pointer -> MeshGeometry


def geometry(core, mesh):
    """The mesh's arrays, reusing the cached ones while nothing changed.

    Positions, each loop's vertex and each polygon's size decide Blender's
    loop triangles, so they are the key: an unchanged mesh
    is not triangulated again."""
    if mesh.is_editmode:
        raise TextureOperationError(f"Mesh '{mesh.name}' is in Edit Mode; switch to Object Mode first")
    V = bridge_mesh.read_positions_float32(mesh)
    loop_vertex = bridge_mesh.loop_vertices(mesh)
    sizes = bridge_mesh.polygon_sizes(mesh)
    # CRC-32 per array: 4x faster than a cryptographic digest (5 against 18 ms for 13 MB), and an
    # edit that changes an array still changes its checksum but for a chance of 2**-32.
    checksums = tuple(zlib.crc32(np.ascontiguousarray(array).data) for array in (V, loop_vertex, sizes))
    key = (V.shape[0], sizes.size, loop_vertex.size) + checksums
    pointer = mesh.as_pointer()
    cached = _geometry.get(pointer)
    if cached is not None and cached.key == key and cached.core is core:
        return cached
    tris = bridge_mesh.triangulate(mesh)
    if tris.F.shape[0] == 0:
        raise TextureOperationError(f"Mesh '{mesh.name}' has no faces to put a texture on")
    loop_polygon = np.repeat(np.arange(sizes.size, dtype=np.int32), sizes)
    geo = MeshGeometry(core, tris, loop_vertex, loop_polygon, key)
    _geometry[pointer] = geo
    return geo


def mesh_geometry(core, obj):
    """geometry() with bad meshes reported as TextureOperationError (in
    Blender's terms, bridge.validation), scale and orientation checked once
    (``geo.inward``: the warning for an open mesh that looks inside out)."""
    geo = geometry(core, obj.data)
    try:
        if not geo.checked:
            geo.inward = validation.check_geometry(geo.V, geo.F, obj.data)
            geo.checked = True
        geo.mesh
    except core.MeshError as error:
        raise TextureOperationError("No texture here: " + validation.describe(error, obj.data, geo)) from None
    except validation.MeshProblem as problem:
        raise TextureOperationError(f"No texture here: {problem}") from None
    return geo


def forget_all():
    """Forget every cached mesh array (after loading a file)."""
    _geometry.clear()
