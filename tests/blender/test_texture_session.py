"""texture.api, the Python API the modal tools call per mouse move:
live constraints never refactor, the API and the operators agree, revert
and the cache's staleness checks (vertex edits, undo of remove/reorder)."""

import importlib

import bpy
import numpy as np
import pytest

from test_texture_support import (assert_same_state, curved_grid, layer_state, loop_uvs, point_above, positions,
                                  shown_alpha, texture_api, textured_grid, uv_at, window_override, write_image)


@pytest.fixture
def textured(addon, tmp_path):
    return textured_grid(tmp_path)


def P(SurfacePoint, obj, x, y):
    return SurfacePoint.of(*point_above(obj, x, y))


def test_live_drag_is_exact_every_move_and_never_refactors(addon, textured):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    s = session.get_session(obj)
    h = s.begin_live_constraint(P(SurfacePoint, obj, 0.0, 0.0))
    grabbed = s.live_texture_point(h)
    factorizations = s.native.factorizations
    for t in np.linspace(0.0, 1.0, 12):
        target = P(SurfacePoint, obj, 0.12 * t, 0.06 * t)
        s.move_live_constraint(h, target)
        np.testing.assert_allclose(s.uv_at(target), grabbed, atol=1e-9)
    s.write_uvs()
    np.testing.assert_allclose(uv_at(obj, obj.data.depict_texture.layers[0].uv_map, *point_above(obj, 0.12, 0.06)),
                               grabbed, atol=1e-6)
    # A second live constraint, both moving in one solve.
    h2 = s.begin_live_constraint(P(SurfacePoint, obj, -0.3, 0.0))
    second = s.live_texture_point(h2)
    a, b = P(SurfacePoint, obj, 0.1, 0.1), P(SurfacePoint, obj, -0.35, -0.05)
    s.move_live_constraints([h, h2], [a, b])
    np.testing.assert_allclose(s.uv_at(a), grabbed, atol=1e-9)
    np.testing.assert_allclose(s.uv_at(b), second, atol=1e-9)
    assert s.native.factorizations == factorizations  # dragging never refactors
    with pytest.raises(session.TextureOperationError, match="Release or cancel"):
        s.commit()
    s.cancel_live_constraint(h2)
    pin = s.release_to_pin(h)
    assert pin.uid == h and s.live_constraints == ()
    s.commit()
    layer = obj.data.depict_texture.layers[0]
    assert len(layer.pins) == 1 and tuple(layer.pins[0]["texture_point"]) == tuple(grabbed)


def test_api_and_operator_agree(addon, textured, tmp_path):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    start, end = point_above(obj, 0.05, 0.0), point_above(obj, 0.15, 0.08)
    assert bpy.ops.depict.drag_texture(face=start[0], barycentric=start[1], face_to=end[0],
                                       barycentric_to=end[1]) == {'FINISHED'}
    by_operator = loop_uvs(obj.data, obj.data.depict_texture.layers[0].uv_map).copy()
    bpy.ops.depict.remove_pin(index=0)
    s = session.get_session(obj)
    h = s.begin_live_constraint(SurfacePoint.of(*start))
    s.move_live_constraint(h, SurfacePoint.of(*end))
    s.release_to_pin(h)
    s.commit()
    np.testing.assert_array_equal(loop_uvs(obj.data, obj.data.depict_texture.layers[0].uv_map), by_operator)


def test_revert_returns_to_the_last_commit(addon, textured):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    state = layer_state(obj)
    s = session.get_session(obj)
    h = s.begin_live_constraint(P(SurfacePoint, obj, 0.0, 0.0))
    s.move_live_constraint(h, P(SurfacePoint, obj, 0.1, 0.0))
    s.write_uvs()
    s.airbrush_dab(P(SurfacePoint, obj, 0.0, 0.0), 0.2, 0.5)
    assert np.abs(loop_uvs(obj.data, obj.data.depict_texture.layers[0].uv_map) - state["uv"]).max() > 1e-3
    s.revert()
    assert_same_state(state, layer_state(obj))
    assert s.live_constraints == () and len(s.pins) == 0
    mask = obj.data.depict_texture.layers[0].mask
    alpha = np.empty(mask.size[0] * mask.size[1] * 4, dtype=np.float32)
    mask.pixels.foreach_get(alpha)
    assert np.all(alpha[3::4] == 1.0)
    # A preview shows a similarity without storing anything.
    arrays = importlib.import_module(addon.__name__ + ".texture.arrays")
    s.preview_similarity(arrays.image_motion(translate=(0.2, 0.0), aspect=s.aspect))
    assert np.abs(loop_uvs(obj.data, obj.data.depict_texture.layers[0].uv_map) - state["uv"]).max() > 0.1
    assert obj.data.depict_texture.layers[0].state_token == state["token"]
    s.revert()
    assert_same_state(state, layer_state(obj))


