"""Long work (utils/long_work.py): cancelled at any of its steps, the scene is as it was; run
to the end, step by step with its native calls on a worker thread as in the UI, the result
is the EXEC call's.

Each operation's work is a generator; the tests drive it as the modal operator does and close
it at each yield in turn (what Esc does), then compare every object, mesh, material and image.
The modal operator itself, under real events, is tested by tests/gui/test_long_work.py.
"""

import json
import threading

import bpy
import numpy as np
import pytest

from mesh_state import snapshot
from test_bad_input_annotate import assert_same_scene, load, scene_state, small_model
from test_texture_support import curved_grid, point_above, write_image


def long_work(addon):
    return addon.utils.long_work


def advance(addon, work, steps, threaded=False):
    """Run ``work`` to its ``steps``-th yield, its native calls here or on a worker thread;
    False if it ended first."""
    value = None
    for _ in range(steps):
        try:
            item = work.send(value)
        except StopIteration:
            return False
        value = run_native(item, threaded) if isinstance(item, long_work(addon).Native) else None
    return True


def run_native(item, threaded):
    if not threaded:
        return item.call()
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault("value", item.call()))
    worker.start()
    worker.join()
    return out["value"]


def run_threaded(addon, work):
    """The modal path without a window: every native call on a worker thread."""
    value = None
    try:
        while True:
            item = work.send(value)
            value = run_native(item, True) if isinstance(item, long_work(addon).Native) else None
    except StopIteration as stop:
        return stop.value


def cancel_at_every_step(addon, make_work, unchanged=lambda: True):
    """Close a fresh work at its 1st, 2nd, ... yield; the scene is unchanged each time, and so
    is whatever ``unchanged()`` checks. Returns how many steps the work has (its last run,
    uncancelled, goes to the end)."""
    steps = 0
    while True:
        before = scene_state()
        work = make_work()
        if not advance(addon, work, steps + 1):
            return steps
        work.close()
        assert_same_scene(before, scene_state())
        assert unchanged(), f"cancelled at step {steps + 1}"
        steps += 1


def textured(addon, tmp_path):
    obj = curved_grid(12)
    face, bary = point_above(obj, 0.0, 0.0)
    path = write_image(tmp_path / "picture.png", 32, 16)
    assert bpy.ops.depict.add_texture(filepath=path, face=face, barycentric=bary, height=0.8,
                                      up=(0.0, 1.0, 0.0)) == {'FINISHED'}
    return obj


@pytest.mark.parametrize("again", [False, True], ids=["first bake", "bake again"])
def test_a_bake_cancelled_at_any_step_leaves_the_mesh_as_it_was(addon, tmp_path, again):
    obj = textured(addon, tmp_path)
    bake = addon.texture.bake
    if again:  # the UV map exists: its coordinates are put back
        assert bpy.ops.depict.bake_textures(resolution=32) == {'FINISHED'}
        layer = obj.data.uv_layers[bake.BAKED_UV_MAP]
        layer.data.foreach_set("uv", np.zeros(2 * len(layer.data), dtype=np.float32))
    steps = cancel_at_every_step(addon, lambda: bake.bake_textures_steps(bpy.context, obj, resolution=32))
    assert steps == 2  # before the UV map, and between it and Blender's bake
    assert bpy.ops.depict.bake_textures(resolution=32) == {'FINISHED'}
    assert obj.data.materials[0] == obj.data.depict_texture.baked_material


def test_the_stepwise_bake_is_the_exec_bake(addon, tmp_path):
    obj = textured(addon, tmp_path)
    bake = addon.texture.bake
    run_threaded(addon, bake.bake_textures_steps(bpy.context, obj, resolution=32, uv_map="stepwise"))
    assert bpy.ops.depict.bake_textures(resolution=32, uv_map="exec") == {'FINISHED'}
    state = snapshot(obj.data)
    np.testing.assert_array_equal(state["uv"]["stepwise"], state["uv"]["exec"])


def test_an_export_cancelled_at_any_step_writes_nothing(addon, tmp_path):
    assert load(tmp_path, json.dumps(small_model())) == {'FINISHED'}
    path = tmp_path / "model.glb"
    export = addon.operators.export_model
    steps = cancel_at_every_step(addon, lambda: export.export_steps(bpy.context, str(path), resolution=32),
                                 unchanged=lambda: not path.exists())
    assert steps == 3  # after the join, between the UV map and the bake, before the glTF export
    path.unlink()  # the last run, to the end
    before = scene_state()
    assert bpy.ops.depict.export_model(filepath=str(path), resolution=32) == {'FINISHED'}
    assert path.stat().st_size > 0
    assert_same_scene(before, scene_state())


class Caller:
    """What an operator's work reads of its operator: its properties, and report()."""

    def __init__(self, **properties):
        self.__dict__.update(properties)
        self.reports = []

    def report(self, kind, message):
        self.reports.append((set(kind), message))


def operator_work(idname, context, token, **properties):
    cls = getattr(bpy.types, idname)
    caller = Caller(**properties)
    return caller, cls.work(caller, context, token)


def new_token(addon):
    return addon.native.load().CancelToken()


def test_make_surface_cancelled_at_any_step_leaves_the_scene_as_it_was(addon, tmp_path):
    assert load(tmp_path, json.dumps(small_model())) == {'FINISHED'}
    properties = dict(blend_radius=0.1, voxel_size=0.02)
    steps = cancel_at_every_step(addon, lambda: operator_work("DEPICT_OT_make_surface", bpy.context,
                                                             new_token(addon), **properties)[1])
    assert steps == 3  # before the remesh, before the blend, during the blend
    # To the end with the blend on a worker thread: the EXEC call's surface.
    caller, work = operator_work("DEPICT_OT_make_surface", bpy.context, new_token(addon), **properties)
    assert run_threaded(addon, work) == {'FINISHED'}, caller.reports
    surface = addon.annotate.one_surface.surface_object(bpy.context.scene)
    threaded = snapshot(surface.data)["positions"]
    addon.annotate.one_surface.remove(bpy.context.scene)
    assert bpy.ops.depict.make_surface(**properties) == {'FINISHED'}
    surface = addon.annotate.one_surface.surface_object(bpy.context.scene)
    # The same surface up to float32 rounding (the blend sums on several threads).
    np.testing.assert_allclose(snapshot(surface.data)["positions"], threaded, rtol=0, atol=1e-6)


def test_load_annotations_cancelled_at_any_step_leaves_the_scene_as_it_was(addon, tmp_path):
    assert load(tmp_path, json.dumps(small_model())) == {'FINISHED'}
    data = small_model()
    data["primitives"].append({"id": 3, "name": "tail", "type": "ellipsoid", "center": [-0.6, 0.1],
                               "major": 0.2, "minor": 0.1})
    path = tmp_path / "other.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    properties = dict(filepath=str(path), setup_drawing=False)
    steps = cancel_at_every_step(addon, lambda: operator_work("DEPICT_OT_load_annotations", bpy.context,
                                                             new_token(addon), **properties)[1])
    assert steps == 3  # reading the file, building the model, before writing the parts
    assert [p.id for p in bpy.context.scene.depict_annotate.primitives] == [1, 2, 3]  # the last run's
    assert load(tmp_path, json.dumps(small_model())) == {'FINISHED'}
    caller, work = operator_work("DEPICT_OT_load_annotations", bpy.context, new_token(addon), **properties)
    assert run_threaded(addon, work) == {'FINISHED'}, caller.reports
    assert [p.id for p in bpy.context.scene.depict_annotate.primitives] == [1, 2, 3]
