# SPDX-License-Identifier: GPL-3.0-or-later
"""Scene data (properties.py) <-> the canonical model dict (schema.py) -> meshes.

The one path from the .blend to geometry: ``read(scene)`` gives the canonical
dict, ``schema.to_native`` the native Model, a per-scene native ModelBuilder
(it re-meshes only the primitives that changed, so a handle drag stays
cheap) builds it, and ``write_parts`` puts one mesh object per part (a
primitive or a mirrored copy) into the model's collection. Annotations that
name a deleted primitive are left out of the build and flagged in their
``status``; they stay in the data.
"""

import json

import bpy
import numpy as np

from .. import workflow
from ..bridge import mesh as bridge_mesh
from . import schema

COLLECTION_NAME = "Depict Model"
PART_KEY = "depict_part"          # "<primitive id>:<mirror index or -1>" on each part object
PRIMITIVE_KEY = "depict_primitive"
MIRROR_KEY = "depict_mirror"

# Part colours (viewport and render), by primitive order.
_PALETTE = (
    (0.85, 0.55, 0.35, 1.0), (0.45, 0.65, 0.85, 1.0), (0.55, 0.8, 0.45, 1.0), (0.85, 0.75, 0.35, 1.0),
    (0.75, 0.5, 0.8, 1.0), (0.4, 0.8, 0.75, 1.0), (0.9, 0.45, 0.5, 1.0), (0.6, 0.6, 0.6, 1.0),
)

_builders = {}
_placements = {}  # scene key -> {primitive id: the xy translation its built part got (alignment, same length)}


def settings(scene):
    return scene.depict_annotate


def view(an, scene):
    s = settings(scene)
    return an.View(width=float(s.width), height=float(s.height), pixel_size=double(s, "pixel_size"))


# ---- the drawing's frame in Blender's world

# The native core works in the drawing's frame (view.h): x right, y up, z
# toward the viewer. In Blender the drawing is the front view: image right is
# +x, image up is +z and the viewer looks along +y. So a model point (x, y, z)
# is the world point (x, -z, y + lift), lift half the drawing's height: the
# drawing's bottom edge rests on the floor (z = 0), the model stands on it and
# faces -y. Files made before this frame are converted once (upright.py).
FRAME_ROTATION = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def lift(scene):
    """World height of the drawing's centre (the model frame's origin) above the floor."""
    s = settings(scene)
    return 0.5 * s.height * double(s, "pixel_size")


def world_matrix(scene):
    """4x4 model frame -> Blender world (a rotation and a lift: rigid, det +1)."""
    M = np.eye(4)
    M[:3, :3] = FRAME_ROTATION
    M[2, 3] = lift(scene)
    return M


def to_world(scene, X):
    """(n, 3) model-frame points -> world points."""
    X = np.asarray(X, dtype=np.float64).reshape(-1, 3)
    return X @ FRAME_ROTATION.T + np.array([0.0, 0.0, lift(scene)])


def to_model(scene, W):
    """(n, 3) world points -> model-frame points (the inverse of to_world)."""
    W = np.asarray(W, dtype=np.float64).reshape(-1, 3)
    return (W - np.array([0.0, 0.0, lift(scene)])) @ FRAME_ROTATION


def pixels_to_drawing(scene, P):
    """(n, 2) drawing pixels (origin top-left, y down) -> the drawing plane's xy (native view.h)."""
    s = settings(scene)
    h = double(s, "pixel_size")
    P = np.asarray(P, dtype=np.float64).reshape(-1, 2)
    return np.stack([(P[:, 0] - s.width / 2.0) * h, (s.height / 2.0 - P[:, 1]) * h], axis=1)


def drawing_to_pixels(scene, D):
    s = settings(scene)
    h = double(s, "pixel_size")
    D = np.asarray(D, dtype=np.float64).reshape(-1, 2)
    return np.stack([D[:, 0] / h + s.width / 2.0, s.height / 2.0 - D[:, 1] / h], axis=1)


