"""Depict speaks Blender: every user-facing operator is in a menu (so F3 finds it), with a one-sentence
tooltip; the menus go with the add-on; each panel button's operator ends as the last operator of the
redo stack with its own properties (F9, Adjust Last Operation); a click that selects is no undo step."""

import importlib
import re
from pathlib import Path
from types import SimpleNamespace

import addon_utils
import bpy
import numpy as np
import pytest

from test_texture_support import point_above, textured_grid, write_image

DRAWINGS = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings"


class MenuRecorder:
    """Stands in for UILayout in Menu.draw(): records operator entries and submenus."""

    def __init__(self, log):
        self.log = log

    def operator(self, idname, **_kwargs):
        self.log["operators"].append(idname)
        return SimpleNamespace()

    def operator_menu_enum(self, idname, _prop, **_kwargs):
        self.log["operators"].append(idname)

    def menu(self, name, **_kwargs):
        self.log["menus"].append(name)

    def __getattr__(self, _name):
        return lambda *_args, **_kwargs: MenuRecorder(self.log)


def _tool_menus(addon):
    """The menus the Depict tools open on a right click (from their keymaps)."""
    tools = [addon.annotate.tools.workspace.DEPICT_WT_annotate, addon.shading.tools.workspace.DepictShadingStrokeTool]
    workspace = addon.texture.tools.workspace
    tools += [getattr(workspace, name) for name in dir(workspace) if name.startswith("DepictTexture")
              and name.endswith("Tool")]
    names = []
    for tool in tools:
        for idname, event, data in tool.bl_keymap:
            if idname == "wm.call_menu" and event["type"] == 'RIGHTMOUSE':
                names.append(dict(data["properties"])["name"])
            if idname == "depict.annotate_context_menu":
                names.append("DEPICT_MT_annotate_context")
    return tools, names


def reachable_operators(addon):
    """Operator idnames in the Depict entries of Blender's menus and in the tools' right-click menus,
    following submenus."""
    log = {"operators": [], "menus": []}
    for _menu, draw in addon.menus.APPENDED:
        draw(SimpleNamespace(layout=MenuRecorder(log)), bpy.context)
    _tools, names = _tool_menus(addon)
    log["menus"] += names
    seen = set()
    while log["menus"]:
        name = log["menus"].pop()
        if name in seen:
            continue
        seen.add(name)
        menu = getattr(bpy.types, name, None)
        assert menu is not None, f"menu {name} is not registered"
        menu.draw(SimpleNamespace(layout=MenuRecorder(log)), bpy.context)
    return set(log["operators"]), seen


def depict_operators():
    """{name: operator class} of every registered depict.* operator."""
    return {name: getattr(bpy.types, "DEPICT_OT_" + name) for name in dir(bpy.ops.depict) if not name.startswith("_")}


def user_facing():
    return {name: cls for name, cls in depict_operators().items() if 'INTERNAL' not in cls.bl_options}


@pytest.fixture
def annotated(addon):
    """The teddy bear's model, its cylinder (the arm) active, and a same-tilt annotation on the arm."""
    assert bpy.ops.depict.load_annotations(filepath=str(DRAWINGS / "teddy_bear.json"),
                                           setup_drawing=False) == {'FINISHED'}
    s = bpy.context.scene.depict_annotate
    arm = next(i for i, p in enumerate(s.primitives) if p.kind == 'CYLINDER')
    s.active_primitive = arm
    refs = addon.annotate.api.refs_arg([s.primitives[arm].id] * 2, [0.2, 0.8])
    assert bpy.ops.depict.add_annotation(kind='SAME_TILT', refs=refs) == {'FINISHED'}
    return s


