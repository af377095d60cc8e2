"""Tests of the depict_native.texture bindings (native/python/bind_texture.cpp).

Run by CTest as ``python.bindings`` with PYTHONPATH=build/python. The
algorithms are tested by the GoogleTests in native/tests/texture; these check
the Python path end to end (placement -> session -> deformation), the dtype
and shape checks at the boundary, in-place airbrush editing, and that bad
input raises TextureError (a ValueError) with its kind.
"""
import numpy as np
import pytest

import depict_native as dn

tx = dn.texture


def curved_grid(n=20):
    V, F = dn.grid_mesh(n, n, 2.0, 2.0)
    V = V.copy()
    V[:, :2] -= 1.0
    V[:, 2] = 0.35 * (V[:, 0] ** 2 + V[:, 1] ** 2)
    return np.ascontiguousarray(V), F


def point_above(V, F, x, y):
    """(face, barycentric) of the height-field surface above (x, y)."""
    for f, (a, b, c) in enumerate(F):
        T = np.column_stack([V[b, :2] - V[a, :2], V[c, :2] - V[a, :2]])
        s, t = np.linalg.solve(T, np.array([x, y]) - V[a, :2])
        w = np.array([1.0 - s - t, s, t])
        if w.min() >= -1e-12:
            w = np.clip(w, 0.0, None)
            return f, w / w.sum()
    raise AssertionError("no face above the point")


@pytest.fixture(scope="module")
def placed():
    V, F = curved_grid()
    mesh = dn.TriangleMesh(V, F)
    face, bary = point_above(V, F, 0.0, 0.0)
    placement = tx.place_texture(mesh, face, bary, height=0.8, aspect=1.25, up=np.array([0.0, 1.0, 0.0]))
    return V, F, mesh, placement


def test_place_texture_centres_the_image(placed):
    V, F, _, p = placed
    assert p.texture_inside
    assert p.uv.dtype == np.float64 and p.uv.shape == (p.patch.num_vertices, 2)
    assert tx.count_flipped_triangles(p.patch.F, p.uv) == 0
    face, bary = point_above(V, F, 0.0, 0.0)
    session = tx.DeformationSession(p.patch, p.uv)
    np.testing.assert_allclose(session.uv_at(face, bary), [0.5, 0.5], atol=1e-12)
    assert tx.texture_inside_patch(p.patch, p.uv)


def test_drag_pin_spring_back_and_plastic(placed):
    V, F, _, p = placed
    s = tx.DeformationSession(p.patch, p.uv)
    rest = s.uv()
    f0, b0 = point_above(V, F, 0.1, 0.05)
    cid = s.add_constraint(f0, b0)  # grab
    grabbed = s.constraints()[0]["texture_point"]
    f1, b1 = point_above(V, F, 0.2, 0.1)
    s.move_constraint(cid, f1, b1)
    np.testing.assert_allclose(s.uv_at(f1, b1), grabbed, atol=1e-9)
    assert s.residual() <= 1e-9
    assert s.factorizations == 1  # dragging never refactors
    s.pin(cid)
    assert s.constraints()[0]["kind"] == tx.ConstraintKind.PUSHPIN
    deformed = s.uv()
    s.remove_constraint(cid)
    np.testing.assert_allclose(s.uv(), rest, atol=1e-12)  # spring back
    cid = s.add_constraint(f0, b0)
    s.move_constraint(cid, f1, b1)
    s.release(cid)
    s.make_plastic()
    np.testing.assert_array_equal(s.uv(), deformed)
    assert s.num_constraints == 0 and s.metric == tx.RestMetric.TEXTURE


