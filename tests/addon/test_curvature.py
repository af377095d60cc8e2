"""utils/curvature.py: mean curvature through the native core, and its colours."""

import numpy as np
import pytest

# Built by `cmake --build build`; CTest puts build/python on PYTHONPATH.
import depict_native


def icosphere(subdivisions, radius=1.0):
    """Icosahedron split 4-to-1 ``subdivisions`` times, projected on the sphere; outward CCW faces."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    V = [np.array(v, dtype=np.float64) / np.linalg.norm(v) for v in V]
    for _ in range(subdivisions):
        midpoints, faces = {}, []

        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoints:
                m = V[a] + V[b]
                V.append(m / np.linalg.norm(m))
                midpoints[key] = len(V) - 1
            return midpoints[key]

        for a, b, c in F:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = faces
    return np.ascontiguousarray(np.array(V) * radius), np.ascontiguousarray(F, dtype=np.int32)


def test_sphere_mean_curvature_is_one_over_radius(curvature):
    V, F = icosphere(3, radius=0.25)
    H = curvature.mean_curvature(depict_native, V, F)
    np.testing.assert_allclose(H, 4.0, rtol=2e-3)


def test_inside_out_sphere_is_negative(curvature):
    V, F = icosphere(3)
    H = curvature.mean_curvature(depict_native, V, np.ascontiguousarray(F[:, ::-1]))
    np.testing.assert_allclose(H, -1.0, rtol=2e-3)


def test_boundary_vertices_get_zero(curvature):
    V, F = icosphere(2)
    keep = V[F].mean(axis=1)[:, 2] < 0.5  # cut a cap off
    F = np.ascontiguousarray(F[keep])
    used = np.unique(F)
    remap = np.full(V.shape[0], -1, dtype=np.int32)
    remap[used] = np.arange(used.size, dtype=np.int32)
    V, F = np.ascontiguousarray(V[used]), np.ascontiguousarray(remap[F])
    boundary = np.zeros(V.shape[0], dtype=bool)
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    boundary[unique[counts == 1].ravel()] = True
    H = curvature.mean_curvature(depict_native, V, F, boundary)
    assert boundary.any()
    assert np.all(H[boundary] == 0.0)
    np.testing.assert_allclose(H[~boundary], 1.0, rtol=2e-2)


def test_invalid_mesh_raises_mesh_error(curvature):
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2]], dtype=np.int32)
    with pytest.raises(depict_native.MeshError):
        curvature.mean_curvature(depict_native, V, F)


def test_diverging_colors(curvature):
    rgba = curvature.diverging_colors(np.array([-2.0, -1.0, 0.0, 1.0, 2.0, 100.0]), percentile=80.0)
    assert rgba.shape == (6, 4) and rgba.dtype == np.float32
    assert rgba[2].tolist() == [1.0, 1.0, 1.0, 1.0]     # zero is white
    assert np.all(rgba[3:, 0] == 1.0) and np.all(rgba[3:, 2] < 1.0)  # positive: red side
    assert np.all(rgba[:2, 2] == 1.0) and np.all(rgba[:2, 0] < 1.0)  # negative: blue side
    assert np.array_equal(rgba[4], rgba[5])  # saturated beyond the percentile
    assert np.all(rgba[:, 3] == 1.0)


def test_diverging_colors_of_constant_zero(curvature):
    assert np.all(curvature.diverging_colors(np.zeros(4)) == 1.0)


def test_coo_matmul(curvature):
    A = np.array([[2.0, 0.0, -1.0], [0.0, 0.0, 0.0], [-1.0, 3.0, 1.0]])
    rows, cols = np.nonzero(A)
    coo = (rows.astype(np.int32), cols.astype(np.int32), A[rows, cols], A.shape)
    X = np.arange(6, dtype=np.float64).reshape(3, 2)
    assert np.array_equal(curvature.coo_matmul(coo, X), A @ X)