def pixels_to_world(scene, P):
    """(n, 2) drawing pixels -> (n, 3) world points on the drawing plane (y = 0)."""
    D = pixels_to_drawing(scene, P)
    return to_world(scene, np.hstack([D, np.zeros((len(D), 1))]))


def world_to_pixels(scene, W):
    """(n, 3) world points -> (n, 2) drawing pixels of their projection in the drawing's (front) view."""
    return drawing_to_pixels(scene, to_model(scene, W)[:, :2])


# ---- items <-> dicts

def _pairs(item, key, names):
    flat = np.asarray(list(item.get(key, ())), dtype=np.float64).reshape(-1, 2)
    return [{names[0]: float(a), names[1]: float(b)} for a, b in flat]


def _set_pairs(item, key, handles, names):
    item[key] = [float(h[n]) for h in handles for n in names]


_DEFAULTS = {"cap_start": 1.0, "cap_end": 1.0, "depth": 0.0, "major": 1.0, "minor": 1.0, "angle": 0.0,
             "tilt": 0.0, "pixel_size": 0.002}


def double(item, key):
    """A double stored behind a FloatProperty (properties._double): read the ID property, not the
    RNA value, which is single precision."""
    return float(item.get("_" + key, _DEFAULTS[key]))


def primitive_dict(item):
    d = {"id": item.id, "name": item.name}
    if item.kind == 'CYLINDER':
        d["type"] = schema.CYLINDER
        d["spine"] = np.asarray(list(item["spine"]), dtype=np.float64).reshape(-1, 2).tolist()
        d["scale_handles"] = _pairs(item, "scale_handles", ("t", "scale"))
        d["tilt_handles"] = _pairs(item, "tilt_handles", ("t", "angle"))
        d["director_handles"] = _pairs(item, "director_handles", ("t", "angle"))
        d["sections"] = json.loads(item.sections_json or "[]")
        for key in ("cap_start", "cap_end", "depth"):
            d[key] = double(item, key)
    else:
        d["type"] = schema.ELLIPSOID
        d["center"] = [float(v) for v in item["center"]]
        for key in ("major", "minor", "angle", "tilt", "depth"):
            d[key] = double(item, key)
        d["sheet"] = item.sheet.lower()
    return d


def set_primitive(item, d):
    """Write a canonical primitive dict into a DepictPrimitive (doubles kept exactly)."""
    item.id = d["id"]
    item.name = d["name"]
    if d["type"] == schema.CYLINDER:
        item.kind = 'CYLINDER'
        item["spine"] = [float(v) for p in d["spine"] for v in p]
        _set_pairs(item, "scale_handles", d["scale_handles"], ("t", "scale"))
        _set_pairs(item, "tilt_handles", d["tilt_handles"], ("t", "angle"))
        _set_pairs(item, "director_handles", d["director_handles"], ("t", "angle"))
        item.sections_json = json.dumps(d["sections"])
        for key in ("cap_start", "cap_end", "depth"):
            item["_" + key] = float(d[key])
    else:
        item.kind = 'ELLIPSOID'
        item["center"] = [float(d["center"][0]), float(d["center"][1])]
        for key in ("major", "minor", "angle", "tilt", "depth"):
            item["_" + key] = float(d[key])
        item["sheet"] = schema.SHEETS.index(d.get("sheet", schema.SHEETS[0]))  # without its update


def annotation_dict(item):
    kind = item.kind
    ids = [int(v) for v in item.get("ids", ())]
    if kind == 'CONNECTION':
        curve = np.asarray(list(item.get("curve", ())), dtype=np.float64).reshape(-1, 2).tolist()
        return {"type": schema.CONNECTION, "first": ids[0], "second": ids[1], "curve": curve,
                "first_side": item.first_side.lower(), "second_side": item.second_side.lower()}
    if kind == 'MIRROR':
        return {"type": schema.MIRROR, "sheet_owner": item.sheet_owner, "primitive": ids[0],
                "with_attached": item.with_attached}
    if kind == 'ALIGNMENT':
        return {"type": schema.ALIGNMENT, "sheet_owner": item.sheet_owner, "primitives": ids}
    if kind == 'SAME_LENGTH':
        return {"type": schema.SAME_LENGTH, "primitives": ids}
    ts = [float(v) for v in item.get("ts", ())]
    return {"type": kind.lower(), "sections": [{"primitive": p, "t": t} for p, t in zip(ids, ts)]}


