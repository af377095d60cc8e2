"""Texture deformation through the operators (thesis §1.3, §1.4): pins hold
exactly, removing one springs back, plastic keeps and composes (Figs. 1.4,
1.5), glue walls and the radius widget, bad input, undo of every operator."""

import bpy
import numpy as np
import pytest

from test_texture_support import (assert_same_state, curved_grid, layer_state, loop_uvs, point_above, positions,
                                  shown_alpha, texture_api, textured_grid, triangles, uv_at, window_override,
                                  write_image)


@pytest.fixture
def textured(addon, tmp_path):
    """A curved grid with a 1.6 x 0.8 texture centred at the origin (the patch holds all of it)."""
    return textured_grid(tmp_path)


def layer(obj):
    return obj.data.depict_texture.layers[0]


def uvs(obj):
    return loop_uvs(obj.data, layer(obj).uv_map).copy()


def drag(obj, start, end, *args, **kw):
    a, b = point_above(obj, *start), point_above(obj, *end)
    return bpy.ops.depict.drag_texture(*args, face=a[0], barycentric=a[1], face_to=b[0], barycentric_to=b[1], **kw)


def stroke(obj, xy):
    return [{"name": "", "face": point_above(obj, x, y)[0], "barycentric": (1 / 3, 1 / 3, 1 / 3),
             "location": (-1.0, -1.0)} for x, y in xy]


def circle(r, n=240, centre=(0.0, 0.0)):
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])


def loop_distance(obj, centre):
    """Per loop: distance of its vertex from centre in the xy plane."""
    mesh = obj.data
    loop_vertex = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loop_vertex)
    return np.linalg.norm(positions(mesh)[loop_vertex, :2] - np.asarray(centre), axis=1)


def test_a_pin_holds_its_texture_point_exactly(textured):
    obj = textured
    before = uvs(obj)
    assert drag(obj, (0.05, 0.0), (0.15, 0.08)) == {'FINISHED'}
    pin = layer(obj).pins[0]
    held = np.array(pin["texture_point"])
    end = point_above(obj, 0.15, 0.08)
    np.testing.assert_allclose(uv_at(obj, layer(obj).uv_map, *end), held, atol=1e-6)
    # The grabbed texture point is the one that was under the start point.
    start = point_above(obj, 0.05, 0.0)
    np.testing.assert_allclose(held, uv_at_loops(obj, before, *start), atol=1e-6)
    # A pin with a given texture point.
    p = point_above(obj, -0.3, -0.1)
    assert bpy.ops.depict.add_pin(face=p[0], barycentric=p[1], use_texture_point=True,
                                  texture_point=(0.3, 0.4)) == {'FINISHED'}
    np.testing.assert_allclose(uv_at(obj, layer(obj).uv_map, *p), [0.3, 0.4], atol=1e-6)
    np.testing.assert_allclose(uv_at(obj, layer(obj).uv_map, *end), held, atol=1e-6)  # the first still holds
    # Moving a pin carries its texture point.
    q = point_above(obj, -0.35, -0.05)
    assert bpy.ops.depict.move_pin(index=1, face_to=q[0], barycentric_to=q[1]) == {'FINISHED'}
    np.testing.assert_allclose(uv_at(obj, layer(obj).uv_map, *q), [0.3, 0.4], atol=1e-6)


def uv_at_loops(obj, loop_uv, face, barycentric):
    _, L = triangles(obj.data)
    return np.asarray(barycentric) @ loop_uv[L[face]]


def test_removing_pins_springs_back(textured):
    obj = textured
    rest = uvs(obj)
    drag(obj, (0.05, 0.0), (0.15, 0.08))
    drag(obj, (-0.3, 0.1), (-0.35, 0.0))
    assert np.abs(uvs(obj) - rest).max() > 1e-2
    assert bpy.ops.depict.remove_pin(index=0) == {'FINISHED'}
    assert len(layer(obj).pins) == 1
    assert bpy.ops.depict.remove_pin(index=0) == {'FINISHED'}
    np.testing.assert_allclose(uvs(obj), rest, atol=2e-7)  # back to the unconstrained state (Fig. 1.5d)


