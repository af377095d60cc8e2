"""The annotated drawing as data: JSON load/save, save+reopen, undo, Annotate Drawing, and bad input
that ends with a clear message and the model unchanged."""

import importlib
import json
from pathlib import Path

import bpy
import numpy as np
import pytest

from test_annotate_model import (ellipse_stroke, line_stroke, mesh_arrays, model_module, part, points_arg,
                                 refs_arg, settings)

SAMPLE = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings" / "teddy_bear.json"


def schema_module(addon):
    return importlib.import_module(addon.__name__ + ".annotate.schema")


def state(addon):
    """Everything a failed operation must leave as it was: the model dict and the part meshes."""
    model = model_module(addon)
    meshes = {}
    coll = settings().collection
    for obj in (coll.objects if coll else ()):
        V, F = mesh_arrays(addon, obj)
        meshes[obj.name] = (V.tobytes(), F.tobytes())
    return model.read(bpy.context.scene), meshes


def small_model():
    """A body, an arm connected to it, a second arm; returns nothing (uses the operators)."""
    ok = {'FINISHED'}
    assert bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((500, 500), 200, 120)), name="body") == ok
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((380, 520), (150, 720))), name="arm") == ok
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke((620, 520), (850, 700))), name="arm2") == ok
    assert bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg([1, 2]),
                                         curve=points_arg([(360, 540)])) == {'FINISHED'}
    assert bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg([1, 3]),
                                         curve=points_arg([(640, 540)])) == {'FINISHED'}


# ---- JSON -----------------------------------------------------------------------------------


def test_json_round_trip_is_exact(addon, tmp_path):
    small_model()
    assert bpy.ops.depict.add_annotation(kind='SAME_SCALE', refs=refs_arg([2, 3], [0.0, 1.0])) == {'FINISHED'}
    assert bpy.ops.depict.add_annotation(kind='SAME_TILT', refs=refs_arg([2, 3], [1.0, 0.5])) == {'FINISHED'}
    assert bpy.ops.depict.add_annotation(kind='ALIGNMENT', refs=refs_arg([2]), sheet_owner=1) == {'FINISHED'}
    first = tmp_path / "first.json"
    assert bpy.ops.depict.save_annotations(filepath=str(first)) == {'FINISHED'}
    written = json.loads(first.read_text())
    assert written["format"] == "depict-annotations" and written["version"] == 1
    assert [a["type"] for a in written["annotations"]] == [
        "connection", "connection", "same_scale", "same_tilt", "alignment"]
    before = model_module(addon).read(bpy.context.scene)
    assert written == before  # what is saved is exactly what is stored
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    assert bpy.ops.depict.load_annotations(filepath=str(first)) == {'FINISHED'}
    assert model_module(addon).read(bpy.context.scene) == before  # doubles survive bit for bit
    second = tmp_path / "second.json"
    assert bpy.ops.depict.save_annotations(filepath=str(second)) == {'FINISHED'}
    assert second.read_text() == first.read_text()
    assert len(settings().collection.objects) == 3


def test_sample_drawing_loads_and_builds(addon):
    assert bpy.ops.depict.load_annotations(filepath=str(SAMPLE)) == {'FINISHED'}
    s = settings()
    assert [p.name for p in s.primitives] == ["body", "head", "ear", "arm", "foot", "muzzle", "nose", "eye",
                                              "paw pad", "toe pad", "toe pad", "toe pad"]
    assert all(a.status == "" for a in s.annotations)
    # 12 primitives + 8 mirrored copies (eye, ear, arm; the foot with its pad and toes)
    assert len([o for o in s.collection.objects if o.type == 'MESH']) == 20
    assert s.image is not None and tuple(s.image.size) == (377, 432)
    underlay = s.underlay
    assert underlay.type == 'EMPTY' and underlay.empty_display_type == 'IMAGE' and underlay.data == s.image
    # The JSON is in pixels; stored in world units (pixel_size 0.01, image centred on the origin).
    body = model_module(addon).primitive_dict(s.primitives[0])
    assert body["center"] == pytest.approx([(188 - 377 / 2) * 0.01, (432 / 2 - 282) * 0.01])
    assert body["major"] == pytest.approx(1.10)


def test_bad_json_leaves_the_scene_unchanged(addon, tmp_path):
    small_model()
    before = state(addon)
    cyclic = model_module(addon).read(bpy.context.scene)
    cyclic["annotations"].append({"type": "connection", "first": 2, "second": 3, "curve": [[0.0, 0.0]],
                                  "first_side": "front", "second_side": "front"})
    cyclic["annotations"].append({"type": "connection", "first": 3, "second": 1, "curve": [[0.0, 0.0]],
                                  "first_side": "front", "second_side": "front"})
    path = tmp_path / "cyclic.json"
    path.write_text(json.dumps(cyclic))
    with pytest.raises(RuntimeError, match="cycle"):
        bpy.ops.depict.load_annotations(filepath=str(path))
    broken = tmp_path / "broken.json"
    broken.write_text('{"drawing": {"width": 10, "height": 10, "pixel_size": 0.1}, "primitives": [{"id": 1}]}')
    with pytest.raises(RuntimeError, match=r"primitives\[0\]\.type"):
        bpy.ops.depict.load_annotations(filepath=str(broken))
    assert state(addon) == before


