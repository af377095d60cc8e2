# SPDX-License-Identifier: GPL-3.0-or-later
"""Pure NumPy helpers of direct texture placement (thesis ch. 1): no bpy and
no imports from the rest of the add-on, so plain pytest loads this file on
its own (tests/addon/test_texture_arrays.py).

Coordinates. Blender UVs (u, v) put the image on [0, 1]^2 whatever its
shape. The native deformation session instead works in *image units*,
X = (aspect * u, v) with aspect = width / height, where the image is an
aspect x 1 rectangle and a similarity of X is a similarity of the picture:
plastic rest metrics and two-point placements are then isotropic (a
non-square image is not squashed).

Surface points are (face, barycentric) with ``face`` a row of the mesh's
triangle array F (Blender's loop triangles) and three weights of its
corners, as the native core takes them.
"""

import math

import numpy as np

# UV given to the loops of polygons outside a texture's patch: far outside
# the image, so a clipped (CLIP extension) image is transparent there and
# no texel filter reaches into the image.
OUTSIDE_UV = (-8.0, -8.0)


def to_image_units(uv, aspect):
    """(n, 2) Blender UVs -> image units (aspect * u, v), float64 C-contiguous."""
    X = np.array(uv, dtype=np.float64, order="C", copy=True).reshape(-1, 2)
    X[:, 0] *= aspect
    return X


def from_image_units(X, aspect):
    """(n, 2) image units -> Blender UVs."""
    uv = np.array(X, dtype=np.float64, order="C", copy=True).reshape(-1, 2)
    uv[:, 0] /= aspect
    return uv


class Similarity:
    """z -> a z + b on the complex plane of image units (x + iy): rotation
    arg(a), uniform scale |a|, translation b."""

    __slots__ = ("a", "b")

    def __init__(self, a=1.0 + 0.0j, b=0.0j):
        a, b = complex(a), complex(b)
        if not (math.isfinite(a.real) and math.isfinite(a.imag) and math.isfinite(b.real)
                and math.isfinite(b.imag)) or abs(a) < 1e-12:
            raise ValueError(f"not a similarity: a = {a}, b = {b}")
        self.a, self.b = a, b

    def __repr__(self):
        return f"Similarity(a={self.a!r}, b={self.b!r})"

    @classmethod
    def two_points(cls, p1, p2, q1, q2):
        """The unique similarity with p1 -> q1 and p2 -> q2 (thesis Fig. 1.3)."""
        p1, p2, q1, q2 = (complex(*np.asarray(p, dtype=np.float64)) for p in (p1, p2, q1, q2))
        scale = max(abs(p1), abs(p2), 1.0)
        if abs(p2 - p1) < 1e-12 * scale:
            raise ValueError("the two surface points show the same texture point")
        if abs(q2 - q1) < 1e-12 * max(abs(q1), abs(q2), 1.0):
            raise ValueError("the two texture points coincide")
        a = (q2 - q1) / (p2 - p1)
        return cls(a, q1 - a * p1)

    @classmethod
    def translation(cls, offset):
        return cls(1.0, complex(*np.asarray(offset, dtype=np.float64)))

    @classmethod
    def about(cls, pivot, a):
        """z -> pivot + a (z - pivot)."""
        c = complex(*np.asarray(pivot, dtype=np.float64))
        return cls(a, c - a * c)

    def then(self, other):
        """other(self(z))."""
        return Similarity(other.a * self.a, other.a * self.b + other.b)

    def inverse(self):
        return Similarity(1.0 / self.a, -self.b / self.a)

    @property
    def scale(self):
        return abs(self.a)

    @property
    def rotation(self):
        return math.atan2(self.a.imag, self.a.real)

    def apply(self, X):
        """Points (n, 2) or (2,) in image units."""
        X = np.asarray(X, dtype=np.float64)
        z = X[..., 0] + 1j * X[..., 1]
        w = self.a * z + self.b
        return np.ascontiguousarray(np.stack([w.real, w.imag], axis=-1))

    def apply_linear(self, D):
        """Displacements or bending vectors (n, 2): the linear part only."""
        D = np.asarray(D, dtype=np.float64)
        z = D[..., 0] + 1j * D[..., 1]
        w = self.a * z
        return np.ascontiguousarray(np.stack([w.real, w.imag], axis=-1))


def image_motion(translate=(0.0, 0.0), rotate=0.0, scale=1.0, pivot=(0.5, 0.5), aspect=1.0):
    """The coordinate change that moves the image ON THE SURFACE: by
    ``translate`` (Blender UV units, the image's own axes), then rotated
    counter-clockwise by ``rotate`` radians and grown by ``scale`` about the
    texture point ``pivot`` (UV), which stays where it is.

    Texture coordinates change by the inverse motion: the texture point
    that showed at a surface point moves by +translate, so the surface point
    now shows the texture point translate behind it.
    """
    if not (scale > 0.0 and math.isfinite(scale)):
        raise ValueError(f"scale must be positive, got {scale}")
    offset = to_image_units(np.asarray(translate, dtype=np.float64).reshape(1, 2), aspect)[0]
    centre = to_image_units(np.asarray(pivot, dtype=np.float64).reshape(1, 2), aspect)[0] + offset
    motion = Similarity.translation(offset).then(Similarity.about(centre, scale * complex(math.cos(rotate),
                                                                                          math.sin(rotate))))
    return motion.inverse()


def polygon_closure(faces, triangle_polygons):
    """Every triangle of the polygons that ``faces`` (triangle rows) touch,
    ascending int32: a patch of whole polygons, so one UV per loop holds."""
    triangle_polygons = np.asarray(triangle_polygons)
    polygons = np.unique(triangle_polygons[np.asarray(faces, dtype=np.int64)])
    return np.flatnonzero(np.isin(triangle_polygons, polygons)).astype(np.int32)