def test_plastic_keeps_the_texture_and_later_deformations_compose(textured):
    obj = textured
    rest = uvs(obj)
    drag(obj, (0.05, 0.0), (0.15, 0.08))
    squeezed = uvs(obj)
    assert bpy.ops.depict.make_plastic() == {'FINISHED'}
    assert layer(obj).metric == 'TEXTURE' and len(layer(obj).pins) == 0 and layer(obj).plastic_conversions == 1
    np.testing.assert_array_equal(uvs(obj), squeezed)  # the texture does not move
    drag(obj, (-0.3, 0.1), (-0.4, 0.15))
    stretched = uvs(obj)
    assert np.abs(stretched - squeezed).max() > 1e-2
    # Near the first (dropped) pin the plastic deformation stays: no spring back to the rest state.
    first = point_above(obj, 0.15, 0.08)
    held = uv_at_loops(obj, squeezed, *first)
    assert np.linalg.norm(uv_at(obj, layer(obj).uv_map, *first) - held) < np.linalg.norm(
        uv_at_loops(obj, rest, *first) - held)
    # Removing the later pin returns to the plastic state, not to the original one (Fig. 1.4d).
    bpy.ops.depict.remove_pin(index=0)
    np.testing.assert_allclose(uvs(obj), squeezed, atol=2e-7)
    assert np.abs(squeezed - rest).max() > 1e-2


@pytest.mark.parametrize("inside_edit", [True, False])
def test_a_closed_glue_ring_is_a_wall_both_ways(textured, inside_edit):
    obj = textured
    assert bpy.ops.depict.glue_texture(stroke=stroke(obj, circle(0.3))) == {'FINISHED'}
    before = uvs(obj)
    d = loop_distance(obj, (0.0, 0.0))
    if inside_edit:
        drag(obj, (0.02, 0.01), (0.1, 0.06))
        protected, edited = d > 0.3 + 0.12, d < 0.15
    else:
        drag(obj, (0.55, 0.0), (0.6, 0.1))
        protected, edited = d < 0.3 - 0.12, (d > 0.45) & (d < 0.7)
    after = uvs(obj)
    np.testing.assert_array_equal(after[protected], before[protected])  # exactly, to the last bit
    assert np.abs(after[edited] - before[edited]).max() > 1e-3


STROKE = [(-0.4, -0.2), (-0.3, -0.2)]   # a glue brush stroke (radius 0.05), outside the ring below
RING = 0.3                              # a closed glue ring around the origin, a wall


def _glue(obj, which):
    if which == "stroke":
        return bpy.ops.depict.glue_texture(stroke=stroke(obj, STROKE), radius=0.05)
    return bpy.ops.depict.glue_texture(stroke=stroke(obj, circle(RING)))


def _drag_targets(obj):
    """Two drags as (surface point, texture point pinned there): one inside the ring, one next to the
    stroke, each carrying the texture point of the untouched texture at its start."""
    return [(point_above(obj, *end), tuple(uv_at(obj, layer(obj).uv_map, *point_above(obj, *start))))
            for start, end in (((0.02, 0.01), (0.1, 0.06)), ((-0.45, -0.1), (-0.5, -0.04)))]


def _pin(obj, targets):
    for (face, bary), texture_point in targets:
        assert bpy.ops.depict.add_pin(face=face, barycentric=bary, use_texture_point=True,
                                      texture_point=texture_point) == {'FINISHED'}


def _twin(tmp_path, name):
    """A second textured grid, made as the ``textured`` fixture makes its own."""
    other = curved_grid(24, name=name)
    face, bary = point_above(other, 0.0, 0.0)
    assert bpy.ops.depict.add_texture(filepath=write_image(tmp_path / f"{name}.png", 64, 32), face=face,
                                      barycentric=bary, height=0.8, up=(0.0, 1.0, 0.0)) == {'FINISHED'}
    return other


