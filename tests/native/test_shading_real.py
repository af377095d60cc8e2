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


def edge_normal_errors(r, light):
    """Relative error against its target of the shading at each crossing of the base curve,
    first to last: rho of the crossed edge's normal in the result (the normalised sum of the
    normals of its two faces), the normal the stroke constrains and flat shading shows there."""
    V, F = r["V"], r["F"]
    FN = dn.face_normals(V, F)
    errors = []
    for (v0, v1), target in zip(r["constrained_edges"], r["target_intensity"]):
        n = FN[((F == v0) | (F == v1)).sum(axis=1) == 2].sum(axis=0)
        errors.append(abs(light.intensity(n / np.linalg.norm(n), [0.0, 0.0, 1.0]) - target) / target)
    return np.array(errors)


def end_errors(name, refine, count, width):
    V, F, camera, light = scene(name)
    editor = sh.ShadingEditor(V, F)
    options = sh.StrokeOptions()
    options.refine = refine
    attributes = darkening()
    attributes.width = width
    ends = []
    for points in lit_strokes(V, F, count):
        try:
            r = editor.apply_stroke(points, attributes, camera, light, options)
        except sh.StrokeError:
            continue
        errors = edge_normal_errors(r, light)
        ends += [errors[0], errors[-1]]
        assert editor.undo()
    return np.array(ends)


@pytest.mark.parametrize("name, refine, width", [("head", True, 16.0), ("elephant", True, 16.0),
                                                 ("human", True, 16.0)])
def test_the_first_and_last_crossings_are_shaded_as_the_interior(name, refine, width):
    """Both faces of an end crossing turn with its edge (end-edge constraints), so its shading
    is on target as inside the stroke: before, the end faces' normals were left to the
    smoothness energy (median end error 5-9%)."""
    ends = end_errors(name, refine, 10, width)
    assert len(ends) >= 10
    assert np.median(ends) < 0.005
    assert np.mean(ends < 0.02) >= 0.8


@pytest.mark.parametrize("refine", [True, False])
@pytest.mark.parametrize("softness", [0.0, 0.5])
def test_a_stroke_inside_the_fig_2_2_patch_is_on_target_to_its_ends(refine, softness):
    """The Fig. 2.2 set-up (flat patch, light = view, one side frozen) with a stroke that
    starts and ends inside the patch: every crossing, the first and last included, within 0.1%
    (before: 5.6-6.7% at the ends without refinement, 0.1-0.2% with it)."""
    V, F = dn.grid_mesh(40, 40)
    editor = sh.ShadingEditor(V, F)
    editor.frozen = np.ascontiguousarray(V[:, 0] < 0.1)
    camera = sh.Camera()
    camera.projection = sh.Projection.ORTHOGRAPHIC
    camera.eye = [0.0, 0.0, 10.0]
    camera.scale = 400.0
    light = sh.ShadingModel()
    light.light = [0.0, 0.0, 1.0]
    light.glossiness = 0.0
    attributes = darkening()
    attributes.width = 40.0
    attributes.softness = softness
    options = sh.StrokeOptions()
    options.refine = refine
    points = np.ascontiguousarray(np.linspace([205.0, 103.0], [215.0, 297.0], 60))
    r = editor.apply_stroke(points, attributes, camera, light, options)
    errors = edge_normal_errors(r, light)
    assert len(errors) > 30
    assert errors.max() < 1e-3


def flipped_faces(before, after):
    """Faces whose normal turned by more than 90 degrees from `before` to `after` (same faces)."""
    np.testing.assert_array_equal(before["F"], after["F"])
    n0, n1 = dn.face_normals(before["V"], before["F"]), dn.face_normals(after["V"], after["F"])
    return np.count_nonzero(np.einsum("ij,ij->i", n0, n1) < 0.0)


@pytest.mark.parametrize("refine", [True, False])
def test_silhouette_strokes_on_a_scan_fold_no_face_over(refine):
    """A face folds over when its normal turns by more than 90 degrees from the surface the
    stroke starts from: the mesh, refined under the curve as the stroke refines it (the same
    curve and width with opacity 0: no rotation). Before, the strip along the curve folded
    (tens of faces per stroke: rotations past a right angle, or the least-squares compromise
    of disagreeing edges)."""
    V, F, camera, light = scene("human")
    editor = sh.ShadingEditor(V, F)
    options = sh.StrokeOptions()
    options.refine = refine
    a = sh.StrokeAttributes()
    a.kind = sh.StrokeKind.SILHOUETTE
    a.width = 16.0
    a.softness = 0.5
    start = darkening()
    start.width, start.opacity = a.width, 0.0
    turned = 0
    for points in lit_strokes(V, F, 6, seed=2):
        before = editor.apply_stroke(points, start, camera, light, options)
        assert editor.undo()
        r = editor.apply_stroke(points, a, camera, light, options)
        assert flipped_faces(before, r) == 0
        # Still a silhouette stroke: the normals along the curve turn by tens of degrees.
        turned += np.degrees(np.abs(r["rotation_angle"])).max() > 40.0
        assert editor.undo()
    assert turned >= 4
