# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender mesh <-> NumPy arrays, with foreach_get/foreach_set only.

No per-vertex Python loops: every transfer is one bulk call. Blender stores
positions, UVs and float attributes as float32; they are read into float64
for the native core and cast back on write, so an unchanged array round-trips
bit for bit.

Version differences handled here (and only here):
  * positions: Blender 3.5+ exposes them as the "position" attribute, older
    versions only as ``MeshVertex.co``;
  * UV maps: float2 corner attributes from Blender 3.5 on, whose bulk copy
    is one memcpy (the UV layer's elements go one by one: 3.6 ms against
    145 ms for 4M loops on Blender 5.3), ``MeshUVLoopLayer.data`` before;
  * loop triangles: their vertices gathered from the loops' vertices and
    their polygons from ``loop_triangle_polygons`` where those are bulk
    copies (Blender 4: 6 instead of 200 ms for 840k triangles);
  * the active colour attribute: ``color_attributes.active_color_name`` from
    Blender 4.0 on, the ``active_color`` pointer before.
"""

import hashlib
from dataclasses import dataclass

import bpy
import numpy as np

from .. import native
from . import triangles as _triangles

_POSITION_ATTRIBUTE = bpy.app.version >= (3, 5, 0)
UV_ARE_ATTRIBUTES = bpy.app.version >= (3, 5, 0)
# Each loop triangle's polygon as one bulk copy where Blender has it (4 and 5); loop_triangles' own goes one by one.
_LOOP_TRIANGLE_POLYGONS = "loop_triangle_polygons" in bpy.types.Mesh.bl_rna.properties
_ACTIVE_COLOR_NAME = bpy.app.version >= (4, 0, 0)

# Attribute data type -> (foreach key, components per element, NumPy dtype).
_ATTRIBUTE_LAYOUT = {
    'FLOAT': ("value", 1, np.float32),
    'INT': ("value", 1, np.int32),
    'BOOLEAN': ("value", 1, bool),
    'FLOAT2': ("vector", 2, np.float32),
    'FLOAT_VECTOR': ("vector", 3, np.float32),
    'FLOAT_COLOR': ("color", 4, np.float32),
    'BYTE_COLOR': ("color", 4, np.float32),
}

_DOMAIN_ELEMENTS = {'POINT': "vertices", 'EDGE': "edges", 'FACE': "polygons", 'CORNER': "loops"}


@dataclass(frozen=True)
class TriangleArrays:
    """A Blender mesh's triangulation, as the native core takes it.

    V                 (n, 3) float64, every vertex of the mesh (loose ones too)
    F                 (m, 3) int32, vertex indices of the triangles
    triangle_polygons (m,) int32, the polygon each triangle comes from
    triangle_loops    (m, 3) int32, the loop (face corner) of each triangle corner
    """

    V: np.ndarray
    F: np.ndarray
    triangle_polygons: np.ndarray
    triangle_loops: np.ndarray


def read_positions_float32(mesh):
    """Vertex positions as Blender stores them, (n, 3) float32."""
    n = len(mesh.vertices)
    buffer = np.empty(n * 3, dtype=np.float32)
    if _POSITION_ATTRIBUTE:
        mesh.attributes["position"].data.foreach_get("vector", buffer)
    else:
        mesh.vertices.foreach_get("co", buffer)
    return buffer.reshape(n, 3)


def read_positions(mesh):
    """Vertex positions, (n, 3) float64."""
    return _triangles.as_vertices(read_positions_float32(mesh))


def write_positions(mesh, V):
    """Set every vertex position from V (n, 3) and update the mesh."""
    n = len(mesh.vertices)
    V = np.asarray(V)
    if V.shape != (n, 3):
        raise ValueError(f"positions must have shape ({n}, 3), got {V.shape}")
    buffer = np.ascontiguousarray(V, dtype=np.float32).ravel()
    if _POSITION_ATTRIBUTE:
        mesh.attributes["position"].data.foreach_set("vector", buffer)
    else:
        mesh.vertices.foreach_set("co", buffer)
    mesh.update()


def uv_loop_data(mesh, name):
    """(collection, key) for the bulk copy of UV map ``name``'s per-loop values
    (float32 pairs) with foreach_get/foreach_set."""
    if UV_ARE_ATTRIBUTES:
        return mesh.attributes[name].data, "vector"
    return mesh.uv_layers[name].data, "uv"


def _has_int_corners(mesh, attribute):
    layer = mesh.attributes.get(attribute)
    return layer is not None and layer.domain == 'CORNER' and layer.data_type == 'INT'


def _corner_ints(mesh, attribute, loop_property):
    """An int32 per loop: Blender 4's corner attribute in one copy (0.7 ms for 1.7M loops),
    else the loops' property, read element by element (80-120 ms)."""
    buffer = np.empty(len(mesh.loops), dtype=np.int32)
    if _has_int_corners(mesh, attribute):
        mesh.attributes[attribute].data.foreach_get("value", buffer)
    else:
        mesh.loops.foreach_get(loop_property, buffer)
    return buffer


