# SPDX-License-Identifier: GPL-3.0-or-later
"""The JSON description of an annotated drawing (docs/annotate.md, "JSON format").

Pure Python: no bpy and nothing else from the add-on, so plain pytest tests it
(tests/addon/test_annotate_schema.py). The native core is passed in (``an`` =
``depict_native.annotate``) where a function needs it.

Canonical form. ``canonical(data, an)`` turns a parsed file into the form the
add-on stores and ``save_annotations`` writes: world units (the image plane is
the world xy plane, y up, the image centred on the origin, ``pixel_size``
world units per pixel; thesis ch.3 coordinates, native view.h), every field
explicit, floats as given. ``canonical`` of a canonical dict returns an equal
dict, and ``dumps``/``json.loads`` round-trip it exactly (Python writes the
shortest repr that reads back to the same double).

Authoring conveniences, only on input:
  * ``"units": "pixels"``: positions are image pixels (origin top-left, y
    down), lengths (scale, major, minor, depth) are pixels too, an ellipse
    angle is measured in the image (clockwise on screen);
  * a cylinder may give ``"stroke"`` (any number >= 2 of points) instead of
    ``"spine"``: it goes through the native ``cylinder_from_stroke`` (clean,
    smooth, resample, thesis defaults), and handles given beside it override
    the defaults; ``"scale": s`` is shorthand for scale handles s at t = 0, 1.
"""

import json
import math

import numpy as np

FORMAT = "depict-annotations"
VERSION = 1

CYLINDER = "cylinder"
ELLIPSOID = "ellipsoid"
PRIMITIVE_TYPES = (CYLINDER, ELLIPSOID)

CONNECTION = "connection"
MIRROR = "mirror"
ALIGNMENT = "alignment"
SAME_LENGTH = "same_length"
SAME_TILT = "same_tilt"
SAME_SCALE = "same_scale"
ANNOTATION_TYPES = (CONNECTION, MIRROR, ALIGNMENT, SAME_LENGTH, SAME_TILT, SAME_SCALE)

SIDES = ("front", "back")
# An ellipsoid's symmetry sheet (native EllipsoidSheet): perpendicular to its long axis (the thesis's),
# or through it and the view direction (left-right symmetry, for a character's head or body).
SHEETS = ("perpendicular", "long_axis")
SHAPES = ("circle", "ellipse", "square", "triangle", "half_disk")


class SchemaError(ValueError):
    """A file that does not follow the format; the message names the place."""


def _fail(where, message):
    raise SchemaError(f"{where}: {message}")


# A resampled spine's most samples (the native default is 48): more only costs time and memory.
MOST_SPINE_SAMPLES = 10000
# Larger coordinates and lengths (world units or pixels) are refused: the meshes
# built from them would be past what the tools compute with reliably
# (bridge/validation.py), and Blender clamps an infinite property to 3.4e38.
LARGEST_NUMBER = 1e6


def _number(value, where):
    if type(value) in (float, int) and -LARGEST_NUMBER <= value <= LARGEST_NUMBER:
        return float(value)  # the common case first (NaN fails the comparison: checked below)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(where, f"expected a finite number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:  # an integer past the doubles
        _fail(where, f"expected a finite number, got an integer of {len(str(abs(value)))} digits")
    if not math.isfinite(value):
        _fail(where, f"expected a finite number, got {value!r}")
    if abs(value) > LARGEST_NUMBER:
        _fail(where, f"{value:.3g} is out of range: numbers here go up to {LARGEST_NUMBER:.0e}")
    return value


# Ids, sizes and counts are C ints in the native core.
LARGEST_INTEGER = 2 ** 31 - 1


def _integer(value, where):
    if isinstance(value, bool) or not isinstance(value, int):
        _fail(where, f"expected an integer, got {value!r}")
    if not -LARGEST_INTEGER <= value <= LARGEST_INTEGER:
        _fail(where, f"{value} is out of range: integers here go up to {LARGEST_INTEGER}")
    return value


