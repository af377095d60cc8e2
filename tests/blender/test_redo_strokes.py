# SPDX-License-Identifier: GPL-3.0-or-later
"""An Annotate tool edit ends as a registered operator (headless): a new primitive's stroke as Add
Generalized Cylinder / Add Ellipsoid (its fitted radius and tilt), a connection stroke as Add Connection
(its two primitives and sides), an over-sketch as Over-Sketch Spine (the cylinder, the snap distance) and
a handle drag as Drag Handle (the handle's value: a scale, a tilt at t). That operator is what F9 shows
and redoes, one Ctrl+Z undoes it, and an edit the core rejects schedules nothing. The GUI tests
test_workflow.py and test_annotate_spine.py press F9 after real strokes and drags, and undo each one."""

from pathlib import Path
from types import SimpleNamespace

import bpy
import numpy as np
import pytest

from test_menus import assert_redo_panel, last_operator
from test_registration import LayoutRecorder

DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"


@pytest.fixture(autouse=True)
def no_calls_waiting(addon):
    """Calls other tests handed over and never ran do not run here."""
    addon.utils.redo.pending.clear()


@pytest.fixture
def bear(addon):
    assert bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json")) == {'FINISHED'}
    return bpy.context.scene.depict_annotate


def tool_op(addon, **attributes):
    """Stands in for a running depict.annotate_stroke: its methods bound to a namespace with ``attributes``."""
    stroke = addon.annotate.tools.stroke.DEPICT_OT_annotate_stroke
    op = SimpleNamespace(_an=addon.native.load().annotate, _region=None, reports=[], symmetric=False, _hint="",
                         **attributes)
    op.report = lambda kind, message: op.reports.append(message)
    for name in ("_register", "_restore", "_drag_to", "_finish_drag", "_hand_over", "_oversketch", "_connect"):
        setattr(op, name, getattr(stroke, name).__get__(op))
    return op


class _Area:
    """The viewport of a headless drag: its header takes the hints."""

    def header_text_set(self, _text):
        pass

    def as_pointer(self):
        return 0


def viewport_context():
    return SimpleNamespace(scene=bpy.context.scene, window=None, area=_Area(), workspace=None)


def _stroke(addon, P, closed):
    op = tool_op(addon)
    return op._hand_over(bpy.context, np.asarray(P, dtype=np.float64), closed), op


def redo_panel(op, names):
    """What the redo panel (F9) of the registered operator ``op`` draws."""
    recorder = LayoutRecorder()
    draw = getattr(bpy.types, op.bl_idname).draw
    draw(SimpleNamespace(layout=recorder, **{name: getattr(op.properties, name) for name in names}), bpy.context)
    return recorder


def test_an_open_stroke_is_add_cylinder_with_its_fitted_radius(addon, bear):
    redo, api = addon.utils.redo, addon.annotate.api
    before = len(bear.primitives)
    P = np.column_stack([np.linspace(1.0, 1.3, 12), np.linspace(-0.9, -0.4, 12)])
    result, op = _stroke(addon, P, closed=False)
    assert result == {'CANCELLED'} and len(bear.primitives) == before, "the modal adds nothing itself"
    redo.run_pending()
    assert len(bear.primitives) == before + 1 and bear.primitives[-1].kind == 'CYLINDER'
    last = last_operator()
    assert_redo_panel(last, "depict.add_cylinder")
    radius = api.fitted_radius(addon.native.load().annotate, bpy.context.scene, P)
    assert last.properties.scale == pytest.approx(radius, rel=1e-6) and last.properties.units == 'WORLD'
    model = addon.annotate.model
    assert [h["scale"] for h in model.primitive_dict(bear.primitives[-1])["scale_handles"]] == \
        pytest.approx([radius, radius], rel=1e-6)
    # What F9 runs after undoing the stroke: the operator again from its properties, here with another scale.
    points = [{"name": "", "co": tuple(point.co)} for point in last.properties.points]
    args = dict(redo.arguments(last), points=points, scale=2.0 * radius)
    assert bpy.ops.depict.add_cylinder(**args) == {'FINISHED'}
    assert [h["scale"] for h in model.primitive_dict(bear.primitives[-1])["scale_handles"]] == \
        pytest.approx([2.0 * radius] * 2, rel=1e-6)
    assert model.primitive_dict(bear.primitives[-1])["spine"] == \
        model.primitive_dict(bear.primitives[-2])["spine"], "the same stroke, the same spine"


