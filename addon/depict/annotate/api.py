# SPDX-License-Identifier: GPL-3.0-or-later
"""The annotate system's Python API: the model in the scene, rebuilt, and changed one edit at a time.

What scripts, the workflow, other systems, and annotate's own operators and
tool call. Every edit changes the scene's model data (properties.py),
rebuilds the meshes through the native core and either succeeds or reports
why (through ``op.report``) and leaves the model as it was: the data is
restored from the canonical dict read before the change.

    an = depict.native.load().annotate
    api.create_cylinder(op, context, an, P)          # P: (n, 2) drawing-plane xy
    api.add_annotation(op, context, an, {"type": "same_length", "primitives": [1, 2]})
    bpy.ops.depict.add_cylinder(points=api.points_arg(P), units='WORLD')
"""

import numpy as np

from .. import native
from . import drawing, handles, model, one_surface, schema, upright
from .messages import explain
# The model's data, frame and parts, for other systems and scripts.
from .model import (MIRROR_KEY, PRIMITIVE_KEY, active_primitive, annotation_dict, double,  # noqa: F401
                    drawing_to_pixels, find_primitive, merged_object, part_objects, pixels_to_drawing,
                    pixels_to_world, placed_primitives, primitive_dict, read, settings, to_model, to_world,
                    world_matrix, world_to_pixels, write)
from .one_surface import surface_object  # noqa: F401
from .schema import describe  # noqa: F401


# ---- building

def rebuild(an, scene, surface=True, converted=None):
    """Build the scene's model and update its part objects (and the one surface, if it has one and
    ``surface``; the Annotate tool makes it once a drag ends). converted: see model.build.

    Returns (ModelResult, problems). Raises AnnotateError (a ValueError)
    without touching any object when the model cannot be built.
    """
    upright.convert(scene)
    result, problems, notes = model.build(an, scene, converted)
    if surface:
        try:
            notes.append(one_surface.update(an, scene))
        except ValueError as error:
            notes.append(f"the one surface was not remade: {error}")
    model.set_status(scene, result, problems, [n for n in notes if n])
    return result, problems


def rebuild_quietly(scene):
    """rebuild() for property update callbacks: failures go to the model's status."""
    core = native.load()
    if core is None:
        return
    try:
        rebuild(core.annotate, scene)
    except ValueError as error:
        settings(scene).status = f"Model not rebuilt: {error}"


def remake_surface(scene):
    """The one surface made again from the current parts (its settings changed); failures go to the status."""
    core = native.load()
    if core is None:
        return
    try:
        one_surface.update(core.annotate, scene)
    except ValueError as error:
        settings(scene).status = f"The one surface was not remade: {error}"


def set_up_drawing(context, image, keep_size=False, size=4.0):
    """Point the scene's drawing at image, with its underlay and camera (drawing.set_up); an old
    scene's model is moved into the upright frame first, so that it moves with its drawing."""
    upright.convert(context.scene)
    return drawing.set_up(context, image, keep_size, size)


# ---- one edit: change, rebuild, or restore and report

def apply_change(op, context, an, change, after=None, converted=None):
    """Run change(scene) on the model data, rebuild; on failure restore and report.

    after(result): called with the new ModelResult on success (more reports).
    converted: the canonical dict the change writes and its native Model (model.build).
    Returns {'FINISHED'} or {'CANCELLED'}.
    """
    scene = context.scene
    before = model.read(scene)
    try:
        change(scene)
        result, problems = rebuild(an, scene, converted=converted)
    except ValueError as error:  # AnnotateError, SchemaError
        restore(scene, before)
        try:  # the parts as they were (a failed build touched none, a cleared model gets them back)
            rebuild(an, scene)
        except ValueError:
            pass
        op.report({'ERROR'}, explain(error))
        return {'CANCELLED'}
    for message in problems.values():
        op.report({'WARNING'}, message + " (ignored, kept in the model)")
    if after is not None:
        after(result)
    return {'FINISHED'}


def restore(scene, before):
    """Put the canonical dict ``before`` back into the scene's data, with its annotations' status."""
    model.write(scene, before)
    problems = schema.missing_references(before)
    for i, a in enumerate(settings(scene).annotations):
        a.status = problems.get(i, "")


def cylinder_item(op, scene, pid):
    """(index, primitive dict) of the cylinder with id pid; reports and returns (-1, None) if there is none."""
    index, item = model.find_primitive(scene, pid)
    if item is None or item.kind != 'CYLINDER':
        op.report({'ERROR'}, f"No generalized cylinder with id {pid}")
        return -1, None
    return index, model.primitive_dict(item)


def replace_primitive(op, context, an, index, q):
    """The primitive at ``index`` becomes the canonical dict q."""
    return apply_change(op, context, an, lambda scene: model.set_primitive(settings(scene).primitives[index], q))


def fitted_radius(an, scene, P):
    """A new cylinder's radius for the stroke P (drawing-plane xy, n by 2): half the drawing's local width
    under it where the image has an alpha mask (native radius_from_alpha), else a tenth of the stroke's
    length; never more than the thesis's 5% of the drawing's width."""
    limit = 0.05 * an.view_width(model.view(an, scene))
    alpha = drawing.alpha_mask(settings(scene).image)
    if alpha is not None:
        radius = an.radius_from_alpha(np.ascontiguousarray(model.drawing_to_pixels(scene, P)), alpha)
        if radius is not None:
            return min(radius * model.double(settings(scene), "pixel_size"), limit)
    return min(0.1 * an.polyline_length(np.ascontiguousarray(P, dtype=np.float64)), limit)


