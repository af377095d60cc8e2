"""Tests of the depict_native geometry bindings (native/python/bind_geometry.cpp).

Run by CTest as ``python.bindings`` with PYTHONPATH=build/python. Only numpy
is assumed: sparse results are COO triplets, densified here by hand.
"""
import math

import numpy as np
import pytest

import depict_native as dn


def dense(coo):
    rows, cols, values, shape = coo
    assert rows.dtype == np.int32 and cols.dtype == np.int32 and values.dtype == np.float64
    A = np.zeros(shape)
    np.add.at(A, (rows, cols), values)
    return A


def square():
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    return V, F


def expect_mesh_error(V, F, message):
    with pytest.raises(dn.MeshError, match=message) as info:
        dn.validate_mesh(V, F)
    assert isinstance(info.value, ValueError)
    with pytest.raises(dn.MeshError, match=message):
        dn.TriangleMesh(V, F)


# --- validation errors, one per kind ---------------------------------------

def test_mesh_error_is_a_value_error():
    assert issubclass(dn.MeshError, ValueError)


def test_valid_meshes_pass():
    dn.validate_mesh(*square())
    dn.validate_mesh(*dn.icosphere(2))
    dn.validate_mesh(*dn.grid_mesh(3, 4, 2.0, 1.0))


def test_empty_vertices():
    V, F = square()
    expect_mesh_error(np.zeros((0, 3)), F, "no vertices")


def test_empty_faces():
    V, F = square()
    expect_mesh_error(V, np.zeros((0, 3), dtype=np.int32), "no faces")


def test_index_out_of_range():
    V, F = square()
    F[1, 2] = 7
    expect_mesh_error(V, F, r"face 1 references vertex 7, out of range \[0, 4\)")
    F[1, 2] = -3
    expect_mesh_error(V, F, r"face 1 references vertex -3")


def test_non_finite_vertex():
    V, F = square()
    V[2, 0] = np.nan
    expect_mesh_error(V, F, "vertex 2 has a non-finite coordinate")
    V[2, 0] = np.inf
    expect_mesh_error(V, F, "vertex 2 has a non-finite coordinate")


def test_degenerate_face_repeated_index():
    V, F = square()
    F[0] = [0, 1, 1]
    expect_mesh_error(V, F, "face 0 is degenerate: vertex 1 is repeated")


def test_degenerate_face_zero_area():
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2]], dtype=np.int32)
    expect_mesh_error(V, F, "face 0 is degenerate: zero area")


def test_degenerate_tolerance_argument():
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1e-6, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2]], dtype=np.int32)
    dn.validate_mesh(V, F)
    with pytest.raises(dn.MeshError, match="face 0 is degenerate"):
        dn.validate_mesh(V, F, degenerate_tolerance=1e-3)


def test_non_manifold_edge():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], dtype=np.float64)
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], dtype=np.int32)
    expect_mesh_error(V, F, r"non-manifold edge \(0, 1\) is shared by 3 faces \(0, 1, 2\)")


def test_inconsistent_orientation():
    V, F = square()
    F[1] = [0, 3, 2]
    expect_mesh_error(V, F, "faces 0 and 1 have inconsistent orientation")


def test_non_manifold_vertex():
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0, 2, 0], [1, 2, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2], [2, 4, 3]], dtype=np.int32)
    expect_mesh_error(V, F, "non-manifold vertex 2: its faces form 2 separate fans")


def test_loose_vertices_allowed():
    V, F = square()
    dn.validate_mesh(np.vstack([V, [[5.0, 5.0, 5.0]]]), F)


# --- array checks at the boundary --------------------------------------------

@pytest.mark.parametrize("function", [
    dn.validate_mesh, dn.cotan_laplacian, dn.bilaplacian, dn.mixed_voronoi_areas,
    dn.vertex_normals, dn.face_normals, dn.TriangleMesh,
])
def test_wrong_face_dtype_is_a_value_error(function):
    V, F = square()
    with pytest.raises(ValueError, match=r"F must be a C-contiguous int32 array of shape \(n, 3\); "
                                         r"got an array of dtype int64 and shape \(2, 3\)"):
        function(V, F.astype(np.int64))


