"""texture/arrays.py: image units, similarities, patch bookkeeping, brush geometry (no bpy)."""

import math

import numpy as np
import pytest

from conftest import load

arrays = load("texture/arrays.py")


def test_image_units_round_trip():
    uv = np.array([[0.25, 0.5], [1.0, 0.0]])
    X = arrays.to_image_units(uv, 2.0)
    np.testing.assert_array_equal(X, [[0.5, 0.5], [2.0, 0.0]])
    np.testing.assert_array_equal(arrays.from_image_units(X, 2.0), uv)
    assert X.flags.c_contiguous and X.dtype == np.float64


def test_two_point_similarity_maps_both_points_and_is_conformal():
    p1, p2, q1, q2 = (0.1, 0.2), (0.7, -0.3), (1.0, 1.0), (0.2, 1.5)
    S = arrays.Similarity.two_points(p1, p2, q1, q2)
    np.testing.assert_allclose(S.apply(np.array([p1, p2])), [q1, q2], atol=1e-15)
    # Angles and length ratios are kept (a similarity): a right angle stays right.
    a, b, c = S.apply(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    assert np.dot(b - a, c - a) == pytest.approx(0.0, abs=1e-14)
    assert np.linalg.norm(b - a) == pytest.approx(np.linalg.norm(c - a))
    np.testing.assert_allclose(S.inverse().apply(S.apply(np.array([[0.3, 0.9]]))), [[0.3, 0.9]], atol=1e-15)
    D = np.array([[1.0, 0.0]])
    np.testing.assert_allclose(S.apply_linear(D), S.apply(D) - S.apply(np.zeros((1, 2))), atol=1e-15)
    with pytest.raises(ValueError, match="same texture point"):
        arrays.Similarity.two_points(p1, p1, q1, q2)
    with pytest.raises(ValueError, match="texture points coincide"):
        arrays.Similarity.two_points(p1, p2, q1, q1)


def test_image_motion_moves_the_picture_on_the_surface():
    # Translation: the texture point that showed at a surface point shows translate further along.
    S = arrays.image_motion(translate=(0.1, 0.0), aspect=2.0)
    np.testing.assert_allclose(arrays.from_image_units(S.apply(arrays.to_image_units([[0.6, 0.5]], 2.0)), 2.0),
                               [[0.5, 0.5]], atol=1e-15)
    # Rotation by 90 degrees about the pivot: the point right of the pivot goes above it.
    S = arrays.image_motion(rotate=math.pi / 2, pivot=(0.5, 0.5))
    right, above = np.array([[0.75, 0.5]]), np.array([[0.5, 0.75]])
    np.testing.assert_allclose(S.inverse().apply(right), above, atol=1e-15)
    np.testing.assert_allclose(S.apply(np.array([[0.5, 0.5]])), [[0.5, 0.5]], atol=1e-15)  # pivot fixed
    # Scale 2: the picture grows, so texture coordinates shrink toward the pivot.
    S = arrays.image_motion(scale=2.0, pivot=(0.5, 0.5))
    np.testing.assert_allclose(S.apply(np.array([[1.0, 0.5]])), [[0.75, 0.5]], atol=1e-15)
    with pytest.raises(ValueError, match="positive"):
        arrays.image_motion(scale=0.0)


def test_polygon_closure_and_loop_uvs():
    # Two quads, each two triangles: triangle 1 alone closes to its quad (triangles 0, 1).
    triangle_polygons = np.array([0, 0, 1, 1])
    np.testing.assert_array_equal(arrays.polygon_closure([1], triangle_polygons), [0, 1])
    np.testing.assert_array_equal(arrays.polygon_closure([1, 2], triangle_polygons), [0, 1, 2, 3])
    loop_vertex = np.array([0, 1, 4, 3, 1, 2, 5, 4])
    loop_inside = np.array([True] * 4 + [False] * 4)
    patch_vertices = np.array([0, 1, 3, 4])
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    per_loop = arrays.loop_uvs(loop_vertex, loop_inside, patch_vertices, uv)
    assert per_loop.dtype == np.float32
    np.testing.assert_array_equal(per_loop[:4], [[0, 0], [1, 0], [1, 1], [0, 1]])
    assert np.all(per_loop[4:] == arrays.OUTSIDE_UV)
    loops = arrays.patch_loops(loop_vertex, loop_inside, patch_vertices)
    np.testing.assert_array_equal(loops[0], [0, 1, 2, 3])
    np.testing.assert_array_equal(arrays.loop_uvs(loop_vertex, loop_inside, patch_vertices, uv, loops=loops),
                                  per_loop)
    # With a kept buffer only the patch loops are written: the same array comes back, updated.
    buffer = per_loop
    again = arrays.loop_uvs(loop_vertex, loop_inside, patch_vertices, uv + 0.25, loops=loops, out=buffer)
    assert again is buffer
    np.testing.assert_array_equal(again[:4], [[0.25, 0.25], [1.25, 0.25], [1.25, 1.25], [0.25, 1.25]])
    assert np.all(again[4:] == arrays.OUTSIDE_UV)


def test_segment_distances_and_stroke_faces():
    P = np.array([[0.0, 1.0, 0.0], [2.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    d = arrays.segment_distances(P, [[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])
    np.testing.assert_allclose(d, [1.0, 1.0, 1.0, 0.0])
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 0], [6, 5, 0], [5, 6, 0]], dtype=float)
    F = np.array([[0, 1, 2], [3, 4, 5]])
    np.testing.assert_array_equal(arrays.stroke_faces(V, F, [0, 1], [[0.5, -0.2, 0.0], [0.6, -0.3, 0.0]], 0.52),
                                  [0])
    assert arrays.stroke_faces(V, F, [0, 1], [[0.5, -0.2, 0.0]], 0.5).size == 0  # no corner within 0.5
    np.testing.assert_array_equal(arrays.stroke_faces(V, F, [1], [[0.5, -0.2, 0.0]], 1.0), [])


def test_tangent_frame_keeps_lengths_and_orientation():
    corners = np.array([[1.0, 2.0, 3.0], [1.0, 4.0, 3.0], [1.0, 2.0, 6.0]])  # in the plane x = 1
    T = arrays.tangent_frame(corners)
    np.testing.assert_allclose(T[0], [0.0, 0.0])
    np.testing.assert_allclose(np.linalg.norm(T[1]), 2.0)
    np.testing.assert_allclose(np.linalg.norm(T[2]), 3.0)
    cross = T[1, 0] * T[2, 1] - T[1, 1] * T[2, 0]
    assert cross == pytest.approx(6.0)  # counter-clockwise, twice the area
    with pytest.raises(ValueError, match="degenerate"):
        arrays.tangent_frame([[0, 0, 0], [1, 0, 0], [2, 0, 0]])


def test_distance_plane_and_corner_point():
    S = arrays.distance_plane([[3.0, 4.0, 0.0], [0.0, 0.0, 1.0]], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(S, [[5.0, 0.0], [1.0, 0.0]])
    F = np.array([[0, 1, 2], [2, 1, 3]])
    face, w = arrays.corner_point(F, [0, 1], 3)
    assert face == 1 and list(w) == [0.0, 0.0, 1.0]
    with pytest.raises(ValueError, match="not a corner"):
        arrays.corner_point(F, [0], 3)
