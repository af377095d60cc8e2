"""Tests of the depict_native.shading bindings (native/python/bind_shading.cpp).

Run by CTest as ``python.bindings`` with PYTHONPATH=build/python. The
editing itself is tested by the GoogleTests in native/tests/shading; these
check that the Python path gives the same results, that arrays cross the
boundary with the documented dtypes, and that bad input raises a clear
StrokeError (a ValueError) with its kind, leaving the mesh untouched.
"""
import math

import numpy as np
import pytest

import depict_native as dn

sh = dn.shading


def top_camera(scale):
    """Orthographic camera looking down -z, world origin at pixel (0, 0)."""
    cam = sh.Camera()
    cam.projection = sh.Projection.ORTHOGRAPHIC
    cam.eye = [0.0, 0.0, 10.0]
    cam.scale = scale
    return cam


def frontal_light():
    s = sh.ShadingModel()
    s.light = [0.0, 0.0, 1.0]
    s.glossiness = 0.0
    return s


def line(a, b, n=60):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.ascontiguousarray((1 - t) * np.asarray(a, float) + t * np.asarray(b, float))


def patch(n=40):
    V, F = dn.grid_mesh(n, n)
    frozen = np.ascontiguousarray(V[:, 0] < 0.1)
    return V, F, frozen


def darkening(value=0.7, width=40.0):
    a = sh.StrokeAttributes()
    a.mode = sh.BlendMode.MULTIPLY
    a.value = value
    a.width = width
    a.softness = 0.0
    return a


def test_camera_and_shading_model():
    cam = top_camera(100.0)
    cam.validate()
    np.testing.assert_allclose(cam.project([0.25, 0.5, -1.0]), [25.0, 50.0])
    np.testing.assert_allclose(cam.view_direction([1.0, 2.0, 3.0]), [0.0, 0.0, -1.0])
    assert cam.eye.dtype == np.float64 and cam.eye.shape == (3,)
    s = frontal_light()
    assert s.intensity([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]) == pytest.approx(1.0)
    n = [math.sin(0.5), 0.0, math.cos(0.5)]
    assert s.intensity(n, [0.0, 0.0, 1.0]) == pytest.approx(math.cos(0.5))
    with pytest.raises(ValueError, match="3 numbers"):
        cam.eye = [1.0, 2.0]


def test_camera_from_blender_matrices():
    view = np.eye(4)
    view[:3, 3] = [-1.0, -2.0, -5.0]
    window = np.zeros((4, 4))
    window[0, 0], window[1, 1] = 2.0, 2.0 * 800 / 600
    window[2, 2], window[2, 3], window[3, 2] = -1.0, -0.2, -1.0
    cam = sh.Camera.from_view_and_window(view, window, 800.0, 600.0)
    assert cam.projection == sh.Projection.PERSPECTIVE
    p = np.array([1.3, 1.6, 2.0, 1.0])
    clip = window @ view @ p
    expect = [(clip[0] / clip[3] + 1) / 2 * 800, (clip[1] / clip[3] + 1) / 2 * 600]
    np.testing.assert_allclose(cam.project(p[:3]), expect, atol=1e-9)


def test_target_intensity_and_smoothing():
    assert sh.target_intensity(sh.BlendMode.REPLACE, 0.8, 0.2, 1.0) == pytest.approx(0.2)
    assert sh.target_intensity(sh.BlendMode.MULTIPLY, 0.8, 0.5, 1.0) == pytest.approx(0.4)
    c = sh.smooth_base_curve(line((0, 0), (100, 0), 101), 6.0, 1.0)
    assert c.dtype == np.float64 and c.shape[1] == 2
    assert np.all(np.linalg.norm(np.diff(c, axis=0), axis=1) <= 1.0 + 1e-9)


def test_darkening_stroke_matches_its_target_on_a_flat_patch():
    V, F, frozen = patch()
    editor = sh.ShadingEditor(V, F)
    editor.frozen = frozen
    cam, light = top_camera(400.0), frontal_light()
    r = editor.apply_stroke(line((205, -20), (205, 420)), darkening(), cam, light)
    assert editor.stroke_count == 1
    assert r["V"].dtype == np.float64 and r["F"].dtype == np.int32
    assert r["roi"].dtype == np.int32
    np.testing.assert_array_equal(editor.V, r["V"])
    np.testing.assert_allclose(r["target_intensity"], 0.7)
    # Flat shading of the constrained edges gives exactly the target.
    FN = dn.face_normals(r["V"], r["F"])
    e = r["constrained_edges"]
    assert e.shape == (len(r["target_intensity"]), 2)
    normals = r["target_normals"]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    np.testing.assert_allclose(normals[:, 2], 0.7, atol=1e-9)
    # Rendered per-vertex intensities darken under the stroke only.
    I = sh.vertex_intensities(r["V"], r["F"], cam, light)
    assert I.shape == (r["V"].shape[0],)
    x = r["V"][:, 0] * 400.0
    assert np.median(I[np.abs(x - 205) < 3]) == pytest.approx(0.7, abs=0.03)
    # Frozen vertices did not move, bit for bit.
    n0 = V.shape[0]
    np.testing.assert_array_equal(r["V"][:n0][frozen], V[frozen])
    assert FN.shape == (r["F"].shape[0], 3)


