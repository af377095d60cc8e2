"""One native session across strokes (sessions.session_for): consecutive strokes on an unchanged mesh
load it into the session of the stroke before instead of opening a new one, with the same result bit for
bit; an edit by another tool, or undo, between strokes makes the next stroke open a new one."""

import contextlib

import bpy
import numpy as np
import pytest

from mesh_state import positions
from test_shading_list import horizontal_stroke
from test_shading_stroke import flat_patch, vertical_stroke


def shading_modules(addon):
    """(shading.api, shading.sessions) of the installed add-on."""
    return (__import__(addon.__name__ + ".shading.api", fromlist=["api"]),
            __import__(addon.__name__ + ".shading.sessions", fromlist=["sessions"]))


@contextlib.contextmanager
def counted_editors(addon):
    """Counts native ShadingEditor constructions (new sessions) while it lasts."""
    sh = addon.native.load().shading
    original = sh.ShadingEditor
    made = []

    class CountingEditor(original):
        def __init__(self, *args):
            made.append(1)
            super().__init__(*args)

    sh.ShadingEditor = CountingEditor
    try:
        yield made
    finally:
        sh.ShadingEditor = original


def loops(mesh):
    out = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", out)
    return out


def three_strokes(**kw):
    """Three refined strokes; the frozen group on (unless kw says otherwise), so every stroke reads it again."""
    common = {"frozen": 'GROUP', "frozen_group": "Left", **kw}
    assert vertical_stroke(value=0.6, **common) == {'FINISHED'}
    assert horizontal_stroke(value=0.8, **common) == {'FINISHED'}
    assert vertical_stroke(x=-0.2, value=1.2, width=30.0, **common) == {'FINISHED'}


def test_consecutive_strokes_share_one_session_and_match_fresh_sessions(addon):
    api, sessions = shading_modules(addon)
    sessions.forget_sessions()
    obj = flat_patch()
    with counted_editors(addon) as made:
        three_strokes()
    assert len(made) == 1, "the second and third stroke reuse the first stroke's session"
    assert len(obj.data.vertices) > 25 * 25, "refinement added vertices (faces reordered in between)"
    kept_V, kept_loops = positions(obj.data), loops(obj.data)
    strokes = [item.summary for item in obj.depict_shading.strokes]

    obj = flat_patch()
    original_apply = api.apply_and_record

    def fresh_apply(*args, **kw):  # forget the kept session before every stroke
        sessions.forget_sessions()
        return original_apply(*args, **kw)

    with counted_editors(addon) as made:
        api.apply_and_record = fresh_apply
        try:
            three_strokes()
        finally:
            api.apply_and_record = original_apply
    assert len(made) == 3
    np.testing.assert_array_equal(loops(obj.data), kept_loops)
    np.testing.assert_array_equal(positions(obj.data), kept_V)
    assert [item.summary for item in obj.depict_shading.strokes] == strokes


def test_replay_uses_one_session_for_the_list(addon):
    obj = flat_patch()
    three_strokes()
    expected = positions(obj.data)
    with counted_editors(addon) as made:
        obj.depict_shading.strokes[0].value = 0.5
        assert obj.depict_shading.message == ""
        obj.depict_shading.strokes[0].value = 0.6  # and back: the same mesh as before
    assert len(made) == 2, "each replay of three strokes opens one session"
    np.testing.assert_array_equal(positions(obj.data), expected)


def test_an_edit_between_strokes_opens_a_new_session(addon):
    obj = flat_patch()
    with counted_editors(addon) as made:
        assert vertical_stroke() == {'FINISHED'}
        obj.data.vertices[3].co.z += 0.01  # another tool's edit
        obj.data.update()
        assert horizontal_stroke() == {'FINISHED'}
        assert len(made) == 2
        assert vertical_stroke(x=-0.2) == {'FINISHED'}
        assert len(made) == 2, "after the new session's stroke it is kept again"
    assert obj.data.vertices[3].co.z != 0.0, "the edit is kept"


def test_undo_between_strokes_opens_a_new_session(addon):
    window = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=window, screen=window.screen):
        obj = flat_patch()
        name = obj.name
        bpy.ops.ed.undo_push(message="before strokes")
        with counted_editors(addon) as made:
            assert vertical_stroke() == {'FINISHED'}
            bpy.ops.ed.undo_push(message="first stroke")
            after_first = positions(bpy.data.objects[name].data)
            assert horizontal_stroke() == {'FINISHED'}
            bpy.ops.ed.undo_push(message="second stroke")
            assert len(made) == 1
            bpy.ops.ed.undo()
            obj = bpy.data.objects[name]
            np.testing.assert_array_equal(positions(obj.data), after_first)
            assert len(obj.depict_shading.strokes) == 1
            # The kept session holds the second stroke's mesh: the next stroke must not use it.
            assert vertical_stroke(x=-0.2) == {'FINISHED'}
            assert len(made) == 2
        reference = positions(bpy.data.objects[name].data)

    # The same two strokes without the undone one give the same mesh.
    obj = flat_patch()
    assert vertical_stroke() == {'FINISHED'}
    assert vertical_stroke(x=-0.2) == {'FINISHED'}
    np.testing.assert_array_equal(positions(obj.data), reference)


