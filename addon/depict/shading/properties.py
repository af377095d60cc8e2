# SPDX-License-Identifier: GPL-3.0-or-later
"""Shading-editing state stored in the .blend (thesis ch. 2 §2.4).

* ``Scene.depict_shading`` (DepictShadingSettings): the shading widget (light,
  glossiness beta, Phong exponent p), the brush (kind, width, softness,
  opacity, value, mode), ROI, refinement and frozen-region options, and
  whether the viewport shows the widget's rho (Shading Edit display).
* ``Object.depict_shading`` (DepictShadingObject): the object's stroke list
  and the base mesh it replays from.

Every applied stroke keeps everything needed to solve it again: its points
in image pixels, the float32 view/window matrices and region size it was
drawn with (the native Camera is rebuilt from exactly these numbers), the
object's world matrix then, the light and material, and its options.
Editing a stroke's attribute in the list re-solves it and replays the
strokes after it (api.on_stroke_edited, the update callback).
"""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

from . import api

KIND_ITEMS = (
    ('SHADING', "Shading", "Change the shading under the stroke (§2.5.2)", 'BRUSH_DATA', 0),
    ('SILHOUETTE', "Silhouette", "Add a silhouette line (fold) along the stroke (§2.5.3)", 'MOD_OUTLINE', 1),
    ('HIGHLIGHT_MOTION', "Highlight Motion", "Move a highlight from the stroke's start to its end (Fig. 2.12)",
     'LIGHT_SUN', 2),
)
MODE_ITEMS = (
    ('MULTIPLY', "Multiply", "I_trg = opacity min(1, value I_0) + (1 - opacity) I_0", 0),
    ('REPLACE', "Replace", "I_trg = opacity value + (1 - opacity) I_0", 1),
)
LIGHT_ITEMS = (
    ('VIEW', "View", "Headlight: the light comes from the viewer", 0),
    ('SUN', "Sun Lamp", "The active Sun lamp, or the scene's first Sun lamp", 1),
    ('DIRECTION', "Direction", "The direction set below (world space, towards the light)", 2),
)
FROZEN_ITEMS = (
    ('NONE', "None", "No frozen region", 0),
    ('GROUP', "Vertex Group", "Vertices with weight >= 0.5 in the named vertex group never move", 1),
    ('MASK', "Sculpt Mask", "Vertices with sculpt mask >= 0.5 never move", 2),
)
PROJECTION_ITEMS = (
    ('ORTHO', "Orthographic", "", 0),
    ('PERSP', "Perspective", "", 1),
)


def _stroke_edited(stroke, context):
    api.on_stroke_edited(stroke, context)


def _brush_props(edit_update=None):
    """Brush attributes shared by the scene's brush and the stored strokes."""
    kw = {} if edit_update is None else {"update": edit_update}
    return {
        "kind": EnumProperty(name="Brush", items=KIND_ITEMS, default='SHADING', **kw),
        "mode": EnumProperty(name="Mode", items=MODE_ITEMS, default='MULTIPLY', **kw),
        "width": FloatProperty(name="Width", description="Stroke width w in pixels", default=20.0, min=0.5,
                               soft_max=200.0, subtype='PIXEL', **kw),
        "softness": FloatProperty(name="Softness", description="0: sharp crease at the stroke boundary, 1: smooth",
                                  default=0.5, min=0.0, max=1.0, subtype='FACTOR', **kw),
        "opacity": FloatProperty(name="Opacity", default=1.0, min=0.0, max=1.0, subtype='FACTOR', **kw),
        "value": FloatProperty(name="Value", description="I_v: [0, 1] in Replace mode, [0, 1.5] in Multiply",
                               default=0.7, min=0.0, max=1.5, **kw),
    }


class DepictStrokePoint(bpy.types.PropertyGroup):
    co: FloatVectorProperty(name="Point", size=2, description="Image position (see the operator's 'Space')")


