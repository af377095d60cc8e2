# SPDX-License-Identifier: GPL-3.0-or-later
"""The viewport tools' pure logic (no bpy): how mouse motion in region
pixels becomes a texture motion (the Place tool's G/R/S), the radius
control (F), typed numbers, and which triangles a screen-space brush
crosses. Headless tests: tests/blender/test_texture_tools_motion.py.

Units: region pixels for the mouse, Blender UVs for texture points (the
session API's), image units only inside ``image_motion`` (arrays.py).
"""

import math

import numpy as np

from .. import arrays

MODES = ('TRANSLATE', 'ROTATE', 'SCALE')
MIN_PIVOT_DISTANCE = 4.0   # pixels: closer to the pivot, R and S would jump


def screen_to_uv_jacobian(screen_triangle, uv_triangle):
    """The 2x2 linear map J with uv - uv0 = J (xy - xy0) on one triangle
    (its corners in region pixels (3, 2) and in UV (3, 2)); raises
    ValueError if the triangle is seen edge-on."""
    S = np.asarray(screen_triangle, dtype=np.float64)
    U = np.asarray(uv_triangle, dtype=np.float64)
    dS = np.column_stack([S[1] - S[0], S[2] - S[0]])
    dU = np.column_stack([U[1] - U[0], U[2] - U[0]])
    if not np.all(np.isfinite(dS)) or abs(np.linalg.det(dS)) < 1e-9:
        raise ValueError("the triangle is seen edge-on or is behind the viewer")
    return dU @ np.linalg.inv(dS)


def signed_angle(a, b):
    """Counter-clockwise angle (radians, in (-pi, pi]) from vector a to b."""
    return math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1])


class PlaceMotion:
    """One G/R/S mode of the Place tool: what the texture does while the
    mouse moves from ``start`` (region pixels, where the mode began).

    ``pivot_xy``/``pivot_uv``: the texture centre on the screen and in UV;
    ``jacobian``: screen_to_uv_jacobian() near the pivot (its determinant's
    sign says whether the texture is seen mirrored; rotations follow the
    mouse either way).

    Translate: the texture point under ``start`` follows the mouse. Given
    the UVs under the start and current pixels (picked on the surface:
    exact on curved surfaces) it uses their difference; without them
    (the mouse off the texture) the Jacobian's linear estimate.
    Rotate: by the angle the mouse turned about the pivot (accumulated,
    so several turns add up). Scale: by the ratio of distances to it.
    """

    def __init__(self, mode, start, pivot_xy, pivot_uv, jacobian):
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r}")
        self.mode = mode
        self.start = np.asarray(start, dtype=np.float64)
        self.last = self.start.copy()
        self.pivot_xy = np.asarray(pivot_xy, dtype=np.float64)
        self.pivot_uv = np.asarray(pivot_uv, dtype=np.float64)
        self.jacobian = np.asarray(jacobian, dtype=np.float64)
        self.axis = None            # None, 'X' (the image's u) or 'Y' (its v)
        self.translate = np.zeros(2)
        self.angle = 0.0
        self.factor = 1.0

    @property
    def mirrored(self):
        return np.linalg.det(self.jacobian) < 0.0

    def move(self, xy, uv_start=None, uv_now=None):
        """The mouse is at ``xy``; uv_start/uv_now: the UVs under the
        start and current pixels in the state before this mode, if both
        are on the texture."""
        xy = np.asarray(xy, dtype=np.float64)
        if self.mode == 'TRANSLATE':
            if uv_start is not None and uv_now is not None:
                t = np.asarray(uv_now, dtype=np.float64) - np.asarray(uv_start, dtype=np.float64)
            else:
                t = self.jacobian @ (xy - self.start)
            self.translate = t
        elif self.mode == 'ROTATE':
            a, b = self.last - self.pivot_xy, xy - self.pivot_xy
            if np.hypot(*a) >= MIN_PIVOT_DISTANCE and np.hypot(*b) >= MIN_PIVOT_DISTANCE:
                self.angle += signed_angle(a, b)
        else:
            r0 = max(float(np.hypot(*(self.start - self.pivot_xy))), MIN_PIVOT_DISTANCE)
            r = max(float(np.hypot(*(xy - self.pivot_xy))), 1e-3)
            self.factor = r / r0
        self.last = xy

    def set_typed(self, value):
        """A typed number: UV offset (along the axis, u without one),
        degrees, or a scale factor."""
        if self.mode == 'TRANSLATE':
            self.translate = np.array([0.0, value]) if self.axis == 'Y' else np.array([value, 0.0])
        elif self.mode == 'ROTATE':
            self.angle = math.radians(value)
        elif value > 0.0:
            self.factor = value

    def toggle_axis(self, axis):
        self.axis = None if self.axis == axis else axis

    def _constrained_translate(self):
        """The translation with the other component dropped when X or Y is set."""
        t = self.translate.copy()
        if self.axis == 'X':
            t[1] = 0.0
        elif self.axis == 'Y':
            t[0] = 0.0
        return t

    def motion(self, aspect):
        """The coordinate change (arrays.Similarity of image units) that
        session.preview_similarity / apply_similarity take."""
        if self.mode == 'TRANSLATE':
            t = self._constrained_translate()
            return arrays.image_motion(translate=t, pivot=self.pivot_uv, aspect=aspect)
        if self.mode == 'ROTATE':
            # The image turns on the screen the way the mouse turned; in its
            # own (UV) axes that is the other way round if it is seen mirrored.
            angle = -self.angle if self.mirrored else self.angle
            return arrays.image_motion(rotate=angle, pivot=self.pivot_uv, aspect=aspect)
        return arrays.image_motion(scale=self.factor, pivot=self.pivot_uv, aspect=aspect)

    def describe(self):
        if self.mode == 'TRANSLATE':
            t = self._constrained_translate()
            return f"Move ({t[0]:+.4f}, {t[1]:+.4f}) UV"
        if self.mode == 'ROTATE':
            return f"Rotate {math.degrees(self.angle):+.1f}°"
        return f"Scale {self.factor:.3f}"


