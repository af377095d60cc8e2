# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Depict" tab of the 3D viewport sidebar: one panel per system.

In the workflow's order: Annotate (thesis ch. 3, structured annotations),
Shading (ch. 2, shading-based surface editing) and Texture (ch. 1, direct
texture placement, with multi-touch). Each panel shows the native core's
problem first when the core is unavailable, then a one-line hint, then
hands its layout to its systems' packages (``draw_panel(layout, context)``).
"""

import importlib
import textwrap

import bpy

from . import native

# Characters per line of a wrapped message; the sidebar is narrow.
_WRAP_WIDTH = 42


def _wrapped_labels(column, text, width, icon):
    for i, line in enumerate(textwrap.wrap(text, width)):
        column.label(text=line, icon=icon if i == 0 else 'BLANK1')


def draw_message(layout, message, icon='ERROR'):
    """Draw a long message as wrapped labels in a box."""
    _wrapped_labels(layout.box().column(align=True), message, _WRAP_WIDTH, icon)


def draw_hint(layout, context, text, icon='INFO'):
    """Draw a short hint as labels wrapped to the sidebar's current width."""
    region = getattr(context, "region", None)
    # About 7 pixels a character at the default UI scale, less the icon and margins.
    scale = context.preferences.system.ui_scale if context.preferences else 1.0
    width = int((region.width / scale - 50) / 7) if region is not None and region.width > 0 else _WRAP_WIDTH
    _wrapped_labels(layout.column(align=True), text, max(width, 16), icon)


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


# The workflow's order (thesis conclusion): model, then detail, then texture.
classes = (
    _stage_panel(0, "annotate", "Annotate", ("annotate",),
                 "1. Model: strokes over the drawing make primitives"),
    _stage_panel(1, "shading", "Shading", ("shading",),
                 "2. Detail: draw shading on the model"),
    _stage_panel(2, "texture", "Texture", ("texture", "touch", "operators"),
                 "3. Texture: drop a picture, drag it into place"),
)
