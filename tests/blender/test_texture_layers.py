"""Texture layers (thesis ch. 1): Add Texture, the layered material, two-point
placement and transforms, remove/reorder, save & reopen, undo, bad input."""

import bpy
import numpy as np
import pytest

from test_texture_support import (assert_same_state, curved_grid, file_digest, layer_state, loop_uvs, point_above,
                                  texture_api, triangles, uv_at, window_override, write_image)

HANDLE_HEIGHT = 0.6  # a 2:1 picture on a torus (tube radius 0.25): the first patch is a disk, the next wraps the tube


@pytest.fixture
def picture(tmp_path):
    return write_image(tmp_path / "picture.png", 64, 32)


def add(obj, path, x=0.0, y=0.0, height=0.8, up=(0.0, 1.0, 0.0), **kw):
    face, bary = point_above(obj, x, y)
    return bpy.ops.depict.add_texture(filepath=path, face=face, barycentric=bary, height=height, up=up, **kw)


def test_add_texture_creates_uv_map_mask_and_material(addon, picture):
    obj = curved_grid(24)
    digest = file_digest(picture)
    assert add(obj, picture) == {'FINISHED'}
    mesh = obj.data
    settings = mesh.depict_texture
    assert len(settings.layers) == 1 and settings.active_index == 0
    layer = settings.layers[0]
    assert layer.image.filepath and layer.image.packed_file is None  # the user's file is linked, not copied
    assert layer.aspect == pytest.approx(2.0)
    # The image centre is on the picked point, exactly.
    face, bary = point_above(obj, 0.0, 0.0)
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, face, bary), [0.5, 0.5], atol=1e-6)
    # Image height 0.8 and width 1.6 (aspect 2): v changes by ~1 over 0.8 mesh units upwards.
    f_up, b_up = point_above(obj, 0.0, 0.2)
    f_right, b_right = point_above(obj, 0.2, 0.0)
    du = uv_at(obj, layer.uv_map, f_right, b_right) - [0.5, 0.5]
    dv = uv_at(obj, layer.uv_map, f_up, b_up) - [0.5, 0.5]
    assert np.linalg.norm(dv) == pytest.approx(0.2 / 0.8, rel=0.05)
    assert np.linalg.norm(du) == pytest.approx(0.2 / 1.6, rel=0.05)
    # Patch = whole polygons; outside it every loop is far outside the image (clipped).
    patch = np.asarray(layer["patch_faces"])
    F, L = triangles(mesh)
    uv = loop_uvs(mesh, layer.uv_map)
    inside_loops = np.zeros(len(uv), dtype=bool)
    inside_loops[L[patch].ravel()] = True
    assert np.all(uv[~inside_loops] < -1.0)
    assert 0 < patch.size < F.shape[0]
    # The whole image lies on the patch: the patch's boundary UVs surround [0, 1]^2.
    assert uv[inside_loops].min(axis=0).max() < 0.0 and uv[inside_loops].max(axis=0).min() > 1.0
    # Mask: packed float image, opaque, same shape as the picture.
    mask = layer.mask
    assert mask.packed_file is not None and mask.is_float and tuple(mask.size) == (64, 32)
    alpha = np.empty(64 * 32 * 4, dtype=np.float32)
    mask.pixels.foreach_get(alpha)
    assert np.all(alpha[3::4] == 1.0)
    # One material in the first slot: image and mask through the layer's UV map, clipped.
    material = mesh.materials[0]
    assert material == settings.material and len(mesh.materials) == 1
    nodes = material.node_tree.nodes
    image_node = nodes[f"Depict {layer.uid} image"]
    mask_node = nodes[f"Depict {layer.uid} mask"]
    assert image_node.image == layer.image and mask_node.image == mask
    assert image_node.extension == 'CLIP' and mask_node.extension == 'CLIP'
    assert nodes[f"Depict {layer.uid} uv"].uv_map == layer.uv_map
    bsdf = next(n for n in nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    assert bsdf.inputs["Base Color"].links[0].from_node == nodes[f"Depict {layer.uid} mix"]
    assert file_digest(picture) == digest


def test_image_without_alpha_and_quads_or_triangles(addon, tmp_path):
    color = np.ones((16, 16, 4), dtype=np.float32)
    color[..., :3] = 0.25
    path = tmp_path / "opaque.jpg"
    image = bpy.data.images.new("tmp", 16, 16)
    image.pixels.foreach_set(color.ravel())
    image.filepath_raw = str(path)
    image.file_format = 'JPEG'
    image.save()
    bpy.data.images.remove(image)
    obj = curved_grid(16, triangulate=True)
    assert add(obj, str(path)) == {'FINISHED'}
    layer = obj.data.depict_texture.layers[0]
    assert layer.aspect == pytest.approx(1.0)
    face, bary = point_above(obj, 0.0, 0.0)
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, face, bary), [0.5, 0.5], atol=1e-6)


