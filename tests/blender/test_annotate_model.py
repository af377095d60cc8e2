"""Structured annotations in Blender (thesis ch.3): primitives and annotations through the scripted
operators give the meshes the thesis describes.

Also the helpers the other test_annotate_*.py files import.
"""

import math

import bpy
import numpy as np
import pytest

# ---- helpers -------------------------------------------------------------------------


def points_arg(P):
    return [{"name": "", "co": (float(x), float(y))} for x, y in np.asarray(P, dtype=np.float64).reshape(-1, 2)]


def refs_arg(ids, ts=None):
    ts = [0.0] * len(ids) if ts is None else ts
    return [{"name": "", "primitive": int(i), "t": float(t)} for i, t in zip(ids, ts)]


def line_stroke(a, b, n=40):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - t) * np.asarray(a, float) + t * np.asarray(b, float)


def arc_stroke(center, radius, a0, a1, n=60):
    a = np.linspace(a0, a1, n)
    return np.stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)], axis=1)


def ellipse_stroke(center, a, b, n=60):
    s = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.stack([center[0] + a * np.cos(s), center[1] + b * np.sin(s)], axis=1)


def annotate(addon):
    return addon.native.load().annotate


def settings():
    return bpy.context.scene.depict_annotate


def model_module(addon):
    import importlib
    return importlib.import_module(addon.__name__ + ".annotate.model")


def api_module(addon):
    import importlib
    return importlib.import_module(addon.__name__ + ".annotate.api")


def part(pid, mirror=-1):
    """The Blender object of a part."""
    objs = [o for o in settings().collection.objects if o.get("depict_part") == f"{pid}:{mirror}"]
    assert len(objs) == 1, f"one object for part {pid}:{mirror}, found {len(objs)}"
    return objs[0]


def mesh_arrays(addon, obj):
    """A part's triangles in the model frame (the native core's: the drawing plane is z = 0)."""
    tri = addon.bridge.mesh.triangulate(obj.data)
    M = np.array(obj.matrix_world, dtype=np.float64)
    return model_module(addon).to_model(bpy.context.scene, tri.V @ M[:3, :3].T + M[:3, 3]), tri.F


def grid(lo, hi, n):
    xs = lo[0] + (np.arange(n) + 0.5) * (hi[0] - lo[0]) / n
    ys = lo[1] + (np.arange(n) + 0.5) * (hi[1] - lo[1]) / n
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    return np.stack([X.ravel(), Y.ravel()], axis=1), xs, ys


def raster_triangles(V2, F, lo, hi, n):
    """Boolean n*n mask of the grid cells whose centre a projected triangle covers."""
    _, xs, ys = grid(lo, hi, n)
    mask = np.zeros((n, n), dtype=bool)
    dx, dy = (hi[0] - lo[0]) / n, (hi[1] - lo[1]) / n
    for a, b, c in V2[F]:
        i0 = max(int((min(a[0], b[0], c[0]) - lo[0]) / dx) - 1, 0)
        i1 = min(int((max(a[0], b[0], c[0]) - lo[0]) / dx) + 2, n)
        j0 = max(int((min(a[1], b[1], c[1]) - lo[1]) / dy) - 1, 0)
        j1 = min(int((max(a[1], b[1], c[1]) - lo[1]) / dy) + 2, n)
        if i1 <= i0 or j1 <= j0:
            continue
        X, Y = np.meshgrid(xs[i0:i1], ys[j0:j1], indexing="xy")
        d = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1])
        if abs(d) < 1e-18:
            continue
        w0 = ((b[1] - c[1]) * (X - c[0]) + (c[0] - b[0]) * (Y - c[1])) / d
        w1 = ((c[1] - a[1]) * (X - c[0]) + (a[0] - c[0]) * (Y - c[1])) / d
        inside = (w0 >= 0) & (w1 >= 0) & (w0 + w1 <= 1)
        mask[j0:j1, i0:i1] |= inside
    return mask


