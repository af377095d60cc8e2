"""Regression tests for bad input at the native boundary, one per case of
the robustness audit: each was a crash, a NaN result or an error that
named nothing, and is now the error docs/architecture.md promises
(MeshError naming the element for mesh problems, ValueError for arrays).

The random search that found them runs on in test_fuzz.py.
"""
import numpy as np
import pytest

import depict_native as dn

tx, sh = dn.texture, dn.shading


def square():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    F = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    return V, F


# patch_topology(F) with any negative vertex index segfaulted or aborted
# with "double free or corruption".
@pytest.mark.parametrize("bad", [-1, -3, -(2 ** 31)])
def test_patch_topology_negative_index_is_a_mesh_error(bad):
    _, F = dn.grid_mesh(3, 3)
    F = F.copy()
    F[4, 1] = bad
    with pytest.raises(dn.MeshError, match=f"face 4 references vertex {bad}"):
        tx.patch_topology(F)


def test_mesh_errors_name_their_kind():
    V, F = dn.grid_mesh(3, 3)
    bad = F.copy()
    bad[4, 1] = len(V)
    with pytest.raises(dn.MeshError) as error:
        dn.validate_mesh(V, bad)
    assert error.value.kind == "index_out_of_range"
    V = V.copy()
    V[2, 0] = np.nan
    with pytest.raises(dn.MeshError) as error:
        dn.validate_mesh(V, F)
    assert error.value.kind == "non_finite_vertex"
    assert issubclass(dn.FactorizationError, RuntimeError)


def test_patch_topology_huge_index_counts_like_a_small_one():
    _, F = dn.grid_mesh(3, 3)
    spread = F.copy()
    spread[spread == F.max()] = 2 ** 31 - 1
    a, b = tx.patch_topology(F), tx.patch_topology(spread)
    assert (b.vertices, b.edges, b.faces, b.boundary_loops, b.is_disk) == (a.vertices, a.edges, a.faces, 1, True)


# cotan_laplacian, bilaplacian and mixed_voronoi_areas returned NaN for a
# NaN vertex ...
@pytest.mark.parametrize("fn", [dn.cotan_laplacian, dn.bilaplacian, dn.mixed_voronoi_areas,
                                dn.vertex_normals, dn.face_normals])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_nonfinite_vertex_is_a_mesh_error_naming_it(fn, value):
    V, F = square()
    V[2, 1] = value
    with pytest.raises(dn.MeshError, match="vertex 2 has a non-finite coordinate"):
        fn(V, F)


# ... and accepted a face with a repeated vertex.
@pytest.mark.parametrize("fn", [dn.cotan_laplacian, dn.bilaplacian, dn.mixed_voronoi_areas,
                                dn.vertex_normals, dn.face_normals])
def test_face_with_a_repeated_vertex_is_a_mesh_error_naming_it(fn):
    V, F = square()
    F[1] = [3, 0, 3]
    with pytest.raises(dn.MeshError, match="face 1 is degenerate: vertex 3 is repeated"):
        fn(V, F)


# ShadingEditor raised a plain ValueError that named no vertex.
def test_shading_editor_nan_vertex_is_a_mesh_error_naming_it():
    V, F = dn.grid_mesh(4, 4)
    V = V.copy()
    V[6, 2] = np.nan
    with pytest.raises(dn.MeshError, match="vertex 6 has a non-finite coordinate"):
        sh.ShadingEditor(V, F)
    editor = sh.ShadingEditor(*dn.grid_mesh(4, 4))
    with pytest.raises(dn.MeshError, match="vertex 6 has a non-finite coordinate"):
        editor.set_mesh(V, F)


def test_shading_editor_index_out_of_range_is_a_mesh_error_naming_the_face():
    V, F = dn.grid_mesh(4, 4)
    F = F.copy()
    F[5, 0] = len(V)
    with pytest.raises(dn.MeshError, match=f"face 5 references vertex {len(V)}, out of range"):
        sh.ShadingEditor(V, F)


# free_boundary_parameterization returned NaN UVs for a "boundary" that is
# not a boundary loop.
def _patch():
    V, F = dn.grid_mesh(5, 5)
    V = V.copy()
    V[:, 2] = 0.3 * (V[:, 0] - 0.5) ** 2
    mesh = dn.TriangleMesh(np.ascontiguousarray(V), F)
    return tx.extract_patch(mesh, list(range(len(F))))


