# SPDX-License-Identifier: GPL-3.0-or-later
"""Views that frame the work: a 3D viewport pointed at objects, and what covers a drawing.

A perspective viewport sees through Blender's viewport lens (View > Lens,
``SpaceView3D.lens``) on a 36 mm sensor at zoom 2 (Blender's
DEFAULT_SENSOR_WIDTH and CAMERA_PARAM_ZOOM_INIT_PERSP), fitted to the
region's larger side. frame() puts the objects' bounding sphere at
``fill`` of the region's smaller side.
"""

import numpy as np

SENSOR_WIDTH = 36.0
PERSPECTIVE_ZOOM = 2.0
FILL = 0.8  # of the region's smaller side: the model with a margin around it
GEOMETRY = {'MESH', 'CURVE', 'SURFACE', 'META', 'FONT', 'VOLUME', 'GPENCIL', 'GREASEPENCIL', 'CURVES', 'POINTCLOUD'}


def world_corners(objects):
    """(8 n, 3) world corners of the objects' bounding boxes."""
    boxes = []
    for obj in objects:
        M = np.array(obj.matrix_world, dtype=np.float64)
        corners = np.array(obj.bound_box, dtype=np.float64)
        boxes.append(corners @ M[:3, :3].T + M[:3, 3])
    return np.vstack(boxes) if boxes else np.zeros((0, 3))


def frame(space, corners, size, fill=FILL, covered=0.0):
    """Point the perspective view of ``space`` (a SpaceView3D) at the box around ``corners`` (n, 3),
    keeping its rotation; ``size`` is the (width, height) its main region has or will have, and
    ``covered`` the pixels at its right that a sidebar hides (sidebar_width): the box is framed in
    the part left of it."""
    if len(corners) == 0:
        return
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 1e-3)
    width, height = max(size[0], 1.0), max(size[1], 1.0)
    visible = max(width - covered, 0.25 * width)
    tan_half = 0.5 * SENSOR_WIDTH / space.lens * PERSPECTIVE_ZOOM  # on the larger side
    tan_small = tan_half * min(visible, height) / max(width, height)
    rv3d = space.region_3d
    rv3d.view_perspective = 'PERSP'
    distance = radius / (fill * tan_small)
    # The view's centre moves right by half the hidden width: the box sits in the visible part's middle.
    pixel = 2.0 * distance * tan_half / max(width, height)
    right = np.array(rv3d.view_rotation.to_matrix(), dtype=np.float64)[:, 0]
    rv3d.view_location = tuple(0.5 * (lo + hi) + right * 0.5 * (width - visible) * pixel)
    rv3d.view_distance = distance


def sidebar_width(area, preferences):
    """The pixels of ``area``'s main region that its open sidebar covers (0 when the sidebar is
    closed or, without region overlap, beside the main region)."""
    overlap = getattr(preferences.system, "use_region_overlap", True)
    if not getattr(area.spaces.active, "show_region_ui", False) or not overlap:
        return 0
    return next((r.width for r in area.regions if r.type == 'UI'), 0)


def close_sidebar(area):
    """Hide the area's sidebar (N): a split copies it into the new half."""
    space = area.spaces.active
    if getattr(space, "show_region_ui", False):
        space.show_region_ui = False


def covering(scene, objects, to_plane, rectangle, depth):
    """The visible geometry objects (not in ``objects``) whose bounding boxes reach over the drawing:
    ``to_plane`` maps (n, 3) world points to the drawing's frame (its plane z = 0, the viewer at
    +z), ``rectangle`` is ((x0, y0), (x1, y1)) there and ``depth`` the camera's reach in front of
    and behind the plane."""
    (x0, y0), (x1, y1) = rectangle
    found = []
    for obj in scene.objects:
        if obj in objects or obj.type not in GEOMETRY or not obj.visible_get():
            continue
        P = to_plane(world_corners([obj]))
        lo, hi = P.min(axis=0), P.max(axis=0)
        if lo[0] < x1 and hi[0] > x0 and lo[1] < y1 and hi[1] > y0 and lo[2] < depth and hi[2] > -depth:
            found.append(obj)
    return found
