# SPDX-License-Identifier: GPL-3.0-or-later
"""Text in the sidebar: messages and hints wrapped to the panel's width, and
the native core's problem. Every system's panel draws its text with these."""

import blf
import bpy

from .. import native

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