def test_a_closed_stroke_is_add_ellipsoid(addon, bear):
    before = len(bear.primitives)
    a = np.linspace(0.0, 2.0 * np.pi, 25)
    P = np.column_stack([1.2 + 0.3 * np.cos(a), -0.6 + 0.2 * np.sin(a)])
    assert _stroke(addon, P, closed=True)[0] == {'CANCELLED'}
    addon.utils.redo.run_pending()
    assert len(bear.primitives) == before + 1 and bear.primitives[-1].kind == 'ELLIPSOID'
    assert_redo_panel(last_operator(), "depict.add_ellipsoid")


def test_a_rejected_stroke_is_a_warning_and_schedules_nothing(addon, bear):
    redo = addon.utils.redo
    before = len(bear.primitives)
    result, op = _stroke(addon, [(0.5, 0.5), (0.5, 0.5), (0.5, 0.5)], closed=False)
    assert result == {'CANCELLED'} and op.reports and not redo.pending
    assert len(bear.primitives) == before


def test_a_connection_stroke_is_add_connection(addon):
    """Shift-click in the overlap of two ellipsoids: Add Connection between them, redone with the second
    primitive's back side, and one undo step."""
    api, redo = addon.annotate.api, addon.utils.redo
    for x in (300, 420):
        assert bpy.ops.depict.add_ellipsoid(units='PIXELS', center=(x, 300), major=100, minor=60) == {'FINISHED'}
    s = bpy.context.scene.depict_annotate
    ids = [p.id for p in s.primitives]
    bpy.ops.ed.undo_push(message="two ellipsoids")
    click = api.pixels_to_drawing(bpy.context.scene, [(360, 300)])
    op = tool_op(addon)
    assert op._connect(bpy.context, click) == {'CANCELLED'} and not s.annotations, "the modal adds nothing itself"
    redo.run_pending()
    assert len(s.annotations) == 1 and s.annotations[0].kind == 'CONNECTION'
    last = last_operator()
    assert_redo_panel(last, "depict.add_connection")
    assert sorted((last.properties.first, last.properties.second)) == sorted(ids)
    assert (last.properties.first_side, last.properties.second_side) == ('FRONT', 'FRONT')
    panel = redo_panel(last, ("first", "second", "first_side", "second_side", "curve", "units"))
    assert [name for kind, name in panel.log if kind == "prop"] == ["first", "first_side", "second", "second_side"]
    assert "1 point(s) about pixel (360, 300)" in panel.text()
    connection = api.annotation_dict(s.annotations[0])
    assert np.ravel(connection["curve"]) == pytest.approx(click.ravel())
    args = dict(redo.arguments(last), curve=api.points_arg(click), second_side='BACK')
    bpy.ops.ed.undo()
    assert len(bpy.context.scene.depict_annotate.annotations) == 0, "one Ctrl+Z undoes the connection"
    # F9: the operator again from its properties, here with the second primitive's back side.
    assert bpy.ops.depict.add_connection(**args) == {'FINISHED'}
    s = bpy.context.scene.depict_annotate
    assert len(s.annotations) == 1 and api.annotation_dict(s.annotations[0])["second_side"] == "back"


def test_a_refused_connection_stroke_is_a_warning_and_schedules_nothing(addon):
    api, redo = addon.annotate.api, addon.utils.redo
    for x in (300, 700):  # apart: their outlines do not overlap
        assert bpy.ops.depict.add_ellipsoid(units='PIXELS', center=(x, 300), major=100, minor=60) == {'FINISHED'}
    curve = api.pixels_to_drawing(bpy.context.scene, [(250, 300), (500, 300), (750, 300)])
    op = tool_op(addon)
    assert op._connect(bpy.context, curve) == {'CANCELLED'}
    assert op.reports and "never lies over both" in op.reports[-1] and not redo.pending