def test_two_point_placement_puts_texture_points_on_surface_points(addon, picture):
    obj = curved_grid(24)
    add(obj, picture)
    layer = obj.data.depict_texture.layers[0]
    p1, p2 = point_above(obj, -0.25, 0.1), point_above(obj, 0.3, -0.15)
    t1, t2 = (0.2, 0.35), (0.75, 0.6)
    assert bpy.ops.depict.place_texture(face=p1[0], barycentric=p1[1], face_2=p2[0], barycentric_2=p2[1],
                                        texture_point=t1, texture_point_2=t2) == {'FINISHED'}
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, *p1), t1, atol=1e-6)
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, *p2), t2, atol=1e-6)


def test_placement_keeps_pins_and_agrees_with_the_api(addon, picture):
    session, SurfacePoint = texture_api(addon)
    obj = curved_grid(24)
    add(obj, picture, height=0.6)
    layer = obj.data.depict_texture.layers[0]
    a, b = point_above(obj, 0.05, 0.05), point_above(obj, 0.12, 0.02)
    bpy.ops.depict.drag_texture(face=a[0], barycentric=a[1], face_to=b[0], barycentric_to=b[1])
    held = np.array(layer.pins[0]["texture_point"])
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, *b), held, atol=1e-6)
    before = loop_uvs(obj.data, layer.uv_map).copy()
    # A transform moves everything by the same similarity: the deformation is kept.
    assert bpy.ops.depict.transform_texture(translate=(0.1, -0.05), rotate=0.3, scale=1.2) == {'FINISHED'}
    live = session.get_session(obj)
    arrays = __import__(addon.__name__ + ".texture.arrays", fromlist=["x"])
    S = arrays.image_motion((0.1, -0.05), 0.3, 1.2, (0.5, 0.5), layer.aspect)
    inside = before[:, 0] > -1.0
    expected = arrays.from_image_units(S.apply(arrays.to_image_units(before[inside], layer.aspect)), layer.aspect)
    np.testing.assert_allclose(loop_uvs(obj.data, layer.uv_map)[inside], expected, atol=2e-6)
    # The pin still holds its (moved) texture point at its surface point.
    moved_point = arrays.from_image_units(S.apply(arrays.to_image_units(held, layer.aspect)), layer.aspect)[0]
    np.testing.assert_allclose(np.array(layer.pins[0]["texture_point"]), moved_point, atol=1e-9)
    np.testing.assert_allclose(live.uv_at(SurfacePoint.of(*b)), moved_point, atol=1e-9)


