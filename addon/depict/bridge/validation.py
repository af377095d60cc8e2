# SPDX-License-Identifier: GPL-3.0-or-later
"""What every tool checks before it computes on a Blender mesh, and how it says what is wrong.

The native core validates the arrays it gets (``MeshError`` naming a
triangle or a row of V); the user sees polygons and vertices as Blender
numbers them (Edit Mode's statistics and indices overlay, the
Spreadsheet). ``describe`` turns a native message into those terms: the
polygon a triangle comes from, the vertex before compaction, the Blender
edge between two vertices, and what to do about it in Blender's menus.
``check_geometry`` adds what the native core does not refuse but cannot
compute well with: coordinates near float32's limits or precision floor,
and an inside-out (inward-facing) closed mesh; it returns a warning when an
open one with a few holes looks inside out. ``validate`` does both for the
arrays a tool is about to use.
"""

import re

import numpy as np

from . import mesh as bridge_mesh
from . import triangles

# The range of sizes (bounding-box diagonal) and coordinates Depict
# computes with reliably. Blender keeps float32 positions: 7 significant
# digits, so a mesh smaller than a millionth of its distance to the origin
# has only a few hundred distinct positions across it.
SMALLEST_SIZE = 1e-4
LARGEST_COORDINATE = 1e6
SMALLEST_RELATIVE_SIZE = 1e-5
# A closed mesh is inside out when its signed volume is below minus this
# fraction of its diagonal cubed (a double-sided sheet encloses about 0).
INSIDE_OUT_VOLUME = 1e-6

# An open mesh is judged only when its holes, closed by fans, are at most this
# share of its area (a scan with a few holes; not a sheet or a bowl, whose
# inside may be meant), and inward when that closed volume is below minus
# INWARD_OPEN_VOLUME of its diagonal cubed.
MOST_HOLE_SHARE = 0.25
INWARD_OPEN_VOLUME = 1e-3

RECALCULATE_OUTSIDE = ("In Edit Mode, select all (A) and apply Mesh > Normals > Recalculate Outside "
                       "(Shift+N)")
MERGE_BY_DISTANCE = "In Edit Mode, select all (A) and apply Mesh > Clean Up > Merge by Distance"
SELECT_NON_MANIFOLD = "Select it in Edit Mode with Select > Select All by Trait > Non Manifold"


class MeshProblem(ValueError):
    """A mesh a tool cannot use; the message names Blender's elements and the fix."""


def _numbers(text):
    return [int(x) for x in re.findall(r"-?\d+", text)]


def _polygon(tris, face):
    if tris is not None and 0 <= face < len(tris.triangle_polygons):
        return int(tris.triangle_polygons[face])
    return face


def _vertex(used, v):
    return int(used[v]) if used is not None and 0 <= v < len(used) else v


def _polygon_list(polygons):
    polygons = [str(p) for p in sorted(set(polygons))]
    if len(polygons) == 1:
        return "polygon " + polygons[0]
    return "polygons " + ", ".join(polygons[:-1]) + " and " + polygons[-1]


def edge_index(mesh, a, b):
    """Blender's index of the edge between vertices a and b, or None."""
    if mesh is None:
        return None
    E = np.empty(len(mesh.edges) * 2, dtype=np.int64)
    mesh.edges.foreach_get("vertices", E)
    E = E.reshape(-1, 2)
    hit = np.flatnonzero(((E[:, 0] == a) & (E[:, 1] == b)) | ((E[:, 0] == b) & (E[:, 1] == a)))
    return int(hit[0]) if hit.size else None


def _edge_words(mesh, a, b):
    e = edge_index(mesh, a, b)
    between = f"vertices {a} and {b}"
    return f"edge {e} ({between})" if e is not None else f"the edge between {between}"


def describe(error, mesh=None, tris=None, used=None):
    """A native MeshError's message in Blender's terms, with what to do.

    ``tris`` is the bridge's TriangleArrays the failing arrays came from
    (its faces, in the same order), ``used`` the vertex map of
    triangles.compact() when the arrays were compacted.
    """
    text = str(error).removeprefix("invalid mesh: ")
    name = f"'{mesh.name}'" if mesh is not None else "The mesh"
    if "non-finite coordinate" in text:
        v = _vertex(used, _numbers(text)[0])
        return (f"Vertex {v} of {name} has a coordinate that is not a number or infinite. "
                f"Find it in the Spreadsheet (row {v}) and move it to a finite position, or delete it.")
    if "is repeated" in text:
        face, v = _numbers(text)[:2]
        return (f"Polygon {_polygon(tris, face)} of {name} uses vertex {_vertex(used, v)} twice. "
                f"{MERGE_BY_DISTANCE}.")
    if "zero area" in text:
        polygon = _polygon(tris, _numbers(text)[0])
        return (f"Polygon {polygon} of {name} has no area: its corners lie on one line or one point. "
                f"Select it with Select > Select All by Trait > Faces by Sides or in the Spreadsheet, "
                f"or clean up the whole mesh: {MERGE_BY_DISTANCE}, then Mesh > Clean Up > Degenerate Dissolve.")
    if "inconsistent orientation" in text:
        f0, f1, a, b = _numbers(text)[:4]
        polygons = {_polygon(tris, f0), _polygon(tris, f1)}
        edge = _edge_words(mesh, _vertex(used, a), _vertex(used, b))
        if len(polygons) == 1:
            return (f"Polygon {polygons.pop()} of {name} folds over itself at {edge}. "
                    f"Dissolve or triangulate it (Face > Triangulate Faces) and move its corners apart.")
        return (f"{_polygon_list(polygons).capitalize()} of {name} face opposite ways across {edge}: "
                f"the normals are inconsistent. {RECALCULATE_OUTSIDE}.")
    if "non-manifold edge" in text:
        numbers = _numbers(text)
        a, b, count = numbers[:3]
        edge = _edge_words(mesh, _vertex(used, a), _vertex(used, b))
        polygons = [_polygon(tris, f) for f in numbers[3:]]
        return (f"{edge[0].upper() + edge[1:]} of {name} is shared by {count} faces ({_polygon_list(polygons)}); "
                f"an edge may border two faces at most. {SELECT_NON_MANIFOLD}, then delete or separate "
                f"(P) the extra faces.")
    if "non-manifold vertex" in text:
        v, fans = _numbers(text)[:2]
        return (f"Vertex {_vertex(used, v)} of {name} joins {fans} groups of faces that touch only there "
                f"(a bowtie). {SELECT_NON_MANIFOLD} (Vertices), then split it with Vertex > Rip Vertices "
                f"(V) or fill the gap between the groups.")
    if "no faces" in text or "no vertices" in text:
        return f"{name} has no faces."
    return f"{name} cannot be used: {text}."