def set_annotation(item, d):
    kind = d["type"]
    item.kind = kind.upper()
    item.status = ""
    if kind == schema.CONNECTION:
        item["ids"] = [d["first"], d["second"]]
        item["curve"] = [float(v) for p in d["curve"] for v in p]
        item.first_side, item.second_side = d["first_side"].upper(), d["second_side"].upper()
    elif kind == schema.MIRROR:
        item.sheet_owner = d["sheet_owner"]
        item["ids"] = [d["primitive"]]
        item["with_attached"] = bool(d.get("with_attached", True))  # without its update
    elif kind == schema.ALIGNMENT:
        item.sheet_owner = d["sheet_owner"]
        item["ids"] = list(d["primitives"])
    elif kind == schema.SAME_LENGTH:
        item["ids"] = list(d["primitives"])
    else:
        item["ids"] = [s["primitive"] for s in d["sections"]]
        item["ts"] = [float(s["t"]) for s in d["sections"]]


def read(scene):
    """The scene's annotated drawing as a canonical dict."""
    s = settings(scene)
    return {
        "format": schema.FORMAT, "version": schema.VERSION,
        "drawing": {"image": s.image_path, "width": s.width, "height": s.height, "pixel_size": double(s, "pixel_size")},
        "primitives": [primitive_dict(p) for p in s.primitives],
        "annotations": [annotation_dict(a) for a in s.annotations],
    }


_writing = [0]


def writing():
    """True while write() fills the scene's model: its fields' update callbacks do not rebuild."""
    return _writing[0] > 0


def write(scene, model):
    """Replace the scene's primitives, annotations and drawing size by a canonical dict (no rebuild)."""
    _writing[0] += 1
    try:
        _write(scene, model)
    finally:
        _writing[0] -= 1


def _write(scene, model):
    s = settings(scene)
    d = model["drawing"]
    s.image_path, s.width, s.height = d["image"], d["width"], d["height"]
    s["_pixel_size"] = float(d["pixel_size"])
    s.primitives.clear()
    for p in model["primitives"]:
        set_primitive(s.primitives.add(), p)
    s.annotations.clear()
    for a in model["annotations"]:
        set_annotation(s.annotations.add(), a)
    s.next_id = max([p["id"] for p in model["primitives"]] + [0]) + 1
    s.active_primitive = len(s.primitives) - 1


def find_primitive(scene, pid):
    """(index, item) of the primitive with id pid, or (-1, None)."""
    for i, p in enumerate(settings(scene).primitives):
        if p.id == pid:
            return i, p
    return -1, None


def active_primitive(scene):
    """The active primitive item, or None when the list has no active row."""
    s = settings(scene)
    return s.primitives[s.active_primitive] if 0 <= s.active_primitive < len(s.primitives) else None


def new_id(scene):
    s = settings(scene)
    used = {p.id for p in s.primitives}
    pid = max(s.next_id, 1)
    while pid in used:
        pid += 1
    s.next_id = pid + 1
    return pid


# ---- building

def _key(scene):
    return scene.name_full if hasattr(scene, "name_full") else scene.name


def shifted(d, offset):
    """A primitive dict moved by the drawing-plane offset (2,) (a copy)."""
    offset = np.asarray(offset, dtype=np.float64)
    q = dict(d)
    if d["type"] == schema.CYLINDER:
        q["spine"] = (np.asarray(d["spine"], dtype=np.float64) + offset).tolist()
    else:
        q["center"] = (np.asarray(d["center"], dtype=np.float64) + offset).tolist()
    return q


