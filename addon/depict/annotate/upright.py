# SPDX-License-Identifier: GPL-3.0-or-later
"""Scenes made before the upright frame (model.world_matrix) are converted once.

Such a scene's model lay in the world xy plane, seen from +z: its part meshes,
their shading strokes' base meshes, its armature, the drawing's underlay and
camera. ``convert`` moves all of them by the frame's rigid motion M, so the
model stands exactly where a fresh build puts it, and keeps every later stage
valid: a stroke's recorded view becomes view @ M^-1 and its light M's rotation
of the old one (so a replay projects onto the same surface points), the
textures are untouched (they live on the triangles, which keep their order).
The scene is marked (``_frame``) so this happens once; every path that writes
model geometry (rebuild, the drawing's set-up) converts first, and the add-on
converts every scene after a file loads.
"""

import bpy
import numpy as np
from mathutils import Matrix

from . import drawing, model

FRAME = 1  # model.world_matrix's frame: the drawing is the front view


def is_current(scene):
    return model.settings(scene).get("_frame", 0) >= FRAME


def convert(scene):
    """Move an old scene's model into the upright frame; returns True if anything moved."""
    s = model.settings(scene)
    if is_current(scene):
        return False
    s["_frame"] = FRAME
    coll = s.collection
    if coll is None or coll.name not in bpy.data.collections:
        return False
    M = model.world_matrix(scene)
    matrix = Matrix(M.tolist())
    view_fix = np.linalg.inv(M)
    moved = set()
    for arm in [o for o in coll.objects if o.type == 'ARMATURE']:
        # Its parts are its children: they keep their own world matrices (their meshes move below),
        # through their parent inverse. From the objects' own transforms, not matrix_world: in a
        # load_post handler Blender 4.x+ has not evaluated a loaded file's matrix_world yet (the
        # identity there would move the armature by the frame on top of where it is).
        world = _world(arm)
        moved_world = matrix @ world
        for child in arm.children:
            child.matrix_parent_inverse = moved_world.inverted() @ world @ child.matrix_parent_inverse
        above = _world(arm.parent) @ arm.matrix_parent_inverse if arm.parent is not None else Matrix.Identity(4)
        arm.matrix_basis = above.inverted() @ moved_world
    for obj in coll.objects:
        if model.PART_KEY not in obj or obj.type != 'MESH':
            continue
        for mesh in (obj.data, getattr(getattr(obj, "depict_shading", None), "base_mesh", None)):
            if mesh is not None and mesh.name not in moved:
                mesh.transform(matrix)
                mesh.update()
                moved.add(mesh.name)
        for stroke in getattr(getattr(obj, "depict_shading", None), "strokes", ()):
            view = np.array(stroke.view_matrix[:], dtype=np.float64).reshape(4, 4)
            stroke.view_matrix = (view @ view_fix).ravel().tolist()
            stroke.light = (M[:3, :3] @ np.array(stroke.light[:], dtype=np.float64)).tolist()
    if s.image is not None:
        drawing.place(scene)
    return True


def _world(obj):
    """obj's world matrix from its own and its parents' transforms (object parents)."""
    M = obj.matrix_basis.copy()
    while obj.parent is not None:
        M = obj.matrix_parent_inverse @ M
        obj = obj.parent
        M = obj.matrix_basis @ M
    return M


@bpy.app.handlers.persistent
def convert_after_load(_dummy=None):
    for scene in bpy.data.scenes:
        if hasattr(scene, "depict_annotate") and not is_current(scene):
            convert(scene)


def register():
    if convert_after_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(convert_after_load)


def unregister():
    if convert_after_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(convert_after_load)