def _points(value, where, minimum=1):
    if not isinstance(value, list) or len(value) < minimum:
        _fail(where, f"expected a list of at least {minimum} [x, y] points")
    out = []
    for i, p in enumerate(value):
        if not isinstance(p, (list, tuple)) or len(p) != 2:
            _fail(f"{where}[{i}]", f"expected [x, y], got {p!r}")
        out.append([_number(p[0], f"{where}[{i}]"), _number(p[1], f"{where}[{i}]")])
    return out


def _object(value, where):
    if not isinstance(value, dict):
        _fail(where, f"expected an object, got {type(value).__name__}")
    return value


def _handles(value, where, key):
    if not isinstance(value, list):
        _fail(where, "expected a list of handles")
    out = []
    for i, h in enumerate(value):
        h = _object(h, f"{where}[{i}]")
        out.append({"t": _number(h.get("t"), f"{where}[{i}].t"),
                    key: _number(h.get(key), f"{where}[{i}].{key}")})
    out.sort(key=lambda h: h["t"])  # stored in t order (stable: equal t keep the file's order)
    return out


class _Units:
    """Input coordinates -> world units."""

    def __init__(self, drawing, pixels):
        self.pixels = pixels
        if pixels:
            self.w, self.h, self.s = drawing["width"], drawing["height"], drawing["pixel_size"]

    def point(self, p):
        if not self.pixels:
            return list(p)
        return [(p[0] - self.w / 2.0) * self.s, (self.h / 2.0 - p[1]) * self.s]

    def points(self, P):
        return [self.point(p) for p in P]

    def length(self, x):
        return x * self.s if self.pixels else x

    def angle(self, a):
        if not self.pixels:
            return a
        a = -a  # y flips
        while a <= -math.pi / 2:
            a += math.pi
        while a > math.pi / 2:
            a -= math.pi
        return a


def _drawing(value):
    d = _object(value, "drawing")
    width = _integer(d.get("width"), "drawing.width")
    height = _integer(d.get("height"), "drawing.height")
    pixel_size = _number(d.get("pixel_size"), "drawing.pixel_size")
    if width <= 0 or height <= 0 or pixel_size <= 0:
        _fail("drawing", "width, height and pixel_size must be > 0")
    image = d.get("image", "")
    if not isinstance(image, str):
        _fail("drawing.image", "expected a file path (string)")
    return {"image": image, "width": width, "height": height, "pixel_size": pixel_size}


def _sections(value, where):
    out = []
    for i, s in enumerate(value):
        s = _object(s, f"{where}[{i}]")
        entry = {"t": _number(s.get("t"), f"{where}[{i}].t")}
        if "points" in s:
            entry["points"] = _points(s["points"], f"{where}[{i}].points", 3)
        else:
            shape = s.get("shape", "circle")
            if shape not in SHAPES:
                _fail(f"{where}[{i}].shape", f"expected one of {', '.join(SHAPES)}, got {shape!r}")
            entry["shape"] = shape
        out.append(entry)
    return out


