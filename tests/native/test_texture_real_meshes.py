"""Texture placement and deformation on real scanned and sculpted meshes.

The meshes come from libcgal-demo (tests/real_data.py). Checks the thesis'
requirement that the texture never folds over (ch.1 §1.3-1.4), where the
linear energies alone fold (Fig. 1.8 shows bending avoiding folds for small
displacements only):
  - random placements (image height 0.1 of the bounding diagonal) have no
    flipped texture triangle, and their angle distortion stays that of LSCM
    wherever LSCM did not fold;
  - large drags (0.35 of the patch size) with pushpins and glue leave no
    flipped triangle after every event and after release, with the
    constraints exact (residual <= 1e-9) unless reported clamped.
"""
import functools

import numpy as np
import pytest

import depict_native as dn
import real_data

tx = dn.texture

pytestmark = pytest.mark.skipif(not real_data.available(), reason="libcgal-demo is not installed")

MESHES = ["human", "bunny", "elephant", "head"]


def load(name):
    V, F = real_data.mesh(name)
    return np.ascontiguousarray(V, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int32)


def surface_point(rng, F):
    w = rng.dirichlet([4.0, 4.0, 4.0])
    return int(rng.integers(len(F))), w


def conformal_distortion(V, F, uv):
    """Per face sigma_max / sigma_min of the map from the 3D triangle to uv."""
    out = np.empty(len(F))
    for f, (a, b, c) in enumerate(F):
        e1, e2 = V[b] - V[a], V[c] - V[a]
        x = e1 / np.linalg.norm(e1)
        n = np.cross(e1, e2)
        y = np.cross(n / np.linalg.norm(n), x)
        P = np.array([[e1 @ x, e2 @ x], [e1 @ y, e2 @ y]])
        U = np.column_stack([uv[b] - uv[a], uv[c] - uv[a]])
        s = np.linalg.svd(U @ np.linalg.inv(P), compute_uv=False)
        out[f] = s[0] / max(s[1], 1e-300)
    return out


def farthest_pins(P):
    """The pins free_boundary_parameterization takes (lscm.h)."""
    B = np.asarray(P.boundary)
    a = B[np.argmax(np.linalg.norm(P.V[B] - P.V[B[0]], axis=1))]
    b = B[np.argmax(np.linalg.norm(P.V[B] - P.V[a], axis=1))]
    return int(a), int(b)


@functools.lru_cache(maxsize=None)
def placements(name, count, seed):
    V, F = load(name)
    mesh = dn.TriangleMesh(V, F)
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    rng = np.random.default_rng(seed)
    done = []
    while len(done) < count:
        face, bary = surface_point(rng, F)
        try:
            p = tx.place_texture(mesh, face, bary, height=0.1 * diagonal)
        except tx.TextureError as e:
            assert e.kind == "not_a_disk", str(e)
            continue
        done.append((face, bary, p))
    return V, F, done


def texture_scale(P, uv):
    """Per face: texture area over surface area, over its median."""
    a, b, c = (uv[P.F[:, k]] for k in range(3))
    texture = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    surface = np.linalg.norm(np.cross(P.V[P.F[:, 1]] - P.V[P.F[:, 0]], P.V[P.F[:, 2]] - P.V[P.F[:, 0]]), axis=1)
    ratio = texture / surface
    return ratio / np.median(ratio)


@pytest.mark.parametrize("name", MESHES)
def test_random_placements_never_fold(name):
    V, F, done = placements(name, 6, seed=13)
    for _, _, p in done:
        assert tx.count_flipped_triangles(p.patch.F, p.uv) == 0
        assert np.isfinite(p.uv).all()


def test_repaired_placement_keeps_lscm_distortion():
    """Where LSCM folds, the repair is the fold-free map nearest to it: away
    from the folds the angle distortion is LSCM's (the same map), and over
    the patch it stays within a few percent of LSCM's."""
    V, F, done = placements("human", 6, seed=13)
    mesh = dn.TriangleMesh(V, F)
    repaired = 0
    for face, bary, p in done:
        P = p.patch
        # LSCM of the grown patch, at the vertices the trimmed one keeps.
        grown = tx.grow_disk_patch(mesh, face, bary, p.radius) if p.trimmed else P
        lscm = tx.lscm(grown.V, grown.F, list(grown.boundary), *farthest_pins(grown))
        lscm = lscm[np.searchsorted(grown.vertices, P.vertices)]
        flips = tx.flipped_triangles(P.F, lscm)
        if len(flips) == 0:
            continue
        repaired += 1
        good = np.setdiff1d(np.arange(P.num_faces), flips)
        ours = conformal_distortion(P.V, P.F, p.param)
        theirs = conformal_distortion(P.V, P.F, lscm)
        assert np.median(ours[good]) <= 1.02 * np.median(theirs[good])
        assert np.mean(np.minimum(ours[good], 10.0)) <= 1.05 * np.mean(np.minimum(theirs[good], 10.0))
    assert repaired > 0, "no placement of this set folds under LSCM: the test checks nothing"


