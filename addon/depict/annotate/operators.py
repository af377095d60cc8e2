# SPDX-License-Identifier: GPL-3.0-or-later
"""Scripted operators for every primitive and annotation, JSON load/save and rebuilding.

Each operator changes the scene's model data (properties.py), rebuilds the
meshes through the native core, and either succeeds or reports why and
leaves the model as it was (the data is restored from the canonical dict
read before the change). They all undo with Ctrl+Z and work headless:

    bpy.ops.depict.add_cylinder(points=[{"co": (100, 300)}, {"co": (400, 300)}])
    bpy.ops.depict.add_annotation(kind='SAME_LENGTH', refs=[{"primitive": 1}, {"primitive": 2}])
"""

import os

import bpy
import numpy as np
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, StringProperty)
from bpy_extras.io_utils import ExportHelper, ImportHelper

from .. import native
from ..utils import redo
from . import drawing, handles, model, schema
from .messages import explain
from .properties import ANNOTATION_KINDS, SECTION_SHAPES, SIDES


class DepictStrokePoint(bpy.types.PropertyGroup):
    co: FloatVectorProperty(name="Point", size=2)


class DepictRef(bpy.types.PropertyGroup):
    primitive: IntProperty(name="Primitive", description="Primitive id")
    t: FloatProperty(name="t", description="Cross-section parameter (same-tilt, same-scale)", min=0.0, max=1.0)


UNITS = (
    ('PIXELS', "Pixels", "Drawing pixels: origin top-left, y down"),
    ('WORLD', "World", "World units on the drawing plane: x right, y up from the drawing's centre "
                       "(the model frame, model.world_matrix)"),
)


def _coords(collection):
    """The (n, 2) coordinates of a DepictStrokePoint collection."""
    P = np.empty(len(collection) * 2, dtype=np.float64)
    collection.foreach_get("co", P)
    return P.reshape(-1, 2)


def _points(op, context, collection):
    P = _coords(collection)
    if op.units == 'WORLD':
        return P
    return model.pixels_to_drawing(context.scene, P)


def _world_to_px(scene, W):
    return np.ascontiguousarray(model.drawing_to_pixels(scene, W))


def apply_change(op, context, an, change, after=None):
    """Run change(scene) on the model data, rebuild; on failure restore and report.

    after(result): called with the new ModelResult on success (more reports).
    Returns {'FINISHED'} or {'CANCELLED'}.
    """
    scene = context.scene
    before = model.read(scene)
    try:
        change(scene)
        result, problems = model.rebuild(an, scene)
    except ValueError as error:  # AnnotateError, SchemaError
        restore(an, scene, before)
        try:  # the parts as they were (a failed build touched none, a cleared model gets them back)
            model.rebuild(an, scene)
        except ValueError:
            pass
        op.report({'ERROR'}, explain(error))
        return {'CANCELLED'}
    for message in problems.values():
        op.report({'WARNING'}, message + " (ignored, kept in the model)")
    if after is not None:
        after(result)
    return {'FINISHED'}


def restore(an, scene, before):
    model.write(scene, before)
    problems = schema.missing_references(before)
    for i, a in enumerate(model.settings(scene).annotations):
        a.status = problems.get(i, "")


def cylinder_item(op, scene, pid):
    """(index, primitive dict) of the cylinder with id pid; reports and returns (-1, None) if there is none."""
    index, item = model.find_primitive(scene, pid)
    if item is None or item.kind != 'CYLINDER':
        op.report({'ERROR'}, f"No generalized cylinder with id {pid}")
        return -1, None
    return index, model.primitive_dict(item)


def replace_primitive(op, context, an, index, q):
    return apply_change(op, context, an, lambda scene: model.set_primitive(model.settings(scene).primitives[index], q))


def add_primitive(scene, d):
    s = model.settings(scene)
    model.set_primitive(s.primitives.add(), d)
    s.active_primitive = len(s.primitives) - 1


class _ModelOperator:
    """Base of the model operators: execute() checks for the native core once, then calls
    ``run(context, an)`` (``an`` = ``depict_native.annotate``), which returns the operator's status."""
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.mode == 'OBJECT'

    def execute(self, context):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        return self.run(context, core.annotate)


def _draw_redo(layout, op, names):
    layout.use_property_split = True
    for name in names:
        layout.prop(op, name)