def _cylinder(p, where, units, an, drawing):
    out = {"type": CYLINDER}
    if "spine" in p:
        out["spine"] = units.points(_points(p["spine"], f"{where}.spine", 3))
        defaults = None
    elif "stroke" in p:
        if an is None:
            _fail(where, "a 'stroke' needs the native core to become a spine")
        stroke = _points(p["stroke"], f"{where}.stroke", 2)
        world = np.array(units.points(stroke), dtype=np.float64)
        px = np.empty_like(world)  # cylinder_from_stroke takes pixels of the drawing's view
        px[:, 0] = world[:, 0] / drawing["pixel_size"] + drawing["width"] / 2.0
        px[:, 1] = drawing["height"] / 2.0 - world[:, 1] / drawing["pixel_size"]
        view = an.View(width=float(drawing["width"]), height=float(drawing["height"]),
                       pixel_size=drawing["pixel_size"])
        options = an.CylinderOptions()
        if "samples" in p:
            samples = _integer(p["samples"], f"{where}.samples")
            if samples > MOST_SPINE_SAMPLES:
                _fail(f"{where}.samples", f"{samples} is more than the {MOST_SPINE_SAMPLES} a spine may have")
            options.spine_samples = samples
        defaults = an.cylinder_from_stroke(np.ascontiguousarray(px), view, options)
        out["spine"] = defaults.spine.tolist()
    else:
        _fail(where, "a cylinder needs 'spine' (or 'stroke')")
    if "scale_handles" in p:
        handles = _handles(p["scale_handles"], f"{where}.scale_handles", "scale")
        out["scale_handles"] = [{"t": h["t"], "scale": units.length(h["scale"])} for h in handles]
    elif "scale" in p:
        s = units.length(_number(p["scale"], f"{where}.scale"))
        out["scale_handles"] = [{"t": 0.0, "scale": s}, {"t": 1.0, "scale": s}]
    elif defaults is not None:
        out["scale_handles"] = [{"t": h.t, "scale": h.scale} for h in defaults.scale_handles]
    else:
        _fail(where, "a cylinder with a 'spine' needs 'scale_handles' (or 'scale')")
    if "tilt_handles" in p:
        out["tilt_handles"] = _handles(p["tilt_handles"], f"{where}.tilt_handles", "angle")
    else:
        out["tilt_handles"] = [{"t": 0.0, "angle": 0.0}, {"t": 1.0, "angle": 0.0}]
    if "director_handles" in p:
        out["director_handles"] = _handles(p["director_handles"], f"{where}.director_handles", "angle")
    else:
        out["director_handles"] = [{"t": 0.5, "angle": 0.0}]
    out["sections"] = _sections(p.get("sections", []), f"{where}.sections")
    out["cap_start"] = _number(p.get("cap_start", 1.0), f"{where}.cap_start")
    out["cap_end"] = _number(p.get("cap_end", 1.0), f"{where}.cap_end")
    out["depth"] = units.length(_number(p.get("depth", 0.0), f"{where}.depth"))
    return out


def _ellipsoid(p, where, units):
    center = _points([p.get("center")], f"{where}.center")[0]
    return {
        "type": ELLIPSOID,
        "center": units.point(center),
        "major": units.length(_number(p.get("major"), f"{where}.major")),
        "minor": units.length(_number(p.get("minor"), f"{where}.minor")),
        "angle": units.angle(_number(p.get("angle", 0.0), f"{where}.angle")),
        "tilt": _number(p.get("tilt", 0.0), f"{where}.tilt"),
        "depth": units.length(_number(p.get("depth", 0.0), f"{where}.depth")),
        "sheet": _choice(p.get("sheet", SHEETS[0]), SHEETS, f"{where}.sheet"),
    }


def _choice(value, choices, where):
    if value not in choices:
        _fail(where, "expected one of {}, got {!r}".format(", ".join(repr(c) for c in choices), value))
    return value


def _flag(value, where):
    if not isinstance(value, bool):
        _fail(where, f"expected true or false, got {value!r}")
    return value


def _ids(value, where, minimum):
    if not isinstance(value, list) or len(value) < minimum:
        _fail(where, f"expected a list of at least {minimum} primitive ids")
    return [_integer(v, f"{where}[{i}]") for i, v in enumerate(value)]


def _section_refs(value, where):
    if not isinstance(value, list) or len(value) < 2:
        _fail(where, "expected a list of at least 2 {primitive, t} cross-sections")
    out = []
    for i, s in enumerate(value):
        s = _object(s, f"{where}[{i}]")
        out.append({"primitive": _integer(s.get("primitive"), f"{where}[{i}].primitive"),
                    "t": _number(s.get("t", 0.0), f"{where}[{i}].t")})
    return out