def test_every_user_facing_operator_is_in_a_menu(addon, annotated):
    found, menus = reachable_operators(addon)
    missing = sorted(name for name in user_facing() if f"depict.{name}" not in found)
    assert not missing, f"in no menu (give them one, or 'INTERNAL' if only tools and scripts call them): {missing}"
    registered = {f"depict.{name}" for name in depict_operators()}
    unknown = sorted(idname for idname in found if idname.startswith("depict.") and idname not in registered)
    assert not unknown, f"menu entries for operators that do not exist: {unknown}"
    assert {"DEPICT_MT_object", "DEPICT_MT_add", "DEPICT_MT_texture_context", "DEPICT_MT_shading",
            "DEPICT_MT_annotate_context"} <= menus


def test_the_menus_blender_users_look_in(addon):
    """Object > Depict, Add > Depict Model, Image > Annotate Drawing, File > Import / Export."""
    def entries(menu):
        log = {"operators": [], "menus": []}
        for draw in getattr(getattr(bpy.types, menu).draw, "_draw_funcs", []):
            if getattr(draw, "__module__", "").startswith(addon.__name__):
                draw(SimpleNamespace(layout=MenuRecorder(log)), bpy.context)
        return log

    assert entries("VIEW3D_MT_object")["menus"] == ["DEPICT_MT_object"]
    assert entries("VIEW3D_MT_object_context_menu")["menus"] == ["DEPICT_MT_object"]
    assert entries("VIEW3D_MT_add")["menus"] == ["DEPICT_MT_add"]
    assert entries("IMAGE_MT_image")["operators"] == ["depict.annotate_drawing"]
    assert entries("TOPBAR_MT_file_import")["operators"] == ["depict.load_annotations"]
    assert entries("TOPBAR_MT_file_export")["operators"] == ["depict.save_annotations", "depict.export_model"]
    log = {"operators": [], "menus": []}
    bpy.types.DEPICT_MT_add.draw(SimpleNamespace(layout=MenuRecorder(log)), bpy.context)
    assert log["operators"] == ["depict.annotate_drawing", "depict.load_annotations", "depict.make_armature"]


def test_tooltips_are_one_sentence(addon):
    for name in user_facing():
        text = getattr(bpy.ops.depict, name).get_rna_type().description
        assert text, f"depict.{name} has no tooltip"
        assert "\n" not in text and len(text) <= 120, f"depict.{name}: tooltip on more than one line: {text!r}"
        assert not re.search(r"[.!?]\s+[A-Z]", text) and not text.endswith("."), \
            f"depict.{name}: tooltip is not one sentence: {text!r}"


def _ours(addon_name):
    return [(menu, draw) for menu in ("VIEW3D_MT_object", "VIEW3D_MT_object_context_menu", "VIEW3D_MT_add",
                                      "IMAGE_MT_image", "TOPBAR_MT_file_import", "TOPBAR_MT_file_export")
            for draw in getattr(getattr(bpy.types, menu).draw, "_draw_funcs", [])
            if getattr(draw, "__module__", "").startswith(addon_name)]


def test_disable_leaves_no_menu_entries_behind(addon_name):
    count = len(importlib.import_module(addon_name).menus.APPENDED)
    assert len(_ours(addon_name)) == count
    redo = importlib.import_module(addon_name).utils.redo
    redo.hand_over("depict.rebuild_model", {}, None)  # a confirmed file browser whose call is still waiting
    addon_utils.disable(addon_name)
    try:
        assert not redo.pending and not bpy.app.timers.is_registered(redo.run_pending)
        assert _ours(addon_name) == []
        assert not hasattr(bpy.types, "DEPICT_MT_object") and not hasattr(bpy.types, "DEPICT_MT_texture_context")
    finally:
        addon_utils.enable(addon_name, default_set=True)
    assert len(_ours(addon_name)) == count  # once each, not twice


# ---------------------------------------------------------------- the redo stack


def last_operator():
    operators = bpy.context.window_manager.operators
    return operators[-1] if len(operators) else None


def run_as_button(idname, **props):
    """Run an operator as a panel button or menu entry does: an undoable call outside any operator.
    Returns the last operator of the redo stack afterwards."""
    category, name = idname.split(".")
    result = getattr(getattr(bpy.ops, category), name)('EXEC_DEFAULT', True, **props)
    assert result == {'FINISHED'}, (idname, result)
    return last_operator()


