# SPDX-License-Identifier: GPL-3.0-or-later
"""The topology write-back of a refined stroke (§2.6.1, Fig. 2.15).

Refinement (native refine_under_stroke, inside ShadingEditor.apply_stroke)
splits triangles under the stroke and appends vertices; its output keeps the
input's triangle rows and gives, for every output triangle, the input
triangle it lies in (face_parent) and barycentric coordinates of its corners
there (corner_barycentric), and for every new vertex a convex combination of
old vertices (prolongation). This module turns that into a Blender mesh:

* polygons none of whose triangles changed stay as they are (quads stay
  quads, with every corner value); the others ("touched") are replaced by
  their output triangles;
* new vertices are appended after the old ones, new faces after the
  surviving old faces, so every old vertex keeps its index and its bits;
* point attributes (float ones interpolated by the prolongation; integer and
  boolean ones from the heaviest parent), vertex-group weights and the
  sculpt mask of new vertices, and face-corner attributes (UV maps, corner
  colours) of new faces are interpolated; new faces copy their parent
  polygon's face data (material, smooth flag, face attributes).

On a triangle mesh without vertex groups, write_refined_in_place writes the
result into the mesh itself: the touched triangles' slots and appended
elements, the changed loops, edges and polygons one by one, attribute layers
in bulk. Otherwise write_refined assembles the new topology with bmesh into a
scratch mesh (new faces copy their parent's face data through bmesh's
``example`` face), checks it, gives it its attributes with bulk foreach_set
calls, and only then copies it into the user's mesh (one bmesh to_mesh).
Either way a failure leaves the mesh untouched. The only Python loops run
over the elements a stroke changes or creates (bmesh has no bulk element
creation, and Blender 3.4's bulk access to loops, edges and polygons reads
every element) and over vertices for vertex-group weights (Blender exposes
no bulk access to them).
"""

from dataclasses import dataclass

import bmesh
import bpy
import numpy as np

from ..bridge import mesh as bridge_mesh
from ..bridge import triangles
from . import mesh_data
from .failure import ShadingFailure
from .mesh_data import dtype_of, get_each, read, set_each, write

# Blender 4.0+: a polygon's loop count follows from the next polygon's loop_start.
_LOOP_TOTAL_WRITABLE = bpy.app.version < (4, 0, 0)


def touched_polygons(tris, F_compact, result, polygon_count):
    """Polygons whose triangles refinement changed, and the output rows replacing them.

    Returns (touched (#polygons,) bool, rows (t,) int of result["F"]).
    """
    m = tris.F.shape[0]
    Fp = result["F"]
    parent = np.asarray(result["face_parent"], dtype=np.int64)
    changed = np.zeros(m, dtype=bool)
    changed |= np.any(Fp[:m] != F_compact, axis=1)
    changed[parent[m:]] = True
    moved = parent[:m] != np.arange(m)
    changed |= moved
    changed[parent[:m][moved]] = True
    tri_poly = tris.triangle_polygons
    touched = np.zeros(polygon_count, dtype=bool)
    touched[tri_poly[changed]] = True
    selected = touched[tri_poly[parent]]
    selected[:m] |= touched[tri_poly[:m]]
    return touched, np.flatnonzero(selected)


def _prolongation_of_new(result, used, n_old_compact):
    """COO (new vertex row, Blender parent vertex, weight) of the new vertices."""
    rows, cols, vals, _shape = result["prolongation"]
    rows = np.asarray(rows, dtype=np.int64)
    keep = rows >= n_old_compact
    return rows[keep] - n_old_compact, used[np.asarray(cols, dtype=np.int64)[keep]], np.asarray(vals)[keep]


def _heaviest_parent(r, c, w, k):
    order = np.lexsort((-w, r))  # by row, heaviest first
    first = np.ones(order.size, dtype=bool)
    first[1:] = r[order][1:] != r[order][:-1]
    parent = np.zeros(k, dtype=np.int64)
    parent[r[order][first]] = c[order][first]
    return parent


def _new_point_values(old, linear, r, c, w, k):
    """A point layer's values with its k new rows: the prolongation's weights of the parents'
    values, or the heaviest parent's value for a layer that cannot be interpolated."""
    width = old.shape[1]
    if linear:
        new = np.zeros((k, width))
        np.add.at(new, r, w[:, None] * old[c])
    else:
        new = old[_heaviest_parent(r, c, w, k)] if k else np.zeros((0, width))
    return np.concatenate([old, new])