def raster_polygon(P, lo, hi, n):
    """Boolean n*n mask of the grid cells inside the closed polygon P (even-odd rule)."""
    G, _, _ = grid(lo, hi, n)
    inside = np.zeros(len(G), dtype=bool)
    A, B = P, np.roll(P, -1, axis=0)
    for a, b in zip(A, B):
        crosses = (a[1] > G[:, 1]) != (b[1] > G[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            x = a[0] + (G[:, 1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        inside ^= crosses & (G[:, 0] < x)
    return inside.reshape(n, n)


def silhouette_iou(V, F, outline, n=300):
    lo = np.minimum(V[:, :2].min(axis=0), outline.min(axis=0)) - 1e-3
    hi = np.maximum(V[:, :2].max(axis=0), outline.max(axis=0)) + 1e-3
    a = raster_triangles(V[:, :2], F, lo, hi, n)
    b = raster_polygon(outline, lo, hi, n)
    return (a & b).sum() / (a | b).sum()


def only_primitive(addon):
    p = settings().primitives[-1]
    return model_module(addon).primitive_dict(p)


def solved_cylinder(addon, d):
    an = annotate(addon)
    import importlib
    schema = importlib.import_module(addon.__name__ + ".annotate.schema")
    return an.solve_cylinder(schema._native_primitive(an, d).cylinder)


# ---- silhouettes ---------------------------------------------------------------------------


@pytest.mark.parametrize("stroke", [
    line_stroke((200, 520), (800, 480)),
    arc_stroke((500, 700), 300, math.radians(200), math.radians(340)),
], ids=["straight", "curved"])
def test_cylinder_mesh_projects_onto_its_outline(addon, stroke):
    assert bpy.ops.depict.add_cylinder(points=points_arg(stroke)) == {'FINISHED'}
    d = only_primitive(addon)
    # §3.4.1 defaults: scale 5% of the view width at both ends, no tilt, hemispherical caps.
    assert [h["scale"] for h in d["scale_handles"]] == pytest.approx([0.1, 0.1])
    assert [h["angle"] for h in d["tilt_handles"]] == [0.0, 0.0]
    V, F = mesh_arrays(addon, part(d["id"]))
    outline = annotate(addon).cylinder_outline(solved_cylinder(addon, d))
    assert silhouette_iou(V, F, outline) >= 0.98


@pytest.mark.parametrize("tilt", [0.0, 0.7])
def test_ellipsoid_mesh_projects_onto_the_fitted_ellipse(addon, tilt):
    stroke = ellipse_stroke((450, 500), 180, 90)
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(stroke), tilt=tilt) == {'FINISHED'}
    d = only_primitive(addon)
    assert d["major"] == pytest.approx(0.36, rel=1e-6) and d["minor"] == pytest.approx(0.18, rel=1e-6)
    an = annotate(addon)
    ellipse = an.Ellipse2(center=np.array(d["center"]), major=d["major"], minor=d["minor"], angle=d["angle"])
    V, F = mesh_arrays(addon, part(d["id"]))
    assert silhouette_iou(V, F, an.ellipse_points(ellipse, 256)) >= 0.98
    if tilt:  # out of the image plane: the long axis leans toward the viewer
        assert np.ptp(V[:, 2]) > 2 * d["minor"] + 1e-3


def test_tilt_handle_drag_gives_the_ellipse_it_shows(addon):
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((200, 500), (800, 500)))) == {'FINISHED'}
    d = only_primitive(addon)
    pid, s = d["id"], d["scale_handles"][0]["scale"]
    # Drag both tilt handles 0.06 along -T (T = +x): sin(tilt) = 0.06 / s.
    for index in (0, 1):
        end = np.array(d["spine"][-1 if index else 0])
        assert bpy.ops.depict.drag_handle(primitive_id=pid, handle='TILT', index=index,
                                          target=(end[0] - 0.06, end[1])) == {'FINISHED'}
    d = only_primitive(addon)
    expected = math.asin(0.06 / s)
    # (operator arguments are single precision)
    assert [h["angle"] for h in d["tilt_handles"]] == pytest.approx([expected, expected], abs=1e-6)
    V, _F = mesh_arrays(addon, part(pid))
    gc = solved_cylinder(addon, d)
    M = 24  # default SurfaceOptions.segments: ring 0 is rows 0..M-1
    ring = V[:M]
    # The ring projects to the ellipse the handle shows: semi-axes s sin(tilt) along T, s along n.
    q = ring[:, :2] - gc.spine[0, :2]
    residual = (q[:, 0] / (s * math.sin(expected))) ** 2 + (q[:, 1] / s) ** 2 - 1.0
    assert np.abs(residual).max() < 1e-4
    shown = annotate(addon).cross_section_projection(gc, 0.0, 64)  # what the handle draws
    assert np.ptp(shown[:, 0]) == pytest.approx(2 * s * math.sin(expected), rel=1e-4)
    # and it is lifted out of the image plane: the ring spans depth 2 s cos(tilt).
    assert np.ptp(ring[:, 2]) == pytest.approx(2 * s * math.cos(expected), rel=1e-4)


# ---- annotations ------------------------------------------------------------------------------


def test_same_length_gives_equal_3d_lengths(addon):
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((150, 300), (650, 300))), tilt=0.4) == {'FINISHED'}
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((150, 700), (450, 650)))) == {'FINISHED'}
    an, model = annotate(addon), model_module(addon)
    result, _ = api_module(addon).rebuild(an, bpy.context.scene)
    before = [p.length for p in result.parts]
    assert abs(before[0] - before[1]) > 0.3
    assert bpy.ops.depict.add_annotation(kind='SAME_LENGTH', refs=refs_arg([1, 2])) == {'FINISHED'}
    result, problems = api_module(addon).rebuild(an, bpy.context.scene)
    assert problems == {}
    lengths = [float(np.linalg.norm(np.diff(p.spine, axis=0), axis=1).sum()) for p in result.parts]
    assert lengths[0] == pytest.approx(lengths[1], abs=1e-6)
    assert lengths[0] == pytest.approx(sum(before) / 2, abs=1e-6)  # the mean
    # the Blender meshes follow: the second part is longer now
    V, _ = mesh_arrays(addon, part(2))
    assert np.ptp(V[:, 0]) > 0.8


