# SPDX-License-Identifier: GPL-3.0-or-later
"""Structure out: the model's spines as an armature (thesis §3.4: spines and joints serve animation).

Each part (a primitive or a mirrored copy, native ModelResult.parts) gets a
chain of bones along its final 3D axis: a cylinder's spine resampled
uniformly in 3D arc length into ``bones_per_spine`` segments, one bone per
segment; an ellipsoid one bone along its long axis. A part attached to a
parent in the connection walk (ModelResult.joints) starts its chain at the
joint, and its first bone is parented to the parent part's bone nearest
that joint, so the bones are joined at the connections. The part meshes
stay separate objects, parented to the armature, each weighted to the bones
of its own chain by distance (``bind``; the one surface, if the model has
one, to all bones). Symmetry is stored: the armature object's
``depict_mirror_planes`` holds each mirror plane (world point, normal: 6 floats),
and every bone of a mirrored copy carries ``depict_mirror_of``, the name of
the bone it mirrors.
"""

import bpy
import numpy as np

from . import model

ARMATURE_NAME = "Depict Armature"


def resample(P, k):
    """k + 1 points uniformly spaced in 3D arc length along the polyline P (n, 3)."""
    P = np.asarray(P, dtype=np.float64)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    x = np.linspace(0.0, s[-1], k + 1)
    return np.stack([np.interp(x, s, P[:, j]) for j in range(3)], axis=1)


def bone_chains(result, bones_per_spine, to_world=lambda X: X):
    """Per part: its bone joints (k + 1, 3), oriented to start at its joint with its parent.

    to_world maps the model frame's (n, 3) points to the world's (model.to_world)."""
    joint_of = {j.child: to_world(np.asarray(j.position, dtype=np.float64))[0] for j in result.joints}
    chains = []
    for i, part in enumerate(result.parts):
        k = 1 if len(part.spine) == 2 else bones_per_spine
        C = to_world(resample(part.spine, k))
        at = joint_of.get(i)
        if at is not None and np.linalg.norm(C[-1] - at) < np.linalg.norm(C[0] - at):
            C = C[::-1].copy()
        chains.append(C)
    return chains


