"""Make One Surface refuses a blend radius or voxel size that is not a finite
length up to the drawing's width: one report, the scene as it was."""

import math

import bpy
import pytest

from test_bad_input_annotate import loaded, refused  # noqa: F401 (loaded is a fixture)


@pytest.mark.parametrize("field, label", [("blend_radius", "Blend Radius"), ("voxel_size", "Voxel Size")])
@pytest.mark.parametrize("value", [math.inf, 1e300, 1e12])
def test_make_surface_refuses_absurd_sizes(loaded, field, label, value):
    s = bpy.context.scene.depict_annotate
    before = (s.blend_radius, s.voxel_size)
    refused(lambda: bpy.ops.depict.make_surface(**{field: value}), label, "drawing's width")
    assert (s.blend_radius, s.voxel_size) == before and s.surface is None
