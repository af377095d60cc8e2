# SPDX-License-Identifier: GPL-3.0-or-later
"""The "Depict" tab of the 3D viewport sidebar: one panel per system.

In the workflow's order: Annotate (thesis ch. 3, structured annotations),
Shading (ch. 2, shading-based surface editing) and Texture (ch. 1, direct
texture placement, with multi-touch). Each panel shows the native core's
problem first when the core is unavailable, then a one-line hint, then
hands its layout to its systems' packages (``draw_panel(layout, context)``).
"""

import bpy

from . import annotate, native, operators, shading, texture, touch
from .annotate import panel as annotate_panel
from .texture import panel as texture_panel
from .utils import ui


class _DepictPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Depict"


def _stage_panel(order, key, label, systems, hint):
    """A sidebar panel for one stage of the workflow: the native core's
    problem if any, a one-line hint for first-time users, then the contents
    of each system module in ``systems``."""

    def draw(self, context):
        layout = self.layout
        ui.draw_native_status(layout)
        ui.draw_hint(layout, context, hint)
        for system in systems:
            system.draw_panel(layout, context)

    name = f"DEPICT_PT_{key}"
    return type(name, (_DepictPanel, bpy.types.Panel),
                {"bl_idname": name, "bl_label": label, "bl_order": order, "draw": draw})


def _sub_panel(parent, key, label, module, draw_name, poll_name=None, closed=False):
    """A fold-away part of a stage panel, drawn by ``module.draw_name(layout, context)``
    (and shown when ``module.poll_name(context)``, if given)."""

    def draw(self, context):
        getattr(module, draw_name)(self.layout, context)

    attributes = {"bl_idname": f"DEPICT_PT_{parent}_{key}", "bl_label": label,
                  "bl_parent_id": f"DEPICT_PT_{parent}", "draw": draw}
    if poll_name is not None:
        attributes["poll"] = classmethod(lambda cls, context: native.problem() is None
                                         and getattr(module, poll_name)(context))
    if closed:
        attributes["bl_options"] = {'DEFAULT_CLOSED'}
    return type(attributes["bl_idname"], (_DepictPanel, bpy.types.Panel), attributes)


# The workflow's order (thesis conclusion): model, then detail, then texture.
# Sub-panels follow their stage panel; the advanced ones start folded.
classes = (
    _stage_panel(0, "annotate", "Annotate", (annotate,),
                 "1. Model: strokes over the drawing make primitives"),
    _sub_panel("annotate", "primitives", "Primitives", annotate_panel, "draw_primitives", "has_annotate"),
    _sub_panel("annotate", "annotations", "Annotations", annotate_panel, "draw_annotations", "has_annotate"),
    _sub_panel("annotate", "parts", "Armature, Surface, Colours", annotate_panel, "draw_parts", "has_annotate",
               closed=True),
    _stage_panel(1, "shading", "Shading", (shading,),
                 "2. Detail: draw shading on the model"),
    _stage_panel(2, "texture", "Texture", (texture, touch, operators),
                 "3. Texture: drop a picture, drag it into place"),
    _sub_panel("texture", "glue", "Glue", texture_panel, "draw_glue", "active_layer", closed=True),
    _sub_panel("texture", "radius", "Radius Widget", texture_panel, "draw_radius", "active_layer",
               closed=True),
    _sub_panel("texture", "tips", "Tips", texture_panel, "draw_tips", closed=True),
)