def placement(scene, pid):
    """The drawing-plane offset (2,) of primitive pid's part from its own handles in the last build."""
    return np.asarray(_placements.get(_key(scene), {}).get(pid, (0.0, 0.0)), dtype=np.float64)


def placed_primitives(scene):
    """The primitive dicts where the last build put their parts (annotations move them: alignment,
    same length), so the tool draws and picks handles on the parts as they are."""
    return [shifted(d, placement(scene, d["id"])) for d in (primitive_dict(p) for p in settings(scene).primitives)]


# Very large models (a drawing of thousands of small primitives) stay light: past
# FULL_DETAIL_PRIMITIVES the surfaces get fewer vertices (about the square root of
# the ratio fewer rings and segments), and past MERGED_PARTS the model is one mesh
# object instead of one object per part (Blender's cost per object, not the
# geometry, is what makes ten thousand objects take minutes).
FULL_DETAIL_PRIMITIVES = 1000
MERGED_PARTS = 1000
MERGED_NAME = "Depict Model (merged)"
MERGED_KEY = "depict_merged"  # on the merged object; its "depict_part" vertex attribute is the part index


def surface_detail(count):
    """(segments, ellipsoid rings, cap rings) of the surfaces of a model of ``count`` primitives."""
    k = min(1.0, (FULL_DETAIL_PRIMITIVES / max(count, 1)) ** 0.5)
    return max(8, round(24 * k)), max(4, round(16 * k)), max(1, round(6 * k))


def builder(an, scene, count=None):
    """The scene's ModelBuilder; ``count`` (the model's primitives) picks its surface detail."""
    key = _key(scene)
    b = _builders.get(key)
    detail = None if count is None else surface_detail(count)
    if b is not None and detail is not None and \
            (b.options.segments, b.options.ellipsoid_rings, b.options.cap_rings) != detail:
        b = None
    if b is None:
        options = an.SurfaceOptions()
        options.segments, options.ellipsoid_rings, options.cap_rings = detail or surface_detail(0)
        b = _builders[key] = an.ModelBuilder(options)
    return b


def check(an, model):
    """Validate a canonical dict as the native core would build it (missing references skipped).

    Returns (the annotation problems {index: message}, the native Model it
    validated, which build() can take); raises AnnotateError for the rest
    (cycles, bad primitives).
    """
    problems = schema.missing_references(model)
    native_model = schema.to_native(an, model, skip=problems)
    an.validate_model(native_model)
    return problems, native_model


def build(an, scene, converted=None):
    """Build the scene's model and update its part objects (annotate.api.rebuild: the whole step).

    converted: (canonical dict, its native Model with the dict's missing
    references skipped) when the caller has converted what it wrote: used if
    the scene's data equals that dict (a load of 60,000 primitives then
    converts them once, not twice).

    Returns (ModelResult, problems {annotation index: message}, notes for the
    status). Raises AnnotateError (a ValueError) without touching any object
    when the model cannot be built.
    """
    s = settings(scene)
    model = read(scene)
    problems = schema.missing_references(model)
    if converted is not None and converted[0] == model:
        native_model = converted[1]
    else:
        native_model = schema.to_native(an, model, skip=problems)
    result = builder(an, scene, len(model["primitives"])).build(native_model)
    for i, a in enumerate(s.annotations):
        message = problems.get(i, "")
        if a.status != message:
            a.status = message
    notes = write_parts(scene, model, result)
    _placements[_key(scene)] = {p.primitive: tuple(np.asarray(p.translation, dtype=np.float64)[:2])
                                for p in result.parts if p.mirror < 0}
    return result, problems, notes


def set_status(scene, result, problems, notes):
    """The model's status line after a build: its parts, the annotations ignored, then the notes."""
    settings(scene).status = ("{} part(s); ".format(len(result.parts)) +
                              ("{} annotation(s) ignored: {}".format(len(problems), "; ".join(problems.values()))
                               if problems else "all annotations applied") +
                              "".join("; " + note for note in notes))


