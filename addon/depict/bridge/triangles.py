# SPDX-License-Identifier: GPL-3.0-or-later
"""Index bookkeeping between a Blender mesh and its triangle arrays.

Pure NumPy, no bpy, no imports from the rest of the add-on, so that plain
pytest can load this file on its own (tests/addon/).

Vocabulary (Blender's): a *loop* is a face corner of a polygon; a
*triangle corner* is corner k (0, 1, 2) of triangle t of the triangulation.
Conventions follow the native core: V float64 (n, 3), F int32 (m, 3), both
C-contiguous.
"""

import numpy as np


def as_vertices(values):
    """Positions as the native core takes them: float64, (n, 3), C-contiguous."""
    V = np.ascontiguousarray(values, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"positions must have shape (n, 3), got {V.shape}")
    return V


def as_faces(values):
    """Triangles as the native core takes them: int32, (m, 3), C-contiguous."""
    F = np.ascontiguousarray(values, dtype=np.int32)
    if F.ndim != 2 or F.shape[1] != 3:
        raise ValueError(f"triangles must have shape (m, 3), got {F.shape}")
    return F


def compact(F, vertex_count):
    """Drop vertices that no triangle uses (loose vertices, loose edges).

    Returns (used, F_compact): ``used`` is the sorted int64 array of the
    original indices of the kept vertices, and F_compact indexes into it, so
    ``V[used][F_compact] == V[F]``.
    """
    F = as_faces(F)
    mask = np.zeros(vertex_count, dtype=bool)
    mask[F.ravel()] = True
    used = np.flatnonzero(mask)
    remap = np.full(vertex_count, -1, dtype=np.int32)
    remap[used] = np.arange(used.size, dtype=np.int32)
    return used, as_faces(remap[F])


def scatter(values, used, vertex_count, fill=0.0):
    """Inverse of ``values[used]``: a full-length array, ``fill`` elsewhere."""
    values = np.asarray(values)
    full = np.full((vertex_count,) + values.shape[1:], fill, dtype=values.dtype)
    full[used] = values
    return full


def _single_edge_keys(F, vertex_count):
    """Sorted keys u * vertex_count + v (u < v) of the edges used by one triangle, with the
    triangles' own directed keys a * vertex_count + b."""
    F = as_faces(F).astype(np.int64)
    a, b = F.ravel(), F[:, [1, 2, 0]].ravel()
    # One int64 key per undirected edge: a 1-d sort, many times faster than np.unique(axis=0).
    keys = np.sort(np.minimum(a, b) * vertex_count + np.maximum(a, b))
    repeated = keys[1:] == keys[:-1]
    once = np.ones(keys.size, dtype=bool)
    once[1:] &= ~repeated
    once[:-1] &= ~repeated
    return keys[once], a * vertex_count + b


