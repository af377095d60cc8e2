"""The workflow's later stages when the annotated model is rebuilt (addon/depict/workflow.py)."""

import hashlib
from pathlib import Path

import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

TEDDY = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings" / "teddy_bear.json"


def digest(mesh):
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    loops = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loops)
    return hashlib.sha1(co.tobytes() + loops.tobytes()).hexdigest()


def load_teddy():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    assert bpy.ops.depict.load_annotations(filepath=str(TEDDY)) == {'FINISHED'}
    scene = bpy.context.scene
    return scene, {o.name: o for o in scene.depict_annotate.collection.objects}


def camera_point(scene, addon, pixel):
    point = addon.annotate.model.pixels_to_world(scene, [pixel])[0]
    u, v, _ = world_to_camera_view(scene, scene.camera, Vector(point))
    return {"name": "", "co": (u, v)}


def stroke_head(scene, addon, head):
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj == head)
    bpy.context.view_layer.objects.active = head
    settings = scene.depict_annotate
    scene.render.resolution_x, scene.render.resolution_y = settings.width, settings.height
    points = [camera_point(scene, addon, p) for p in ((128, 122), (140, 113), (158, 118))]
    assert bpy.ops.depict.shading_stroke(space='CAMERA', points=points, kind='SHADING', mode='MULTIPLY',
                                         value=0.3, width=16, softness=0.5, glossiness=0.0,
                                         light_source='DIRECTION', light_direction=(-0.25, -0.55, 0.8)) \
        == {'FINISHED'}


def test_rebuilding_the_model_replays_a_parts_shading_strokes(addon):
    scene, parts = load_teddy()
    head = parts["head"]
    plain = digest(head.data)
    stroke_head(scene, addon, head)
    stroked = digest(head.data)
    assert stroked != plain
    # An edit elsewhere rebuilds the model, but the head's surface is the
    # same: it keeps its stroked mesh, with nothing to replay.
    assert bpy.ops.depict.drag_handle(primitive_id=4, handle='TILT', index=0, target=(-1.4, -0.5)) == {'FINISHED'}
    assert digest(head.data) == stroked
    assert len(head.depict_shading.strokes) == 1
    assert "'head'" not in scene.depict_annotate.status
    # Moving the head itself: the strokes are replayed on its new surface,
    # which becomes the list's base.
    centre = addon.annotate.model.pixels_to_drawing(scene, [(184, 112)])[0]
    assert bpy.ops.depict.drag_handle(primitive_id=2, handle='MOVE', target=tuple(centre)) == {'FINISHED'}
    moved = digest(head.data)
    assert moved not in (stroked, plain)
    assert "'head': 1 shading stroke(s) replayed" in scene.depict_annotate.status
    base = head.depict_shading.base_mesh
    assert base is not None and digest(base) != digest(head.data)  # the strokes are on top of the base
    assert len(base.vertices) < len(head.data.vertices)           # refined under the stroke again
    # ... and the list still edits: a replay from that base.
    head.depict_shading.strokes[0].value = 0.5
    assert digest(head.data) != moved and head.depict_shading.message == ""


def test_a_textured_part_keeps_its_triangles_and_says_so(addon, tmp_path):
    scene, parts = load_teddy()
    head = parts["head"]
    stroke_head(scene, addon, head)
    picture = bpy.data.images.new("picture", 16, 16)
    picture.filepath_raw = str(tmp_path / "picture.png")
    picture.file_format = 'PNG'
    picture.save()
    front = addon.texture.api.surface_point_near(head, head.matrix_world @ Vector((0.0, 1.2, 1.0)))
    assert bpy.ops.depict.add_texture(filepath=str(tmp_path / "picture.png"), height=0.5,
                                      face=front.face, barycentric=front.barycentric) == {'FINISHED'}
    textured = digest(head.data)
    centre = addon.annotate.model.pixels_to_drawing(scene, [(184, 108)])[0]
    assert bpy.ops.depict.drag_handle(primitive_id=2, handle='MOVE', target=tuple(centre)) == {'FINISHED'}
    # The replayed strokes would refine differently: the head keeps its surface.
    assert digest(head.data) == textured
    assert "'head' kept its surface" in scene.depict_annotate.status
    # An untouched part followed the edit, and the texture still works.
    assert bpy.ops.depict.add_pin(face=front.face, barycentric=front.barycentric) == {'FINISHED'}


def test_export_model_writes_one_baked_mesh_and_leaves_the_scene_as_it_was(addon, tmp_path):
    import json
    import struct

    scene, parts = load_teddy()
    assert bpy.ops.depict.make_armature() == {'FINISHED'}
    stroke_head(scene, addon, parts["head"])
    before = sorted(o.name for o in bpy.data.objects), sorted(m.name for m in bpy.data.materials), \
        len(bpy.data.meshes), len(bpy.data.images)
    path = tmp_path / "model.glb"
    assert bpy.ops.depict.export_model(filepath=str(path), resolution=64) == {'FINISHED'}
    after = sorted(o.name for o in bpy.data.objects), sorted(m.name for m in bpy.data.materials), \
        len(bpy.data.meshes), len(bpy.data.images)
    assert after == before
    data = path.read_bytes()
    length, kind = struct.unpack_from("<I4s", data, 12)
    gltf = json.loads(data[20:20 + length])
    assert len(gltf["meshes"]) == 1 and len(gltf["materials"]) == 1 and len(gltf["images"]) == 1
    assert len(gltf["skins"]) == 1 and len(gltf["skins"][0]["joints"]) == 24
    # The joined mesh has every part's triangles, the stroked head's refinement included.
    for obj in parts.values():
        obj.data.calc_loop_triangles()
    triangles = sum(len(obj.data.loop_triangles) for obj in parts.values())
    accessor = gltf["accessors"][gltf["meshes"][0]["primitives"][0]["indices"]]
    assert accessor["count"] == 3 * triangles


def test_export_model_without_a_model_is_refused(addon, tmp_path):
    import pytest

    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    with pytest.raises(RuntimeError, match="no annotated model"):
        bpy.ops.depict.export_model(filepath=str(tmp_path / "none.glb"))
    assert not (tmp_path / "none.glb").exists()