def _new_corner_values(values, corner_loops, old, parent_loops, bary, linear):
    """values (a corner layer) with the new corners (corner_loops, (t, 3)) set from their parent
    triangle's corners of ``old``: barycentric weights, or the nearest corner's value."""
    if linear:
        values[corner_loops] = np.einsum("tjq,tqk->tjk", bary, old[parent_loops])
    else:
        values[corner_loops] = old[parent_loops[np.arange(len(bary))[:, None], np.argmax(bary, axis=2)]]
    return values


@dataclass
class RefinedFaces:
    """Refinement's output triangles that replace the touched polygons, in Blender's indices.

    rows: (t,) rows of result["F"]; new_tris: (t, 3) their Blender vertices (new vertices
    numbered from n); parent_poly / parent_loops / bary: each one's parent polygon, its parent
    triangle's loops (t, 3) and its corners' barycentric weights there (t, 3, 3); r, c, w: the
    prolongation of the k new vertices onto Blender vertices (COO)."""

    touched: np.ndarray
    doomed: np.ndarray
    rows: np.ndarray
    index_map: np.ndarray
    new_tris: np.ndarray
    parent_tri: np.ndarray
    parent_poly: np.ndarray
    parent_loops: np.ndarray
    bary: np.ndarray
    r: np.ndarray
    c: np.ndarray
    w: np.ndarray

    @classmethod
    def of(cls, tris, F_compact, used, result, n, k, polygon_count):
        touched, rows = touched_polygons(tris, F_compact, result, polygon_count)
        index_map = np.concatenate([used, n + np.arange(k)])
        parent_tri = np.asarray(result["face_parent"], dtype=np.int64)[rows]
        r, c, w = _prolongation_of_new(result, used, used.size)
        return cls(touched=touched, doomed=np.flatnonzero(touched), rows=rows, index_map=index_map,
                   new_tris=index_map[result["F"][rows]].astype(np.int64), parent_tri=parent_tri,
                   parent_poly=tris.triangle_polygons[parent_tri], parent_loops=tris.triangle_loops[parent_tri],
                   bary=np.asarray(result["corner_barycentric"]).reshape(-1, 3, 3)[rows], r=r, c=c, w=w)


# ---------------------------------------------------------------- with bmesh, through a scratch mesh


def write_refined(mesh, tris, used, result, positions, new_positions):
    """Write a refined stroke result into ``mesh``; returns the number of new faces.

    positions: (n, 3) float32 final positions of the old vertices;
    new_positions: (k, 3) float32 positions of the new vertices (local).
    Raises ShadingFailure (mesh untouched) if the result cannot be written.
    """
    n, k = len(mesh.vertices), new_positions.shape[0]
    _, F_compact = triangles.compact(tris.F, n)
    faces = RefinedFaces.of(tris, F_compact, used, result, n, k, len(mesh.polygons))
    # Point and corner layers of the original, before anything changes.
    point_layers, corner_layers = mesh_data.point_layers(mesh), mesh_data.corner_layers(mesh)
    point_values = {name: read(get(mesh), key, width, n) for name, get, key, width, _ in point_layers}
    corner_values = {name: read(get(mesh), key, width, len(mesh.loops))
                     for name, get, key, width, _ in corner_layers}
    scratch = bpy.data.meshes.new(".depict_shading_scratch")
    try:
        mesh_loops = _mesh_loops(mesh)
        _build_scratch(mesh, scratch, faces, new_positions)
        corner_loop = _scratch_corner_loops(scratch, faces, mesh_loops, n + k)
        bridge_mesh.write_positions(scratch, np.concatenate([positions, new_positions]))
        for name, get, key, width, linear in point_layers:
            values = _new_point_values(point_values[name], linear, faces.r, faces.c, faces.w, k)
            write(get(scratch), key, values, dtype_of(mesh, name))
        for name, get, key, width, linear in corner_layers:
            values = _new_corner_values(read(get(scratch), key, width, len(scratch.loops)), corner_loop,
                                        corner_values[name], faces.parent_loops, faces.bary, linear)
            write(get(scratch), key, values, dtype_of(mesh, name))
        mesh_data.copy_mesh_into(scratch, mesh)  # one copy of the finished scratch mesh
    finally:
        bpy.data.meshes.remove(scratch)
    return faces.rows.size


def _mesh_loops(mesh):
    """(loop count of each polygon, vertex of each loop): to check the scratch mesh's order against."""
    loop_totals = np.empty(len(mesh.polygons), dtype=np.int64)
    mesh.polygons.foreach_get("loop_total", loop_totals)
    return loop_totals, bridge_mesh.loop_vertices(mesh)


