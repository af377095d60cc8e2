# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture tools in the 3D viewport's toolbar (Object Mode): Place,
Deform, Glue and Blend WorkSpaceTools whose keymaps start the modal
operators (operators.py) on a left-button press, their settings in the
tool header, spare keys (F13-F16 over the viewport, for scripts and GUI
tests), the overlay that shows pins and glue while a texture tool is
active, and the brush circle at the hovering mouse (the tools'
draw_cursor)."""

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, PointerProperty

from ...icons import tool_icon
from ...utils import draw as overlay
from ...utils import workspace_tools
from .. import session as ts
from . import draw, operators

SPARE_KEYS = (
    ("depict.texture_place", 'F13'),
    ("depict.texture_deform", 'F14'),
    ("depict.texture_glue", 'F15'),
    ("depict.texture_blend", 'F16'),
)


def _blend_radius_set(settings, _context):
    settings.blend_auto_radius = False


class DepictTextureToolSettings(bpy.types.PropertyGroup):
    """Settings of the Place, Glue and Blend tools (Scene.depict_texture_tools)."""

    place_method: EnumProperty(name="Method", items=(
        ('DRAG', "Drag", "Drag to slide the texture; G, R, S move, rotate and scale it"),
        ('TWO_POINTS', "Two Points", "Click where the first texture point goes, then where the second goes: "
                                     "the texture moves, turns and scales to fit (two-point placement)"),
    ))
    place_point_1: FloatVectorProperty(name="First Texture Point", size=2, default=(0.0, 0.5),
                                       description="UV of the image that the first click places (0.0, 0.5: "
                                                   "the middle of its left edge)")
    place_point_2: FloatVectorProperty(name="Second Texture Point", size=2, default=(1.0, 0.5),
                                       description="UV of the image that the second click places (1.0, 0.5: "
                                                   "the middle of its right edge)")

    glue_radius: FloatProperty(name="Radius", default=25.0, min=1.0, soft_max=500.0, subtype='PIXEL',
                               description="Glue brush radius in screen pixels")
    blend_radius: FloatProperty(name="Radius", default=40.0, min=1.0, soft_max=500.0, subtype='PIXEL',
                                update=_blend_radius_set,
                                description="Airbrush radius in screen pixels (with Auto Radius off)")
    blend_auto_radius: BoolProperty(name="Auto Radius", default=True,
                                    description="Airbrush radius follows the texture's size on screen (a small "
                                                "fraction of its diagonal); F or a typed radius turns it off")
    blend_flow: FloatProperty(name="Flow", default=0.5, min=0.0, max=1.0, subtype='FACTOR',
                              description="Alpha removed at the brush centre per dab is 3/4 of the flow "
                                          "(Ctrl paints it back)")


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
        if operators.running or region is None or obj is None or obj.type != 'MESH' or obj.mode != 'OBJECT':
            return
        layer = ts.active_layer(obj)
        if layer is None:
            return
        centre = (float(xy[0]), float(xy[1]))  # window pixels: a paint cursor draws in the window's space
        settings = context.scene.depict_texture_tools
        if kind == 'GLUE':
            overlay.circles([centre], settings.glue_radius, draw.brush_color(operators.ctrl_held))
        elif kind == 'BLEND':
            try:
                radius = operators.blend_radius(context, ts.cached_session(obj), region, context.region_data)
            except Exception:  # a draw callback must not fail; the tool reports the problem
                return
            draw.airbrush(centre, radius, operators.ctrl_held)
        elif layer.use_radius and layer.radius_unit == 'VIEW':
            draw.radius_widget(centre, layer.radius)

    return draw_cursor


def _layer_settings(context, layout, *names):
    obj = context.active_object
    layer = ts.active_layer(obj) if obj is not None and obj.type == 'MESH' else None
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


TOOLS = (DepictTexturePlaceTool, DepictTextureDeformTool, DepictTextureGlueTool, DepictTextureBlendTool)
_OVERLAY_TOOLS = {DepictTextureDeformTool.bl_idname, DepictTextureGlueTool.bl_idname,
                  DepictTexturePlaceTool.bl_idname}


def active_tool(context):
    """The idname of the 3D viewport's active Object Mode tool, or None."""
    workspace = context.workspace
    if workspace is None or context.mode != 'OBJECT':
        return None
    tool = workspace.tools.from_space_view3d_mode('OBJECT', create=False)
    return tool.idname if tool is not None else None


