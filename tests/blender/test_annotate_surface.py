"""Make One Surface: the model's parts as one closed, manifold, blended mesh (annotate/one_surface.py)."""

import bmesh
import bpy
import numpy as np

from test_workflow import load_teddy

VOXEL = 0.03  # world units (the teddy drawing is 4.32 wide): coarse, for a quick test
RADIUS = 0.12


def arrays(mesh):
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    loops = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loops)
    return co.reshape(-1, 3), loops


def pieces(bm):
    """Connected components of a bmesh, by repeated minimum label propagation over its edges."""
    bm.verts.index_update()
    E = np.array([[e.verts[0].index, e.verts[1].index] for e in bm.edges], dtype=np.int64)
    labels = np.arange(len(bm.verts))
    while True:
        low = np.minimum(labels[E[:, 0]], labels[E[:, 1]])
        before = labels.copy()
        np.minimum.at(labels, E[:, 0], low)
        np.minimum.at(labels, E[:, 1], low)
        labels = labels[labels]
        if np.array_equal(labels, before):
            return len(np.unique(labels))


def closed_manifold(bm):
    return all(e.is_manifold and not e.is_boundary for e in bm.edges) and all(v.is_manifold for v in bm.verts)


def make(radius=RADIUS):
    assert bpy.ops.depict.make_surface(blend_radius=radius, voxel_size=VOXEL) == {'FINISHED'}
    return bpy.context.scene.depict_annotate.surface


def test_one_closed_manifold_piece_and_the_parts_hidden(addon):
    scene, parts = load_teddy()
    surface = make()
    bm = bmesh.new()
    bm.from_mesh(surface.data)
    try:
        assert closed_manifold(bm) and pieces(bm) == 1
    finally:
        bm.free()
    assert all(o.hide_get() and o.hide_render for o in parts.values())
    assert not surface.hide_get()
    # The surface covers the parts: its box is theirs within a voxel.
    V = arrays(surface.data)[0]
    P = np.vstack([arrays(o.data)[0] for o in parts.values()])
    np.testing.assert_allclose(V.min(axis=0), P.min(axis=0), atol=1.5 * VOXEL)
    np.testing.assert_allclose(V.max(axis=0), P.max(axis=0), atol=1.5 * VOXEL)
    assert bpy.ops.depict.remove_surface() == {'FINISHED'}
    assert scene.depict_annotate.surface is None and not any(o.hide_get() for o in parts.values())


def test_the_blend_radius_rounds_only_the_junctions(addon):
    scene, parts = load_teddy()
    sharp, faces = arrays(make(radius=1e-6).data)
    blended, same_faces = arrays(make().data)
    np.testing.assert_array_equal(faces, same_faces)  # the same voxel union
    moved = np.linalg.norm(blended - sharp, axis=1)
    an = addon.native.load().annotate
    surfaces = addon.annotate.one_surface.part_surfaces(scene)
    near = an.junction_weights(np.ascontiguousarray(sharp), surfaces, RADIUS) > 0
    assert near.any() and not near.all()
    assert np.all(moved[~near] == 0.0)  # beyond the radius of every junction nothing moves
    assert moved[near].max() > 0.1 * RADIUS  # the creases are filleted
    assert moved.max() < RADIUS


def test_the_surface_follows_a_rebuild_and_exports_closed(addon, tmp_path, monkeypatch):
    scene, parts = load_teddy()
    before = arrays(make().data)[0]
    assert bpy.ops.depict.make_armature() == {'FINISHED'}
    centre = addon.annotate.model.pixels_to_drawing(scene, [(184, 112)])[0]
    assert bpy.ops.depict.drag_handle(primitive_id=2, handle='MOVE', target=tuple(centre)) == {'FINISHED'}
    surface = scene.depict_annotate.surface
    after = arrays(surface.data)[0]
    assert after.shape != before.shape or not np.allclose(after, before)  # made again from the moved head
    # and still skinned: every vertex weighted to a bone of the armature it is parented to
    assert surface.parent is not None and surface.parent.type == 'ARMATURE'
    assert all(any(g.weight > 0 for g in v.groups) for v in surface.data.vertices)
    path = tmp_path / "surface.glb"
    assert bpy.ops.depict.export_model(filepath=str(path), resolution=64) == {'FINISHED'}
    if not hasattr(np, "bool"):
        monkeypatch.setattr(np, "bool", bool, raising=False)  # Blender 3.4's glTF importer calls np.bool
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    assert bpy.ops.import_scene.gltf(filepath=str(path)) == {'FINISHED'}
    # Newer glTF importers add an icosphere as the bones' display shape: not a mesh of the model.
    bone_shapes = {b.custom_shape for o in bpy.data.objects if o.type == 'ARMATURE' for b in o.pose.bones}
    meshes = [o for o in bpy.data.objects if o.type == 'MESH' and o not in bone_shapes]
    assert len(meshes) == 1
    bm = bmesh.new()
    bm.from_mesh(meshes[0].data)
    try:
        bmesh.ops.remove_doubles(bm, verts=bm.verts, dist=1e-5)  # the export splits vertices at UV seams
        assert closed_manifold(bm) and pieces(bm) == 1
    finally:
        bm.free()