@pytest.mark.parametrize("removed", ["ring", "stroke"])
def test_removing_one_glue_record_is_as_if_it_had_never_been_glued(addon, textured, tmp_path, removed):
    session, _ = texture_api(addon)
    kept = "stroke" if removed == "ring" else "ring"
    a = textured
    targets = _drag_targets(a)
    for which in ("stroke", "ring"):
        assert _glue(a, which) == {'FINISHED'}
    _pin(a, targets)
    glued_uv = session.get_session(a).uv.copy()
    b = _twin(tmp_path, "Twin")           # the same edits without the removed record
    assert _glue(b, kept) == {'FINISHED'}
    _pin(b, targets)
    twin = session.get_session(b)
    assert np.abs(glued_uv - twin.uv).max() > 1e-3  # the removed record made a difference
    bpy.context.view_layer.objects.active = a
    index = ["stroke", "ring"].index(removed)
    assert bpy.ops.depict.remove_glue(index=index) == {'FINISHED'}
    assert [g.kind for g in layer(a).glues] == [layer(b).glues[0].kind]
    np.testing.assert_array_equal(layer(a).glues[0]["faces"], layer(b).glues[0]["faces"])
    live = session.get_session(a)
    np.testing.assert_allclose(live.uv, twin.uv, atol=1e-9)
    np.testing.assert_allclose(uvs(a), uvs(b), atol=1e-6)  # the float32 UV map
    assert len(layer(a).pins) == len(layer(b).pins) == 2
    # And it goes on behaving so: the same drag, inside and outside the ring, gives the same texture.
    for start, end in (((0.05, -0.05), (0.0, -0.12)), ((0.5, 0.2), (0.55, 0.3))):
        for obj in (a, b):
            bpy.context.view_layer.objects.active = obj
            assert drag(obj, start, end) == {'FINISHED'}
        np.testing.assert_allclose(session.get_session(a).uv, session.get_session(b).uv, atol=1e-9)
    # Stored: saved and reopened, the texture is the same, still without the record.
    uv, name, faces = session.get_session(a).uv.copy(), a.name, np.array(layer(a).glues[0]["faces"])
    path = str(tmp_path / "unglued.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    a = bpy.data.objects[name]
    assert len(layer(a).glues) == 1
    np.testing.assert_array_equal(layer(a).glues[0]["faces"], faces)
    np.testing.assert_allclose(session.get_session(a).uv, uv, atol=1e-12)


def test_glue_eraser_takes_triangles_out_of_brush_strokes(addon, textured, tmp_path):
    session, _ = texture_api(addon)
    a = textured
    line = [(x, -0.2) for x in np.linspace(-0.4, 0.4, 9)]
    assert bpy.ops.depict.glue_texture(stroke=stroke(a, line), radius=0.05) == {'FINISHED'}
    assert layer(a).active_glue == 0
    glued = np.array(layer(a).glues[0]["faces"])
    state = layer_state(a)
    with pytest.raises(RuntimeError, match="No glue brush stroke"):
        bpy.ops.depict.glue_texture(stroke=stroke(a, [(0.3, 0.4)]), radius=0.05, erase=True)
    assert_same_state(state, layer_state(a))
    assert bpy.ops.depict.glue_texture(stroke=stroke(a, [(0.0, -0.2)]), radius=0.1, erase=True) == {'FINISHED'}
    remaining = np.array(layer(a).glues[0]["faces"])
    assert 0 < remaining.size < glued.size and np.all(np.isin(remaining, glued))
    erased = np.setdiff1d(glued, remaining)
    assert np.all(np.isin(erased, session.get_session(a).stroke_faces(
        [session.surface_point_near(a, (0.0, -0.2, 0.0))], 0.1)))
    drag(a, (0.0, -0.1), (0.05, -0.15))
    # The same as gluing only what is left (session API), then the same drag.
    b = _twin(tmp_path, "Twin")
    twin = session.get_session(b)
    twin.glue_faces(remaining)
    twin.commit()
    drag(b, (0.0, -0.1), (0.05, -0.15))
    np.testing.assert_allclose(session.get_session(a).uv, session.get_session(b).uv, atol=1e-9)
    # Erasing all of it removes the record.
    bpy.context.view_layer.objects.active = a
    assert bpy.ops.depict.glue_texture(stroke=stroke(a, line), radius=0.1, erase=True) == {'FINISHED'}
    assert len(layer(a).glues) == 0 and layer(a).active_glue == -1


def test_remove_glue_bad_input_reports_and_changes_nothing(textured):
    obj = textured
    state = layer_state(obj)
    with pytest.raises(RuntimeError, match="No glue record .* is selected"):
        bpy.ops.depict.remove_glue()
    with pytest.raises(RuntimeError, match="has no glue record 3"):
        bpy.ops.depict.remove_glue(index=3)
    assert_same_state(state, layer_state(obj))


def test_radius_widget_limits_the_edit_and_goes_with_its_pin(textured):
    obj = textured
    assert bpy.ops.depict.set_texture_radius(use_radius=True, unit='SCENE', scene_radius=0.3) == {'FINISHED'}
    before = uvs(obj)
    drag(obj, (0.1, 0.0), (0.15, 0.05))
    assert len(layer(obj).glues) == 1 and layer(obj).glues[0].kind == 'RING'
    assert layer(obj).pins[0].ring == layer(obj).glues[0].uid
    # Distances in 3D from the pin's start point: the ring is a sphere of radius 0.3 there.
    mesh = obj.data
    loop_vertex = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loop_vertex)
    f, w = point_above(obj, 0.1, 0.0)
    F, _ = triangles(mesh)
    centre = np.asarray(w) @ positions(mesh)[F[f]]
    d = np.linalg.norm(positions(mesh)[loop_vertex] - centre, axis=1)
    after = uvs(obj)
    np.testing.assert_array_equal(after[d > 0.3 + 0.12], before[d > 0.3 + 0.12])
    assert np.abs(after[d < 0.1] - before[d < 0.1]).max() > 1e-3
    bpy.ops.depict.remove_pin(index=0)
    assert len(layer(obj).glues) == 0  # the ring goes with its pin
    np.testing.assert_allclose(uvs(obj), before, atol=2e-7)