class DEPICT_OT_add_cylinder(_ModelOperator, bpy.types.Operator):
    """Add a generalized cylinder from a spine stroke (thesis §3.4.1 defaults)"""
    bl_idname = "depict.add_cylinder"
    bl_label = "Add Generalized Cylinder"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    points: CollectionProperty(type=DepictStrokePoint, name="Spine Points")
    units: EnumProperty(name="Units", items=UNITS, default='PIXELS')
    exact_spine: BoolProperty(name="Exact Spine", default=False,
                              description="Use the points as the spine as they are (>= 3), instead of "
                                          "cleaning, smoothing and resampling them as a stroke")
    scale: FloatProperty(name="Scale", default=0.0, min=0.0,
                         description="Cross-section radius, in the operator's units (pixels or world); "
                                     "0: fitted to the drawing (see create_cylinder)")
    tilt: FloatProperty(name="Tilt", default=0.0, min=-1.5, max=1.5, subtype='ANGLE',
                        description="Tilt of both end cross-sections")
    primitive_id: IntProperty(name="Id", default=0, min=0, description="0: the next free id")
    name: StringProperty(name="Name", default="")

    def draw(self, context):
        """The redo panel (F9) of a stroke's cylinder: what is left to adjust."""
        _draw_redo(self.layout, self, ("scale", "tilt", "name"))

    def run(self, context, an):
        P = _points(self, context, self.points)
        scale = self.scale
        if self.units == 'PIXELS':
            scale *= model.double(model.settings(context.scene), "pixel_size")
        return create_cylinder(self, context, an, P, exact=self.exact_spine, scale=scale, tilt=self.tilt,
                               pid=self.primitive_id, name=self.name)


def fitted_radius(an, scene, P):
    """A new cylinder's radius for the stroke P (drawing-plane xy, n by 2): half the drawing's local width
    under it where the image has an alpha mask (native radius_from_alpha), else a tenth of the stroke's
    length; never more than the thesis's 5% of the drawing's width."""
    limit = 0.05 * an.view_width(model.view(an, scene))
    alpha = drawing.alpha_mask(model.settings(scene).image)
    if alpha is not None:
        radius = an.radius_from_alpha(np.ascontiguousarray(model.drawing_to_pixels(scene, P)), alpha)
        if radius is not None:
            return min(radius * model.double(model.settings(scene), "pixel_size"), limit)
    return min(0.1 * an.polyline_length(np.ascontiguousarray(P, dtype=np.float64)), limit)


def create_cylinder(op, context, an, P, exact=False, scale=0.0, tilt=0.0, pid=0, name=""):
    """Add a cylinder from world points P (n, 2): a stroke (cleaned, smoothed, resampled) or an exact spine.

    scale 0: fitted_radius."""
    scene = context.scene
    if not scale and len(P) >= 2:
        try:
            scale = fitted_radius(an, scene, P)
        except ValueError:  # a stroke of one repeated point: the checks below say so
            scale = 0.0
    if exact:
        if len(P) < 3:
            op.report({'ERROR'}, "Stroke too short: an exact spine needs at least 3 points")
            return {'CANCELLED'}
        try:
            crossing = an.polyline_self_intersects(np.ascontiguousarray(P))
        except ValueError as error:  # all points the same
            op.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        if crossing:
            op.report({'ERROR'}, "The spine crosses itself: draw it without loops or crossings.")
            return {'CANCELLED'}
        s = scale or 0.05 * an.view_width(model.view(an, scene))
        d = {"type": schema.CYLINDER, "spine": P.tolist(),
             "scale_handles": [{"t": 0.0, "scale": s}, {"t": 1.0, "scale": s}],
             "tilt_handles": [{"t": 0.0, "angle": 0.0}, {"t": 1.0, "angle": 0.0}],
             "director_handles": [{"t": 0.5, "angle": 0.0}], "sections": [],
             "cap_start": 1.0, "cap_end": 1.0, "depth": 0.0}
    else:
        try:
            spec = an.cylinder_from_stroke(_world_to_px(scene, P), model.view(an, scene))
        except ValueError as error:
            op.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        d = schema.cylinder_dict(spec, 0, "")
        if scale > 0:
            d["scale_handles"] = [dict(h, scale=scale) for h in d["scale_handles"]]
    if tilt:
        d["tilt_handles"] = [dict(h, angle=tilt) for h in d["tilt_handles"]]
    return add_new(op, context, an, d, pid, name)


def create_ellipsoid(op, context, an, P, tilt=0.0, pid=0, name=""):
    """Add an ellipsoid fitted to the world stroke P (n, 2)."""
    try:
        spec = an.ellipsoid_from_stroke(_world_to_px(context.scene, P), model.view(an, context.scene))
    except ValueError as error:
        op.report({'ERROR'}, explain(error))
        return {'CANCELLED'}
    d = schema.ellipsoid_dict(spec, 0, "")
    d["tilt"] = float(tilt)
    return add_new(op, context, an, d, pid, name)