def assert_redo_panel(op, idname):
    """``op`` is the redo stack's last operator and Blender can show its redo panel (F9)."""
    name = idname.split(".")[1]
    assert op is not None and op.bl_idname == "DEPICT_OT_" + name, (idname, op and op.bl_idname)
    options = getattr(bpy.types, "DEPICT_OT_" + name).bl_options
    assert {'REGISTER', 'UNDO'} <= set(options), f"{idname}: {options} (F9 skips operators without UNDO)"
    assert hasattr(getattr(bpy.types, "DEPICT_OT_" + name), "execute"), f"{idname} cannot be redone"


def test_annotate_buttons_end_as_the_last_operator(addon, annotated, tmp_path):
    s = annotated
    arm = s.primitives[s.active_primitive]
    # Same tilt on the arm: move its first cross-section (the panel's "t = ..." button).
    index = next(i for i, a in enumerate(s.annotations) if a.kind == 'SAME_TILT')
    op = run_as_button("depict.edit_annotation_section", index=index, action='SET', position=0, t=0.25)
    assert_redo_panel(op, "depict.edit_annotation_section")
    assert op.properties.t == pytest.approx(0.25)
    steps = [
        ("depict.annotate_drawing", dict(filepath=str(DRAWINGS / "teddy_bear.png"), size=5.0), "size", 5.0),
        ("depict.load_annotations", dict(filepath=str(DRAWINGS / "teddy_bear.json"), setup_drawing=False),
         "setup_drawing", False),
        ("depict.rebuild_model", {}, None, None),
        ("depict.edit_handles", dict(primitive_id=arm.id, action='ADD', handle='SCALE', t=0.3), "t", 0.3),
        ("depict.edit_section_key", dict(primitive_id=arm.id, action='ADD', t=0.6, shape='SQUARE'),
         "shape", 'SQUARE'),
        ("depict.make_armature", {}, None, None),
        ("depict.remove_annotation", dict(index=0), "index", 0),
    ]
    for idname, props, key, value in steps:
        op = run_as_button(idname, **props)
        assert_redo_panel(op, idname)
        if key is not None:
            assert getattr(op.properties, key) == pytest.approx(value) if isinstance(value, float) else \
                getattr(op.properties, key) == value, (idname, key)
    pid = s.primitives[s.active_primitive].id
    assert_redo_panel(run_as_button("depict.remove_primitive", primitive_id=pid), "depict.remove_primitive")


def test_texture_buttons_end_as_the_last_operator(addon, tmp_path):
    obj = textured_grid(tmp_path)
    picture = write_image(tmp_path / "second.png", 32, 32)
    face, bary = point_above(obj, 0.1, 0.1)
    op = run_as_button("depict.add_texture", filepath=picture, face=face, barycentric=bary, height=0.9)
    assert_redo_panel(op, "depict.add_texture")
    assert op.properties.height == pytest.approx(0.9) and op.properties.filepath == picture
    steps = [
        ("depict.move_texture_layer", dict(direction='DOWN')),
        ("depict.transform_texture", dict(rotate=0.2)),
        ("depict.set_texture_radius", dict(radius=50.0)),
        ("depict.make_plastic", {}),
        ("depict.remove_texture", {}),
    ]
    for idname, props in steps:
        assert_redo_panel(run_as_button(idname, **props), idname)
    assert last_operator().properties.layer == -1


def test_shading_buttons_end_as_the_last_operator(addon):
    from test_shading_list import horizontal_stroke
    from test_shading_stroke import flat_patch
    flat_patch()
    assert horizontal_stroke() == {'FINISHED'}
    assert horizontal_stroke(y=-0.1) == {'FINISHED'}
    for idname in ("depict.shading_flip_slope", "depict.shading_stroke_delete", "depict.shading_strokes_clear",
                   "depict.analyze_mesh"):
        assert_redo_panel(run_as_button(idname), idname)