def test_bad_constraints_report_and_change_nothing(textured):
    obj = textured
    p = point_above(obj, 0.1, 0.1)
    bpy.ops.depict.add_pin(face=p[0], barycentric=p[1])
    bpy.ops.depict.glue_texture(stroke=stroke(obj, [(-0.3, -0.2)]), radius=0.1)
    state = layer_state(obj)
    glued = point_above(obj, -0.3, -0.2)
    cases = [
        (dict(face=p[0], barycentric=p[1]), "(?i)duplicate constraint"),
        (dict(face=p[0], barycentric=p[1], use_texture_point=True, texture_point=(0.9, 0.9)),
         "(?i)contradictory constraint"),
        (dict(face=glued[0], barycentric=glued[1]), "(?i)inside glue"),
        (dict(location=(2.0, 2.0)), "Nothing of 'Curved' is under"),
        (dict(face=p[0], barycentric=(0.9, 0.3, 0.2)), "must be non-negative and sum to 1"),
    ]
    for kwargs, message in cases:
        with pytest.raises(RuntimeError, match=message):
            bpy.ops.depict.add_pin(**kwargs)
        assert_same_state(state, layer_state(obj))
    # More constraints than a triangle's three corners can satisfy.
    q = point_above(obj, -0.1, 0.2)[0]
    for w in [(0.6, 0.2, 0.2), (0.2, 0.6, 0.2), (0.2, 0.2, 0.6)]:
        assert bpy.ops.depict.add_pin(face=q, barycentric=w, use_texture_point=True, texture_point=(0.4, 0.6)) \
            == {'FINISHED'}
    state = layer_state(obj)
    with pytest.raises(RuntimeError, match="(?i)depend|too close|too many"):
        bpy.ops.depict.add_pin(face=q, barycentric=(1 / 3, 1 / 3, 1 / 3), use_texture_point=True,
                               texture_point=(0.5, 0.5))
    assert_same_state(state, layer_state(obj))
    with pytest.raises(RuntimeError, match="has no pin 9"):
        bpy.ops.depict.remove_pin(index=9)
    outside = point_above(obj, 0.95, 0.95)
    with pytest.raises(RuntimeError, match="(?i)outside the patch|not in the texture's patch|no glued face"):
        bpy.ops.depict.glue_texture(stroke=stroke(obj, [(0.95, 0.95)]))
    with pytest.raises(RuntimeError, match="off the texture's patch.*pick a point on or near the picture"):
        bpy.ops.depict.add_pin(face=outside[0], barycentric=outside[1])
    with pytest.raises(RuntimeError, match="stroke has no points"):
        bpy.ops.depict.glue_texture(stroke=[])
    assert_same_state(state, layer_state(obj))


