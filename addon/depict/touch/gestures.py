# SPDX-License-Identifier: GPL-3.0-or-later
"""Touch gesture rules that need neither Blender nor the native core (pure
Python): pressure -> radius of influence and airbrush flow, and the radius
widget that two fingers pick up and resize (thesis §1.3).

All lengths are region pixels.
"""

import math

# Pressure p in [0, 1] scales the radius by (PRESSURE_MIN_SCALE + (1 - PRESSURE_MIN_SCALE)*2p):
# a light touch gives half the widget radius, a medium one (p = 0.5) the widget radius, a
# firm one 1.5 times it (thesis §1.2: "pressure ... adjusting the size of texture areas").
PRESSURE_MIN_SCALE = 0.5


def pressure_radius(radius, pressure):
    """Radius of influence of a contact; without a pressure axis (None) the widget radius."""
    if pressure is None:
        return float(radius)
    p = min(max(float(pressure), 0.0), 1.0)
    return float(radius) * (PRESSURE_MIN_SCALE + (1.0 - PRESSURE_MIN_SCALE) * 2.0 * p)


def pressure_flow(flow, pressure):
    """Airbrush flow of a contact: proportional to pressure; the set flow without one."""
    if pressure is None:
        return float(flow)
    return float(flow) * min(max(float(pressure), 0.0), 1.0)


class RadiusWidget:
    """The on-screen circle that sets the radius of influence. Two fingers
    that both land inside it pick it up: while they stay down the radius
    follows their distance (radius * d / d0) and the circle their midpoint.
    Limits: [min_radius, max_radius]."""

    def __init__(self, centre, radius, min_radius=4.0, max_radius=1000.0):
        self.centre = (float(centre[0]), float(centre[1]))
        self.radius = float(radius)
        self.min_radius = float(min_radius)
        self.max_radius = float(max_radius)
        self.held = None  # (id0, id1, d0, radius0, centre0, midpoint0) while picked up

    def contains(self, point):
        return math.dist(point, self.centre) <= self.radius

    def try_pick_up(self, id0, p0, id1, p1):
        """Two fingers that just landed: True (and held) if both are on the widget."""
        if self.held is not None or not (self.contains(p0) and self.contains(p1)):
            return False
        d0 = math.dist(p0, p1)
        if d0 < 1e-6:
            return False
        mid = ((p0[0] + p1[0]) / 2.0, (p0[1] + p1[1]) / 2.0)
        self.held = (id0, id1, d0, self.radius, self.centre, mid)
        return True

    def holds(self, contact_id):
        return self.held is not None and contact_id in self.held[:2]

    def move(self, p0, p1):
        """The holding fingers are at p0, p1 (in pick-up order)."""
        _id0, _id1, d0, radius0, centre0, mid0 = self.held
        r = radius0 * math.dist(p0, p1) / d0
        self.radius = min(max(r, self.min_radius), self.max_radius)
        mid = ((p0[0] + p1[0]) / 2.0, (p0[1] + p1[1]) / 2.0)
        self.centre = (centre0[0] + mid[0] - mid0[0], centre0[1] + mid[1] - mid0[1])

    def drop(self):
        self.held = None
