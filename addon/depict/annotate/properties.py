# SPDX-License-Identifier: GPL-3.0-or-later
"""The annotated drawing as data in the .blend: ``Scene.depict_annotate``; and the operators' stroke
points and primitive references (DepictStrokePoint, DepictRef).

Structure (ids, names, kinds, sides, references) is RNA properties; numbers
are stored as double-precision ID properties on the items (RNA floats are
single precision, and the JSON round trip and the thesis's equalities need
doubles). The scalar ones are exposed to the UI through FloatProperties
whose get/set read and write those doubles. Everything is ID data of the
scene, so Blender's undo and save/reopen keep it.

Per primitive (DepictPrimitive, the JSON "primitives" entries):
    id, name, kind                    RNA
    "spine"            cylinder       flat doubles, #S * 2, world xy
    "scale_handles"    cylinder       flat (t, scale) pairs
    "tilt_handles"     cylinder       flat (t, angle) pairs
    "director_handles" cylinder       flat (t, angle) pairs
    sections_json      cylinder       RNA string, the JSON list of section keys
    cap_start, cap_end, depth         doubles ("_cap_start", ...)
    "center"           ellipsoid      [x, y]
    major, minor, angle, tilt, depth  doubles
Per annotation (DepictAnnotation): kind, sheet_owner, first_side,
second_side, status (RNA) and "ids" (int list), "ts" (doubles, one per id,
same-tilt / same-scale), "curve" (flat doubles, connection).
"""

import json

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

from . import api, model


def _remake_surface(self, context):
    if context.scene is not None:
        api.remake_surface(context.scene)


def _rebuild(self, context):
    # UI edits of a field rebuild the meshes (scripts call api.rebuild themselves).
    if context is not None and context.scene is not None and not model.writing():
        api.rebuild_quietly(context.scene)


def _double(key, default, name, description, unit='NONE', subtype='NONE', update=True, **kw):
    def get(self):
        return float(self.get(key, default))

    def set_(self, value):
        self[key] = float(value)

    return FloatProperty(name=name, description=description, get=get, set=set_, unit=unit, subtype=subtype,
                         update=_rebuild if update else None, **kw)


PRIMITIVE_KINDS = (
    ('CYLINDER', "Generalized Cylinder", "A spine with cross-sections (thesis §3.4.1)"),
    ('ELLIPSOID', "Ellipsoid", "A spheroid fitted to an ellipse stroke"),
)

ANNOTATION_KINDS = (
    ('CONNECTION', "Connection", "Two primitives touch along a connection curve"),
    ('MIRROR', "Mirror", "A primitive and its attached ones mirrored across another's symmetry sheet"),
    ('ALIGNMENT', "Alignment", "Attachment origins on another primitive's symmetry sheet"),
    ('SAME_LENGTH', "Same Length", "Equal 3D lengths"),
    ('SAME_TILT', "Same Tilt", "Equal cross-section tilts"),
    ('SAME_SCALE', "Same Scale", "Equal cross-section scales"),
)
KIND_TO_TYPE = {k[0]: k[0].lower() for k in ANNOTATION_KINDS}
TYPE_TO_KIND = {v: k for k, v in KIND_TO_TYPE.items()}

SIDES = (('FRONT', "Front", "The surface facing the viewer"), ('BACK', "Back", "The surface facing away"))


SECTION_SHAPES = (
    ('CIRCLE', "Circle", "Circular cross-section (the default)"),
    ('ELLIPSE', "Ellipse", "2:1, long axis along the symmetry director"),
    ('SQUARE', "Square", ""),
    ('TRIANGLE', "Triangle", ""),
    ('HALF_DISK', "Half Disk", "Flat side away from the director's normal"),
    ('CUSTOM', "Custom", "Several or drawn cross-sections (set in the JSON file or by script)"),
)
_SHAPE_INDEX = {k[0]: i for i, k in enumerate(SECTION_SHAPES)}
SECTION_KEY_SHAPES = tuple(k for k in SECTION_SHAPES if k[0] != 'CUSTOM') + (
    ('DRAWN', "Drawn", "The closed curve in `points`, drawn freehand (x along the symmetry director)"),
)


def _get_section_shape(self):
    sections = json.loads(self.sections_json or "[]")
    if not sections:
        return _SHAPE_INDEX['CIRCLE']
    shapes = {s.get("shape") for s in sections}
    if len(shapes) == 1 and None not in shapes:
        return _SHAPE_INDEX.get(shapes.pop().upper(), _SHAPE_INDEX['CUSTOM'])
    return _SHAPE_INDEX['CUSTOM']


def _set_section_shape(self, value):
    key = SECTION_SHAPES[value][0]
    if key == 'CUSTOM':
        return  # keep whatever the file or script set
    self.sections_json = "[]" if key == 'CIRCLE' else json.dumps([{"t": 0.5, "shape": key.lower()}])


ELLIPSOID_SHEETS = (  # schema.SHEETS, in order
    ('PERPENDICULAR', "Across Long Axis", "The plane through the centre perpendicular to the long axis "
                                          "(tied to the tilt handle)"),
    ('LONG_AXIS', "Through Long Axis", "The plane through the long axis and the view direction: left-right "
                                       "symmetry, for a character's head or body"),
)


