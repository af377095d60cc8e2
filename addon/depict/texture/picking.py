# SPDX-License-Identifier: GPL-3.0-or-later
"""Surface points of a texture's mesh: from region pixels (a ray through
the 3D viewport), from the nearest point to a 3D location, and back to
positions and region pixels.

All geometry is in the mesh's own (object-local) coordinates, the space the
native core and the stored pins use; rays and locations are brought in
through the inverse of the object's world matrix. The picked mesh is the
object's base mesh (modifiers are not evaluated): textures live on it.
"""

from dataclasses import dataclass

import numpy as np
from mathutils import Matrix, Vector


@dataclass(frozen=True)
class SurfacePoint:
    """A point of the mesh: ``face`` is a row of its loop triangles (F), and
    ``barycentric`` the weights of that triangle's corners (sum 1)."""

    face: int
    barycentric: tuple

    @classmethod
    def of(cls, face, barycentric):
        w = np.asarray(barycentric, dtype=np.float64).reshape(3)
        return cls(int(face), tuple(float(x) for x in w))

    @property
    def weights(self):
        return np.array(self.barycentric, dtype=np.float64)


class PickMissed(RuntimeError):
    """Nothing of the mesh is under the given pixels."""


def _world_to_local(obj):
    return np.array(obj.matrix_world.inverted(), dtype=np.float64)


def _clip_from_local(obj, rv3d):
    return np.array(rv3d.perspective_matrix, dtype=np.float64) @ np.array(obj.matrix_world, dtype=np.float64)


def ray_from_region(obj, region, rv3d, xy):
    """Local-space ray (origin on the near clip plane, unit direction)
    through region pixel xy: the exact inverse of project() (both use the
    view's perspective matrix only, so they agree even where Blender's
    other view matrices are stale, as in background mode)."""
    inverse = np.linalg.inv(_clip_from_local(obj, rv3d))
    x = 2.0 * float(xy[0]) / region.width - 1.0
    y = 2.0 * float(xy[1]) / region.height - 1.0
    near = inverse @ np.array([x, y, -1.0, 1.0])
    far = inverse @ np.array([x, y, 1.0, 1.0])
    near, far = near[:3] / near[3], far[:3] / far[3]
    direction = far - near
    length = np.linalg.norm(direction)
    if not (np.isfinite(near).all() and np.isfinite(length) and length > 0.0):
        raise PickMissed(f"The pixel ({xy[0]}, {xy[1]}) is not a point of the view")
    return near, direction / length


def pick_region(geometry, obj, region, rv3d, xy):
    """The surface point under region pixel xy; raises PickMissed."""
    origin, direction = ray_from_region(obj, region, rv3d, xy)
    hit = geometry.bvh.intersect(np.ascontiguousarray(origin), np.ascontiguousarray(direction))
    if hit is None:
        raise PickMissed(f"Nothing of '{obj.name}' is under the pixel ({xy[0]:.0f}, {xy[1]:.0f})")
    face, w, _t = hit
    return SurfacePoint.of(face, w)


def nearest_point(geometry, obj, world_location):
    """The surface point nearest to a world-space location."""
    M = _world_to_local(obj)
    p = M[:3, :3] @ np.asarray(world_location, dtype=np.float64) + M[:3, 3]
    hit = geometry.bvh.closest_point(np.ascontiguousarray(p))
    if hit is None:
        raise PickMissed(f"'{obj.name}' has no surface near {tuple(world_location)}")
    face, w, _point, _distance = hit
    return SurfacePoint.of(face, w)


def project(obj, region, rv3d, local_points):
    """Region pixels (n, 2) of local points; NaN behind the viewer."""
    P = np.asarray(local_points, dtype=np.float64).reshape(-1, 3)
    M = _clip_from_local(obj, rv3d)
    H = P @ M[:3, :3].T + M[:3, 3]
    w = P @ M[3, :3] + M[3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (H[:, 0] / w * 0.5 + 0.5) * region.width
        y = (H[:, 1] / w * 0.5 + 0.5) * region.height
    screen = np.column_stack([x, y])
    screen[w <= 1e-12] = np.nan
    return np.ascontiguousarray(screen)


def view_height(obj, region, rv3d, local_point):
    """The height the region shows at a local point's depth, in mesh units
    (what the view sees of the surface there); None without a view or with
    the point behind the viewer."""
    if region is None or rv3d is None:
        return None
    M = _clip_from_local(obj, rv3d)
    c = M @ np.append(np.asarray(local_point, dtype=np.float64), 1.0)
    if c[3] <= 1e-12:
        return None
    top, bottom = c.copy(), c.copy()
    top[1], bottom[1] = c[3], -c[3]           # the region's top and bottom edges at the point's depth
    inverse = np.linalg.inv(M)
    a, b = inverse @ top, inverse @ bottom
    return float(np.linalg.norm(a[:3] / a[3] - b[:3] / b[3]))


def view_up(obj, rv3d, normal=None):
    """The direction, in the mesh's local coordinates, that looks "up" on
    the screen. With the surface ``normal`` (local) it lies in the tangent
    plane: the screen's up direction carried onto the plane along the view
    direction (so an obliquely seen surface gets the up the user sees)."""
    to_local = Matrix(obj.matrix_world).to_3x3().inverted()
    up = np.array(to_local @ (rv3d.view_rotation @ Vector((0.0, 1.0, 0.0))), dtype=np.float64)
    if normal is None:
        return up
    view = np.array(to_local @ (rv3d.view_rotation @ Vector((0.0, 0.0, -1.0))), dtype=np.float64)
    n = np.asarray(normal, dtype=np.float64)
    if abs(view @ n) < 1e-6 * np.linalg.norm(view) * np.linalg.norm(n):
        return up  # the surface is seen edge-on
    return up - view * (up @ n) / (view @ n)
