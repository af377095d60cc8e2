"""The annotated model stands upright in Blender's world: the drawing is the front view (model.world_matrix)."""

import bpy
import numpy as np
import pytest
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Matrix, Vector

from test_workflow import load_teddy, stroke_head


def model_of(addon):
    return addon.annotate.model


def world_vertices(obj):
    co = np.empty(len(obj.data.vertices) * 3)
    obj.data.vertices.foreach_get("co", co)
    M = np.array(obj.matrix_world)
    return co.reshape(-1, 3) @ M[:3, :3].T + M[:3, 3]


def test_the_model_stands_on_the_floor_facing_minus_y(addon):
    scene, parts = load_teddy()
    model = model_of(addon)
    s = scene.depict_annotate
    height = s.height * model.double(s, "pixel_size")
    result, _ = addon.annotate.api.rebuild(addon.native.load().annotate, scene)
    for part in result.parts:
        obj = next(o for o in parts.values() if o["depict_part"] == f"{part.primitive}:{part.mirror}")
        W = world_vertices(obj)
        # the world point of the native (x, y, z) is (x, -z, y + height / 2), exactly
        np.testing.assert_allclose(W[:, 0], part.V[:, 0], atol=1e-6)
        np.testing.assert_allclose(W[:, 1], -part.V[:, 2], atol=1e-6)
        np.testing.assert_allclose(W[:, 2], part.V[:, 1] + height / 2, atol=1e-6)
        assert W[:, 2].min() > 0.0 and W[:, 2].max() < height  # above the floor, within the drawing
    z = {name: world_vertices(obj)[:, 2].mean() for name, obj in parts.items()}
    assert z["head"] > z["body"] > z["foot"]  # image up is world up
    # The front: what the viewer of the drawing sees (native +z) faces -y.
    body = world_vertices(parts["body"])
    assert body[:, 1].min() < -0.5 and abs(body[:, 1].max() + body[:, 1].min()) < 1e-6  # centred on its plane


def test_the_camera_underlay_and_front_view_show_the_drawing(addon):
    scene, parts = load_teddy()
    model = model_of(addon)
    cam = scene.camera
    forward = cam.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))
    up = cam.matrix_world.to_3x3() @ Vector((0.0, 1.0, 0.0))
    assert tuple(forward) == pytest.approx((0.0, 1.0, 0.0), abs=1e-6)  # Blender's front view looks along +y
    assert tuple(up) == pytest.approx((0.0, 0.0, 1.0), abs=1e-6)  # (object matrices are single precision)
    s = scene.depict_annotate
    for px in ([0.0, 0.0], [s.width, s.height], [120.0, 300.0]):
        point = Vector(model.pixels_to_world(scene, [px])[0])
        assert point.y == 0.0
        u, v, _ = world_to_camera_view(scene, cam, point)
        assert (u * s.width, (1 - v) * s.height) == pytest.approx(tuple(px), abs=1e-4)
        np.testing.assert_allclose(model.world_to_pixels(scene, [point])[0], px, atol=1e-4)  # (float32 Vector)
    underlay = s.underlay
    # The image's corner (offset -0.5, -0.5) is the drawing's bottom left: on the floor.
    corner = underlay.matrix_world @ Vector((-0.5 * underlay.empty_display_size, -0.5 * underlay.empty_display_size, 0))
    width = max(s.width, s.height) * model.double(s, "pixel_size")
    assert tuple(corner) == pytest.approx((-width / 2, 0.0, model.lift(scene) - width / 2), abs=1e-6)
    assert tuple(underlay.matrix_world.to_3x3() @ Vector((0.0, 0.0, 1.0))) == pytest.approx((0.0, -1.0, 0.0), abs=1e-6)


