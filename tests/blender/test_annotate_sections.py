"""Cross-section keys (palette and drawn, §3.4.1), the positions of same-tilt / same-scale annotations
(§3.4.2), and the Annotate tool's ways to reach them: the operators the panel and the tool's context
menu call, the picking helper, the panel rows and the menu, and the overlay's one solve per primitive."""

import importlib
import math
from types import SimpleNamespace

import bpy
import numpy as np
import pytest

from test_annotate_data import schema_module, small_model, state
from test_annotate_model import annotate, line_stroke, mesh_arrays, model_module, part, points_arg, refs_arg, settings
from test_registration import LayoutRecorder, draw_panel


def cylinder(addon, a=(200, 500), b=(800, 500)):
    assert bpy.ops.depict.add_cylinder(points=points_arg(line_stroke(a, b))) == {'FINISHED'}
    return model_module(addon).primitive_dict(settings().primitives[-1])


def radii_at(addon, pid, ring):
    """Distances of one body ring's vertices from their centre (surface.h layout, 24 per ring)."""
    V, _ = mesh_arrays(addon, part(pid))
    R = V[ring * 24:(ring + 1) * 24]
    return np.linalg.norm(R - R.mean(axis=0), axis=1)


def star(n=40, lobes=3, depth=0.3):
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    r = 1.0 + depth * np.cos(lobes * a)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def test_palette_and_drawn_cross_section_keys(addon):
    d = cylinder(addon)
    pid, model = d["id"], model_module(addon)
    assert np.ptp(radii_at(addon, pid, 40)) < 1e-6  # circular
    ok = {'FINISHED'}
    assert bpy.ops.depict.edit_section_key(primitive_id=pid, action='ADD', t=0.9, shape='SQUARE') == ok
    drawn = 37.0 * star() + (5.0, -2.0)  # any units and offset: the core normalises it
    assert bpy.ops.depict.edit_section_key(primitive_id=pid, action='ADD', t=0.1, shape='DRAWN',
                                           points=points_arg(drawn)) == ok
    sections = model.primitive_dict(settings().primitives[-1])["sections"]
    assert [k["t"] for k in sections] == pytest.approx([0.1, 0.9])  # sorted by t
    assert sections[1] == {"t": pytest.approx(0.9), "shape": "square"}
    P = np.asarray(sections[0]["points"])
    assert np.linalg.norm(P, axis=1).max() == pytest.approx(1.0, abs=1e-9)  # normalised into the unit circle
    square = radii_at(addon, pid, 46)  # near t = 1: the square's corners and sides
    assert square.max() / square.min() == pytest.approx(math.sqrt(2.0), rel=0.05)
    lobed = radii_at(addon, pid, 2)  # near t = 0: the three lobes
    assert lobed.max() / lobed.min() > 1.5
    # A key at the same t replaces the old one.
    assert bpy.ops.depict.edit_section_key(primitive_id=pid, action='ADD', t=0.9, shape='TRIANGLE') == ok
    sections = model.primitive_dict(settings().primitives[-1])["sections"]
    assert [k.get("shape") for k in sections] == [None, "triangle"]
    assert settings().primitives[-1].section_shape == 'CUSTOM'
    # The keys survive the JSON round trip exactly.
    schema = schema_module(addon)
    text = schema.dumps(model.read(bpy.context.scene))
    assert schema.loads(text, annotate(addon))["primitives"][0]["sections"] == sections
    assert bpy.ops.depict.edit_section_key(primitive_id=pid, action='REMOVE', index=0) == ok
    assert [k["shape"] for k in model.primitive_dict(settings().primitives[-1])["sections"]] == ["triangle"]


def test_bad_cross_sections_change_nothing(addon):
    d = cylinder(addon)
    before = state(addon)
    bow_tie = np.array([(0, 0), (2, 1), (2, -1), (-2, 1), (-2, -1)], dtype=float) + (0.1, 0.3)
    with pytest.raises(RuntimeError, match="Cross-section"):  # not star-shaped about its centroid
        bpy.ops.depict.edit_section_key(primitive_id=d["id"], action='ADD', shape='DRAWN', points=points_arg(bow_tie))
    with pytest.raises(RuntimeError, match="Cross-section"):  # too few points
        bpy.ops.depict.edit_section_key(primitive_id=d["id"], action='ADD', shape='DRAWN',
                                        points=points_arg([(0, 0), (1, 0)]))
    with pytest.raises(RuntimeError, match="no cross-section key 0"):
        bpy.ops.depict.edit_section_key(primitive_id=d["id"], action='REMOVE', index=0)
    with pytest.raises(RuntimeError, match="No generalized cylinder with id 99"):
        bpy.ops.depict.edit_section_key(primitive_id=99, action='ADD', shape='SQUARE')
    assert state(addon) == before