def test_mirror_is_an_exact_reflection(addon):
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((500, 500), 200, 120))) == {'FINISHED'}
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((380, 520), (150, 720)))) == {'FINISHED'}
    assert bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg([1, 2]),
                                         curve=points_arg([(360, 540)])) == {'FINISHED'}
    assert bpy.ops.depict.add_annotation(kind='MIRROR', refs=refs_arg([2]), sheet_owner=1) == {'FINISHED'}
    an, model = annotate(addon), model_module(addon)
    result, _ = api_module(addon).rebuild(an, bpy.context.scene)
    plane = result.mirror_planes[0]
    # The body's symmetry plane: normal along its horizontal long axis, through its centre.
    assert abs(plane.normal[0]) == pytest.approx(1.0, abs=1e-9)
    original, copy = part(2), part(2, 0)
    V, F = mesh_arrays(addon, original)
    W, G = mesh_arrays(addon, copy)
    n = np.asarray(plane.normal)
    reflected = V - 2.0 * ((V - np.asarray(plane.point)) @ n)[:, None] * n
    np.testing.assert_allclose(W, reflected, atol=2e-6)  # float32 mesh storage
    np.testing.assert_array_equal(np.sort(G, axis=1), np.sort(F, axis=1))
    # exact in the native result
    parts = {(p.primitive, p.mirror): p for p in result.parts}
    np.testing.assert_allclose(parts[(2, 0)].V, an.reflect_across(parts[(2, -1)].V, plane), atol=1e-12)


def test_connection_puts_the_curve_on_both_surfaces(addon):
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((500, 500), 200, 120))) == {'FINISHED'}
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((680, 380), 90, 60)), tilt=0.5) == {'FINISHED'}
    an, model = annotate(addon), model_module(addon)
    point = np.array([[640.0, 420.0]])
    assert bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg([1, 2]),
                                         curve=points_arg(point)) == {'FINISHED'}
    result, _ = api_module(addon).rebuild(an, bpy.context.scene)
    xy = model.pixels_to_drawing(bpy.context.scene, point)[0]
    depths = [an.SurfaceDepth(p.V, p.F).at(xy, an.FaceSide.FRONT) for p in result.parts]
    assert depths[0] is not None and depths[1] is not None
    assert depths[0] == pytest.approx(depths[1], abs=1e-9)  # one-point connection: front surfaces meet there


# ---- handles ------------------------------------------------------------------------------------


def test_ellipsoid_move_and_tilt_handles(addon):
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((500, 500), 200, 100))) == {'FINISHED'}
    d = only_primitive(addon)
    b = d["minor"]
    assert bpy.ops.depict.drag_handle(primitive_id=d["id"], handle='MOVE', target=(0.25, -0.125)) == {'FINISHED'}
    assert only_primitive(addon)["center"] == [0.25, -0.125]
    # the tilt handle sits on the minor axis end; dragging it by b/2 against u tilts by asin(1/2)
    c, u = np.array([0.25, -0.125]), np.array([math.cos(d["angle"]), math.sin(d["angle"])])
    v = np.array([-u[1], u[0]])
    target = c + v * b - u * 0.5 * b
    assert bpy.ops.depict.drag_handle(primitive_id=d["id"], handle='TILT', target=tuple(target)) == {'FINISHED'}
    e = only_primitive(addon)
    assert e["tilt"] == pytest.approx(math.asin(0.5), abs=1e-6)
    V, _ = mesh_arrays(addon, part(e["id"]))
    assert np.ptp(V[:, 2]) > 2 * b + 1e-3  # the long axis now leans out of the image plane


