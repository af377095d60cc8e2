"""The stroke list (thesis ch. 2 §2.4): stored in the .blend, re-solved on edit, replayed, undone;
bad strokes leave mesh and list untouched with a message."""

import bpy
import numpy as np
import pytest

from mesh_state import assert_unchanged, positions, snapshot
from test_shading_stroke import flat_patch, setup_camera, vertical_stroke


def horizontal_stroke(y=0.1, **kw):
    from test_shading_stroke import to_image
    v = to_image(y)
    points = [{"name": "", "co": (u, v)} for u in np.linspace(to_image(-0.3), to_image(0.45), 20)]
    return vertical_stroke(points=points, **kw)


def test_strokes_are_stored_and_survive_save_and_reload(addon, tmp_path):
    obj = flat_patch()
    assert vertical_stroke(value=0.6) == {'FINISHED'}
    assert horizontal_stroke(value=0.8, mode='REPLACE', width=30.0) == {'FINISHED'}
    state = obj.depict_shading
    assert len(state.strokes) == 2
    assert state.base_mesh is not None and state.base_mesh is not obj.data
    first, second = state.strokes
    assert (first.mode, round(first.value, 5), second.mode, second.width) == ('MULTIPLY', 0.6, 'REPLACE', 30.0)
    assert len(first.points) == 25
    V = positions(obj.data)
    path = str(tmp_path / "strokes.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects["Grid"]
    state = obj.depict_shading
    assert len(state.strokes) == 2 and state.base_mesh is not None
    np.testing.assert_array_equal(positions(obj.data), V)
    # The base is the mesh before the first stroke: a flat grid.
    assert np.all(positions(state.base_mesh)[:, 2] == 0.0)
    # Replaying the stored list from the base gives the same mesh, bit for bit.
    core = addon.native.load()
    api = __import__(addon.__name__ + ".shading.api", fromlist=["api"])
    api.replay_items(core, obj)
    np.testing.assert_array_equal(positions(obj.data), V)


def test_editing_a_stroke_resolves_it_and_replays_the_rest(addon):
    # Reference: the edited first stroke applied fresh, then the second.
    obj = flat_patch()
    assert vertical_stroke(value=0.5) == {'FINISHED'}
    assert horizontal_stroke(value=0.8) == {'FINISHED'}
    expected = positions(obj.data)
    bpy.data.objects.remove(obj)

    obj = flat_patch()
    assert vertical_stroke(value=0.7) == {'FINISHED'}
    assert horizontal_stroke(value=0.8) == {'FINISHED'}
    assert not np.array_equal(positions(obj.data), expected)
    obj.depict_shading.strokes[0].value = 0.5  # the update callback replays
    assert obj.depict_shading.message == ""
    np.testing.assert_array_equal(positions(obj.data), expected)


@pytest.mark.parametrize("attribute, before, after", [("value", 0.7, 0.5), ("mode", 'MULTIPLY', 'REPLACE'),
                                                      ("width", 40.0, 30.0)])
def test_editing_the_last_stroke_equals_a_fresh_application(addon, attribute, before, after):
    api = __import__(addon.__name__ + ".shading.api", fromlist=["api"])
    obj = flat_patch()
    assert vertical_stroke(**{attribute: after}) == {'FINISHED'}
    expected = positions(obj.data)
    bpy.data.objects.remove(obj)
    obj = flat_patch()
    assert vertical_stroke(**{attribute: before}) == {'FINISHED'}
    setattr(obj.depict_shading.strokes[0], attribute, after)
    assert obj.depict_shading.message == ""
    # Value and mode only change the targets: the last stroke is re-solved with its
    # factorization (§2.6.2); a new width changes the constraints: the list is replayed.
    assert api.last_method == ("replay" if attribute == "width" else "resolve")
    np.testing.assert_array_equal(positions(obj.data), expected)


def test_flip_slope_and_delete(addon):
    obj = flat_patch()
    assert vertical_stroke(value=0.6) == {'FINISHED'}
    mesh = obj.data
    z = positions(mesh)[:, 2].copy()
    assert bpy.ops.depict.shading_flip_slope() == {'FINISHED'}
    assert obj.depict_shading.strokes[0].flip_slope
    flipped = positions(mesh)[:, 2]
    # The other slope: the surface tilts the other way under the stroke.
    V = positions(mesh)
    under = (np.abs(V[:, 0] - 0.03) < 0.02) & (np.abs(V[:, 1]) < 0.3)
    N = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("normal", N)
    assert not np.allclose(flipped, z)
    bpy.ops.depict.shading_flip_slope()
    N2 = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("normal", N2)
    assert np.sign(np.median(N.reshape(-1, 3)[under, 0])) == -np.sign(np.median(N2.reshape(-1, 3)[under, 0]))
    assert bpy.ops.depict.shading_stroke_delete() == {'FINISHED'}
    assert len(obj.depict_shading.strokes) == 0
    assert np.all(positions(mesh)[:, 2] == 0.0)


def test_a_mesh_edited_elsewhere_is_not_overwritten_by_replay(addon):
    obj = flat_patch()
    assert vertical_stroke(value=0.6) == {'FINISHED'}
    V = positions(obj.data)
    V[0, 2] += 0.1
    obj.data.vertices.foreach_set("co", V.astype(np.float32).ravel())
    obj.data.update()
    obj.depict_shading.strokes[0].value = 0.5
    assert "edited by another tool" in obj.depict_shading.message
    assert abs(obj.depict_shading.strokes[0].value - 0.6) < 1e-6  # the edit is refused
    np.testing.assert_array_equal(positions(obj.data), V.astype(np.float32))


def sphere():
    for o in list(bpy.data.objects):
        if o.type == 'MESH':
            bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=0.5)
    setup_camera()
    return bpy.context.active_object