def _annotation(a, where, units):
    a = _object(a, where)
    kind = a.get("type")
    if kind == CONNECTION:
        sides = []
        for key in ("first_side", "second_side"):
            side = a.get(key, "front")
            if side not in SIDES:
                _fail(f"{where}.{key}", f"expected 'front' or 'back', got {side!r}")
            sides.append(side)
        return {"type": kind, "first": _integer(a.get("first"), f"{where}.first"),
                "second": _integer(a.get("second"), f"{where}.second"),
                "curve": units.points(_points(a.get("curve"), f"{where}.curve")),
                "first_side": sides[0], "second_side": sides[1]}
    if kind == MIRROR:
        return {"type": kind, "sheet_owner": _integer(a.get("sheet_owner"), f"{where}.sheet_owner"),
                "primitive": _integer(a.get("primitive"), f"{where}.primitive"),
                "with_attached": _flag(a.get("with_attached", True), f"{where}.with_attached")}
    if kind == ALIGNMENT:
        return {"type": kind, "sheet_owner": _integer(a.get("sheet_owner"), f"{where}.sheet_owner"),
                "primitives": _ids(a.get("primitives"), f"{where}.primitives", 1)}
    if kind == SAME_LENGTH:
        return {"type": kind, "primitives": _ids(a.get("primitives"), f"{where}.primitives", 2)}
    if kind in (SAME_TILT, SAME_SCALE):
        return {"type": kind, "sections": _section_refs(a.get("sections"), f"{where}.sections")}
    _fail(f"{where}.type", f"expected one of {', '.join(ANNOTATION_TYPES)}, got {kind!r}")


def canonical(data, an=None):
    """The canonical dict of a parsed file (see the module doc). Raises SchemaError."""
    data = _object(data, "file")
    if data.get("format", FORMAT) != FORMAT:
        _fail("format", f"expected '{FORMAT}', got {data.get('format')!r}")
    if data.get("version", VERSION) != VERSION:
        _fail("version", f"this add-on reads version {VERSION}, got {data.get('version')!r}")
    units_name = data.get("units", "world")
    if units_name not in ("world", "pixels"):
        _fail("units", f"expected 'world' or 'pixels', got {units_name!r}")
    drawing = _drawing(data.get("drawing"))
    units = _Units(drawing, units_name == "pixels")
    primitives, seen = [], set()
    raw = data.get("primitives", [])
    if not isinstance(raw, list):
        _fail("primitives", "expected a list")
    for i, p in enumerate(raw):
        where = f"primitives[{i}]"
        p = _object(p, where)
        pid = _integer(p.get("id"), f"{where}.id")
        if pid in seen:
            _fail(f"{where}.id", f"id {pid} is used by two primitives")
        seen.add(pid)
        kind = p.get("type")
        if kind == CYLINDER:
            body = _cylinder(p, where, units, an, drawing)
        elif kind == ELLIPSOID:
            body = _ellipsoid(p, where, units)
        else:
            _fail(f"{where}.type", f"expected 'cylinder' or 'ellipsoid', got {kind!r}")
        name = p.get("name", f"{kind}_{pid}")
        if not isinstance(name, str):
            _fail(f"{where}.name", "expected a string")
        primitives.append({"id": pid, "name": name, **body})
    raw = data.get("annotations", [])
    if not isinstance(raw, list):
        _fail("annotations", "expected a list")
    annotations = [_annotation(a, f"annotations[{i}]", units) for i, a in enumerate(raw)]
    return {"format": FORMAT, "version": VERSION, "drawing": drawing,
            "primitives": primitives, "annotations": annotations}


def loads(text, an=None):
    try:
        data = json.loads(text)
    except RecursionError:
        raise SchemaError("not valid JSON for Depict: lists or objects are nested too deeply") from None
    except ValueError as error:  # JSONDecodeError, or an integer of more than 4300 digits
        raise SchemaError(f"not valid JSON: {error}") from None
    return canonical(data, an)


def check_primitive(p):
    """Raise SchemaError, naming the field, when the canonical primitive dict p
    (world units, as an operator builds it) has a field out of the format."""
    where = p.get("name") or p.get("type", "primitive")
    if p.get("type") == CYLINDER:
        _cylinder(p, where, _Units(None, False), None, None)
    elif p.get("type") == ELLIPSOID:
        _ellipsoid(p, where, _Units(None, False))
    else:
        _fail(f"{where}.type", f"expected 'cylinder' or 'ellipsoid', got {p.get('type')!r}")