def test_wrong_vertex_dtype():
    V, F = square()
    with pytest.raises(ValueError, match=r"V must be a C-contiguous float64 .* dtype float32"):
        dn.cotan_laplacian(V.astype(np.float32), F)


def test_wrong_shapes():
    V, F = square()
    with pytest.raises(ValueError, match=r"got an array of dtype float64 and shape \(4, 2\)"):
        dn.validate_mesh(np.ascontiguousarray(V[:, :2]), F)
    with pytest.raises(ValueError, match=r"got an array of dtype float64 and shape \(12,\)"):
        dn.validate_mesh(V.ravel(), F)
    with pytest.raises(ValueError, match=r"F must be .* got an array of dtype int32 and shape \(2, 4\)"):
        dn.mixed_voronoi_areas(V, np.zeros((2, 4), dtype=np.int32))


def test_wrong_order_and_non_arrays():
    V, F = square()
    with pytest.raises(ValueError, match="not C-contiguous"):
        dn.vertex_normals(np.asfortranarray(V), F)
    with pytest.raises(ValueError, match="not C-contiguous"):
        dn.vertex_normals(V, np.asfortranarray(F))
    with pytest.raises(ValueError, match="got an object of type list"):
        dn.face_normals(V.tolist(), F)


def test_arrays_are_accepted_without_copy_even_read_only():
    V, F = square()
    V.setflags(write=False)
    F.setflags(write=False)
    assert dn.mixed_voronoi_areas(V, F).shape == (4,)


def test_other_argument_type_error():
    with pytest.raises(TypeError):
        dn.validate_mesh(*square(), degenerate_tolerance="tiny")


def test_primitive_argument_errors():
    with pytest.raises(ValueError):
        dn.grid_mesh(0, 2)
    with pytest.raises(ValueError):
        dn.icosphere(-1)
    with pytest.raises(ValueError):
        dn.uv_sphere(2, 4)


# --- Laplacian, areas, bilaplacian -----------------------------------------------

def test_cotan_laplacian_properties():
    V, F = dn.icosphere(2)
    rows, cols, values, shape = dn.cotan_laplacian(V, F)
    assert shape == (len(V), len(V))
    assert len(set(zip(rows.tolist(), cols.tolist()))) == len(rows)  # unique entries
    L = dense((rows, cols, values, shape))
    np.testing.assert_array_equal(L, L.T)
    np.testing.assert_allclose(L.sum(axis=1), 0.0, atol=1e-12)
    assert np.linalg.eigvalsh(L).max() < 1e-10  # negative semi-definite


def test_cotan_laplacian_square_by_hand():
    # Right isosceles triangles: every 45-degree angle has cot 1, right angles 0.
    L = dense(dn.cotan_laplacian(*square()))
    expected = np.array([[-1.0, 0.5, 0.0, 0.5],
                         [0.5, -1.0, 0.5, 0.0],
                         [0.0, 0.5, -1.0, 0.5],
                         [0.5, 0.0, 0.5, -1.0]])
    np.testing.assert_allclose(L, expected, atol=1e-15)


def test_linear_function_is_harmonic_on_interior_of_grid():
    nx, ny = 6, 4
    V, F = dn.grid_mesh(nx, ny, 3.0, 2.0)
    x = 2.0 * V[:, 0] - 5.0 * V[:, 1] + 1.0
    Lx = dense(dn.cotan_laplacian(V, F)) @ x
    interior = [i + j * (nx + 1) for j in range(1, ny) for i in range(1, nx)]
    np.testing.assert_allclose(Lx[interior], 0.0, atol=1e-12)
    assert np.abs(np.delete(Lx, interior)).max() > 0.1


