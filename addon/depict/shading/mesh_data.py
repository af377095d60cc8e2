# SPDX-License-Identifier: GPL-3.0-or-later
"""Mesh reads and the topology write-back of a refined stroke (§2.6.1, Fig. 2.15).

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
  polygon's face data (material, smooth flag, face attributes) through
  bmesh's ``example`` face.

On a triangle mesh without vertex groups, write_refined_in_place writes the
result into the mesh itself: the touched triangles' slots and appended
elements, the changed loops, edges and polygons one by one, attribute layers
in bulk. Otherwise the new topology is assembled with bmesh into a scratch
mesh, checked, given its attributes with bulk foreach_set calls, and only
then copied into the user's mesh (one bmesh to_mesh). Either way a failure
leaves the mesh untouched. The only Python loops run over the elements a
stroke changes or creates (bmesh has no bulk element creation, and Blender
3.4's bulk access to loops, edges and polygons reads every element) and over
vertices for vertex-group weights (Blender exposes no bulk access to them).
"""

import bmesh
import bpy
import numpy as np

from ..bridge import mesh as bridge_mesh
from ..bridge import triangles
from .failure import ShadingFailure

# Blender 3.5+: UV maps are generic FLOAT2 corner attributes.
_UV_ARE_ATTRIBUTES = bpy.app.version >= (3, 5, 0)
# Blender 4.0+: a polygon's loop count follows from the next polygon's loop_start.
_LOOP_TOTAL_WRITABLE = bpy.app.version < (4, 0, 0)
_SCULPT_MASK = ".sculpt_mask"

# data_type -> (foreach key, components, interpolate linearly?)
_LAYOUT = {
    'FLOAT': ("value", 1, True),
    'FLOAT2': ("vector", 2, True),
    'FLOAT_VECTOR': ("vector", 3, True),
    'FLOAT_COLOR': ("color", 4, True),
    'BYTE_COLOR': ("color", 4, True),
    'INT': ("value", 1, False),
    'INT8': ("value", 1, False),
    'BOOLEAN': ("value", 1, False),
}


def _mask_layer(mesh):
    masks = getattr(mesh, "vertex_paint_masks", None)  # Blender < 4.1
    if masks is not None and len(masks):
        return masks[0].data, "value"
    attribute = mesh.attributes.get(_SCULPT_MASK)
    if attribute is not None and attribute.domain == 'POINT':
        return attribute.data, "value"
    return None


def read_sculpt_mask(mesh):
    """Sculpt mask per vertex, (n,) float32, or None if the mesh has none."""
    layer = _mask_layer(mesh)
    if layer is None:
        return None
    values = np.empty(len(mesh.vertices), dtype=np.float32)
    layer[0].foreach_get(layer[1], values)
    return values


def vertex_group_weights(mesh, group_index, n):
    """Weights of vertex group ``group_index``, (n,) float32 (0 outside it)."""
    bm = bmesh.new()
    try:
        bm.from_mesh(mesh)
        layer = bm.verts.layers.deform.active
        if layer is None:
            return np.zeros(n, dtype=np.float32)
        # No bulk access to vertex groups exists: one pass over the vertices.
        return np.fromiter((v[layer].get(group_index, 0.0) for v in bm.verts), dtype=np.float32, count=n)
    finally:
        bm.free()


def _point_layers(mesh):
    """(name, data collection getter, key, width, linear) of the point layers to interpolate."""
    layers = []
    for attribute in mesh.attributes:
        name = attribute.name
        if attribute.domain != 'POINT' or name == "position" or attribute.data_type not in _LAYOUT:
            continue
        if name.startswith(".") and name != _SCULPT_MASK:
            continue
        key, width, linear = _LAYOUT[attribute.data_type]
        layers.append((name, lambda m, name=name: m.attributes[name].data, key, width, linear))
    masks = getattr(mesh, "vertex_paint_masks", None)
    if masks is not None and len(masks):
        layers.append(("sculpt mask", lambda m: m.vertex_paint_masks[0].data, "value", 1, True))
    return layers