def camera_params(addon, obj, points, **kw):
    engine = __import__(addon.__name__ + ".shading.engine", fromlist=["engine"])
    views = __import__(addon.__name__ + ".shading.views", fromlist=["views"])
    view = views.camera_view(bpy.context.scene, bpy.context.evaluated_depsgraph_get())
    size = np.array(view[2], dtype=np.float64)
    return engine.StrokeParams(value=0.7, width=40.0, softness=0.0, view_matrix=view[0], window_matrix=view[1],
                               region_size=view[2], light=np.array([0.0, 0.0, 1.0]),
                               points=np.asarray(points, dtype=np.float64) * size,
                               object_matrix=np.array([list(r) for r in obj.matrix_world]), **kw)


def test_preview_solves_a_band_and_apply_after_it_is_the_exact_stroke(addon):
    engine = __import__(addon.__name__ + ".shading.engine", fromlist=["engine"])
    api, sessions = shading_modules(addon)
    core = addon.native.load()
    points = [(0.45, v) for v in np.linspace(0.1, 0.9, 25)]
    obj = flat_patch(cuts=48)
    params = camera_params(addon, obj, points)
    session = sessions.session_for(core, obj, params)
    V, _normals, _F = session.preview(params.points)
    assert session.options.region.radius == 1e300, "the preview leaves the stroke's own ROI as it was"
    image = np.array([session.camera.project(v) for v in session.V])
    distance = np.min(np.linalg.norm(image[:, None, :] - params.points[None, :, :], axis=2), axis=1)
    moved = np.any(V[:len(session.V)] != session.V, axis=1)  # new vertices of refinement follow
    band = engine.PREVIEW_BAND_WIDTHS * params.width
    assert moved.any() and distance[moved].max() <= band + 1.0
    assert np.any(distance > band + 10.0), "the patch reaches beyond the band"
    session.attributes.width = 0.5 * params.width  # as the tool's pressure-width preview leaves it
    outcome, _note = api.apply_and_record(core, obj, params, session=session)
    assert outcome.session is session
    assert outcome.roi_size > np.count_nonzero(distance <= band + 1.0), "the stroke solves its whole ROI"
    roi_size = outcome.roi_size
    previewed = positions(obj.data)

    obj = flat_patch(cuts=48)
    outcome, _note = api.apply_and_record(core, obj, camera_params(addon, obj, points))
    assert outcome.session is not session and outcome.roi_size == roi_size
    np.testing.assert_array_equal(positions(obj.data), previewed)


def test_a_cancelled_or_failed_stroke_gives_its_session_back(addon):
    engine = __import__(addon.__name__ + ".shading.engine", fromlist=["engine"])
    api, sessions = shading_modules(addon)
    core = addon.native.load()
    obj = flat_patch()
    assert vertical_stroke() == {'FINISHED'}
    params = camera_params(addon, obj, [(0.45, v) for v in np.linspace(0.1, 0.9, 25)])
    with counted_editors(addon) as made:
        session = sessions.session_for(core, obj, params)  # the tool's press
        assert len(made) == 0, "the last stroke's session"
        sessions.keep_session(obj, session)  # Esc: the stroke being drawn is cancelled
        assert sessions.session_for(core, obj, params) is session
        with pytest.raises(engine.ShadingFailure, match="two points"):
            api.apply_and_record(core, obj, camera_params(addon, obj, [(0.5, 0.5)]), session=session)
        assert len(obj.depict_shading.strokes) == 1
        assert sessions.session_for(core, obj, params) is session, "the failed stroke gave it back"
        sessions.keep_session(obj, session)
        obj.data.vertices[3].co.z += 0.01  # another tool's edit
        obj.data.update()
        assert sessions.session_for(core, obj, params) is not session
        assert len(made) == 1


def triangle_patch():
    """flat_patch triangulated, without vertex groups: its refined strokes are written in place."""
    import bmesh
    obj = flat_patch(frozen_left=False)
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bmesh.ops.triangulate(bm, faces=bm.faces[:])
    bm.to_mesh(obj.data)
    bm.free()
    return obj


def test_strokes_written_in_place_keep_the_session_and_match_fresh_sessions(addon):
    api, sessions = shading_modules(addon)
    engine = __import__(addon.__name__ + ".shading.engine", fromlist=["engine"])
    sessions.forget_sessions()
    obj = triangle_patch()
    loads = []
    original_load = engine.Session.load

    def counted_load(session, *args, **kw):
        loads.append(session.written is not None)
        return original_load(session, *args, **kw)

    engine.Session.load = counted_load
    try:
        with counted_editors(addon) as made:
            three_strokes(frozen='NONE', frozen_group="")
    finally:
        engine.Session.load = original_load
    assert len(made) == 1 and loads[1:] == [True, True], "strokes 2 and 3 take the written mesh (set_vertices)"
    kept_V, kept_loops = positions(obj.data), loops(obj.data)

    obj = triangle_patch()
    original_apply = api.apply_and_record

    def fresh_apply(*args, **kw):
        sessions.forget_sessions()
        return original_apply(*args, **kw)

    api.apply_and_record = fresh_apply
    try:
        three_strokes(frozen='NONE', frozen_group="")
    finally:
        api.apply_and_record = original_apply
    np.testing.assert_array_equal(loops(obj.data), kept_loops)
    np.testing.assert_array_equal(positions(obj.data), kept_V)