def test_same_tilt_positions_are_edited(addon):
    ok = {'FINISHED'}
    a = cylinder(addon, (200, 300), (800, 300))
    b = cylinder(addon, (200, 700), (800, 700))
    model, an = model_module(addon), annotate(addon)
    # a is tilted in its middle only; same-tilt ties b's t = 0 to a's t = 0 first (both 0: b stays flat).
    index, item = model.find_primitive(bpy.context.scene, a["id"])
    model.set_primitive(item, dict(a, tilt_handles=[{"t": 0.0, "angle": 0.0}, {"t": 0.5, "angle": 0.6},
                                                    {"t": 1.0, "angle": 0.0}]))
    addon.annotate.api.rebuild(an, bpy.context.scene)
    alone, _ = mesh_arrays(addon, part(b["id"]))
    assert bpy.ops.depict.add_annotation(kind='SAME_TILT', refs=refs_arg([a["id"], b["id"]], [0.0, 0.0])) == ok
    flat, _ = mesh_arrays(addon, part(b["id"]))
    assert np.abs(flat - alone).max() < 1e-9
    assert bpy.ops.depict.edit_annotation_section(index=0, action='SET', position=0, t=0.5) == ok
    ann = model.annotation_dict(settings().annotations[0])
    assert [r["t"] for r in ann["sections"]] == pytest.approx([0.5, 0.0])
    lifted, _ = mesh_arrays(addon, part(b["id"]))
    assert np.abs(lifted - flat).max() > 0.01  # b's t = 0 now shares a's tilt at t = 0.5
    c = cylinder(addon, (200, 900), (800, 900))
    assert bpy.ops.depict.edit_annotation_section(index=0, action='ADD', primitive_id=c["id"], t=1.0) == ok
    assert [r["primitive"] for r in model.annotation_dict(settings().annotations[0])["sections"]] == \
        [a["id"], b["id"], c["id"]]
    assert bpy.ops.depict.edit_annotation_section(index=0, action='REMOVE', position=2) == ok
    before = state(addon)
    with pytest.raises(RuntimeError, match="at least two positions"):
        bpy.ops.depict.edit_annotation_section(index=0, action='REMOVE', position=0)
    with pytest.raises(RuntimeError, match="no position 5"):
        bpy.ops.depict.edit_annotation_section(index=0, action='SET', position=5, t=0.2)
    with pytest.raises(RuntimeError, match="No primitive with id 42"):
        bpy.ops.depict.edit_annotation_section(index=0, action='ADD', primitive_id=42)
    assert state(addon) == before


def test_section_edits_undo(addon):
    d = cylinder(addon)
    bpy.ops.ed.undo_push(message="cylinder")
    assert bpy.ops.depict.edit_section_key(primitive_id=d["id"], action='ADD', t=0.5, shape='HALF_DISK') \
        == {'FINISHED'}
    bpy.ops.ed.undo_push(message="key")
    assert model_module(addon).primitive_dict(settings().primitives[-1])["sections"] != []
    bpy.ops.ed.undo()
    assert model_module(addon).primitive_dict(settings().primitives[-1])["sections"] == []