def stroke(points, **kw):
    args = dict(space='CAMERA', light_source='VIEW', kind='SHADING', mode='MULTIPLY', value=0.8, width=16.0,
                softness=0.0, points=[{"name": "", "co": p} for p in points])
    args.update(kw)
    return bpy.ops.depict.shading_stroke(**args)


@pytest.mark.parametrize("name, make, points, kw, message", [
    ("misses", flat_patch, [(0.95, 0.05), (0.99, 0.3)], {}, "no point of the stroke|miss"),
    ("zero length", flat_patch, [(0.5, 0.5), (0.5, 0.5)], {}, "length"),
    ("one point", flat_patch, [(0.5, 0.5)], {}, "two points"),
    ("too coarse", flat_patch, [(0.3, 0.5), (0.7, 0.5)], {"refine": False, "width": 1.0}, "coarse"),
])
def test_bad_strokes_leave_mesh_and_list_untouched(addon, name, make, points, kw, message):
    obj = make()
    before = snapshot(obj.data)
    with pytest.raises(RuntimeError, match=f"not applied|two points") as info:
        stroke(points, **kw)
    import re
    assert re.search(message, str(info.value), re.IGNORECASE), str(info.value)
    assert_unchanged(before, snapshot(obj.data))
    assert len(obj.depict_shading.strokes) == 0
    assert obj.depict_shading.base_mesh is None
    assert not any(m.name.startswith(".depict") for m in bpy.data.meshes)


@pytest.mark.parametrize("name, points, clipped", [
    ("silhouette", [(0.5 + 0.1, 0.5 + 0.1), (0.5 + 0.1, 0.5 + 0.5)], "clipped at a silhouette"),
    ("highlight", [(0.5, 0.5), (0.5 + 0.25, 0.5)], "started past a highlight"),
])
def test_strokes_over_a_silhouette_or_from_a_highlight_apply_clipped(addon, name, points, clipped):
    obj = sphere()
    try:
        assert stroke(points) == {'FINISHED'}
    except RuntimeError as error:
        # A stroke wholly on the highlight: the message says what to do instead.
        assert name == "highlight" and "Draw it longer, beside the highlight" in str(error), str(error)
        assert len(obj.depict_shading.strokes) == 0
        return
    assert len(obj.depict_shading.strokes) == 1
    assert clipped in obj.depict_shading.strokes[0].summary, obj.depict_shading.strokes[0].summary


def test_non_manifold_mesh_is_refused(addon):
    from mesh_state import mesh_from_pydata
    V = [(0, 0, 0), (0.4, 0, 0), (0, 0.4, 0), (0, -0.4, 0), (0, 0, 0.4)]
    obj = mesh_from_pydata("Fan", V, [(0, 1, 2), (1, 0, 3), (0, 1, 4)])
    setup_camera()
    before = snapshot(obj.data)
    with pytest.raises(RuntimeError, match="No shading strokes here: Edge 1 .* is shared by 3 faces"):
        stroke([(0.45, 0.55), (0.65, 0.55)])
    assert_unchanged(before, snapshot(obj.data))


def test_background_script_without_a_view_gets_a_clear_message(addon):
    flat_patch()
    with pytest.raises(RuntimeError, match="3D viewport"):
        stroke([(10, 10), (100, 100)], space='REGION')
    bpy.context.scene.camera = None
    with pytest.raises(RuntimeError, match="scene camera"):
        stroke([(0.1, 0.1), (0.9, 0.9)])