def check_geometry(V, F, mesh=None, closed=None, orientation=True):
    """Raise MeshProblem for coordinates outside what Depict computes with
    reliably, or for a closed mesh whose faces point inward. Returns a
    warning (or None) for an open mesh that is closed but for a few holes
    and whose faces point inward: its inside may be meant, so it is not
    refused.

    V, F are the arrays a tool will use (valid indices); ``closed`` (bool)
    says whether every edge borders two faces, None to ask ``mesh`` (no
    orientation check without either). ``orientation=False`` checks the
    scale only (V in world coordinates, where a mirror turns faces inward).
    """
    name = f"'{mesh.name}'" if mesh is not None else "The mesh"
    referenced = np.zeros(len(V), dtype=bool)
    referenced[F.ravel()] = True
    P = V[referenced]
    if P.size == 0 or not np.isfinite(P).all():
        return None  # nothing to measure, or NaN/inf: native validation names the vertex
    low, high = P.min(axis=0), P.max(axis=0)
    size = float(np.linalg.norm(high - low))
    reach = float(np.abs(P).max())
    fix = ("Scale it in Edit Mode (select all, S) to between a millimetre and a kilometre, "
           "or change the scene's Unit Scale and model in other units")
    if not (reach <= LARGEST_COORDINATE):
        raise MeshProblem(f"{name} has coordinates as large as {reach:.3g}: Depict computes reliably only "
                          f"up to {LARGEST_COORDINATE:.0e}. {fix}.")
    if not (size >= SMALLEST_SIZE):
        raise MeshProblem(f"{name} measures only {size:.3g} across: Depict needs at least {SMALLEST_SIZE:.0e}. "
                          f"{fix}.")
    if size < SMALLEST_RELATIVE_SIZE * reach:
        raise MeshProblem(f"{name} measures {size:.3g} across but lies {reach:.3g} from its origin, too far for "
                          f"its coordinates' precision. Use Object > Set Origin > Origin to Geometry, "
                          f"then move the object back.")
    if not orientation or (closed is None and mesh is None):
        return None
    if closed is None:
        closed = is_closed(mesh)
    if closed:
        if triangles.signed_volume(V, F) < -INSIDE_OUT_VOLUME * size ** 3:
            raise MeshProblem(f"{name} is inside out: its faces point into the solid instead of out of it. "
                              f"{RECALCULATE_OUTSIDE}.")
        return None
    volume, holes = triangles.capped_volume(V, F)
    if holes > MOST_HOLE_SHARE or not volume < -INWARD_OPEN_VOLUME * size ** 3:
        return None
    return (f"{name} looks inside out: with its holes closed, its faces point into the solid, so strokes "
            f"and shading see its inside. If that is not meant, {RECALCULATE_OUTSIDE[0].lower()}"
            f"{RECALCULATE_OUTSIDE[1:]}")


def is_closed(mesh):
    """True when every edge of the mesh that borders a face borders exactly two
    (loose edges aside); O(#loops), from Blender's own edge of every loop."""
    loop_edges = bridge_mesh.loop_edges(mesh)
    counts = np.bincount(loop_edges, minlength=len(mesh.edges))
    return bool(loop_edges.size) and bool(np.all(counts[counts > 0] == 2))


def validate(core, V, F, mesh=None, tris=None, used=None):
    """The shared check before a tool computes on (V, F): native validation
    (validate_mesh: a manifold, consistently wound triangle mesh with finite
    vertices and no zero-area face), then check_geometry. Raises
    MeshProblem in Blender's terms; see describe() for ``tris`` and ``used``.
    Returns check_geometry's warning."""
    warning = check_geometry(V, F, mesh)  # first: overflowing coordinates make every face "zero area"
    try:
        core.validate_mesh(V, F)
    except core.MeshError as error:
        raise MeshProblem(describe(error, mesh, tris, used)) from None
    return warning
