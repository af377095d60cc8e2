"""Tests of the TriangleBvh bindings (native/python/bind_solver.cpp).

Every query is checked against a NumPy brute-force ray/triangle test over
all faces (Cramer's rule on the 3 x 3 system origin + t d = a + u (b - a) +
v (c - a)), written independently of the C++ code.
"""
import numpy as np
import pytest

import depict_native as dn


def brute_force_ray(V, F, origin, direction, t_min=0.0, t_max=np.inf):
    """(face, barycentric, t) of the closest hit, or None, for all faces at once."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e1, e2 = b - a, c - a
    p = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = origin - a
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = (q @ direction) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
    ok = (np.abs(det) > 1e-14) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= t_min) & (t <= t_max)
    if not ok.any():
        return None
    f = int(np.flatnonzero(ok)[np.argmin(t[ok])])
    return f, np.array([1.0 - u[f] - v[f], u[f], v[f]]), float(t[f])


def brute_force_closest(V, F, p, samples=40):
    """Smallest distance from p to a dense barycentric sampling of every face."""
    i, j = np.meshgrid(np.arange(samples + 1), np.arange(samples + 1))
    keep = i + j <= samples
    w1, w2 = i[keep] / samples, j[keep] / samples
    w = np.stack([1 - w1 - w2, w1, w2], axis=1)                 # (s, 3)
    points = np.einsum("sk,fkd->fsd", w, V[F])                   # (m, s, 3)
    return float(np.sqrt(((points - p) ** 2).sum(axis=2)).min())


@pytest.fixture(scope="module")
def sphere():
    V, F = dn.icosphere(2)
    return V, F, dn.TriangleBvh(V, F)


def random_rays(count, seed):
    rng = np.random.default_rng(seed)
    origins = rng.normal(size=(count, 3))
    origins *= 3.0 / np.linalg.norm(origins, axis=1, keepdims=True)
    targets = rng.uniform(-1.3, 1.3, size=(count, 3))
    return origins, targets - origins


def test_properties_and_repr(sphere):
    V, F, bvh = sphere
    assert bvh.num_faces == len(F) == 320
    assert bvh.num_vertices == len(V)
    assert bvh.num_nodes >= 1 and bvh.depth >= 1
    assert "TriangleBvh faces=320" in repr(bvh)


def test_intersect_matches_brute_force(sphere):
    V, F, bvh = sphere
    origins, directions = random_rays(500, 1)
    hits = 0
    for o, d in zip(origins, directions):
        got, want = bvh.intersect(o, d), brute_force_ray(V, F, o, d)
        assert (got is None) == (want is None)
        if got is None:
            continue
        hits += 1
        face, w, t = got
        assert isinstance(face, int) and w.shape == (3,) and w.dtype == np.float64
        assert t == pytest.approx(want[2], rel=1e-12)
        point = w @ V[F[face]]
        assert np.allclose(point, o + t * d, atol=1e-12)
        if face == want[0]:
            assert np.allclose(w, want[1], atol=1e-9)
        else:  # on a shared edge: the same point from a neighbouring face
            assert np.allclose(point, want[1] @ V[F[want[0]]], atol=1e-9)
    assert 150 < hits < 500


def test_intersect_many_matches_intersect(sphere):
    V, F, bvh = sphere
    origins, directions = random_rays(300, 2)
    directions[::5] = origins[::5]  # pointing away: misses
    face, bary, t = bvh.intersect_many(origins, directions)
    assert face.dtype == np.int32 and face.shape == (300,)
    assert bary.dtype == np.float64 and bary.shape == (300, 3)
    assert t.dtype == np.float64 and t.shape == (300,)
    for r in range(300):
        one = bvh.intersect(origins[r], directions[r])
        if one is None:
            assert face[r] == -1 and t[r] == np.inf and not bary[r].any()
        else:
            assert face[r] == one[0] and t[r] == one[2] and np.array_equal(bary[r], one[1])
    assert (face[::5] == -1).all()
    empty = bvh.intersect_many(np.zeros((0, 3)), np.zeros((0, 3)))
    assert [a.shape[0] for a in empty] == [0, 0, 0]


def test_ray_range_misses_and_parallel_rays():
    V, F = dn.grid_mesh(4, 4)
    bvh = dn.TriangleBvh(V, F)
    down = [0.0, 0.0, -1.0]
    face, w, t = bvh.intersect([0.3, 0.6, 1.0], down)  # lists convert
    assert t == pytest.approx(1.0)
    assert np.allclose(w @ V[F[face]], [0.3, 0.6, 0.0])
    assert bvh.intersect([0.3, 0.6, 1.0], down, t_max=0.5) is None
    assert bvh.intersect([0.3, 0.6, 1.0], down, t_min=1.5) is None
    assert bvh.intersect([0.3, 0.6, 1.0], [0, 0, 1]) is None        # pointing away
    assert bvh.intersect([-1.0, 0.5, 0.0], [1, 0, 0]) is None       # in the plane
    assert bvh.intersect([-1.0, 0.5, 0.2], [1, 0, 0]) is None       # parallel above
    # Through every grid vertex (shared by up to six faces): never falls through.
    for v in V:
        origin = v + [-0.01, 0.02, 1.0]
        hit = bvh.intersect(origin, v - origin)
        assert hit is not None and hit[2] == pytest.approx(1.0)


def test_closest_point_against_sampling():
    V, F = dn.icosphere(1)
    bvh = dn.TriangleBvh(V, F)
    rng = np.random.default_rng(3)
    for p in rng.uniform(-1.5, 1.5, size=(40, 3)):
        face, w, point, distance = bvh.closest_point(p)
        assert w.shape == (3,) and point.shape == (3,)
        assert w.min() >= 0 and w.sum() == pytest.approx(1.0)
        assert np.allclose(point, w @ V[F[face]], atol=1e-14)
        assert distance == pytest.approx(np.linalg.norm(point - p), abs=1e-14)
        sampled = brute_force_closest(V, F, p)
        assert distance <= sampled + 1e-12
        assert distance >= sampled - 0.02  # the sampling is that fine
    assert bvh.closest_point([0.0, 0.0, 3.0], max_distance=1.0) is None
    assert bvh.closest_point((0, 0, 3), max_distance=2.5)[3] == pytest.approx(2.0)


def test_refit_follows_moved_vertices():
    V, F = dn.icosphere(2)
    bvh = dn.TriangleBvh(V, F)
    moved = np.ascontiguousarray(V * [2.0, 1.0, 0.5] + [0.5, 0.0, 0.0])
    bvh.refit(moved)
    origins, directions = random_rays(200, 4)
    origins *= 1.5
    for o, d in zip(origins, directions):
        got, want = bvh.intersect(o, d), brute_force_ray(moved, F, o, d)
        assert (got is None) == (want is None)
        if got is not None:
            assert got[2] == pytest.approx(want[2], rel=1e-12)
    with pytest.raises(ValueError, match="10 rows"):
        bvh.refit(moved[:10].copy())


# --- validation at the boundary ---------------------------------------------

def test_rejects_wrong_arrays_with_value_errors():
    V, F = dn.icosphere(0)
    with pytest.raises(ValueError, match=r"F must be a C-contiguous int32 array of shape \(n, 3\); got .*int64"):
        dn.TriangleBvh(V, F.astype(np.int64))
    with pytest.raises(ValueError, match=r"V must .*float64.*got .*float32.*\(12, 3\)"):
        dn.TriangleBvh(V.astype(np.float32), F)
    with pytest.raises(ValueError, match=r"shape \(12, 2\)"):
        dn.TriangleBvh(np.ascontiguousarray(V[:, :2]), F)
    with pytest.raises(ValueError, match="not C-contiguous"):
        dn.TriangleBvh(np.asfortranarray(V), F)
    with pytest.raises(ValueError, match="got .*list"):
        dn.TriangleBvh(V.tolist(), F)
    bad = F.copy()
    bad[0, 0] = 99
    with pytest.raises(ValueError, match=r"F\(0, 0\) = 99"):
        dn.TriangleBvh(V, bad)
    nan = V.copy()
    nan[1, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        dn.TriangleBvh(nan, F)

    bvh = dn.TriangleBvh(V, F)
    with pytest.raises(ValueError, match=r"origin must be 3 floats \(shape \(3,\)\); got .*float64.*\(2,\)"):
        bvh.intersect(np.zeros(2), np.ones(3))
    with pytest.raises(ValueError, match="direction must be 3 floats"):
        bvh.intersect(np.zeros(3), np.ones((3, 1)))
    with pytest.raises(ValueError, match="p must be 3 floats"):
        bvh.closest_point("abc")
    with pytest.raises(ValueError, match=r"origins must .*; got .*\(4, 2\)"):
        bvh.intersect_many(np.zeros((4, 2)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="directions must .* int64"):
        bvh.intersect_many(np.zeros((4, 3)), np.zeros((4, 3), dtype=np.int64))
    with pytest.raises(ValueError, match="4 origins but 3 directions"):
        bvh.intersect_many(np.zeros((4, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="V must"):
        bvh.refit(V.astype(np.float32))
    with pytest.raises(TypeError):
        bvh.intersect_many(np.zeros((4, 3)), np.zeros((4, 3)), t_min="x")