def test_an_oversketch_is_oversketch_spine(addon, bear):
    api, redo = addon.annotate.api, addon.utils.redo
    arm = next(api.primitive_dict(p) for p in bear.primitives if p.kind == 'CYLINDER')
    bpy.ops.ed.undo_push(message="the bear")
    spine = np.asarray(arm["spine"], dtype=np.float64)
    n = len(spine)
    a, b = spine[n // 4], spine[3 * n // 4]
    normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    bulge = np.array([a + (b - a) * k / 8 + normal * 0.25 * np.linalg.norm(b - a) * np.sin(np.pi * k / 8)
                      for k in range(9)])
    pixel = api.double(bear, "pixel_size")
    op = tool_op(addon, _scale=pixel)
    assert op._oversketch(bpy.context, bulge) == {'CANCELLED'} and not op.reports
    assert api.primitive_dict(api.find_primitive(bpy.context.scene, arm["id"])[1]) == arm, "nothing changed yet"
    redo.run_pending()
    sketched = api.primitive_dict(api.find_primitive(bpy.context.scene, arm["id"])[1])
    middle = np.asarray(sketched["spine"][n // 2])
    assert np.linalg.norm(middle - (a + b) / 2) > 0.15 * np.linalg.norm(b - a), "the spine follows the bulge"
    assert sketched["spine"][0] == arm["spine"][0] and len(sketched["spine"]) == n
    last = last_operator()
    assert_redo_panel(last, "depict.oversketch_spine")
    assert last.properties.primitive_id == arm["id"] and last.properties.snap == pytest.approx(10 * pixel)
    panel = redo_panel(last, ("primitive_id", "snap"))
    assert [name for kind, name in panel.log if kind == "prop"] == ["primitive_id", "snap"]
    assert f"{sketched['name']}: spine" in panel.text()
    args = dict(redo.arguments(last), points=api.points_arg(bulge))
    bpy.ops.ed.undo()
    assert api.primitive_dict(api.find_primitive(bpy.context.scene, arm["id"])[1]) == arm, "one Ctrl+Z undoes it"
    # F9 runs it again from its properties: the same spine.
    assert bpy.ops.depict.oversketch_spine(**args) == {'FINISHED'}
    assert api.primitive_dict(api.find_primitive(bpy.context.scene, arm["id"])[1])["spine"] == sketched["spine"]


def _drag(addon, scene, pid, kind, index, targets, side=0):
    """A headless drag of handle (kind, index) of primitive pid through targets, released at the last."""
    api = addon.annotate.api
    placed = next(p for p in api.placed_primitives(scene) if p["id"] == pid)
    op = tool_op(addon, _mode='DRAG', _moved=True, _start=placed, _handle=(kind, index, side, 0.0),
                 _offset=addon.annotate.model.placement(scene, pid), _last_error="", _last_drag=None)
    context = viewport_context()
    for xy in targets:
        op._drag_to(context, np.asarray(xy, dtype=np.float64))
    return op._finish_drag(context), op


def test_a_handle_drag_is_drag_handle_with_the_handles_value(addon, bear):
    """A tilt handle dragged along the spine: Drag Handle with the tilt it reached, which F9 sets to
    another angle; the live drag is undone by one Ctrl+Z."""
    api, handles, redo = addon.annotate.api, addon.annotate.handles, addon.utils.redo
    scene = bpy.context.scene
    arm = next(api.primitive_dict(p) for p in bear.primitives if p.kind == 'CYLINDER')
    bpy.ops.ed.undo_push(message="the bear")
    placed = next(p for p in api.placed_primitives(scene) if p["id"] == arm["id"])
    spine = np.asarray(placed["spine"], dtype=np.float64)
    tangent = (spine[1] - spine[0]) / np.linalg.norm(spine[1] - spine[0])
    radius = placed["scale_handles"][0]["scale"]
    targets = [spine[0] - tangent * k * 0.2 * radius for k in (1, 2, 3)]
    result, op = _drag(addon, scene, arm["id"], "TILT", 0, targets)
    assert result == {'CANCELLED'} and not op.reports
    assert api.primitive_dict(api.find_primitive(scene, arm["id"])[1]) == arm, "the data waits for the registered call"
    live = op._last_drag[1]["tilt_handles"][0]["angle"]
    assert live > 0.3
    redo.run_pending()
    dragged = api.primitive_dict(api.find_primitive(scene, arm["id"])[1])
    assert dragged["tilt_handles"][0]["angle"] == pytest.approx(live, rel=1e-6)  # its target, single precision
    last = last_operator()
    assert_redo_panel(last, "depict.drag_handle")
    assert last.properties.handle == 'TILT' and last.properties.angle == pytest.approx(live, rel=1e-6)
    panel = redo_panel(last, ("primitive_id", "handle", "index"))
    assert [name for kind, name in panel.log if kind == "prop"] == ["angle"]
    assert f"{arm['name']}: Tilt at t = 0.00" in panel.text()
    args = redo.arguments(last)
    bpy.ops.ed.undo()
    assert api.primitive_dict(api.find_primitive(bpy.context.scene, arm["id"])[1]) == arm, "one Ctrl+Z undoes it"
    # F9 with another angle: the drag again, then that tilt; the other handles keep theirs.
    assert bpy.ops.depict.drag_handle(**dict(args, angle=0.25)) == {'FINISHED'}
    again = api.primitive_dict(api.find_primitive(bpy.context.scene, arm["id"])[1])
    assert again["tilt_handles"][0]["angle"] == pytest.approx(0.25)
    assert again["tilt_handles"][1:] == arm["tilt_handles"][1:] and again["spine"] == arm["spine"]
    assert handles.handle_value(again, "TILT", 0) == pytest.approx(0.25)


def test_a_scale_drag_redone_with_another_scale(addon, bear):
    api, redo = addon.annotate.api, addon.utils.redo
    scene = bpy.context.scene
    arm = next(api.primitive_dict(p) for p in bear.primitives if p.kind == 'CYLINDER')
    placed = next(p for p in api.placed_primitives(scene) if p["id"] == arm["id"])
    handle = next(pos for kind, i, side, pos in addon.annotate.handles.positions(addon.native.load().annotate, placed)
                  if kind == "SCALE" and i == 0 and side == 1)
    centre = np.asarray(placed["spine"][0], dtype=np.float64)
    result, op = _drag(addon, scene, arm["id"], "SCALE", 0, [centre + (handle - centre) * 1.3], side=1)
    assert result == {'CANCELLED'} and not op.reports, op.reports
    redo.run_pending()
    last = last_operator()
    assert_redo_panel(last, "depict.drag_handle")
    scale = api.primitive_dict(api.find_primitive(scene, arm["id"])[1])["scale_handles"][0]["scale"]
    assert last.properties.value == pytest.approx(scale, rel=1e-6) and scale > arm["scale_handles"][0]["scale"]
    assert [name for kind, name in redo_panel(last, ("primitive_id", "handle", "index")).log
            if kind == "prop"] == ["value", "symmetric"]
    assert bpy.ops.depict.drag_handle(**dict(redo.arguments(last), value=2.0 * scale)) == {'FINISHED'}
    assert api.primitive_dict(api.find_primitive(scene, arm["id"])[1])["scale_handles"][0]["scale"] == \
        pytest.approx(2.0 * scale)


def test_a_click_on_a_handle_and_a_drag_that_never_built_schedule_nothing(addon, bear):
    api, redo = addon.annotate.api, addon.utils.redo
    scene = bpy.context.scene
    arm = next(api.primitive_dict(p) for p in bear.primitives if p.kind == 'CYLINDER')
    result, op = _drag(addon, scene, arm["id"], "TILT", 0, [])
    assert result == {'CANCELLED'} and not redo.pending and op.reports, "moved, but no shape built: said so"
    op._moved = False
    assert op._finish_drag(viewport_context()) == {'CANCELLED'} and not redo.pending and len(op.reports) == 1
