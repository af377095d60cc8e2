"""Bad input to the annotate and export operators: one report, never a raw
traceback, and the scene as it was.

A file with an id past 64 bits or nested 100,000 lists deep, a stroke of one
repeated point, an ellipsoid axis that is not a number, a part whose mesh
holds NaN coordinates at export and an export path that cannot be written.
"""

import json
import math

import bpy
import numpy as np
import pytest

from mesh_state import assert_unchanged, snapshot


def small_model():
    return {
        "format": "depict-annotations", "version": 1,
        "drawing": {"image": "", "width": 200, "height": 100, "pixel_size": 0.01},
        "primitives": [
            {"id": 1, "name": "body", "type": "ellipsoid", "center": [0.0, 0.0], "major": 0.6, "minor": 0.3},
            {"id": 2, "name": "head", "type": "ellipsoid", "center": [0.5, 0.2], "major": 0.25, "minor": 0.2},
        ],
        "annotations": [],
    }


def load(tmp_path, text, name="model.json"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return bpy.ops.depict.load_annotations(filepath=str(path), setup_drawing=False)


def scene_state():
    """Every object's name, type and mesh snapshot, and the model's primitive ids."""
    objects = {o.name: (o.type, snapshot(o.data) if o.type == 'MESH' else None) for o in bpy.data.objects}
    ids = [p.id for p in bpy.context.scene.depict_annotate.primitives]
    return objects, ids, len(bpy.data.meshes), len(bpy.data.images), len(bpy.data.materials)


def assert_same_scene(before, after):
    assert before[0].keys() == after[0].keys()
    for name, (_, mesh) in before[0].items():
        if mesh is not None:
            assert_unchanged(mesh, after[0][name][1])
    assert before[1:] == after[1:]


def refused(call, *patterns):
    """call() fails with one ERROR report matching every pattern, the scene unchanged."""
    before = scene_state()
    with pytest.raises(RuntimeError) as error:
        call()
    message = str(error.value)
    assert "Traceback" not in message, message
    assert message.count("Error:") == 1, message
    for pattern in patterns:
        assert pattern.lower() in message.lower(), f"{pattern!r} not in: {message}"
    assert_same_scene(before, scene_state())
    return message


@pytest.fixture
def loaded(addon, tmp_path):
    assert load(tmp_path, json.dumps(small_model())) == {'FINISHED'}
    return {o.name: o for o in bpy.context.scene.depict_annotate.collection.objects}


# ---- load_annotations


def test_an_id_past_64_bits_is_refused(loaded, tmp_path):
    data = small_model()
    data["primitives"][1]["id"] = 2 ** 70
    refused(lambda: load(tmp_path, json.dumps(data), "huge.json"), "primitives[1].id", str(2 ** 70))


def test_deep_nesting_is_refused(loaded, tmp_path):
    text = json.dumps(small_model()).replace('"name": "head"', '"name": ' + "[" * 100000 + "]" * 100000)
    refused(lambda: load(tmp_path, text, "deep.json"), "nested")


# ---- add_cylinder, add_ellipsoid


@pytest.mark.parametrize("exact", [False, True])
def test_a_stroke_of_one_repeated_point_is_refused(loaded, exact):
    points = [{"name": "", "co": (50.0, 40.0)}] * 6
    refused(lambda: bpy.ops.depict.add_cylinder(points=points, exact_spine=exact), "stroke")


@pytest.mark.parametrize("axis", ["major", "minor"])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_a_non_finite_ellipsoid_axis_is_refused(loaded, axis, value):
    axes = {"major": 40.0, "minor": 20.0, axis: value}
    refused(lambda: bpy.ops.depict.add_ellipsoid(center=(100.0, 50.0), **axes), axis)


def test_a_non_finite_ellipsoid_centre_is_refused(loaded):
    refused(lambda: bpy.ops.depict.add_ellipsoid(center=(math.nan, 50.0), major=40.0, minor=20.0), "center")


# ---- export_model


def test_export_refuses_a_part_with_nan_coordinates(loaded, tmp_path):
    head = loaded["head"]
    co = np.empty(len(head.data.vertices) * 3)
    head.data.vertices.foreach_get("co", co)
    co[4] = math.nan
    head.data.vertices.foreach_set("co", co)
    head.data.update()
    path = tmp_path / "model.glb"
    refused(lambda: bpy.ops.depict.export_model(filepath=str(path), resolution=64), "'head'", "vertex 1")
    assert not path.exists()


@pytest.mark.parametrize("where", ["missing/directory/model.glb", "/proc/depict/model.glb"])
def test_export_to_an_unwritable_path_is_refused(loaded, tmp_path, where):
    path = tmp_path / where if not where.startswith("/") else where
    refused(lambda: bpy.ops.depict.export_model(filepath=str(path), resolution=64), "cannot write")


def test_export_still_writes_a_valid_model(loaded, tmp_path):
    path = tmp_path / "model.glb"
    before = scene_state()
    assert bpy.ops.depict.export_model(filepath=str(path), resolution=64) == {'FINISHED'}
    assert path.read_bytes()[:4] == b"glTF"
    assert_same_scene(before, scene_state())

