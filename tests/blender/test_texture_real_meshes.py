"""Texture tools on real scanned meshes (tests/real_data.py, libcgal-demo's
data): the UV write-back a drag pays per move, folds as the UV map shows
them, glue over a pin, two-point placement, the default size."""

import importlib

import bpy
import numpy as np
import pytest

import real_data
from test_registration import draw_panel
from test_texture_support import loop_uvs, mesh_object, texture_api, triangles, window_override, write_image

pytestmark = pytest.mark.skipif(not real_data.available(), reason="libcgal-demo's data is not installed")


def real_object(name):
    return mesh_object(name, *real_data.mesh(name))


def textured(addon, tmp_path, name, **size):
    """Real mesh ``name`` with a texture added at the surface point nearest to its centroid."""
    session, _ = texture_api(addon)
    obj = real_object(name)
    V = np.array([v.co for v in obj.data.vertices])
    centre = session.surface_point_near(obj, V.mean(axis=0))
    path = write_image(tmp_path / "real.png", 64, 64)
    assert bpy.ops.depict.add_texture(filepath=path, face=centre.face, barycentric=centre.barycentric,
                                      **size) == {'FINISHED'}
    return obj, centre


@pytest.fixture
def human(addon, tmp_path):
    return textured(addon, tmp_path, "human")


@pytest.fixture
def head(addon, tmp_path):
    # A picture 0.1 of the bounding diagonal high: the default (from the view) depends on the release.
    V, _ = real_data.mesh("head")
    return textured(addon, tmp_path, "head", height=0.1 * float(np.linalg.norm(np.ptp(V, axis=0))))


def drag_far(addon, live, start, fraction):
    """A live constraint from ``start`` to the patch vertex nearest to ``fraction`` of the patch's size away."""
    arrays = importlib.import_module(addon.__name__ + ".texture.arrays")
    _, SurfacePoint = texture_api(addon)
    geo = live.geometry
    P = geo.V[live.patch_vertices]
    goal = geo.positions([start])[0] + fraction * np.ptp(P, axis=0) * (1.0, 0.3, 0.0)
    vertex = int(live.patch_vertices[np.argmin(np.linalg.norm(P - goal, axis=1))])
    target = SurfacePoint.of(*arrays.corner_point(geo.F, live.patch_faces, vertex))
    handle = live.begin_live_constraint(start)
    live.move_live_constraint(handle, target)
    return handle


@pytest.mark.parametrize("scan", ["human", "head"])
def test_uv_write_back_writes_what_a_full_rewrite_would(addon, scan, request):
    # On the human scan the placement squeezes parts of the patch by 1e-7 in
    # area; a small drag there must still move the texture (not be held by
    # the fold repair).
    session, _ = texture_api(addon)
    arrays = importlib.import_module(addon.__name__ + ".texture.arrays")
    obj, centre = request.getfixturevalue(scan)
    live = session.get_session(obj)
    added = loop_uvs(obj.data, live.layer.uv_map).copy()
    handle = drag_far(addon, live, centre, 0.05)
    live.write_uvs()
    live.move_live_constraint(handle, session.surface_point_near(obj, live.geometry.positions([centre])[0]))
    live.write_uvs()
    live.move_live_constraint(handle, session.surface_point_near(
        obj, live.geometry.positions([centre])[0] + (0.01, 0.02, 0.0)))
    live.write_uvs()
    full = arrays.loop_uvs(live.geometry.loop_vertex, live.loop_inside, live.patch_vertices, live.uv)
    shown = loop_uvs(obj.data, live.layer.uv_map)
    np.testing.assert_array_equal(shown, full)
    assert np.abs(shown - added).max() > 1e-4, "the drag moved the texture"
    assert not live.clamped and len(live.flipped_faces()) == 0
    assert np.all(shown[~live.loop_inside] == arrays.OUTSIDE_UV)
    live.cancel_live_constraint(handle)
    live.revert()
    np.testing.assert_array_equal(loop_uvs(obj.data, live.layer.uv_map), added)