def add_new(op, context, an, d, pid=0, name=""):
    scene = context.scene
    if pid and model.find_primitive(scene, pid)[1] is not None:
        op.report({'ERROR'}, f"Primitive id {pid} is already used")
        return {'CANCELLED'}
    try:
        schema.check_primitive(d)  # NaN or inf from the operator's properties, named by field
    except schema.SchemaError as error:
        op.report({'ERROR'}, explain(error))
        return {'CANCELLED'}

    def change(scene):
        d["id"] = pid or model.new_id(scene)
        d["name"] = name or f"{d['type']}_{d['id']}"
        add_primitive(scene, d)

    return apply_change(op, context, an, change)


class DEPICT_OT_add_ellipsoid(_ModelOperator, bpy.types.Operator):
    """Add an ellipsoid from a stroke fitted by least squares to an ellipse, or from its axes"""
    bl_idname = "depict.add_ellipsoid"
    bl_label = "Add Ellipsoid"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    points: CollectionProperty(type=DepictStrokePoint, name="Stroke")
    units: EnumProperty(name="Units", items=UNITS, default='PIXELS')
    center: FloatVectorProperty(name="Center", size=2, description="Without a stroke: the ellipse centre")
    major: FloatProperty(name="Major", default=0.0, min=0.0, description="Without a stroke: semi-major axis")
    minor: FloatProperty(name="Minor", default=0.0, min=0.0, description="Without a stroke: semi-minor axis")
    angle: FloatProperty(name="Angle", default=0.0, subtype='ANGLE', description="Without a stroke: major direction")
    tilt: FloatProperty(name="Tilt", default=0.0, min=-1.5, max=1.5, subtype='ANGLE')
    primitive_id: IntProperty(name="Id", default=0, min=0, description="0: the next free id")
    name: StringProperty(name="Name", default="")

    def draw(self, context):
        """The redo panel (F9): a stroke's ellipsoid keeps its fitted axes; one from its axes shows them."""
        axes = () if len(self.points) else ("units", "center", "major", "minor", "angle")
        _draw_redo(self.layout, self, (*axes, "tilt", "name"))

    def run(self, context, an):
        scene = context.scene
        if len(self.points):
            return create_ellipsoid(self, context, an, _points(self, context, self.points), self.tilt,
                                    self.primitive_id, self.name)
        if self.minor <= 0 or self.major < self.minor:  # NaN passes: add_new names it
            self.report({'ERROR'}, "An ellipsoid needs a stroke, or 0 < minor <= major")
            return {'CANCELLED'}
        c = np.array(self.center, dtype=np.float64)
        scale = 1.0
        if self.units == 'PIXELS':
            c = model.pixels_to_drawing(scene, c)[0]
            scale = model.double(model.settings(scene), "pixel_size")
        d = {"type": schema.ELLIPSOID, "center": c.tolist(), "major": self.major * scale,
             "minor": self.minor * scale, "angle": -self.angle if self.units == 'PIXELS' else self.angle,
             "tilt": float(self.tilt), "depth": 0.0}
        return add_new(self, context, an, d, self.primitive_id, self.name)


class DEPICT_OT_add_annotation(_ModelOperator, bpy.types.Operator):
    """Add an annotation relating primitives by id (connection, mirror, alignment, same length/tilt/scale)"""
    bl_idname = "depict.add_annotation"
    bl_label = "Add Annotation"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    kind: EnumProperty(name="Kind", items=ANNOTATION_KINDS)
    refs: CollectionProperty(type=DepictRef, name="Primitives",
                             description="Connection: the two primitives; mirror: the mirrored one; "
                                         "alignment: one or two; same-*: two or more (with t for tilt/scale)")
    sheet_owner: IntProperty(name="Sheet Owner", description="Mirror, alignment: whose symmetry sheet")
    curve: CollectionProperty(type=DepictStrokePoint, name="Connection Curve")
    units: EnumProperty(name="Units", items=UNITS, default='PIXELS')
    first_side: EnumProperty(name="First Side", items=SIDES)
    second_side: EnumProperty(name="Second Side", items=SIDES)
    with_attached: BoolProperty(name="With Attached Parts", default=True,
                                description="Mirror: copy the primitives attached to the mirrored one too")

    def run(self, context, an):
        ids = [r.primitive for r in self.refs]
        kind = self.kind.lower()
        if kind == schema.CONNECTION:
            if len(ids) != 2 or not len(self.curve):
                self.report({'ERROR'}, "A connection needs two primitives and a curve of at least one point")
                return {'CANCELLED'}
            d = {"type": kind, "first": ids[0], "second": ids[1], "curve": _points(self, context, self.curve).tolist(),
                 "first_side": self.first_side.lower(), "second_side": self.second_side.lower()}
        elif kind == schema.MIRROR:
            if len(ids) != 1:
                self.report({'ERROR'}, "A mirror annotation mirrors one primitive across the sheet owner's sheet")
                return {'CANCELLED'}
            d = {"type": kind, "sheet_owner": self.sheet_owner, "primitive": ids[0],
                 "with_attached": self.with_attached}
        elif kind == schema.ALIGNMENT:
            d = {"type": kind, "sheet_owner": self.sheet_owner, "primitives": ids}
        elif kind == schema.SAME_LENGTH:
            d = {"type": kind, "primitives": ids}
        else:
            d = {"type": kind, "sections": [{"primitive": r.primitive, "t": r.t} for r in self.refs]}
        return add_annotation(self, context, an, d)