def _corner_layers(mesh):
    layers = []
    for attribute in mesh.attributes:
        name = attribute.name
        if attribute.domain != 'CORNER' or name.startswith(".") or attribute.data_type not in _LAYOUT:
            continue
        key, width, linear = _LAYOUT[attribute.data_type]
        layers.append((name, lambda m, name=name: m.attributes[name].data, key, width, linear))
    if not _UV_ARE_ATTRIBUTES:
        for layer in mesh.uv_layers:
            layers.append((layer.name, lambda m, name=layer.name: m.uv_layers[name].data, "uv", 2, True))
    return layers


def _read(collection, key, width, count):
    values = np.empty(count * width, dtype=np.float64)
    collection.foreach_get(key, values)
    return values.reshape(count, width)


def _write(collection, key, values, dtype):
    collection.foreach_set(key, np.ascontiguousarray(values, dtype=dtype).ravel())


def _dtype_of(mesh, name):
    attribute = mesh.attributes.get(name)
    if attribute is not None and attribute.data_type in ('INT', 'INT8'):
        return np.int32
    if attribute is not None and attribute.data_type == 'BOOLEAN':
        return bool
    return np.float32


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


def write_refined(mesh, tris, used, result, positions, new_positions):
    """Write a refined stroke result into ``mesh``; returns the number of new faces.

    positions: (n, 3) float32 final positions of the old vertices;
    new_positions: (k, 3) float32 positions of the new vertices (local).
    Raises ShadingFailure (mesh untouched) if the result cannot be written.
    """
    n = len(mesh.vertices)
    k = new_positions.shape[0]
    nu = used.size
    _, F_compact = triangles.compact(tris.F, n)
    touched, rows = touched_polygons(tris, F_compact, result, len(mesh.polygons))
    index_map = np.concatenate([used, n + np.arange(k)])
    new_tris = index_map[result["F"][rows]]
    parent_tri = np.asarray(result["face_parent"], dtype=np.int64)[rows]
    parent_poly = tris.triangle_polygons[parent_tri]
    bary = np.asarray(result["corner_barycentric"]).reshape(-1, 3, 3)[rows]
    doomed = np.flatnonzero(touched)
    r, c, w = _prolongation_of_new(result, used, nu)

    # Point and corner layers of the original, before anything changes.
    loop_count = len(mesh.loops)
    point_layers = _point_layers(mesh)
    corner_layers = _corner_layers(mesh)
    point_values = {name: _read(get(mesh), key, width, n) for name, get, key, width, _ in point_layers}
    corner_values = {name: _read(get(mesh), key, width, loop_count) for name, get, key, width, _ in corner_layers}
    loop_totals = np.empty(len(mesh.polygons), dtype=np.int64)
    mesh.polygons.foreach_get("loop_total", loop_totals)
    loop_vertex = bridge_mesh.loop_vertices(mesh)

    scratch = bpy.data.meshes.new(".depict_shading_scratch")
    try:
        bm = bmesh.new()
        try:
            bm.from_mesh(mesh)
            bm.verts.ensure_lookup_table()
            bm.faces.ensure_lookup_table()
            examples = [bm.faces[int(p)] for p in parent_poly]
            doomed_faces = [bm.faces[int(p)] for p in doomed]
            deform = bm.verts.layers.deform.active
            parents_weights = None
            if deform is not None and k:
                parents_weights = {int(j): dict(bm.verts[int(j)][deform].items()) for j in np.unique(c)}
            created = [bm.verts.new(co) for co in new_positions.tolist()]
            if parents_weights is not None:
                for vertex_row, parent, weight in zip(r.tolist(), c.tolist(), w.tolist()):
                    target = created[vertex_row][deform]
                    for group, value in parents_weights[parent].items():
                        target[group] = target.get(group, 0.0) + weight * value
            bm.verts.ensure_lookup_table()
            verts = bm.verts
            try:
                for (a, b, cc), example in zip(new_tris.tolist(), examples):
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

        # Check the element order bmesh produced: old polygons first, in order.
        keep_loops = ~touched[np.repeat(np.arange(loop_totals.size), loop_totals)]
        kept = int(keep_loops.sum())
        t = new_tris.shape[0]
        scratch_loops = bridge_mesh.loop_vertices(scratch)
        if (len(scratch.vertices) != n + k or scratch_loops.size != kept + 3 * t
                or not np.array_equal(scratch_loops[:kept], loop_vertex[keep_loops])):
            raise ShadingFailure("Refinement could not be written back (unexpected element order)", "topology")
        new_loops = scratch_loops[kept:].reshape(t, 3)
        start = np.argmax(new_loops == new_tris[:, :1], axis=1)
        corner_loop = kept + 3 * np.arange(t)[:, None] + (start[:, None] + np.arange(3)) % 3
        if not np.array_equal(scratch_loops[corner_loop], new_tris):
            raise ShadingFailure("Refinement could not be written back (face corners)", "topology")

        bridge_mesh.write_positions(scratch, np.concatenate([positions, new_positions]))
        # Point layers: old rows as they were, new rows interpolated.
        heaviest = _heaviest_parent(r, c, w, k) if k else np.zeros(0, dtype=np.int64)
        for name, get, key, width, linear in point_layers:
            old = point_values[name]
            new = np.zeros((k, width))
            if linear:
                np.add.at(new, r, w[:, None] * old[c])
            else:
                new = old[heaviest]
            _write(get(scratch), key, np.concatenate([old, new]), _dtype_of(mesh, name))
        # Corner layers: each new corner from its parent triangle's corners.
        parent_loops = tris.triangle_loops[parent_tri]  # (t, 3) loops of the original
        for name, get, key, width, linear in corner_layers:
            values = _read(get(scratch), key, width, len(scratch.loops))
            old = corner_values[name]
            if linear:
                values[corner_loop] = np.einsum("tjq,tqk->tjk", bary, old[parent_loops])
            else:
                values[corner_loop] = old[parent_loops[np.arange(t)[:, None], np.argmax(bary, axis=2)]]
            _write(get(scratch), key, values, _dtype_of(mesh, name))

        # Commit: one copy of the finished scratch mesh into the user's mesh.
        bm = bmesh.new()
        try:
            bm.from_mesh(scratch)
            bm.to_mesh(mesh)
        finally:
            bm.free()
        mesh.update()
    finally:
        bpy.data.meshes.remove(scratch)
    return t