def boundary_vertices(F, vertex_count):
    """Mask of vertices on a boundary edge (an edge used by one triangle)."""
    keys, _ = _single_edge_keys(F, vertex_count)
    mask = np.zeros(vertex_count, dtype=bool)
    mask[keys // vertex_count] = True
    mask[keys % vertex_count] = True
    return mask


def boundary_edges(F, vertex_count):
    """The edges used by one triangle, (k, 2) int64, each as that triangle runs it."""
    keys, directed = _single_edge_keys(F, vertex_count)
    u, v = keys // vertex_count, keys % vertex_count
    forward = np.isin(keys, directed)
    return np.column_stack([np.where(forward, u, v), np.where(forward, v, u)])


def corner_values_to_loops(triangle_loops, corner_values, loop_count, fill=0.0):
    """Per-loop values from per-triangle-corner values.

    ``triangle_loops`` (m, 3) is the loop of each triangle corner and
    ``corner_values`` (m, 3, k) the value there. Every loop of a polygon is
    a corner of at least one of its triangles; corners that share a loop
    must carry the same value (NumPy does not define which of repeated
    indices is kept). Loops of no triangle get ``fill``.
    """
    triangle_loops = np.asarray(triangle_loops)
    corner_values = np.asarray(corner_values)
    if corner_values.shape[:2] != triangle_loops.shape:
        raise ValueError(
            f"corner values of shape {corner_values.shape} do not match "
            f"{triangle_loops.shape} triangle corners"
        )
    k = corner_values.shape[2:]
    out = np.full((loop_count,) + k, fill, dtype=corner_values.dtype)
    out[triangle_loops.ravel()] = corner_values.reshape((-1,) + k)
    return out


def vertex_values_to_loops(loop_vertices, vertex_values):
    """Per-loop values from per-vertex values (``loop_vertices`` is each loop's vertex)."""
    return np.asarray(vertex_values)[np.asarray(loop_vertices)]


def polygon_corners(loop_starts, loop_totals, polygons):
    """The loops of ``polygons``, polygon after polygon, and their sizes."""
    sizes = np.asarray(loop_totals, dtype=np.int32)[polygons]
    first = np.cumsum(sizes) - sizes
    within = np.arange(int(sizes.sum())) - np.repeat(first, sizes)
    return np.repeat(np.asarray(loop_starts)[polygons], sizes) + within, sizes


def polygon_rows(triangle_polygons, polygons):
    """Rows of the triangles of ``polygons`` (sorted), polygon after polygon."""
    rows = np.flatnonzero(np.isin(triangle_polygons, polygons))
    return rows[np.argsort(triangle_polygons[rows], kind="stable")]


def signed_volume(V, F):
    """Volume enclosed by a closed triangle mesh: negative when its faces
    are wound inward (inside out). Computed about the centroid for precision."""
    # About any point of the mesh: the volume is the same, the precision that of the mesh's size.
    # One contiguous row per coordinate and the determinant written out: 3x faster than np.cross.
    x, y, z = (V - V[F[0, 0]]).T.copy()
    i, j, k = F[:, 0], F[:, 1], F[:, 2]
    bx, by, bz, cx, cy, cz = x[j], y[j], z[j], x[k], y[k], z[k]
    det = x[i] * (by * cz - bz * cy) + y[i] * (bz * cx - bx * cz) + z[i] * (bx * cy - by * cx)
    return float(det.sum() / 6.0)


def capped_volume(V, F):
    """(volume, hole share) of a triangle mesh whose holes are closed by fans
    from each boundary loop's centroid: the signed volume (negative when the
    faces are wound inward) and the fans' area over the mesh's. On a closed
    mesh, (signed_volume, 0)."""
    n = len(V)
    boundary = boundary_edges(F, n)  # a -> b
    volume = signed_volume(V, F)
    if len(boundary) == 0:
        return volume, 0.0
    # Each boundary loop's label: its smallest vertex, spread along the loop by pointer doubling.
    step = np.arange(n)
    step[boundary[:, 0]] = boundary[:, 1]
    label = np.arange(n)
    for _ in range(int(np.ceil(np.log2(len(boundary) + 1)))):
        label = np.minimum(label, label[step])
        step = step[step]
    loop = label[boundary[:, 0]]
    sizes = np.bincount(loop, minlength=n)[:, None]
    centroids = np.stack([np.bincount(loop, weights=V[boundary[:, 0], k], minlength=n) for k in range(3)], axis=1)
    centroids = centroids / np.maximum(sizes, 1)
    # The caps run each boundary edge backwards (b, a, centroid), closing the surface consistently.
    origin = V[F[0, 0]]
    a, b, c = V[boundary[:, 1]] - origin, V[boundary[:, 0]] - origin, centroids[loop] - origin
    volume += float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
    caps = 0.5 * np.linalg.norm(np.cross(a - c, b - c), axis=1).sum()
    surface = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum()
    return volume, float(caps / max(surface, 1e-300))
