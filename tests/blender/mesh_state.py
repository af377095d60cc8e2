"""Snapshots of everything a Blender mesh stores, to prove what a tool changed.

Test helper, not part of the add-on: it may loop in Python where the add-on
may not.
"""

import bpy
import numpy as np

# data_type -> (foreach key, components); other types are read item by item.
_LAYOUT = {
    'FLOAT': ("value", 1),
    'INT': ("value", 1),
    'INT8': ("value", 1),
    'BOOLEAN': ("value", 1),
    'FLOAT2': ("vector", 2),
    'FLOAT_VECTOR': ("vector", 3),
    'FLOAT_COLOR': ("color", 4),
    'BYTE_COLOR': ("color", 4),
}


def _bulk(collection, key, width, dtype=np.float64):
    buffer = np.empty(len(collection) * width, dtype=dtype)
    collection.foreach_get(key, buffer)
    return buffer.reshape(len(collection), width) if width > 1 else buffer


def attribute_values(attribute):
    if attribute.data_type == 'STRING':
        return np.array([item.value for item in attribute.data], dtype=object)
    if attribute.data_type in _LAYOUT:
        key, width = _LAYOUT[attribute.data_type]
        return _bulk(attribute.data, key, width)
    return np.array([np.ravel(item.value) for item in attribute.data], dtype=np.float64)


def positions(mesh):
    return _bulk(mesh.vertices, "co", 3)


def snapshot(mesh):
    """Everything about ``mesh`` that Depict's bridge could touch, as arrays."""
    state = {
        "counts": (len(mesh.vertices), len(mesh.edges), len(mesh.loops), len(mesh.polygons)),
        "positions": positions(mesh),
        "edges": _bulk(mesh.edges, "vertices", 2, np.int64),
        "loop_vertices": _bulk(mesh.loops, "vertex_index", 1, np.int64),
        "loop_edges": _bulk(mesh.loops, "edge_index", 1, np.int64),
        "loop_starts": _bulk(mesh.polygons, "loop_start", 1, np.int64),
        "loop_totals": _bulk(mesh.polygons, "loop_total", 1, np.int64),
        "material_indices": _bulk(mesh.polygons, "material_index", 1, np.int64),
        "smooth": _bulk(mesh.polygons, "use_smooth", 1, bool),
        "materials": tuple(m.name if m else None for m in mesh.materials),
        "uv_active": mesh.uv_layers.active_index,
        "uv": {layer.name: _bulk(layer.data, "uv", 2) for layer in mesh.uv_layers},
        "attributes": {},
    }
    for attribute in mesh.attributes:
        if attribute.name == "position":  # compared as "positions", also on Blender 3.4
            continue
        state["attributes"][attribute.name] = (
            attribute.data_type, attribute.domain, attribute_values(attribute)
        )
    return state


def _equal(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and bool(np.all((a == b) | ((a != a) & (b != b))))


def assert_unchanged(before, after, *, written=(), ignore=()):
    """Everything in ``before`` equals ``after``, except what the tool wrote.

    ``written`` names attributes or UV maps the tool may have created or
    changed; ``ignore`` names top-level keys of the snapshot not to compare
    (e.g. "positions" after writing positions). New attributes other than
    ``written`` ones are allowed only if hidden ("."-prefixed, Blender's own
    bookkeeping such as UV selection layers).
    """
    written = set(written)
    for key in before:
        if key in ignore or key in ("attributes", "uv"):
            continue
        if isinstance(before[key], np.ndarray):
            assert _equal(before[key], after[key]), f"{key} changed"
        else:
            assert before[key] == after[key], f"{key} changed: {before[key]} -> {after[key]}"
    for group in ("uv", "attributes"):
        old, new = before[group], after[group]
        for name, value in old.items():
            if name in written:
                continue
            assert name in new, f"{group} '{name}' disappeared"
            if group == "uv":
                assert _equal(value, new[name]), f"UV map '{name}' changed"
            else:
                assert value[:2] == new[name][:2], f"attribute '{name}' changed type or domain"
                assert _equal(value[2], new[name][2]), f"attribute '{name}' changed"
        extra = {n for n in new if n not in old and n not in written and not n.startswith(".")}
        assert not extra, f"unexpected new {group}: {sorted(extra)}"


def mesh_from_pydata(name, vertices, faces, edges=()):
    """A mesh object linked to the scene and made active."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [tuple(e) for e in edges], [tuple(f) for f in faces])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    return obj


def ngon_mesh():
    """Hexagon + quad + triangle sharing edges, one loose vertex and one loose edge."""
    angles = np.arange(6) * np.pi / 3
    hexagon = np.stack([np.cos(angles), np.sin(angles), np.zeros(6)], axis=1)
    vertices = np.concatenate([
        hexagon,
        [[1.5, -0.5, 0.2], [1.2, 0.9, -0.1]],     # 6, 7: the quad beyond edge 0-1
        [[0.6, 1.8, 0.3]],                        # 8: the triangle beyond edge 1-2
        [[3.0, 3.0, 3.0]],                        # 9: loose vertex
        [[-3.0, 0.0, 1.0], [-3.0, 1.0, 1.0]],     # 10, 11: loose edge
    ])
    faces = [(0, 1, 2, 3, 4, 5), (1, 0, 6, 7), (2, 1, 8)]
    return mesh_from_pydata("Ngons", vertices, faces, edges=[(10, 11)])
