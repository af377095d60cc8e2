# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate tool's overlay (thesis §3.4.1): spines, tilt ellipses, ellipsoid outlines, handles,
symmetry sheets, connection curves and the same-length / tilt / scale marks, in the model frame (the
drawing plane is its z = 0), drawn with utils/draw.py while the tool is active."""

import bpy
import numpy as np

from ... import native
from ...utils import draw
from .. import handles, model, schema
from . import viewport

COLORS = {
    "spine": (0.1, 0.8, 1.0, 1.0),
    "SCALE": (1.0, 0.85, 0.1, 1.0),
    "TILT": (1.0, 0.3, 0.9, 1.0),
    "CAP": (0.3, 1.0, 0.4, 1.0),
    "DIRECTOR": (0.6, 0.2, 1.0, 1.0),
    "MOVE": (1.0, 1.0, 1.0, 1.0),
    "MAJOR": (0.3, 0.7, 1.0, 1.0),  # an ellipsoid's 2D axes (Fig. 3.12)
    "MINOR": (0.3, 0.7, 1.0, 1.0),
    "stroke": (1.0, 0.5, 0.1, 1.0),
    "ellipse": (1.0, 0.3, 0.9, 0.8),
    "annotation": (1.0, 1.0, 1.0, 0.9),
    "sheet": (0.6, 0.2, 1.0, 1.0),
    "canvas": (0.0, 0.0, 0.0, 0.45),  # the cross-section canvas's backdrop (sections.py)
    "failed": (1.0, 0.15, 0.1, 1.0),  # a refused connection's curve and the nearest point of the overlap
}


def lines(points, closed=False):
    """LINES vertex pairs (3D, z = 0) of a polyline (n, 2)."""
    P = np.asarray(points, dtype=np.float32).reshape(-1, 2)
    if closed:
        P = np.vstack([P, P[:1]])
    P3 = np.hstack([P, np.zeros((len(P), 1), dtype=np.float32)])
    return np.repeat(P3, 2, axis=0)[1:-1].tolist()


def lines3(points):
    """LINES vertex pairs of a 3D polyline (n, 3)."""
    P = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    return np.repeat(P, 2, axis=0)[1:-1].tolist()


def sheet_curves(scene, segments):
    """The symmetry sheets' intersection curves with the cylinders' surfaces (§3.4.1, purple): the mesh
    vertices that leave each spine sample along +d and -d (surface.h's ring layout), in 3D."""
    s = model.settings(scene)
    samples = {p.id: len(p["spine"]) // 2 for p in s.primitives if p.kind == 'CYLINDER'}
    out = []
    for obj in model.part_objects(scene).values():
        S = samples.get(obj.get(model.PRIMITIVE_KEY))
        mesh = obj.data
        if S is None or len(mesh.vertices) < S * segments:
            continue
        V = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", V)
        rings = V.reshape(-1, 3)[:S * segments].reshape(S, segments, 3)
        M = np.array(obj.matrix_world, dtype=np.float64)
        for k in (0, segments // 2):  # drawn in the model frame, as the rest of the overlay
            out.extend(lines3(model.to_model(scene, rings[:, k] @ M[:3, :3].T + M[:3, 3])))
    return out


def squares(centers, half):
    """TRIS (3D, z = 0) of squares of half-size `half` around each centre (n, 2)."""
    T = draw.squares(centers, half)
    return np.hstack([T, np.zeros((len(T), 1))]).tolist()


def _ticks(p, count, half, t=0.5, style="length"):
    """Geometry-textbook marks: `count` short strokes at parameter t of a primitive (its centre for an
    ellipsoid): across the axis for equal lengths, small arcs for equal tilts (equal angles), and
    double-headed bars along the cross-section for equal scales."""
    if p["type"] == schema.CYLINDER:
        c, T = handles.frame2(p["spine"], t)
    else:
        c = np.array(p["center"], dtype=np.float64)
        T = np.array([np.cos(p["angle"]), np.sin(p["angle"])])
    n = np.array([-T[1], T[0]])
    out = []
    for k in range(count):
        m = c + T * (k - (count - 1) / 2) * half
        if style == "tilt":
            r = (2.0 + k) * half
            a = np.linspace(-0.6, 0.6, 9)
            out.extend(lines(c + r * (np.cos(a)[:, None] * T + np.sin(a)[:, None] * n)))
        elif style == "scale":
            out.extend(lines([m - n * 3 * half, m + n * 3 * half]))
            out.extend(lines([m + n * 3 * half - T * 0.5 * half, m + n * 3 * half + T * 0.5 * half]))
            out.extend(lines([m - n * 3 * half - T * 0.5 * half, m - n * 3 * half + T * 0.5 * half]))
        else:
            out.extend(lines([m - n * 2 * half, m + n * 2 * half]))
    return out


def overlay_geometry(an, primitives, handle_half, annotations=()):
    """{colour name: (LINES list, TRIS list)}: spines, tilt ellipses, ellipsoid outlines, handles,
    connection curves and the same-length / tilt / scale marks (k marks for the k-th set of a kind)."""
    out = {k: ([], []) for k in COLORS}
    by_id = {p["id"]: p for p in primitives}
    lengths, counts = 0, {}
    for a in annotations:
        if a["type"] == schema.CONNECTION:
            curve = np.asarray(a["curve"], dtype=np.float64)
            if len(curve) > 1:
                out["annotation"][0].extend(lines(curve))
            out["annotation"][1].extend(squares(curve[:1], handle_half * 0.6))
        elif a["type"] == schema.SAME_LENGTH:
            lengths += 1
            for pid in a["primitives"]:
                if pid in by_id:
                    out["annotation"][0].extend(_ticks(by_id[pid], lengths, handle_half))
        elif a["type"] in (schema.SAME_TILT, schema.SAME_SCALE):
            style = "tilt" if a["type"] == schema.SAME_TILT else "scale"
            counts[style] = counts.get(style, 0) + 1
            for ref in a["sections"]:
                if ref["primitive"] in by_id:
                    out["annotation"][0].extend(
                        _ticks(by_id[ref["primitive"]], counts[style], handle_half, ref["t"], style))
    for p in primitives:
        try:
            solution = handles.solved(an, p)  # once per primitive and redraw
            if p["type"] == schema.CYLINDER:
                out["spine"][0].extend(lines(p["spine"]))
                for h in p["tilt_handles"]:
                    # What the tilt handle shows: the cross-section's projection.
                    out["ellipse"][0].extend(
                        lines(an.cross_section_projection(solution[1], h["t"], 48), closed=True))
            else:
                e = p
                ellipse = an.Ellipse2(center=np.array(e["center"]), major=e["major"], minor=e["minor"],
                                      angle=e["angle"])
                out["spine"][0].extend(lines(an.ellipse_points(ellipse, 64), closed=True))
                section = an.ellipsoid_cross_section(solution[1], 48)[:, :2]
                out["ellipse"][0].extend(lines(section, closed=True))
            for kind, _i, _s, pos in handles.positions(an, p, solution):
                out[kind][1].extend(squares(pos, handle_half))
        except ValueError:
            continue  # an invalid primitive draws nothing; the panel shows the build status
    return out


def failed_connection(s, handle_half):
    """(LINES, TRIS) of the last refused connection (annotate.api.connection_problem): its curve, a square on
    each of its points and a larger one on the overlap's nearest point."""
    curve = np.asarray(s.get("_failed_curve", []), dtype=np.float64).reshape(-1, 2)
    near = np.asarray(s.get("_failed_near", []), dtype=np.float64).reshape(-1, 2)
    curve_lines = lines(curve) if len(curve) > 1 else []
    return curve_lines, squares(curve, handle_half * 0.6) + squares(near, handle_half * 1.5)


def draw_geometry(geometry, region, scene=None):
    """Draw {colour name: (LINES list, TRIS list)}, given in the model frame (the drawing plane is its z = 0)."""
    frame = model.world_matrix(scene if scene is not None else bpy.context.scene)
    draw.world_lines_and_triangles([(COLORS[name], *pair) for name, pair in geometry.items()], region, frame)


def draw_overlay():
    """The draw handler of the Annotate tool's overlay: it draws while the tool is active."""
    context = bpy.context
    if not viewport.tool_active(context) or context.region is None or context.region_data is None:
        return
    core = native.load()
    if core is None:
        return
    region, rv3d = context.region, context.region_data
    scale = viewport.world_per_pixel(region, rv3d, (region.width / 2, region.height / 2))
    if scale is None:
        return
    s = model.settings(context.scene)
    primitives = model.placed_primitives(context.scene)
    annotations = [model.annotation_dict(a) for a in s.annotations]
    geometry = overlay_geometry(core.annotate, primitives, viewport.HANDLE_SIZE_PX * scale, annotations)
    geometry["sheet"] = (sheet_curves(context.scene, model.builder(core.annotate, context.scene).options.segments), [])
    geometry["failed"] = failed_connection(s, viewport.HANDLE_SIZE_PX * scale)
    draw_geometry(geometry, region)
