"""Tests of the depict_native.annotate bindings (native/python/bind_annotate.cpp).

Run by CTest as ``python.bindings`` with PYTHONPATH=build/python. The
geometry itself is tested by the GoogleTests in native/tests/annotate; these
check that the Python path builds the same things, that arrays cross the
boundary with the documented dtypes, and that bad input raises a clear
AnnotateError (a ValueError) with its kind.
"""
import math

import numpy as np
import pytest

import depict_native as dn

an = dn.annotate

VIEW = an.View(width=1000.0, height=1000.0, pixel_size=0.002)  # 2 world units wide


def stroke(a, b, n=50):
    """A straight stroke in pixels from a to b."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.ascontiguousarray((1 - t) * np.asarray(a, float) + t * np.asarray(b, float))


def ellipse_stroke(cx, cy, a, b, n=60):
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.ascontiguousarray(np.stack([cx + a * np.cos(t), cy + b * np.sin(t)], axis=1))


def test_view_round_trip():
    px = np.array([[0.0, 0.0], [500.0, 500.0]])
    w = an.image_to_world(VIEW, px)
    np.testing.assert_allclose(w, [[-1.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(an.world_to_image(VIEW, w), px)
    assert an.view_width(VIEW) == pytest.approx(2.0)


def test_cylinder_defaults_and_mesh():
    spec = an.cylinder_from_stroke(stroke((200, 500), (800, 500)), VIEW)
    assert spec.spine.shape == (48, 2) and spec.spine.dtype == np.float64
    assert [h.scale for h in spec.scale_handles] == pytest.approx([0.1, 0.1])  # 5% of the width
    assert [h.angle for h in spec.tilt_handles] == [0.0, 0.0]
    assert spec.cap_start == 1.0 and spec.cap_end == 1.0
    gc = an.solve_cylinder(spec)
    assert gc.spine.shape == (48, 3)
    np.testing.assert_allclose(gc.spine[:, 2], 0.0, atol=1e-12)
    mesh = an.cylinder_surface(gc)
    assert mesh.V.dtype == np.float64 and mesh.F.dtype == np.int32
    dn.validate_mesh(mesh.V, mesh.F)
    outline = an.cylinder_outline(gc)
    assert outline.shape[1] == 2
    # Projected bounding box of the mesh matches the outline's.
    np.testing.assert_allclose(mesh.V[:, :2].min(axis=0), outline.min(axis=0), atol=1e-6)
    np.testing.assert_allclose(mesh.V[:, :2].max(axis=0), outline.max(axis=0), atol=1e-6)


def test_surface_threads_option():
    spec = an.cylinder_from_stroke(stroke((200, 500), (800, 500)), VIEW)
    gc = an.solve_cylinder(spec)
    options = an.SurfaceOptions()
    assert options.threads == 2
    options.threads = 1
    serial = an.cylinder_surface(gc, options)
    np.testing.assert_array_equal(serial.V, an.cylinder_surface(gc).V)  # threads never change the mesh
    options.threads = 0
    with pytest.raises(ValueError, match=r"threads must be in \[1, 256\]"):
        an.cylinder_surface(gc, options)


def test_tilt_handle_lifts_the_spine():
    spec = an.cylinder_from_stroke(stroke((200, 500), (800, 500)), VIEW)
    spec.tilt_handles = [an.TiltHandle(t=0.0, angle=0.5), an.TiltHandle(t=1.0, angle=0.5)]
    gc = an.solve_cylinder(spec)
    np.testing.assert_allclose(gc.tilt, 0.5, atol=1e-9)
    assert gc.spine[-1, 2] - gc.spine[0, 2] == pytest.approx(1.2 * math.tan(0.5), rel=1e-9)
    proj = an.cross_section_projection(gc, 0.0, 64)
    extent = proj[:, 0].max() - proj[:, 0].min()  # along the spine (x)
    assert extent == pytest.approx(2 * 0.1 * math.sin(0.5), rel=1e-3)


def test_handle_operations_return_new_specs():
    spec = an.cylinder_from_stroke(stroke((200, 500), (800, 500)), VIEW)
    before = spec.spine.copy()
    wider = an.drag_scale_handle(spec, 0, 1, np.array([-0.6, 0.2]), True)
    assert wider.scale_handles[0].scale == pytest.approx(0.2)
    np.testing.assert_array_equal(spec.spine, before)  # input untouched
    peeled = an.peel_spine(spec, 0.5, np.array([0.0, 0.2]))
    assert an.closest_point_on_polyline(peeled.spine, np.array([0.0, 0.2]))["distance"] < 1e-2
    assert peeled.spine[0, 1] == spec.spine[0, 1]  # beyond the peeled region the spine stays
    with pytest.raises(an.AnnotateError) as err:
        an.remove_tilt_handle(an.remove_tilt_handle(spec, 0), 0)
    assert err.value.kind == "last_handle"


def test_bad_strokes_raise_clear_errors():
    with pytest.raises(an.AnnotateError) as err:
        an.cylinder_from_stroke(stroke((10, 10), (13, 10), 4), VIEW)
    assert err.value.kind == "stroke_too_short"
    assert isinstance(err.value, ValueError)
    t = np.linspace(-0.5, math.pi + 0.5, 120)  # a figure 8 through its crossing (t = 0 and t = pi)
    loop = np.ascontiguousarray(np.stack([500 + 150 * np.sin(2 * t), 500 + 150 * np.sin(t)], axis=1))
    with pytest.raises(an.AnnotateError) as err:
        an.cylinder_from_stroke(loop, VIEW)
    assert err.value.kind == "self_intersecting_spine"
    with pytest.raises(an.AnnotateError) as err:
        an.ellipsoid_from_stroke(stroke((100, 100), (400, 400), 30), VIEW)
    assert err.value.kind == "degenerate_ellipse"


def test_arrays_are_checked_at_the_boundary():
    with pytest.raises(ValueError, match=r"float64 array of shape \(n, 2\).*int64"):
        an.cylinder_from_stroke(np.zeros((5, 2), dtype=np.int64), VIEW)
    with pytest.raises(ValueError, match=r"shape \(5, 3\)"):
        an.cylinder_from_stroke(np.zeros((5, 3)), VIEW)
    spec = an.CylinderSpec()
    with pytest.raises(ValueError, match="spine"):
        spec.spine = np.zeros((4, 2), dtype=np.float32)
    with pytest.raises(TypeError, match="no field"):
        an.View(widht=3)


def test_ellipsoid_from_stroke():
    spec = an.ellipsoid_from_stroke(ellipse_stroke(500, 500, 150, 60), VIEW)
    assert spec.ellipse.major == pytest.approx(0.3, rel=1e-6)
    assert spec.ellipse.minor == pytest.approx(0.12, rel=1e-6)
    spec.tilt = 0.6
    el = an.solve_ellipsoid(spec)
    assert el.radii[1] == el.radii[2]
    # Silhouette width along the major axis is preserved by the tilt.
    a, b = el.radii[0], el.radii[1]
    assert math.sqrt((a * math.cos(0.6)) ** 2 + (b * math.sin(0.6)) ** 2) == pytest.approx(0.3, rel=1e-9)
    mesh = an.ellipsoid_surface(el)
    dn.validate_mesh(mesh.V, mesh.F)


def character():
    def cyl(pid, a, b, scale):
        spec = an.CylinderSpec(
            spine=an.resample_polyline(np.array([a, b], float), 48),
            scale_handles=[an.ScaleHandle(t=0.0, scale=scale), an.ScaleHandle(t=1.0, scale=scale)],
            tilt_handles=[an.TiltHandle(t=0.0, angle=0.0), an.TiltHandle(t=1.0, angle=0.0)],
            director_handles=[an.DirectorHandle(t=0.5, angle=0.0)],
        )
        return an.Primitive(id=pid, kind=an.PrimitiveKind.GENERALIZED_CYLINDER, cylinder=spec)

    body = cyl(1, (0.0, -0.5), (0.0, 0.5), 0.2)
    body.cylinder.director_handles = [an.DirectorHandle(t=0.5, angle=math.pi / 2)]  # sheet x = 0
    arm = cyl(2, (0.1, 0.3), (0.7, 0.3), 0.06)
    other = cyl(3, (-0.1, 0.3), (-0.5, 0.1), 0.06)
    other.cylinder.tilt_handles = [an.TiltHandle(t=0.0, angle=0.4), an.TiltHandle(t=1.0, angle=0.4)]
    connections = [
        an.Connection(first=2, second=1, curve=np.array([[0.15, 0.27], [0.15, 0.33]])),
        an.Connection(first=3, second=1, curve=np.array([[-0.12, 0.29]])),
    ]
    return an.Model(primitives=[body, arm, other], annotations=an.Annotations(connections=connections))


def test_build_model_with_annotations():
    model = character()
    ann = model.annotations
    ann.same_length = [an.SameLength(primitives=[2, 3])]
    ann.mirrors = [an.Mirror(sheet_owner=1, primitive=2)]
    model.annotations = ann
    result = an.build_model(model)
    assert len(result.parts) == 4
    lengths = {p.primitive: p.length for p in result.parts if p.mirror < 0}
    assert lengths[2] == pytest.approx(lengths[3], abs=1e-6)
    arm = next(p for p in result.parts if p.primitive == 2 and p.mirror < 0)
    copy = next(p for p in result.parts if p.primitive == 2 and p.mirror == 0)
    plane = result.mirror_planes[0]
    np.testing.assert_allclose(copy.V, an.reflect_across(arm.V, plane), atol=0)
    assert arm.translation[2] > 0.0  # the connection pulled it onto the body
    assert result.vertex_part.shape == (result.V.shape[0],)
    assert result.F.dtype == np.int32
    dn.validate_mesh(result.V, result.F)
    # The connection depth offset is exposed for live previews.
    body = next(p for p in result.parts if p.primitive == 1)
    offset = an.connection_depth_offset(
        an.SurfaceDepth(arm.V, arm.F), an.SurfaceDepth(body.V, body.F), np.array([[0.15, 0.3]])
    )
    assert offset == pytest.approx(an.SurfaceDepth(body.V, body.F).at(np.array([0.15, 0.3]))
                                   - an.SurfaceDepth(arm.V, arm.F).at(np.array([0.15, 0.3])))


def test_model_errors():
    model = character()
    ann = model.annotations
    ann.connections = ann.connections + [an.Connection(first=2, second=3, curve=np.array([[0.0, 0.3]]))]
    model.annotations = ann
    with pytest.raises(an.AnnotateError) as err:
        an.build_model(model)
    assert err.value.kind == "cyclic_connections"

    model = character()
    ann = model.annotations
    ann.mirrors = [an.Mirror(sheet_owner=1, primitive=9)]
    model.annotations = ann
    with pytest.raises(an.AnnotateError, match="9") as err:
        an.build_model(model)
    assert err.value.kind == "missing_primitive"


def test_model_builder_caches_unchanged_primitives():
    model = character()
    builder = an.ModelBuilder()
    first = builder.build(model)
    assert builder.surfaces_generated == 3
    again = builder.build(model)
    assert builder.surfaces_generated == 0
    np.testing.assert_array_equal(again.V, first.V)
    prims = model.primitives
    prims[1].cylinder.tilt_handles = [an.TiltHandle(t=0.0, angle=0.3), an.TiltHandle(t=1.0, angle=0.0)]
    model.primitives = prims
    builder.build(model)
    assert builder.surfaces_generated == 1


def test_added_handles_are_kept_in_t_order():
    spec = an.cylinder_from_stroke(stroke((200, 500), (800, 500)), VIEW)
    spec = an.add_scale_handle(an.add_scale_handle(spec, 0.7), 0.3)
    assert [h.t for h in spec.scale_handles] == [0.0, 0.3, 0.7, 1.0]
    spec = an.add_tilt_handle(an.add_tilt_handle(spec, 0.8), 0.2)
    assert [h.t for h in spec.tilt_handles] == [0.0, 0.2, 0.8, 1.0]
    spec = an.add_director_handle(spec, 0.1)
    assert [h.t for h in spec.director_handles] == [0.1, 0.5]


def test_ellipsoid_sheet_through_or_across_the_long_axis():
    e = an.Ellipse2(center=np.array([0.3, 0.1]), major=0.4, minor=0.2, angle=math.pi / 2)  # a tall head
    spec = an.EllipsoidSpec(ellipse=e, tilt=0.3, depth=0.0)
    across = an.ellipsoid_symmetry_plane(an.solve_ellipsoid(spec))
    np.testing.assert_allclose(across.normal, [0.0, math.cos(0.3), math.sin(0.3)], atol=1e-12)  # the long axis
    spec.sheet = an.EllipsoidSheet.THROUGH_LONG_AXIS
    through = an.ellipsoid_symmetry_plane(an.solve_ellipsoid(spec))
    np.testing.assert_allclose(through.normal, [-1.0, 0.0, 0.0], atol=1e-12)  # left-right, in the image plane
    np.testing.assert_allclose(through.point, [0.3, 0.1, 0.0], atol=1e-12)


def test_mirror_with_or_without_the_attached_chain():
    model = character()
    hand = an.CylinderSpec(spine=an.resample_polyline(np.array([[0.7, 0.3], [0.9, 0.3]]), 24),
                           scale_handles=[an.ScaleHandle(t=0.0, scale=0.04), an.ScaleHandle(t=1.0, scale=0.04)],
                           tilt_handles=[an.TiltHandle(t=0.0, angle=0.0), an.TiltHandle(t=1.0, angle=0.0)],
                           director_handles=[an.DirectorHandle(t=0.5, angle=0.0)])
    model.primitives = model.primitives + [an.Primitive(id=4, kind=an.PrimitiveKind.GENERALIZED_CYLINDER,
                                                        cylinder=hand)]
    ann = model.annotations
    ann.connections = ann.connections + [an.Connection(first=4, second=2, curve=np.array([[0.7, 0.3]]))]
    ann.mirrors = [an.Mirror(sheet_owner=1, primitive=2)]
    model.annotations = ann
    assert [p.primitive for p in an.build_model(model).parts if p.mirror == 0] == [2, 4]  # the arm and its hand
    ann.mirrors = [an.Mirror(sheet_owner=1, primitive=2, with_attached=False)]
    model.annotations = ann
    result = an.build_model(model)
    copies = [p for p in result.parts if p.mirror == 0]
    assert [p.primitive for p in copies] == [2] and copies[0].parent == 0  # the arm alone, on the body
    arm = next(p for p in result.parts if p.primitive == 2 and p.mirror < 0)
    np.testing.assert_allclose(copies[0].V, an.reflect_across(arm.V, result.mirror_planes[0]), atol=0)


def test_junction_weights_are_one_on_the_intersection_and_zero_beyond_the_radius():
    V0, F0 = dn.icosphere(3)
    V0 = np.ascontiguousarray(V0 * 0.5)
    left = (np.ascontiguousarray(V0 - [0.35, 0.0, 0.0]), F0)
    right = (np.ascontiguousarray(V0 + [0.35, 0.0, 0.0]), F0)
    # Points on the intersection circle (x = 0, radius sqrt(0.25 - 0.35^2)), on the far caps, and between.
    r = math.sqrt(0.25 - 0.35 ** 2)
    P = np.array([[0.0, r, 0.0], [0.0, 0.0, r], [-0.85, 0.0, 0.0], [0.85, 0.0, 0.0]])
    w = an.junction_weights(P, [left, right], 0.1)
    assert w[0] == pytest.approx(1.0, abs=0.05) and w[1] == pytest.approx(1.0, abs=0.05)  # (mesh facets)
    assert w[2] == 0.0 and w[3] == 0.0
    assert np.all(an.junction_weights(P, [left], 0.1) == 0.0)  # one part: no junction
    with pytest.raises(an.AnnotateError) as err:
        an.junction_weights(P, [left, right], 0.0)
    assert err.value.kind == "invalid_argument"


def test_blend_junctions_moves_only_the_band_around_a_junction():
    V0, F0 = dn.icosphere(3)
    V0 = np.ascontiguousarray(V0 * 0.5)
    parts = [(np.ascontiguousarray(V0 - [0.35, 0.0, 0.0]), F0), (np.ascontiguousarray(V0 + [0.35, 0.0, 0.0]), F0)]
    V = np.vstack([parts[0][0], parts[1][0]])
    F = np.vstack([F0, F0 + len(V0)])
    out = an.blend_junctions(V, F, parts, 0.1, 20)
    moved = np.linalg.norm(out - V, axis=1) > 0
    weights = an.junction_weights(V, parts, 0.1)
    np.testing.assert_array_equal(moved, weights > 0)  # exactly the vertices within the radius of a junction
    assert moved.any() and not moved.all()
    np.testing.assert_array_equal(an.blend_junctions(V, F, parts, 0.1, 0), V)
    with pytest.raises(an.AnnotateError):
        an.blend_junctions(V, np.array([[0, 0, 1]], dtype=np.int32), parts, 0.1, 1)


def test_radius_from_alpha_is_half_the_local_width():
    alpha = np.zeros((100, 200), dtype=np.float32)
    alpha[40:60, 20:180] = 1.0  # a bar 20 px thick
    r = an.radius_from_alpha(stroke((30, 50), (170, 50)), alpha)
    assert r == pytest.approx(10.0, abs=0.5)
    assert an.radius_from_alpha(stroke((30, 90), (170, 90)), alpha) is None  # off the shape
    with pytest.raises(ValueError):
        an.radius_from_alpha(stroke((30, 50), (170, 50)), alpha.astype(np.float64))