def test_section_at_picks_handles_spines_and_ellipsoids(addon):
    small_model()  # body ellipsoid 1, arms 2 and 3
    handles = importlib.import_module(addon.__name__ + ".annotate.handles")
    model, an = model_module(addon), annotate(addon)
    primitives = [model.primitive_dict(p) for p in settings().primitives]
    arm = primitives[1]
    tilt = next(pos for kind, i, _s, pos in handles.positions(an, arm) if kind == "TILT" and i == 1)
    assert handles.section_at(an, primitives, tilt, 0.01) == (1, arm["tilt_handles"][1]["t"], ("TILT", 1))
    spine = np.asarray(arm["spine"])
    middle = spine[len(spine) // 2]
    pi, t, handle = handles.section_at(an, primitives, middle + 1e-3, 0.01)
    assert (pi, handle) == (1, None) and t == pytest.approx(0.5, abs=0.03)
    body = np.asarray(primitives[0]["center"]) + (0.05, 0.05)
    assert handles.section_at(an, primitives, body, 0.01) == (0, 0.0, None)
    assert handles.section_at(an, primitives, (50.0, 50.0), 0.01) is None


def test_overlay_solves_each_primitive_once(addon):
    small_model()
    overlay = importlib.import_module(addon.__name__ + ".annotate.tools.overlay")
    model, an = model_module(addon), annotate(addon)
    calls = []

    class Counting:
        def __getattr__(self, name):
            value = getattr(an, name)
            if name.startswith("solve_"):
                return lambda *args: calls.append(name) or value(*args)
            return value

    primitives = [model.primitive_dict(p) for p in settings().primitives]
    geometry = overlay.overlay_geometry(Counting(), primitives, 0.01)
    assert sorted(calls) == ["solve_cylinder", "solve_cylinder", "solve_ellipsoid"]
    # two cylinders' 9 handles, the ellipsoid's centre, tilt and two axes
    assert sum(len(tris) for key, (_l, tris) in geometry.items() if key.isupper()) // 6 == 2 * 9 + 4


def test_panel_and_context_menu_reach_every_section_edit(addon):
    small_model()
    ok = {'FINISHED'}
    assert bpy.ops.depict.edit_section_key(primitive_id=2, action='ADD', t=0.25, shape='ELLIPSE') == ok
    assert bpy.ops.depict.add_annotation(kind='SAME_SCALE', refs=refs_arg([2, 3], [0.0, 1.0])) == ok
    s = settings()
    s.active_primitive = 1  # the arm
    recorder = draw_panel("DEPICT_PT_annotate")
    ops = [name for kind, name in recorder.log if kind == "operator"]
    props = [name for kind, name in recorder.log if kind == "prop"]
    assert "edit_t" in props and "section_shape" in props
    assert ops.count("depict.edit_handles") == 3 + 5  # add three types; remove each of 2 + 2 + 1 handles
    assert ops.count("depict.edit_section_key") == 1  # remove the one key
    assert "depict.draw_cross_section" in ops
    assert ops.count("depict.edit_annotation_section") == 2 * 2  # t and remove for both positions
    assert "t = 0.25: ellipse" in recorder.text()
    menu = LayoutRecorder()
    bpy.types.DEPICT_MT_annotate_context.draw(SimpleNamespace(layout=menu), bpy.context)
    items = [name for kind, name in menu.log if kind == "operator"]
    assert items.count("depict.edit_handles") == 3 and items.count("depict.pick_sections") == 2
    assert "depict.draw_cross_section" in items
    s.active_primitive = 0  # the body ellipsoid: its fitted ellipse is editable
    recorder = draw_panel("DEPICT_PT_annotate")
    props = [name for kind, name in recorder.log if kind == "prop"]
    assert {"major", "minor", "angle", "tilt", "depth"} <= set(props)
    V0, _ = mesh_arrays(addon, part(1))
    s.primitives[0].minor *= 0.8  # the panel's path: the property update rebuilds
    V1, _ = mesh_arrays(addon, part(1))
    assert np.abs(V1 - V0).max() > 0.01
    s.active_primitive = 1
    palette = LayoutRecorder()
    bpy.types.DEPICT_MT_section_palette.draw(SimpleNamespace(layout=palette), bpy.context)
    assert [name for kind, name in palette.log if kind == "operator"] == ["depict.edit_section_key"] * 5


def test_tool_keymap_offers_the_section_interactions(addon):
    workspace = importlib.import_module(addon.__name__ + ".annotate.tools.workspace")
    items = {(idname, event["type"], event.get("alt", False)) for idname, event, _props in
             workspace.DEPICT_WT_annotate.bl_keymap}
    assert ("depict.annotate_context_menu", 'RIGHTMOUSE', False) in items
    assert ("depict.draw_cross_section", 'C', True) in items
    assert ("depict.pick_sections", 'T', True) in items and ("depict.pick_sections", 'S', True) in items