def test_layers_reorder_and_remove_rebuild_the_material(addon, picture, tmp_path):
    second = write_image(tmp_path / "second.png", 32, 32)
    obj = curved_grid(24)
    add(obj, picture, x=-0.3)
    add(obj, second, x=0.3)
    settings = obj.data.depict_texture
    first_uid, second_uid = (layer.uid for layer in settings.layers)
    assert settings.active_index == 1
    tree = settings.material.node_tree
    a_input = next(s for s in tree.nodes[f"Depict {second_uid} mix"].inputs if s.identifier == "A_Color")
    assert a_input.links[0].from_node.name == f"Depict {first_uid} mix"
    bsdf = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    assert bsdf.inputs["Base Color"].links[0].from_node.name == f"Depict {second_uid} mix"
    assert bpy.ops.depict.move_texture_layer(direction='DOWN') == {'FINISHED'}
    assert [layer.uid for layer in settings.layers] == [second_uid, first_uid] and settings.active_index == 0
    tree = settings.material.node_tree
    bsdf = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    assert bsdf.inputs["Base Color"].links[0].from_node.name == f"Depict {first_uid} mix"
    with pytest.raises(RuntimeError, match="cannot move further"):
        bpy.ops.depict.move_texture_layer(direction='DOWN')
    uv_names = [layer.uv_map for layer in settings.layers]
    mask_names = [layer.mask.name for layer in settings.layers]
    assert bpy.ops.depict.remove_texture() == {'FINISHED'}
    assert mask_names[0] not in bpy.data.images and mask_names[1] in bpy.data.images
    assert [layer.uid for layer in settings.layers] == [first_uid]
    assert uv_names[0] not in obj.data.uv_layers and uv_names[1] in obj.data.uv_layers
    assert f"Depict {second_uid} image" not in settings.material.node_tree.nodes
    assert bpy.ops.depict.remove_texture() == {'FINISHED'}
    assert len(obj.data.materials) == 0 and settings.material is None
    assert len(obj.data.uv_layers) == 0


def test_save_and_reopen_restores_pins_glue_plastic_and_mask(addon, picture, tmp_path):
    session, SurfacePoint = texture_api(addon)
    obj = curved_grid(24)
    name = obj.name
    add(obj, picture)
    a, b = point_above(obj, 0.0, 0.0), point_above(obj, 0.1, 0.05)
    bpy.ops.depict.drag_texture(face=a[0], barycentric=a[1], face_to=b[0], barycentric_to=b[1])
    stroke = [{"name": "", "face": point_above(obj, x, 0.3)[0], "barycentric": (1 / 3, 1 / 3, 1 / 3),
               "location": (-1.0, -1.0)} for x in np.linspace(-0.4, 0.4, 9)]
    bpy.ops.depict.glue_texture(stroke=stroke, radius=0.05)
    bpy.ops.depict.make_plastic()
    c, d = point_above(obj, -0.2, -0.1), point_above(obj, -0.25, -0.2)
    bpy.ops.depict.drag_texture(face=c[0], barycentric=c[1], face_to=d[0], barycentric_to=d[1])
    bpy.ops.depict.blend_texture(stroke=[{"name": "", "face": a[0], "barycentric": a[1], "location": (-1, -1)}],
                                 radius=0.2, unit='SCENE', flow=0.5)
    live = session.get_session(obj)
    uv_live = live.uv.copy()
    state = layer_state(obj)
    layer = obj.data.depict_texture.layers[0]
    mask_alpha = np.array(live.mask_pixels()[..., 3])
    assert mask_alpha.min() < 0.7
    path = str(tmp_path / "textured.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    layer = obj.data.depict_texture.layers[0]
    assert_same_state(state, layer_state(obj))
    assert layer.metric == 'TEXTURE' and len(layer.pins) == 1 and len(layer.glues) == 1
    reopened = session.get_session(obj)
    # The rebuilt native session is the saved one, to rounding.
    np.testing.assert_allclose(reopened.uv, uv_live, atol=1e-12)
    alpha = np.empty(mask_alpha.size * 4, dtype=np.float32)
    layer.mask.pixels.foreach_get(alpha)
    np.testing.assert_array_equal(alpha[3::4].reshape(mask_alpha.shape), mask_alpha)
    # Editing goes on: the pin still holds, removing it springs back to the plastic state.
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, *d), np.array(layer.pins[0]["texture_point"]), atol=1e-6)
    plastic = reopened.rest_uv.copy()
    assert bpy.ops.depict.remove_pin(index=0) == {'FINISHED'}
    np.testing.assert_allclose(session.get_session(obj).uv, plastic, atol=1e-12)