def test_scale_handle_drag(addon):
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((200, 500), (800, 500)))) == {'FINISHED'}
    d = only_primitive(addon)
    x0 = d["spine"][0][0]
    # symmetric: the spine stays, both silhouettes move; the new scale is the distance to the mouse
    assert bpy.ops.depict.drag_handle(primitive_id=d["id"], handle='SCALE', index=0, side=1, symmetric=True,
                                      target=(x0, 0.25)) == {'FINISHED'}
    e = only_primitive(addon)
    assert e["scale_handles"][0]["scale"] == pytest.approx(0.25, abs=1e-6)
    assert e["spine"] == d["spine"]
    V, _ = mesh_arrays(addon, part(d["id"]))
    assert V[:, 1].max() == pytest.approx(0.25, abs=2e-3)
    # bad handle index: a message, nothing changes
    with pytest.raises(RuntimeError):
        bpy.ops.depict.drag_handle(primitive_id=d["id"], handle='SCALE', index=7, side=1, target=(0.0, 0.5))
    assert only_primitive(addon) == e


def test_cap_handle_and_a_peel_that_would_cross_the_spine(addon):
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((200, 500), (800, 500)))) == {'FINISHED'}
    d = only_primitive(addon)
    end = d["spine"][-1]
    V, _ = mesh_arrays(addon, part(d["id"]))
    assert V[:, 0].max() == pytest.approx(end[0] + 0.1, abs=1e-3)  # hemispherical cap: one scale beyond
    # the end-cap handle dragged onto the spine end: a flat cap
    assert bpy.ops.depict.drag_handle(primitive_id=d["id"], handle='CAP', index=1, target=tuple(end)) == {'FINISHED'}
    assert only_primitive(addon)["cap_end"] == pytest.approx(0.0, abs=1e-6)
    V, _ = mesh_arrays(addon, part(d["id"]))
    assert V[:, 0].max() == pytest.approx(end[0], abs=1e-3)
    # a U-shaped spine whose left tip is peeled across its right arm would cross itself
    U = np.vstack([line_stroke((300, 300), (300, 700), 20)[:-1], line_stroke((300, 700), (700, 700), 20)[:-1],
                   line_stroke((700, 700), (700, 300), 20)])
    assert bpy.ops.depict.add_cylinder(points=points_arg(U)) == {'FINISHED'}
    u = only_primitive(addon)
    with pytest.raises(RuntimeError, match="crosses itself"):
        bpy.ops.depict.drag_handle(primitive_id=u["id"], handle='SPINE', grab_t=0.05, target=(0.6, 0.2))
    assert only_primitive(addon) == u


def test_tight_curved_spine_gives_a_closed_manifold_mesh(addon):
    # a hairpin: two arms 120 px apart, each tube 100 px wide (scale 50 px), bend radius 60 px
    stroke = np.vstack([line_stroke((300, 380), (600, 380), 30)[:-1],
                        arc_stroke((600, 440), 60, -math.pi / 2, math.pi / 2, 30)[:-1],
                        line_stroke((600, 500), (300, 500), 30)])
    assert bpy.ops.depict.add_cylinder(points=points_arg(stroke)) == {'FINISHED'}
    V, F = mesh_arrays(addon, part(only_primitive(addon)["id"]))
    addon.native.load().validate_mesh(V, F)  # raises MeshError for a non-manifold edge or vertex
    edges = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)  # watertight: every edge between exactly two triangles
    assert len(V) - len(counts) + len(F) == 2  # genus 0