def _edge_flags():
    """MeshEdge's writable flags and weights that a new edge starts without (Blender < 4 keeps some
    outside the generic attributes)."""
    properties = bpy.types.MeshEdge.bl_rna.properties
    names = ("use_seam", "use_edge_sharp", "crease", "bevel_weight", "use_freestyle_mark")
    return [name for name in names if name in properties and not properties[name].is_readonly]


def _get_each(collection, key, indices):
    """collection[i].key for each index, as an array (one element per index)."""
    return np.array([getattr(collection[i], key) for i in indices.tolist()])


def _set_each(collection, key, indices, values):
    """collection[i].key = value for each index and value (the few elements a stroke changes:
    Blender 3.4's bulk access to loops, edges and polygons reads or writes every element)."""
    values = values.tolist() if isinstance(values, np.ndarray) else values
    for i, value in zip(indices.tolist(), values):
        setattr(collection[i], key, value)


def write_refined_in_place(mesh, tris, F_compact, used, result, positions, new_positions):
    """write_refined without bmesh, for the common case of a triangle mesh: every polygon
    refinement touched is a triangle, and the mesh has no custom normals.

    The touched triangles' slots take their first replacement triangles and the others are
    appended; the old edges no face uses any more take the new edges, the rest are appended.
    The loops, edges and polygons a stroke changes are read and written one by one (Blender
    3.4's bulk access to them costs as much as the solve on a large mesh), the positions and
    attribute layers in bulk. Every value is computed before the first write, so a refusal
    leaves the mesh as it was. The mesh must have no vertex groups (Blender adds
    vertex-group weights only through the object). Returns (number of new faces, the TriangleArrays of the written mesh in the
    rows of result["F"], so the next stroke need not triangulate it again), or None (nothing
    written) when the in-place write does not apply; write_refined then does it.
    """
    if mesh.has_custom_normals:
        return None
    n, k, nu = len(mesh.vertices), new_positions.shape[0], used.size
    polygon_count, loop_count, edge_count = len(mesh.polygons), len(mesh.loops), len(mesh.edges)
    touched, rows = touched_polygons(tris, F_compact, result, polygon_count)
    doomed = np.flatnonzero(touched)
    polygons, loops, edges = mesh.polygons, mesh.loops, mesh.edges
    if np.any(_get_each(polygons, "loop_total", doomed) != 3):
        return None
    t, d = rows.size, doomed.size
    extra = t - d  # appended polygons (t >= d: every touched triangle's own row is in rows)
    index_map = np.concatenate([used, n + np.arange(k)])
    new_tris = index_map[result["F"][rows]].astype(np.int64)
    polygon_of_row = np.concatenate([doomed, polygon_count + np.arange(extra)])
    slot_loops = _get_each(polygons, "loop_start", doomed)[:, None] + np.arange(3)
    corner_loops = np.concatenate([slot_loops, loop_count + 3 * np.arange(extra)[:, None] + np.arange(3)])
    parent_tri = np.asarray(result["face_parent"], dtype=np.int64)[rows]
    parent_poly = tris.triangle_polygons[parent_tri]
    parent_loops = tris.triangle_loops[parent_tri]
    bary = np.asarray(result["corner_barycentric"]).reshape(-1, 3, 3)[rows]
    r, c, w = _prolongation_of_new(result, used, nu)

    # Edges: the touched triangles' own edges (every old edge a new triangle has is one of
    # them) by key, the new triangles' edges looked up among them or added.
    vertex_count = n + k

    def key(a, b):
        return np.minimum(a, b) * vertex_count + np.maximum(a, b)

    old_vertex = _get_each(loops, "vertex_index", slot_loops.ravel()).reshape(-1, 3).astype(np.int64)
    old_edge = _get_each(loops, "edge_index", slot_loops.ravel())
    old_keys, first = np.unique(key(old_vertex, np.roll(old_vertex, -1, axis=1)).ravel(), return_index=True)
    old_edges = old_edge[first]
    new_keys = key(new_tris, np.roll(new_tris, -1, axis=1)).ravel()
    at = np.minimum(np.searchsorted(old_keys, new_keys), old_keys.size - 1)
    found = old_keys[at] == new_keys
    loop_edge = np.where(found, old_edges[at], -1)
    # An old edge stays when a new triangle or an untouched face still has it.
    near = np.zeros(n, dtype=bool)
    near[old_vertex.ravel()] = True
    F_old = tris.F.astype(np.int64)
    keep = ~touched[tris.triangle_polygons] & near[F_old].any(axis=1)
    kept_keys = key(F_old[keep], np.roll(F_old[keep], -1, axis=1)).ravel()
    free = old_edges[~np.isin(old_keys, new_keys) & ~np.isin(old_keys, kept_keys)]
    missing, which = np.unique(new_keys[~found], return_inverse=True)
    if missing.size < free.size:
        return None  # the freed edges would stay as loose edges
    added = missing.size - free.size
    slots = np.concatenate([free, edge_count + np.arange(added)])
    loop_edge[~found] = slots[which]
    slot_vertices = np.stack([missing // vertex_count, missing % vertex_count], axis=1)

    # Attribute layers (bulk access is fast for them): new points from the prolongation,
    # new corners from their parent triangle's corners, new faces from their parent polygon.
    point_layers = [(get, key_name, _dtype_of(mesh, name), _new_point_values(
        _read(get(mesh), key_name, width, n), linear, r, c, w, k))
        for name, get, key_name, width, linear in _point_layers(mesh)]
    corner_layers = []
    for name, get, key_name, width, linear in _corner_layers(mesh):
        old = _read(get(mesh), key_name, width, loop_count)
        values = np.concatenate([old, np.zeros((3 * extra, width))])
        if linear:
            values[corner_loops] = np.einsum("tjq,tqk->tjk", bary, old[parent_loops])
        else:
            values[corner_loops] = old[parent_loops[np.arange(t)[:, None], np.argmax(bary, axis=2)]]
        corner_layers.append((get, key_name, values, _dtype_of(mesh, name)))
    face_layers, edge_layers, element_layers = [], [], []
    for attribute in mesh.attributes:
        if attribute.data_type not in _LAYOUT or attribute.name in ("material_index", "sharp_face"):
            continue
        key_name, width, _linear = _LAYOUT[attribute.data_type]
        if attribute.domain in ('FACE', 'EDGE') and attribute.data_type in ('BOOLEAN', 'INT', 'INT8'):
            # Whole numbers, unclamped one by one (selection, face sets): only the changed elements.
            if attribute.domain == 'FACE':
                element_layers.append((attribute.name, key_name, polygon_of_row,
                                       _get_each(attribute.data, key_name, parent_poly)))
            else:
                element_layers.append((attribute.name, key_name, slots, np.zeros(slots.size, dtype=np.int32)))
        elif attribute.domain == 'FACE':
            values = np.concatenate([_read(attribute.data, key_name, width, polygon_count), np.zeros((extra, width))])
            values[polygon_of_row] = values[parent_poly]
            face_layers.append((attribute.name, key_name, values, _dtype_of(mesh, attribute.name)))
        elif attribute.domain == 'EDGE':
            values = np.concatenate([_read(attribute.data, key_name, width, edge_count), np.zeros((added, width))])
            values[slots] = 0
            edge_layers.append((attribute.name, key_name, values, _dtype_of(mesh, attribute.name)))
    face_values = [(key_name, _get_each(polygons, key_name, parent_poly)) for key_name in ("material_index", "use_smooth")]
    all_positions = np.concatenate([positions, new_positions]).astype(np.float32)

    # Write: grow the element arrays, set the changed elements, the positions in bulk.
    mesh.vertices.add(k)
    mesh.edges.add(added)
    mesh.loops.add(3 * extra)
    mesh.polygons.add(extra)
    appended = polygon_count + np.arange(extra)
    _set_each(polygons, "loop_start", appended, loop_count + 3 * np.arange(extra))
    if _LOOP_TOTAL_WRITABLE:
        _set_each(polygons, "loop_total", appended, [3] * extra)
    _set_each(loops, "vertex_index", corner_loops.ravel(), new_tris.ravel())
    _set_each(loops, "edge_index", corner_loops.ravel(), loop_edge)
    _set_each(edges, "vertices", slots, slot_vertices)
    for name in _edge_flags():
        _set_each(edges, name, slots, [0] * slots.size)
    for key_name, values in face_values:
        _set_each(polygons, key_name, polygon_of_row, values)
    for get, key_name, dtype, values in point_layers:
        _write(get(mesh), key_name, values, dtype)
    for get, key_name, values, dtype in corner_layers:
        _write(get(mesh), key_name, values, dtype)
    for name, key_name, values, dtype in face_layers + edge_layers:
        _write(mesh.attributes[name].data, key_name, values, dtype)
    for name, key_name, indices, values in element_layers:
        data = mesh.attributes[name].data
        _set_each(data, key_name, indices, values.astype(bool) if isinstance(getattr(data[0], key_name), bool)
                  else values)
    bridge_mesh.write_positions(mesh, all_positions)

    m_new = result["F"].shape[0]
    triangle_polygons = np.concatenate([tris.triangle_polygons, np.zeros(m_new - len(tris.F), np.int32)])
    triangle_loops = np.concatenate([tris.triangle_loops, np.zeros((m_new - len(tris.F), 3), np.int32)])
    triangle_polygons[rows] = polygon_of_row
    triangle_loops[rows] = corner_loops
    arrays = bridge_mesh.TriangleArrays(V=triangles.as_vertices(all_positions),
                                        F=index_map[result["F"]].astype(np.int32),
                                        triangle_polygons=triangle_polygons, triangle_loops=triangle_loops)
    return t, arrays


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