# ---- persistence (undo: tests/gui/test_annotate_spine.py, Ctrl+Z in a window) -------------------


def test_save_and_reopen_keeps_the_model_editable(addon, tmp_path):
    small_model()
    model = model_module(addon)
    before = model.read(bpy.context.scene)
    path = tmp_path / "model.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    assert len(settings().primitives) == 0
    bpy.ops.wm.open_mainfile(filepath=str(path))
    assert model.read(bpy.context.scene) == before
    arm_before, _ = mesh_arrays(addon, part(2))
    objects_before = sorted(o.name for o in bpy.data.objects)
    # Edit after reopening: peel the arm's spine; the same part object is regenerated.
    spine = np.array(before["primitives"][1]["spine"])
    assert bpy.ops.depict.drag_handle(primitive_id=2, handle='SPINE', grab_t=0.8,
                                      target=tuple(spine[38] + (0.0, -0.1))) == {'FINISHED'}
    arm_after, _ = mesh_arrays(addon, part(2))
    assert np.abs(arm_after - arm_before).max() > 0.05
    assert sorted(o.name for o in bpy.data.objects) == objects_before


# ---- bad input ----------------------------------------------------------------------------------


def test_stroke_too_short(addon):
    small_model()
    before = state(addon)
    with pytest.raises(RuntimeError, match="Stroke too short"):
        bpy.ops.depict.add_cylinder(points=points_arg([(100, 100), (104, 101)]))
    with pytest.raises(RuntimeError, match="Stroke too short"):
        bpy.ops.depict.add_ellipsoid(points=points_arg(ellipse_stroke((100, 100), 2, 1, n=12)))
    assert state(addon) == before


def test_self_intersecting_spine(addon):
    small_model()
    before = state(addon)
    corners = np.array([(100, 100), (300, 100), (300, 300), (200, 300), (200, 50)], dtype=float)
    loop = np.vstack([line_stroke(a, b, 20)[:-1] for a, b in zip(corners[:-1], corners[1:])] + [corners[-1:]])
    with pytest.raises(RuntimeError, match="crosses itself"):
        bpy.ops.depict.add_cylinder(points=points_arg(loop))
    with pytest.raises(RuntimeError, match="crosses itself"):
        bpy.ops.depict.add_cylinder(points=points_arg(loop), exact_spine=True)
    assert state(addon) == before


def test_degenerate_ellipse_stroke(addon):
    small_model()
    before = state(addon)
    with pytest.raises(RuntimeError, match="No ellipse fits"):
        bpy.ops.depict.add_ellipsoid(points=points_arg(line_stroke((100, 100), (600, 400))))
    assert state(addon) == before


def test_cyclic_connection_graph(addon):
    small_model()
    before = state(addon)
    with pytest.raises(RuntimeError, match="cycle"):
        bpy.ops.depict.add_annotation(kind='CONNECTION', refs=refs_arg([2, 3]), curve=points_arg([(500, 500)]))
    assert state(addon) == before


def test_annotation_on_a_deleted_primitive_is_flagged_and_kept(addon, tmp_path):
    small_model()
    assert bpy.ops.depict.add_annotation(kind='SAME_LENGTH', refs=refs_arg([2, 3])) == {'FINISHED'}
    assert bpy.ops.depict.remove_primitive(primitive_id=3) == {'FINISHED'}
    s = settings()
    assert [p.id for p in s.primitives] == [1, 2]
    assert len(s.annotations) == 3  # nothing lost
    assert s.annotations[0].status == ""
    assert s.annotations[1].status == "connection annotation refers to deleted primitive 3"
    assert s.annotations[2].status == "same-length annotation refers to deleted primitive 3"
    assert not [o for o in s.collection.objects if o.get("depict_primitive") == 3]
    path = tmp_path / "kept.json"
    bpy.ops.depict.save_annotations(filepath=str(path))
    assert len(json.loads(path.read_text())["annotations"]) == 3
    with pytest.raises(RuntimeError, match="No primitive with id 7"):
        bpy.ops.depict.add_annotation(kind='SAME_LENGTH', refs=refs_arg([2, 7]))


def test_image_that_fails_to_load(addon, tmp_path):
    small_model()
    before = state(addon)
    bad = tmp_path / "drawing.png"
    bad.write_text("not a PNG")
    with pytest.raises(RuntimeError, match="failed to load"):
        bpy.ops.depict.annotate_drawing(filepath=str(bad))
    with pytest.raises(RuntimeError, match="not found"):
        bpy.ops.depict.annotate_drawing(filepath=str(tmp_path / "missing.png"))
    assert state(addon) == before
    assert settings().underlay is None and settings().image is None
    assert "Depict Drawing" not in bpy.data.objects


# ---- Annotate Drawing ---------------------------------------------------------------------------


