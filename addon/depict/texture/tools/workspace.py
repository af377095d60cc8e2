# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture tools in the 3D viewport's toolbar (Object Mode): Place,
Deform, Glue and Blend WorkSpaceTools whose keymaps start the modal
operators (place.py, deform.py, glue.py, blend.py, radius.py) on a
left-button press, their settings in the tool header, spare keys (F13-F16
over the viewport, for scripts and GUI tests), and the brush circle at the
hovering mouse (the tools' draw_cursor, with Ctrl followed by
depict.texture_brush_modifier)."""

import bpy

from ...icons import tool_icon
from ...utils import draw as overlay
from ...utils import workspace_tools
from .. import api
from . import blend, draw, modal

SPARE_KEYS = (
    ("depict.texture_place", 'F13'),
    ("depict.texture_deform", 'F14'),
    ("depict.texture_glue", 'F15'),
    ("depict.texture_blend", 'F16'),
)


# Ctrl pressed and released over the viewport: the hover circle turns to the inverted brush.
_CTRL_KEYS = tuple(("depict.texture_brush_modifier", {"type": key, "value": value, "any": True}, None)
                   for key in ('LEFT_CTRL', 'RIGHT_CTRL') for value in ('PRESS', 'RELEASE'))


# Right click over the viewport (not during a stroke, where it cancels): the texture menu.
_CONTEXT_MENU = ("wm.call_menu", {"type": 'RIGHTMOUSE', "value": 'PRESS'},
                 {"properties": [("name", "DEPICT_MT_texture_context")]})


def _radius_key(target):
    return ("depict.texture_radius", {"type": 'F', "value": 'PRESS'}, {"properties": [("target", target)]})


def _brush_cursor(kind):
    """A WorkSpaceTool.draw_cursor that draws the tool's brush circle at the
    hovering mouse, as Blender's sculpt and paint brushes do (Blender calls
    it as a paint cursor: on mouse moves, in the region under the mouse,
    without redrawing the viewport). The modal operators draw their own
    while a stroke runs; the Deform tool shows its radius widget when that
    is in view pixels."""

    def draw_cursor(_context, _tool, xy):
        context = bpy.context  # the paint cursor's context (the one passed is the tool's activation's)
        region = context.region
        obj = context.active_object
        if modal.running or region is None or obj is None or obj.type != 'MESH' or obj.mode != 'OBJECT':
            return
        layer = api.active_layer(obj)
        if layer is None:
            return
        centre = (float(xy[0]), float(xy[1]))  # window pixels: a paint cursor draws in the window's space
        settings = context.scene.depict_texture_tools
        if kind == 'GLUE':
            overlay.circles([centre], settings.glue_radius, draw.brush_color(modal.ctrl_held))
        elif kind == 'BLEND':
            try:
                radius = blend.blend_radius(context, api.cached_session(obj), region, context.region_data)
            except Exception:  # a draw callback must not fail; the tool reports the problem
                return
            draw.airbrush(centre, radius, modal.ctrl_held)
        elif layer.use_radius and layer.radius_unit == 'VIEW':
            draw.radius_widget(centre, layer.radius)

    return draw_cursor


def _layer_settings(context, layout, *names):
    obj = context.active_object
    layer = api.active_layer(obj) if obj is not None and obj.type == 'MESH' else None
    if layer is None:
        layout.label(text="No Depict texture on the active object")
        return None
    layout.label(text=layer.name, icon='TEXTURE')
    for name in names:
        layout.prop(layer, name)
    return layer


class DepictTexturePlaceTool(bpy.types.WorkSpaceTool):
    bl_space_type = 'VIEW_3D'
    bl_context_mode = 'OBJECT'
    bl_idname = "depict.texture_place_tool"
    bl_label = "Place Texture"
    bl_description = ("Drag to slide the active Depict texture over the surface; G, R, S move, rotate and "
                      "scale it. Method Two Points: click where two points of the image go (Depict, thesis ch. 1)")
    bl_icon = tool_icon("depict.texture_place")
    bl_keymap = (
        ("depict.texture_place", {"type": 'LEFTMOUSE', "value": 'PRESS'},
         {"properties": [("mode", 'TRANSLATE')]}),
        ("depict.texture_place", {"type": 'G', "value": 'PRESS'}, {"properties": [("mode", 'TRANSLATE')]}),
        ("depict.texture_place", {"type": 'R', "value": 'PRESS'}, {"properties": [("mode", 'ROTATE')]}),
        ("depict.texture_place", {"type": 'S', "value": 'PRESS'}, {"properties": [("mode", 'SCALE')]}),
        _CONTEXT_MENU,
    )

    def draw_settings(context, layout, tool):
        if _layer_settings(context, layout) is None:
            return
        settings = context.scene.depict_texture_tools
        layout.prop(settings, "place_method", expand=True)
        if settings.place_method == 'TWO_POINTS':
            layout.prop(settings, "place_point_1", text="First")
            layout.prop(settings, "place_point_2", text="Second")


class DepictTextureDeformTool(bpy.types.WorkSpaceTool):
    bl_space_type = 'VIEW_3D'
    bl_context_mode = 'OBJECT'
    bl_idname = "depict.texture_deform_tool"
    bl_label = "Deform Texture"
    bl_description = ("Drag a feature of the active Depict texture where it belongs; release pins it. Click a "
                      "pin to select it, X removes it, F sets the radius of influence")
    bl_icon = tool_icon("depict.texture_deform")
    bl_keymap = (
        ("depict.texture_deform", {"type": 'LEFTMOUSE', "value": 'PRESS'}, None),
        ("depict.remove_pin", {"type": 'X', "value": 'PRESS'}, None),
        ("depict.remove_pin", {"type": 'DEL', "value": 'PRESS'}, None),
        _radius_key('CONSTRAINT'),
        _CONTEXT_MENU,
    )

    def draw_settings(context, layout, tool):
        layer = _layer_settings(context, layout, "use_radius")
        if layer is not None and layer.use_radius:
            layout.prop(layer, "radius_unit", text="")
            layout.prop(layer, "radius" if layer.radius_unit == 'VIEW' else "scene_radius")

    draw_cursor = _brush_cursor('CONSTRAINT')


class DepictTextureGlueTool(bpy.types.WorkSpaceTool):
    bl_space_type = 'VIEW_3D'
    bl_context_mode = 'OBJECT'
    bl_idname = "depict.texture_glue_tool"
    bl_label = "Glue Texture"
    bl_description = ("Paint glue on the active Depict texture: glued areas stay put. Ctrl erases glue, X removes "
                      "the selected glue record (F: brush radius)")
    bl_icon = tool_icon("depict.texture_glue")
    bl_keymap = (
        ("depict.texture_glue", {"type": 'LEFTMOUSE', "value": 'PRESS'}, None),
        ("depict.texture_glue", {"type": 'LEFTMOUSE', "value": 'PRESS', "ctrl": True}, None),
        ("depict.remove_glue", {"type": 'X', "value": 'PRESS'}, None),
        ("depict.remove_glue", {"type": 'DEL', "value": 'PRESS'}, None),
        _radius_key('GLUE'),
        *_CTRL_KEYS,
        _CONTEXT_MENU,
    )

    def draw_settings(context, layout, tool):
        layout.prop(context.scene.depict_texture_tools, "glue_radius")

    draw_cursor = _brush_cursor('GLUE')


class DepictTextureBlendTool(bpy.types.WorkSpaceTool):
    bl_space_type = 'VIEW_3D'
    bl_context_mode = 'OBJECT'
    bl_idname = "depict.texture_blend_tool"
    bl_label = "Blend Texture"
    bl_description = ("Airbrush transparency into the active Depict texture; Ctrl paints it back "
                      "(F: radius)")
    bl_icon = tool_icon("depict.texture_blend")
    bl_keymap = (
        ("depict.texture_blend", {"type": 'LEFTMOUSE', "value": 'PRESS'}, None),
        ("depict.texture_blend", {"type": 'LEFTMOUSE', "value": 'PRESS', "ctrl": True}, None),
        _radius_key('BLEND'),
        *_CTRL_KEYS,
        _CONTEXT_MENU,
    )

    def draw_settings(context, layout, tool):
        settings = context.scene.depict_texture_tools
        layout.prop(settings, "blend_auto_radius")
        row = layout.row()
        row.active = not settings.blend_auto_radius
        row.prop(settings, "blend_radius")
        layout.prop(settings, "blend_flow")

    draw_cursor = _brush_cursor('BLEND')


class DEPICT_OT_texture_brush_modifier(bpy.types.Operator):
    """Follow Ctrl over the viewport for the Glue and Blend tools' hover circle (the event passes on)"""

    bl_idname = "depict.texture_brush_modifier"
    bl_label = "Texture Brush Modifier"
    bl_options = {'INTERNAL'}

    def invoke(self, context, event):
        held = {'PRESS': True, 'RELEASE': False}.get(event.value, modal.ctrl_held)
        if modal.set_ctrl_held(held) and context.area is not None:
            context.area.tag_redraw()
        return {'PASS_THROUGH'}


TOOLS = (DepictTexturePlaceTool, DepictTextureDeformTool, DepictTextureGlueTool, DepictTextureBlendTool)

_keymap_items = []


def register():
    for i, tool in enumerate(TOOLS):
        workspace_tools.register(tool, separator=(i == 0), after={TOOLS[i - 1].bl_idname} if i else None)
    keyconfig = bpy.context.window_manager.keyconfigs.addon
    if keyconfig is not None:  # None in background mode
        keymap = keyconfig.keymaps.new(name="3D View", space_type='VIEW_3D')
        for idname, key in SPARE_KEYS:
            _keymap_items.append((keymap, keymap.keymap_items.new(idname, key, 'PRESS')))


def unregister():
    for keymap, item in reversed(_keymap_items):
        try:
            keymap.keymap_items.remove(item)
        except (ReferenceError, RuntimeError):
            pass
    _keymap_items.clear()
    for tool in reversed(TOOLS):
        workspace_tools.unregister(tool)
