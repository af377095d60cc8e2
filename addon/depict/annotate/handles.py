# SPDX-License-Identifier: GPL-3.0-or-later
"""Handles of primitives (thesis §3.4.1): where they are, and what dragging one does.

No bpy: positions are world xy, primitives are canonical dicts (schema.py),
the native core ``an`` does every computation. The workspace tool and the
scripted ``depict.drag_handle`` both call ``drag`` with the primitive as it
was when the drag started and the current target, so a drag never drifts.

Handles of a cylinder:
  SCALE  index i, side +-1: the silhouette point spine(t_i) +- n s(t_i)
         (n the 2D left normal); dragging it moves that silhouette point,
         the opposite one stays and the spine follows (native
         drag_scale_handle).
  TILT   index i: the projection of the front-most point of the circular
         cross-section at t_i, spine(t_i) - T s(t_i) sin(tilt_i) (T the 2D
         tangent): on the spine at tilt 0; dragging it along the spine lifts
         the cross-section out of the image plane (native tilt_from_drag).
  CAP    end 0/1: the cap tip's projection; sets the protrusion.
  DIRECTOR index i: the projection of the symmetry director's tip,
         spine(t_i) + n s(t_i) cos(phi_i) (phi the director angle, 0 in the
         image plane); dragging it along n sets |phi| = acos((mouse - spine) . n / s),
         keeping phi's sign (the director turns toward the viewer for phi > 0).
  SPINE  anywhere on the spine (grab_t): peels it (native peel_spine).
An ellipsoid has MOVE (its centre c) and TILT, at the end of the minor
axis moved along the major direction u by -b sin(tilt), c + v b - u b sin(tilt)
(v = z x u, b the minor axis): the front-most point of its tilted circular
cross-section, on the outline at tilt 0, so it never hides MOVE. Its 2D
axes have handles too (thesis Fig. 3.12): MAJOR at c + u a sets the major
axis's length a and direction, MINOR at the other end of the minor axis,
c - v b, its length b (at most a).
"""

import math

import numpy as np

from . import schema

MAX_TILT = 1.4  # radians; the native default clamp of tilt_from_drag


def _spec(an, p):
    return schema._native_primitive(an, p)


def solved(an, p):
    """Native GeneralizedCylinder (cylinder) or Ellipsoid of a primitive dict."""
    prim = _spec(an, p)
    if p["type"] == schema.CYLINDER:
        return prim.cylinder, an.solve_cylinder(prim.cylinder)
    return prim.ellipsoid, an.solve_ellipsoid(prim.ellipsoid)


def frame2(spine, t):
    """2D point and unit tangent of the spine polyline at normalised arc length t."""
    P = np.asarray(spine, dtype=np.float64)
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    x = np.clip(t, 0.0, 1.0) * s[-1]
    i = int(np.clip(np.searchsorted(s, x, side="right") - 1, 0, len(seg) - 1))
    w = 0.0 if seg[i] == 0 else (x - s[i]) / seg[i]
    T = (P[i + 1] - P[i]) / max(seg[i], 1e-300)
    return P[i] + w * (P[i + 1] - P[i]), T