def test_undo_of_add_and_place(addon, picture):
    with window_override():
        obj = curved_grid(16)
        name = obj.name
        bpy.ops.ed.undo_push(message="before add")
        face, bary = point_above(obj, 0.0, 0.0)
        assert bpy.ops.depict.add_texture('EXEC_DEFAULT', True, filepath=picture, face=face, barycentric=bary,
                                          height=0.6) == {'FINISHED'}
        obj = bpy.data.objects[name]
        uv_map = obj.data.depict_texture.layers[0].uv_map
        added = loop_uvs(obj.data, uv_map).copy()
        p1, p2 = point_above(obj, -0.1, 0.0), point_above(obj, 0.15, 0.05)
        assert bpy.ops.depict.place_texture('EXEC_DEFAULT', True, face=p1[0], barycentric=p1[1], face_2=p2[0],
                                            barycentric_2=p2[1]) == {'FINISHED'}
        obj = bpy.data.objects[name]
        placed = loop_uvs(obj.data, uv_map).copy()
        assert np.abs(placed - added).max() > 0.1
        bpy.ops.ed.undo()
        obj = bpy.data.objects[name]
        np.testing.assert_array_equal(loop_uvs(obj.data, uv_map), added)
        # The next edit starts from the undone state (the cached session is stale).
        assert bpy.ops.depict.transform_texture('EXEC_DEFAULT', True, translate=(0.0, 0.0)) == {'FINISHED'}
        np.testing.assert_allclose(loop_uvs(bpy.data.objects[name].data, uv_map), added, atol=1e-7)
        bpy.ops.ed.undo()
        bpy.ops.ed.undo()
        obj = bpy.data.objects[name]
        assert len(obj.data.depict_texture.layers) == 0 and uv_map not in obj.data.uv_layers
        assert len(obj.data.materials) == 0


@pytest.mark.parametrize("case", ["missing", "damaged", "huge"])
def test_image_that_fails_to_load_changes_nothing(addon, tmp_path, case):
    obj = curved_grid(8)
    if case == "missing":
        path, message = str(tmp_path / "nothing.png"), "No image file"
    elif case == "damaged":
        path, message = str(tmp_path / "damaged.png"), "cannot read"
        with open(path, "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n" + b"garbage" * 20)
    else:
        path, message = write_image(tmp_path / "huge.png", 16385, 1), "limited to 16384 pixels"
    images_before = set(bpy.data.images.keys())
    with pytest.raises(RuntimeError, match=message):
        add(obj, path)
    assert len(obj.data.depict_texture.layers) == 0 and len(obj.data.uv_layers) == 0
    assert set(bpy.data.images.keys()) == images_before and len(obj.data.materials) == 0



def test_a_texture_that_fails_half_way_leaves_nothing_behind(addon, picture, tmp_path, monkeypatch):
    session, _ = texture_api(addon)
    obj = curved_grid(16)
    assert add(obj, picture) == {'FINISHED'}
    first = layer_state(obj)
    uv_maps, images_before = obj.data.uv_layers.keys(), set(bpy.data.images.keys())

    def fail(*args, **kwargs):
        raise session.TextureOperationError("injected failure")

    # After the UV map and the mask of the second texture exist.
    monkeypatch.setattr(session.LiveSession, "from_layer", fail)
    with pytest.raises(RuntimeError, match="injected failure"):
        add(obj, write_image(tmp_path / "second.png", 32, 32))
    settings = obj.data.depict_texture
    assert len(settings.layers) == 1 and settings.active_index == 0
    assert obj.data.uv_layers.keys() == uv_maps and set(bpy.data.images.keys()) == images_before
    assert_same_state(layer_state(obj), first)