class NumberInput:
    """Typed digits while a mode runs (as in Blender's transforms)."""

    _KEYS = {**{name: str(i) for i, name in enumerate(
        ('ZERO', 'ONE', 'TWO', 'THREE', 'FOUR', 'FIVE', 'SIX', 'SEVEN', 'EIGHT', 'NINE'))},
        **{f"NUMPAD_{i}": str(i) for i in range(10)},
        'PERIOD': '.', 'NUMPAD_PERIOD': '.', 'MINUS': '-', 'NUMPAD_MINUS': '-'}

    def __init__(self):
        self.text = ""

    def key(self, event_type):
        """Feed a key; True if it was part of the number."""
        if event_type == 'BACK_SPACE':
            self.text = self.text[:-1]
            return True
        char = self._KEYS.get(event_type)
        if char is None:
            return False
        if char == '-':
            self.text = self.text[1:] if self.text.startswith('-') else '-' + self.text
        elif char != '.' or '.' not in self.text:
            self.text += char
        return True

    @property
    def value(self):
        """The typed number, or None while there is none."""
        try:
            return float(self.text)
        except ValueError:
            return None


class RadiusControl:
    """Blender's radial control: on F the circle's centre is put at one
    radius to the left of the cursor, so the circle passes through it and
    does not jump; then the radius is the cursor's distance to the centre.
    Esc gives back ``initial``."""

    def __init__(self, cursor, radius, minimum=1.0, maximum=4000.0):
        self.initial = float(radius)
        self.minimum, self.maximum = float(minimum), float(maximum)
        self.centre = np.asarray(cursor, dtype=np.float64) - (self.initial, 0.0)
        self.radius = self.initial

    def move(self, cursor):
        d = float(np.hypot(*(np.asarray(cursor, dtype=np.float64) - self.centre)))
        self.radius = min(max(d, self.minimum), self.maximum)
        return self.radius


def front_facing(screen_triangles):
    """(k,) bool: the triangles (k, 3, 2) region pixels are counter-clockwise
    on the screen (seen from the front) and in front of the viewer."""
    T = np.asarray(screen_triangles, dtype=np.float64)
    e1, e2 = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    with np.errstate(invalid="ignore"):
        return np.isfinite(area2) & (area2 > 0.0)


def brush_faces(screen_vertices, F, candidates, stroke_xy, radius):
    """Screen-space brush: the candidate triangles (rows of F) facing the
    viewer with a corner within ``radius`` pixels of the stroke polyline
    (region pixels (k, 2)). Ascending int32."""
    screen = np.asarray(screen_vertices, dtype=np.float64)
    candidates = np.asarray(candidates, dtype=np.int64)
    F = np.asarray(F)
    if candidates.size == 0:
        return np.zeros(0, dtype=np.int32)
    candidates = candidates[front_facing(screen[F[candidates]])]
    flat = np.column_stack([np.nan_to_num(screen, nan=1e30), np.zeros(len(screen))])
    stroke = np.column_stack([np.asarray(stroke_xy, dtype=np.float64).reshape(-1, 2),
                              np.zeros(len(np.asarray(stroke_xy).reshape(-1, 2)))])
    return arrays.stroke_faces(flat, F, candidates, stroke, radius)


def nearest_index(screen_points, xy, tolerance):
    """Index of the screen point (k, 2) nearest to xy within ``tolerance``
    pixels, or None (NaN points, behind the viewer, never match)."""
    P = np.asarray(screen_points, dtype=np.float64).reshape(-1, 2)
    if P.shape[0] == 0:
        return None
    d = np.hypot(P[:, 0] - xy[0], P[:, 1] - xy[1])
    d[~np.isfinite(d)] = np.inf
    k = int(np.argmin(d))
    return k if d[k] <= tolerance else None


def dab_spacing_ok(last_xy, xy, radius, spacing=0.25):
    """Airbrush spacing: a new dab once the mouse moved ``spacing`` radii."""
    if last_xy is None:
        return True
    return float(np.hypot(xy[0] - last_xy[0], xy[1] - last_xy[1])) >= max(1.0, spacing * radius)
