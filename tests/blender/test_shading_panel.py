"""The Shading panel's sub-panels and the stroke list draw with and without strokes, and name the
properties they show; loose vertices survive a refined stroke."""

from types import SimpleNamespace

import bpy
import numpy as np

from mesh_state import positions
from test_registration import LayoutRecorder
from test_shading_stroke import flat_patch, vertical_stroke

SUB_PANELS = ("DEPICT_PT_shading_brush", "DEPICT_PT_shading_region", "DEPICT_PT_shading_widget",
              "DEPICT_PT_shading_marks", "DEPICT_PT_shading_strokes")


def drawn(panel):
    recorder = LayoutRecorder()
    getattr(bpy.types, panel).draw(SimpleNamespace(layout=recorder), bpy.context)
    return recorder.log


def test_sub_panels_draw(addon):
    for name in SUB_PANELS:
        panel = getattr(bpy.types, name)
        assert panel.bl_parent_id == "DEPICT_PT_shading" and panel.bl_category == "Depict"
    obj = flat_patch()
    brush = drawn("DEPICT_PT_shading_brush")
    for prop in ("kind", "width", "softness", "mode", "value", "opacity", "pressure_width", "live_preview"):
        assert ("prop", prop) in brush, prop
    region = drawn("DEPICT_PT_shading_region")
    for prop in ("roi_radius", "refine", "refine_pixels", "frozen"):
        assert ("prop", prop) in region, prop
    # The advanced parts start folded.
    for name in ("DEPICT_PT_shading_region", "DEPICT_PT_shading_marks"):
        assert 'DEFAULT_CLOSED' in getattr(bpy.types, name).bl_options, name
    widget = drawn("DEPICT_PT_shading_widget")
    assert ("prop", "glossiness") in widget and ("prop", "exponent") in widget and ("prop", "ambient") in widget
    empty = drawn("DEPICT_PT_shading_strokes")
    assert ("call", "template_list") in empty and ("prop", "value") not in empty
    assert vertical_stroke() == {'FINISHED'}
    listed = drawn("DEPICT_PT_shading_strokes")
    assert ("prop", "value") in listed and ("prop", "flip_slope") in listed
    assert ("operator", "depict.shading_stroke_delete") in listed
    # The list row of a stroke.
    recorder = LayoutRecorder()
    item = obj.depict_shading.strokes[0]
    bpy.types.DEPICT_UL_shading_strokes.draw_item(None, bpy.context, recorder, obj.depict_shading, item, 0,
                                                   obj.depict_shading, "active_stroke", 0)
    assert any(kind == "label" and text.startswith("1. Shading multiply 0.70") for kind, text in recorder.log)
    main = LayoutRecorder()
    bpy.types.DEPICT_PT_shading.draw(SimpleNamespace(layout=main), bpy.context)
    for op in ("depict.shading_draw", "depict.shading_second_view", "depict.analyze_mesh"):
        assert ("operator", op) in main.log


def test_loose_vertex_survives_refinement(addon):
    obj = flat_patch()
    mesh = obj.data
    mesh.vertices.add(1)
    mesh.vertices[-1].co = (3.0, 2.0, 1.0)
    mesh.update()
    n = len(mesh.vertices)
    assert vertical_stroke(width=12.0) == {'FINISHED'}
    assert len(mesh.vertices) > n
    np.testing.assert_array_equal(positions(mesh)[n - 1], [3.0, 2.0, 1.0])