def model_collection(scene):
    s = settings(scene)
    coll = s.collection
    if coll is None or coll.name not in bpy.data.collections:
        coll = bpy.data.collections.new(COLLECTION_NAME)
        s.collection = coll
    if coll.name not in scene.collection.children:
        scene.collection.children.link(coll)
    return coll


def part_objects(scene):
    """{part key: object} of the model's parts (empty for a merged model: merged_object)."""
    coll = settings(scene).collection
    if coll is None:
        return {}
    return {o[PART_KEY]: o for o in coll.objects if PART_KEY in o}


def merged_object(scene):
    """The one mesh object of a model of more than MERGED_PARTS parts, or None."""
    coll = settings(scene).collection
    if coll is None:
        return None
    return next((o for o in coll.objects if MERGED_KEY in o), None)


def remove_objects(objects):
    """Delete objects and their meshes left without users, in one batch (linear in their number)."""
    objects = list(objects)
    meshes = {o.data for o in objects if o.type == 'MESH' and o.data is not None}
    bpy.data.batch_remove(objects)
    bpy.data.batch_remove([m for m in meshes if m.users == 0])


def _material(index):
    name = f"Depict Part {index % len(_PALETTE)}"
    mat = bpy.data.materials.get(name)
    if mat is None:
        mat = bpy.data.materials.new(name)
        color = _PALETTE[index % len(_PALETTE)]
        mat.diffuse_color = color
        if bpy.app.version < (5, 0, 0):
            mat.use_nodes = True
        tree = mat.node_tree
        node = tree.nodes.get("Principled BSDF") if tree is not None else None
        if node is not None:
            node.inputs["Base Color"].default_value = color
    return mat


def write_merged(scene, result):
    """Write the whole model as one mesh object (a model of more than MERGED_PARTS parts)."""
    coll = model_collection(scene)
    remove_objects(part_objects(scene).values())
    obj = merged_object(scene)
    if obj is None:
        mesh = bpy.data.meshes.new(MERGED_NAME)
        obj = bpy.data.objects.new(MERGED_NAME, mesh)
        obj[MERGED_KEY] = True
        coll.objects.link(obj)
        mesh.materials.append(_material(0))
    bridge_mesh.set_mesh(obj.data, to_world(scene, result.V), result.F)
    mesh = obj.data
    attribute = mesh.attributes.get(PART_KEY) or mesh.attributes.new(PART_KEY, 'INT', 'POINT')
    attribute.data.foreach_set("value", np.ascontiguousarray(result.vertex_part, dtype=np.int32))
    return [f"{len(result.parts)} parts shown as one mesh (more than {MERGED_PARTS})"]


def write_parts(scene, model, result):
    if len(result.parts) > MERGED_PARTS:
        return write_merged(scene, result)
    coll = model_collection(scene)
    merged = merged_object(scene)
    if merged is not None:
        remove_objects([merged])
    existing = part_objects(scene)
    names = {p["id"]: p["name"] for p in model["primitives"]}
    order = {p["id"]: i for i, p in enumerate(model["primitives"])}
    keep = set()
    notes = []
    for part in result.parts:
        key = f"{part.primitive}:{part.mirror}"
        keep.add(key)
        obj = existing.get(key)
        name = names[part.primitive] + ("" if part.mirror < 0 else f".mirror{part.mirror}")
        if obj is None:
            mesh = bpy.data.meshes.new(name)
            obj = bpy.data.objects.new(name, mesh)
            obj[PART_KEY] = key
            obj[PRIMITIVE_KEY] = part.primitive
            obj[MIRROR_KEY] = part.mirror
            coll.objects.link(obj)
            mesh.materials.append(_material(order[part.primitive]))
        elif obj.name != name and name not in bpy.data.objects:
            obj.name = name
        note = workflow.write_part(obj, to_world(scene, part.V), part.F)
        if note:
            notes.append(note)
    remove_objects(obj for key, obj in existing.items() if key not in keep)
    return notes


def clear_parts(scene):
    merged = merged_object(scene)
    remove_objects(list(part_objects(scene).values()) + ([merged] if merged is not None else []))