def test_refinement_reports_attribute_transfer():
    V, F, _ = patch(20)
    editor = sh.ShadingEditor(V, F)
    r = editor.apply_stroke(line((150, 110), (250, 290)), darkening(0.8, 30.0), top_camera(400.0), frontal_light())
    assert r["refined"]
    assert r["max_edge_pixels_after"] <= 4.0
    rows, cols, vals, shape = r["prolongation"]
    assert shape == (r["V"].shape[0], V.shape[0])
    P = np.zeros(shape)
    np.add.at(P, (rows, cols), vals)
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    # Old vertices keep their own attributes; new ones mix their parents'.
    np.testing.assert_array_equal(P[: V.shape[0]], np.eye(V.shape[0]))
    assert np.all(P >= 0.0)
    assert r["face_parent"].shape == (r["F"].shape[0],)
    assert r["corner_barycentric"].shape == (3 * r["F"].shape[0], 3)


def test_resolve_last_and_undo():
    V, F, frozen = patch()
    editor = sh.ShadingEditor(V, F)
    editor.frozen = frozen
    cam, light = top_camera(400.0), frontal_light()
    editor.apply_stroke(line((205, -20), (205, 420)), darkening(), cam, light)
    a = darkening()
    a.opacity = 0.5
    r = editor.resolve_last(a)
    assert r["seconds"]["factor"] == 0.0
    np.testing.assert_allclose(r["target_intensity"], 0.85)
    assert editor.undo()
    np.testing.assert_array_equal(editor.V, V)
    assert not editor.undo()


@pytest.mark.parametrize(
    "points, kind",
    [
        (line((500, 0), (600, 100)), "misses_mesh"),
        (line((100, 100), (100.5, 100)), "zero_length"),
    ],
)
def test_bad_strokes_raise_stroke_error_and_leave_the_mesh(points, kind):
    V, F, _ = patch()
    editor = sh.ShadingEditor(V, F)
    with pytest.raises(sh.StrokeError) as info:
        editor.apply_stroke(points, darkening(), top_camera(400.0), frontal_light())
    assert isinstance(info.value, ValueError)
    assert info.value.kind == kind
    assert str(info.value)  # a sentence for the user
    np.testing.assert_array_equal(editor.V, V)
    assert editor.stroke_count == 0


def test_strokes_are_clipped_at_silhouettes_and_start_past_highlights():
    V, F = dn.icosphere(4)
    editor = sh.ShadingEditor(V, F)
    cam, light = top_camera(200.0), frontal_light()
    # Over the outline (200 px from the centre): applied up to it.
    r = editor.apply_stroke(line((50, 100), (50, 260)), darkening(0.8, 16.0), cam, light)
    assert r["clipped_at_silhouette"] and 80.0 < r["clipped_at"] < 100.0
    assert np.all(np.linalg.norm(r["crossing_points"][:, :2] * 200.0, axis=1) < 200.5)
    assert editor.undo()
    # From the highlight's peak outwards: starts past the highlight's core.
    r = editor.apply_stroke(line((2, 2), (120, 2)), darkening(0.8, 16.0), cam, light)
    assert r["started_past_highlight"] and not r["terminated_at_highlight"]
    assert np.all(np.linalg.norm(r["crossing_points"][:, :2] * 200.0, axis=1) > 15.0)
    assert r["base_curve"][0, 0] > 15.0


def test_non_manifold_mesh_raises_mesh_error():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], dtype=np.float64)
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], dtype=np.int32)
    with pytest.raises(dn.MeshError):
        sh.ShadingEditor(V, F)


def test_arrays_are_checked_at_the_boundary():
    V, F, _ = patch(4)
    with pytest.raises(ValueError, match=r"V must be a C-contiguous float64 array of shape \(n, 3\)"):
        sh.ShadingEditor(V.astype(np.float32), F)
    with pytest.raises(ValueError, match="int32"):
        sh.ShadingEditor(V, F.astype(np.int64))
    editor = sh.ShadingEditor(V, F)
    with pytest.raises(ValueError, match=r"frozen must be a bool array of shape \(25,\)"):
        editor.frozen = np.zeros(3, dtype=bool)
    with pytest.raises(ValueError, match=r"points must be a C-contiguous float64 array of shape \(n, 2\)"):
        editor.apply_stroke(np.zeros((5, 3)), darkening(), top_camera(100.0), frontal_light())
    with pytest.raises(ValueError, match="width"):
        a = darkening()
        a.width = -1.0
        editor.apply_stroke(line((10, 10), (90, 90)), a, top_camera(100.0), frontal_light())
    editor.frozen = None
    assert not editor.frozen.any()