def test_annotate_drawing_sets_up_underlay_and_camera(addon, tmp_path):
    image = bpy.data.images.new("drawing", 200, 100)
    path = tmp_path / "drawing.png"
    image.filepath_raw = str(path)
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    assert bpy.ops.depict.annotate_drawing(filepath=str(path), size=4.0) == {'FINISHED'}
    s, scene = settings(), bpy.context.scene
    assert (s.width, s.height) == (200, 100) and s.get("_pixel_size") == 4.0 / 200
    underlay = s.underlay
    assert underlay.empty_display_type == 'IMAGE' and underlay.data == s.image
    assert underlay.empty_display_size == pytest.approx(4.0) and tuple(underlay.empty_image_offset) == (-0.5, -0.5)
    assert underlay.show_empty_image_only_axis_aligned and underlay.empty_image_depth == 'BACK'
    cam = scene.camera
    assert cam.data.type == 'ORTHO' and cam.data.ortho_scale == pytest.approx(4.0)
    assert (scene.render.resolution_x, scene.render.resolution_y) == (200, 100)
    # The camera image is the drawing: a world point lands on the pixel the model's view says.
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector
    model = model_module(addon)
    for px in ([0.0, 0.0], [200.0, 100.0], [37.0, 81.0]):
        point = model.pixels_to_world(scene, np.array(px))[0]
        assert point[1] == 0.0  # on the drawing plane
        u, v, _ = world_to_camera_view(scene, cam, Vector(point) + Vector((0.0, -0.3, 0.0)))
        assert (u * 200, (1 - v) * 100) == pytest.approx(tuple(px), abs=1e-4)


# ---- the panel's paths ----------------------------------------------------------------------------


def test_annotate_selected_parts(addon):
    small_model()
    objs = {o["depict_primitive"]: o for o in settings().collection.objects}
    for o in bpy.data.objects:
        o.select_set(False)
    objs[2].select_set(True)
    objs[1].select_set(True)
    bpy.context.view_layer.objects.active = objs[1]
    assert bpy.ops.depict.annotate_selected(kind='MIRROR') == {'FINISHED'}
    a = model_module(addon).annotation_dict(settings().annotations[-1])
    assert a == {"type": "mirror", "sheet_owner": 1, "primitive": 2, "with_attached": True}
    assert len([o for o in settings().collection.objects if o["depict_mirror"] == 0]) == 1
    objs[3].select_set(True)
    assert bpy.ops.depict.annotate_selected(kind='SAME_TILT', t=1.0) == {'FINISHED'}
    a = model_module(addon).annotation_dict(settings().annotations[-1])
    assert a["type"] == "same_tilt" and sorted(s["primitive"] for s in a["sections"]) == [1, 2, 3]
    for o in bpy.data.objects:
        o.select_set(False)
    objs[2].select_set(True)
    before = state(addon)
    with pytest.raises(RuntimeError, match="at least two parts"):
        bpy.ops.depict.annotate_selected(kind='SAME_LENGTH')
    assert state(addon) == before


def test_panel_edit_rebuilds_and_panel_draws(addon):
    small_model()
    V0, _ = mesh_arrays(addon, part(2))
    settings().primitives[1].cap_end = 0.0  # the UI's path: the property update rebuilds
    assert model_module(addon).double(settings().primitives[1], "cap_end") == 0.0
    V1, _ = mesh_arrays(addon, part(2))
    assert np.abs(V1 - V0).max() > 0.01  # the flat cap moved the end-cap vertices
    from test_registration import draw_panel
    recorder = draw_panel("DEPICT_PT_annotate")
    assert recorder.log.count(("operator", "depict.remove_annotation")) == 2
    assert "connection 1-2" in recorder.text()


def test_overlay_draws_handles_and_textbook_marks(addon):
    small_model()
    tool_overlay = importlib.import_module(addon.__name__ + ".annotate.tools.overlay")
    model = model_module(addon)
    an = addon.native.load().annotate

    def overlay():
        s = settings()
        return tool_overlay.overlay_geometry(an, [model.primitive_dict(p) for p in s.primitives], 0.01,
                                             [model.annotation_dict(a) for a in s.annotations])

    g = overlay()
    # 2 cylinders x (2 scale sides x 2 + 2 tilt + 1 director + 2 caps) + the ellipsoid's 4 (centre, tilt,
    # two axes), 6 vertices a square
    handle_squares = sum(len(tris) for key, (_lines, tris) in g.items() if key.isupper()) // 6
    assert handle_squares == 2 * 9 + 4
    connection_markers = len(g["annotation"][1]) // 6
    assert connection_markers == 2 and len(g["annotation"][0]) == 0
    assert bpy.ops.depict.add_annotation(kind='SAME_LENGTH', refs=refs_arg([2, 3])) == {'FINISHED'}
    assert len(overlay()["annotation"][0]) == 2 * 2  # one tick (2 vertices) on each of the two arms
    assert bpy.ops.depict.add_annotation(kind='SAME_SCALE', refs=refs_arg([2, 3], [0.0, 0.0])) == {'FINISHED'}
    assert len(overlay()["annotation"][0]) == 2 * 2 + 2 * 3 * 2  # a bar with two end caps on each