def _world_to_px(scene, W):
    return np.ascontiguousarray(model.drawing_to_pixels(scene, W))


def _exact_cylinder(op, an, scene, P, scale):
    """The cylinder dict with the points P (>= 3, no crossing) as its spine; None (reported) otherwise."""
    if len(P) < 3:
        op.report({'ERROR'}, "Stroke too short: an exact spine needs at least 3 points")
        return None
    try:
        crossing = an.polyline_self_intersects(np.ascontiguousarray(P))
    except ValueError as error:  # all points the same
        op.report({'ERROR'}, explain(error))
        return None
    if crossing:
        op.report({'ERROR'}, "The spine crosses itself: draw it without loops or crossings.")
        return None
    s = scale or 0.05 * an.view_width(model.view(an, scene))
    return {"type": schema.CYLINDER, "spine": P.tolist(),
            "scale_handles": [{"t": 0.0, "scale": s}, {"t": 1.0, "scale": s}],
            "tilt_handles": [{"t": 0.0, "angle": 0.0}, {"t": 1.0, "angle": 0.0}],
            "director_handles": [{"t": 0.5, "angle": 0.0}], "sections": [],
            "cap_start": 1.0, "cap_end": 1.0, "depth": 0.0}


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
        d = _exact_cylinder(op, an, scene, P, scale)
        if d is None:
            return {'CANCELLED'}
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
    """Add the canonical primitive dict d with id pid (0: the next free one) and name (empty: made up)."""
    if pid and model.find_primitive(context.scene, pid)[1] is not None:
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
        s = settings(scene)
        model.set_primitive(s.primitives.add(), d)
        s.active_primitive = len(s.primitives) - 1

    return apply_change(op, context, an, change)


def annotation_problem(an, scene, d):
    """Why the canonical annotation dict d cannot be added to the scene's model (missing primitives, the
    core's checks: cycles, counts; a connection curve that never lies over both primitives), or None. A
    refused connection's curve is kept for the overlay to mark in red (``_failed_curve``, ``_failed_near``)."""
    known = {p.id for p in settings(scene).primitives}
    missing = sorted(set(schema.referenced_ids(d)) - known)
    if missing:
        return "No primitive with id {}".format(", ".join(map(str, missing)))
    current = model.read(scene)
    try:  # the core's own checks (cycles, counts) before anything changes
        model.check(an, dict(current, annotations=current["annotations"] + [d]))
    except ValueError as error:
        return explain(error)
    if d["type"] == schema.CONNECTION:
        problem = connection_problem(an, scene, d)
        s = settings(scene)
        s["_failed_curve"], s["_failed_near"] = problem[1] if problem else ([], [])
        if problem:
            return problem[0]
    return None


def add_annotation(op, context, an, d):
    """Add the canonical annotation dict d after the core's checks; report and change nothing if they fail."""
    scene = context.scene
    problem = annotation_problem(an, scene, d)
    if problem:
        op.report({'ERROR'}, problem)
        return {'CANCELLED'}
    after = None
    if d["type"] == schema.MIRROR:
        # Its index among the mirrors.
        mirror = sum(1 for a in settings(scene).annotations if a.kind == 'MIRROR')
        after = lambda result: report_mirror(op, scene, result, mirror)  # noqa: E731
    return apply_change(op, context, an, lambda scene: model.set_annotation(settings(scene).annotations.add(), d),
                        after)


def connection(first, second, curve, first_side="front", second_side="front"):
    """The canonical dict of a connection between primitives first and second along curve (n, 2)."""
    return {"type": schema.CONNECTION, "first": int(first), "second": int(second),
            "curve": np.asarray(curve, dtype=np.float64).reshape(-1, 2).tolist(),
            "first_side": first_side, "second_side": second_side}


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
            pixel[0], pixel[1], distance.min() / model.double(settings(scene), "pixel_size"))
    counts = "; ".join(f"{int(np.count_nonzero(o))} over {n}" for o, n in zip(over, names))
    return (f"The connection curve between {names[0]} and {names[1]} never lies over both "
            f"(of its {len(curve)} point(s): {counts}): {where}", marks)


PARALLEL_SHEET = 0.5  # |offset . normal| / |offset| below this: the sheet is within 30 degrees of the offset


def report_mirror(op, scene, result, mirror):
    """Say what a new mirror made: how many parts, and a warning when the copy will not be where a
    left-right mirror image is expected (the sheet nearly parallel to the offset from its owner)."""
    names = {p.id: p.name for p in settings(scene).primitives}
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
        pixels = shift / model.double(settings(scene), "pixel_size")
        op.report({'WARNING'}, "The copy of '{}' lands {:.0f} px from it along '{}''s symmetry sheet normal, "
                  "which is nearly perpendicular to the offset between them: for a left-right copy choose "
                  "'Through Long Axis' as that ellipsoid's Symmetry Sheet, or mirror across another part".format(
                      names.get(original.primitive, original.primitive), pixels,
                      names.get(owner.primitive, owner.primitive)))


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


# ---- operator arguments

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