class DepictStrokePoint(bpy.types.PropertyGroup):
    """A point of an operator's stroke or curve (the operators' ``points`` and ``curve``)."""
    co: FloatVectorProperty(name="Point", size=2)


class DepictRef(bpy.types.PropertyGroup):
    """A primitive (and a cross-section t) an operator's annotation refers to."""
    primitive: IntProperty(name="Primitive", description="Primitive id")
    t: FloatProperty(name="t", description="Cross-section parameter (same-tilt, same-scale)", min=0.0, max=1.0)


class DepictPrimitive(bpy.types.PropertyGroup):
    id: IntProperty(name="Id", description="Stable id that annotations refer to", min=0)
    # "name" is PropertyGroup's own name property: the part's object name.
    kind: EnumProperty(name="Kind", items=PRIMITIVE_KINDS)
    sections_json: StringProperty(name="Sections", default="[]",
                                  description="Cross-section keys (JSON list, see docs/annotate.md)")
    section_shape: EnumProperty(name="Cross-Section", items=SECTION_SHAPES, get=_get_section_shape,
                                set=_set_section_shape, update=_rebuild,
                                description="Cross-section shape from the palette, along the whole cylinder")
    cap_start: _double("_cap_start", 1.0, "Start Cap", "End-cap protrusion at t = 0, times the end scale", min=0.0)
    cap_end: _double("_cap_end", 1.0, "End Cap", "End-cap protrusion at t = 1, times the end scale", min=0.0)
    depth: _double("_depth", 0.0, "Depth", "Translation toward the viewer", unit='LENGTH')
    major: _double("_major", 1.0, "Major", "2D semi-major axis", unit='LENGTH', min=1e-6)
    minor: _double("_minor", 1.0, "Minor", "2D semi-minor axis (= the two short 3D axes)", unit='LENGTH', min=1e-6)
    angle: _double("_angle", 0.0, "Angle", "Direction of the major axis in the image", subtype='ANGLE')
    tilt: _double("_tilt", 0.0, "Tilt", "Out-of-image-plane tilt of the circular cross-section",
                  subtype='ANGLE', min=-1.5, max=1.5)
    sheet: EnumProperty(name="Symmetry Sheet", items=ELLIPSOID_SHEETS, update=_rebuild,
                        description="The ellipsoid's symmetry sheet, which mirrors and alignments use")


class DepictAnnotation(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=ANNOTATION_KINDS)
    sheet_owner: IntProperty(name="Sheet Owner", description="Primitive whose symmetry sheet is used")
    first_side: EnumProperty(name="First Side", items=SIDES, update=_rebuild)
    second_side: EnumProperty(name="Second Side", items=SIDES, update=_rebuild)
    status: StringProperty(name="Status", description="Why this annotation is ignored, empty when it is applied")
    with_attached: BoolProperty(name="With Attached Parts", default=True, update=_rebuild,
                                description="A mirror copies the primitives attached to the mirrored one too")


class DepictAnnotateModel(bpy.types.PropertyGroup):
    image: PointerProperty(name="Drawing", type=bpy.types.Image)
    image_path: StringProperty(name="Image Path", description="The drawing's file as the JSON names it")
    width: IntProperty(name="Width", description="Drawing width in pixels", default=1000, min=1)
    height: IntProperty(name="Height", description="Drawing height in pixels", default=1000, min=1)
    pixel_size: _double("_pixel_size", 0.002, "Pixel Size", "World units per drawing pixel", unit='LENGTH',
                        update=False, min=1e-9)
    next_id: IntProperty(name="Next Id", default=1, min=1)
    primitives: CollectionProperty(type=DepictPrimitive)
    active_primitive: IntProperty(name="Active Primitive", default=-1)
    annotations: CollectionProperty(type=DepictAnnotation)
    collection: PointerProperty(name="Model Collection", type=bpy.types.Collection)
    underlay: PointerProperty(name="Underlay", type=bpy.types.Object)
    status: StringProperty(name="Status", description="Result of the last model build")
    surface: PointerProperty(name="One Surface", type=bpy.types.Object,
                             description="The parts as one blended surface (Make One Surface), remade on rebuilds")
    blend_radius: FloatProperty(name="Blend Radius", default=0.0, min=0.0, unit='LENGTH',
                                description="Width of the one surface's fillets where parts meet; "
                                            "0: 2% of the drawing's width", update=_remake_surface)
    voxel_size: FloatProperty(name="Voxel Size", default=0.0, min=0.0, unit='LENGTH',
                              description="Detail of the one surface; 0: automatic")
    edit_t: FloatProperty(name="At t", default=0.5, min=0.0, max=1.0,
                          description="Where on the active cylinder's spine the panel and the Annotate tool's "
                                      "context menu add handles and cross-sections")


classes = (DepictStrokePoint, DepictRef, DepictPrimitive, DepictAnnotation, DepictAnnotateModel)


def register():
    bpy.types.Scene.depict_annotate = PointerProperty(type=DepictAnnotateModel)


def unregister():
    del bpy.types.Scene.depict_annotate

