"""bridge/triangles.py: index maps between Blender's loops and triangle arrays."""

import numpy as np
import pytest


def test_as_arrays_fix_dtype_and_layout(triangles):
    V = triangles.as_vertices(np.zeros((4, 3), dtype=np.float32))
    F = triangles.as_faces(np.zeros((2, 3), dtype=np.int64))
    assert V.dtype == np.float64 and V.flags.c_contiguous
    assert F.dtype == np.int32 and F.flags.c_contiguous
    with pytest.raises(ValueError, match=r"\(n, 3\), got \(4, 2\)"):
        triangles.as_vertices(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"\(m, 3\), got \(6,\)"):
        triangles.as_faces(np.zeros(6))



def test_compact_drops_unused_vertices(triangles):
    F = np.array([[0, 2, 4], [4, 2, 5]], dtype=np.int32)
    used, Fc = triangles.compact(F, 7)
    assert used.tolist() == [0, 2, 4, 5]
    assert Fc.dtype == np.int32
    assert Fc.tolist() == [[0, 1, 2], [2, 1, 3]]
    assert np.array_equal(used[Fc], F)
    full = triangles.scatter(np.array([1.0, 2.0, 3.0, 4.0]), used, 7, fill=-1.0)
    assert full.tolist() == [1.0, -1.0, 2.0, -1.0, 3.0, 4.0, -1.0]
    rows = triangles.scatter(np.ones((4, 3)), used, 7)
    assert rows.shape == (7, 3) and rows[1].tolist() == [0.0, 0.0, 0.0]


def test_boundary_vertices(triangles):
    # A square split in two: every vertex is on the boundary.
    F = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
    assert triangles.boundary_vertices(F, 5).tolist() == [True, True, True, True, False]
    # A closed tetrahedron has none.
    T = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]], dtype=np.int32)
    assert not triangles.boundary_vertices(T, 4).any()


def test_corner_values_to_loops(triangles):
    # A quad (loops 0-3) split into triangles (0, 1, 2) and (0, 2, 3).
    triangle_loops = np.array([[0, 1, 2], [0, 2, 3]])
    corner_uv = np.stack([triangle_loops * 1.0, triangle_loops * 10.0], axis=2)
    per_loop = triangles.corner_values_to_loops(triangle_loops, corner_uv, 5, fill=-1.0)
    assert per_loop.tolist() == [[0, 0], [1, 10], [2, 20], [3, 30], [-1, -1]]
    with pytest.raises(ValueError, match="do not match"):
        triangles.corner_values_to_loops(triangle_loops, corner_uv[:1], 5)


def test_vertex_values_to_loops(triangles):
    loop_vertices = np.array([2, 0, 1, 2])
    values = np.array([[0.0, 0.1], [1.0, 1.1], [2.0, 2.1]])
    assert triangles.vertex_values_to_loops(loop_vertices, values).tolist() == [
        [2.0, 2.1], [0.0, 0.1], [1.0, 1.1], [2.0, 2.1]
    ]


def _cube():
    V = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]  # outward
    return V, quads


def _triangles_of(quads):
    return np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], dtype=np.int32)


def test_capped_volume_closes_holes_with_fans(triangles):
    V, quads = _cube()
    closed = _triangles_of(quads)
    assert triangles.capped_volume(V, closed) == pytest.approx((1.0, 0.0))
    assert triangles.signed_volume(V, closed) == pytest.approx(1.0)
    # Without its top (z = 1) the cube is open; the fan over the hole closes it exactly.
    open_top = _triangles_of([q for q in quads if q != (1, 5, 7, 3)])
    assert triangles.signed_volume(V, open_top) != pytest.approx(1.0)
    volume, holes = triangles.capped_volume(V, open_top)
    assert volume == pytest.approx(1.0) and holes == pytest.approx(1.0 / 5.0)
    volume, holes = triangles.capped_volume(V, np.ascontiguousarray(open_top[:, ::-1]))
    assert volume == pytest.approx(-1.0) and holes == pytest.approx(1.0 / 5.0)
    # Two holes, top and bottom: a tube; each loop gets its own fan.
    tube = _triangles_of([q for q in quads if q not in ((1, 5, 7, 3), (0, 2, 6, 4))])
    assert triangles.capped_volume(V, tube) == pytest.approx((1.0, 2.0 / 4.0))