def add_annotation(op, context, an, d):
    """Add the canonical annotation dict d after the core's checks; report and change nothing if they fail."""
    scene = context.scene
    known = {p.id for p in model.settings(scene).primitives}
    missing = sorted(set(schema.referenced_ids(d)) - known)
    if missing:
        op.report({'ERROR'}, "No primitive with id {}".format(", ".join(map(str, missing))))
        return {'CANCELLED'}
    current = model.read(scene)
    try:  # the core's own checks (cycles, counts) before anything changes
        model.check(an, dict(current, annotations=current["annotations"] + [d]))
    except ValueError as error:
        op.report({'ERROR'}, explain(error))
        return {'CANCELLED'}
    if d["type"] == schema.CONNECTION:
        problem = connection_problem(an, scene, d)
        s = model.settings(scene)
        s["_failed_curve"], s["_failed_near"] = problem[1] if problem else ([], [])
        if problem:
            op.report({'ERROR'}, problem[0])
            return {'CANCELLED'}
    after = None
    if d["type"] == schema.MIRROR:
        mirror = sum(1 for a in current["annotations"] if a["type"] == schema.MIRROR)  # its index among mirrors
        after = lambda result: report_mirror(op, scene, result, mirror)  # noqa: E731
    return apply_change(op, context, an,
                        lambda scene: model.set_annotation(model.settings(scene).annotations.add(), d), after)


def connection_problem(an, scene, d):
    """None if some point of the connection curve lies over both primitives' outlines; else (message naming the
    two parts and where their overlap is, (curve, nearest)): what the overlay marks in red, flat lists of
    drawing-plane xy: the curve and the overlap's point nearest to it (empty if they do not overlap)."""
    by_id = {p["id"]: p for p in model.placed_primitives(scene)}
    first, second = by_id.get(d["first"]), by_id.get(d["second"])
    if first is None or second is None:
        return None
    curve = np.asarray(d["curve"], dtype=np.float64).reshape(-1, 2)
    outlines = [handles.outline(an, first), handles.outline(an, second)]
    over = [handles.inside(outline, curve) for outline in outlines]
    if np.any(over[0] & over[1]):
        return None
    names = [f"'{first['name']}' ({first['id']})", f"'{second['name']}' ({second['id']})"]
    overlap = np.vstack([outlines[0][handles.inside(outlines[1], outlines[0])],
                         outlines[1][handles.inside(outlines[0], outlines[1])]])
    marks = (curve.ravel().tolist(), [])
    where = "their outlines do not overlap at all: move one over the other first"
    if len(overlap):
        distance = np.linalg.norm(overlap[:, None, :] - curve[None, :, :], axis=2).min(axis=1)
        nearest = overlap[int(np.argmin(distance))]
        pixel = model.drawing_to_pixels(scene, nearest)[0]
        marks = (marks[0], nearest.tolist())
        where = "their overlap's nearest point is at pixel ({:.0f}, {:.0f}), {:.0f} px away (marked in red)".format(
            pixel[0], pixel[1], distance.min() / model.double(model.settings(scene), "pixel_size"))
    counts = "; ".join(f"{int(np.count_nonzero(o))} over {n}" for o, n in zip(over, names))
    return (f"The connection curve between {names[0]} and {names[1]} never lies over both "
            f"(of its {len(curve)} point(s): {counts}): {where}", marks)


PARALLEL_SHEET = 0.5  # |offset . normal| / |offset| below this: the sheet is within 30 degrees of the offset