def _not_loops(patch):
    loop = patch.boundary.tolist()
    interior = sorted(set(range(patch.num_vertices)) - set(loop))
    return {
        "interior vertex": loop[:3] + [interior[0]] + loop[4:],
        "reversed": loop[::-1],
        "one short": loop[:-1],
        "three vertices": loop[:3],
        "repeated vertex": loop[:4] + [loop[3]] + loop[5:],
        "every vertex": list(range(patch.num_vertices)),
        "interior only": interior,
    }


@pytest.mark.parametrize("case", list(_not_loops(_patch())))
def test_free_boundary_parameterization_rejects_a_list_that_is_not_the_loop(case):
    patch = _patch()
    with pytest.raises(tx.TextureError) as err:
        uv = tx.free_boundary_parameterization(patch.V, patch.F, _not_loops(patch)[case])
        pytest.fail(f"accepted; finite: {np.isfinite(uv).all()}")
    assert err.value.kind == "invalid_argument"


def test_free_boundary_parameterization_accepts_the_loop_from_any_start():
    patch = _patch()
    loop = patch.boundary.tolist()
    uv = tx.free_boundary_parameterization(patch.V, patch.F, loop[5:] + loop[:5])
    assert np.isfinite(uv).all() and tx.count_flipped_triangles(patch.F, uv) == 0


# A polygon with collinear corners (Dissolve Faces leaves them) was
# triangulated with zero-area triangles that validate_mesh refused as
# "face N is degenerate"; triangulate_polygons clips it without them.
def test_triangulate_polygons_clips_collinear_corners_without_zero_area():
    xs = np.arange(5.0)
    outline = ([(x, 0.0) for x in xs] + [(4.0, 0.5)] + [(x, 1.0) for x in xs[::-1]] + [(0.0, 0.5)])
    V = np.array([(x, y, 0.0) for x, y in outline])
    corners = np.arange(len(V), dtype=np.int32)
    T = dn.triangulate_polygons(V, corners, np.array([len(V)], np.int32))
    assert T.shape == (len(V) - 2, 3) and T.dtype == np.int32
    cross = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    assert np.all(cross[:, 2] > 0.0) and cross[:, 2].sum() / 2 == pytest.approx(4.0, rel=1e-12)
    dn.validate_mesh(V, T)


def test_triangulate_polygons_refuses_bad_input():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    corners = np.arange(4, dtype=np.int32)
    with pytest.raises(ValueError, match="polygon 0 has 2 corners"):
        dn.triangulate_polygons(V, corners[:2], np.array([2], np.int32))
    with pytest.raises(ValueError, match="add up to 3 corners, but 4"):
        dn.triangulate_polygons(V, corners, np.array([3], np.int32))
    with pytest.raises(dn.MeshError, match="references vertex 9"):
        dn.triangulate_polygons(V, np.array([0, 1, 9, 3], np.int32), np.array([4], np.int32))
    V[2, 0] = np.inf
    with pytest.raises(dn.MeshError, match="vertex 2 has a non-finite coordinate"):
        dn.triangulate_polygons(V, corners, np.array([4], np.int32))
    with pytest.raises(ValueError, match="corners must be a C-contiguous int32"):
        dn.triangulate_polygons(V, corners.astype(np.int64), np.array([4], np.int32))


def test_degenerate_faces_marks_what_validation_refuses_and_leaves_non_finite_corners_to_it():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [1e5, 1, 0], [np.nan, 0, 0]])
    F = np.array([[0, 1, 2],    # a good triangle
                  [0, 1, 3],    # three collinear corners: zero area
                  [0, 1, 1],    # a repeated corner
                  [0, 3, 4],    # 2 area / longest^2 = 2e-10: thin, but above the tolerance
                  [0, 1, 5]],   # a NaN corner: validation names the vertex
                 dtype=np.int32)
    assert dn.degenerate_faces(V, F).tolist() == [False, True, True, False, False]
    with pytest.raises(dn.MeshError, match="face 1 is degenerate"):
        dn.validate_mesh(V[:5], F[:4])
    with pytest.raises(dn.MeshError, match="references vertex 7"):
        dn.degenerate_faces(V, np.array([[0, 1, 7]], np.int32))