def test_moved_vertices_rebuild_the_session(addon, textured):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    s = session.get_session(obj)
    assert session.get_session(obj) is s  # nothing changed: the cached session
    V = positions(obj.data)
    V[:, 2] *= 1.5
    obj.data.vertices.foreach_set("co", V.ravel())
    obj.data.update()
    rebuilt = session.get_session(obj)
    assert rebuilt is not s
    np.testing.assert_allclose(rebuilt.geometry.V, V)
    # A topology change is reported, not silently misread.
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    bpy.ops.mesh.subdivide()
    bpy.ops.object.mode_set(mode='OBJECT')
    with pytest.raises(session.TextureOperationError, match="topology of mesh 'Curved' changed"):
        session.get_session(obj)
    with pytest.raises(RuntimeError, match="topology of mesh 'Curved' changed"):
        bpy.ops.depict.make_plastic()


def test_undo_of_remove_and_reorder(addon, textured, tmp_path):
    second = write_image(tmp_path / "second.png", 16, 16)
    with window_override():
        obj = textured
        name = obj.name
        face, bary = point_above(obj, 0.3, 0.3)
        bpy.ops.depict.add_texture(filepath=second, face=face, barycentric=bary, height=0.3)
        obj = bpy.data.objects[name]
        uids = [layer.uid for layer in obj.data.depict_texture.layers]
        states = [layer_state(obj, 0), layer_state(obj, 1)]
        bpy.ops.ed.undo_push(message="two layers")
        assert bpy.ops.depict.move_texture_layer('EXEC_DEFAULT', True, direction='DOWN') == {'FINISHED'}
        obj = bpy.data.objects[name]
        assert [layer.uid for layer in obj.data.depict_texture.layers] == uids[::-1]
        bpy.ops.ed.undo()
        obj = bpy.data.objects[name]
        assert [layer.uid for layer in obj.data.depict_texture.layers] == uids
        assert bpy.ops.depict.remove_texture('EXEC_DEFAULT', True, layer=0) == {'FINISHED'}
        obj = bpy.data.objects[name]
        assert [layer.uid for layer in obj.data.depict_texture.layers] == uids[1:]
        bpy.ops.ed.undo()
        obj = bpy.data.objects[name]
        assert [layer.uid for layer in obj.data.depict_texture.layers] == uids
        for i in range(2):
            assert_same_state(states[i], layer_state(obj, i))
        nodes = obj.data.depict_texture.material.node_tree.nodes
        assert all(f"Depict {uid} image" in nodes for uid in uids)
        # Edits work on both restored layers.
        for i in range(2):
            start = point_above(obj, 0.0, 0.0) if i == 0 else point_above(obj, 0.3, 0.3)
            assert bpy.ops.depict.add_pin(layer=i, face=start[0], barycentric=start[1]) == {'FINISHED'}


def test_each_texture_keeps_its_own_state(addon, textured, tmp_path):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    second = write_image(tmp_path / "second.png", 32, 32)
    face, bary = point_above(obj, 0.2, 0.2)
    bpy.ops.depict.add_texture(filepath=second, face=face, barycentric=bary, height=0.5, up=(0.0, 1.0, 0.0))
    untouched = layer_state(obj, 1)
    a, b = point_above(obj, 0.1, 0.1), point_above(obj, 0.15, 0.15)
    assert bpy.ops.depict.drag_texture(layer=0, face=a[0], barycentric=a[1], face_to=b[0],
                                       barycentric_to=b[1]) == {'FINISHED'}
    assert bpy.ops.depict.glue_texture(layer=0, stroke=[{"name": "", "face": point_above(obj, -0.2, 0.0)[0],
                                                         "barycentric": (1 / 3, 1 / 3, 1 / 3),
                                                         "location": (-1, -1)}], radius=0.1) == {'FINISHED'}
    assert bpy.ops.depict.make_plastic(layer=0) == {'FINISHED'}
    assert_same_state(untouched, layer_state(obj, 1))
    assert layer_state(obj, 0)["metric"] == 'TEXTURE' and untouched["metric"] == 'SURFACE'