def _flat(value):
    """True for a list of numbers or of lists of numbers (written on one line)."""
    def number(v):
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    return isinstance(value, list) and all(number(v) or (isinstance(v, list) and all(map(number, v)))
                                           for v in value)


def _write(value, indent, out):
    pad = "  " * indent
    if isinstance(value, dict):
        items = list(value.items())
        if not items:
            out.append("{}")
            return
        out.append("{\n")
        for i, (k, v) in enumerate(items):
            out.append(f"{pad}  {json.dumps(k)}: ")
            _write(v, indent + 1, out)
            out.append(",\n" if i + 1 < len(items) else "\n")
        out.append(pad + "}")
    elif isinstance(value, list) and value and not _flat(value):
        out.append("[\n")
        for i, v in enumerate(value):
            out.append(pad + "  ")
            _write(v, indent + 1, out)
            out.append(",\n" if i + 1 < len(value) else "\n")
        out.append(pad + "]")
    else:
        out.append(json.dumps(value))


def dumps(model):
    """The canonical dict as JSON text: keys in a fixed order, number lists on one line, floats
    written as the shortest text that reads back to the same double (exact round trip)."""
    out = []
    _write(model, 0, out)
    return "".join(out) + "\n"


def referenced_ids(annotation):
    """Primitive ids an annotation refers to, in order."""
    kind = annotation["type"]
    if kind == CONNECTION:
        return [annotation["first"], annotation["second"]]
    if kind == MIRROR:
        return [annotation["sheet_owner"], annotation["primitive"]]
    if kind == ALIGNMENT:
        return [annotation["sheet_owner"], *annotation["primitives"]]
    if kind == SAME_LENGTH:
        return list(annotation["primitives"])
    return [s["primitive"] for s in annotation["sections"]]


def missing_references(model):
    """{annotation index: message} for annotations naming a primitive the model lacks."""
    ids = {p["id"] for p in model["primitives"]}
    problems = {}
    for i, a in enumerate(model["annotations"]):
        missing = sorted(set(referenced_ids(a)) - ids)
        if missing:
            problems[i] = "{} annotation refers to deleted primitive{} {}".format(
                a["type"].replace("_", "-"), "s" if len(missing) > 1 else "",
                ", ".join(str(m) for m in missing))
    return problems


def describe(annotation):
    """Short human label: 'connection 1-2', 'mirror 3 across 1', ..."""
    kind = annotation["type"]
    ids = referenced_ids(annotation)
    if kind == MIRROR:
        alone = "" if annotation.get("with_attached", True) else " alone"
        return f"mirror {ids[1]}{alone} across {ids[0]}"
    if kind == ALIGNMENT:
        return "align {} on {}".format(", ".join(map(str, ids[1:])), ids[0])
    return "{} {}".format(kind.replace("_", "-"), "-".join(map(str, ids)))


# ---- canonical dict -> native model

def _native_primitive(an, p):
    prim = an.Primitive(id=p["id"])
    if p["type"] == CYLINDER:
        prim.kind = an.PrimitiveKind.GENERALIZED_CYLINDER
        spec = an.CylinderSpec()
        spec.spine = np.ascontiguousarray(p["spine"], dtype=np.float64).reshape(-1, 2)
        spec.scale_handles = [an.ScaleHandle(t=h["t"], scale=h["scale"]) for h in p["scale_handles"]]
        spec.tilt_handles = [an.TiltHandle(t=h["t"], angle=h["angle"]) for h in p["tilt_handles"]]
        spec.director_handles = [an.DirectorHandle(t=h["t"], angle=h["angle"]) for h in p["director_handles"]]
        sections = []
        for s in p["sections"]:
            if "points" in s:
                shape = an.normalize_cross_section(np.ascontiguousarray(s["points"], dtype=np.float64))
            else:
                shape = an.palette_cross_section(getattr(an.CrossSectionShape, s["shape"].upper()))
            sections.append(an.SectionKey(t=s["t"], shape=shape))
        spec.sections = sections
        spec.cap_start, spec.cap_end, spec.depth = p["cap_start"], p["cap_end"], p["depth"]
        prim.cylinder = spec
    else:
        prim.kind = an.PrimitiveKind.ELLIPSOID
        ellipse = an.Ellipse2(center=np.array(p["center"], dtype=np.float64), major=p["major"],
                              minor=p["minor"], angle=p["angle"])
        prim.ellipsoid = an.EllipsoidSpec(ellipse=ellipse, tilt=p["tilt"], depth=p["depth"])
        prim.ellipsoid.sheet = _SHEET_KINDS[p.get("sheet", SHEETS[0])](an)
    return prim