def test_column_cache_controls_never_change_the_result(placed):
    V, F, _, p = placed
    s = tx.DeformationSession(p.patch, p.uv)
    assert s.column_cache_budget == 64 << 20
    cid = s.add_constraint(*point_above(V, F, 0.1, 0.05))
    path = [point_above(V, F, 0.1 + 0.004 * k, 0.05 - 0.003 * k) for k in range(1, 16)]
    for f, b in path:
        s.move_constraint(cid, f, b)
    dragged = s.uv()
    solves = s.factor_solves
    assert s.column_solves >= len(path) + 1  # one W column per add or move
    # Dragging back along the same points reuses the cached unit columns.
    for f, b in reversed(path[:-1]):
        s.move_constraint(cid, f, b)
    assert s.factor_solves == solves
    s.clear_column_cache()
    s.column_cache_budget = 0
    for f, b in path:
        s.move_constraint(cid, f, b)
    assert s.factor_solves > solves
    np.testing.assert_allclose(s.uv(), dragged, atol=1e-12)
    assert s.residual() <= 1e-9 and s.factorizations == 1


def test_glue_and_radius_wall(placed):
    V, F, _, p = placed
    s = tx.DeformationSession(p.patch, p.uv)
    before = s.uv()
    screen = np.ascontiguousarray(V[:, :2] * 100.0)  # a top view, 100 px per unit
    ring = tx.faces_under_circle(screen, F, np.array([0.0, 0.0]), 25.0)
    assert ring.dtype == np.int32 and ring.size > 0
    gid, absorbed = s.glue(ring.tolist())
    assert absorbed == [] and s.factorizations == 2
    f0, b0 = point_above(V, F, 0.0, 0.0)
    f1, b1 = point_above(V, F, 0.08, 0.0)
    cid = s.add_constraint(f0, b0)
    s.move_constraint(cid, f1, b1)
    local = p.patch.vertices
    outside = np.linalg.norm(screen[local], axis=1) >= 25.0
    assert np.abs(s.uv()[outside] - before[outside]).max() < 1e-12
    assert np.abs(s.uv()[~outside] - before[~outside]).max() > 1e-4
    assert s.glued_mask().dtype == np.bool_
    s.unglue(gid)
    # Two moving constraints in one call; glue restored at given coordinates.
    f2, b2 = point_above(V, F, -0.3, 0.2)
    other = s.add_constraint(f2, b2)
    f3, b3 = point_above(V, F, -0.35, 0.25)
    s.move_constraints([cid, other], [f0, f3], [b0, b3])
    assert s.residual() <= 1e-9
    gid2, _ = s.glue(ring.tolist(), at_uv=s.uv())
    assert gid2 in s.glue_ids()


def test_errors_carry_their_kind(placed):
    V, F, mesh, p = placed
    s = tx.DeformationSession(p.patch, p.uv)
    f0, b0 = point_above(V, F, 0.1, 0.05)
    s.add_constraint(f0, b0)
    with pytest.raises(tx.TextureError) as e:
        s.add_constraint(f0, b0)
    assert e.value.kind == "duplicate_constraint"
    with pytest.raises(ValueError) as e:
        s.add_constraint(f0, b0, texture_point=np.array([0.9, 0.9]))
    assert e.value.kind == "contradictory_constraint"
    with pytest.raises(tx.TextureError) as e:
        s.make_plastic()
    assert e.value.kind == "live_constraints"
    with pytest.raises(tx.TextureError) as e:
        s.remove_constraint(12345)
    assert e.value.kind == "unknown_id"
    outside_faces = sorted(set(range(len(F))) - set(p.patch.faces.tolist()))
    if outside_faces:
        with pytest.raises(tx.TextureError) as e:
            s.add_constraint(outside_faces[0], np.array([1 / 3, 1 / 3, 1 / 3]))
        assert e.value.kind == "pick_outside_patch"
    assert s.num_constraints == 1


def test_not_a_disk():
    V, F = dn.icosphere(2)
    mesh = dn.TriangleMesh(V, F)
    with pytest.raises(tx.TextureError) as e:
        tx.grow_disk_patch(mesh, 0, np.array([1 / 3, 1 / 3, 1 / 3]), 10.0)
    assert e.value.kind == "not_a_disk"
    topo = tx.patch_topology(F)
    assert topo.boundary_loops == 0 and topo.euler_characteristic == 2 and not topo.is_disk