def report_mirror(op, scene, result, mirror):
    """Say what a new mirror made: how many parts, and a warning when the copy will not be where a
    left-right mirror image is expected (the sheet nearly parallel to the offset from its owner)."""
    names = {p.id: p.name for p in model.settings(scene).primitives}
    copies = [p for p in result.parts if p.mirror == mirror]
    if not copies:
        return
    plane = result.mirror_planes[mirror]
    n = np.asarray(plane.normal, dtype=np.float64)
    original = next(p for p in result.parts if p.mirror < 0 and p.primitive == copies[0].primitive)
    # The first copy hangs from the sheet owner (native ModelBuilder: its parent is the owner's part).
    owner = result.parts[copies[0].parent] if 0 <= copies[0].parent < len(result.parts) else None
    attached = [names.get(p.primitive, str(p.primitive)) for p in copies[1:]]
    op.report({'INFO'}, "Mirror of '{}': {} new part(s){}".format(
        names.get(original.primitive, original.primitive), len(copies),
        " (with the attached {})".format(", ".join(f"'{a}'" for a in attached)) if attached else ""))
    if owner is None:
        return
    offset = np.asarray(original.spine, dtype=np.float64).mean(axis=0) - \
        np.asarray(owner.spine, dtype=np.float64).mean(axis=0)
    length = float(np.linalg.norm(offset))
    if length > 0 and abs(float(offset @ n)) < PARALLEL_SHEET * length:
        shift = 2.0 * abs(float((np.asarray(original.spine).mean(axis=0) - np.asarray(plane.point)) @ n))
        pixels = shift / model.double(model.settings(scene), "pixel_size")
        op.report({'WARNING'}, "The copy of '{}' lands {:.0f} px from it along '{}''s symmetry sheet normal, "
                  "which is nearly perpendicular to the offset between them: for a left-right copy choose "
                  "'Through Long Axis' as that ellipsoid's Symmetry Sheet, or mirror across another part".format(
                      names.get(original.primitive, original.primitive), pixels,
                      names.get(owner.primitive, owner.primitive)))


class DEPICT_OT_annotate_selected(_ModelOperator, bpy.types.Operator):
    """Mirror or align the selected parts on the active part's symmetry sheet, or give them the same length, tilt or scale"""
    bl_idname = "depict.annotate_selected"
    bl_label = "Annotate Selected"

    kind: EnumProperty(name="Kind", items=[k for k in ANNOTATION_KINDS if k[0] != 'CONNECTION'])
    t: FloatProperty(name="t", default=0.0, min=0.0, max=1.0,
                     description="Same tilt / scale: the cross-section's parameter on each cylinder")
    with_attached: BoolProperty(name="With Attached Parts", default=True,
                                description="Mirror: copy the primitives attached to the mirrored one too")

    def run(self, context, an):
        ids = []
        for obj in context.selected_objects:
            pid = obj.get(model.PRIMITIVE_KEY)
            if pid is not None and obj.get(model.MIRROR_KEY, -1) < 0 and pid not in ids:
                ids.append(int(pid))
        active = context.active_object
        owner = active.get(model.PRIMITIVE_KEY) if active is not None else None
        kind = self.kind.lower()
        if kind in (schema.MIRROR, schema.ALIGNMENT):
            if owner is None:
                self.report({'ERROR'}, "Make the part whose symmetry sheet is used the active object")
                return {'CANCELLED'}
            others = [i for i in ids if i != owner]
            if not others or (kind == schema.MIRROR and len(others) != 1) or len(others) > 2:
                self.report({'ERROR'}, "Select the part(s) to {} and then the sheet owner (active)".format(
                    "mirror (one)" if kind == schema.MIRROR else "align (one or two)"))
                return {'CANCELLED'}
            d = ({"type": kind, "sheet_owner": int(owner), "primitive": others[0],
                  "with_attached": self.with_attached} if kind == schema.MIRROR
                 else {"type": kind, "sheet_owner": int(owner), "primitives": others})
        else:
            if len(ids) < 2:
                self.report({'ERROR'}, "Select at least two parts (not mirrored copies)")
                return {'CANCELLED'}
            d = ({"type": kind, "primitives": ids} if kind == schema.SAME_LENGTH
                 else {"type": kind, "sections": [{"primitive": i, "t": self.t} for i in ids]})
        return add_annotation(self, context, an, d)


class DEPICT_OT_remove_primitive(_ModelOperator, bpy.types.Operator):
    """Remove a primitive; annotations that refer to it are kept and flagged"""
    bl_idname = "depict.remove_primitive"
    bl_label = "Remove Primitive"

    primitive_id: IntProperty(name="Id", min=0)

    def run(self, context, an):
        index, item = model.find_primitive(context.scene, self.primitive_id)
        if item is None:
            self.report({'ERROR'}, f"No primitive with id {self.primitive_id}")
            return {'CANCELLED'}
        return apply_change(self, context, an, lambda scene: model.settings(scene).primitives.remove(index))