@pytest.mark.parametrize("name", ["add_texture", "annotate_drawing", "load_annotations", "export_model"])
def test_file_browsers_run_a_twin_without_undo(addon, name):
    """The file browser runs depict.<name>_file: it neither pushes an undo step (Blender 3.4 pushes one
    for whatever the browser runs with UNDO) nor registers, so the handed-over call is the redo stack's."""
    twin = getattr(bpy.types, f"DEPICT_OT_{name}_file")
    assert set(twin.bl_options) == {'INTERNAL'}
    assert twin.target == f"depict.{name}"
    target = set(getattr(bpy.ops.depict, name).get_rna_type().properties.keys())
    assert target <= set(getattr(bpy.ops.depict, name + "_file").get_rna_type().properties.keys())


def test_file_browser_confirmation_is_handed_over_to_a_registered_call(addon, tmp_path):
    """Blender never registers an operator that the file browser runs (F9 would open the one before);
    the twin hands the confirmed properties over to the operator, called as a registered call."""
    redo = addon.utils.redo
    obj = textured_grid(tmp_path)
    picture = write_image(tmp_path / "second.png", 32, 32)
    face, bary = point_above(obj, 0.1, 0.1)
    before = len(obj.data.depict_texture.layers)
    assert bpy.ops.depict.remove_texture('EXEC_DEFAULT', True) == {'FINISHED'}
    assert last_operator().bl_idname == "DEPICT_OT_remove_texture"
    # What the file browser does on confirm: the twin's execute with the chosen file.
    assert bpy.ops.depict.add_texture_file(filepath=picture, face=face, barycentric=bary, height=0.7) == {'FINISHED'}
    assert len(obj.data.depict_texture.layers) == before - 1  # nothing ran yet: the work is scheduled
    assert last_operator().bl_idname == "DEPICT_OT_remove_texture"
    redo.run_pending()
    op = last_operator()
    assert_redo_panel(op, "depict.add_texture")
    assert op.properties.height == pytest.approx(0.7) and op.properties.filepath == picture
    assert tuple(op.properties.barycentric) == pytest.approx(tuple(bary))
    assert len(obj.data.depict_texture.layers) == before


# ---------------------------------------------------------------- selection is no undo step


def test_annotate_click_on_a_handle_is_no_undo_step(addon, annotated):
    """A press and release on a handle without moving only makes its primitive active: CANCELLED, which
    Blender pushes no undo step for, and nothing is handed on (a drag is: test_redo_strokes.py)."""
    tool = addon.annotate.tools.stroke
    op = SimpleNamespace(_mode='DRAG', _moved=False, _start={"id": 1}, _last_error="")
    op._finish_drag = tool.DEPICT_OT_annotate_stroke._finish_drag.__get__(op)
    pending = list(addon.utils.redo.pending)
    assert tool.DEPICT_OT_annotate_stroke._finish(op, bpy.context) == {'CANCELLED'}
    assert addon.utils.redo.pending == pending


@pytest.mark.parametrize("a, b, pivot, aspect", [
    (complex(0.0, 2.0), complex(0.1, -0.3), (0.5, 0.5), 1.0),
    (complex(0.8, -0.3), complex(-0.4, 0.2), (0.42, 0.61), 2.0),
    (complex(1.0, 0.0), complex(0.05, 0.02), (0.3, 0.7), 0.5),
])
def test_place_tool_result_as_transform_texture_properties(addon, a, b, pivot, aspect):
    """The Place tool hands its similarity to depict.transform_texture (registered, F9 edits it):
    that operator's motion from the handed properties is the same similarity."""
    arrays = addon.texture.arrays
    S = arrays.Similarity(a, b)
    args = addon.texture.tools.place.transform_arguments(S, pivot, aspect)
    T = arrays.image_motion(args["translate"], args["rotate"], args["scale"], args["pivot"], aspect)
    assert T.a == pytest.approx(S.a, abs=1e-12) and T.b == pytest.approx(S.b, abs=1e-12)