def test_arrays_are_checked_at_the_boundary(placed):
    _, F, _, p = placed
    with pytest.raises(ValueError, match=r"rest_uv must be a C-contiguous float64 array of shape \(n, 2\); got an array of dtype float32"):
        tx.DeformationSession(p.patch, p.uv.astype(np.float32))
    with pytest.raises(ValueError, match="not C-contiguous"):
        tx.DeformationSession(p.patch, np.asfortranarray(p.uv))
    with pytest.raises(ValueError, match=r"F must be a C-contiguous int32 array"):
        tx.count_flipped_triangles(F.astype(np.int64), p.uv)
    with pytest.raises(ValueError, match=r"screen must be"):
        tx.faces_under_circle([[0.0, 0.0]], F, np.zeros(2), 1.0)


def test_airbrush_edits_alpha_in_place():
    h, w = 32, 48
    pixels = np.ones((h, w, 4), np.float32)
    uv_tri = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    screen_tri = np.array([[0.0, 0.0], [480.0, 0.0], [0.0, 320.0]])  # 10 px per texel
    rect = tx.airbrush_dab(pixels, uv_tri, screen_tri, np.array([240.0, 160.0]), 50.0, 0.4)
    x0, y0, x1, y1 = rect
    assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h
    ys, xs = np.mgrid[0:h, 0:w]
    sx, sy = (xs + 0.5) * 10.0, (ys + 0.5) * 10.0
    s = np.hypot(sx - 240.0, sy - 160.0) / 50.0
    expected = np.where(s < 1.0, 1.0 - 0.4 * (1.0 - 1.0 / (2.0 - np.minimum(s, 1.0)) ** 2), 1.0)
    np.testing.assert_allclose(pixels[..., 3], expected, atol=1e-6)
    np.testing.assert_array_equal(pixels[..., :3], 1.0)
    assert tx.airbrush_falloff(0.0) == pytest.approx(0.75)
    with pytest.raises(ValueError, match=r"pixels must be a writeable C-contiguous float32 array"):
        tx.airbrush_dab(pixels.astype(np.float64), uv_tri, screen_tri, np.zeros(2), 5.0, 0.1)
    readonly = pixels.copy()
    readonly.setflags(write=False)
    with pytest.raises(ValueError, match="writeable"):
        tx.airbrush_dab(readonly, uv_tri, screen_tri, np.zeros(2), 5.0, 0.1)


def test_glue_restores_frozen_bending(placed):
    """A session saved after glue at two moments reopens exactly (the add-on's save/reopen path)."""
    V, F, _, p = placed
    s = tx.DeformationSession(p.patch, p.uv)
    f0, b0 = point_above(V, F, 0.1, 0.05)
    cid = s.add_constraint(f0, b0)
    s.move_constraint(cid, *point_above(V, F, 0.18, 0.1))
    first = sorted({point_above(V, F, x, 0.25)[0] for x in np.linspace(-0.3, 0.3, 25)})
    s.glue(first)
    s.move_constraint(cid, *point_above(V, F, 0.05, -0.05))
    second = sorted({point_above(V, F, x, -0.2)[0] for x in np.linspace(-0.3, 0.3, 25)})
    s.glue(second)
    s.release(cid)
    pin = s.constraints()[0]
    frozen = s.frozen_bending()
    assert frozen.dtype == np.float64 and np.abs(frozen).max() > 0.0

    def restore(frozen_bending):
        r = tx.DeformationSession(p.patch, s.rest_uv())
        r.glue(first + second, at_uv=s.uv(), frozen_bending=frozen_bending)
        r.add_constraint(pin["face"], pin["barycentric"], texture_point=pin["texture_point"],
                         kind=tx.ConstraintKind.PUSHPIN)
        return r

    np.testing.assert_allclose(restore(frozen).uv(), s.uv(), atol=1e-10)
    assert np.abs(restore(None).uv() - s.uv()).max() > 1e-7  # refreezing at the final state moves it
    with pytest.raises(ValueError, match="frozen_bending must be"):
        restore(frozen.astype(np.float32))
