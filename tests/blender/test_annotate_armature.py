"""Structure out: depict.make_armature on the sample drawing, and the glTF export of the result."""

import bpy
import numpy as np
import pytest

from test_annotate_data import SAMPLE
from test_annotate_model import annotate, api_module, model_module, settings

BONES_PER_SPINE = 3


def distance_to_polyline(P, q):
    a, b = P[:-1], P[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(a + t[:, None] * ab - q, axis=1).min())


@pytest.fixture
def rigged(addon):
    for obj in list(bpy.data.objects):  # the factory cube, light and camera
        bpy.data.objects.remove(obj)
    assert bpy.ops.depict.load_annotations(filepath=str(SAMPLE)) == {'FINISHED'}
    assert bpy.ops.depict.make_armature(bones_per_spine=BONES_PER_SPINE) == {'FINISHED'}
    result, _ = api_module(addon).rebuild(annotate(addon), bpy.context.scene)
    return bpy.data.objects["Depict Armature"], result


def test_one_bone_per_spine_segment_joined_at_connections(addon, rigged):
    arm, result = rigged
    objects = model_module(addon).part_objects(bpy.context.scene)
    bones = arm.data.bones
    expected = sum(BONES_PER_SPINE if len(p.spine) > 2 else 1 for p in result.parts)
    assert len(bones) == expected == 2 * BONES_PER_SPINE + 18  # two arms, eighteen ellipsoid parts
    owner = {}
    for i, p in enumerate(result.parts):
        name = objects[f"{p.primitive}:{p.mirror}"].name
        chain = [b for b in bones if b.name.rsplit(".", 1)[0] == name]
        assert len(chain) == (BONES_PER_SPINE if len(p.spine) > 2 else 1)
        for b in chain:
            owner[b.name] = i
            # every bone lies on its part's final 3D axis
            for end in (b.head_local, b.tail_local):
                end = model_module(addon).to_model(bpy.context.scene, np.array(end))[0]
                assert distance_to_polyline(p.spine, end) < 1e-5
        for previous, bone in zip(chain, chain[1:]):
            assert bone.parent == previous and bone.use_connect
    # joined at the connections: each child part's first bone hangs from a bone of its parent part,
    # and starts at the joint
    for joint in result.joints:
        roots = [b for b in bones if owner[b.name] == joint.child and
                 (b.parent is None or owner[b.parent.name] != joint.child)]
        assert len(roots) == 1
        assert owner[roots[0].parent.name] == joint.parent
    roots = [b for b in bones if b.parent is None]
    assert len(roots) == 1 and owner[roots[0].name] == 0  # the body is the root of the walk


def test_parts_stay_segmented_with_automatic_weights(addon, rigged):
    arm, result = rigged
    parts = [o for o in settings().collection.objects if o.type == 'MESH']
    assert len(parts) == len(result.parts) == 20  # 12 primitives, 8 mirrored copies
    for obj in parts:
        assert obj.parent == arm and obj.parent_type == 'OBJECT'
        assert any(m.type == 'ARMATURE' and m.object == arm for m in obj.modifiers)
        weighted = sum(1 for v in obj.data.vertices if any(g.weight > 0 for g in v.groups))
        assert weighted == len(obj.data.vertices), f"{obj.name}: every vertex has a bone weight"


def test_symmetry_is_stored(addon, rigged):
    arm, result = rigged
    planes = np.array(arm["depict_mirror_planes"]).reshape(-1, 6)
    assert len(planes) == 4  # eye, ear, arm, foot
    model = model_module(addon)
    for plane, native in zip(planes, result.mirror_planes):  # the native planes, in the world
        point = model.to_world(bpy.context.scene, native.point)[0]
        normal = model.FRAME_ROTATION @ np.asarray(native.normal)
        np.testing.assert_allclose(plane, [*point, *normal], atol=1e-12)
    mirrored = [b for b in arm.data.bones if "depict_mirror_of" in b]
    assert len(mirrored) == BONES_PER_SPINE + 7  # the arm's chain; eye, ear, foot with its pad and three toes
    for b in mirrored:
        assert b["depict_mirror_of"] in arm.data.bones


def glb_json(path):
    """The JSON chunk of a binary glTF file."""
    import json
    import struct
    data = path.read_bytes()
    magic, _version, _length, chunk_length, chunk_type = struct.unpack_from("<4sIIII", data)
    assert magic == b"glTF" and chunk_type == 0x4E4F534A  # "JSON"
    return json.loads(data[20:20 + chunk_length])


def test_gltf_export_round_trip(addon, rigged, tmp_path, monkeypatch):
    arm, _ = rigged
    bones = len(arm.data.bones)
    meshes = len([o for o in settings().collection.objects if o.type == 'MESH'])
    path = tmp_path / "teddy.glb"
    assert bpy.ops.export_scene.gltf(filepath=str(path), export_format='GLB') == {'FINISHED'}
    assert path.stat().st_size > 10_000
    gltf = glb_json(path)
    assert len(gltf["skins"]) == 1 and len(gltf["skins"][0]["joints"]) == bones
    assert len(gltf["meshes"]) == meshes
    skinned = [n for n in gltf["nodes"] if "mesh" in n]
    assert len(skinned) == meshes and all(n.get("skin") == 0 for n in skinned)
    if not hasattr(np, "bool"):
        # Blender 3.4's glTF importer calls np.bool, which NumPy 1.24 (Debian 12) removed.
        monkeypatch.setattr(np, "bool", bool, raising=False)
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    assert bpy.ops.import_scene.gltf(filepath=str(path)) == {'FINISHED'}
    armatures = [o for o in bpy.data.objects if o.type == 'ARMATURE']
    assert len(armatures) == 1 and len(armatures[0].data.bones) == bones
    # (newer importers add a bone-display shape mesh that nothing is parented to)
    imported = [o for o in bpy.data.objects if o.type == 'MESH' and o.parent == armatures[0]]
    assert len(imported) == meshes
    assert all(len(o.vertex_groups) > 0 for o in imported)