class DepictShadingStroke(bpy.types.PropertyGroup):
    """One applied stroke of the list."""

    __annotations__ = dict(_brush_props(_stroke_edited))
    flip_slope: BoolProperty(name="Flip Slope", description="Tilt the surface the other way (§2.3, Fig. 2.4b)",
                             default=False, update=_stroke_edited)
    points: CollectionProperty(type=DepictStrokePoint)
    view_matrix: FloatVectorProperty(size=16)
    window_matrix: FloatVectorProperty(size=16)
    region_size: FloatVectorProperty(size=2)
    object_matrix: FloatVectorProperty(size=16)
    light: FloatVectorProperty(size=3, subtype='DIRECTION')
    glossiness: FloatProperty()
    exponent: FloatProperty()
    roi_radius: FloatProperty()
    refine: BoolProperty()
    refine_pixels: FloatProperty()
    frozen: EnumProperty(items=FROZEN_ITEMS)
    frozen_group: StringProperty()
    # The attributes it was last solved with (JSON), restored when a re-solve fails.
    applied: StringProperty()
    summary: StringProperty(name="Result")


class DepictShadingObject(bpy.types.PropertyGroup):
    strokes: CollectionProperty(type=DepictShadingStroke)
    active_stroke: IntProperty(name="Active Stroke", default=0)
    base_mesh: PointerProperty(type=bpy.types.Mesh, description="The mesh before the first stroke")
    # Fingerprint of the mesh after the last applied stroke: replay refuses
    # to overwrite edits made by other tools since.
    result_hash: StringProperty()
    message: StringProperty(name="Last Problem")


class DepictShadingSettings(bpy.types.PropertyGroup):
    """The shading widget and the brush (scene-wide)."""

    __annotations__ = dict(_brush_props())
    light_source: EnumProperty(name="Light", items=LIGHT_ITEMS, default='VIEW')
    light_direction: FloatVectorProperty(name="Light Direction", size=3, subtype='DIRECTION',
                                         default=(0.3, -0.5, 0.81))
    ambient: FloatProperty(name="Ambient", default=0.3, min=0.0, max=0.9, subtype='FACTOR',
                           description="Display only: a fill light from the viewer, so the side the light does "
                                       "not reach shows its shape instead of black (grey = ambient <n, view> + "
                                       "(1 - ambient) rho; rho itself under the View light). Strokes edit rho")
    glossiness: FloatProperty(name="Gloss", description="beta: 0 matte, 1 glossy", default=0.0,
                              min=0.0, max=1.0, subtype='FACTOR')
    exponent: FloatProperty(name="Exponent", description="Phong exponent p", default=32.0, min=1.0, soft_max=256.0)
    roi_radius: FloatProperty(name="ROI Radius", description="Pixels from the stroke that may move (0: unlimited)",
                              default=0.0, min=0.0, subtype='PIXEL')
    refine: BoolProperty(name="Refine", description="Adaptive sqrt(3) refinement under the stroke", default=True)
    refine_pixels: FloatProperty(name="Edge Length", description="Refine until image edges under the stroke "
                                 "boundary are at most this long", default=4.0, min=1.0, soft_max=32.0,
                                 subtype='PIXEL')
    frozen: EnumProperty(name="Frozen", items=FROZEN_ITEMS, default='NONE')
    frozen_group: StringProperty(name="Frozen Group", description="Vertex group of the frozen region")
    pressure_width: BoolProperty(name="Pressure Width", description="Pen pressure scales the width", default=True)
    live_preview: BoolProperty(name="Live Preview", default=True,
                               description="Solve the stroke while it is drawn (without refinement) and show "
                                           "the result")
    display: BoolProperty(name="Shading Edit Display", default=False,
                          description="Draw the active mesh with the shading widget's rho")


classes = (
    DepictStrokePoint,
    DepictShadingStroke,
    DepictShadingObject,
    DepictShadingSettings,
)


def register():
    bpy.types.Object.depict_shading = PointerProperty(type=DepictShadingObject)
    bpy.types.Scene.depict_shading = PointerProperty(type=DepictShadingSettings)


def unregister():
    del bpy.types.Scene.depict_shading
    del bpy.types.Object.depict_shading