def positions(an, p, solution=None):
    """List of (kind, index, side, xy) for every handle of primitive dict p.

    solution: what solved(an, p) returns, when the caller already has it (the overlay solves each
    primitive once per redraw for the handles and the cross-sections alike).
    """
    out = []
    if p["type"] == schema.CYLINDER:
        spec, gc = solution if solution is not None else solved(an, p)
        for i, h in enumerate(p["scale_handles"]):
            c, T = frame2(p["spine"], h["t"])
            n = np.array([-T[1], T[0]])
            out.append(("SCALE", i, 1, c + n * h["scale"]))
            out.append(("SCALE", i, -1, c - n * h["scale"]))
        for i, h in enumerate(p["tilt_handles"]):
            c, T = frame2(p["spine"], h["t"])
            s = an.cylinder_scale_at(spec, h["t"])
            out.append(("TILT", i, 0, c - T * s * math.sin(an.cylinder_tilt_at(gc, h["t"]))))
        for i, h in enumerate(p["director_handles"]):
            c, T = frame2(p["spine"], h["t"])
            n = np.array([-T[1], T[0]])
            s = an.cylinder_scale_at(spec, h["t"])
            out.append(("DIRECTOR", i, 0, c + n * s * math.cos(h["angle"])))
        for end in (0, 1):
            tip = gc.spine[-1 if end else 0, :2]
            T = gc.tangent[-1 if end else 0][:2]  # projected 3D end tangent
            e = gc.cap_end if end else gc.cap_start  # protrusion, world units
            out.append(("CAP", end, 0, tip + (T if end else -T) * e))
    else:
        e = p
        c = np.array(e["center"], dtype=np.float64)
        u = np.array([math.cos(e["angle"]), math.sin(e["angle"])])
        out.append(("MOVE", 0, 0, c))
        v = np.array([-u[1], u[0]])
        out.append(("TILT", 0, 0, c + v * e["minor"] - u * e["minor"] * math.sin(e["tilt"])))
        out.append(("MAJOR", 0, 0, c + u * e["major"]))
        out.append(("MINOR", 0, 0, c - v * e["minor"]))
    return out


def pick(an, primitives, xy, radius):
    """(primitive index, kind, index, side, grab_t) of the handle nearest xy within radius.

    Handles come first in the order SCALE, TILT, CAP, DIRECTOR, MAJOR, MINOR, MOVE; then the spine
    of a cylinder (kind SPINE, grab_t its parameter). None if nothing is close.
    """
    xy = np.asarray(xy, dtype=np.float64)
    best = None
    rank = {"SCALE": 0, "TILT": 1, "CAP": 2, "DIRECTOR": 3, "MAJOR": 4, "MINOR": 5, "MOVE": 6}
    for pi, p in enumerate(primitives):
        for kind, index, side, pos in positions(an, p):
            d = float(np.linalg.norm(pos - xy))
            if d <= radius:
                key = (rank[kind], d)
                if best is None or key < best[0]:
                    best = (key, (pi, kind, index, side, 0.0))
    if best is not None:
        return best[1]
    for pi, p in enumerate(primitives):
        if p["type"] != schema.CYLINDER:
            continue
        hit = an.closest_point_on_polyline(np.ascontiguousarray(p["spine"], dtype=np.float64), xy)
        if hit["distance"] <= radius and (best is None or hit["distance"] < best[0]):
            best = (hit["distance"], (pi, "SPINE", 0, 0, float(hit["t"])))
    return None if best is None else best[1]


def section_at(an, primitives, xy, radius):
    """The cross-section under world xy: (primitive index, t, handle) or None.

    A handle within radius gives its own t (``handle`` = (kind, index) for SCALE, TILT and DIRECTOR, the
    ones a cylinder can add and remove); else the nearest spine within radius gives its closest point's
    t; else the ellipsoid whose outline covers xy (t = 0, its one cross-section).
    """
    hit = pick(an, primitives, xy, radius)
    if hit is not None:
        pi, kind, index, _side, grab_t = hit
        p = primitives[pi]
        if p["type"] != schema.CYLINDER:
            return pi, 0.0, None
        if kind == "SPINE":
            return pi, grab_t, None
        if kind == "CAP":
            return pi, float(index), None
        key = {"SCALE": "scale_handles", "TILT": "tilt_handles", "DIRECTOR": "director_handles"}[kind]
        return pi, p[key][index]["t"], (kind, index)
    for pi, p in enumerate(primitives):
        if p["type"] != schema.CYLINDER and inside(outline(an, p), xy)[0]:
            return pi, 0.0, None
    return None


