"""Shading strokes on real scanned meshes (tests/real_data.py, libcgal-demo's data).

Random darkening strokes drawn over lit areas, as a new user would draw them:
at least 90% apply (possibly clipped at a highlight or a silhouette, which
the result reports), and the live preview makes the same decision as the
apply on every stroke (§2.4: the preview shows what the apply will do).
"""
import numpy as np
import pytest

import depict_native as dn
import real_data

sh = dn.shading

pytestmark = pytest.mark.skipif(not real_data.available(), reason="libcgal-demo's data is not installed")

IMAGE = 600.0  # pixels across the mesh's larger image extent


def scene(name):
    """The mesh outward-wound, seen along its thinnest axis by an orthographic camera that
    fits it into IMAGE pixels, under a headlight without gloss."""
    V, F = real_data.mesh(name)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    if np.einsum("ij,ij->i", a, np.cross(b, c)).sum() < 0:
        F = np.ascontiguousarray(F[:, ::-1])
    axis = int(np.argmin(V.max(0) - V.min(0)))
    V = np.roll(V, 2 - axis, axis=1)
    lo, hi = V.min(0), V.max(0)
    V = np.ascontiguousarray((V - lo) / (hi - lo)[:2].max())
    camera = sh.Camera()
    camera.projection = sh.Projection.ORTHOGRAPHIC
    camera.eye = [0.0, 0.0, V[:, 2].max() + 10.0]
    camera.scale = IMAGE
    light = sh.ShadingModel()
    light.light = [0.0, 0.0, 1.0]
    light.glossiness = 0.0
    return V, F, camera, light


def lit_strokes(V, F, count, length=60.0, seed=1):
    """Straight strokes of `length` pixels whose points all lie on faces facing the light
    (normal z > 0.3) and seen first along their view ray."""
    rng = np.random.default_rng(seed)
    bvh = dn.TriangleBvh(V, F)
    normals = dn.face_normals(V, F)
    top = V[:, 2].max() + 10.0

    def lit(q):
        hit = bvh.intersect([q[0] / IMAGE, q[1] / IMAGE, top], [0.0, 0.0, -1.0])
        return hit is not None and normals[hit[0], 2] > 0.3

    strokes = []
    while len(strokes) < count:
        a = rng.uniform(0.0, IMAGE, 2)
        d = rng.normal(size=2)
        points = np.linspace(a, a + length * d / np.linalg.norm(d), 30)
        if all(lit(q) for q in points[::3]):
            strokes.append(np.ascontiguousarray(points))
    return strokes


def darkening():
    a = sh.StrokeAttributes()
    a.mode = sh.BlendMode.MULTIPLY
    a.value = 0.7
    a.width = 16.0
    a.softness = 0.5
    return a


def outcome(run, points, camera, light):
    """'applied' (with what was clipped) or the StrokeError kind."""
    try:
        r = run(points, darkening(), camera, light)
    except sh.StrokeError as error:
        assert str(error)  # a sentence telling the user what to do
        return error.kind, None
    clipped = tuple(key for key in ("started_past_highlight", "terminated_at_highlight", "clipped_at_silhouette")
                    if r[key])
    return ("applied",) + clipped, r


@pytest.mark.parametrize("name, count", [("head", 20), ("elephant", 20), ("human", 10)])
def test_most_strokes_over_lit_areas_apply_and_preview_decides_alike(name, count):
    V, F, camera, light = scene(name)
    editor = sh.ShadingEditor(V, F)
    applied = 0
    for points in lit_strokes(V, F, count):
        previewed, p = outcome(editor.preview_stroke, points, camera, light)
        result, r = outcome(editor.apply_stroke, points, camera, light)
        assert previewed == result
        if r is not None:
            applied += 1
            # The same refinement and constraints: the preview differs only by its solve.
            np.testing.assert_array_equal(p["F"], r["F"])
            np.testing.assert_array_equal(p["constrained_edges"], r["constrained_edges"])
            assert editor.undo()
    assert applied >= 0.9 * count
    np.testing.assert_array_equal(editor.V, V)