def signed_areas_shown(obj, uv_map):
    """Twice the signed area of every loop triangle in the UV map as Blender holds it (float32)."""
    _, L = triangles(obj.data)
    T = loop_uvs(obj.data, uv_map).astype(np.float64)[L]
    e1, e2 = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    return e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]


def test_flipped_faces_are_the_inside_out_triangles_of_the_uv_map(addon, human):
    session, _ = texture_api(addon)
    core = addon.native.load()
    obj, centre = human
    live = session.get_session(obj)
    assert obj.data.depict_texture.layers[0].flipped_triangles == len(live.flipped_faces())
    handle = drag_far(addon, live, centre, 0.4)
    live.write_uvs()
    flipped = live.flipped_faces()
    assert flipped.dtype == np.int32 and np.all(np.diff(flipped) > 0)
    assert len(flipped) == core.texture.count_flipped_triangles(np.ascontiguousarray(live.patch.F),
                                                                 np.ascontiguousarray(live.native.uv()))
    areas = signed_areas_shown(obj, live.layer.uv_map)[live.patch_faces]
    # float32 UVs: compare away from zero area.
    clear = np.abs(areas) > 1e-9
    np.testing.assert_array_equal(np.isin(live.patch_faces, flipped)[clear], (areas <= 0.0)[clear])
    live.release_to_pin(handle)
    live.commit()
    count = obj.data.depict_texture.layers[0].flipped_triangles
    assert count == len(live.flipped_faces())
    labels = [text for kind, text in draw_panel("DEPICT_PT_texture").log if kind == "label"]
    if count:
        assert any(text.startswith(f"{count} flipped triangle") for text in labels), labels
    else:
        assert "No flipped triangles" in labels


def test_glue_over_a_pin_says_so_and_undo_brings_it_back(addon, human):
    session, _ = texture_api(addon)
    obj, centre = human
    layer = obj.data.depict_texture.layers[0]
    assert bpy.ops.depict.add_pin(face=centre.face, barycentric=centre.barycentric) == {'FINISHED'}
    assert len(layer.pins) == 1
    live = session.get_session(obj)
    absorbed = []
    live.glue_stroke([centre], radius=0.02, absorbed_pins=absorbed)
    assert [p.uid for p in absorbed] == [layer.pins[0].uid] and not live.pins
    assert "Ctrl+Z" in session.absorbed_warning(absorbed)
    assert session.absorbed_warning([]) is None
    live.revert()
    assert len(session.get_session(obj).pins) == 1
    stroke = [{"name": "", "face": centre.face, "barycentric": centre.barycentric, "location": (-1.0, -1.0)}]
    with window_override():
        bpy.ops.ed.undo_push(message="pinned")
        assert bpy.ops.depict.glue_texture('EXEC_DEFAULT', True, stroke=stroke, radius=0.02) == {'FINISHED'}
        layer = obj.data.depict_texture.layers[0]
        assert len(layer.pins) == 0 and len(layer.glues) == 1
        bpy.ops.ed.undo()
    layer = bpy.data.objects["human"].data.depict_texture.layers[0]
    assert len(layer.pins) == 1 and len(layer.glues) == 0


def test_two_point_placement_on_a_real_mesh_is_exact(addon, human):
    session, _ = texture_api(addon)
    obj, centre = human
    live = session.get_session(obj)
    at = live.geometry.positions([centre])[0]
    second = session.surface_point_near(obj, at + (0.02, 0.01, 0.0))
    assert live.in_patch(second)
    assert bpy.ops.depict.place_texture(face=centre.face, barycentric=centre.barycentric, face_2=second.face,
                                        barycentric_2=second.barycentric, texture_point=(0.2, 0.5),
                                        texture_point_2=(0.7, 0.6)) == {'FINISHED'}
    live = session.get_session(obj)
    np.testing.assert_allclose(live.uv_at(centre), (0.2, 0.5), atol=1e-9)
    np.testing.assert_allclose(live.uv_at(second), (0.7, 0.6), atol=1e-9)