def _build_scratch(mesh, scratch, faces, new_positions):
    """The refined topology with bmesh into ``scratch``: new vertices (with vertex-group weights
    from the prolongation), new faces (their parent's face data), touched faces and the edges
    refinement flipped away removed."""
    bm = bmesh.new()
    try:
        bm.from_mesh(mesh)
        bm.verts.ensure_lookup_table()
        bm.faces.ensure_lookup_table()
        examples = [bm.faces[int(p)] for p in faces.parent_poly]
        doomed_faces = [bm.faces[int(p)] for p in faces.doomed]
        deform = bm.verts.layers.deform.active
        parents_weights = None
        if deform is not None and len(new_positions):
            parents_weights = {int(j): dict(bm.verts[int(j)][deform].items()) for j in np.unique(faces.c)}
        created = [bm.verts.new(co) for co in new_positions.tolist()]
        if parents_weights is not None:
            for vertex_row, parent, weight in zip(faces.r.tolist(), faces.c.tolist(), faces.w.tolist()):
                target = created[vertex_row][deform]
                for group, value in parents_weights[parent].items():
                    target[group] = target.get(group, 0.0) + weight * value
        bm.verts.ensure_lookup_table()
        verts = bm.verts
        try:
            for (a, b, cc), example in zip(faces.new_tris.tolist(), examples):
                bm.faces.new((verts[a], verts[b], verts[cc]), example)
        except ValueError as error:
            raise ShadingFailure(f"Refinement produced a face Blender cannot add ({error})", "topology")
        doomed_edges = {edge for face in doomed_faces for edge in face.edges}
        bmesh.ops.delete(bm, geom=doomed_faces, context='FACES_ONLY')
        # Edges refinement flipped away: no face has them now, and they must not stay loose.
        bmesh.ops.delete(bm, geom=[edge for edge in doomed_edges if not edge.link_faces], context='EDGES')
        bm.to_mesh(scratch)
    finally:
        bm.free()


def _scratch_corner_loops(scratch, faces, mesh_loops, vertex_count):
    """(t, 3) loops of the scratch mesh at each new triangle's corners, in new_tris order, after
    checking the element order bmesh produced: old polygons first, in order."""
    loop_totals, loop_vertex = mesh_loops
    keep_loops = ~faces.touched[np.repeat(np.arange(loop_totals.size), loop_totals)]
    kept = int(keep_loops.sum())
    t = faces.new_tris.shape[0]
    scratch_loops = bridge_mesh.loop_vertices(scratch)
    if (len(scratch.vertices) != vertex_count or scratch_loops.size != kept + 3 * t
            or not np.array_equal(scratch_loops[:kept], loop_vertex[keep_loops])):
        raise ShadingFailure("Refinement could not be written back (unexpected element order)", "topology")
    new_loops = scratch_loops[kept:].reshape(t, 3)
    start = np.argmax(new_loops == faces.new_tris[:, :1], axis=1)
    corner_loop = kept + 3 * np.arange(t)[:, None] + (start[:, None] + np.arange(3)) % 3
    if not np.array_equal(scratch_loops[corner_loop], faces.new_tris):
        raise ShadingFailure("Refinement could not be written back (face corners)", "topology")
    return corner_loop



# ---------------------------------------------------------------- in place, without bmesh


@dataclass
class _Slots:
    """Where the new triangles go: touched triangles' polygon slots first, then appended ones."""

    polygon_of_row: np.ndarray  # (t,) polygon index of each new triangle
    corner_loops: np.ndarray    # (t, 3) its loops
    extra: int                  # appended polygons
    loop_edge: np.ndarray = None     # (3t,) edge of each new corner's loop (to the next corner)
    edge_slots: np.ndarray = None    # edges the new triangles add: freed old ones, then appended
    slot_vertices: np.ndarray = None  # (len(edge_slots), 2) their vertices
    added: int = 0                   # appended edges


