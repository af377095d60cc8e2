# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Depict" tab of the 3D viewport sidebar: one panel per system.

In the workflow's order: Annotate (thesis ch. 3, structured annotations),
Shading (ch. 2, shading-based surface editing) and Texture (ch. 1, direct
texture placement, with multi-touch). Each panel shows the native core's
problem first when the core is unavailable, then a one-line hint, then
hands its layout to its systems' packages (``draw_panel(layout, context)``).
"""

import importlib

import blf
import bpy

from . import native

# Blender's widget font size in points at a UI scale of 1.
_FONT_POINTS = 11
# Sidebar pixels (at a UI scale of 1) a label's text cannot use: the category
# tabs, the region's and panel's margins; a label's or button's own margins
# around its text; an icon; a box's inner margin.
PANEL_MARGIN = 50
TEXT_PADDING = 12
ICON_WIDTH = 20
BOX_MARGIN = 12
# Width of the sidebar when there is no region to ask (Blender's default).
DEFAULT_SIDEBAR_WIDTH = 220


def ui_scale(context):
    """The UI's scale: the resolution's and the user's (without a window, the user's alone)."""
    preferences = getattr(context, "preferences", None)
    if preferences is None:
        return 1.0
    return preferences.system.ui_scale or preferences.view.ui_scale


def text_width(text, scale=1.0):
    """Width in pixels of text in the UI font at the given UI scale."""
    blf.size(0, _FONT_POINTS * scale)
    return blf.dimensions(0, text)[0]


def label_width(context, boxed=False):
    """Pixels of the sidebar's current width a label's text can use (after its icon; in a box if boxed)."""
    region = getattr(context, "region", None)
    width = region.width if region is not None and region.width > 0 else DEFAULT_SIDEBAR_WIDTH
    return width - ui_scale(context) * (PANEL_MARGIN + TEXT_PADDING + ICON_WIDTH + (BOX_MARGIN if boxed else 0))


def wrap(text, width, scale=1.0):
    """Lines of text, broken between words, each at most width pixels (a longer word keeps its line)."""
    lines = []
    for word in text.split():
        if lines and text_width(lines[-1] + " " + word, scale) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return lines


def draw_wrapped(layout, context, text, icon='NONE', boxed=False, in_box=False):
    """Draw text as labels wrapped to the sidebar's width, the icon on the first line:
    in a new box if boxed, narrower if the layout is in a box already (in_box)."""
    column = (layout.box() if boxed else layout).column(align=True)
    for i, line in enumerate(wrap(text, label_width(context, boxed or in_box), ui_scale(context))):
        column.label(text=line, icon=icon if i == 0 or icon == 'NONE' else 'BLANK1')


def draw_message(layout, message, icon='ERROR'):
    """Draw a long message as wrapped labels in a box."""
    draw_wrapped(layout, bpy.context, message, icon, boxed=True)


def draw_hint(layout, context, text, icon='INFO'):
    """Draw a hint as labels wrapped to the sidebar's current width."""
    draw_wrapped(layout, context, text, icon)


def draw_native_status(layout):
    """Draw the native core's problem, if any. Returns True if it is usable."""
    problem = native.problem()
    if problem:
        draw_message(layout, problem)
    return problem is None


class _DepictPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Depict"


def _stage_panel(order, key, label, systems, hint):
    """A sidebar panel for one stage of the workflow: the native core's
    problem if any, a one-line hint for first-time users, then the contents
    of each system package named in ``systems`` (imported when drawing: the
    systems import this module for its helpers)."""

    def draw(self, context):
        layout = self.layout
        draw_native_status(layout)
        draw_hint(layout, context, hint)
        for system in systems:
            importlib.import_module("." + system, __package__).draw_panel(layout, context)

    name = f"DEPICT_PT_{key}"
    return type(name, (_DepictPanel, bpy.types.Panel),
                {"bl_idname": name, "bl_label": label, "bl_order": order, "draw": draw})


def _sub_panel(parent, key, label, module, draw_name, poll_name=None, closed=False):
    """A fold-away part of a stage panel, drawn by ``module.draw_name(layout, context)``
    (and shown when ``module.poll_name(context)``, if given)."""

    def system():
        return importlib.import_module("." + module, __package__)

    def draw(self, context):
        getattr(system(), draw_name)(self.layout, context)

    attributes = {"bl_idname": f"DEPICT_PT_{parent}_{key}", "bl_label": label,
                  "bl_parent_id": f"DEPICT_PT_{parent}", "draw": draw}
    if poll_name is not None:
        attributes["poll"] = classmethod(lambda cls, context: native.problem() is None
                                         and getattr(system(), poll_name)(context))
    if closed:
        attributes["bl_options"] = {'DEFAULT_CLOSED'}
    return type(attributes["bl_idname"], (_DepictPanel, bpy.types.Panel), attributes)


# The workflow's order (thesis conclusion): model, then detail, then texture.
# Sub-panels follow their stage panel; the advanced ones start folded.
classes = (
    _stage_panel(0, "annotate", "Annotate", ("annotate",),
                 "1. Model: strokes over the drawing make primitives"),
    _sub_panel("annotate", "primitives", "Primitives", "annotate", "draw_primitives", "has_annotate"),
    _sub_panel("annotate", "annotations", "Annotations", "annotate", "draw_annotations", "has_annotate"),
    _sub_panel("annotate", "parts", "Armature, Surface, Colours", "annotate", "draw_parts", "has_annotate",
               closed=True),
    _stage_panel(1, "shading", "Shading", ("shading",),
                 "2. Detail: draw shading on the model"),
    _stage_panel(2, "texture", "Texture", ("texture", "touch", "operators"),
                 "3. Texture: drop a picture, drag it into place"),
    _sub_panel("texture", "glue", "Glue", "texture.panel", "draw_glue", "active_layer", closed=True),
    _sub_panel("texture", "radius", "Radius Widget", "texture.panel", "draw_radius", "active_layer",
               closed=True),
    _sub_panel("texture", "tips", "Tips", "texture.panel", "draw_tips", closed=True),
)