def _setup_for_undo(obj):
    drag(obj, (0.05, 0.0), (0.12, 0.05))
    bpy.ops.depict.glue_texture(stroke=stroke(obj, [(-0.4, -0.2), (-0.3, -0.2)]), radius=0.05)


def _mask_alpha(obj):
    return shown_alpha(layer(obj).mask)


UNDO_CASES = {
    "drag": lambda obj: drag(obj, (-0.2, 0.1), (-0.25, 0.15), 'EXEC_DEFAULT', True),
    "add_pin": lambda obj: bpy.ops.depict.add_pin('EXEC_DEFAULT', True, face=point_above(obj, 0.2, -0.2)[0],
                                                  use_texture_point=True, texture_point=(0.6, 0.3)),
    "move_pin": lambda obj: bpy.ops.depict.move_pin('EXEC_DEFAULT', True, index=0,
                                                    face_to=point_above(obj, 0.2, 0.1)[0]),
    "remove_pin": lambda obj: bpy.ops.depict.remove_pin('EXEC_DEFAULT', True, index=0),
    "glue": lambda obj: bpy.ops.depict.glue_texture('EXEC_DEFAULT', True, stroke=stroke(obj, [(0.3, 0.2)]),
                                                    radius=0.1),
    "clear_glue": lambda obj: bpy.ops.depict.clear_glue('EXEC_DEFAULT', True),
    "remove_glue": lambda obj: bpy.ops.depict.remove_glue('EXEC_DEFAULT', True, index=0),
    "erase_glue": lambda obj: bpy.ops.depict.glue_texture('EXEC_DEFAULT', True, erase=True, radius=0.05,
                                                          stroke=stroke(obj, [(-0.35, -0.2)])),
    "plastic": lambda obj: bpy.ops.depict.make_plastic('EXEC_DEFAULT', True),
    "place": lambda obj: bpy.ops.depict.place_texture('EXEC_DEFAULT', True, face=point_above(obj, -0.1, 0.0)[0],
                                                      face_2=point_above(obj, 0.2, 0.0)[0]),
    "transform": lambda obj: bpy.ops.depict.transform_texture('EXEC_DEFAULT', True, rotate=0.2),
    "radius": lambda obj: bpy.ops.depict.set_texture_radius('EXEC_DEFAULT', True, use_radius=True, unit='SCENE'),
    "blend": lambda obj: bpy.ops.depict.blend_texture(
        'EXEC_DEFAULT', True, stroke=stroke(obj, [(0.0, 0.0)]), radius=0.2, unit='SCENE', flow=0.6),
}


@pytest.mark.parametrize("case", sorted(UNDO_CASES))
def test_undo_restores_the_state_and_the_next_edit_starts_from_it(textured, case):
    with window_override():
        obj = textured
        name = obj.name
        _setup_for_undo(obj)
        bpy.ops.ed.undo_push(message="before")
        obj = bpy.data.objects[name]
        state, alpha, radius = layer_state(obj), _mask_alpha(obj), layer(obj).use_radius
        assert UNDO_CASES[case](obj) == {'FINISHED'}
        obj = bpy.data.objects[name]
        changed = layer_state(obj)
        assert (changed["token"] != state["token"] or layer(obj).use_radius != radius
                or np.any(_mask_alpha(obj) != alpha))
        bpy.ops.ed.undo()
        obj = bpy.data.objects[name]
        assert_same_state(state, layer_state(obj))
        assert layer(obj).use_radius == radius
        np.testing.assert_array_equal(_mask_alpha(obj), alpha)
        # The next edit works on the restored state (the cached session was stale).
        assert drag(obj, (0.3, -0.1), (0.32, -0.12)) == {'FINISHED'}
        obj = bpy.data.objects[name]
        assert len(layer(obj).pins) == len(state["pins"]) + 1
        for pin in layer(obj).pins:  # every pin, old and new, holds exactly
            np.testing.assert_allclose(uv_at(obj, layer(obj).uv_map, pin.face, tuple(pin["barycentric"])),
                                       tuple(pin["texture_point"]), atol=1e-6)