def write_refined_in_place(mesh, tris, F_compact, used, result, positions, new_positions):
    """write_refined without bmesh, for the common case of a triangle mesh: every polygon
    refinement touched is a triangle, and the mesh has no custom normals.

    The touched triangles' slots take their first replacement triangles and the others are
    appended; the old edges no face uses any more take the new edges, the rest are appended.
    The loops, edges and polygons a stroke changes are read and written one by one (Blender
    3.4's bulk access to them costs as much as the solve on a large mesh), the positions and
    attribute layers in bulk. Every value is computed before the first write, so a refusal
    leaves the mesh as it was. The mesh must have no vertex groups (Blender adds
    vertex-group weights only through the object). Returns (number of new faces, the
    TriangleArrays of the written mesh in the rows of result["F"], so the next stroke need not
    triangulate it again), or None (nothing written) when the in-place write does not apply;
    write_refined then does it.
    """
    if mesh.has_custom_normals:
        return None
    n, k = len(mesh.vertices), new_positions.shape[0]
    faces = RefinedFaces.of(tris, F_compact, used, result, n, k, len(mesh.polygons))
    if np.any(get_each(mesh.polygons, "loop_total", faces.doomed) != 3):
        return None
    slots = _polygon_slots(mesh, faces)
    if not _assign_edges(mesh, tris, faces, slots, n + k):
        return None  # the freed edges would stay as loose edges
    layers = _in_place_layers(mesh, faces, slots, n, k)
    all_positions = np.concatenate([positions, new_positions]).astype(np.float32)
    _write_in_place(mesh, faces, slots, layers, k, all_positions)
    return faces.rows.size, _written_arrays(tris, result, faces, slots, all_positions)


def _polygon_slots(mesh, faces):
    polygon_count, loop_count = len(mesh.polygons), len(mesh.loops)
    extra = faces.rows.size - faces.doomed.size  # t >= d: every touched triangle's own row is in rows
    slot_loops = get_each(mesh.polygons, "loop_start", faces.doomed)[:, None] + np.arange(3)
    return _Slots(polygon_of_row=np.concatenate([faces.doomed, polygon_count + np.arange(extra)]),
                  corner_loops=np.concatenate([slot_loops, loop_count + 3 * np.arange(extra)[:, None]
                                               + np.arange(3)]),
                  extra=extra)


