"""The add-on enables, registers its panels, operator and preferences, and finds the native core."""

import os
from pathlib import Path
from types import SimpleNamespace

import bpy

PANELS = ("DEPICT_PT_annotate", "DEPICT_PT_shading", "DEPICT_PT_texture")  # the workflow's order


class LayoutRecorder:
    """Stands in for UILayout in Panel.draw(): records labels and operator buttons."""

    def __init__(self, log=None):
        self.log = [] if log is None else log

    def label(self, text="", icon='NONE'):
        self.log.append(("label", text))

    def operator(self, idname, **_kwargs):
        self.log.append(("operator", idname))
        return SimpleNamespace()  # the operator's properties, set by the panel

    def prop(self, _data, name, **_kwargs):
        self.log.append(("prop", name))

    def __getattr__(self, name):
        # Any other layout call (box, column, row, template_list, separator,
        # ...) is recorded by name and returns a layout that records into
        # the same log; setting attributes (enabled, alert, ...) is allowed.
        def call(*_args, **_kwargs):
            self.log.append(("call", name))
            return LayoutRecorder(self.log)
        return call

    def text(self):
        return " ".join(text for kind, text in self.log if kind == "label")


def sub_panels(panel_name):
    """The registered sub-panels of a panel, as Blender would show them (their poll passes)."""
    panels = (getattr(bpy.types, name) for name in dir(bpy.types) if name.startswith("DEPICT_PT_"))
    return [panel for panel in panels if getattr(panel, "bl_parent_id", "") == panel_name
            and (not hasattr(panel, "poll") or panel.poll(bpy.context))]


def draw_panel(panel_name, recorder=None, context=None):
    """Draw a panel and its sub-panels (unfolded) into one recorder."""
    recorder = LayoutRecorder() if recorder is None else recorder
    context = bpy.context if context is None else context
    getattr(bpy.types, panel_name).draw(SimpleNamespace(layout=recorder), context)
    for panel in sub_panels(panel_name):
        panel.draw(SimpleNamespace(layout=recorder), context)
    return recorder


def test_addon_enabled(addon_name):
    assert addon_name in bpy.context.preferences.addons


def test_panels_in_depict_sidebar_tab(addon):
    for name in PANELS:
        panel = getattr(bpy.types, name)
        assert panel.bl_space_type == 'VIEW_3D'
        assert panel.bl_region_type == 'UI'
        assert panel.bl_category == "Depict"
    assert [getattr(bpy.types, name).bl_label for name in PANELS] == ["Annotate", "Shading", "Texture"]
    assert [getattr(bpy.types, name).bl_order for name in PANELS] == [0, 1, 2]
    hints = [draw_panel(name).text() for name in PANELS]
    for number, text in enumerate(hints, start=1):
        assert f"{number}. " in text


def test_operator_registered_with_conventions(addon):
    op = bpy.ops.depict.analyze_mesh
    rna = op.get_rna_type()
    assert rna.identifier == "DEPICT_OT_analyze_mesh"
    cls = bpy.types.DEPICT_OT_analyze_mesh
    assert {'REGISTER', 'UNDO'} <= set(cls.bl_options)


def test_every_class_registered(addon):
    for cls in addon.classes:
        assert cls.is_registered, cls.__name__


def test_preferences(addon, addon_name):
    prefs = bpy.context.preferences.addons[addon_name].preferences
    assert prefs is not None
    assert prefs.color_percentile == 80.0
    recorder = LayoutRecorder()
    type(prefs).draw(SimpleNamespace(layout=recorder), bpy.context)
    assert f"Native core 0.1.0 (build {addon.native.expected_build()}) loaded" in recorder.text()


def test_native_core_loaded_from_the_installed_layout(addon, addon_name):
    assert addon.native.available(), addon.native.problem()
    assert addon.native.problem() is None
    module = addon.native.load()
    location = Path(module.__file__).resolve()
    if os.environ.get("DEPICT_EXTENSION_ZIP"):
        # Extension: Blender installed the bundled wheel into its site-packages.
        assert module.__name__ == "depict_native"
        assert "_vendor" not in location.parts
        assert "extensions" in location.parts
    else:
        # Legacy add-on: the copy vendored by tools/stage_addon.py.
        assert module.__name__ == addon_name + "._vendor.depict_native"


def test_panels_draw_without_native_message(addon):
    for name in PANELS:
        recorder = draw_panel(name)
        assert "native core" not in recorder.text()
    assert ("operator", "depict.analyze_mesh") in draw_panel("DEPICT_PT_shading").log


def test_unregister_and_register_again(addon_name):
    import addon_utils

    addon_utils.disable(addon_name)
    try:
        for name in PANELS:
            assert not hasattr(bpy.types, name)
        assert not hasattr(bpy.types, "DEPICT_OT_analyze_mesh")
    finally:
        addon_utils.enable(addon_name, default_set=True)
    for name in PANELS:
        assert hasattr(bpy.types, name)


def test_every_operator_in_the_scripting_reference(addon):
    reference = (Path(__file__).resolve().parents[2] / "docs" / "scripting.md").read_text()
    operators = sorted(name for name in dir(bpy.ops.depict) if not name.startswith("_"))
    assert len(operators) > 40
    missing = [name for name in operators if f"`depict.{name}`" not in reference]
    assert not missing, f"docs/scripting.md does not list {missing}"


# The toolbar in the workflow's order (thesis conclusion): model, detail, texture.
WORKFLOW_TOOLS = ["depict.annotate_tool", "depict.shading_stroke_tool", "depict.texture_place_tool",
                  "depict.texture_deform_tool", "depict.texture_glue_tool", "depict.texture_blend_tool"]


def _object_mode_tools():
    """ToolDefs of the 3D viewport's Object Mode toolbar, top to bottom."""
    from bl_ui.space_toolsystem_common import ToolSelectPanelHelper

    tools = []

    def walk(items):
        for item in items:
            if hasattr(item, "idname"):
                tools.append(item)
            elif isinstance(item, tuple):
                walk(item)

    walk(ToolSelectPanelHelper._tool_class_from_space_type('VIEW_3D')._tools['OBJECT'])
    return tools


def test_toolbar_follows_the_workflow_with_depicts_own_icons(addon):
    from bl_ui.space_toolsystem_common import ToolSelectPanelHelper

    tools = [tool for tool in _object_mode_tools() if tool.idname.startswith("depict.")]
    assert [tool.idname for tool in tools] == WORKFLOW_TOOLS
    icons_dir = (Path(addon.__file__).parent / "icons").resolve()
    fallback = ToolSelectPanelHelper._icon_value_from_icon_handle("none")
    for tool in tools:
        assert Path(tool.icon).parent.resolve() == icons_dir, f"{tool.idname} uses Blender's icon {tool.icon}"
        assert (Path(tool.icon + ".dat")).is_file()
        assert ToolSelectPanelHelper._icon_value_from_icon_handle(tool.icon) != fallback, tool.idname
    assert len({tool.icon for tool in tools}) == len(tools)
