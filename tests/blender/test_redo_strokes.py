# SPDX-License-Identifier: GPL-3.0-or-later
"""An Annotate tool stroke ends as a registered operator (headless): its fitted radius and tilt are
what F9 shows and redoes, and a stroke the core rejects schedules nothing. The GUI test
test_workflow.py presses F9 after a real stroke; test_annotate_spine.py undoes each one."""

from pathlib import Path
from types import SimpleNamespace

import bpy
import numpy as np
import pytest

from test_menus import assert_redo_panel, last_operator

DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"


@pytest.fixture
def bear(addon):
    assert bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json")) == {'FINISHED'}
    return bpy.context.scene.depict_annotate


def _stroke(addon, P, closed):
    tool = addon.annotate.tools.stroke
    op = SimpleNamespace(_an=addon.native.load().annotate, _region=None, reports=[])
    op.report = lambda kind, message: op.reports.append(message)
    return tool.DEPICT_OT_annotate_stroke._hand_over(op, bpy.context, np.asarray(P, dtype=np.float64), closed), op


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