def rest_point(P, uv, target):
    """(mesh face, barycentric) of the patch point whose uv is target."""
    a, b, c = (uv[P.F[:, k]] for k in range(3))
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    s = ((target[0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (target[1] - a[:, 1]) * (c[:, 0] - a[:, 0])) / det
    t = ((b[:, 0] - a[:, 0]) * (target[1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (target[0] - a[:, 0])) / det
    w = np.column_stack([1 - s - t, s, t])
    inside = np.flatnonzero(w.min(1) >= -1e-12)
    if len(inside) == 0:
        return None
    f = inside[0]
    wf = np.clip(w[f], 0.0, None)
    return int(P.faces[f]), wf / wf.sum()


def drag(session, P, rest, start, end, events=8):
    """Grab the texture at rest uv `start`, drag its surface point to `end`."""
    face, bary = rest_point(P, rest, start)
    cid = session.add_constraint(face, bary)
    report = session.fold_report()
    for k in range(1, events + 1):
        point = rest_point(P, rest, start + (end - start) * k / events)
        try:
            session.move_constraint(cid, *point)
        except tx.TextureError as e:  # the tool refuses a move into glue, onto the boundary or a pin
            assert e.kind in ("constraint_inside_glue", "constraint_on_boundary", "too_many_constraints",
                              "contradictory_constraint"), str(e)
            break
        assert len(session.flipped_faces()) == 0
        assert session.residual() <= 1e-9
        report = session.fold_report()
        for c in session.constraints():
            if not c["clamped"]:
                np.testing.assert_allclose(session.uv_at(c["face"], c["barycentric"]), c["texture_point"], atol=1e-9)
    session.release(cid)
    assert len(session.flipped_faces()) == 0
    assert session.residual() <= 1e-9
    return report


@pytest.mark.parametrize("name,pins,glue", [("head", 0, False), ("elephant", 4, True), ("head", 8, False)])
def test_large_drags_never_fold(name, pins, glue):
    V, F, done = placements(name, 2, seed=7)
    rng = np.random.default_rng(1)
    folded_linear = 0
    for _, _, p in done:
        P = p.patch
        session = tx.DeformationSession(P, p.uv)
        rest = session.uv()
        boundary = rest[P.boundary]
        centre = rest.mean(0)
        size = (boundary.max(0) - boundary.min(0)).max()
        inner = [v for v in range(P.num_vertices) if np.linalg.norm(rest[v] - centre) < 0.25 * size
                 and v not in set(P.boundary)]
        for v in rng.choice(inner, size=pins, replace=False):
            face, bary = rest_point(P, rest, rest[v] + 1e-9)
            try:
                session.add_constraint(face, bary, kind=tx.ConstraintKind.PUSHPIN)
            except tx.TextureError:
                pass
        if glue:
            far = np.flatnonzero(np.linalg.norm(rest[P.F].mean(1) - centre, axis=1) > 0.3 * size)
            session.glue([int(P.faces[f]) for f in far[:40]])
        direction = rng.normal(size=2)
        direction /= np.linalg.norm(direction)
        start = centre + 0.05 * size * rng.normal(size=2)
        length = 0.35
        while rest_point(P, rest, start + length * size * direction) is None:
            length -= 0.05
        assert length >= 0.2
        report = drag(session, P, rest, start, start + length * size * direction)
        folded_linear += report["linear_flips"] > 0 or report["repaired"]
    assert folded_linear > 0, "the linear solve never folded: the drags are too small to test the repair"


def test_small_drags_on_the_human_scan_are_followed_exactly():
    """A conformal placement squeezes what sticks out of the patch (on the
    human scan, texture triangles down to 1e-7 of the median area). The
    bending energy measured in the texture plane moves a squeezed region
    along with its surroundings, so a small drag (up to 0.1 of the patch
    size, in steps of 0.02) folds nothing and the live constraint follows
    it exactly; measured on the 3D surface, the same drag folded hundreds
    of squeezed triangles and the fold repair held it still."""
    _, _, done = placements("human", 6, seed=13)
    squeezed = 0
    for _, _, p in done:
        P = p.patch
        squeezed += texture_scale(P, p.uv).min() < 1e-3
        session = tx.DeformationSession(P, p.uv)
        rest = session.uv()
        boundary = rest[P.boundary]
        size = (boundary.max(0) - boundary.min(0)).max()
        centre = np.array([0.5, 0.5])
        for direction in ([1.0, 0.3], [-0.4, 1.0]):
            direction = np.asarray(direction) / np.linalg.norm(direction)
            cid = session.add_constraint(*rest_point(P, rest, centre))
            for step in range(1, 6):
                session.move_constraint(cid, *rest_point(P, rest, centre + 0.02 * step * size * direction))
                c = next(c for c in session.constraints() if c["id"] == cid)
                assert not c["clamped"], (step, session.fold_report())
                np.testing.assert_allclose(session.uv_at(c["face"], c["barycentric"]), c["texture_point"],
                                           atol=1e-9 * size)
                assert session.residual() <= 1e-9
                assert len(session.flipped_faces()) == 0
            session.release(cid)
            assert len(session.flipped_faces()) == 0
            session.remove_constraint(cid)
            np.testing.assert_allclose(session.uv(), rest, atol=1e-9 * size)
    assert squeezed > 0, "no placement squeezes the texture: the test checks nothing"


def test_glue_after_a_fold_repair_moves_nothing():
    """Gluing fixes the glued vertices where they are and keeps the texture,
    also when the current state is a fold repair (not the linear solve)."""
    _, _, done = placements("head", 2, seed=7)
    repaired = 0
    for _, _, p in done:
        P = p.patch
        session = tx.DeformationSession(P, p.uv)
        rest = session.uv()
        boundary = rest[P.boundary]
        size = (boundary.max(0) - boundary.min(0)).max()
        centre = rest.mean(0)
        start, step = centre, np.array([0.35, 0.1]) * size / 8
        cid = session.add_constraint(*rest_point(P, rest, start))
        for k in range(1, 9):
            point = rest_point(P, rest, start + k * step)
            if point is None:
                break
            session.move_constraint(cid, *point)
            if session.fold_report()["repaired"]:
                break
        if not session.fold_report()["repaired"]:
            continue
        repaired += 1
        before = session.uv()
        far = np.flatnonzero(np.linalg.norm(rest[P.F].mean(1) - centre, axis=1) > 0.3 * size)
        session.glue([int(P.faces[f]) for f in far[:60]])
        np.testing.assert_array_equal(session.uv(), before)
        assert len(session.flipped_faces()) == 0 and session.residual() <= 1e-9
    assert repaired > 0, "no drag needed a fold repair: the test checks nothing"


def test_a_large_picture_is_trimmed_to_its_neighbourhood_and_takes_near_pins():
    """A picture 0.4 of the human's height on its chest: the free-boundary map
    magnifies the grown patch's far parts by up to 1e13 in area. They show
    nothing of the picture, and in the deformation's energy they made two
    pins a few triangles apart numerically dependent (every pin refused).
    The placement keeps the faces within 1.5 picture sizes of the picture,
    still a disk, and forty pins near the centre are all met exactly."""
    V, F = load("human")
    mesh = dn.TriangleMesh(V, F)
    C = V[F].mean(axis=1)
    middle = V.mean(axis=0)
    front = np.argsort(C[:, 1] - 10.0 * np.hypot(C[:, 0] - middle[0], C[:, 2] - middle[2]))
    third = np.full(3, 1 / 3)
    p = tx.place_texture(mesh, int(front[0]), third, height=0.4 * float(np.ptp(V[:, 2])))
    P = p.patch
    assert p.trimmed and p.texture_inside
    assert tx.patch_topology(P.F).is_disk
    assert p.uv.min() >= -tx.PATCH_REACH and p.uv.max() <= 1.0 + tx.PATCH_REACH
    assert tx.count_flipped_triangles(P.F, p.uv) == 0
    session = tx.DeformationSession(P, p.uv)
    for k in range(40):
        session.add_constraint(int(front[4 * k + 8]), third, kind=tx.ConstraintKind.PUSHPIN)
    assert session.num_constraints == 40
    assert session.residual() <= 1e-9