def test_alignment_puts_the_attachment_origin_on_the_sheet(addon):
    ok = {'FINISHED'}
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((500, 600), 200, 150)), name="body") == ok
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((560, 380), 110, 90)), name="head") == ok
    assert bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg([1, 2]),
                                         curve=points_arg([(540, 460)])) == {'FINISHED'}
    an, model = annotate(addon), model_module(addon)
    result, _ = api_module(addon).rebuild(an, bpy.context.scene)
    head = result.parts[1].spine.mean(axis=0)
    assert abs(head[0] - result.parts[0].spine.mean(axis=0)[0]) > 0.1  # off the body's sheet
    assert bpy.ops.depict.add_annotation(kind='ALIGNMENT', refs=refs_arg([2]), sheet_owner=1) == {'FINISHED'}
    result, _ = api_module(addon).rebuild(an, bpy.context.scene)
    plane = result.parts[0].symmetry  # the body's symmetry plane (its sheet)
    head = result.parts[1].spine.mean(axis=0)  # the head's attachment origin: its centre
    assert float((head - np.asarray(plane.point)) @ np.asarray(plane.normal)) == pytest.approx(0.0, abs=1e-9)
    V, _ = mesh_arrays(addon, part(2))
    assert V[:, 0].mean() == pytest.approx(plane.point[0], abs=1e-4)  # the Blender mesh moved with it


def sheet_curve_plane(addon, an, model):
    """Unit normal of the plane through the overlay's symmetry-sheet curves (overlay.sheet_curves), which must
    be planar: two curves, each of many points."""
    import importlib
    overlay = importlib.import_module(addon.__name__ + ".annotate.tools.overlay")
    scene = bpy.context.scene
    P = np.asarray(overlay.sheet_curves(scene, model.builder(an, scene).options.segments), dtype=np.float64)
    assert len(P) >= 20
    _, sv, vt = np.linalg.svd(P - P.mean(axis=0))
    assert sv[2] < 1e-4 * sv[0]  # planar
    return vt[2]


def test_symmetry_director_handle_and_cross_section_palette(addon):
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((200, 500), (800, 500)))) == {'FINISHED'}
    d = only_primitive(addon)
    an, model = annotate(addon), model_module(addon)
    before, _ = api_module(addon).rebuild(an, bpy.context.scene)
    assert abs(before.parts[0].symmetry.normal[2]) > 0.99  # director in the image plane: the sheet is z = 0
    sheet_normal_z = lambda: abs(sheet_curve_plane(addon, an, model)[2])  # noqa: E731
    assert sheet_normal_z() > 0.999  # the drawn sheet curves lie on that sheet
    mid = np.zeros(2)  # spine(0.5): the stroke is symmetric about the drawing's centre
    s = d["scale_handles"][0]["scale"]
    assert bpy.ops.depict.drag_handle(primitive_id=d["id"], handle='DIRECTOR', index=0,
                                      target=(mid[0], mid[1] + s * math.cos(1.0))) == {'FINISHED'}
    e = only_primitive(addon)
    assert e["director_handles"][0]["angle"] == pytest.approx(1.0, abs=1e-5)
    after, _ = api_module(addon).rebuild(an, bpy.context.scene)
    assert abs(after.parts[0].symmetry.normal[2]) == pytest.approx(math.cos(1.0), abs=1e-3)  # the sheet turned
    assert sheet_normal_z() == pytest.approx(math.cos(1.0), abs=1e-3)  # and its drawn curves with it
    # the palette: a square cross-section along the whole cylinder
    p = settings().primitives[0]
    assert p.section_shape == 'CIRCLE'
    V0, _ = mesh_arrays(addon, part(d["id"]))
    p.section_shape = 'SQUARE'
    assert model.primitive_dict(p)["sections"] == [{"t": 0.5, "shape": "square"}]
    V1, _ = mesh_arrays(addon, part(d["id"]))
    assert np.abs(V1 - V0).max() > 0.01


def test_handles_are_added_and_removed_but_one_of_each_type_stays(addon):
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((200, 500), (800, 500))), tilt=0.3) == {'FINISHED'}
    pid = only_primitive(addon)["id"]
    assert bpy.ops.depict.edit_handles(primitive_id=pid, action='ADD', handle='TILT', t=0.5) == {'FINISHED'}
    added = {h["t"]: h["angle"] for h in only_primitive(addon)["tilt_handles"]}
    assert sorted(added) == [0.0, 0.5, 1.0]
    assert added[0.5] == pytest.approx(0.3, abs=1e-6)  # the current solved tilt there (single-precision arg)
    for _ in range(2):
        assert bpy.ops.depict.edit_handles(primitive_id=pid, action='REMOVE', handle='TILT', index=0) == {'FINISHED'}
    before = only_primitive(addon)
    assert len(before["tilt_handles"]) == 1
    with pytest.raises(RuntimeError, match="at least one handle"):
        bpy.ops.depict.edit_handles(primitive_id=pid, action='REMOVE', handle='TILT', index=0)
    assert only_primitive(addon) == before