def test_pick_that_misses_and_patch_that_is_not_a_disk(addon, picture):
    obj = curved_grid(8)
    with pytest.raises(RuntimeError, match="Nothing of 'Curved' is under"):
        bpy.ops.depict.add_texture(filepath=picture, location=(2.0, 2.0))  # a corner of the view: empty
    with pytest.raises(RuntimeError, match="triangle 999 does not exist"):
        bpy.ops.depict.add_texture(filepath=picture, face=999)
    bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=8)
    torus = bpy.context.object
    uv_maps = torus.data.uv_layers.keys()
    with pytest.raises(RuntimeError, match="a hole or a handle, which cannot be flattened without folds"):
        bpy.ops.depict.add_texture(filepath=picture, face=0, height=3.0)
    assert len(torus.data.depict_texture.layers) == 0 and torus.data.uv_layers.keys() == uv_maps
    assert len(torus.data.materials) == 0
    # A small texture on the torus is fine.
    assert bpy.ops.depict.add_texture(filepath=picture, face=0, height=0.2) == {'FINISHED'}


def test_a_texture_that_would_wrap_a_handle_shrinks_to_a_disk_and_says_so(addon, picture):
    """A picture whose patch would have to go around the torus' tube: the
    patch stops at the largest disk grown, clipped, with a warning (what the
    operator reports); a texture there is fold-free."""
    session, SurfacePoint = texture_api(addon)
    core = addon.native.load()
    bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16)
    torus = bpy.context.object
    image = bpy.data.images.load(picture)
    layer, warnings = session.add_texture(torus, image, SurfacePoint.of(0, np.full(3, 1 / 3)), height=HANDLE_HEIGHT)
    assert len(warnings) == 1 and "a hole or a handle, which cannot be flattened without folds" in warnings[0]
    live = session.get_session(torus)
    assert core.texture.patch_topology(np.ascontiguousarray(live.patch.F)).is_disk
    assert len(live.flipped_faces()) == 0
    assert bpy.ops.depict.add_texture(filepath=picture, face=0, height=HANDLE_HEIGHT) == {'FINISHED'}
    assert len(torus.data.depict_texture.layers) == 2


def test_region_pixels_pick_the_point_under_them(addon, picture):
    session, SurfacePoint = texture_api(addon)
    picking = __import__(addon.__name__ + ".texture.picking", fromlist=["x"])
    common = __import__(addon.__name__ + ".texture.operators.common", fromlist=["x"])
    obj = curved_grid(16)
    region, rv3d = common.find_view(bpy.context)
    live_geo = session.mesh_geometry(addon.native.load(), obj)
    face, bary = point_above(obj, 0.1, -0.05)
    target = live_geo.positions([SurfacePoint.of(face, bary)])
    xy = picking.project(obj, region, rv3d, target)[0]
    assert bpy.ops.depict.add_texture(filepath=picture, location=tuple(xy), height=0.5) == {'FINISHED'}
    layer = obj.data.depict_texture.layers[0]
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, face, bary), [0.5, 0.5], atol=1e-6)


def test_poll(addon):
    bpy.ops.mesh.primitive_cube_add()
    assert bpy.ops.depict.add_texture.poll()
    assert not bpy.ops.depict.make_plastic.poll()  # no texture yet
    bpy.ops.object.mode_set(mode='EDIT')
    assert not bpy.ops.depict.add_texture.poll()
    bpy.ops.object.mode_set(mode='OBJECT')
    bpy.ops.object.camera_add()
    assert not bpy.ops.depict.add_texture.poll()