def test_default_point_is_under_the_view_centre_else_nearest_to_the_cursor(addon, tmp_path):
    session, SurfacePoint = texture_api(addon)
    picking = importlib.import_module(addon.__name__ + ".texture.picking")
    common = importlib.import_module(addon.__name__ + ".texture.operators.common")
    path = write_image(tmp_path / "picture.png", 32, 32)
    obj = curved_grid(16)
    region, rv3d = common.find_view(bpy.context)
    geo = session.mesh_geometry(addon.native.load(), obj)
    centre = picking.pick_region(geo, obj, region, rv3d, (region.width / 2, region.height / 2))
    assert bpy.ops.depict.add_texture(filepath=path, height=0.3) == {'FINISHED'}
    layer = obj.data.depict_texture.layers[0]
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, centre.face, centre.barycentric), [0.5, 0.5], atol=1e-6)
    live = session.get_session(obj)
    assert addon.native.load().texture.texture_inside_patch(live.patch, np.ascontiguousarray(live.uv))
    # Out of the view: the point nearest to the 3D cursor.
    obj.location = (50.0, 0.0, 0.0)
    bpy.context.scene.cursor.location = (50.6, 0.4, 1.0)
    bpy.context.view_layer.update()
    assert bpy.ops.depict.add_texture(filepath=path, height=0.3) == {'FINISHED'}
    layer = obj.data.depict_texture.layers[1]
    near = session.surface_point_near(obj, (50.6, 0.4, 1.0))
    # float32 world matrices at 50 units from the origin: ~50 * 6e-8 of rounding
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, near.face, near.barycentric), [0.5, 0.5], atol=2e-5)
    cursor_local = np.array([0.6, 0.4, 1.0])
    nearest = np.linalg.norm(live.geometry.positions([near])[0] - cursor_local)
    assert nearest <= np.linalg.norm(positions(obj.data) - cursor_local, axis=1).min() + 1e-6


def test_airbrush_without_upload_then_flush(addon, textured):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    s = session.get_session(obj)
    mask = obj.data.depict_texture.layers[0].mask

    s.airbrush_dab(SurfacePoint.of(*point_above(obj, 0.0, 0.0)), 0.2, 0.5, write=False)
    assert np.all(shown_alpha(mask) == 1.0)  # not uploaded yet
    edited = s.mask_pixels()[..., 3].ravel().copy()
    assert edited.min() < 0.7
    s.flush_mask()
    np.testing.assert_array_equal(shown_alpha(mask), edited)
    token = obj.data.depict_texture.layers[0].mask_token
    s.commit()
    assert obj.data.depict_texture.layers[0].mask_token != token and mask.packed_file is not None


def test_airbrush_stroke_uploads_every_few_dabs_and_the_rest_when_it_ends(addon, textured):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    s = session.get_session(obj)
    mask = obj.data.depict_texture.layers[0].mask

    stroke = s.airbrush_stroke(flush_every=3)
    edited = []
    for k, x in enumerate(np.linspace(-0.2, 0.2, 7)):
        stroke.dab(P(SurfacePoint, obj, x, 0.0), 0.1, 0.3)
        edited.append(s.mask_pixels()[..., 3].ravel().copy())
        assert stroke.dabs == k + 1 and stroke.uploads == (k + 1) // 3
    # Blender's image shows the buffer as it was at the last upload (dabs 3 and 6), not after every dab.
    np.testing.assert_array_equal(shown_alpha(mask), edited[5])
    assert np.any(edited[6] != edited[5])
    stroke.finish()
    assert stroke.uploads == 3
    np.testing.assert_array_equal(shown_alpha(mask), edited[6])  # nothing lost at the end
    stroke.finish()
    assert stroke.uploads == 3  # nothing new to show: no upload
    with pytest.raises(ValueError, match="flush_every"):
        s.airbrush_stroke(flush_every=0)


def test_nearest_pin_in_the_view(addon, textured):
    session, SurfacePoint = texture_api(addon)
    common = importlib.import_module(addon.__name__ + ".texture.operators.common")
    obj = textured
    region, rv3d = common.find_view(bpy.context)
    s = session.get_session(obj)
    assert s.nearest_pin(region, rv3d, (0.0, 0.0)) is None
    a = s.add_pin(P(SurfacePoint, obj, -0.3, 0.0))
    b = s.add_pin(P(SurfacePoint, obj, 0.3, 0.1))
    xy = s.project(region, rv3d, s.geometry.positions([b.point]))[0]
    assert s.nearest_pin(region, rv3d, xy + (3.0, -2.0)).uid == b.uid
    assert s.nearest_pin(region, rv3d, xy + (40.0, 0.0), max_distance=12.0) is None
    assert s.nearest_pin(region, rv3d, s.project(region, rv3d, s.geometry.positions([a.point]))[0]).uid == a.uid


def test_cached_session_skips_the_mesh_check_until_the_state_changes(addon, textured, monkeypatch):
    session, SurfacePoint = texture_api(addon)
    obj = textured
    s = session.get_session(obj)
    calls = []
    geometry = importlib.import_module(addon.__name__ + ".texture.geometry")  # where get_session looks it up
    real = geometry.mesh_geometry
    monkeypatch.setattr(geometry, "mesh_geometry", lambda *args: calls.append(1) or real(*args))
    assert session.cached_session(obj) is s and not calls  # per redraw: no triangulation, no hashing
    s.add_pin(P(SurfacePoint, obj, 0.1, 0.0))
    s.commit()  # the session's own commit: it still is the stored state
    assert session.cached_session(obj) is s and not calls
    obj.data.depict_texture.layers[0].state_token += 1  # stored state changed elsewhere (undo, a reload)
    rebuilt = session.cached_session(obj)
    assert calls and rebuilt is not s