def nearest_segment(C, p):
    """Index of the segment of chain C (k + 1, 3) nearest the point p."""
    a, b = C[:-1], C[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    d = np.linalg.norm(a + t[:, None] * ab - p, axis=1)
    return int(np.argmin(d))


WEIGHT_POWER = 4  # bone weight ~ distance^-4: the nearest bone dominates, neighbours blend near a joint
WEIGHT_LEVELS = 20  # weights are set in steps of 1/20 (one vertex_groups.add call per bone and step)


def bone_weights(V, chains):
    """(n, bones) weights of the points V (n, 3) for the bones of the chains (each (k + 1, 3)), by distance
    to each bone's segment; rows sum to 1."""
    A = np.vstack([C[:-1] for C in chains])
    B = np.vstack([C[1:] for C in chains])
    AB = B - A
    t = np.clip(np.einsum("nbj,bj->nb", V[:, None, :] - A[None], AB) / np.maximum(np.einsum("bj,bj->b", AB, AB),
                                                                                    1e-300), 0.0, 1.0)
    d = np.linalg.norm(A[None] + t[..., None] * AB[None] - V[:, None, :], axis=2)
    w = 1.0 / np.maximum(d, 1e-9) ** WEIGHT_POWER
    return w / w.sum(axis=1, keepdims=True)


def bind(obj, armature, chains, names):
    """Parent obj to the armature with an Armature modifier and vertex groups weighted by bone_weights
    (the parts are separate meshes, so a part follows its own chain; Blender's bone heat took seconds
    on a 20k-vertex model)."""
    co = np.empty(len(obj.data.vertices) * 3)
    obj.data.vertices.foreach_get("co", co)
    M = np.array(obj.matrix_world, dtype=np.float64)
    V = co.reshape(-1, 3) @ M[:3, :3].T + M[:3, 3]
    rows = 20000  # bounded temporaries for a large surface
    W = np.vstack([np.round(bone_weights(V[i:i + rows], chains) * WEIGHT_LEVELS).astype(np.int64)
                   for i in range(0, max(len(V), 1), rows)])
    W[np.arange(len(W)), np.argmax(W, axis=1)] += W.sum(axis=1) == 0  # every vertex keeps a weight
    obj.vertex_groups.clear()
    for b, name in enumerate(n for part in names for n in part):
        group = obj.vertex_groups.new(name=name)
        for level in np.unique(W[:, b]):
            if level > 0:
                group.add(np.flatnonzero(W[:, b] == level).tolist(), float(level) / WEIGHT_LEVELS, 'REPLACE')
    world = obj.matrix_world.copy()
    obj.parent = armature
    obj.matrix_parent_inverse = armature.matrix_world.inverted()
    obj.matrix_world = world
    for modifier in [m for m in obj.modifiers if m.type == 'ARMATURE']:
        obj.modifiers.remove(modifier)
    modifier = obj.modifiers.new("Armature", 'ARMATURE')
    modifier.object = armature


def _replace_armature(context, scene):
    """A new, empty armature object in the model's collection, selected and active (an old one is removed)."""
    old = scene.objects.get(ARMATURE_NAME)
    if old is not None and old.type == 'ARMATURE':
        data = old.data
        bpy.data.objects.remove(old)
        if data.users == 0:
            bpy.data.armatures.remove(data)
    arm = bpy.data.armatures.new(ARMATURE_NAME)
    obj = bpy.data.objects.new(ARMATURE_NAME, arm)
    model.model_collection(scene).objects.link(obj)
    for o in context.view_layer.objects:
        o.select_set(False)
    context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj


def _add_bones(arm, scene, result, chains, names):
    """Edit mode: one bone chain per part, each child's first bone parented at its joint, and each mirrored
    bone's ``depict_mirror_of``."""
    for C, part_names in zip(chains, names):
        previous = None
        for j, name in enumerate(part_names):
            bone = arm.edit_bones.new(name)
            bone.head, bone.tail = C[j], C[j + 1]
            if previous is not None:
                bone.parent = previous
                bone.use_connect = True
            previous = bone
    for joint in result.joints:
        parent_bone = names[joint.parent][nearest_segment(chains[joint.parent],
                                                          model.to_world(scene, joint.position)[0])]
        arm.edit_bones[names[joint.child][0]].parent = arm.edit_bones[parent_bone]
    originals = {p.primitive: i for i, p in enumerate(result.parts) if p.mirror < 0}
    for i, part in enumerate(result.parts):
        if part.mirror >= 0:
            source = names[originals[part.primitive]]
            for name, mirrored in zip(names[i], source if len(source) == len(names[i]) else []):
                arm.edit_bones[name]["depict_mirror_of"] = mirrored


def make(context, result, bones_per_spine, surface=None):
    """The armature of a just-built model (``result``, its parts in the scene): bones along the spines,
    joined at the connections, every part bound to its own chain and ``surface`` (the one surface, if any)
    to all bones. Returns (armature object, bone count, part count)."""
    scene = context.scene
    objects = model.part_objects(scene)
    keys = [f"{p.primitive}:{p.mirror}" for p in result.parts]
    chains = bone_chains(result, bones_per_spine, lambda X: model.to_world(scene, X))
    names = [[f"{objects[key].name}.{j:02d}" for j in range(len(C) - 1)] for key, C in zip(keys, chains)]
    obj = _replace_armature(context, scene)
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        _add_bones(obj.data, scene, result, chains, names)
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    obj["depict_mirror_planes"] = [float(v) for plane in result.mirror_planes
                                   for v in (*model.to_world(scene, plane.point)[0],
                                             *(model.FRAME_ROTATION @ np.asarray(plane.normal)))]
    obj.show_in_front = True
    parts = [objects[key] for key in keys]
    for part, C, part_names in zip(parts, chains, names):
        bind(part, obj, [C], [part_names])
    if surface is not None:  # the one surface spans every part: weighted to all their bones
        bind(surface, obj, chains, names)
    return obj, sum(len(n) for n in names), len(parts)