def _assign_edges(mesh, tris, faces, slots, vertex_count):
    """The new triangles' edges: looked up among the touched triangles' own edges (every old
    edge a new triangle has is one of them) by key, or given the old edges no face uses any
    more, or appended. Fills slots' edge fields; False when freed edges would stay loose."""
    def key(a, b):
        return np.minimum(a, b) * vertex_count + np.maximum(a, b)

    n = len(mesh.vertices)
    touched_loops = slots.corner_loops[:faces.doomed.size].ravel()
    old_vertex = get_each(mesh.loops, "vertex_index", touched_loops).reshape(-1, 3).astype(np.int64)
    old_edge = get_each(mesh.loops, "edge_index", touched_loops)
    old_keys, first = np.unique(key(old_vertex, np.roll(old_vertex, -1, axis=1)).ravel(), return_index=True)
    old_edges = old_edge[first]
    new_keys = key(faces.new_tris, np.roll(faces.new_tris, -1, axis=1)).ravel()
    at = np.minimum(np.searchsorted(old_keys, new_keys), old_keys.size - 1)
    found = old_keys[at] == new_keys
    loop_edge = np.where(found, old_edges[at], -1)
    # An old edge stays when a new triangle or an untouched face still has it.
    near = np.zeros(n, dtype=bool)
    near[old_vertex.ravel()] = True
    F_old = tris.F.astype(np.int64)
    keep = ~faces.touched[tris.triangle_polygons] & near[F_old].any(axis=1)
    kept_keys = key(F_old[keep], np.roll(F_old[keep], -1, axis=1)).ravel()
    free = old_edges[~np.isin(old_keys, new_keys) & ~np.isin(old_keys, kept_keys)]
    missing, which = np.unique(new_keys[~found], return_inverse=True)
    if missing.size < free.size:
        return False
    slots.added = missing.size - free.size
    slots.edge_slots = np.concatenate([free, len(mesh.edges) + np.arange(slots.added)])
    loop_edge[~found] = slots.edge_slots[which]
    slots.loop_edge = loop_edge
    slots.slot_vertices = np.stack([missing // vertex_count, missing % vertex_count], axis=1)
    return True


def _in_place_layers(mesh, faces, slots, n, k):
    """Every attribute layer's values after the write (bulk access is fast for them): new points
    from the prolongation, new corners from their parent triangle's corners, new faces from their
    parent polygon; whole-number face and edge layers only at the changed elements."""
    polygon_count, loop_count, edge_count = len(mesh.polygons), len(mesh.loops), len(mesh.edges)
    bulk, elements = [], []
    for name, get, key, width, linear in mesh_data.point_layers(mesh):
        values = _new_point_values(read(get(mesh), key, width, n), linear, faces.r, faces.c, faces.w, k)
        bulk.append((get, key, values, dtype_of(mesh, name)))
    for name, get, key, width, linear in mesh_data.corner_layers(mesh):
        old = read(get(mesh), key, width, loop_count)
        values = _new_corner_values(np.concatenate([old, np.zeros((3 * slots.extra, width))]), slots.corner_loops,
                                    old, faces.parent_loops, faces.bary, linear)
        bulk.append((get, key, values, dtype_of(mesh, name)))
    for attribute in mesh.attributes:
        if attribute.data_type not in mesh_data.LAYOUT or attribute.name in ("material_index", "sharp_face"):
            continue
        key, width, _linear = mesh_data.LAYOUT[attribute.data_type]
        get = (lambda m, name=attribute.name: m.attributes[name].data)
        if attribute.domain in ('FACE', 'EDGE') and attribute.data_type in ('BOOLEAN', 'INT', 'INT8'):
            # Whole numbers, unclamped one by one (selection, face sets): only the changed elements.
            if attribute.domain == 'FACE':
                elements.append((attribute.name, key, slots.polygon_of_row,
                                 get_each(attribute.data, key, faces.parent_poly)))
            else:
                elements.append((attribute.name, key, slots.edge_slots, np.zeros(slots.edge_slots.size, np.int32)))
        elif attribute.domain == 'FACE':
            values = np.concatenate([read(attribute.data, key, width, polygon_count), np.zeros((slots.extra, width))])
            values[slots.polygon_of_row] = values[faces.parent_poly]
            bulk.append((get, key, values, dtype_of(mesh, attribute.name)))
        elif attribute.domain == 'EDGE':
            values = np.concatenate([read(attribute.data, key, width, edge_count), np.zeros((slots.added, width))])
            values[slots.edge_slots] = 0
            bulk.append((get, key, values, dtype_of(mesh, attribute.name)))
    face_values = [(key, get_each(mesh.polygons, key, faces.parent_poly)) for key in ("material_index", "use_smooth")]
    return bulk, elements, face_values


def _write_in_place(mesh, faces, slots, layers, k, all_positions):
    """Grow the element arrays, set the changed elements one by one, the layers and positions in bulk."""
    bulk, elements, face_values = layers
    polygons, loops, edges = mesh.polygons, mesh.loops, mesh.edges
    polygon_count, loop_count = len(polygons), len(loops)
    extra = slots.extra
    mesh.vertices.add(k)
    mesh.edges.add(slots.added)
    mesh.loops.add(3 * extra)
    mesh.polygons.add(extra)
    appended = polygon_count + np.arange(extra)
    set_each(polygons, "loop_start", appended, loop_count + 3 * np.arange(extra))
    if _LOOP_TOTAL_WRITABLE:
        set_each(polygons, "loop_total", appended, [3] * extra)
    set_each(loops, "vertex_index", slots.corner_loops.ravel(), faces.new_tris.ravel())
    set_each(loops, "edge_index", slots.corner_loops.ravel(), slots.loop_edge)
    set_each(edges, "vertices", slots.edge_slots, slots.slot_vertices)
    for name in mesh_data.edge_flags():
        set_each(edges, name, slots.edge_slots, [0] * slots.edge_slots.size)
    for key, values in face_values:
        set_each(polygons, key, slots.polygon_of_row, values)
    for get, key, values, dtype in bulk:
        write(get(mesh), key, values, dtype)
    for name, key, indices, values in elements:
        data = mesh.attributes[name].data
        set_each(data, key, indices, values.astype(bool) if isinstance(getattr(data[0], key), bool) else values)
    bridge_mesh.write_positions(mesh, all_positions)


def _written_arrays(tris, result, faces, slots, all_positions):
    """The TriangleArrays of the written mesh, in the rows of result["F"]."""
    m_new = result["F"].shape[0]
    triangle_polygons = np.concatenate([tris.triangle_polygons, np.zeros(m_new - len(tris.F), np.int32)])
    triangle_loops = np.concatenate([tris.triangle_loops, np.zeros((m_new - len(tris.F), 3), np.int32)])
    triangle_polygons[faces.rows] = slots.polygon_of_row
    triangle_loops[faces.rows] = slots.corner_loops
    return bridge_mesh.TriangleArrays(V=triangles.as_vertices(all_positions),
                                      F=faces.index_map[result["F"]].astype(np.int32),
                                      triangle_polygons=triangle_polygons, triangle_loops=triangle_loops)