class DEPICT_OT_remove_annotation(_ModelOperator, bpy.types.Operator):
    """Remove an annotation"""
    bl_idname = "depict.remove_annotation"
    bl_label = "Remove Annotation"

    index: IntProperty(name="Index", min=0)

    def run(self, context, an):
        if self.index >= len(model.settings(context.scene).annotations):
            self.report({'ERROR'}, f"No annotation {self.index}")
            return {'CANCELLED'}
        return apply_change(self, context, an, lambda scene: model.settings(scene).annotations.remove(self.index))


class DEPICT_OT_rebuild_model(_ModelOperator, bpy.types.Operator):
    """Regenerate the model's meshes from its primitives and annotations"""
    bl_idname = "depict.rebuild_model"
    bl_label = "Rebuild Model"

    def run(self, context, an):
        return apply_change(self, context, an, lambda scene: None)


HANDLE_KINDS = (
    ('SCALE', "Scale", ""), ('TILT', "Tilt", ""), ('CAP', "End Cap", ""), ('SPINE', "Spine", "Peel the spine"),
    ('DIRECTOR', "Symmetry Director", "Turn the symmetry director out of the image plane"),
    ('MOVE', "Move", "Ellipsoid centre"),
    ('MAJOR', "Major Axis", "Ellipsoid: the end of its 2D major axis (length and direction)"),
    ('MINOR', "Minor Axis", "Ellipsoid: the end of its 2D minor axis (length)"),
)


class DEPICT_OT_drag_handle(_ModelOperator, bpy.types.Operator):
    """Drag a primitive's handle to a point, as the annotate tool does (see handles.py)"""
    bl_idname = "depict.drag_handle"
    bl_label = "Drag Handle"
    bl_options = {'REGISTER', 'UNDO', 'INTERNAL'}

    primitive_id: IntProperty(name="Id", min=0)
    handle: EnumProperty(name="Handle", items=HANDLE_KINDS)
    index: IntProperty(name="Index", min=0, description="Handle index; end 0/1 for a cap")
    side: IntProperty(name="Side", default=1, min=-1, max=1, description="Scale handle side, +1 or -1")
    grab_t: FloatProperty(name="Grab t", min=0.0, max=1.0, description="Spine: where it is grabbed")
    target: FloatVectorProperty(name="Target", size=2)
    units: EnumProperty(name="Units", items=UNITS, default='WORLD')
    symmetric: BoolProperty(name="Symmetric", description="Scale: keep the spine, move both silhouettes")

    def run(self, context, an):
        scene = context.scene
        index, item = model.find_primitive(scene, self.primitive_id)
        if item is None:
            self.report({'ERROR'}, f"No primitive with id {self.primitive_id}")
            return {'CANCELLED'}
        target = np.array(self.target, dtype=np.float64)
        if self.units == 'PIXELS':
            target = model.pixels_to_drawing(scene, target)[0]
        p = model.primitive_dict(item)
        try:
            q = handles.drag(an, p, self.handle, self.index, self.side, self.grab_t, target, self.symmetric)
        except (ValueError, IndexError) as error:
            self.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        return replace_primitive(self, context, an, index, q)


class DEPICT_OT_edit_handles(_ModelOperator, bpy.types.Operator):
    """Add a handle at t (with the current interpolated value) or remove one; each type keeps at least one"""
    bl_idname = "depict.edit_handles"
    bl_label = "Add/Remove Handle"

    primitive_id: IntProperty(name="Id", min=0)
    action: EnumProperty(name="Action", items=(('ADD', "Add", ""), ('REMOVE', "Remove", "")))
    handle: EnumProperty(name="Handle", items=(('SCALE', "Scale", ""), ('TILT', "Tilt", ""),
                                               ('DIRECTOR', "Symmetry Director", "")))
    t: FloatProperty(name="t", min=0.0, max=1.0, default=0.5, description="Add: where on the spine")
    index: IntProperty(name="Index", min=0, description="Remove: which handle")

    def run(self, context, an):
        index, p = cylinder_item(self, context.scene, self.primitive_id)
        if p is None:
            return {'CANCELLED'}
        spec = schema._native_primitive(an, p).cylinder
        name = self.handle.lower()
        try:
            if self.action == 'ADD':
                new = getattr(an, f"add_{name}_handle")(spec, self.t)
            else:
                new = getattr(an, f"remove_{name}_handle")(spec, self.index)
        except ValueError as error:
            self.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        edited = schema.cylinder_dict(new, p["id"], p["name"])
        q = dict(p, scale_handles=edited["scale_handles"], tilt_handles=edited["tilt_handles"],
                 director_handles=edited["director_handles"])
        return replace_primitive(self, context, an, index, q)