def test_refinement_keeps_face_label_borders():
    # A 30 x 30 grid at 20 pixels per cell, labels 0 | 1 on either side of x = 0.5,
    # a refined stroke across the border (native test RefinementKeepsLabelBordersAndLockedEdges).
    V, F = dn.grid_mesh(30, 30)
    cx = V[F].mean(axis=1)[:, 0]
    labels = (cx >= 0.5).astype(np.int32)
    points = line([200, 290], [400, 310])

    def across(result):
        parent = result["face_parent"]
        # Measured before the solve moved the vertices: rows of V are the refined mesh's,
        # and the old vertices on the border may move sideways a little.
        rows, cols, vals, shape = result["prolongation"]
        P = np.zeros(shape)
        np.add.at(P, (rows, cols), vals)
        refined = P @ V  # new vertices at their centroid rule position (no lift): same side
        side = (refined[result["F"]].mean(axis=1)[:, 0] >= 0.5).astype(np.int32)
        return int(np.sum(side != labels[parent]))

    free = sh.ShadingEditor(V, F).apply_stroke(points, darkening(0.8), top_camera(600.0), frontal_light())
    assert free["refined"] and across(free) > 0
    options = sh.StrokeOptions()
    options.face_labels = labels.astype(np.int64)  # any integer dtype is accepted
    assert options.face_labels.dtype == np.int32 and options.face_labels.shape == (F.shape[0],)
    kept = sh.ShadingEditor(V, F).apply_stroke(points, darkening(0.8), top_camera(600.0), frontal_light(), options)
    assert kept["refined"] and across(kept) == 0
    options.locked_edges = np.array([[0, 1], [1, 2]])
    assert options.locked_edges.shape == (2, 2)
    options.locked_edges = None
    assert options.locked_edges.shape == (0, 2)
    with pytest.raises(ValueError, match="locked_edges"):
        options.locked_edges = np.zeros((3, 3), dtype=np.int32)
    options.face_labels = np.zeros(3, dtype=np.int32)
    with pytest.raises(ValueError, match="face_labels"):
        sh.ShadingEditor(V, F).apply_stroke(points, darkening(0.8), top_camera(600.0), frontal_light(), options)


def test_index_options_refuse_non_integer_arrays():
    # face_labels and locked_edges are indices: floats or bools would be truncated silently.
    options = sh.StrokeOptions()
    options.face_labels = [0, 1, 1]  # a list of ints is fine
    options.locked_edges = np.array([[0, 1]], dtype=np.uint16)
    with pytest.raises(TypeError, match=r"face_labels must be an integer array of shape \(m,\).*float64"):
        options.face_labels = np.array([0.0, 1.5])
    with pytest.raises(TypeError, match="face_labels must be an integer array.*as an array.*float64"):
        options.face_labels = [0.0, 1.0]
    with pytest.raises(TypeError, match="face_labels.*bool"):
        options.face_labels = np.array([True, False])
    with pytest.raises(TypeError, match=r"locked_edges must be an integer array of shape \(k, 2\).*float64"):
        options.locked_edges = np.zeros((2, 2))
    with pytest.raises(TypeError, match="locked_edges"):
        options.locked_edges = "0 1"
    with pytest.raises(ValueError, match="int32 range"):
        options.face_labels = np.array([0, 2 ** 40], dtype=np.int64)
    with pytest.raises(ValueError, match=r"locked_edges must be .*shape \(k, 2\)"):
        options.locked_edges = np.zeros(4, dtype=np.int32)
    # Refused assignments change nothing.
    np.testing.assert_array_equal(options.face_labels, [0, 1, 1])
    np.testing.assert_array_equal(options.locked_edges, [[0, 1]])
    options.face_labels = []
    options.locked_edges = np.zeros((0, 2))  # empty: no dtype to check
    assert options.face_labels.shape == (0,) and options.locked_edges.shape == (0, 2)


def test_set_mesh_matches_a_fresh_session():
    # The add-on keeps one session across strokes and hands it its mesh back
    # (float32 positions, its own face order): strokes must not change.
    V, F, frozen = patch(30)
    editor = sh.ShadingEditor(V, F)
    first = editor.apply_stroke(line((300, 60), (320, 540)), darkening(0.8), top_camera(600.0), frontal_light())
    assert first["refined"]
    V2 = first["V"].astype(np.float32).astype(np.float64)
    F2 = np.ascontiguousarray(first["F"][::-1])
    editor.set_mesh(V2, F2)
    assert editor.stroke_count == 0 and not editor.frozen.any() and not editor.undo()
    np.testing.assert_array_equal(editor.F, F2)
    fresh = sh.ShadingEditor(V2, F2)
    mask = np.ascontiguousarray(V2[:, 0] < 0.2)
    editor.frozen = mask
    fresh.frozen = mask
    points = line((100, 280), (500, 330))
    x = editor.apply_stroke(points, darkening(0.7), top_camera(600.0), frontal_light())
    y = fresh.apply_stroke(points, darkening(0.7), top_camera(600.0), frontal_light())
    np.testing.assert_array_equal(x["F"], y["F"])
    assert np.array_equal(x["V"], y["V"])
    with pytest.raises(ValueError, match="F must be"):
        editor.set_mesh(V2, F2.astype(np.int64))
    bad = F2.copy()
    bad[1] = bad[0]
    with pytest.raises(dn.MeshError):
        editor.set_mesh(V2, bad)
    np.testing.assert_array_equal(editor.F, x["F"])