def test_default_height_is_a_fraction_of_the_view_at_most_of_the_mesh(addon):
    session, _ = texture_api(addon)
    core = addon.native.load()
    obj = real_object("head")
    geo = session.mesh_geometry(core, obj)
    diagonal = float(np.linalg.norm(np.ptp(geo.V, axis=0)))
    fraction = session.DEFAULT_HEIGHT_FRACTION
    assert session.default_height(geo) == pytest.approx(fraction * diagonal)
    assert session.default_height(geo, 0.1 * diagonal) == pytest.approx(fraction * 0.1 * diagonal)
    assert session.default_height(geo, 10.0 * diagonal) == pytest.approx(fraction * diagonal)
    assert session.default_height(geo, None) == session.default_height(geo, 0.0)


def test_default_point_is_the_visible_surface_nearest_the_view_centre(addon, tmp_path):
    """With the view's centre off the mesh, Add Texture centres the texture on the surface drawn nearest
    to it (not at the 3D cursor): the image centre shows within a few pixels of the nearest vertex."""
    session, _ = texture_api(addon)
    common = importlib.import_module(addon.__name__ + ".texture.operators.common")
    picking = importlib.import_module(addon.__name__ + ".texture.picking")
    area, region, rv3d = common.find_view_area(bpy.context)
    if region is None:
        pytest.skip("no 3D viewport in this Blender")
    obj = real_object("cow")
    obj.scale = (0.5, 0.5, 0.5)
    centre = np.array([region.width / 2, region.height / 2])
    # Move the cow a third of the region to the right of the view's centre, at the depth of the origin.
    from bpy_extras import view3d_utils
    obj.location = view3d_utils.region_2d_to_location_3d(region, rv3d, tuple(centre + (region.width / 3, 0.0)),
                                                         (0.0, 0.0, 0.0))
    bpy.context.view_layer.update()
    geo = session.mesh_geometry(addon.native.load(), obj)
    screen = picking.project(obj, region, rv3d, geo.V)
    nearest = float(np.linalg.norm(screen - centre, axis=1).min())
    assert nearest > 50.0, "the view's centre is off the mesh"
    # The 3D cursor beyond the cow's far side: where the texture went before (the surface nearest to it).
    bpy.context.scene.cursor.location = view3d_utils.region_2d_to_location_3d(
        region, rv3d, tuple(centre + (0.48 * region.width, 0.0)), (0.0, 0.0, 0.0))
    path = write_image(tmp_path / "offside.png", 32, 32)
    assert bpy.ops.depict.add_texture(filepath=path) == {'FINISHED'}
    live = session.get_session(obj)
    uv = live.uv
    middle = live.patch_vertices[np.argmin(np.linalg.norm(uv - 0.5, axis=1))]
    shown_at = picking.project(obj, region, rv3d, geo.V[middle][None, :])[0]
    assert abs(float(np.linalg.norm(shown_at - centre)) - nearest) < 15.0


def test_a_radius_ring_over_a_pin_says_so(addon, human):
    """The radius widget's ring is glue too: a pin whose triangle it covers is absorbed, and reported."""
    session, _ = texture_api(addon)
    obj, centre = human
    live = session.get_session(obj)
    pin = live.add_pin(centre)
    geo = live.geometry
    at = geo.positions([centre])[0]
    ring_radius = 4.0 * float(np.linalg.norm(geo.V[geo.F[centre.face]] - at, axis=1).max())
    grab = session.surface_point_near(obj, at + (ring_radius, 0.0, 0.0))
    absorbed = []
    handle = live.begin_live_constraint(grab, ring_faces=live.ring_faces_scene(grab, float(np.linalg.norm(
        geo.positions([grab])[0] - at))), absorbed_pins=absorbed)
    assert centre.face in live.glued_faces()
    assert [p.uid for p in absorbed] == [pin.uid] and not live.pins
    live.cancel_live_constraint(handle)