SECTION_KEY_SHAPES = tuple(k for k in SECTION_SHAPES if k[0] != 'CUSTOM') + (
    ('DRAWN', "Drawn", "The closed curve in `points`, drawn freehand (x along the symmetry director)"),
)


def section_key(an, t, shape, points=None):
    """The canonical section key at t: a palette shape (lower-case name) or, for 'drawn', the closed curve
    `points` (n, 2) normalised by the core (raises AnnotateError: too few points, zero area, not
    star-shaped about its centroid)."""
    if shape != "drawn":
        return {"t": float(t), "shape": shape}
    drawn = an.normalize_cross_section(np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2))
    return {"t": float(t), "points": drawn.points.tolist()}


def with_section_key(sections, key):
    """The cylinder's section keys with `key` added, sorted by t; a key at the same t is replaced."""
    kept = [k for k in sections if abs(k["t"] - key["t"]) > 1e-9]
    return sorted(kept + [key], key=lambda k: k["t"])


class DEPICT_OT_edit_section_key(_ModelOperator, bpy.types.Operator):
    """Add a cross-section key at t (a palette shape or a drawn curve) or remove one (thesis §3.4.1)"""
    bl_idname = "depict.edit_section_key"
    bl_label = "Add/Remove Cross-Section"

    primitive_id: IntProperty(name="Id", min=0)
    action: EnumProperty(name="Action", items=(('ADD', "Add", ""), ('REMOVE', "Remove", "")))
    t: FloatProperty(name="t", min=0.0, max=1.0, default=0.5, description="Add: where on the spine")
    shape: EnumProperty(name="Shape", items=SECTION_KEY_SHAPES, default='SQUARE')
    points: CollectionProperty(type=DepictStrokePoint, name="Drawn Curve",
                               description="Drawn: the closed curve, any units, x along the director")
    index: IntProperty(name="Index", min=0, description="Remove: which key (in t order)")

    def run(self, context, an):
        index, p = cylinder_item(self, context.scene, self.primitive_id)
        if p is None:
            return {'CANCELLED'}
        if self.action == 'REMOVE':
            if self.index >= len(p["sections"]):
                self.report({'ERROR'}, f"Cylinder {p['id']} has no cross-section key {self.index} "
                                       f"(it has {len(p['sections'])})")
                return {'CANCELLED'}
            sections = [k for i, k in enumerate(p["sections"]) if i != self.index]
        else:
            try:
                key = section_key(an, self.t, self.shape.lower(), _coords(self.points))
            except ValueError as error:
                self.report({'ERROR'}, "Cross-section: " + explain(error))
                return {'CANCELLED'}
            sections = with_section_key(p["sections"], key)
        return replace_primitive(self, context, an, index, dict(p, sections=sections))


class DEPICT_OT_edit_annotation_section(_ModelOperator, bpy.types.Operator):
    """Move, add or remove a cross-section position of a same-tilt or same-scale annotation"""
    bl_idname = "depict.edit_annotation_section"
    bl_label = "Edit Cross-Section Position"

    index: IntProperty(name="Annotation", min=0, description="Which annotation")
    action: EnumProperty(name="Action", items=(('SET', "Set t", "Move position `position` to t"),
                                               ('ADD', "Add", "Add primitive `primitive_id` at t"),
                                               ('REMOVE', "Remove", "Remove position `position`")))
    position: IntProperty(name="Position", min=0, description="Set, remove: which position")
    primitive_id: IntProperty(name="Primitive", min=0, description="Add: the primitive")
    t: FloatProperty(name="t", min=0.0, max=1.0, description="The cross-section's parameter on the spine")

    def invoke(self, context, event):
        if self.action == 'SET':  # from the panel: show the current t in a dialog
            sections = self._sections(context)
            if sections is not None and self.position < len(sections):
                self.t = sections[self.position]["t"]
            return context.window_manager.invoke_props_dialog(self)
        return self.execute(context)

    def _sections(self, context):
        annotations = model.settings(context.scene).annotations
        if self.index >= len(annotations) or annotations[self.index].kind not in ('SAME_TILT', 'SAME_SCALE'):
            return None
        return model.annotation_dict(annotations[self.index])["sections"]

    def run(self, context, an):
        sections = self._sections(context)
        if sections is None:
            self.report({'ERROR'}, f"Annotation {self.index} is not a same-tilt or same-scale annotation")
            return {'CANCELLED'}
        if self.action == 'ADD':
            if model.find_primitive(context.scene, self.primitive_id)[1] is None:
                self.report({'ERROR'}, f"No primitive with id {self.primitive_id}")
                return {'CANCELLED'}
            sections = sections + [{"primitive": self.primitive_id, "t": self.t}]
        elif self.position >= len(sections):
            self.report({'ERROR'}, f"Annotation {self.index} has no position {self.position}")
            return {'CANCELLED'}
        elif self.action == 'SET':
            sections = [dict(r, t=self.t) if i == self.position else r for i, r in enumerate(sections)]
        elif len(sections) <= 2:
            self.report({'ERROR'}, "A same-tilt or same-scale annotation keeps at least two positions; "
                                   "remove the annotation instead")
            return {'CANCELLED'}
        else:
            sections = [r for i, r in enumerate(sections) if i != self.position]
        item = model.settings(context.scene).annotations[self.index]
        d = dict(model.annotation_dict(item), sections=sections)
        return apply_change(self, context, an, lambda scene: model.set_annotation(
            model.settings(scene).annotations[self.index], d))