def test_the_armature_follows(addon):
    scene, parts = load_teddy()
    assert bpy.ops.depict.make_armature() == {'FINISHED'}
    arm = scene.objects["Depict Armature"]
    heights = {}
    for bone in arm.data.bones:
        heights.setdefault(bone.name.split(".")[0], []).append((arm.matrix_world @ bone.head_local).z)
    assert min(heights["head"]) > max(heights["foot"])
    assert min(h for hs in heights.values() for h in hs) > 0.0


def make_old(addon, scene):
    """Turn a scene into what the model lying in the world xy plane left in a file."""
    model = model_of(addon)
    M = Matrix(model.world_matrix(scene).tolist())
    back = M.inverted()
    s = scene.depict_annotate
    for arm in [o for o in s.collection.objects if o.type == 'ARMATURE']:
        children = [(child, child.matrix_world.copy()) for child in arm.children]
        arm.matrix_world = back @ arm.matrix_world
        for child, world in children:
            child.matrix_world = world
    for obj in s.collection.objects:
        if obj.type == 'ARMATURE':
            continue
        obj.data.transform(back)
        if obj.depict_shading.base_mesh is not None:
            obj.depict_shading.base_mesh.transform(back)
        for stroke in obj.depict_shading.strokes:
            view = np.array(stroke.view_matrix[:]).reshape(4, 4)
            stroke.view_matrix = (view @ np.array(M)).ravel().tolist()
            stroke.light = (np.array(M.to_3x3()).T @ np.array(stroke.light[:])).tolist()
    s.underlay.matrix_world = Matrix.Identity(4)
    scene.camera.matrix_world = Matrix.Translation((0.0, 0.0, 10.0))
    del s["_frame"]


def test_a_scene_saved_lying_down_loads_upright_and_replays_its_strokes(addon, tmp_path):
    scene, parts = load_teddy()
    stroke_head(scene, addon, parts["head"])
    upright = {name: world_vertices(obj) for name, obj in parts.items()}
    cam, underlay = scene.camera.matrix_world.copy(), scene.depict_annotate.underlay.matrix_world.copy()
    # The same edit on the current scene: the head moves, its stroke is replayed.
    centre = model_of(addon).pixels_to_drawing(scene, [(184, 112)])[0]
    assert bpy.ops.depict.drag_handle(primitive_id=2, handle='MOVE', target=tuple(centre)) == {'FINISHED'}
    moved = world_vertices(parts["head"])

    scene, parts = load_teddy()
    stroke_head(scene, addon, parts["head"])
    assert bpy.ops.depict.make_armature() == {'FINISHED'}
    bones = {b.name: tuple(scene.objects["Depict Armature"].matrix_world @ b.head_local)
             for b in scene.objects["Depict Armature"].data.bones}
    make_old(addon, scene)
    # lying in the world xy plane, as the native core's frame has it
    np.testing.assert_allclose(world_vertices(parts["head"]), model_of(addon).to_model(scene, upright["head"]),
                               atol=1e-5)
    path = tmp_path / "lying.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    scene = bpy.context.scene
    parts = {o.name: o for o in scene.depict_annotate.collection.objects}
    for name, V in upright.items():
        np.testing.assert_allclose(world_vertices(parts[name]), V, atol=1e-5)
    arm = scene.objects["Depict Armature"]
    for bone in arm.data.bones:  # the armature stands with the parts, which keep their own place
        np.testing.assert_allclose(tuple(arm.matrix_world @ bone.head_local), bones[bone.name], atol=1e-5)
    assert np.allclose(np.array(scene.camera.matrix_world), np.array(cam), atol=1e-9)
    assert np.allclose(np.array(scene.depict_annotate.underlay.matrix_world), np.array(underlay), atol=1e-9)
    assert bpy.ops.depict.drag_handle(primitive_id=2, handle='MOVE', target=tuple(centre)) == {'FINISHED'}
    assert len(parts["head"].depict_shading.strokes) == 1
    # the converted stroke replays onto the same surface
    np.testing.assert_allclose(world_vertices(parts["head"]), moved, atol=1e-4)