def _overlay_session(context):
    if operators.running == 0 and active_tool(context) not in _OVERLAY_TOOLS:
        return None
    obj = context.active_object
    if obj is None or obj.type != 'MESH' or obj.mode != 'OBJECT' or not len(obj.data.depict_texture.layers):
        return None
    try:
        return ts.cached_session(obj)
    except Exception:  # a draw callback must not fail; the tools report the problem
        return None


def _draw_pins():
    context = bpy.context
    s = _overlay_session(context)
    if s is None or not s.pins:
        return
    screen = s.project(context.region, context.region_data, s.pin_locations())
    layer = s.layer
    active = -1
    if 0 <= layer.active_pin < len(layer.pins):
        uid = layer.pins[layer.active_pin].uid
        active = next((k for k, p in enumerate(s.pins) if p.uid == uid), -1)
    draw.pins(screen, active)


def _world_triangles(s, faces):
    """World corners (k, 3, 3) of loop triangles, lifted a little along their
    normals so a tint does not fight the surface for depth."""
    geo = s.geometry
    M = np.array(s.obj.matrix_world, dtype=np.float64)
    tri = geo.V[geo.F[faces]]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    lift = 1e-3 * float(np.linalg.norm(np.ptp(geo.V, axis=0)))
    lifted = (tri + lift * n[:, None, :]).reshape(-1, 3)
    return (lifted @ M[:3, :3].T + M[:3, 3]).reshape(-1, 3, 3)


def _draw_surface():
    """POST_VIEW: the glued triangles' tint, then the folds (flipped texture triangles) over it."""
    s = _overlay_session(bpy.context)
    if s is None:
        return
    if s.glues:
        _draw_glue(s)
    flipped = s.flipped_faces()
    if flipped.size:
        draw.tinted_triangles(_world_triangles(s, flipped), draw.FOLD_COLOR)


def _draw_glue(s):
    glued = s.glued_faces()
    world = _world_triangles(s, glued)
    draw.tinted_triangles(world)
    # The glue record selected in the panel's list (what X and depict.remove_glue remove) is darker.
    layer = s.layer
    if 0 <= layer.active_glue < len(layer.glues):
        uid = layer.glues[layer.active_glue].uid
        record = next((g for g in s.glues if g.uid == uid), None)
        if record is not None:
            draw.tinted_triangles(world[np.searchsorted(glued, record.faces)], draw.ACTIVE_GLUE_COLOR)


_handlers = []
_keymap_items = []


def register():
    bpy.types.Scene.depict_texture_tools = PointerProperty(type=DepictTextureToolSettings)
    for i, tool in enumerate(TOOLS):
        workspace_tools.register(tool, separator=(i == 0), after={TOOLS[i - 1].bl_idname} if i else None)
    _handlers.append(bpy.types.SpaceView3D.draw_handler_add(_draw_surface, (), 'WINDOW', 'POST_VIEW'))
    _handlers.append(bpy.types.SpaceView3D.draw_handler_add(_draw_pins, (), 'WINDOW', 'POST_PIXEL'))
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
    for handler in reversed(_handlers):
        bpy.types.SpaceView3D.draw_handler_remove(handler, 'WINDOW')
    _handlers.clear()
    for tool in reversed(TOOLS):
        workspace_tools.unregister(tool)
    del bpy.types.Scene.depict_texture_tools
