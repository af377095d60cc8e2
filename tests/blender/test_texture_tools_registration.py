"""texture.tools registration and context checks (headless: without a
window Blender invokes no operator, so no modal runs here;
tests/gui/test_texture_deform.py drives them): the toolbar tools and the
brush settings are registered, the operators poll for an Object Mode mesh
with a Depict texture."""

import bpy

from test_texture_support import curved_grid, point_above, write_image

OPERATORS = ("texture_place", "texture_deform", "texture_glue", "texture_blend", "texture_radius")
TOOLS = {"depict.texture_place_tool", "depict.texture_deform_tool", "depict.texture_glue_tool",
         "depict.texture_blend_tool"}


BRUSH_TOOLS = {"depict.texture_deform_tool", "depict.texture_glue_tool", "depict.texture_blend_tool"}


def _toolbar_tools():
    """idname -> ToolDef of the 3D viewport's Object Mode toolbar."""
    from bl_ui.space_toolsystem_common import ToolSelectPanelHelper

    cls = ToolSelectPanelHelper._tool_class_from_space_type('VIEW_3D')
    found = {}

    def walk(items):
        for item in items:
            if hasattr(item, "idname"):      # a ToolDef (a namedtuple itself)
                found[item.idname] = item
            elif isinstance(item, tuple):     # a group of tools
                walk(item)

    walk(cls._tools['OBJECT'])
    return found


def test_tools_and_settings_are_registered(addon):
    tools = _toolbar_tools()
    assert TOOLS <= set(tools)
    # The brush tools draw their circle at the hovering mouse (a paint cursor; the GUI test looks at it).
    assert {idname for idname in TOOLS if tools[idname].draw_cursor is not None} == BRUSH_TOOLS
    settings = bpy.context.scene.depict_texture_tools
    assert settings.glue_radius > 0 and settings.blend_radius > 0 and 0 < settings.blend_flow <= 1
    assert settings.blend_auto_radius and settings.place_method == 'DRAG'
    assert tuple(settings.place_point_1) == (0.0, 0.5) and tuple(settings.place_point_2) == (1.0, 0.5)
    # A typed radius is the user's: Auto Radius goes off.
    settings.blend_radius = 30.0
    assert not settings.blend_auto_radius
    settings.blend_auto_radius = True


def test_poll_needs_a_mesh_with_a_texture(addon, tmp_path):
    bpy.ops.object.select_all(action='DESELECT')
    bpy.context.view_layer.objects.active = bpy.data.objects["Camera"]
    for name in OPERATORS:
        assert not getattr(bpy.ops.depict, name).poll(), f"{name} polls without a mesh"
    obj = curved_grid(8)
    for name in OPERATORS:
        assert not getattr(bpy.ops.depict, name).poll(), f"{name} polls without a texture"
    face, bary = point_above(obj, 0.0, 0.0)
    path = write_image(tmp_path / "picture.png", 16, 16)
    assert bpy.ops.depict.add_texture(filepath=path, face=face, barycentric=bary, height=0.8) == {'FINISHED'}
    for name in OPERATORS:
        assert getattr(bpy.ops.depict, name).poll(), f"{name} does not poll on a textured mesh"


def test_tools_need_a_3d_viewport_with_a_main_region(addon, tmp_path):
    import importlib

    from test_texture_support import window_override

    operators = importlib.import_module(addon.__name__ + ".texture.tools.modal")
    obj = curved_grid(8)
    assert operators.viewport_problem(bpy.context) is not None  # no texture yet
    face, bary = point_above(obj, 0.0, 0.0)
    path = write_image(tmp_path / "picture.png", 16, 16)
    assert bpy.ops.depict.add_texture(filepath=path, face=face, barycentric=bary, height=0.8) == {'FINISHED'}
    assert operators.viewport_problem(bpy.context) == "Use the texture tools in a 3D viewport"
    with window_override():
        areas = {area.type: area for area in bpy.context.screen.areas}
    assert 'VIEW_3D' in areas and 'PROPERTIES' in areas
    window = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=window, screen=window.screen, area=areas['PROPERTIES']):
        assert operators.viewport_problem(bpy.context) == "Use the texture tools in a 3D viewport"
    with bpy.context.temp_override(window=window, screen=window.screen, area=areas['VIEW_3D']):
        assert operators.viewport_problem(bpy.context) is None