def patch_loops(loop_vertex, loop_inside, patch_vertices):
    """Indices of the loops of patch polygons and their vertices' rows in
    the patch (``patch_vertices``: sorted mesh vertex ids): (loops, rows)."""
    loops = np.flatnonzero(loop_inside)
    return loops, np.searchsorted(patch_vertices, loop_vertex[loops])


def loop_uvs(loop_vertex, loop_inside, patch_vertices, uv, loops=None, out=None):
    """Per-loop UVs of one texture: loops of patch polygons (``loop_inside``)
    take their vertex's UV (``uv`` is (#PV, 2) over the sorted mesh vertex ids
    ``patch_vertices``); every other loop gets OUTSIDE_UV. float32 (loops, 2).
    ``loops``: patch_loops() of the same arrays, precomputed (the gather is
    then all that is left per call). ``out``: a float32 (loops, 2) buffer a
    previous call returned, whose loops outside the patch still hold
    OUTSIDE_UV: only the patch loops are written (a drag's per-move cost)."""
    index, rows = loops if loops is not None else patch_loops(loop_vertex, loop_inside, patch_vertices)
    if out is None:
        out = np.empty((loop_vertex.size, 2), dtype=np.float32)
        out[:] = OUTSIDE_UV
    values = np.take(np.asarray(uv, dtype=np.float32), rows, axis=0)
    # One 8-byte element per loop (u, v as complex64): a 1-D put is ~7x faster than 2-D fancy indexing.
    np.put(out.view(np.complex64).ravel(), index, values.view(np.complex64).ravel())
    return out


def segment_distances(P, A, B):
    """Distance of each point P (n, 3) to the nearest of the segments A[k]-B[k]
    (k, 3); a segment may be a point (A[k] == B[k]). (n,) float64."""
    P = np.asarray(P, dtype=np.float64)
    A = np.asarray(A, dtype=np.float64).reshape(-1, 3)
    B = np.asarray(B, dtype=np.float64).reshape(-1, 3)
    best = np.full(P.shape[0], np.inf)
    D = B - A
    length2 = np.einsum("ij,ij->i", D, D)
    for start in range(0, A.shape[0], 64):  # blocks of segments bound the memory
        a, d, l2 = A[start:start + 64], D[start:start + 64], length2[start:start + 64]
        rel = P[:, None, :] - a[None, :, :]
        t = np.where(l2 > 0.0, np.einsum("nkj,kj->nk", rel, d) / np.where(l2 > 0.0, l2, 1.0), 0.0)
        t = np.clip(t, 0.0, 1.0)
        closest = rel - t[..., None] * d[None, :, :]
        best = np.minimum(best, np.sqrt(np.einsum("nkj,nkj->nk", closest, closest)).min(axis=1))
    return best


def stroke_faces(V, F, candidates, stroke, radius):
    """Faces (rows of F among ``candidates``) that a brush of ``radius``
    sweeping the polyline ``stroke`` (k, 3) crosses: those with a corner
    closer than radius to the stroke. Ascending int32."""
    candidates = np.asarray(candidates, dtype=np.int64)
    stroke = np.asarray(stroke, dtype=np.float64).reshape(-1, 3)
    if candidates.size == 0 or stroke.shape[0] == 0 or radius <= 0.0:
        return np.zeros(0, dtype=np.int32)
    A = stroke if stroke.shape[0] == 1 else stroke[:-1]
    B = stroke if stroke.shape[0] == 1 else stroke[1:]
    corners = np.asarray(F)[candidates]
    used = np.unique(corners)
    near = np.zeros(np.asarray(V).shape[0], dtype=bool)
    near[used] = segment_distances(np.asarray(V)[used], A, B) < radius
    return np.sort(candidates[near[corners].any(axis=1)]).astype(np.int32)


def distance_plane(V, centre):
    """Pseudo screen positions (n, 2) = (|V - centre|, 0): the radius
    widget's ring faces for a sphere of a given radius around ``centre``
    (mesh units) come out of the same screen-circle test."""
    d = np.linalg.norm(np.asarray(V, dtype=np.float64) - np.asarray(centre, dtype=np.float64), axis=1)
    return np.ascontiguousarray(np.column_stack([d, np.zeros_like(d)]))


def tangent_frame(corners):
    """The triangle corners (3, 3) in an orthonormal frame of its own plane
    (3, 2), corner 0 at the origin: distances are mesh units, and the frame
    is counter-clockwise seen from the triangle's front."""
    P = np.asarray(corners, dtype=np.float64)
    e1 = P[1] - P[0]
    n = np.cross(e1, P[2] - P[0])
    length, area2 = np.linalg.norm(e1), np.linalg.norm(n)
    if length < 1e-300 or area2 < 1e-300:
        raise ValueError("the triangle is degenerate")
    e1 /= length
    e2 = np.cross(n / area2, e1)
    R = P - P[0]
    return np.ascontiguousarray(np.column_stack([R @ e1, R @ e2]))


def corner_point(F, faces, vertex):
    """A surface point (face, barycentric) AT mesh vertex ``vertex``: the
    first of ``faces`` (rows of F) that has it as a corner."""
    F = np.asarray(F)
    faces = np.asarray(faces)
    rows = faces[(F[faces] == vertex).any(axis=1)]
    if rows.size == 0:
        raise ValueError(f"vertex {vertex} is not a corner of these faces")
    face = int(rows[0])
    w = (F[face] == vertex).astype(np.float64)
    return face, w