def _resolve(path, base):
    if not path or os.path.isabs(path) or path.startswith("//"):
        return bpy.path.abspath(path) if path else path
    return os.path.normpath(os.path.join(base, path))


class DEPICT_OT_load_annotations(redo.FileBrowserOperator, _ModelOperator, bpy.types.Operator, ImportHelper):
    """Load an annotated drawing (JSON, docs/annotate.md) and build its model"""
    bl_idname = "depict.load_annotations"
    bl_label = "Load Annotations"

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})
    setup_drawing: BoolProperty(name="Set Up Drawing", default=True,
                                description="Load the drawing as the underlay, with the 2D camera")

    def run(self, context, an):
        try:
            with open(self.filepath, encoding="utf-8") as f:
                data = schema.loads(f.read(), an)
        except (OSError, ValueError) as error:
            self.report({'ERROR'}, f"Cannot load '{self.filepath}': {explain(error)}")
            return {'CANCELLED'}
        try:
            model.check(an, data)
        except ValueError as error:
            self.report({'ERROR'}, f"'{self.filepath}' is not a consistent model: {explain(error)}")
            return {'CANCELLED'}
        status = apply_change(self, context, an, lambda scene: (model.clear_parts(scene), model.write(scene, data)))
        if status != {'FINISHED'}:
            return status
        if self.setup_drawing and data["drawing"]["image"]:
            path = _resolve(data["drawing"]["image"], os.path.dirname(os.path.abspath(self.filepath)))
            image, problem = drawing.load_image(path)
            if image is None:
                self.report({'WARNING'}, problem + "; the model is loaded without its drawing")
            else:
                drawing.set_up(context, image, keep_size=True)
                hidden = drawing.hide_covering(context.scene)
                if hidden:
                    self.report({'INFO'}, f"Hid {', '.join(hidden)}, which covered the drawing (Alt+H shows it again)")
        return {'FINISHED'}


class DEPICT_OT_save_annotations(bpy.types.Operator, ExportHelper):
    """Save the annotated drawing (primitives, annotations, drawing) as JSON"""
    bl_idname = "depict.save_annotations"
    bl_label = "Save Annotations"
    bl_options = {'REGISTER'}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={'HIDDEN'})

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        text = schema.dumps(model.read(context.scene))
        try:
            with open(self.filepath, "w", encoding="utf-8") as f:
                f.write(text)
        except OSError as error:
            self.report({'ERROR'}, f"Cannot write '{self.filepath}': {error}")
            return {'CANCELLED'}
        self.report({'INFO'}, f"Saved {self.filepath}")
        return {'FINISHED'}


classes = (
    DepictStrokePoint,
    DepictRef,
    DEPICT_OT_add_cylinder,
    DEPICT_OT_add_ellipsoid,
    DEPICT_OT_add_annotation,
    DEPICT_OT_annotate_selected,
    DEPICT_OT_remove_primitive,
    DEPICT_OT_remove_annotation,
    DEPICT_OT_rebuild_model,
    DEPICT_OT_drag_handle,
    DEPICT_OT_edit_handles,
    DEPICT_OT_edit_section_key,
    DEPICT_OT_edit_annotation_section,
    DEPICT_OT_load_annotations,
    redo.file_browser_twin(DEPICT_OT_load_annotations),
    DEPICT_OT_save_annotations,
)


def points_arg(P):
    """Operator argument for a points/curve collection from (n, 2) numbers.

    Blender converts a list of dicts into a collection only when every
    property is given, ``name`` (every PropertyGroup's) included.
    """
    return [{"name": "", "co": (float(x), float(y))} for x, y in np.asarray(P, dtype=np.float64).reshape(-1, 2)]


def refs_arg(ids, ts=None):
    """Operator argument for ``refs`` from primitive ids (and cross-section t's)."""
    ts = [0.0] * len(ids) if ts is None else ts
    return [{"name": "", "primitive": int(i), "t": float(t)} for i, t in zip(ids, ts)]