_SHEET_NAMES = {"PERPENDICULAR_TO_LONG_AXIS": "perpendicular", "THROUGH_LONG_AXIS": "long_axis"}
_SHEET_KINDS = {sheet: (lambda an, name=name: getattr(an.EllipsoidSheet, name)) for name, sheet in _SHEET_NAMES.items()}


def _refs(an, sections):
    return [an.CrossSectionRef(primitive=s["primitive"], t=s["t"]) for s in sections]


def to_native(an, model, skip=()):
    """an.Model of the canonical dict, leaving out the annotation indices in ``skip``."""
    native = an.Model()
    native.primitives = [_native_primitive(an, p) for p in model["primitives"]]
    groups = {k: [] for k in ANNOTATION_TYPES}
    for i, a in enumerate(model["annotations"]):
        if i in skip:
            continue
        kind = a["type"]
        if kind == CONNECTION:
            side = {"front": an.FaceSide.FRONT, "back": an.FaceSide.BACK}
            c = an.Connection(first=a["first"], second=a["second"],
                              first_side=side[a["first_side"]], second_side=side[a["second_side"]])
            c.curve = np.ascontiguousarray(a["curve"], dtype=np.float64).reshape(-1, 2)
            groups[kind].append(c)
        elif kind == MIRROR:
            groups[kind].append(an.Mirror(sheet_owner=a["sheet_owner"], primitive=a["primitive"],
                                          with_attached=a.get("with_attached", True)))
        elif kind == ALIGNMENT:
            groups[kind].append(an.Alignment(sheet_owner=a["sheet_owner"], primitives=list(a["primitives"])))
        elif kind == SAME_LENGTH:
            groups[kind].append(an.SameLength(primitives=list(a["primitives"])))
        elif kind == SAME_TILT:
            groups[kind].append(an.SameTilt(sections=_refs(an, a["sections"])))
        else:
            groups[kind].append(an.SameScale(sections=_refs(an, a["sections"])))
    ann = an.Annotations()
    ann.connections, ann.mirrors, ann.alignments = groups[CONNECTION], groups[MIRROR], groups[ALIGNMENT]
    ann.same_length, ann.same_tilt, ann.same_scale = groups[SAME_LENGTH], groups[SAME_TILT], groups[SAME_SCALE]
    native.annotations = ann
    return native


def cylinder_dict(spec, pid, name):
    """Canonical dict of a native CylinderSpec."""
    return {
        "id": pid, "name": name, "type": CYLINDER,
        "spine": spec.spine.tolist(),
        "scale_handles": [{"t": h.t, "scale": h.scale} for h in spec.scale_handles],
        "tilt_handles": [{"t": h.t, "angle": h.angle} for h in spec.tilt_handles],
        "director_handles": [{"t": h.t, "angle": h.angle} for h in spec.director_handles],
        "sections": [], "cap_start": spec.cap_start, "cap_end": spec.cap_end, "depth": spec.depth,
    }


def ellipsoid_dict(spec, pid, name):
    """Canonical dict of a native EllipsoidSpec."""
    e = spec.ellipse
    return {"id": pid, "name": name, "type": ELLIPSOID, "center": [float(e.center[0]), float(e.center[1])],
            "major": e.major, "minor": e.minor, "angle": e.angle, "tilt": spec.tilt, "depth": spec.depth,
            "sheet": _SHEET_NAMES[spec.sheet.name]}
