# SPDX-License-Identifier: GPL-3.0-or-later
"""Mesh reads and writes for strokes: the attribute layers refinement interpolates, the sculpt
mask and vertex-group weights (the frozen region), element properties read and written one by
one, a whole mesh copied into another.

Layers are (name, data collection getter, foreach key, components, linear): float layers are
interpolated by refinement's prolongation (points) or barycentric weights (corners); integer and
boolean ones take the heaviest parent's value.
"""

import bmesh
import bpy
import numpy as np

from ..bridge.mesh import UV_ARE_ATTRIBUTES
_SCULPT_MASK = ".sculpt_mask"

# data_type -> (foreach key, components, interpolate linearly?)
LAYOUT = {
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


def point_layers(mesh):
    """(name, data collection getter, key, width, linear) of the point layers to interpolate."""
    layers = []
    for attribute in mesh.attributes:
        name = attribute.name
        if attribute.domain != 'POINT' or name == "position" or attribute.data_type not in LAYOUT:
            continue
        if name.startswith(".") and name != _SCULPT_MASK:
            continue
        key, width, linear = LAYOUT[attribute.data_type]
        layers.append((name, lambda m, name=name: m.attributes[name].data, key, width, linear))
    masks = getattr(mesh, "vertex_paint_masks", None)
    if masks is not None and len(masks):
        layers.append(("sculpt mask", lambda m: m.vertex_paint_masks[0].data, "value", 1, True))
    return layers


def corner_layers(mesh):
    layers = []
    for attribute in mesh.attributes:
        name = attribute.name
        if attribute.domain != 'CORNER' or name.startswith(".") or attribute.data_type not in LAYOUT:
            continue
        key, width, linear = LAYOUT[attribute.data_type]
        layers.append((name, lambda m, name=name: m.attributes[name].data, key, width, linear))
    if not UV_ARE_ATTRIBUTES:
        for layer in mesh.uv_layers:
            layers.append((layer.name, lambda m, name=layer.name: m.uv_layers[name].data, "uv", 2, True))
    return layers


def read(collection, key, width, count):
    values = np.empty(count * width, dtype=np.float64)
    collection.foreach_get(key, values)
    return values.reshape(count, width)


def write(collection, key, values, dtype):
    collection.foreach_set(key, np.ascontiguousarray(values, dtype=dtype).ravel())


def dtype_of(mesh, name):
    attribute = mesh.attributes.get(name)
    if attribute is not None and attribute.data_type in ('INT', 'INT8'):
        return np.int32
    if attribute is not None and attribute.data_type == 'BOOLEAN':
        return bool
    return np.float32


def edge_flags():
    """MeshEdge's writable flags and weights that a new edge starts without (Blender < 4 keeps some
    outside the generic attributes)."""
    properties = bpy.types.MeshEdge.bl_rna.properties
    names = ("use_seam", "use_edge_sharp", "crease", "bevel_weight", "use_freestyle_mark")
    return [name for name in names if name in properties and not properties[name].is_readonly]


def get_each(collection, key, indices):
    """collection[i].key for each index, as an array (one element per index)."""
    return np.array([getattr(collection[i], key) for i in indices.tolist()])


def set_each(collection, key, indices, values):
    """collection[i].key = value for each index and value (the few elements a stroke changes:
    Blender 3.4's bulk access to loops, edges and polygons reads or writes every element)."""
    values = values.tolist() if isinstance(values, np.ndarray) else values
    for i, value in zip(indices.tolist(), values):
        setattr(collection[i], key, value)


def copy_mesh_into(source, target):
    """Replace target's geometry and attributes with source's (keeps target's ID, materials list)."""
    bm = bmesh.new()
    try:
        bm.from_mesh(source)
        bm.to_mesh(target)
    finally:
        bm.free()
    target.update()