def test_existing_material_ngons_and_loose_vertices(addon, picture):
    obj = curved_grid(12)
    mesh = obj.data
    # Merge a 2 x 2 block of quads near the centre into one n-gon, and add a loose vertex.
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='DESELECT')
    bpy.ops.object.mode_set(mode='OBJECT')
    for polygon in mesh.polygons:
        c = polygon.center
        polygon.select = 0.0 < c.x < 0.34 and 0.0 < c.y < 0.34
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.dissolve_faces()
    bpy.ops.object.mode_set(mode='OBJECT')
    assert max(len(p.vertices) for p in mesh.polygons) > 4
    mesh.vertices.add(1)
    mesh.vertices[-1].co = (3.0, 3.0, 3.0)
    mesh.update()
    own = bpy.data.materials.new("Own")
    mesh.materials.append(own)
    assert add(obj, picture, height=0.6) == {'FINISHED'}
    layer = mesh.depict_texture.layers[0]
    face, bary = point_above(obj, 0.0, 0.0)
    np.testing.assert_allclose(uv_at(obj, layer.uv_map, face, bary), [0.5, 0.5], atol=1e-6)
    assert mesh.materials[0] == mesh.depict_texture.material and mesh.depict_texture.previous_material == own
    # Every loop of a patch polygon (the n-gon too) carries its vertex's UV.
    patch = np.asarray(layer["patch_faces"])
    mesh.calc_loop_triangles()
    polygons = {mesh.loop_triangles[int(t)].polygon_index for t in patch}
    assert any(len(mesh.polygons[p].vertices) > 4 for p in polygons)  # the n-gon is in the patch
    uv = loop_uvs(mesh, layer.uv_map)
    for p in polygons:
        loops = uv[mesh.polygons[p].loop_start:mesh.polygons[p].loop_start + mesh.polygons[p].loop_total]
        assert np.all(loops != -8.0)  # not the outside value
    assert bpy.ops.depict.remove_texture() == {'FINISHED'}
    assert list(mesh.materials) == [own]


def test_panel_lists_the_glue_records_and_removes_the_selected_one(addon, picture):
    import importlib

    from test_registration import LayoutRecorder, draw_panel
    panel = importlib.import_module(addon.__name__ + ".texture.panel")
    obj = curved_grid(24)
    add(obj, picture)
    layer = obj.data.depict_texture.layers[0]
    stroke = [{"name": "", "face": point_above(obj, x, -0.2)[0], "barycentric": (1 / 3, 1 / 3, 1 / 3),
               "location": (-1.0, -1.0)} for x in (-0.3, -0.2)]
    assert bpy.ops.depict.glue_texture(stroke=stroke, radius=0.05) == {'FINISHED'}
    assert bpy.ops.depict.set_texture_radius(use_radius=True, unit='SCENE', scene_radius=0.3) == {'FINISHED'}
    (f, w), (f_to, w_to) = point_above(obj, 0.1, 0.0), point_above(obj, 0.15, 0.05)
    assert bpy.ops.depict.drag_texture(face=f, barycentric=w, face_to=f_to, barycentric_to=w_to) == {'FINISHED'}
    assert [g.kind for g in layer.glues] == ['BRUSH', 'RING'] and layer.active_glue == 0
    log = draw_panel("DEPICT_PT_texture").log
    assert ("operator", "depict.remove_glue") in log and ("operator", "depict.clear_glue") in log
    assert ("label", "1 pin, 2 glue records") in log  # the brush stroke and the pin's ring
    labels = []
    for index, item in enumerate(layer.glues):
        recorder = LayoutRecorder()
        panel.DEPICT_UL_texture_glues.draw_item(None, bpy.context, recorder, layer, item, 0, layer, "active_glue",
                                                index)
        labels.append(recorder.text())
    assert labels == [f"Glue stroke 1 {len(layer.glues[0]['faces'])} triangles",
                      f"Radius ring of pin 1 {len(layer.glues[1]['faces'])} triangles"]
    # The selected record is what remove_glue takes by default: the ring, and its pin stays, unlimited.
    layer.active_glue = 1
    assert bpy.ops.depict.remove_glue() == {'FINISHED'}
    assert [g.kind for g in layer.glues] == ['BRUSH'] and len(layer.pins) == 1 and layer.pins[0].ring == 0
    assert layer.active_glue == 0
    assert ("label", "1 pin, 1 glue record") in draw_panel("DEPICT_PT_texture").log