def drag(an, p, kind, index, side, grab_t, target, symmetric=False):
    """The primitive dict after dragging handle (kind, index, side) to world xy target.

    p is the primitive as it was when the drag started; it is not changed.
    Raises AnnotateError (a ValueError) for a drag the core rejects (e.g. a
    peel that makes the spine cross itself).
    """
    target = np.asarray(target, dtype=np.float64)
    q = dict(p)
    if p["type"] == schema.CYLINDER:
        spec, gc = solved(an, p)
        if kind == "SCALE":
            new = an.drag_scale_handle(spec, index, side, target, symmetric)
            q["spine"] = new.spine.tolist()
            q["scale_handles"] = [{"t": h.t, "scale": h.scale} for h in new.scale_handles]
        elif kind == "TILT":
            angle = an.tilt_from_drag(gc, p["tilt_handles"][index]["t"], target, MAX_TILT)
            q["tilt_handles"] = [dict(h) for h in p["tilt_handles"]]
            q["tilt_handles"][index]["angle"] = float(angle)
        elif kind == "CAP":
            key = "cap_end" if index else "cap_start"
            q[key] = float(an.cap_protrusion_from_drag(gc, index, target))
        elif kind == "SPINE":
            new = an.peel_spine(spec, grab_t, target)
            q["spine"] = new.spine.tolist()
        elif kind == "DIRECTOR":
            h = p["director_handles"][index]
            c, T = frame2(p["spine"], h["t"])
            n = np.array([-T[1], T[0]])
            s = an.cylinder_scale_at(spec, h["t"])
            phi = math.acos(float(np.clip((target - c) @ n / s, -1.0, 1.0)))
            q["director_handles"] = [dict(d) for d in p["director_handles"]]
            q["director_handles"][index]["angle"] = -phi if h["angle"] < 0 else phi
        else:
            raise ValueError(f"a cylinder has no {kind} handle")
    else:
        if kind == "MOVE":
            q["center"] = [float(target[0]), float(target[1])]
        elif kind == "TILT":
            c = np.array(p["center"], dtype=np.float64)
            u = np.array([math.cos(p["angle"]), math.sin(p["angle"])])
            x = -float((target - c) @ u) / p["minor"]  # the handle's offset along u is -b sin(tilt)
            q["tilt"] = float(np.clip(math.asin(float(np.clip(x, -1.0, 1.0))), -MAX_TILT, MAX_TILT))
        elif kind == "MAJOR":
            d = target - np.array(p["center"], dtype=np.float64)
            q["major"] = max(float(np.linalg.norm(d)), p["minor"])
            if np.linalg.norm(d) > 0:
                q["angle"] = math.atan2(float(d[1]), float(d[0]))
        elif kind == "MINOR":
            d = target - np.array(p["center"], dtype=np.float64)
            v = np.array([-math.sin(p["angle"]), math.cos(p["angle"])])
            q["minor"] = float(np.clip(abs(float(d @ v)), 1e-6 * p["major"], p["major"]))
        else:
            raise ValueError(f"an ellipsoid has no {kind} handle")
    return q


def outline(an, p):
    """The 2D outline polygon (n, 2) of a primitive dict: what the interaction view shows."""
    if p["type"] == schema.CYLINDER:
        return an.cylinder_outline(solved(an, p)[1])
    ellipse = an.Ellipse2(center=np.array(p["center"], dtype=np.float64), major=p["major"], minor=p["minor"],
                          angle=p["angle"])
    return an.ellipse_points(ellipse, 64)


def inside(polygon, points):
    """Boolean per point (m, 2): inside the closed polygon (n, 2), even-odd rule."""
    Q = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    A = np.asarray(polygon, dtype=np.float64)
    B = np.roll(A, -1, axis=0)
    ay, by = A[None, :, 1], B[None, :, 1]
    qy = Q[:, None, 1]
    crosses = (ay > qy) != (by > qy)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = A[None, :, 0] + (qy - ay) * (B[None, :, 0] - A[None, :, 0]) / (by - ay)
    return (np.count_nonzero(crosses & (Q[:, None, 0] < x), axis=1) % 2) == 1


