# SPDX-License-Identifier: GPL-3.0-or-later
"""Views that frame the work (headless): what Annotate Drawing hides, where a perspective view is
pointed, and when the Annotate tool refuses to draw. The GUI tests (test_workflow.py,
test_shading_stroke.py, test_menus.py) check the same in a window."""

import math
from pathlib import Path
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
from mathutils import Euler

DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"


@pytest.fixture
def drawn(addon):
    """The startup scene (cube, light, camera) after Annotate Drawing of the teddy bear with its model."""
    assert bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json"),
                                           setup_drawing=False) == {'FINISHED'}
    cube = bpy.data.objects["Cube"]
    aside = cube.copy()
    aside.data = cube.data
    aside.name = "Aside"
    aside.location = (10.0, 0.0, 1.0)  # beside the drawing: it covers nothing
    bpy.context.scene.collection.objects.link(aside)
    assert bpy.ops.depict.annotate_drawing(filepath=str(DRAWINGS / "teddy_bear.png")) == {'FINISHED'}
    return bpy.context.scene


def test_annotate_drawing_hides_what_covers_the_drawing(addon, drawn):
    cube = bpy.data.objects.get("Cube")
    assert cube is not None and cube.hide_get() and not cube.visible_get(), "hidden, not deleted"
    assert not bpy.data.objects["Aside"].hide_get(), "an object beside the drawing stays"
    assert not bpy.data.objects["Light"].hide_get() and not bpy.data.objects["Camera"].hide_get()
    parts = addon.annotate.model.part_objects(drawn).values()
    assert parts and all(obj.visible_get() for obj in parts), "the model's parts stay"
    assert addon.annotate.drawing.hide_covering(drawn) == [], "nothing else covers it"


def test_load_annotations_hides_what_covers_its_drawing(addon):
    assert bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json")) == {'FINISHED'}
    assert bpy.data.objects["Cube"].hide_get() and not bpy.data.objects["Light"].hide_get()


def test_frame_points_a_view_at_the_box(addon):
    """The box's bounding sphere at FILL of the smaller side, through Blender's viewport lens."""
    framing = addon.utils.framing
    rotation = Euler((0.0, 0.0, math.pi / 2)).to_quaternion()  # the view's right is world +y
    rv3d = SimpleNamespace(view_perspective='ORTHO', view_location=None, view_distance=None,
                           view_rotation=rotation)
    space = SimpleNamespace(lens=50.0, region_3d=rv3d)
    corners = np.array([[0.0, 0.0, 0.0], [2.0, 2.0, 1.0]])
    framing.frame(space, corners, (600, 800))
    assert rv3d.view_perspective == 'PERSP' and rv3d.view_location == pytest.approx((1.0, 1.0, 0.5))
    tan_half = 0.5 * 36.0 / 50.0 * 2.0
    tan_small = tan_half * 600 / 800
    assert rv3d.view_distance == pytest.approx(1.5 / (framing.FILL * tan_small))
    framing.frame(space, corners, (800, 600))  # the same fit with the sides swapped
    assert rv3d.view_distance == pytest.approx(1.5 / (framing.FILL * tan_small))
    # A sidebar over the right 300 pixels: the box fits the 500 left of it, its centre there.
    framing.frame(space, corners, (800, 600), covered=300)
    distance = 1.5 / (framing.FILL * tan_half * 500 / 800)
    assert rv3d.view_distance == pytest.approx(distance)
    shift = 0.5 * 300 * (2.0 * distance * tan_half / 800)  # world units along the view's right
    assert rv3d.view_location == pytest.approx((1.0, 1.0 + shift, 0.5))


def test_annotate_tool_refuses_without_a_drawing(addon):
    viewport = addon.annotate.tools.viewport
    assert viewport.drawing_problem(bpy.context) == viewport.NO_DRAWING
    assert bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json"),
                                           setup_drawing=False) == {'FINISHED'}
    assert viewport.drawing_problem(bpy.context) is None, "a model's frame is enough to draw in"


def _view(rotation):
    """A stand-in region and RegionView3D for view3d_utils: an orthographic view with this rotation
    (it looks along the rotated -z, as the centre of a perspective view does)."""
    rv3d = SimpleNamespace(view_matrix=rotation.to_matrix().to_4x4().inverted(), is_perspective=False)
    return SimpleNamespace(width=400, height=300), rv3d


@pytest.mark.parametrize("rotation, facing", [
    (Euler((np.pi / 2, 0.0, 0.0)), True),           # Front: along +y onto the drawing
    (Euler((np.pi / 2 + 0.1, 0.0, 0.1)), True),     # within about 11 degrees
    (Euler((1.25, 0.0, -0.6)), False),              # the checking view's three-quarter view
    (Euler((0.0, 0.0, 0.0)), False),                # Top: along the drawing's plane
])
def test_strokes_need_a_view_that_faces_the_drawing(addon, rotation, facing):
    region, rv3d = _view(rotation)
    assert addon.annotate.tools.viewport.facing_drawing(region, rv3d) == facing
