"""Models stay light: a rebuild touches only the parts that changed; a very large annotated drawing gets
coarser surfaces past FULL_DETAIL_PRIMITIVES and one merged
mesh object past MERGED_PARTS (the thresholds lowered here so the model is small)."""

import importlib
import json

import bpy
import numpy as np
import pytest


def drawing(count):
    primitives = [{"id": i + 1, "name": f"p{i + 1}", "type": "ellipsoid", "center": [20.0 + 30.0 * i, 50.0],
                   "major": 10.0, "minor": 7.0, "angle": 0.3} for i in range(count)]
    return {"format": "depict-annotations", "version": 1, "units": "pixels",
            "drawing": {"image": "", "width": 30 * count + 10, "height": 100, "pixel_size": 0.01},
            "primitives": primitives, "annotations": []}


@pytest.fixture
def large(addon, monkeypatch, tmp_path):
    model = importlib.import_module(addon.__name__ + ".annotate.model")
    monkeypatch.setattr(model, "FULL_DETAIL_PRIMITIVES", 2)
    monkeypatch.setattr(model, "MERGED_PARTS", 4)
    path = tmp_path / "large.json"
    path.write_text(json.dumps(drawing(6)))
    return model, path


def test_surface_detail_shrinks_with_the_count(addon):
    model = importlib.import_module(addon.__name__ + ".annotate.model")
    n = model.FULL_DETAIL_PRIMITIVES
    assert model.surface_detail(1) == model.surface_detail(n) == (24, 16, 6)  # the SurfaceOptions defaults
    assert model.surface_detail(4 * n) == (12, 8, 3)
    assert model.surface_detail(100 * n) == (8, 4, 1)


def test_a_model_of_many_parts_is_one_mesh_with_its_parts_as_an_attribute(large):
    model, path = large
    assert bpy.ops.depict.load_annotations(filepath=str(path)) == {'FINISHED'}
    scene = bpy.context.scene
    merged = model.merged_object(scene)
    assert merged is not None and model.part_objects(scene) == {}
    segments, rings, _caps = model.surface_detail(6)
    per_part = (rings - 1) * segments + 2
    mesh = merged.data
    assert len(mesh.vertices) == 6 * per_part
    part = np.empty(len(mesh.vertices), dtype=np.int32)
    mesh.attributes[model.PART_KEY].data.foreach_get("value", part)
    np.testing.assert_array_equal(part, np.repeat(np.arange(6), per_part))
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    centres = model.pixels_to_world(scene, [(20.0 + 30.0 * i, 50.0) for i in range(6)])
    for i in range(6):  # each part's vertices around its own centre, upright in the world
        np.testing.assert_allclose(co[part == i].mean(axis=0), centres[i], atol=1e-6)
    with pytest.raises(RuntimeError, match="shown as one mesh: an armature is made for up to 4 parts"):
        bpy.ops.depict.make_armature()


def test_fewer_parts_bring_the_part_objects_back(large):
    model, path = large
    assert bpy.ops.depict.load_annotations(filepath=str(path)) == {'FINISHED'}
    scene = bpy.context.scene
    meshes = len(bpy.data.meshes)
    assert bpy.ops.depict.remove_primitive(primitive_id=6) == {'FINISHED'}
    assert bpy.ops.depict.remove_primitive(primitive_id=5) == {'FINISHED'}
    assert model.merged_object(scene) is None
    assert sorted(model.part_objects(scene)) == [f"{i}:-1" for i in range(1, 5)]
    assert len(bpy.data.meshes) == meshes - 1 + 4  # the merged mesh removed with its object


def test_a_rebuild_leaves_the_unchanged_parts_untouched(addon, tmp_path):
    """Only the dragged part's mesh is written and re-evaluated: the other parts are not tagged."""
    model = importlib.import_module(addon.__name__ + ".annotate.model")
    path = tmp_path / "six.json"
    path.write_text(json.dumps(drawing(6)))
    assert bpy.ops.depict.load_annotations(filepath=str(path)) == {'FINISHED'}
    scene = bpy.context.scene
    parts = model.part_objects(scene)
    assert len(parts) == 6
    updated = []

    def collect(_scene, depsgraph):
        updated.extend(u.id.original.name for u in depsgraph.updates if isinstance(u.id, bpy.types.Mesh))

    bpy.app.handlers.depsgraph_update_post.append(collect)
    try:
        centre = model.pixels_to_drawing(scene, [(53.0, 52.0)])[0]
        assert bpy.ops.depict.drag_handle(primitive_id=2, handle='MOVE', target=tuple(centre)) == {'FINISHED'}
    finally:
        bpy.app.handlers.depsgraph_update_post.remove(collect)
    assert set(updated) == {parts["2:-1"].data.name}