def primitives_under(an, primitives, points):
    """Ids of the primitives whose outline covers some of the points, most covered first."""
    counts = []
    for p in primitives:
        try:
            n = int(np.count_nonzero(inside(outline(an, p), points)))
        except ValueError:
            continue
        if n:
            counts.append((-n, p["id"]))
    return [pid for _n, pid in sorted(counts)]


_HANDLE_VALUES = {"SCALE": ("scale_handles", "scale"), "TILT": ("tilt_handles", "angle"),
                  "DIRECTOR": ("director_handles", "angle")}
ANGLE_HANDLES = {"TILT", "DIRECTOR"}  # their value is an angle (a cylinder's and an ellipsoid's TILT)


def handle_t(p, kind, index):
    """Where on the spine a cylinder's handle (kind, index) is (a cap: its end), or None."""
    if p["type"] != schema.CYLINDER:
        return None
    if kind in _HANDLE_VALUES:
        return float(p[_HANDLE_VALUES[kind][0]][index]["t"])
    return float(index) if kind == "CAP" else None


def has_value(p, kind):
    """True when handle ``kind`` of primitive dict p stands for a number (handle_value), not a point."""
    if p["type"] == schema.CYLINDER:
        return kind in _HANDLE_VALUES or kind == "CAP"
    return kind in {"TILT", "MAJOR", "MINOR"}


def handle_value(p, kind, index):
    """The number handle (kind, index) of primitive dict p stands for: a scale (world units), a tilt or
    director angle, an end cap's protrusion, an ellipsoid's axis or tilt; None for MOVE and SPINE, whose
    drag sets a point."""
    if p["type"] == schema.CYLINDER:
        if kind in _HANDLE_VALUES:
            key, name = _HANDLE_VALUES[kind]
            return float(p[key][index][name])
        return float(p["cap_end" if index else "cap_start"]) if kind == "CAP" else None
    key = {"TILT": "tilt", "MAJOR": "major", "MINOR": "minor"}.get(kind)
    return None if key is None else float(p[key])


def with_value(p, kind, index, value):
    """A copy of primitive dict p with handle (kind, index) set to value (handle_value's number), in the
    ranges a drag keeps: tilts within MAX_TILT, an ellipsoid's minor axis at most its major one."""
    q = dict(p)
    value = float(value)
    if kind == "TILT":
        value = float(np.clip(value, -MAX_TILT, MAX_TILT))
    if p["type"] == schema.CYLINDER:
        if kind in _HANDLE_VALUES:
            key, name = _HANDLE_VALUES[kind]
            q[key] = [dict(h, **{name: value}) if i == index else dict(h) for i, h in enumerate(p[key])]
        elif kind == "CAP":
            q["cap_end" if index else "cap_start"] = value
        else:
            raise ValueError(f"a cylinder's {kind} handle has no value")
    elif kind == "TILT":
        q["tilt"] = value
    elif kind == "MAJOR":
        q["major"] = max(value, p["minor"])
    elif kind == "MINOR":
        q["minor"] = min(value, p["major"])
    else:
        raise ValueError(f"an ellipsoid's {kind} handle has no value")
    return q


def nearest_cylinder(an, primitives, stroke):
    """The cylinder dict whose spine is nearest either end of the stroke (n, 2), or None."""
    cylinders = [p for p in primitives if p["type"] == schema.CYLINDER]
    if not cylinders or len(stroke) < 1:
        return None

    def distance(p):
        spine = np.ascontiguousarray(p["spine"], dtype=np.float64)
        return min(an.closest_point_on_polyline(spine, q)["distance"] for q in (stroke[0], stroke[-1]))

    return min(cylinders, key=distance)