def loop_vertices(mesh):
    """The vertex of every loop, (loops,) int32."""
    return _corner_ints(mesh, ".corner_vert", "vertex_index")


def loop_edges(mesh):
    """The edge from every loop to the next one of its polygon, (loops,) int32."""
    return _corner_ints(mesh, ".corner_edge", "edge_index")


def polygon_sizes(mesh):
    """Each polygon's corner count, (polygons,) int32: counted from each loop triangle's polygon
    where that is one bulk copy (Blender 4 and 5: a polygon of k corners has k - 2 triangles; 2 ms
    for 840k triangles), else read polygon by polygon (17-22 ms)."""
    if _LOOP_TRIANGLE_POLYGONS:
        mesh.calc_loop_triangles()
        polygons = np.empty(len(mesh.loop_triangles), dtype=np.int32)
        mesh.loop_triangle_polygons.foreach_get("value", polygons)
        return (np.bincount(polygons, minlength=len(mesh.polygons)) + 2).astype(np.int32)
    sizes = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", sizes)
    return sizes


def polygon_loops(mesh):
    """Each polygon's first loop and loop count, two (polygons,) int32 arrays."""
    starts = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_start", starts)
    return starts, polygon_sizes(mesh)


def triangulate(mesh):
    """Triangulate quads and n-gons through Blender's loop triangles.

    Loose vertices stay in V (unreferenced), loose edges are ignored; see
    triangles.compact() to drop them for a solver. The triangulation is the
    one Blender draws, so results line up with what the user sees, except
    in a polygon where Blender's has a zero-area triangle (corners on one
    line, as Dissolve Faces leaves them): that polygon is clipped again
    without one (native triangulate_polygons), with the same number of
    triangles, so a valid n-gon never fails validation as "degenerate".
    """
    mesh.calc_loop_triangles()
    tris = mesh.loop_triangles
    m = len(tris)
    loops = np.empty(m * 3, dtype=np.int32)
    polygons = np.empty(m, dtype=np.int32)
    tris.foreach_get("loops", loops)
    if _LOOP_TRIANGLE_POLYGONS:
        mesh.loop_triangle_polygons.foreach_get("value", polygons)
    else:
        tris.foreach_get("polygon_index", polygons)
    if _has_int_corners(mesh, ".corner_vert"):
        F = loop_vertices(mesh)[loops]
    else:
        F = np.empty(m * 3, dtype=np.int32)
        tris.foreach_get("vertices", F)
    arrays = TriangleArrays(
        V=read_positions(mesh),
        F=F.reshape(m, 3),
        triangle_polygons=polygons,
        triangle_loops=loops.reshape(m, 3),
    )
    _reclip_degenerate_polygons(mesh, arrays)
    return arrays


def _reclip_degenerate_polygons(mesh, arrays):
    """Replace, in place, the triangles of n-gons that have a zero-area one."""
    core = native.load()
    if core is None or arrays.F.shape[0] == 0:
        return
    starts, totals = polygon_loops(mesh)
    # Only a polygon of 4 or more corners can be clipped otherwise: a triangle
    # of no area stays one, and validation names it.
    of_ngons = np.flatnonzero(totals[arrays.triangle_polygons] > 3)
    bad = of_ngons[core.degenerate_faces(arrays.V, np.ascontiguousarray(arrays.F[of_ngons]))]
    if bad.size == 0:
        return
    chosen = np.unique(arrays.triangle_polygons[bad])
    corner_loops, sizes = _triangles.polygon_corners(starts, totals, chosen)
    loop_vertex = loop_vertices(mesh)
    try:
        T = core.triangulate_polygons(arrays.V, np.ascontiguousarray(loop_vertex[corner_loops], dtype=np.int32),
                                      np.ascontiguousarray(sizes, dtype=np.int32))
    except ValueError:  # a bad vertex: validation reports it on Blender's triangles
        return
    rows = _triangles.polygon_rows(arrays.triangle_polygons, chosen)
    new_loops = corner_loops[T]
    arrays.triangle_loops[rows] = new_loops
    arrays.F[rows] = loop_vertex[new_loops]