def test_mixed_voronoi_areas():
    V = np.array([[0, 0, 0], [4, 0, 0], [1, 1, 0]], dtype=np.float64)  # obtuse at 2
    F = np.array([[0, 1, 2]], dtype=np.int32)
    np.testing.assert_allclose(dn.mixed_voronoi_areas(V, F), [0.5, 0.5, 1.0], rtol=1e-15)
    V, F = dn.uv_sphere(16, 9)
    A = dn.mixed_voronoi_areas(V, F)
    assert A.shape == (len(V),) and A.dtype == np.float64
    cross = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    assert math.isclose(A.sum(), 0.5 * np.linalg.norm(cross, axis=1).sum(), rel_tol=1e-12)


def test_bilaplacian_is_lt_minv_l():
    V, F = dn.grid_mesh(4, 3)
    L = dense(dn.cotan_laplacian(V, F))
    A = dn.mixed_voronoi_areas(V, F)
    B = dense(dn.bilaplacian(V, F))
    np.testing.assert_allclose(B, L.T @ np.diag(1.0 / A) @ L, atol=1e-12)
    np.testing.assert_array_equal(B, B.T)


def test_loose_vertex_has_zero_area_and_finite_bilaplacian():
    V, F = square()
    V = np.vstack([V, [[3.0, 3.0, 3.0]]])
    assert dn.mixed_voronoi_areas(V, F)[4] == 0.0
    B = dense(dn.bilaplacian(V, F))
    assert np.isfinite(B).all() and not B[4].any()


def test_laplacian_index_error_is_mesh_error():
    V, F = square()
    F[0, 0] = 10
    with pytest.raises(dn.MeshError, match="out of range"):
        dn.cotan_laplacian(V, F)


# --- normals and primitives --------------------------------------------------

def test_icosphere_normals_are_positions():
    V, F = dn.icosphere(3)
    assert V.shape == (10 * 4**3 + 2, 3) and F.shape == (20 * 4**3, 3)
    assert V.dtype == np.float64 and F.dtype == np.int32
    N = dn.vertex_normals(V, F)
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, rtol=1e-14)
    assert (np.einsum("ij,ij->i", N, V) > 0.9999).all()
    FN = dn.face_normals(V, F)
    centroids = V[F].mean(axis=1)
    assert (np.einsum("ij,ij->i", FN, centroids) > 0).all()


def test_grid_normals_and_layout():
    V, F = dn.grid_mesh(3, 2, 1.5, 1.0)
    assert V.shape == (12, 3) and F.shape == (12, 3)
    np.testing.assert_array_equal(V[1 + 1 * 4], [0.5, 0.5, 0.0])
    np.testing.assert_array_equal(dn.face_normals(V, F), np.tile([0.0, 0.0, 1.0], (12, 1)))
    np.testing.assert_array_equal(dn.vertex_normals(V, F), np.tile([0.0, 0.0, 1.0], (12, 1)))


def test_loose_vertex_normal_is_zero():
    V, F = square()
    V = np.vstack([V, [[3.0, 3.0, 3.0]]])
    np.testing.assert_array_equal(dn.vertex_normals(V, F)[4], [0.0, 0.0, 0.0])


def test_triangle_mesh_connectivity():
    mesh = dn.TriangleMesh(*dn.grid_mesh(2, 2))
    assert (mesh.num_vertices, mesh.num_faces, mesh.num_edges) == (9, 8, 16)
    assert mesh.boundary_loops() == [[0, 1, 2, 5, 8, 7, 6, 3]]
    assert mesh.boundary_vertices() == [0, 1, 2, 3, 5, 6, 7, 8]
    assert mesh.vertex_one_ring(0) == [1, 4, 3]
    assert not mesh.is_boundary_vertex(4)
    E = mesh.edges()
    assert E.shape == (16, 2) and (E[:, 0] < E[:, 1]).all()
    A = mesh.face_adjacency()
    assert A.shape == (8, 3) and (A == -1).sum() == 8  # 8 boundary edges
    with pytest.raises(IndexError):
        mesh.vertex_one_ring(9)
