# SPDX-License-Identifier: GPL-3.0-or-later
"""Discrete mean curvature and its display colours.

Pure NumPy: the native module is passed in, nothing from bpy or the rest of
the add-on is imported, so plain pytest loads this file on its own.
"""

import numpy as np


def mean_curvature(core, V, F, boundary=None, validated=False):
    """Signed mean curvature H per vertex of a valid triangle mesh.

    ``core`` is the native module; V (n, 3) float64, F (m, 3) int32 with no
    loose vertex (see bridge.triangles.compact). Raises core.MeshError for a
    mesh that fails validation, before computing anything.

    Meyer et al. 2003, §3.3 and §5.1: the mean curvature normal is
    2 H n = -(L x) / A with L the cotangent Laplacian (half-cotangent weights,
    negative semi-definite, see native laplacian.h) and A the mixed Voronoi
    area, so |H| = |(L x)_i| / (2 A_i). The sign is + where the surface
    bends away from its normal (convex, e.g. a sphere with outward normals).
    The formula does not give mean curvature on the boundary, where (L x)
    also measures the boundary's own bending: vertices in the ``boundary``
    mask (bridge.triangles.boundary_vertices) get 0. ``validated``: the
    caller has already run validate_mesh on (V, F).
    """
    if not validated:
        core.validate_mesh(V, F)
    L = core.cotan_laplacian(V, F)  # COO triplets (rows, cols, values, shape)
    areas = np.asarray(core.mixed_voronoi_areas(V, F), dtype=np.float64)
    normals = np.asarray(core.vertex_normals(V, F), dtype=np.float64)
    LV = coo_matmul(L, V)
    magnitude = np.linalg.norm(LV, axis=1) / (2.0 * areas)
    sign = np.where(np.einsum("ij,ij->i", LV, normals) > 0.0, -1.0, 1.0)
    H = sign * magnitude
    if boundary is not None:
        H[boundary] = 0.0
    return H


def coo_matmul(coo, X):
    """A @ X for a sparse A given as the native core's COO triplets, X (n, k).

    (rows, cols, values, shape) as returned by e.g. core.cotan_laplacian;
    Blender has no SciPy, so the product is a weighted bincount per column.
    """
    rows, cols, values, (n, _m) = coo
    X = np.asarray(X, dtype=np.float64)
    columns = [np.bincount(rows, weights=values * X[cols, k], minlength=n) for k in range(X.shape[1])]
    return np.stack(columns, axis=1)


def diverging_colors(values, percentile=95.0):
    """RGBA (n, 4) float32, linear: blue below 0, white at 0, red above.

    Saturates at the given percentile of |values| so that a few extreme
    vertices do not wash out the rest. All zeros map to white.
    """
    values = np.asarray(values, dtype=np.float64)
    scale = np.percentile(np.abs(values), percentile) if values.size else 0.0
    t = np.clip(values / scale, -1.0, 1.0) if scale > 0.0 else np.zeros_like(values)
    positive, negative = np.clip(t, 0.0, 1.0), np.clip(-t, 0.0, 1.0)
    rgba = np.ones((values.size, 4), dtype=np.float32)
    # Towards red (1, 0.05, 0.02) above zero, towards blue (0.02, 0.1, 1) below.
    rgba[:, 0] = 1.0 - negative * 0.98
    rgba[:, 1] = 1.0 - positive * 0.95 - negative * 0.9
    rgba[:, 2] = 1.0 - positive * 0.98
    return rgba