def write_uv_map(mesh, name, uv, triangles=None):
    """Write a UV map called ``name``, creating it if needed.

    ``uv`` is per vertex (n, 2), or per triangle corner (m, 3, 2) together
    with the ``triangles`` (TriangleArrays) it belongs to. Other UV maps,
    and which map is active, are left as they are (a mesh's first UV map
    becomes active, as in Blender).
    """
    uv = np.asarray(uv, dtype=np.float64)
    n, loop_count = len(mesh.vertices), len(mesh.loops)
    if uv.shape == (n, 2):
        per_loop = _triangles.vertex_values_to_loops(loop_vertices(mesh), uv)
    elif triangles is not None and uv.shape == triangles.triangle_loops.shape + (2,):
        per_loop = _triangles.corner_values_to_loops(triangles.triangle_loops, uv, loop_count)
    else:
        raise ValueError(
            f"UVs must have shape ({n}, 2) per vertex, or (triangles, 3, 2) per "
            f"triangle corner with their triangles; got {uv.shape}"
        )
    layer = mesh.uv_layers.get(name)
    if layer is None:
        active = mesh.uv_layers.active_index
        layer = mesh.uv_layers.new(name=name, do_init=False)
        if layer is None:
            raise RuntimeError(f"mesh '{mesh.name}' already has the maximum number of UV maps")
        if active >= 0:
            mesh.uv_layers.active_index = active
    data, key = uv_loop_data(mesh, name)  # by name: adding a layer may reallocate the others
    data.foreach_set(key, np.ascontiguousarray(per_loop, dtype=np.float32).ravel())
    mesh.update()


def write_attribute(mesh, name, values, data_type='FLOAT', domain='POINT'):
    """Write a generic attribute, replacing one of another type or domain.

    ``values`` has one row per element of the domain, with the components of
    ``data_type`` (FLOAT: (n,), FLOAT_VECTOR: (n, 3), FLOAT_COLOR: (n, 4), ...).
    """
    key, width, dtype = _ATTRIBUTE_LAYOUT[data_type]
    count = len(getattr(mesh, _DOMAIN_ELEMENTS[domain]))
    values = np.ascontiguousarray(values, dtype=dtype)
    expected = (count,) if width == 1 else (count, width)
    if values.shape != expected:
        raise ValueError(f"attribute '{name}' needs values of shape {expected}, got {values.shape}")
    attribute = mesh.attributes.get(name)
    if attribute is not None and (attribute.data_type, attribute.domain) != (data_type, domain):
        mesh.attributes.remove(attribute)
        attribute = None
    if attribute is None:
        mesh.attributes.new(name, data_type, domain)
    attribute = mesh.attributes[name]  # fresh reference, see write_uv_map
    attribute.data.foreach_set(key, values.ravel())
    mesh.update()
    return attribute


def set_active_color(mesh, name):
    """Make colour attribute ``name`` the one the viewport shows."""
    if _ACTIVE_COLOR_NAME:
        mesh.color_attributes.active_color_name = name
    else:
        mesh.color_attributes.active_color = mesh.color_attributes[name]


TOPOLOGY_KEY = "depict_topology"  # on a mesh set_mesh wrote: a digest of its triangles


def _topology_digest(F):
    return hashlib.sha1(np.ascontiguousarray(F, dtype=np.int32).tobytes()).hexdigest()[:20]


def same_triangles(mesh, F):
    """True if mesh is exactly the triangles F (same vertex count not checked). A mesh set_mesh wrote
    carries a digest of its triangles (undone and redone with it), so the loops are read only when
    the digest differs."""
    F = np.asarray(F)
    if len(mesh.polygons) != len(F) or len(mesh.loops) != F.size:
        return False
    if mesh.get(TOPOLOGY_KEY) == _topology_digest(F):
        return True
    return np.array_equal(loop_vertices(mesh), F.ravel())


def same_surface(mesh, V, F):
    """True if mesh already is the surface (V, F), positions as Blender stores them."""
    if len(mesh.vertices) != len(V) or not same_triangles(mesh, F):
        return False
    co = np.empty(len(V) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return np.array_equal(co, np.asarray(V, dtype=np.float32).ravel())


def set_mesh(mesh, V, F):
    """Give mesh the triangles (V, F); only positions change if the topology is the same."""
    V = np.ascontiguousarray(V, dtype=np.float32)
    F = np.ascontiguousarray(F, dtype=np.int32)
    if len(mesh.vertices) == len(V) and same_triangles(mesh, F):
        co = np.empty(V.size, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        if np.array_equal(co, V.ravel()):
            return  # untouched: no depsgraph update, no undo data for an unchanged part
        mesh.vertices.foreach_set("co", V.ravel())
        mesh.update()
        if TOPOLOGY_KEY not in mesh:
            mesh[TOPOLOGY_KEY] = _topology_digest(F)
        return
    mesh.clear_geometry()
    mesh.vertices.add(len(V))
    mesh.loops.add(F.size)
    mesh.polygons.add(len(F))
    mesh.vertices.foreach_set("co", V.ravel())
    mesh.loops.foreach_set("vertex_index", F.ravel())
    mesh.polygons.foreach_set("loop_start", np.arange(0, F.size, 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(len(F), 3, dtype=np.int32))
    mesh.update(calc_edges=True)
    mesh[TOPOLOGY_KEY] = _topology_digest(F)
    if hasattr(mesh, "shade_smooth"):  # Blender 4.1+
        mesh.shade_smooth()
    else:
        mesh.polygons.foreach_set("use_smooth", np.ones(len(F), dtype=bool))
